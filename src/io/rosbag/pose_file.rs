//! The pose file of a tracked rigid body (issue 24's layout), as `import BAG --pose-topic` and
//! `--tf-child` write it: one row per sample of each still pose, with the joint angles of the
//! pose, the body's position (mm) and its orientation as a unit quaternion (w first, w >= 0).
//!
//! ```text
//! joint,pose,body,sample,q1_deg,q2_deg,x,y,z,qw,qx,qy,qz
//! 1,0,flange,0,0,0,512.25,10.5,300,1,0,0,0
//! ```
//!
//! The `joint` column is there for sweeps (one joint turned at a time, poses from 0); without
//! it each row is a general configuration.

use std::fmt::Write;

use super::BodyPose;
use crate::io::recordings::csv_field;

/// One sample of a still pose.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseRow {
    /// The joint of the sweep (`None`: a general configuration).
    pub joint: Option<u32>,
    pub pose: u32,
    pub sample: u32,
    /// Every joint's angle, joint 1 first, degrees.
    pub angles_deg: Vec<f64>,
    pub body: BodyPose,
}

/// The pose file of `body`'s `rows`, each of `joints` angles, with `comment` in `#` lines.
pub fn pose_file_csv(body: &str, joints: usize, rows: &[PoseRow], comment: &str) -> String {
    let mut out = String::new();
    for line in comment.lines() {
        let _ = writeln!(out, "# {line}");
    }
    let sweeps = rows.iter().any(|row| row.joint.is_some());
    if sweeps {
        out.push_str("joint,");
    }
    out.push_str("pose,body,sample");
    for joint in 1..=joints {
        let _ = write!(out, ",q{joint}_deg");
    }
    out.push_str(",x,y,z,qw,qx,qy,qz\n");
    let body = csv_field(body);
    for row in rows {
        if sweeps {
            let _ = write!(out, "{},", row.joint.unwrap_or(0));
        }
        let _ = write!(out, "{},{body},{}", row.pose, row.sample);
        for angle in &row.angles_deg {
            let _ = write!(out, ",{angle}");
        }
        let [x, y, z] = row.body.position_mm;
        let mut q = row.body.orientation_wxyz;
        if q[0] < 0.0 {
            q = q.map(|c| 0.0 - c);
        }
        let _ = writeln!(out, ",{x},{y},{z},{},{},{},{}", q[0], q[1], q[2], q[3]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sweeps_carry_the_joint_and_the_quaternion_is_w_first_and_positive() {
        let body = BodyPose {
            position_mm: [512.25, 10.5, 300.0],
            orientation_wxyz: [-1.0, 0.0, 0.0, 0.0],
        };
        let row = PoseRow {
            joint: Some(1),
            pose: 0,
            sample: 0,
            angles_deg: vec![0.0, 0.0],
            body,
        };
        assert_eq!(
            pose_file_csv("flange", 2, std::slice::from_ref(&row), "from a bag"),
            "# from a bag\njoint,pose,body,sample,q1_deg,q2_deg,x,y,z,qw,qx,qy,qz\n\
             1,0,flange,0,0,0,512.25,10.5,300,1,0,0,0\n"
        );
        let configuration = PoseRow { joint: None, ..row };
        assert!(
            pose_file_csv("a,b", 2, &[configuration], "")
                .starts_with("pose,body,sample,q1_deg,q2_deg,x,y,z,qw,qx,qy,qz\n0,\"a,b\",0,")
        );
    }
}
