//! The pose file written: what [`super::read_poses`] reads back, through the one CSV writer.

use super::PoseFile;
use crate::io::measurements::{CsvWriter, JointKind};

/// The pose file of `poses`: one row per body per pose, its mean pose, with the joint columns
/// of [`PoseFile::kinds`] and, for a sweep file, `joint` and the commanded `angle_deg` or
/// `travel_mm`; `header_comment`'s lines first, as `#` comments. Numbers are written in
/// full (Rust's shortest round-trip form), so reading the file back gives the same poses.
pub fn poses_csv(poses: &PoseFile, header_comment: &str) -> String {
    let sweeps = poses.poses.iter().any(|p| p.joint.is_some());
    let q_columns: Vec<String> = poses
        .kinds
        .iter()
        .enumerate()
        .map(|(i, kind)| kind.column(i + 1))
        .collect();
    let mut header: Vec<&str> = Vec::new();
    if sweeps {
        header.extend(["joint", "pose", "body", "angle_deg", "travel_mm"]);
    } else {
        header.extend(["pose", "body"]);
    }
    header.extend(q_columns.iter().map(String::as_str));
    header.extend(super::POSE_COLUMNS);
    let mut out = CsvWriter::new(header_comment, &header);
    for pose in &poses.poses {
        for (body, observation) in pose.bodies.iter().enumerate() {
            let Some(o) = observation else { continue };
            if sweeps {
                out.field(pose.joint.unwrap_or(0));
            }
            out.field(pose.pose).field(&poses.body_names[body]);
            if sweeps {
                let value = |kind| match pose.commanded {
                    Some((k, v)) if k == kind => v.to_string(),
                    _ => String::new(),
                };
                out.field(value(JointKind::Revolute))
                    .field(value(JointKind::Prismatic));
            }
            for value in &pose.q {
                out.field(value);
            }
            let (t, r) = (o.pose.translation.vector, o.pose.rotation);
            out.field(t.x).field(t.y).field(t.z);
            out.field(r.w).field(r.i).field(r.j).field(r.k);
            out.end_row();
        }
    }
    out.finish()
}
