//! The report's tables as people read them: axes, poses, rejections and the DH table(s), and
//! the DH parameters as both the text and the HTML tables show them.

use std::fmt::Write as _;

use super::cells::{cell, cell_std, polar_cell};
use crate::calibration::report::{DhReport, Report};

/// A DH parameter as the tables show it: its symbol and unit, and where a report's row holds
/// its value and its standard deviation. The text table and the HTML report read the rows
/// through these, so that they show the same numbers.
pub struct DhParameter {
    pub symbol: &'static str,
    pub unit: &'static str,
    pub value: fn(&DhReport) -> Option<f64>,
    pub std: fn(&DhReport) -> Option<f64>,
}

/// Every DH parameter a report gives, in the tables' order.
pub const DH_PARAMETERS: [DhParameter; 5] = [
    DhParameter {
        symbol: "a",
        unit: "mm",
        value: |r| r.a_mm,
        std: |r| r.a_std_mm,
    },
    DhParameter {
        symbol: "b",
        unit: "mm",
        value: |r| r.b_mm,
        std: |r| r.b_std_mm,
    },
    DhParameter {
        symbol: "alpha",
        unit: "deg",
        value: |r| r.alpha_deg,
        std: |r| r.alpha_std_deg,
    },
    DhParameter {
        symbol: "beta",
        unit: "deg",
        value: |r| r.beta_deg,
        std: |r| r.beta_std_deg,
    },
    DhParameter {
        symbol: "theta",
        unit: "deg",
        value: |r| r.theta_deg,
        std: |r| r.theta_std_deg,
    },
];

/// The parameters of the table with a nominal model: a, b, alpha and theta. A nominal model
/// has no beta (Hayati's parameter for the calibrated axes that came out parallel), so beta
/// only shows in the table of a report without one; its notes say where it was used.
pub const NOMINAL_TABLE_PARAMETERS: [&DhParameter; 4] = [
    &DH_PARAMETERS[0],
    &DH_PARAMETERS[1],
    &DH_PARAMETERS[2],
    &DH_PARAMETERS[4],
];

/// Decimals of the calibrated values in a table without a nominal model.
pub const ALONE_DECIMALS: usize = 3;
/// Beside a nominal model: the data sheet's values to 0.1, the calibration and the differences
/// to 0.01 (the size of their sigmas).
pub const NOMINAL_DECIMALS: usize = 1;
pub const CALIBRATED_DECIMALS: usize = 2;

/// One joint's row of the DH table: the calibrated row, and beside a nominal model its
/// nominal row and the difference (calibrated minus nominal).
pub struct DhLine<'a> {
    pub calibrated: &'a DhReport,
    pub nominal: Option<&'a DhReport>,
    pub difference: Option<&'a DhReport>,
}

impl DhLine<'_> {
    pub fn joint(&self) -> u32 {
        self.calibrated.joint
    }

    /// The calibrated value with its standard deviation: "962.24 +-0.41".
    pub fn calibrated_cell(&self, p: &DhParameter, decimals: usize) -> String {
        cell_std(
            (p.value)(self.calibrated),
            (p.std)(self.calibrated),
            decimals,
        )
    }

    pub fn nominal_value(&self, p: &DhParameter) -> Option<f64> {
        self.nominal.and_then(p.value)
    }

    pub fn difference_value(&self, p: &DhParameter) -> Option<f64> {
        self.difference.and_then(p.value)
    }
}

/// The report's DH rows, each with its nominal row and difference where it has them.
pub fn dh_lines(report: &Report) -> Vec<DhLine<'_>> {
    fn find(rows: Option<&[DhReport]>, joint: u32) -> Option<&DhReport> {
        rows?.iter().find(|r| r.joint == joint)
    }
    let nominal = report.nominal.as_ref();
    report
        .dh
        .iter()
        .map(|row| DhLine {
            calibrated: row,
            nominal: find(nominal.map(|n| n.dh.as_slice()), row.joint),
            difference: find(nominal.map(|n| n.difference.as_slice()), row.joint),
        })
        .collect()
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
                polar_cell(pose.polar_error),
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
    // Right-aligned cells of the given widths, as one run of columns.
    let columns = |cells: Vec<String>, widths: &[usize]| {
        cells
            .iter()
            .zip(widths)
            .map(|(c, w)| format!("{c:>w$}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    match &report.nominal {
        None => {
            let _ = writeln!(
                out,
                "  {:>5} {:>18} {:>18} {:>18} {:>18} {:>18}",
                "joint", "a mm", "b mm", "alpha deg", "beta deg", "theta deg"
            );
            for line in dh_lines(report) {
                let cells = DH_PARAMETERS
                    .iter()
                    .map(|p| line.calibrated_cell(p, ALONE_DECIMALS))
                    .collect();
                let _ = writeln!(out, "  {:>5} {}", line.joint(), columns(cells, &[18; 5]));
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
            for line in dh_lines(report) {
                let parameters = NOMINAL_TABLE_PARAMETERS;
                let _ = writeln!(
                    out,
                    "  {:>5} | {} | {} | {}",
                    line.joint(),
                    columns(
                        parameters
                            .iter()
                            .map(|p| cell(line.nominal_value(p), NOMINAL_DECIMALS))
                            .collect(),
                        &[8; 4]
                    ),
                    columns(
                        parameters
                            .iter()
                            .map(|p| line.calibrated_cell(p, CALIBRATED_DECIMALS))
                            .collect(),
                        &[14, 16, 14, 14]
                    ),
                    columns(
                        parameters
                            .iter()
                            .map(|p| cell(line.difference_value(p), CALIBRATED_DECIMALS))
                            .collect(),
                        &[8; 4]
                    )
                );
            }
        }
    }
    if let Some(nominal) = &report.nominal
        && nominal.base_to_measurement.is_some()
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
