//! Degenerate or corrupted data are caught with a clear message, not a silent bad answer.

use crate::common;

use axiscal::experiment::paper;
use axiscal::io::measurements::Measurements;
use axiscal::solver::{Estimator, RotationEstimator, SolveError, SolveOptions, solve};
use common::{markers, measure, protocol as one_joint_protocol};
use nalgebra::Vector3;

fn t_bracket() -> Vec<(String, Vector3<f64>)> {
    paper::bracket()
}

fn one_joint(joint: u32) -> axiscal::experiment::simulate::Protocol {
    one_joint_protocol(&[joint])
}

/// The per-pose estimates alone, as the paper makes them (no uncertainties).
fn solve_per_pose(
    m: &Measurements,
    rotation: RotationEstimator,
    options: &SolveOptions,
) -> Result<Vec<axiscal::solver::AxisEstimate>, SolveError> {
    let options = SolveOptions {
        uncertainties: false,
        ..*options
    };
    solve(m, Estimator::PerPose(rotation), &options)
}

fn solve_err(m: &Measurements) -> SolveError {
    solve_per_pose(
        m,
        RotationEstimator::LeastSquaresPolar,
        &SolveOptions::default(),
    )
    .expect_err("the data are degenerate")
}

#[test]
fn three_markers_are_too_few() {
    let m = measure(
        &markers(&[[0.0, 0.0, 60.0], [100.0, 0.0, 60.0], [0.0, 100.0, 90.0]]),
        &one_joint(4),
        0.0,
        1,
    );
    let e = solve_err(&m);
    assert_eq!(e.joint, 4);
    assert!(e.problem.message().contains("only 3 marker(s)"), "{e}");
}

#[test]
fn a_flat_plate_is_refused_with_its_condition() {
    // The paper's second experiment: 12 LEDs on a flat 150 x 150 mm plate.
    let plate: Vec<[f64; 3]> = (0..12)
        .map(|i| {
            [
                (i % 4) as f64 * 50.0 - 75.0,
                (i / 4) as f64 * 75.0 - 75.0,
                60.0,
            ]
        })
        .collect();
    let m = measure(&markers(&plate), &one_joint(4), 0.3, 2);
    let e = solve_err(&m);
    assert!(e.problem.message().contains("nearly in one plane"), "{e}");
    assert!(e.problem.message().contains("condition"), "{e}");
    assert!(e.problem.hint().contains("max_condition"));
    assert!(
        !e.problem.hint().contains("--"),
        "the library names no flag: {e}"
    );
}

#[test]
fn rotations_too_small_define_no_axis() {
    let protocol = axiscal::experiment::simulate::Protocol {
        joints: vec![5],
        steps: 3,
        step_deg: 0.2,
        ..paper::protocol()
    };
    let e = solve_err(&measure(&t_bracket(), &protocol, 0.0, 3));
    assert!(e.problem.message().contains("no pose could be used"), "{e}");
    assert!(
        e.problem.message().contains("below min_rotation_deg"),
        "{e}"
    );
    // With some large steps, only the tiny ones are rejected.
    let options = SolveOptions {
        min_rotation_deg: 0.5,
        ..SolveOptions::default()
    };
    let protocol = axiscal::experiment::simulate::Protocol {
        joints: vec![5],
        steps: 6,
        step_deg: 0.3,
        ..paper::protocol()
    };
    let axes = solve_per_pose(
        &measure(&t_bracket(), &protocol, 0.0, 3),
        RotationEstimator::LeastSquaresPolar,
        &options,
    )
    .expect("solvable");
    assert_eq!(
        axes[0].rejected.iter().map(|r| r.pose).collect::<Vec<_>>(),
        vec![1]
    );
    assert_eq!(axes[0].poses.len(), 5);
}

#[test]
fn a_swapped_marker_rejects_its_pose_by_name() {
    let mut m = measure(&t_bracket(), &one_joint(6), 0.05, 4);
    m.joints[0].poses[3].markers.swap(1, 4);
    let axes = solve_per_pose(
        &m,
        RotationEstimator::LeastSquaresPolar,
        &SolveOptions::default(),
    )
    .expect("other poses solve");
    let rejected = &axes[0].rejected;
    assert_eq!(rejected.len(), 1, "{rejected:?}");
    assert_eq!(rejected[0].pose, 3);
    assert!(
        rejected[0].reason.contains("L2, L5"),
        "{}",
        rejected[0].reason
    );
    assert!(rejected[0].reason.contains("swapped"));
}

#[test]
fn a_corrupted_reference_pose_gives_way_to_the_next_consistent_one() {
    let clean = measure(&t_bracket(), &one_joint(3), 0.3, 5);
    let mut m = clean.clone();
    if let Some(obs) = m.joints[0].poses[0].markers[2].as_mut() {
        obs.position.x += 25.0; // the marker moved on the bracket after pose 0
    }
    let axes = solve_per_pose(
        &m,
        RotationEstimator::LeastSquaresPolar,
        &SolveOptions::default(),
    )
    .expect("the other poses agree");
    assert_eq!(axes[0].reference_pose, 1);
    let rejected = &axes[0].rejected[0];
    assert_eq!(rejected.pose, 0, "{:?}", axes[0].rejected);
    assert!(
        rejected
            .reason
            .contains("the reference pose is the odd one")
            && rejected.reason.contains("L3")
            && rejected.reason.contains("pose 1 is the reference instead"),
        "{}",
        rejected.reason
    );
    // The same axis as from the clean data without pose 0, to rounding.
    let mut without_pose_0 = clean.clone();
    without_pose_0.joints[0].poses.remove(0);
    let expected = solve_per_pose(
        &without_pose_0,
        RotationEstimator::LeastSquaresPolar,
        &SolveOptions::default(),
    )
    .expect("solvable");
    let direction = (axes[0].direction - expected[0].direction).norm();
    let point = (axes[0].point - expected[0].point).norm();
    assert!(direction < 1e-12, "direction differs by {direction:e}");
    let along = (axes[0].point - expected[0].point).dot(&expected[0].direction);
    assert!(
        point < 1e-9,
        "point differs by {point:e} mm, {along:e} along the axis"
    );
}

#[test]
fn a_joint_whose_poses_all_disagree_is_an_error_with_every_reason() {
    let protocol = axiscal::experiment::simulate::Protocol {
        steps: 2,
        ..one_joint(4)
    };
    let mut m = measure(&t_bracket(), &protocol, 0.1, 8);
    // A different marker moved in each of the three poses. Most distance changes are then
    // large, which a noise level estimated from them would take for noise: it is given.
    for (pose, marker) in [(0, 0), (1, 2), (2, 4)] {
        if let Some(obs) = m.joints[0].poses[pose].markers[marker].as_mut() {
            obs.position.y += 15.0;
        }
    }
    let given = SolveOptions {
        sigma_mm: Some(0.1),
        ..SolveOptions::default()
    };
    let e = solve_per_pose(&m, RotationEstimator::LeastSquaresPolar, &given)
        .expect_err("no two poses agree");
    let message = e.problem.message();
    assert!(
        message.contains("no two poses agree on the distances"),
        "{e}"
    );
    match &e.problem {
        axiscal::solver::JointProblem::NotRigid { rejected } => assert_eq!(rejected.len(), 2),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_mirrored_pose_is_rejected_as_a_reflection() {
    let mut m = measure(&t_bracket(), &one_joint(4), 0.0, 6);
    // Mirror pose 2 through a plane: distances survive, orientation does not.
    for obs in m.joints[0].poses[2].markers.iter_mut().flatten() {
        obs.position.z = -obs.position.z;
    }
    let axes = solve_per_pose(
        &m,
        RotationEstimator::LeastSquaresPolar,
        &SolveOptions::default(),
    )
    .expect("other poses solve");
    let reasons: Vec<&str> = axes[0].rejected.iter().map(|r| r.reason.as_str()).collect();
    assert_eq!(axes[0].rejected[0].pose, 2, "{reasons:?}");
    assert!(reasons[0].contains("reflection"), "{reasons:?}");
}

#[test]
fn poses_with_too_few_common_markers_are_rejected_with_the_reason() {
    let mut m = measure(&t_bracket(), &one_joint(5), 0.0, 7);
    for id in 0..2 {
        m.joints[0].poses[4].markers[id] = None;
    }
    m.joints[0].poses[2].markers[0] = None;
    let axes = solve_per_pose(
        &m,
        RotationEstimator::LeastSquaresPolar,
        &SolveOptions::default(),
    )
    .expect("solvable");
    let axis = &axes[0];
    assert_eq!(axis.rejected.len(), 1);
    assert_eq!(axis.rejected[0].pose, 4);
    assert!(
        axis.rejected[0]
            .reason
            .contains("only 3 marker(s) in common")
    );
    // Pose 2 lost one marker and still solves, with 4.
    let pose2 = axis
        .poses
        .iter()
        .find(|p| p.pose == 2)
        .expect("pose 2 used");
    assert_eq!(pose2.markers, 4);
    assert!(pose2.rms_residual_mm < 1e-9);
}

#[test]
fn the_polar_error_threshold_is_applied() {
    let m = measure(&t_bracket(), &one_joint(4), 0.3, 8);
    let options = SolveOptions {
        max_polar_error: 1e-6,
        ..SolveOptions::default()
    };
    let e = solve_per_pose(&m, RotationEstimator::LeastSquaresPolar, &options)
        .expect_err("every pose fails the threshold");
    assert!(e.problem.message().contains("above max_polar_error"), "{e}");
}
