//! The maximum-likelihood fit: exact on exact data, robust to outliers, blind to missing markers.

use axiscal::experiment::montecarlo::Scenario;
use axiscal::solver::{AxisEstimate, Estimator, MlOptions, RobustLoss, SolveOptions, solve};

fn ml(robust: Option<RobustLoss>) -> Estimator {
    Estimator::MaximumLikelihood(MlOptions { robust })
}

fn errors(scenario: &Scenario, axes: &[AxisEstimate]) -> Vec<(f64, f64)> {
    axiscal::experiment::montecarlo::axis_errors(axes, &scenario.true_axes())
        .iter()
        .map(|e| (e.direction_deg, e.point_mm))
        .collect()
}

#[test]
fn noise_free_data_give_the_truth() {
    let mut scenario = Scenario::paper();
    scenario.noise.sigma_mm = 0.0;
    let axes = solve(&scenario.measure(1), ml(None), &SolveOptions::default()).expect("solves");
    for (axis, (direction, point)) in axes.iter().zip(errors(&scenario, &axes)) {
        assert!(
            direction.to_radians() < 1e-9,
            "joint {}: {direction} deg",
            axis.joint
        );
        assert!(point < 1e-9, "joint {}: {point} mm", axis.joint);
        for (k, pose) in axis.poses.iter().enumerate() {
            assert!((pose.angle_deg - 10.0 * (k + 1) as f64).abs() < 1e-9);
            assert!(pose.rms_residual_mm < 1e-9);
        }
    }
}

#[test]
fn a_robust_loss_flags_and_survives_an_outlier() {
    let scenario = Scenario::paper();
    let clean = scenario.measure(5);
    let mut corrupted = clean.clone();
    // A reflection picked up as marker L4 in pose 3 of joint 5: 40 mm off.
    let joint5 = corrupted
        .joints
        .iter_mut()
        .find(|j| j.joint == 5)
        .expect("joint 5");
    if let Some(obs) = joint5.poses[3].markers[3].as_mut() {
        obs.position += nalgebra::Vector3::new(30.0, -20.0, 17.0);
    }
    // The rigid-body check would reject the whole pose; switch it off to let the loss act.
    let options = SolveOptions {
        max_polar_error: 1.0,
        rigidity_sigmas: 1e9,
        ..SolveOptions::default()
    };
    let direction_error = |axes: &[AxisEstimate]| {
        let e = errors(&scenario, axes);
        axes.iter()
            .zip(e)
            .find(|(a, _)| a.joint == 5)
            .map(|(_, e)| e.0)
            .expect("joint 5")
    };
    let baseline = direction_error(&solve(&clean, ml(None), &options).expect("solves"));
    let plain = direction_error(&solve(&corrupted, ml(None), &options).expect("solves"));
    assert!(
        plain > 2.0 * baseline,
        "the outlier should hurt a plain fit: {plain} vs {baseline}"
    );
    for loss in [RobustLoss::Huber, RobustLoss::Cauchy] {
        let axes = solve(&corrupted, ml(Some(loss)), &options).expect("solves");
        let on_clean = solve(&clean, ml(Some(loss)), &options).expect("solves");
        // The outlier's influence is gone: the same loss gives nearly the same axis with it
        // as without it, where the plain fit moved several times further.
        let joint5 = |axes: &[AxisEstimate]| {
            axes.iter()
                .find(|a| a.joint == 5)
                .expect("joint 5")
                .direction
        };
        let moved =
            axiscal::geometry::angle_between(&joint5(&axes), &joint5(&on_clean)).to_degrees();
        let plain_moved = (plain - baseline).abs();
        assert!(moved < 0.1 * plain_moved, "{loss:?}: {moved} deg");
        assert!(direction_error(&axes) < plain, "{loss:?}");
        let joint5 = axes.iter().find(|a| a.joint == 5).expect("joint 5");
        assert_eq!(joint5.outliers.len(), 1, "{loss:?}: {:?}", joint5.outliers);
        let outlier = &joint5.outliers[0];
        assert_eq!((outlier.pose, outlier.marker.as_str()), (3, "L4"));
        assert!(outlier.residual_mm > 10.0);
        // No other joint has outliers: the data there are clean.
        assert!(
            axes.iter()
                .filter(|a| a.joint != 5)
                .all(|a| a.outliers.is_empty())
        );
    }
}

#[test]
fn missing_markers_drop_out_of_the_fit() {
    let mut scenario = Scenario::paper();
    scenario.noise.sigma_mm = 0.0;
    let mut m = scenario.measure(2);
    for joint in &mut m.joints {
        joint.poses[2].markers[0] = None;
        joint.poses[5].markers[4] = None;
    }
    let axes = solve(&m, ml(None), &SolveOptions::default()).expect("solves");
    for (axis, (direction, point)) in axes.iter().zip(errors(&scenario, &axes)) {
        assert!(direction.to_radians() < 1e-9 && point < 1e-9);
        assert_eq!(axis.poses[1].markers, 4, "pose 2 saw four markers");
    }
}

#[test]
fn the_covariance_scales_with_a_given_sigma_and_otherwise_estimates_it() {
    let scenario = Scenario::paper();
    let m = scenario.measure(3);
    let options = SolveOptions {
        max_polar_error: 1.0,
        ..SolveOptions::default()
    };
    let estimated = solve(&m, ml(None), &options).expect("solves");
    let given = solve(
        &m,
        ml(None),
        &SolveOptions {
            sigma_mm: Some(0.6),
            ..options
        },
    )
    .expect("solves");
    for (e, g) in estimated.iter().zip(&given) {
        let (ue, ug) = (e.uncertainty.expect("ml"), g.uncertainty.expect("ml"));
        assert!(ue.sigma_estimated && !ug.sigma_estimated);
        // The residuals estimate the simulated 0.3 mm.
        assert!(
            (ue.sigma_mm - 0.3).abs() < 0.08,
            "estimated sigma {}",
            ue.sigma_mm
        );
        let ratio = ug.covariance.direction_std_deg() / ue.covariance.direction_std_deg();
        assert!((ratio - 0.6 / ue.sigma_mm).abs() < 1e-9);
    }
}
