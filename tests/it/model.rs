//! The bundled URDF and the nominal DH table derived from it.

use std::path::{Path, PathBuf};

use crate::common;

use axiscal::geometry::Line;
use axiscal::robot::dh::{DhOptions, dh_from_axes};
use axiscal::robot::{Chain, aid810, load_urdf};
use common::repo;
use nalgebra::{Isometry3, Vector3};

fn aid810() -> PathBuf {
    repo("models/motoman_aid810.urdf")
}

#[test]
fn the_aid810_urdf_gives_the_papers_table_1() {
    let model = load_urdf(&aid810()).expect("the bundled model loads");
    let names = common::joint_names(&model);
    assert_eq!(
        names,
        [
            "joint_1", "joint_2", "joint_3", "joint_4", "joint_5", "joint_6"
        ]
    );
    let rows = dh_from_axes(
        &model.chain.axes(&[]),
        None,
        Some(Vector3::zeros()),
        &[],
        &DhOptions::default(),
    );
    // Table 1: a = 0, 670, 0, 0, 0; alpha = 90, 0, 90, 90, 90. b1 = 785 from the base origin;
    // b2 is undefined (axes 2 and 3 are parallel); b3 = 0 from Hayati's plane; b4 = 950, b5 = 90.
    let a = [0.0, 670.0, 0.0, 0.0, 0.0];
    let alpha = [90.0, 0.0, 90.0, 90.0, 90.0];
    let b = [Some(785.0), None, Some(0.0), Some(950.0), Some(90.0)];
    assert_eq!(rows.len(), 5);
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row.joint, i as u32 + 1);
        assert!((row.a_mm.expect("a") - a[i]).abs() < 1e-9, "{row:?}");
        assert!(
            (row.alpha_deg.expect("alpha") - alpha[i]).abs() < 1e-9,
            "{row:?}"
        );
        match (row.b_mm, b[i]) {
            (Some(got), Some(want)) => assert!((got - want).abs() < 1e-9, "{row:?}"),
            (None, None) => assert!(row.beta_deg.expect("beta for parallel axes").abs() < 1e-9),
            other => panic!("joint {}: b {other:?}", row.joint),
        }
    }
}

#[test]
fn the_urdf_chain_matches_the_dh_chain_at_any_configuration() {
    // The simulator's robot has the URDF's theta offsets; with the nominal wrist the axes agree.
    let model = load_urdf(&aid810()).expect("loads");
    let nominal = Chain::from_dh(&aid810::nominal());
    for q in [
        [0.0; 6],
        [10.0, -20.0, 35.0, 50.0, -60.0, 70.0],
        [170.0, 90.0, -100.0, -45.0, 120.0, 5.0],
    ] {
        let from_urdf = model.chain.axes(&q);
        let from_dh = nominal.axes(&q);
        for ((j, u), (k, d)) in from_urdf.iter().zip(&from_dh) {
            assert_eq!(j, k);
            assert!(
                (u.direction - d.direction).norm() < 1e-12,
                "joint {j} at {q:?}"
            );
            assert!((u.point - d.point).norm() < 1e-9, "joint {j} at {q:?}");
        }
    }
}

fn load_text(text: &str) -> String {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("robot.urdf");
    std::fs::write(&path, text).expect("write");
    load_urdf(&path).expect_err("the model is bad").to_string()
}

#[test]
fn bad_urdf_files_are_clear_errors() {
    let message = load_text("this is not xml");
    assert!(message.contains("not a valid URDF"), "{message}");
    let message = load_text(r#"<robot name="r"><link name="a"/><link name="b"/></robot>"#);
    assert!(message.contains("2 root links"), "{message}");
    let message = load_text(
        r#"<robot name="r"><link name="a"/><link name="b"/>
           <joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint></robot>"#,
    );
    assert!(message.contains("no revolute joint"), "{message}");
    let message = load_text(
        r#"<robot name="r"><link name="a"/><link name="b"/>
           <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 0"/>
           <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#,
    );
    assert!(message.contains("zero axis"), "{message}");
    let missing = load_urdf(Path::new("/nonexistent.urdf"))
        .expect_err("missing")
        .to_string();
    assert!(missing.contains("cannot read"), "{missing}");
}

#[test]
fn the_base_frame_fit_recovers_a_known_transform() {
    use axiscal::robot::fit_base_to_measurement;
    use nalgebra::{Translation3, UnitQuaternion};
    let model = load_urdf(&aid810()).expect("loads");
    let home = [0.0, 0.0, 0.0, 0.0, 30.0, 0.0];
    let truth = Isometry3::from_parts(
        Translation3::new(-700.0, 300.0, -1200.0),
        UnitQuaternion::from_euler_angles(0.1, -0.2, 0.4),
    );
    let pairs: Vec<_> = model
        .chain
        .axes(&home)
        .into_iter()
        .filter(|(j, _)| *j >= 3)
        .map(|(j, nominal)| {
            let measured = Line::new(
                (truth * nalgebra::Point3::from(nominal.point)).coords
                    + truth.rotation * nominal.direction * 37.0,
                truth.rotation * nominal.direction,
            );
            (j, nominal, measured)
        })
        .collect();
    let fit = fit_base_to_measurement(&pairs)
        .expect("converges")
        .expect("four wrist axes fix the frame");
    let error = fit.base_to_measurement.inverse() * truth;
    assert!(error.translation.vector.norm() < 1e-9, "{error}");
    assert!(error.rotation.angle() < 1e-12);
    for (_, angle, distance) in fit.residuals {
        assert!(angle < 1e-9 && distance < 1e-9);
    }
    assert!(
        fit_base_to_measurement(&pairs[..1]) == Ok(None),
        "one axis cannot fix a frame"
    );
}

#[test]
fn the_calibration_cube_is_21_inches_with_the_frame_on_its_edges() {
    let text = std::fs::read_to_string(repo("models/calibration_cube.urdf")).expect("bundled");
    let cube = urdf_rs::read_from_string(&text).expect("urdf-rs reads it");
    assert_eq!(cube.links.len(), 1);
    assert_eq!(cube.links[0].name, "measurement_frame");
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut edges = 0;
    for visual in &cube.links[0].visual {
        if let urdf_rs::Geometry::Box { size } = &visual.geometry {
            edges += 1;
            for axis in 0..3 {
                lo[axis] = lo[axis].min(visual.origin.xyz[axis]);
                hi[axis] = hi[axis].max(visual.origin.xyz[axis]);
                // Each bar runs along one axis over the full side.
                assert!(size[axis] == 0.02 || (size[axis] - 0.5534).abs() < 1e-12);
            }
        }
    }
    assert_eq!(edges, 12);
    for axis in 0..3 {
        // Bar centres reach from the corner at the origin to the far corner, 533.4 mm away.
        assert!(
            lo[axis].abs() < 1e-12 && (hi[axis] - 0.5334).abs() < 1e-12,
            "axis {axis}"
        );
    }
}

/// Axes measured at one configuration, moved by the product of exponentials, land where the
/// model's own forward kinematics puts them: exact for the nominal axes, whatever the angles.
#[test]
fn measured_axes_follow_the_joints_like_the_forward_kinematics() {
    let model = load_urdf(&aid810()).expect("the bundled model loads");
    let home = [5.0, -20.0, 30.0, 10.0, -40.0, 15.0];
    // Joints 3 to 6 "measured" (here: nominal), 1 and 2 taken from the model.
    let measured: Vec<_> = model.chain.axes(&home).into_iter().skip(2).collect();
    for q in [
        [5.0, -20.0, 30.0, 10.0, -40.0, 15.0],
        [35.0, 10.0, -60.0, 90.0, 25.0, -170.0],
        [-120.0, 45.0, 0.0, -30.0, 80.0, 5.0],
    ] {
        let moved = model.chain.moved_axes(&home, &q, &measured);
        let truth = model.chain.axes(&q);
        for (joint, line) in &moved {
            let (_, expected) = truth.iter().find(|(j, _)| j == joint).expect("joint");
            assert!(
                (line.direction - expected.direction).norm() < 1e-12,
                "joint {joint} direction at {q:?}"
            );
            // The same line: the moved point lies on the model's axis.
            let offset = line.point - expected.point;
            let off_axis = offset - expected.direction * offset.dot(&expected.direction);
            assert!(off_axis.norm() < 1e-9, "joint {joint} point at {q:?}");
        }
    }
}
