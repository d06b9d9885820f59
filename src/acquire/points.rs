//! A laser tracker's point list as measurements: each point is already placed at its joint,
//! pose and marker by its name, so nothing is segmented or grouped; the protocol only checks
//! the sweeps' lengths and fills in the commanded angles.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use super::TakeError;
use super::take::{TakeProtocol, take_error};
use crate::io::measurements::{JointMeasurements, Measurements, Pose, SampleMean};
use crate::io::recordings::point_list::PointList;

/// One pose's points as listed: its first line, and each marker id with its position.
type ListedPose = (u64, Vec<(usize, [f64; 3])>);

/// The measurements of a point list: one sample per marker per pose, the poses numbered as
/// the names number them. `protocol.steps` checks that every joint has poses 0 to steps;
/// `step_deg` (with `home_deg`) gives pose p of joint j the angle home_j + p * step.
pub fn point_list_measurements(
    list: &PointList,
    protocol: &TakeProtocol,
    source: &Path,
) -> Result<Measurements, TakeError> {
    if protocol.joints.is_some() {
        return Err(take_error(
            "the protocol".into(),
            "joints=... for a point list".into(),
            "no joints= (the point names give each point's joint)".into(),
        ));
    }
    if list.rows.is_empty() {
        return Err(take_error(
            "the point list".into(),
            format!(
                "no point that the naming places ({} points left unplaced)",
                list.unplaced.len()
            ),
            "points named by the naming rule or the name table".into(),
        ));
    }
    let mut marker_ids: HashMap<&str, usize> = HashMap::new();
    let mut marker_names: Vec<String> = Vec::new();
    let mut poses: BTreeMap<(u32, u32), ListedPose> = BTreeMap::new();
    for row in &list.rows {
        if row.joint == 0 {
            return Err(take_error(
                format!(
                    "point '{}' on line {} of the point list",
                    row.name, row.line
                ),
                "joint 0".into(),
                "joints numbered from 1, as the robot's joints are".into(),
            ));
        }
        let id = *marker_ids.entry(row.marker.as_str()).or_insert_with(|| {
            marker_names.push(row.marker.clone());
            marker_names.len() - 1
        });
        let entry = poses
            .entry((row.joint, row.pose))
            .or_insert((row.line, Vec::new()));
        entry.0 = entry.0.min(row.line);
        entry.1.push((id, row.position_mm));
    }
    let mut joints: Vec<JointMeasurements> = Vec::new();
    for ((joint, pose), (first_line, points)) in poses {
        let commanded_deg = protocol.step_deg.map(|step| {
            let home = protocol
                .home_deg
                .get(joint as usize - 1)
                .copied()
                .unwrap_or(0.0);
            home + f64::from(pose) * step
        });
        let mut markers = vec![None; marker_names.len()];
        for (id, position) in points {
            let mut sample = SampleMean::default();
            sample.add(&position.into());
            markers[id] = sample.observation();
        }
        let pose = Pose {
            pose,
            commanded_deg,
            markers,
            missing_samples: 0,
            first_line,
        };
        match joints.last_mut() {
            Some(last) if last.joint == joint => last.poses.push(pose),
            _ => joints.push(JointMeasurements {
                joint,
                poses: vec![pose],
            }),
        }
    }
    for joint in &joints {
        let numbers: Vec<u32> = joint.poses.iter().map(|pose| pose.pose).collect();
        let expected: Vec<u32> = match protocol.steps {
            Some(steps) => (0..=steps as u32).collect(),
            None => (0..numbers.len() as u32).collect(),
        };
        if numbers != expected {
            return Err(take_error(
                format!("joint {}", joint.joint),
                format!("poses {numbers:?}"),
                format!("poses {expected:?}: pose 0 at home, then one per step"),
            ));
        }
    }
    Ok(Measurements {
        source: source.to_path_buf(),
        marker_names,
        joints,
        rows: list.rows.len() as u64,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::recordings::point_list::{Naming, read_point_list};
    use crate::io::recordings::{LengthUnit, Limits};

    fn list(text: &str) -> PointList {
        let naming = Naming::Rule("J{joint}_P{pose}_{marker}".parse().expect("rule"));
        read_point_list(
            text.as_bytes(),
            &naming,
            LengthUnit::Metre,
            &Limits::default(),
        )
        .expect("list")
    }

    const LIST: &str = "Name,X,Y,Z\nJ2_P1_B,0.4,0.5,0.6\nJ2_P0_A,0.1,0.2,0.3\nnest1,0,0,0\nJ2_P0_B,0.7,0.8,0.9\nJ2_P1_A,1,1.1,1.2\nJ1_P0_A,2,2,2\nJ1_P1_A,3,3,3\n";

    #[test]
    fn points_become_poses_with_angles() {
        let protocol = TakeProtocol {
            steps: Some(1),
            step_deg: Some(10.0),
            home_deg: vec![0.0, 30.0],
            ..TakeProtocol::default()
        };
        let m = point_list_measurements(&list(LIST), &protocol, Path::new("list.csv"))
            .expect("measurements");
        assert_eq!(m.marker_names, ["B", "A"]);
        assert_eq!(m.joints.iter().map(|j| j.joint).collect::<Vec<_>>(), [1, 2]);
        let joint2 = &m.joints[1];
        assert_eq!(joint2.poses[1].commanded_deg, Some(40.0));
        let b = joint2.poses[0].markers[0].as_ref().expect("B in pose 0");
        assert!((b.position - nalgebra::Vector3::new(700.0, 800.0, 900.0)).norm() < 1e-9);
        // The first line of pose 1 of joint 2 is the file's second (J2_P1_B).
        assert_eq!(joint2.poses[1].first_line, 2);
        assert!(m.joints[0].poses[0].markers[0].is_none());
        assert_eq!(m.rows, 6);
    }

    #[test]
    fn a_missing_pose_or_joints_key_is_an_error() {
        let gap = "J1_P0_A,1,2,3\nJ1_P2_A,1,2,4\n";
        let error = point_list_measurements(&list(gap), &TakeProtocol::default(), Path::new("l"))
            .expect_err("pose 1 is missing");
        assert!(error.to_string().contains("poses [0, 2]"), "{error}");
        let short = TakeProtocol {
            steps: Some(2),
            ..TakeProtocol::default()
        };
        let error = point_list_measurements(&list(LIST), &short, Path::new("l"))
            .expect_err("two steps expected");
        assert!(error.to_string().contains("[0, 1, 2]"), "{error}");
        let joints = TakeProtocol {
            joints: Some(vec![1, 2]),
            ..TakeProtocol::default()
        };
        assert!(point_list_measurements(&list(LIST), &joints, Path::new("l")).is_err());
        let unplaced = list("nest1,1,2,3\n");
        let error = point_list_measurements(&unplaced, &TakeProtocol::default(), Path::new("l"))
            .expect_err("nothing placed");
        assert!(
            error.to_string().contains("1 points left unplaced"),
            "{error}"
        );
    }
}
