//! A camera that sees depth worse than across (0.2 mm lateral, 0.8 mm along the line of
//! sight, one sample per pose, the paper's protocol): the whitened fit reaches the anisotropic
//! Cramer-Rao bound, every estimator reports the spread it really has, and the rigidity check
//! raises no false alarm while it still catches a swapped pair.

use axiscal::experiment::montecarlo::{AxisError, Scenario, axis_errors, rms, run_trials};
use axiscal::solver::{
    AxisEstimate, Estimator, MlOptions, NoiseModel, RotationEstimator, SolveOptions, solve,
    solve_each,
};
use nalgebra::Vector3;

/// The camera 2.5 m from the bracket, looking at it along -y.
fn camera() -> NoiseModel {
    NoiseModel::Camera {
        position_mm: Vector3::new(400.0, 2800.0, 400.0),
        sigma_lateral_mm: 0.2,
        sigma_depth_mm: 0.8,
    }
}

fn scenario() -> Scenario {
    Scenario {
        camera: Some(camera()),
        ..Scenario::paper()
    }
}

fn given(noise_model: Option<NoiseModel>) -> SolveOptions {
    SolveOptions {
        noise_model,
        // One sample per pose: keep every pose the paper's 1% polar threshold would drop.
        max_polar_error: 1.0,
        ..SolveOptions::default()
    }
}

const ML: Estimator = Estimator::MaximumLikelihood(MlOptions { robust: None });

/// Per joint: the RMS direction (deg) and position (mm) errors against the truth, and the RMS
/// of what the estimator reported for them, over seeded trials.
struct Spread {
    joint: u32,
    direction_deg: f64,
    point_mm: f64,
    reported_direction_deg: f64,
    reported_point_mm: f64,
}

fn spread(estimator: Estimator, options: &SolveOptions, trials: u64) -> Vec<Spread> {
    let scenario = scenario();
    let truth = scenario.true_axes();
    let errors: Vec<Vec<AxisError>> = run_trials(&scenario, estimator, options, trials, 7000)
        .into_iter()
        .map(|axes| axis_errors(&axes.expect("every trial solves"), &truth))
        .collect();
    scenario
        .protocol
        .joints
        .iter()
        .map(|&joint| {
            let of_joint = || errors.iter().flatten().filter(move |e| e.joint == joint);
            Spread {
                joint,
                direction_deg: rms(of_joint().map(|e| e.direction_deg)),
                point_mm: rms(of_joint().map(|e| e.point_mm)),
                reported_direction_deg: rms(of_joint().map(|e| e.direction_std_deg.expect("std"))),
                reported_point_mm: rms(of_joint().map(|e| e.point_std_mm.expect("std"))),
            }
        })
        .collect()
}

#[test]
fn reported_uncertainties_match_the_spread_under_camera_noise() {
    for (name, estimator, trials) in [
        ("ml", ML, 400),
        ("kabsch", Estimator::PerPose(RotationEstimator::Kabsch), 400),
        (
            "paper",
            Estimator::PerPose(RotationEstimator::LeastSquaresPolar),
            400,
        ),
    ] {
        for s in spread(estimator, &given(Some(camera())), trials) {
            let direction = s.reported_direction_deg / s.direction_deg;
            let point = s.reported_point_mm / s.point_mm;
            println!(
                "{name} joint {}: reported / Monte Carlo std: direction {direction:.3} ({:.4} deg), position {point:.3} ({:.3} mm)",
                s.joint, s.direction_deg, s.point_mm
            );
            assert!(
                (0.9..1.1).contains(&direction),
                "{name} joint {}: {direction}",
                s.joint
            );
            assert!(
                (0.9..1.1).contains(&point),
                "{name} joint {}: {point}",
                s.joint
            );
        }
    }
}

/// The RMS errors of the whitened ml fit over the anisotropic Cramer-Rao bound, per joint.
fn ml_over_bound(trials: u64) -> Vec<(u32, f64, f64)> {
    let bounds = scenario().cramer_rao();
    spread(ML, &given(Some(camera())), trials)
        .iter()
        .map(|s| {
            let (_, bound) = bounds.iter().find(|(j, _)| *j == s.joint).expect("bound");
            (
                s.joint,
                s.direction_deg / bound.direction_std_deg(),
                s.point_mm / bound.point_std_mm(),
            )
        })
        .collect()
}

/// 2,000 trials: the bound within 5% (400 would only show it within 10%). 2.4 s in a debug
/// build of this crate (opt-level 2).
#[test]
fn the_whitened_fit_is_within_5_percent_of_the_anisotropic_bound() {
    for (joint, direction, point) in ml_over_bound(2000) {
        println!("joint {joint}: ml / bound: direction {direction:.3}, position {point:.3}");
        assert!(
            (0.95..1.05).contains(&direction),
            "joint {joint}: {direction}"
        );
        assert!((0.95..1.05).contains(&point), "joint {joint}: {point}");
    }
}

#[test]
fn weighting_by_the_camera_beats_the_isotropic_fit() {
    let weighted = spread(ML, &given(Some(camera())), 400);
    let isotropic = spread(ML, &given(None), 400);
    for (w, i) in weighted.iter().zip(&isotropic) {
        let direction = i.direction_deg / w.direction_deg;
        let point = i.point_mm / w.point_mm;
        println!(
            "joint {}: isotropic / whitened RMS error: direction {direction:.2} ({:.4} vs {:.4} deg), position {point:.2} ({:.3} vs {:.3} mm); \
             the isotropic fit reports {:.2} and {:.2} of its spread",
            w.joint,
            i.direction_deg,
            w.direction_deg,
            i.point_mm,
            w.point_mm,
            i.reported_direction_deg / i.direction_deg,
            i.reported_point_mm / i.point_mm
        );
        assert!(direction > 1.05 && point > 0.95, "joint {}", w.joint);
    }
}

/// Poses the rigidity check left out, over all joints.
fn rigidity_rejections(axes: &[AxisEstimate]) -> usize {
    axes.iter()
        .flat_map(|a| &a.rejected)
        .filter(|r| r.reason.contains("distances from marker"))
        .count()
}

#[test]
fn no_false_alarm_in_200_trials_with_or_without_the_model() {
    let scenario = scenario();
    for (name, options) in [("model", given(Some(camera()))), ("isotropic", given(None))] {
        let mut aborted = 0;
        let mut rejected = 0;
        for seed in 0..200 {
            let m = scenario.measure(9000 + seed);
            for result in solve_each(&m, ML, &options) {
                match result {
                    Ok(axis) => rejected += rigidity_rejections(std::slice::from_ref(&axis)),
                    Err(e) => {
                        aborted += 1;
                        println!("{name} seed {seed}: {e}");
                    }
                }
            }
        }
        println!("{name}: {aborted} aborted joints, {rejected} poses left out in 200 trials");
        assert_eq!(aborted, 0, "{name}");
        assert_eq!(
            rejected, 0,
            "{name}: no distance change beyond its own spread"
        );
    }
}

#[test]
fn a_really_swapped_pair_is_still_caught() {
    let scenario = scenario();
    for options in [given(Some(camera())), given(None)] {
        for seed in 0..20 {
            let mut m = scenario.measure(500 + seed);
            // L2 and L4 swapped in pose 3 of joint 5, and in the reference pose of joint 6.
            m.joints[2].poses[3].markers.swap(1, 3);
            m.joints[3].poses[0].markers.swap(1, 3);
            let axes = solve(&m, ML, &options).expect("the other poses solve");
            let joint5 = &axes[2];
            assert_eq!(joint5.rejected.len(), 1, "{:?}", joint5.rejected);
            assert_eq!(joint5.rejected[0].pose, 3);
            assert!(
                joint5.rejected[0].reason.contains("marker(s) L2, L4"),
                "{}",
                joint5.rejected[0].reason
            );
            let joint6 = &axes[3];
            assert_eq!(joint6.reference_pose, 1);
            assert_eq!(joint6.rejected[0].pose, 0, "{:?}", joint6.rejected);
            assert!(
                joint6.rejected[0]
                    .reason
                    .contains("the reference pose is the odd one")
            );
            assert_eq!(rigidity_rejections(&axes[..2]), 0);
        }
    }
}

#[test]
fn noise_free_camera_data_give_the_truth_to_rounding() {
    let exact = Scenario {
        camera: Some(NoiseModel::Camera {
            position_mm: Vector3::new(400.0, 2800.0, 400.0),
            sigma_lateral_mm: 0.0,
            sigma_depth_mm: 0.0,
        }),
        ..Scenario::paper()
    };
    let m = exact.measure(1);
    let axes = solve(&m, ML, &given(Some(camera()))).expect("solves");
    for error in axis_errors(&axes, &exact.true_axes()) {
        assert!(error.direction_deg.to_radians() < 1e-9, "{error:?}");
        assert!(error.point_mm < 1e-9, "{error:?}");
    }
}

#[test]
fn an_isotropic_covariance_is_the_given_sigma() {
    let m = scenario().measure(11);
    let sigma = given(None);
    let sigma = SolveOptions {
        sigma_mm: Some(0.3),
        ..sigma
    };
    let covariance = given(Some(NoiseModel::diagonal([0.3, 0.3, 0.3])));
    for estimator in [ML, Estimator::PerPose(RotationEstimator::Kabsch)] {
        let a = solve(&m, estimator, &sigma).expect("solves");
        let b = solve(&m, estimator, &covariance).expect("solves");
        for (a, b) in a.iter().zip(&b) {
            assert!((a.direction - b.direction).norm() < 1e-12);
            assert!((a.point - b.point).norm() < 1e-9);
            let (ua, ub) = (a.uncertainty.expect("std"), b.uncertainty.expect("std"));
            assert!(
                (ua.covariance.covariance - ub.covariance.covariance).amax()
                    < 1e-12 * ua.covariance.covariance.amax()
            );
            assert!((ua.sigma_mm - ub.sigma_mm).abs() < 1e-15);
        }
    }
}
