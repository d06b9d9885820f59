use super::alignment::{align, fit_lines, fit_lines_within};
use super::*;
use nalgebra::Rotation3;

#[test]
fn a_frame_fit_still_moving_at_its_bound_is_an_error() {
    let covariance = Matrix4::from_diagonal(&Vector4::new(1e-6, 1e-6, 1e-2, 1e-2));
    let turn = Rotation3::from_euler_angles(0.01, -0.02, 0.03);
    let shift = Vector3::new(4.0, -2.0, 7.0);
    let pairs: Vec<(u32, UncertainLine, UncertainLine)> = [
        ([1.0, 0.0, 0.0], [0.0, 0.0, 0.0], 0.0),
        ([0.0, 0.0, 1.0], [0.0, 300.0, 0.0], 0.3),
        ([0.0, 1.0, 0.2], [200.0, 0.0, 500.0], -0.5),
    ]
    .into_iter()
    .enumerate()
    .map(|(i, (direction, point, wobble))| {
        let old = axis(direction, point, covariance);
        let moved = turn * (old.line.point + Vector3::new(wobble, -wobble, 0.0)) + shift;
        let new = axis((turn * old.line.direction).into(), moved.into(), covariance);
        (i as u32 + 1, old, new)
    })
    .collect();
    assert!(matches!(
        fit_lines_within(&[0, 1, 2], &pairs, 1),
        Err(CompareError::AlignmentNotConverged { iterations: 1, ref joints }) if joints == &[1, 2, 3]
    ));
    let (rotation, _) = fit_lines(&[0, 1, 2], &pairs)
        .expect("converges")
        .expect("three axes fix the motion");
    // old <- new undoes the turn (2 degrees), but for what the 0.5 mm misfits tilt.
    assert!(
        (rotation * turn).angle() < 5e-3,
        "{}",
        (rotation * turn).angle()
    );
}

fn axis(direction: [f64; 3], point: [f64; 3], covariance: Matrix4<f64>) -> UncertainLine {
    let direction = Vector3::from(direction).normalize();
    UncertainLine {
        joint: 0,
        line: crate::geometry::Line {
            point: point.into(),
            direction,
        },
        basis: crate::geometry::normal_basis(&direction),
        covariance,
    }
}

#[test]
fn a_known_change_gives_its_closed_form_distance() {
    // Tilt variance 1e-6 rad^2 and shift variance 0.01 mm^2 each, uncorrelated, in both.
    let c = Matrix4::from_diagonal(&Vector4::new(1e-6, 1e-6, 0.01, 0.01));
    let old = axis([0.0, 0.0, 1.0], [0.0, 0.0, 0.0], c);
    // Shifted 0.3 mm along x: d^2 = 0.3^2 / (2 * 0.01) = 4.5.
    let shifted = axis([0.0, 0.0, 1.0], [0.3, 0.0, 0.0], c);
    let change = joint_change(1, &old, &shifted, 18.0).expect("compares");
    assert!((change.d2 - 4.5).abs() < 1e-9, "{}", change.d2);
    assert!((change.position_change_mm - 0.3).abs() < 1e-12);
    assert!((change.position_std_mm - 0.2).abs() < 1e-12);
    assert!(!change.significant);
    // Tilted 0.005 rad: d^2 = 0.005^2 / 2e-6 = 12.5, and the angle is 0.005 rad.
    let tilted = axis([0.005, 0.0, 1.0], [0.0, 0.0, 0.0], c);
    let change = joint_change(1, &old, &tilted, 12.0).expect("compares");
    assert!((change.d2 - 12.5).abs() < 1e-3, "{}", change.d2);
    assert!((change.direction_change_deg - 0.005f64.atan().to_degrees()).abs() < 1e-9);
    assert!(change.significant);
    // A reversed direction is the same axis.
    let reversed = axis([0.0, 0.0, -1.0], [0.0, 0.0, 0.0], c);
    assert!(joint_change(1, &old, &reversed, 18.0).expect("compares").d2 < 1e-12);
}

#[test]
fn covariances_are_compared_where_the_axis_is_best_known() {
    // Known best 500 mm along the axis: the shift there is s + 500 t, with no tilt-shift
    // correlation there. The same covariance expressed at the origin correlates them.
    let at_markers = Matrix4::from_diagonal(&Vector4::new(1e-6, 1e-6, 0.01, 0.01));
    let at_origin = along(&at_markers, -500.0);
    let old = axis([0.0, 0.0, 1.0], [0.0, 0.0, 0.0], at_origin);
    assert!((precision_centre(&old) - Vector3::new(0.0, 0.0, 500.0)).norm() < 1e-9);
    // A new axis through the same point 500 mm up but shifted 0.3 mm there.
    let new = axis([0.0, 0.0, 1.0], [0.3, 0.0, 0.0], at_origin);
    let change = joint_change(1, &old, &new, 18.0).expect("compares");
    assert!((change.compared_at_mm[2] - 500.0).abs() < 1e-6);
    assert!((change.d2 - 4.5).abs() < 1e-6, "{}", change.d2);
}

#[test]
fn a_rigid_motion_is_recovered_from_the_axes() {
    let c = Matrix4::from_diagonal(&Vector4::new(1e-8, 1e-8, 1e-4, 1e-4));
    let olds = [
        axis([0.0, 0.0, 1.0], [100.0, 0.0, 0.0], c),
        axis([1.0, 0.0, 0.0], [0.0, 200.0, 50.0], c),
        axis([0.0, 1.0, 0.2], [300.0, 0.0, 100.0], c),
    ];
    let rotation = Rotation3::new(Vector3::new(0.3, -0.2, 0.5));
    let translation = Vector3::new(250.0, -40.0, 900.0);
    // The new frame sees each axis moved by the inverse motion.
    let inverse = rotation.inverse();
    let pairs: Vec<(u32, UncertainLine, UncertainLine)> = olds
        .iter()
        .enumerate()
        .map(|(k, o)| {
            (
                k as u32 + 1,
                *o,
                o.moved(&inverse, &(inverse * -translation)),
            )
        })
        .collect();
    let fit = align(&pairs, 0.001).expect("aligns");
    assert!((fit.rotation.matrix() - rotation.matrix()).norm() < 1e-9);
    assert!((fit.translation - translation).norm() < 1e-6);
    assert_eq!(fit.joints, [1, 2, 3]);
}
