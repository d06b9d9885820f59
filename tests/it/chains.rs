//! Any serial chain: prismatic joints in the one forward kinematics, the chain chosen in a
//! tree by its tip, the markers on any link, and a nominal model registered to points. Every
//! case is noise-free and checked against the pose composed by hand, to 1e-9.

use std::path::Path;

use axiscal::io::measurements::parse_validation;
use axiscal::robot::{Chain, JointKind, RobotModel, parse_urdf, register_point};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// A torso that lifts, an arm of three revolute joints ending in a sliding finger, and a
/// head of two revolute joints on the torso: a tree, as TIAGo or PR2 are.
const TREE: &str = r#"<?xml version="1.0"?>
<robot name="tree">
  <link name="base"/><link name="torso"/><link name="upper"/><link name="fore"/>
  <link name="wrist"/><link name="tool"/><link name="finger"/>
  <link name="head"/><link name="camera"/>
  <joint name="lift" type="prismatic">
    <parent link="base"/><child link="torso"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="0" upper="0.35" effort="1" velocity="1"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <parent link="torso"/><child link="upper"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="wrist" type="continuous">
    <parent link="fore"/><child link="wrist"/>
    <origin xyz="0.15 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="wrist"/><child link="tool"/>
    <origin xyz="0 0.02 0.08" rpy="0 0 0"/>
  </joint>
  <joint name="finger" type="prismatic">
    <parent link="tool"/><child link="finger"/>
    <origin xyz="0 0 0.01" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="1" velocity="1"/>
  </joint>
  <joint name="head_pan" type="revolute">
    <parent link="torso"/><child link="head"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="head_tilt" type="revolute">
    <parent link="head"/><child link="camera"/>
    <origin xyz="0.05 0 0.1" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
"#;

fn tree() -> RobotModel {
    parse_urdf(TREE, Path::new("tree.urdf")).expect("the tree is a URDF")
}

fn names(chain: &Chain) -> Vec<(&str, JointKind)> {
    chain
        .joints()
        .iter()
        .map(|j| (j.name.as_str(), j.kind))
        .collect()
}

fn shift(x: f64, y: f64, z: f64) -> Isometry3<f64> {
    Translation3::new(x, y, z).into()
}

fn turn(axis: Vector3<f64>, deg: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(axis), deg.to_radians()),
    )
}

fn assert_same(a: &Isometry3<f64>, b: &Isometry3<f64>, what: &str) {
    let d = (a.translation.vector - b.translation.vector).norm();
    let r = a.rotation.angle_to(&b.rotation);
    assert!(d < 1e-9 && r < 1e-12, "{what}: {d} mm, {r} rad apart");
}

/// The arm's links at (lift, shoulder, elbow, wrist), composed by hand.
fn by_hand(q: [f64; 4]) -> [(&'static str, Isometry3<f64>); 4] {
    let [lift, shoulder, elbow, wrist] = q;
    let torso = shift(0.0, 0.0, 500.0 + lift);
    let upper = torso * shift(100.0, 0.0, 0.0) * turn(Vector3::z(), shoulder);
    let fore = upper * shift(0.0, 0.0, 300.0) * turn(Vector3::y(), elbow);
    let tool = fore * shift(150.0, 0.0, 0.0) * turn(Vector3::x(), wrist) * shift(0.0, 20.0, 80.0);
    [
        ("torso", torso),
        ("upper", upper),
        ("fore", fore),
        ("tool", tool),
    ]
}

#[test]
fn a_prismatic_joint_moves_the_chain_along_its_axis_by_its_travel_in_mm() {
    let model = tree();
    // By default: the path with the most revolute joints, ending at the last of them (the
    // sliding finger after it is not part of the chain), with the lifting torso on the way.
    assert_eq!(
        names(&model.chain),
        [
            ("lift", JointKind::Prismatic),
            ("shoulder", JointKind::Revolute),
            ("elbow", JointKind::Revolute),
            ("wrist", JointKind::Revolute),
        ]
    );
    for q in [
        [0.0; 4],
        [120.0, 30.0, -40.0, 25.0],
        [-35.5, -170.0, 95.0, 400.0],
    ] {
        let poses = model.chain.poses(&q);
        for (link, expected) in by_hand(q) {
            assert_same(&poses.get(link).expect("a link"), &expected, link);
        }
        // The finger, off the chain, stays at zero travel.
        let finger = by_hand(q)[3].1 * shift(0.0, 0.0, 10.0);
        assert_same(&poses.get("finger").expect("finger"), &finger, "finger");
    }
    // Limits: the lift's in mm, the continuous wrist's a full circle.
    let limits = model.limits_deg();
    assert!((limits[0].0 - 0.0).abs() < 1e-12 && (limits[0].1 - 350.0).abs() < 1e-9);
    assert_eq!(limits[3], (-180.0, 180.0));
    assert!((limits[1].1 - 2f64.to_degrees()).abs() < 1e-12);
}

#[test]
fn the_tip_picks_the_chain_in_a_tree() {
    let head = tree().with_tip("camera").expect("the camera is a link");
    assert_eq!(
        names(&head.chain),
        [
            ("lift", JointKind::Prismatic),
            ("head_pan", JointKind::Revolute),
            ("head_tilt", JointKind::Revolute),
        ]
    );
    let q = [80.0, 20.0, -15.0];
    let expected = shift(0.0, 0.0, 580.0)
        * shift(0.0, 0.0, 400.0)
        * turn(Vector3::z(), 20.0)
        * shift(50.0, 0.0, 100.0)
        * turn(Vector3::y(), -15.0);
    assert_same(&head.chain.tip_pose(&q), &expected, "camera");
    // The arm to its finger: five joints, the last one sliding.
    let finger = tree().with_tip("finger").expect("the finger is a link");
    assert_eq!(finger.chain.len(), 5);
    assert_eq!(finger.chain.joints()[4].kind, JointKind::Prismatic);
    let q = [10.0, 30.0, -40.0, 25.0, 12.5];
    let expected =
        by_hand([10.0, 30.0, -40.0, 25.0])[3].1 * shift(0.0, 0.0, 10.0) * shift(0.0, 12.5, 0.0);
    assert_same(&finger.chain.tip_pose(&q), &expected, "finger");
    // A link that is not there is named, with the ones that are.
    let error = tree()
        .with_tip("hand")
        .expect_err("no such link")
        .to_string();
    assert!(
        error.contains("no link 'hand'") && error.contains("camera"),
        "{error}"
    );
    let error = tree()
        .with_tip("base")
        .expect_err("no joint moves the root")
        .to_string();
    assert!(error.contains("no revolute or prismatic joint"), "{error}");
}

#[test]
fn markers_on_any_link_move_with_the_joints_before_it() {
    let model = tree();
    let chain = &model.chain;
    let moving: Vec<Option<usize>> = [
        "base", "torso", "upper", "fore", "tool", "finger", "camera", "elbow",
    ]
    .iter()
    .map(|l| chain.joints_moving(l))
    .collect();
    assert_eq!(
        moving,
        [
            Some(0),
            Some(1),
            Some(2),
            Some(3),
            Some(4),
            Some(4),
            Some(1),
            None
        ]
    );
    assert_eq!(model.mount_joints("fore").expect("a link"), 3);
    let error = model
        .mount_joints("elbow")
        .expect_err("a joint, not a link")
        .to_string();
    assert!(
        error.contains("no link 'elbow'") && error.contains("--mount"),
        "{error}"
    );
    // With the nominal axes as the measured ones, the product of exponentials from home is
    // the forward kinematics, for every mount, prismatic travel included.
    let home = [40.0, 10.0, -20.0, 5.0];
    let axes = chain.axes(&home);
    for q in [[140.0, 10.0, -20.0, 5.0], [-60.0, 75.0, 30.0, -120.0]] {
        for link in ["torso", "upper", "fore", "tool", "camera"] {
            let motion = chain.mount_motion(link, &home, &q, &axes).expect("a link");
            let expected = chain.link_pose(link, &q).unwrap()
                * chain.link_pose(link, &home).unwrap().inverse();
            assert_same(&motion, &expected, link);
        }
        assert_same(
            &chain.tip_motion(&home, &q, &axes),
            &chain.mount_motion("tool", &home, &q, &axes).unwrap(),
            "tip",
        );
        for ((_, moved), (_, at_q)) in chain
            .moved_axes(&home, &q, &axes)
            .iter()
            .zip(chain.axes(&q))
        {
            assert!((moved.direction - at_q.direction).norm() < 1e-12);
            assert!((moved.nearest_point(&at_q.point) - at_q.point).norm() < 1e-9);
        }
    }
    assert!(chain.mount_motion("elbow", &home, &home, &axes).is_none());
}

#[test]
fn a_table_of_linear_stages_and_one_rotation_is_a_chain_to_its_last_stage() {
    // SScanSS's positioning table: a z stage, a rotation stage, then y and x stages.
    let stage = |name: &str, kind: &str, parent: &str, child: &str, axis: &str| {
        format!(
            r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>
               <origin xyz="0 0 0.01" rpy="0 0 0"/><axis xyz="{axis}"/>
               <limit lower="-0.5" upper="0.5" effort="1" velocity="1"/></joint>"#
        )
    };
    let text = format!(
        r#"<robot name="table"><link name="floor"/><link name="z"/><link name="turn"/><link name="y"/><link name="x"/>{}{}{}{}</robot>"#,
        stage("z_stage", "prismatic", "floor", "z", "0 0 1"),
        stage("rotation", "revolute", "z", "turn", "0 0 1"),
        stage("y_stage", "prismatic", "turn", "y", "0 1 0"),
        stage("x_stage", "prismatic", "y", "x", "1 0 0"),
    );
    let model = parse_urdf(&text, Path::new("table.urdf")).expect("a URDF");
    // Without a tip the chain ends at the last revolute joint, as a gripper's fingers would.
    assert_eq!(model.chain.len(), 2);
    let table = model.with_tip("x").expect("the x stage");
    assert_eq!(
        names(&table.chain)
            .iter()
            .map(|(_, k)| *k)
            .collect::<Vec<_>>(),
        [
            JointKind::Prismatic,
            JointKind::Revolute,
            JointKind::Prismatic,
            JointKind::Prismatic
        ]
    );
    let q = [250.0, 90.0, 40.0, -30.0];
    // Up 10 + 250 + 10 + 10 + 10, turned a quarter, then y (now along -x) 40 and x (now along
    // y) -30.
    let expected = Vector3::new(-40.0, -30.0, 290.0);
    assert!((table.chain.tip_pose(&q).translation.vector - expected).norm() < 1e-9);
    // Only prismatic joints: the longest run of them.
    let gantry = format!(
        r#"<robot name="gantry"><link name="floor"/><link name="y"/><link name="x"/>{}{}</robot>"#,
        stage("y_stage", "prismatic", "floor", "y", "0 1 0"),
        stage("x_stage", "prismatic", "y", "x", "1 0 0"),
    );
    let gantry = parse_urdf(&gantry, Path::new("gantry.urdf")).expect("a URDF");
    assert_eq!(gantry.chain.len(), 2);
}

#[test]
fn the_validation_file_takes_a_prismatic_joint_in_mm() {
    let path = Path::new("configurations.csv");
    let data = parse_validation(
        b"pose,marker,q1_mm,q2_deg,x,y,z\n0,A,250.5,-30,1,2,3\n1,A,0,10,4,5,6\n",
        path,
    )
    .expect("a validation file");
    assert_eq!(data.kinds, [JointKind::Prismatic, JointKind::Revolute]);
    assert_eq!(data.poses[0].q_deg, [250.5, -30.0]);
    let refused = |text: &str, expected: &str| {
        let error = parse_validation(text.as_bytes(), path)
            .expect_err(text)
            .to_string();
        assert!(error.contains(expected), "{text}: {error}");
    };
    refused(
        "pose,marker,q1_mm,q1_deg,x,y,z\n",
        "both 'q1_mm' and 'q1_deg'",
    );
    refused("pose,marker,q1_mm,q3_deg,x,y,z\n", "no q2_deg (or q2_mm)");
    refused(
        "pose,marker,q1_mm,x,y,z\n0,A,2e9,1,2,3\n",
        "not a joint travel",
    );
    let error = parse_validation(b"pose,marker,q1_mm,x,y,z\n0,A,ten,1,2,3\n", path)
        .expect_err("not a number");
    let text = error.to_string();
    assert!(
        text.contains("configurations.csv:2")
            && text.contains("q1_mm")
            && text.contains("millimetres"),
        "{text}"
    );
}

#[test]
fn a_nominal_model_registered_to_exact_points_recovers_both_frames() {
    let model = tree();
    let chain = &model.chain;
    let base = Isometry3::from_parts(
        Translation3::new(1200.0, -340.0, 75.0),
        UnitQuaternion::from_euler_angles(0.1, -0.2, 2.4),
    );
    let tool = Vector3::new(12.0, -30.0, 45.0);
    let configurations: Vec<Vec<f64>> = (0..12)
        .map(|k| {
            let k = k as f64;
            vec![
                20.0 * k,
                170.0 * (0.7 * k).sin(),
                80.0 * (1.3 * k).cos(),
                33.0 * k - 150.0,
            ]
        })
        .collect();
    let points: Vec<Vector3<f64>> = configurations
        .iter()
        .map(|q| (base * chain.link_pose("tool", q).unwrap() * nalgebra::Point3::from(tool)).coords)
        .collect();
    let fit = register_point(chain, "tool", &configurations, &points).expect("registers");
    assert!(fit.rms_mm < 1e-9, "{}", fit.rms_mm);
    assert_same(&fit.base_to_measurement, &base, "base");
    assert!((fit.point_in_mount - tool).norm() < 1e-9);
    let predicted = fit
        .predict(chain, "tool", &configurations[3])
        .expect("a link");
    assert!((predicted - points[3]).norm() < 1e-9);
    let error = register_point(chain, "tool", &configurations[..2], &points[..2])
        .expect_err("two points")
        .to_string();
    assert!(error.contains("at least 3"), "{error}");
    let error = register_point(chain, "tool", &vec![vec![0.0; 3]; 3], &points[..3])
        .expect_err("three values for four joints")
        .to_string();
    assert!(
        error.contains("3 joint angles for a model with 4 joints"),
        "{error}"
    );
}

#[test]
fn a_file_whose_joint_units_are_not_the_models_is_named() {
    let model = tree();
    let kinds = [
        JointKind::Prismatic,
        JointKind::Revolute,
        JointKind::Revolute,
        JointKind::Revolute,
    ];
    assert!(model.chain.check_kinds(&kinds).is_ok());
    let error = model
        .chain
        .check_kinds(&[JointKind::Revolute; 4])
        .expect_err("the lift in degrees")
        .to_string();
    assert!(
        error.contains("q1_deg,q2_deg,q3_deg,q4_deg") && error.contains("q1_mm (lift)"),
        "{error}"
    );
    assert!(model.chain.check_kinds(&kinds[..3]).is_err());
}
