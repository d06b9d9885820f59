//! The calibrated URDF reproduces the measured axes and keeps everything else.

use crate::common;

use axiscal::calibration::calibrated_urdf;
use axiscal::calibration::{CalibrationOptions, Method, calibrate};
use axiscal::geometry::{Line, angle_between};
use axiscal::io::measurements::read_measurements;
use axiscal::robot::load_urdf;
use nalgebra::{Matrix4, Point3, Vector3};

use common::repo as root;

#[test]
fn the_exported_model_puts_its_joints_on_the_measured_axes() {
    let common::Demo { model, report, .. } = common::demo();
    let text = calibrated_urdf(model, report).expect("exports");
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("calibrated.urdf");
    std::fs::write(&path, &text).expect("write");
    let calibrated = load_urdf(&path).expect("urdf-rs reads the exported file back");

    let nominal = report.nominal.as_ref().expect("nominal section");
    let m = nominal.base_to_measurement.expect("frame fitted");
    let base_to_measurement = Matrix4::from_fn(|i, j| m[i][j]);
    for (joint, line) in calibrated.chain.axes(&nominal.home_deg) {
        let point = base_to_measurement
            .transform_point(&Point3::from(line.point))
            .coords;
        let direction = base_to_measurement.fixed_view::<3, 3>(0, 0) * line.direction;
        match report.axes.iter().find(|a| a.joint == joint) {
            Some(measured) => {
                let measured = Line::new(
                    Vector3::from(measured.point),
                    Vector3::from(measured.direction),
                );
                assert!(
                    angle_between(&direction, &measured.direction) < 1e-9,
                    "joint {joint}"
                );
                assert!(
                    (point - measured.nearest_point(&point)).norm() < 1e-9,
                    "joint {joint}"
                );
            }
            None => {
                // Joints 1 and 2 were not measured: they stay where the nominal model has them.
                let (_, nominal_line) = model.chain.axes(&nominal.home_deg)[joint as usize - 1];
                assert!((line.direction - nominal_line.direction).norm() < 1e-12);
                assert!((line.point - nominal_line.point).norm() < 1e-9);
            }
        }
    }
    // Links, visuals, materials and joint limits are untouched.
    assert_eq!(
        format!("{:?}", calibrated.urdf.links),
        format!("{:?}", model.urdf.links)
    );
    assert_eq!(
        format!("{:?}", calibrated.urdf.materials),
        format!("{:?}", model.urdf.materials)
    );
    for (a, b) in calibrated.urdf.joints.iter().zip(&model.urdf.joints) {
        assert_eq!(a.name, b.name);
        assert_eq!(format!("{:?}", a.axis), format!("{:?}", b.axis));
        if !matches!(b.joint_type, urdf_rs::JointType::Fixed) {
            assert_eq!(format!("{:?}", a.limit), format!("{:?}", b.limit));
        }
    }
    assert!(text.contains("Calibrated by axiscal"));
}

#[test]
fn export_needs_a_model_and_two_axes() {
    let model = load_urdf(&root("models/motoman_aid810.urdf")).expect("loads");
    let data = read_measurements(&root("tests/data/aid810_wrist.csv")).expect("reads");
    let without =
        calibrate(&data, Method::Ml, None, &CalibrationOptions::default()).expect("solves");
    let e = calibrated_urdf(&model, &without).expect_err("no nominal section");
    assert!(e.to_string().contains("nominal model"), "{e}");
    let mut one_axis = data.clone();
    one_axis.joints.truncate(1);
    let report = calibrate(
        &one_axis,
        Method::Ml,
        Some(&model),
        &CalibrationOptions::default(),
    )
    .expect("solves");
    let e = calibrated_urdf(&model, &report).expect_err("one axis cannot place the base");
    assert!(e.to_string().contains("two non-parallel"), "{e}");
}

#[cfg(feature = "cli")]
#[test]
fn the_ur_layout_of_a_seven_joint_arm_is_refused_before_solving_with_what_to_do() {
    // Seven revolute joints in a row, each 0.1 m above the last.
    let mut urdf = String::from("<robot name=\"seven\"><link name=\"l0\"/>");
    for i in 1..=7 {
        urdf.push_str(&format!(
            "<link name=\"l{i}\"/><joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{}\"/>\
             <child link=\"l{i}\"/><origin xyz=\"0 0 0.1\"/><axis xyz=\"{}\"/>\
             <limit lower=\"-3\" upper=\"3\" effort=\"1\" velocity=\"1\"/></joint>",
            i - 1,
            if i % 2 == 0 { "0 1 0" } else { "0 0 1" }
        ));
    }
    urdf.push_str("</robot>");
    let dir = tempfile::tempdir().expect("temp dir");
    let model_path = dir.path().join("seven.urdf");
    std::fs::write(&model_path, &urdf).expect("write");
    let model = load_urdf(&model_path).expect("loads");
    let says_what_to_do = |message: &str| {
        for part in [
            "cannot write the kinematics YAML (--export-yaml)",
            "six joints",
            "7 movable joints",
            "--yaml-style joints",
        ] {
            assert!(message.contains(part), "{part}: {message}");
        }
        assert!(!message.contains("calibrated URDF"), "{message}");
    };
    let e = axiscal::robot::kinematics_yaml(
        &model.urdf,
        &model.chain,
        axiscal::robot::YamlStyle::Ur,
        &[],
    )
    .expect_err("seven joints");
    says_what_to_do(&e.to_string());
    // The command says so before it solves (these measurements are of another robot).
    let yaml = dir.path().join("cal.yaml");
    let out = common::axiscal(&[
        "solve",
        common::bundled_csv().to_str().expect("utf-8"),
        "--model",
        model_path.to_str().expect("utf-8"),
        "--export-yaml",
        yaml.to_str().expect("utf-8"),
        "--yaml-style",
        "ur",
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", common::text(&out.stderr));
    says_what_to_do(&common::text(&out.stderr));
    assert!(common::text(&out.stdout).is_empty(), "no solve was printed");
    assert!(!yaml.exists());
}

mod lossless;

/// ROS's own xacro (2.1.1, from `target/python-tools`) expands a UR arm in ur_description's
/// layout (`tests/data/ur_xacro`) with the kinematics YAML `solve --yaml-style ur` writes.
#[cfg(feature = "cli")]
mod ros_xacro;
