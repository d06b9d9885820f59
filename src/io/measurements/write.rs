//! The measurement CSV written back: what `import` makes of a recording or a point list, in
//! the format [`super::read_measurements`] reads.

use std::fmt::Write;

use super::Measurements;
use crate::io::recordings::csv_field;

/// The measurement CSV of `measurements`: one row per marker per pose, its mean, with
/// `effective_samples` the independent samples it is worth and `angle_deg` where known;
/// `header_comment`'s lines first, as `#` comments.
pub fn measurements_csv(measurements: &Measurements, header_comment: &str) -> String {
    let mut out = String::new();
    for line in header_comment.lines() {
        let _ = writeln!(out, "# {line}");
    }
    out.push_str("joint,pose,marker,angle_deg,effective_samples,x,y,z\n");
    for joint in &measurements.joints {
        for pose in &joint.poses {
            let angle = pose
                .commanded_deg
                .map(|a| a.to_string())
                .unwrap_or_default();
            for (marker, observation) in pose.markers.iter().enumerate() {
                if let Some(o) = observation {
                    let _ = writeln!(
                        out,
                        "{},{},{},{angle},{},{},{},{}",
                        joint.joint,
                        pose.pose,
                        csv_field(&measurements.marker_names[marker]),
                        o.effective_samples,
                        o.position.x,
                        o.position.y,
                        o.position.z
                    );
                }
            }
        }
    }
    out
}
