//! The real calibration data sets of `../shared/data/` read by axiscal, each through the
//! conversion `docs/datasets.md` gives (the layouts are the publishers' own), and each
//! checked against its independent reference: the published "registration only" errors of
//! FIGAROH for TIAGo (3.37 / 4.87 mm) and UR10 (3.46 mm), the line and circle fits of the
//! SScanSS table (11-18 um RMS) and the laser tracker's own base frame.

use crate::common;

use std::path::Path;

use axiscal::io::measurements::{parse_measurements, parse_validation};
use axiscal::io::poses::{parse_poses, poses_csv};
use axiscal::robot::{JointKind, load_urdf, register_point};
use axiscal::solver::{Estimator, MlOptions, SolveOptions, solve};
use common::shared_data_or_skip;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// A comma-separated file with a header, as (header, rows of fields).
fn read_table(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).expect("the data set's file");
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header = lines
        .next()
        .expect("a header")
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    (header, rows)
}

fn column(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("column {name}"))
}

fn number(text: &str) -> f64 {
    text.trim().parse().expect("a number")
}

const TIAGO_JOINTS: [&str; 8] = [
    "torso_lift_joint",
    "arm_1_joint",
    "arm_2_joint",
    "arm_3_joint",
    "arm_4_joint",
    "arm_5_joint",
    "arm_6_joint",
    "arm_7_joint",
];

/// FIGAROH's static-posture CSV (points x1..z4 and joints in metres and radians) as axiscal's
/// validation file: `pose,marker,q1_mm,q2_deg..q8_deg,x,y,z`, millimetres and degrees.
fn tiago_validation_csv(path: &Path) -> String {
    let (header, rows) = read_table(path);
    let joints: Vec<usize> = TIAGO_JOINTS.iter().map(|j| column(&header, j)).collect();
    let mut out = String::from("pose,marker,q1_mm");
    for j in 2..=8 {
        out += &format!(",q{j}_deg");
    }
    out += ",x,y,z\n";
    for (pose, row) in rows.iter().enumerate() {
        let q: Vec<String> = joints
            .iter()
            .enumerate()
            .map(|(i, &c)| {
                let v = number(&row[c]);
                if i == 0 { v * 1000.0 } else { v.to_degrees() }.to_string()
            })
            .collect();
        for point in 1..=4 {
            let xyz: Vec<String> = ["x", "y", "z"]
                .iter()
                .map(|a| {
                    (number(&row[column(&header, &format!("{a}{point}"))]) * 1000.0).to_string()
                })
                .collect();
            out += &format!("{pose},P{point},{},{}\n", q.join(","), xyz.join(","));
        }
    }
    out
}

#[test]
fn tiago_registered_on_one_day_predicts_the_other_as_published() {
    let Some(folder) = shared_data_or_skip("calibration/tiago-qualisys-figaroh") else {
        return;
    };
    let model = load_urdf(&folder.join("tiago_48_schunk.urdf"))
        .expect("the nominal URDF")
        .with_tip("arm_7_link")
        .expect("the arm's last link");
    let kinds: Vec<JointKind> = model.chain.joints().iter().map(|j| j.kind).collect();
    assert_eq!(kinds[0], JointKind::Prismatic);
    assert_eq!(model.chain.joints()[0].name, "torso_lift_joint");
    assert_eq!(model.chain.len(), 8);
    let day = |file: &str| {
        let path = folder.join(file);
        let data = parse_validation(tiago_validation_csv(&path).as_bytes(), &path)
            .expect("the converted file reads");
        assert_eq!(data.kinds, kinds, "the file's joints are the chain's");
        // Point 1, the one the published protocol scores.
        let p1 = data
            .marker_names
            .iter()
            .position(|m| m == "P1")
            .expect("P1");
        let configurations: Vec<Vec<f64>> = data.poses.iter().map(|p| p.q_deg.clone()).collect();
        let points: Vec<Vector3<f64>> = data
            .poses
            .iter()
            .map(|p| p.markers[p1].as_ref().expect("every point seen").position)
            .collect();
        (configurations, points)
    };
    let (train_q, train_p) = day("qualisys_2021-11-30_static_postures.csv");
    let (other_q, other_p) = day("qualisys_2021-11-26_static_postures.csv");
    assert_eq!((train_q.len(), other_q.len()), (37, 62));
    let fit = register_point(&model.chain, "arm_7_link", &train_q, &train_p).expect("registers");
    let other = fit
        .rms_mm_on(&model.chain, "arm_7_link", &other_q, &other_p)
        .expect("predicts");
    eprintln!(
        "TIAGo, nominal model registered on 11-30: {:.4} mm there, {:.4} mm on 11-26",
        fit.rms_mm, other
    );
    // FIGAROH's published registration-only baseline, to its printed digits.
    assert_eq!(format!("{:.2} / {other:.2}", fit.rms_mm), "3.37 / 4.87");
}

/// Roll, pitch and yaw (rad) as FIGAROH's UR10 file gives them: R = Rz(yaw) Ry(pitch) Rx(roll).
fn rpy(roll: f64, pitch: f64, yaw: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(roll, pitch, yaw)
}

const UR10_JOINTS: [&str; 6] = [
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
];

/// FIGAROH's UR10 file (camera position in m, roll-pitch-yaw in rad, joints in rad) as
/// axiscal's pose file.
fn ur10_pose_csv(path: &Path) -> String {
    let (header, rows) = read_table(path);
    let mut out =
        String::from("pose,body,q1_deg,q2_deg,q3_deg,q4_deg,q5_deg,q6_deg,x,y,z,qw,qx,qy,qz\n");
    for (pose, row) in rows.iter().enumerate() {
        let get = |name: &str| number(&row[column(&header, name)]);
        let q: Vec<String> = UR10_JOINTS
            .iter()
            .map(|j| get(j).to_degrees().to_string())
            .collect();
        let r = rpy(get("phix1"), get("phiy1"), get("phiz1"));
        out += &format!(
            "{pose},camera,{},{},{},{},{},{},{},{}\n",
            q.join(","),
            get("x1") * 1000.0,
            get("y1") * 1000.0,
            get("z1") * 1000.0,
            r.w,
            r.i,
            r.j,
            r.k
        );
    }
    out
}

#[test]
fn ur10_camera_poses_register_to_the_published_error() {
    let Some(folder) = shared_data_or_skip("calibration/ur10-figaroh") else {
        return;
    };
    let path = folder.join("calibration.csv");
    let file = parse_poses(ur10_pose_csv(&path).as_bytes(), &path).expect("the pose file reads");
    assert_eq!(file.poses.len(), 23);
    // Written and read back, the poses are the same (the quaternions normalised again, to
    // the last bit).
    let again = parse_poses(poses_csv(&file, "").as_bytes(), &path).expect("reads back");
    for (a, b) in again.poses.iter().zip(&file.poses) {
        assert_eq!(a.q, b.q);
        let (a, b) = (a.bodies[0].as_ref().unwrap(), b.bodies[0].as_ref().unwrap());
        assert_eq!(a.pose.translation, b.pose.translation);
        assert!(a.pose.rotation.angle_to(&b.pose.rotation) < 1e-15);
    }
    let model = load_urdf(&folder.join("ur10_robot.urdf")).expect("the nominal URDF");
    assert_eq!(model.chain.len(), 6);
    let configurations: Vec<Vec<f64>> = file.poses.iter().map(|p| p.q.clone()).collect();
    let camera: Vec<_> = file
        .poses
        .iter()
        .map(|p| p.bodies[0].as_ref().expect("seen").pose)
        .collect();
    let points: Vec<Vector3<f64>> = camera.iter().map(|c| c.translation.vector).collect();
    let fit =
        register_point(&model.chain, "wrist_3_link", &configurations, &points).expect("registers");
    eprintln!("UR10, nominal model registered: {:.4} mm", fit.rms_mm);
    assert_eq!(format!("{:.2}", fit.rms_mm), "3.46");
    // The orientations: each step's measured rotation against the nominal model's, 0.36 deg
    // apart on average (SOURCE.md), which only the right quaternion convention gives.
    let flange: Vec<_> = configurations
        .iter()
        .map(|q| {
            model
                .chain
                .link_pose("wrist_3_link", q)
                .expect("a link")
                .rotation
        })
        .collect();
    let steps = camera.len() - 1;
    let mismatch: f64 = (0..steps)
        .map(|i| {
            let measured = camera[i].rotation.angle_to(&camera[i + 1].rotation);
            let nominal = flange[i].angle_to(&flange[i + 1]);
            (measured - nominal).abs().to_degrees()
        })
        .sum::<f64>()
        / steps as f64;
    eprintln!("UR10, relative rotation mismatch {mismatch:.4} deg mean");
    assert_eq!(format!("{mismatch:.2}"), "0.36");
}

/// SScanSS's table file (joint, X, Y, Z, offset, type, default) as axiscal's configuration
/// file: every row's full joint vector, the swept joint at its offset and the others at
/// their default.
fn sscanss_validation_csv(path: &Path) -> (String, Vec<usize>) {
    let text = std::fs::read_to_string(path).expect("table.txt");
    let rows: Vec<Vec<&str>> = text
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split_whitespace().collect())
        .collect();
    let joints = rows
        .iter()
        .map(|r| r[0].parse::<usize>().expect("a joint"))
        .max()
        .expect("rows");
    let kind = |j: usize| {
        rows.iter()
            .find(|r| r[0] == j.to_string())
            .map(|r| {
                if r[5] == "prismatic" {
                    JointKind::Prismatic
                } else {
                    JointKind::Revolute
                }
            })
            .expect("the joint's rows")
    };
    let default = |j: usize| number(rows.iter().find(|r| r[0] == j.to_string()).expect("rows")[6]);
    let mut out = String::from("pose,marker");
    for j in 1..=joints {
        out += &format!(",{}", kind(j).column(j));
    }
    out += ",x,y,z\n";
    let mut swept = Vec::new();
    for (pose, r) in rows.iter().enumerate() {
        let moving: usize = r[0].parse().expect("a joint");
        swept.push(moving);
        let q: Vec<String> = (1..=joints)
            .map(|j| {
                if j == moving {
                    number(r[4])
                } else {
                    default(j)
                }
                .to_string()
            })
            .collect();
        out += &format!("{pose},target,{},{},{},{}\n", q.join(","), r[1], r[2], r[3]);
    }
    (out, swept)
}

/// The RMS distance of `points` from their best line.
fn line_rms(points: &[Vector3<f64>]) -> f64 {
    let n = points.len() as f64;
    let c = points.iter().sum::<Vector3<f64>>() / n;
    let scatter: Matrix3<f64> = points.iter().map(|p| (p - c) * (p - c).transpose()).sum();
    let eigen = scatter.symmetric_eigen();
    let mut values: Vec<f64> = eigen.eigenvalues.iter().copied().collect();
    values.sort_by(f64::total_cmp);
    ((values[0] + values[1]) / n).sqrt()
}

/// The radius and RMS residual of `points`' best circle (plane by SVD, then the algebraic
/// circle in it, as the data set's own check does).
fn circle_fit(points: &[Vector3<f64>]) -> (f64, f64) {
    let n = points.len() as f64;
    let c = points.iter().sum::<Vector3<f64>>() / n;
    let scatter: Matrix3<f64> = points.iter().map(|p| (p - c) * (p - c).transpose()).sum();
    let eigen = scatter.symmetric_eigen();
    let mut order: Vec<usize> = (0..3).collect();
    order.sort_by(|&a, &b| eigen.eigenvalues[b].total_cmp(&eigen.eigenvalues[a]));
    let axis = |k: usize| eigen.eigenvectors.column(order[k]).into_owned();
    let (e1, e2, normal) = (axis(0), axis(1), axis(2));
    let local: Vec<(f64, f64, f64)> = points
        .iter()
        .map(|p| ((p - c).dot(&e1), (p - c).dot(&e2), (p - c).dot(&normal)))
        .collect();
    let a = nalgebra::DMatrix::from_fn(points.len(), 3, |i, k| match k {
        0 => 2.0 * local[i].0,
        1 => 2.0 * local[i].1,
        _ => 1.0,
    });
    let b =
        nalgebra::DVector::from_fn(points.len(), |i, _| local[i].0.powi(2) + local[i].1.powi(2));
    let s = a.svd(true, true).solve(&b, 1e-12).expect("solvable");
    let r = (s[2] + s[0] * s[0] + s[1] * s[1]).sqrt();
    let squares: f64 = local
        .iter()
        .map(|(x, y, z)| ((x - s[0]).hypot(y - s[1]) - r).powi(2) + z * z)
        .sum();
    (r, (squares / n).sqrt())
}

#[test]
fn the_sscanss_table_sweeps_fit_lines_and_a_circle_to_the_stated_microns() {
    let Some(folder) = shared_data_or_skip("calibration/sscanss-table-cpa") else {
        return;
    };
    let path = folder.join("table.txt");
    let (csv, swept) = sscanss_validation_csv(&path);
    let data = parse_validation(csv.as_bytes(), &path).expect("the converted file reads");
    assert_eq!(
        data.kinds,
        [
            JointKind::Prismatic,
            JointKind::Revolute,
            JointKind::Prismatic,
            JointKind::Prismatic
        ]
    );
    assert_eq!(data.poses.len(), 44);
    let mut fits = Vec::new();
    for joint in 1..=4 {
        let points: Vec<Vector3<f64>> = data
            .poses
            .iter()
            .zip(&swept)
            .filter(|(_, s)| **s == joint)
            .map(|(p, _)| p.markers[0].as_ref().expect("seen").position)
            .collect();
        assert_eq!(points.len(), 11);
        let rms = if data.kinds[joint - 1] == JointKind::Revolute {
            let (r, rms) = circle_fit(&points);
            assert_eq!(format!("{r:.3}"), "53.606", "the rotation stage's radius");
            rms
        } else {
            line_rms(&points)
        };
        fits.push(rms * 1000.0);
    }
    eprintln!("SScanSS table, fit RMS per joint (um): {fits:.1?}");
    // SOURCE.md: lines 0.011-0.016 mm, the circle 0.018 mm.
    for (joint, rms_um) in fits.iter().enumerate() {
        assert!(
            (10.5..18.5).contains(rms_um),
            "joint {}: {rms_um} um",
            joint + 1
        );
    }
    assert_eq!(format!("{:.0}", fits[1]), "18");
}

/// The laser tracker's file (3 reflectors' positions, mm, then 12 controller values, the last
/// 6 of them joints 1-6 in degrees; 6 rows per joint, turned one at a time) as axiscal's
/// measurement file.
fn tracker_measurement_csv(path: &Path) -> String {
    let text = std::fs::read_to_string(path).expect("N1N2N3Jval.csv");
    let mut out = String::from("joint,pose,marker,angle_deg,x,y,z\n");
    for (row, line) in text.lines().filter(|l| !l.trim().is_empty()).enumerate() {
        let v: Vec<f64> = line.split_whitespace().map(number).collect();
        assert_eq!(v.len(), 21, "row {row}");
        let (joint, pose) = (row / 6 + 1, row % 6);
        let angle = v[15 + joint - 1];
        for smr in 0..3 {
            out += &format!(
                "{joint},{pose},SMR{},{angle},{},{},{}\n",
                smr + 1,
                v[3 * smr],
                v[3 * smr + 1],
                v[3 * smr + 2]
            );
        }
    }
    out
}

#[test]
fn the_laser_tracker_sweeps_solve_with_joint_one_on_the_robots_base_axis() {
    let Some(folder) = shared_data_or_skip("lasertracker") else {
        return;
    };
    let path = folder.join("N1N2N3Jval.csv");
    let measurements =
        parse_measurements(tracker_measurement_csv(&path).as_bytes(), &path).expect("reads");
    assert_eq!(measurements.joints.len(), 6);
    assert_eq!(measurements.marker_names, ["SMR1", "SMR2", "SMR3"]);
    let axes = solve(
        &measurements,
        Estimator::MaximumLikelihood(MlOptions::default()),
        &SolveOptions::default(),
    )
    .expect("every joint solves");
    // The publishers' tracker-to-robot transform: its rotation's z column is the robot base's
    // z axis in the tracker frame, which joint 1 turns about.
    let text = std::fs::read_to_string(folder.join("TransTractoWorld0.csv")).expect("frame");
    let m: Vec<Vec<f64>> = text
        .lines()
        .map(|l| l.split_whitespace().map(number).collect())
        .collect();
    let base_z = Vector3::new(m[0][2], m[1][2], m[2][2]);
    let direction = axes[0].direction * axes[0].direction.dot(&base_z).signum();
    let angle_deg = direction.angle(&base_z).to_degrees();
    // Joint 1 is 0.45 deg from the tracker's own z axis: the reference tells them apart.
    let from_tracker_z = direction.angle(&Vector3::z()).to_degrees();
    let noise: Vec<f64> = axes.iter().map(|a| a.distance_noise_mm).collect();
    eprintln!(
        "laser tracker: joint 1 is {angle_deg:.4} deg from the base z axis, {from_tracker_z:.4} deg from the tracker's; distance noise per joint {noise:.4?} mm"
    );
    assert!(
        angle_deg < 0.15 && from_tracker_z > 0.3,
        "{angle_deg} deg, {from_tracker_z} deg"
    );
}
