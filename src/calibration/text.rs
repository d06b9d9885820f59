//! The report as people read it: axes, poses, rejections and the DH table(s).

use std::fmt::Write as _;

use super::report::Report;

/// A table cell: the value, or the paper's asterisk where it is undetermined.
pub fn cell(value: Option<f64>, decimals: usize) -> String {
    value.map_or_else(|| "*".to_string(), |v| format!("{v:.decimals$}"))
}

/// A value with its standard deviation when there is one: "962.24 +-0.41".
fn cell_std(value: Option<f64>, std: Option<f64>, decimals: usize) -> String {
    match (value, std) {
        (Some(v), Some(s)) => format!("{v:.decimals$} +-{s:.decimals$}"),
        _ => cell(value, decimals),
    }
}

/// The report as text: axes, poses, rejections, and the DH table(s).
pub fn report_text(report: &Report) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "axiscal {} - method '{}' - {}",
        report.axiscal_version, report.method, report.measurements
    );
    for axis in &report.axes {
        let [dx, dy, dz] = axis.direction;
        let [px, py, pz] = axis.point;
        let _ = writeln!(
            out,
            "\njoint {}: direction ({dx:+.6}, {dy:+.6}, {dz:+.6})  point ({px:.3}, {py:.3}, {pz:.3}) mm",
            axis.joint
        );
        let _ = writeln!(
            out,
            "  {} markers, cloud condition {:.1}, {}-{} samples per marker (spread {:.3} mm rms), distance noise {:.3} mm",
            axis.reference_markers,
            axis.marker_cloud_condition,
            axis.samples.min_per_marker,
            axis.samples.max_per_marker,
            axis.samples.rms_spread_mm,
            axis.distance_noise_mm
        );
        if let (Some(d), Some(p), Some(sigma)) =
            (axis.direction_std_deg, axis.point_std_mm, axis.sigma_mm)
        {
            let _ = writeln!(
                out,
                "  uncertainty: direction {d:.4} deg, point {p:.3} mm (1 sigma; noise {sigma:.3} mm per sample{}, {})",
                if report.options.noise.model == "isotropic" {
                    String::new()
                } else {
                    format!(
                        ", the RMS of the principal sigmas of the {} model",
                        report.options.noise.model
                    )
                },
                if axis.sigma_estimated == Some(true) {
                    "estimated from the residuals"
                } else {
                    "given"
                }
            );
        }
        if let Some(gain) = &axis.gain {
            let _ = writeln!(
                out,
                "  gain: measured/commanded angle {:.5} +-{:.5} (error {:+.3}%{})",
                gain.scale,
                gain.scale_std,
                gain.error * 100.0,
                if gain.significant {
                    ", significant"
                } else {
                    ", not significant"
                }
            );
        }
        for outlier in &axis.outliers {
            let _ = writeln!(
                out,
                "  outlier: pose {} marker {} off by {:.3} mm (weight {:.2})",
                outlier.pose, outlier.marker, outlier.residual_mm, outlier.weight
            );
        }
        let _ = writeln!(
            out,
            "  {:>5} {:>10} {:>10} {:>11} {:>12} {:>8}",
            "pose", "angle deg", "commanded", "polar err", "rms resid mm", "markers"
        );
        for pose in &axis.poses {
            let _ = writeln!(
                out,
                "  {:>5} {:>10.3} {:>10} {:>11} {:>12.4} {:>8}",
                pose.pose,
                pose.angle_deg,
                cell(pose.commanded_deg, 3),
                pose.polar_error
                    .map_or_else(|| "-".to_string(), |e| format!("{e:.2e}")),
                pose.rms_residual_mm,
                pose.markers
            );
        }
        for rejected in &axis.rejected_poses {
            let _ = writeln!(
                out,
                "  pose {} rejected: {}",
                rejected.pose, rejected.reason
            );
        }
    }
    for failed in &report.failed_joints {
        let _ = writeln!(
            out,
            "\njoint {}: not calibrated: {}\n  hint: {}",
            failed.joint, failed.reason, failed.hint
        );
    }
    let _ = writeln!(
        out,
        "\nDenavit-Hartenberg parameters (* = not determined by the measured axes)"
    );
    match &report.nominal {
        None => {
            let _ = writeln!(
                out,
                "  {:>5} {:>18} {:>18} {:>18} {:>18} {:>18}",
                "joint", "a mm", "b mm", "alpha deg", "beta deg", "theta deg"
            );
            for row in &report.dh {
                let _ = writeln!(
                    out,
                    "  {:>5} {:>18} {:>18} {:>18} {:>18} {:>18}",
                    row.joint,
                    cell_std(row.a_mm, row.a_std_mm, 3),
                    cell_std(row.b_mm, row.b_std_mm, 3),
                    cell_std(row.alpha_deg, row.alpha_std_deg, 3),
                    cell_std(row.beta_deg, row.beta_std_deg, 3),
                    cell_std(row.theta_deg, row.theta_std_deg, 3)
                );
            }
        }
        Some(nominal) => {
            let _ = writeln!(out, "  nominal from {}", nominal.model);
            let _ = writeln!(
                out,
                "  {:>5} | {:>8} {:>8} {:>8} {:>8} | {:>14} {:>16} {:>14} {:>14} | {:>8} {:>8} {:>8} {:>8}",
                "joint",
                "a nom",
                "b nom",
                "alpha",
                "theta",
                "a cal",
                "b cal",
                "alpha",
                "theta",
                "da",
                "db",
                "dalpha",
                "dtheta"
            );
            for row in &report.dh {
                let nom = nominal.dh.iter().find(|n| n.joint == row.joint);
                let diff = nominal.difference.iter().find(|n| n.joint == row.joint);
                let _ = writeln!(
                    out,
                    "  {:>5} | {:>8} {:>8} {:>8} {:>8} | {:>14} {:>16} {:>14} {:>14} | {:>8} {:>8} {:>8} {:>8}",
                    row.joint,
                    cell(nom.and_then(|n| n.a_mm), 1),
                    cell(nom.and_then(|n| n.b_mm), 1),
                    cell(nom.and_then(|n| n.alpha_deg), 1),
                    cell(nom.and_then(|n| n.theta_deg), 1),
                    cell_std(row.a_mm, row.a_std_mm, 2),
                    cell_std(row.b_mm, row.b_std_mm, 2),
                    cell_std(row.alpha_deg, row.alpha_std_deg, 2),
                    cell_std(row.theta_deg, row.theta_std_deg, 2),
                    cell(diff.and_then(|d| d.a_mm), 2),
                    cell(diff.and_then(|d| d.b_mm), 2),
                    cell(diff.and_then(|d| d.alpha_deg), 2),
                    cell(diff.and_then(|d| d.theta_deg), 2)
                );
            }
        }
    }
    if let Some(nominal) = &report.nominal
        && nominal.measurement_from_base.is_some()
    {
        let _ = writeln!(
            out,
            "\nnominal axes fitted into the measurement frame (base_to_measurement in the report):"
        );
        for r in &nominal.base_fit_residuals {
            let _ = writeln!(
                out,
                "  joint {}: measured axis {:.3} deg and {:.3} mm from nominal",
                r.joint, r.angle_deg, r.distance_mm
            );
        }
    }
    for row in &report.dh {
        for note in &row.notes {
            let _ = writeln!(out, "  joint {}: {note}", row.joint);
        }
    }
    out
}
