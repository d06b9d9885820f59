//! The comparison of two reports as people read it: every joint's change against its sigma,
//! the verdict, and the DH parameters for information.

use crate::calibration::compare::Comparison;

impl Comparison {
    /// The table for people: every joint's change against its sigma, the verdict, then the
    /// DH parameters for information.
    pub fn text(&self) -> String {
        use std::fmt::Write as _;
        let mut out = String::new();
        if let Some(a) = &self.alignment {
            let _ = writeln!(
                out,
                "frames fitted by joints {:?}: the new frame is {:.3} deg and {:.2} mm from the old",
                a.joints, a.rotation_deg, a.translation_mm
            );
        }
        let _ = writeln!(
            out,
            "joint  direction change deg     position change mm         d2   p-value  verdict"
        );
        for c in &self.joints {
            let _ = writeln!(
                out,
                "{:>5}  {:>8.4} +- {:<8.4}  {:>8.3} +- {:<8.3}  {:>9.2}  {:>8.2e}  {}",
                c.joint,
                c.direction_change_deg,
                c.direction_std_deg,
                c.position_change_mm,
                c.position_std_mm,
                c.d2,
                c.p_value,
                if c.significant { "CHANGED" } else { "same" }
            );
        }
        for (joints, which) in [(&self.only_old, "old"), (&self.only_new, "new")] {
            if !joints.is_empty() {
                let _ = writeln!(out, "only in the {which} report (not compared): {joints:?}");
            }
        }
        let _ = writeln!(
            out,
            "a joint changed where d2 > {:.2}: chi-squared (4 dof) at a false-alarm rate of {} for the {} joint(s) compared",
            self.threshold_d2,
            self.alpha,
            self.joints.len()
        );
        if !self.dh.is_empty() {
            let _ = writeln!(out, "\nDH parameters (for information):");
            for c in &self.dh {
                let std = c.std.map_or_else(String::new, |s| format!(" +- {s:.4}"));
                let _ = writeln!(
                    out,
                    "  joint {} {:<9} {:>10.4} -> {:>10.4}  change {:+.4}{std}",
                    c.joint, c.parameter, c.old, c.new, c.change
                );
            }
        }
        let _ = writeln!(
            out,
            "\n{}",
            if self.changed.is_empty() {
                "no joint changed beyond its uncertainty".to_string()
            } else {
                format!("changed: joint(s) {:?}", self.changed)
            }
        );
        if let Some(m) = &self.one_rigid_motion {
            let _ = writeln!(
                out,
                "but every compared axis (joints {:?}) moved by one rigid motion, {:.3} deg and {:.2} mm, within its uncertainty: \
                 the camera moved, not the robot (the axes kept their places relative to one another, and so did the DH parameters). Compare with --align to fit the frames, \
                 or solve both reports with --model, whose base fits tell a moved camera from a changed robot",
                m.joints, m.rotation_deg, m.translation_mm
            );
        }
        out
    }
}
