//! The pose file of a tracked rigid body: read, averaged, written and read back, and every
//! bad field refused at its line and column.

use crate::common;

use std::path::Path;

use axiscal::io::poses::{BodyPose, parse_poses, poses_csv, read_motive_rigid_bodies};
use axiscal::robot::JointKind;
use nalgebra::{UnitQuaternion, Vector3};

const PATH: &str = "poses.csv";

fn refused(text: &str, line: Option<u64>, expected: &str) {
    let error = parse_poses(text.as_bytes(), Path::new(PATH)).expect_err(text);
    let shown = error.to_string();
    assert!(shown.contains(PATH), "{shown}");
    assert!(shown.contains(expected), "{text}\n{shown}");
    if let Some(line) = line {
        assert!(shown.contains(&format!("{PATH}:{line}")), "{shown}");
    }
}

#[test]
fn configurations_are_read_and_samples_averaged() {
    // A quarter turn about z, given once as q and once as -q (the same rotation), and a
    // second body seen in one sample only.
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let text = format!(
        "# a rigid body on the flange\n\
         pose,body,sample,q1_mm,q2_deg,x,y,z,qw,qx,qy,qz\n\
         0,hand,0,250,-30,10,20,30,{h},0,0,{h}\n\
         0,hand,1,250,-30,12,20,30,{},0,0,{}\n\
         0,probe,0,250,-30,,,,,,,\n\
         1,hand,0,0,45,1,2,3,1,0,0,0\n\
         1,probe,0,0,45,4,5,6,0,1,0,0\n",
        -h, -h
    );
    let file = parse_poses(text.as_bytes(), Path::new(PATH)).expect("a pose file");
    assert_eq!(file.body_names, ["hand", "probe"]);
    assert_eq!(file.kinds, [JointKind::Prismatic, JointKind::Revolute]);
    assert_eq!(file.poses.len(), 2);
    let first = &file.poses[0];
    assert_eq!(
        (first.joint, first.pose, first.q.as_slice()),
        (None, 0, &[250.0, -30.0][..])
    );
    assert_eq!(first.missing_samples, 1);
    assert!(first.bodies[1].is_none());
    let hand = first.bodies[0].as_ref().expect("seen");
    assert_eq!(hand.samples, 2);
    assert!((hand.pose.translation.vector - Vector3::new(11.0, 20.0, 30.0)).norm() < 1e-12);
    assert!((hand.spread_mm - 1.0).abs() < 1e-12);
    let quarter = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2);
    assert!(hand.pose.rotation.angle_to(&quarter) < 1e-12);
    assert!(hand.spread_deg < 1e-6);
    // The body frame's x axis turned onto the measurement y axis.
    let x = hand.pose.rotation * Vector3::x();
    assert!((x - Vector3::y()).norm() < 1e-12);
    let probe = file.poses[1].bodies[1].as_ref().expect("seen");
    assert!((probe.pose.rotation * Vector3::y() + Vector3::y()).norm() < 1e-12);
}

/// The poses with the line numbers left out: a written file's comment moves them.
fn without_lines(mut poses: Vec<BodyPose>) -> Vec<BodyPose> {
    for pose in &mut poses {
        pose.first_line = 0;
    }
    poses
}

#[test]
fn a_written_pose_file_reads_back_the_same() {
    let text = "joint,pose,body,angle_deg,travel_mm,x,y,z,qw,qx,qy,qz\n\
                1,0,hand,,0,0.1,-2.5,1e3,1,0,0,0\n\
                1,1,hand,,50.25,0.1,-2.5,1050.25,1,0,0,0\n\
                2,0,hand,0,,3,4,5,0.5,0.5,0.5,0.5\n\
                2,1,hand,-36,,3.3333333333333335,4,5,0.5,-0.5,0.5,0.5\n";
    let file = parse_poses(text.as_bytes(), Path::new(PATH)).expect("a sweep file");
    assert_eq!(file.poses[1].joint, Some(1));
    assert_eq!(file.poses[1].commanded, Some((JointKind::Prismatic, 50.25)));
    assert_eq!(file.poses[3].commanded, Some((JointKind::Revolute, -36.0)));
    let written = poses_csv(&file, "written by the test\nsecond line");
    assert!(written.starts_with("# written by the test\n# second line\n"));
    let again = parse_poses(written.as_bytes(), Path::new(PATH)).expect("reads back");
    assert_eq!(
        without_lines(again.poses),
        without_lines(file.poses.clone())
    );
    assert_eq!(again.body_names, file.body_names);
    // And a file of configurations, with a body whose name needs quoting.
    let text = "pose,body,q1_deg,q2_deg,x,y,z,qw,qx,qy,qz\n\
                7,\"hand, left\",10.5,-3,1,2,3,0.6,0.8,0,0\n";
    let file = parse_poses(text.as_bytes(), Path::new(PATH)).expect("configurations");
    let again = parse_poses(poses_csv(&file, "").as_bytes(), Path::new(PATH)).expect("reads back");
    assert_eq!(again, file, "no comment: the same lines too");
}

#[test]
fn bad_headers_are_refused() {
    refused("", None, "empty");
    refused(
        "pose,body,x,y,z,qw,qx,qy\n",
        Some(1),
        "lacks the column(s) qz",
    );
    refused(
        "pose,body,x,y,z,qw,qx,qy,qz\n",
        Some(1),
        "neither a joint column",
    );
    refused(
        "pose,body,angle_deg,q1_deg,x,y,z,qw,qx,qy,qz\n",
        Some(1),
        "need the joint column",
    );
    refused(
        "pose,body,q1_deg,q1_mm,x,y,z,qw,qx,qy,qz\n",
        Some(1),
        "both 'q1_deg' and 'q1_mm'",
    );
    refused("pose,body,q2_deg,x,y,z,qw,qx,qy,qz\n", Some(1), "no q1_deg");
    refused(
        "pose,body,q1_deg,x,y,z,qw,qx,qy,qz,roll\n",
        Some(1),
        "unknown column 'roll'",
    );
    refused(
        "pose,body,q1_deg,x,y,z,qw,qx,qy,qz,x\n",
        Some(1),
        "appears twice",
    );
    refused("pose,body,q1_deg,x,y,z,qw,qx,qy,qz\n", None, "no data rows");
}

#[test]
fn bad_rows_are_refused_at_their_line_and_column() {
    let header = "# comment\npose,body,q1_deg,x,y,z,qw,qx,qy,qz\n";
    let bad = |row: &str| format!("{header}0,hand,0,1,2,3,1,0,0,0\n{row}\n");
    refused(&bad("1,hand,0,1,2,3,2,0,0,0"), Some(4), "has norm 2");
    refused(
        &bad("1,hand,0,1,2,3,0.9,0,0,0"),
        Some(4),
        "not 1 within 0.001",
    );
    refused(&bad("1,hand,0,1,2,3,0,0,0,0"), Some(4), "has norm 0");
    refused(&bad("1,hand,0,1,2,3,1,0,0,"), Some(4), "qz is empty");
    refused(&bad("1,hand,0,,2,3,1,0,0,0"), Some(4), "x is empty");
    refused(&bad("1,hand,0,1,2,3,1,0,0,inf"), Some(4), "infinite");
    refused(&bad("1,hand,0,1,2,3,one,0,0,0"), Some(4), "not a number");
    refused(
        &bad("1,hand,0,2e9,2,3,1,0,0,0"),
        Some(4),
        "coordinate range",
    );
    refused(
        &bad("1,hand,9999,1,2,3,1,0,0,0"),
        Some(4),
        "not a joint angle",
    );
    refused(
        &bad("0,hand,0,1,2,3,1,0,0,0"),
        Some(4),
        "appears twice (also on line 3)",
    );
    refused(
        &bad("0,probe,5,1,2,3,1,0,0,0"),
        Some(4),
        "q1_deg 5 here but 0 on line 3",
    );
    refused(&bad("1,,0,1,2,3,1,0,0,0"), Some(4), "body name is empty");
    refused(
        &bad("-1,hand,0,1,2,3,1,0,0,0"),
        Some(4),
        "not a whole number",
    );
    refused(&bad("1,hand,0,1,2,3,1,0,0"), Some(4), "fields");
    let sweep = "joint,pose,body,angle_deg,travel_mm,x,y,z,qw,qx,qy,qz\n";
    refused(
        &format!("{sweep}0,0,hand,,,1,2,3,1,0,0,0\n"),
        Some(2),
        "joints are numbered 1",
    );
    refused(
        &format!("{sweep}1,0,hand,5,5,1,2,3,1,0,0,0\n"),
        Some(2),
        "both angle_deg and travel_mm",
    );
    refused(
        &format!("{sweep}1,0,hand,5,,1,2,3,1,0,0,0\n1,0,probe,6,,1,2,3,1,0,0,0\n"),
        Some(3),
        "commanded value 6 deg here but 5 deg on line 2",
    );
}

/// A Motive rigid body's own markers (where its solve puts them), in the body frame, frame
/// after frame: they stay put only if the pose is read with Motive's convention.
fn rigid_markers_stay_in_the_body_frame(file: &str, body_markers: &[&str]) {
    let Some(path) = common::shared_data_or_skip(&format!("mocap/{file}")) else {
        return;
    };
    let track = read_motive_rigid_bodies(&path).expect("the export's rigid bodies");
    assert_eq!(track.body_names.len(), 1, "{:?}", track.body_names);
    // The reference's points, by frame: the first of each name (the rigid body's marker, where
    // a measured marker has the same name).
    let reference =
        std::fs::read_to_string(format!("{}.frames.csv", path.display())).expect("reference");
    let mut by_frame: std::collections::HashMap<(u64, String), Vector3<f64>> = Default::default();
    for line in reference.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if f[3..6].iter().any(|v| v.is_empty()) {
            continue;
        }
        let key = (f[0].parse().expect("frame"), f[2].to_string());
        let p = Vector3::new(
            f[3].parse().unwrap(),
            f[4].parse().unwrap(),
            f[5].parse().unwrap(),
        );
        by_frame.entry(key).or_insert(p);
    }
    let mut first: Vec<Option<Vector3<f64>>> = vec![None; body_markers.len()];
    let (mut frames, mut worst) = (0, 0.0f64);
    for frame in &track.frames {
        let Some(pose) = frame.bodies[0] else {
            continue;
        };
        frames += 1;
        for (k, name) in body_markers.iter().enumerate() {
            let Some(m) = by_frame.get(&(frame.frame, name.to_string())) else {
                continue;
            };
            let local = pose.inverse_transform_vector(&(m - pose.translation.vector));
            let start = *first[k].get_or_insert(local);
            worst = worst.max((local - start).norm());
        }
    }
    eprintln!(
        "{file}: {frames} frames with the body, its markers within {worst:.4} mm in its frame"
    );
    assert!(frames > 100 && worst < 0.01, "{frames} frames, {worst} mm");
}

#[test]
fn motive_rigid_bodies_are_read_with_their_markers_fixed_in_them() {
    rigid_markers_stay_in_the_body_frame(
        "motive_v1.21_rigidbody_markers_m.csv",
        &["Rigid Body 1_1", "Rigid Body 1_2", "Rigid Body 1_3"],
    );
    rigid_markers_stay_in_the_body_frame(
        "motive_v1.23_m2x_rigidbody_markers_m_crlf.csv",
        &[
            "ernesto_body:Marker1",
            "ernesto_body:Marker2",
            "ernesto_body:Marker3",
            "ernesto_body:Marker4",
        ],
    );
}
