//! The calibrated URDF reproduces the measured axes and keeps everything else.

mod common;

use axiscal::calibration::calibrated_urdf;
use axiscal::calibration::{CalibrationOptions, Method, calibrate};
use axiscal::geometry::{Line, angle_between};
use axiscal::io::measurements::read_measurements;
use axiscal::robot::load_urdf;
use nalgebra::{Matrix4, Point3, Vector3};

use common::repo as root;

#[test]
fn the_exported_model_puts_its_joints_on_the_measured_axes() {
    let model = load_urdf(&root("models/motoman_aid810.urdf")).expect("loads");
    let data = read_measurements(&root("tests/data/aid810_wrist.csv")).expect("reads");
    let report = calibrate(
        &data,
        Method::Ml,
        Some(&model),
        &CalibrationOptions::default(),
    )
    .expect("solves");
    let text = calibrated_urdf(&model, &report).expect("exports");
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("calibrated.urdf");
    std::fs::write(&path, &text).expect("write");
    let calibrated = load_urdf(&path).expect("urdf-rs reads the exported file back");

    let nominal = report.nominal.as_ref().expect("nominal section");
    let m = nominal.measurement_from_base.expect("frame fitted");
    let measurement_from_base = Matrix4::from_fn(|i, j| m[i][j]);
    for (joint, line) in calibrated.chain.axes(&nominal.home_deg) {
        let point = measurement_from_base
            .transform_point(&Point3::from(line.point))
            .coords;
        let direction = measurement_from_base.fixed_view::<3, 3>(0, 0) * line.direction;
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
