//! A validation as people read it: the before/after table of both models' position errors,
//! per pose where asked, and ISO 9283 pose accuracy and repeatability.

use std::fmt::Write as _;

use super::cells::{cell, joint_list};
use crate::calibration::accuracy::{Validation, iso9283_summary};

/// The before/after table, for people; with `per_pose`, a line for every pose first.
pub fn validation_table(v: &Validation, per_pose: bool) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Validation: {} markers in {} poses of {}, predicted from {}",
        v.overall.markers,
        v.poses.len(),
        v.validation,
        v.report
    );
    let _ = writeln!(
        out,
        "  calibrated: the measured axes of joints {} turned from home {:?} deg (markers at home from the pose 0 of joints {})",
        joint_list(&v.calibrated_joints),
        v.home_deg,
        joint_list(&v.home_joints)
    );
    let _ = writeln!(
        out,
        "  nominal: {} placed by base_to_measurement, the markers fitted at home",
        v.model
    );
    if let Some(note) = &v.home_note {
        let _ = writeln!(out, "  note: {note}");
    }
    let expected = |e: Option<f64>| cell(e, 3);
    let poses = if per_pose { v.poses.as_slice() } else { &[] };
    let stand_ins = v
        .poses
        .iter()
        .filter(|p| !p.nominal_joints.is_empty())
        .count();
    if !per_pose && stand_ins > 0 {
        let _ = writeln!(
            out,
            "  note: {stand_ins} poses moved joints that were not calibrated; their nominal axes stood in"
        );
    }
    if per_pose {
        let _ = writeln!(
            out,
            "\n  {:>5} {:>7} | {:>10} {:>10} | {:>10} {:>10} {:>9} | nominal axes for",
            "pose", "markers", "nominal", "max", "calibrated", "max", "expected"
        );
    }
    for p in poses {
        let stand_in = if p.nominal_joints.is_empty() {
            "-".to_string()
        } else {
            format!("joints {} (not calibrated)", joint_list(&p.nominal_joints))
        };
        let _ = writeln!(
            out,
            "  {:>5} {:>7} | {:>10.3} {:>10.3} | {:>10.3} {:>10.3} {:>9} | {stand_in}",
            p.pose,
            p.errors.markers,
            p.errors.nominal.rms_mm,
            p.errors.nominal.max_mm,
            p.errors.calibrated.rms_mm,
            p.errors.calibrated.max_mm,
            expected(p.errors.expected_rms_mm)
        );
    }
    let o = &v.overall;
    let _ = writeln!(
        out,
        "\n  position error, mm   {:>9} {:>9} {:>9} {:>9}",
        "RMS", "mean", "p95", "max"
    );
    for (name, s) in [("nominal", &o.nominal), ("calibrated", &o.calibrated)] {
        let _ = writeln!(
            out,
            "  {name:<19} {:>9.3} {:>9.3} {:>9.3} {:>9.3}",
            s.rms_mm, s.mean_mm, s.p95_mm, s.max_mm
        );
    }
    let _ = writeln!(
        out,
        "  expected (calibrated) {:>7}   from the report's covariances{}",
        expected(o.expected_rms_mm),
        v.sigma_mm
            .map(|s| format!(" and {s:.3} mm noise"))
            .unwrap_or_default()
    );
    let _ = writeln!(
        out,
        "  improvement: {:.1} x (nominal RMS / calibrated RMS)",
        o.improvement
    );
    if !per_pose && let Some([nominal, calibrated, rp]) = iso9283_summary(v) {
        let _ = writeln!(
            out,
            "\n  ISO 9283 over {} repeated poses (mean / max, mm): AP nominal {:.3} / {:.3}, AP calibrated {:.3} / {:.3}, RP {:.3} / {:.3}",
            v.iso9283.len(),
            nominal.0,
            nominal.1,
            calibrated.0,
            calibrated.1,
            rp.0,
            rp.1
        );
    }
    if per_pose && !v.iso9283.is_empty() {
        let _ = writeln!(
            out,
            "\n  ISO 9283 (markers' centroid)    {:>12} {:>14} {:>8}",
            "AP nominal", "AP calibrated", "RP"
        );
        for iso in &v.iso9283 {
            let _ = writeln!(
                out,
                "  poses {:<25} {:>12.3} {:>14.3} {:>8.3}",
                joint_list(&iso.poses),
                iso.nominal_ap_mm,
                iso.calibrated_ap_mm,
                iso.rp_mm
            );
        }
    }
    out
}

impl Validation {
    /// The warning about markers the report does not know, naming them; `None` where every
    /// marker of the file was predicted.
    pub fn unknown_markers_warning(&self) -> Option<String> {
        if self.unknown_markers.is_empty() {
            return None;
        }
        let left_out: usize = self.unknown_markers.iter().map(|m| m.observations).sum();
        let names: Vec<String> = self
            .unknown_markers
            .iter()
            .map(|m| format!("{} ({} observations)", m.marker, m.observations))
            .collect();
        Some(format!(
            "{} of the validation file's markers are not in the report's home positions, so {left_out} of its {} observations were left out: {}; \
             name them as the calibration's measurements did",
            self.unknown_markers.len(),
            left_out + self.overall.markers,
            names.join(", ")
        ))
    }
}
