//! The whole-chain fit (`--method chain`, issue 24): exact on exact sweeps, general
//! configurations and a mix on a perturbed AID 810; 1, 2, 3 and 5 markers; unobservable
//! joints named; seeded trials against its own reported uncertainty and against `ml`.

use axiscal::experiment::montecarlo::{Scenario, axis_errors, rms};
use axiscal::experiment::simulate::{MountedRobot, perturb};
use axiscal::geometry::{Line, angle_between};
use axiscal::io::measurements::{SampleMean, ValidationData, ValidationPose};
use axiscal::robot::{Chain, aid810};
use axiscal::solver::chain::{Nominal, solve_measured};
use axiscal::solver::{
    AxisEstimate, Estimator, JointProblem, MlOptions, SolveError, SolveOptions, solve, solve_each,
};
use nalgebra::{Isometry3, Point3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const CHAIN: Estimator = Estimator::Chain(MlOptions { robust: None });
const ML: Estimator = Estimator::MaximumLikelihood(MlOptions { robust: None });

/// The paper's experiment on an AID 810 whose every link is off the catalogue by ~1 mm and
/// 0.5 deg (unknown to the fit), with `markers` of the T-bracket's five.
fn perturbed(sigma_mm: f64, markers: usize) -> Scenario {
    let mut scenario = Scenario::paper();
    scenario.robot = MountedRobot::new(
        Chain::from_dh(&perturb(&aid810::table2(), 1.0, 0.5, 24)),
        "flange",
        "a perturbed AID 810".to_string(),
    )
    .expect("a DH robot has a flange");
    scenario.noise.sigma_mm = sigma_mm;
    scenario.markers.truncate(markers);
    scenario
}

fn assert_exact(scenario: &Scenario, axes: &[AxisEstimate], joints: &[u32]) {
    let solved: Vec<u32> = axes.iter().map(|a| a.joint).collect();
    assert_eq!(solved, joints);
    for error in axis_errors(axes, &scenario.true_axes()) {
        assert!(
            error.direction_deg.to_radians() < 1e-9 && error.point_mm < 1e-9,
            "joint {}: {:e} deg, {:e} mm",
            error.joint,
            error.direction_deg,
            error.point_mm
        );
    }
}

#[test]
fn exact_sweeps_give_the_truth_with_1_2_3_and_5_markers() {
    for markers in [1, 2, 3, 5] {
        let scenario = perturbed(0.0, markers);
        let axes = solve(&scenario.measure(1), CHAIN, &SolveOptions::default())
            .unwrap_or_else(|e| panic!("{markers} marker(s): {e}"));
        assert_exact(&scenario, &axes, &[3, 4, 5, 6]);
        for axis in &axes {
            assert_eq!(axis.poses.len(), 6);
            for pose in &axis.poses {
                assert!(pose.rms_residual_mm < 1e-9, "{}", pose.rms_residual_mm);
            }
        }
    }
}

#[test]
fn kabsch_and_the_paper_refuse_one_marker_naming_chain() {
    let data = perturbed(0.0, 1).measure(1);
    for estimator in [
        Estimator::PerPose(axiscal::solver::RotationEstimator::Kabsch),
        Estimator::PerPose(axiscal::solver::RotationEstimator::LeastSquaresPolar),
    ] {
        let error = solve(&data, estimator, &SolveOptions::default()).expect_err("one marker");
        assert!(matches!(
            error.problem,
            JointProblem::TooFewMarkers { found: 1, .. }
        ));
        assert!(error.to_string().contains("--method chain"), "{error}");
    }
}

/// `count` configurations of all six joints, each within +-40 deg of home (joint 5 kept away
/// from its singularity), measured exactly at the bracket's markers.
fn configurations(scenario: &Scenario, count: usize, seed: u64) -> ValidationData {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let home = &scenario.protocol.home_deg;
    let poses = (0..count)
        .map(|pose| {
            let q_deg: Vec<f64> = home
                .iter()
                .map(|h| h + rng.random_range(-40.0..40.0))
                .collect();
            let mount = scenario.base_to_measurement
                * scenario
                    .robot
                    .chain
                    .link_pose("flange", &q_deg)
                    .expect("a flange");
            let markers = scenario
                .markers
                .iter()
                .map(|(_, local)| {
                    let mut mean = SampleMean::default();
                    mean.add(&(mount * Point3::from(*local)).coords);
                    mean.observation()
                })
                .collect();
            ValidationPose {
                pose: pose as u32,
                q_deg,
                markers,
                first_line: 0,
            }
        })
        .collect();
    ValidationData {
        source: "configurations".into(),
        marker_names: scenario.markers.iter().map(|(n, _)| n.clone()).collect(),
        joints: 6,
        kinds: vec![axiscal::io::measurements::JointKind::Revolute; 6],
        poses,
    }
}

/// The catalogue AID 810 as the nominal model.
fn catalogue(scenario: &Scenario, run: impl FnOnce(&Nominal)) {
    let chain = Chain::from_dh(&aid810::table2());
    let mount = |q: &[f64]| -> Isometry3<f64> { chain.link_pose("flange", q).expect("a flange") };
    run(&Nominal {
        joints: chain.len(),
        axes: chain.axes(&scenario.protocol.home_deg),
        mount_pose: &mount,
    });
}

/// Every axis of the robot (measurement frame, at home).
fn all_axes(scenario: &Scenario) -> Vec<(u32, Line)> {
    scenario
        .robot
        .chain
        .axes(&scenario.protocol.home_deg)
        .into_iter()
        .map(|(j, line)| (j, line.transformed(&scenario.base_to_measurement)))
        .collect()
}

fn assert_chain_exact(scenario: &Scenario, fit: &axiscal::solver::chain::ChainFit, joints: &[u32]) {
    let solved: Vec<u32> = fit.joints.iter().map(|j| j.joint).collect();
    assert_eq!(solved, joints, "failed: {:?}", fit.failed);
    let truth = all_axes(scenario);
    for joint in &fit.joints {
        let (_, line) = truth
            .iter()
            .find(|(j, _)| *j == joint.joint)
            .expect("a joint");
        let direction = angle_between(&joint.direction, &line.direction);
        let point = (line.nearest_point(&joint.point) - joint.point).norm();
        assert!(
            direction < 1e-9 && point < 1e-9,
            "joint {}: {direction:e} rad, {point:e} mm",
            joint.joint
        );
    }
}

#[test]
fn exact_general_configurations_give_every_axis_from_the_nominal_start() {
    for markers in [1, 3, 5] {
        let scenario = perturbed(0.0, markers);
        let general = configurations(&scenario, 40, 7);
        catalogue(&scenario, |nominal| {
            let (_, fit) = solve_measured(
                None,
                Some(&general),
                Some(nominal),
                &scenario.protocol.home_deg,
                MlOptions::default(),
                &SolveOptions::default(),
            )
            .unwrap_or_else(|e| panic!("{markers} marker(s): {e}"));
            assert_chain_exact(&scenario, &fit, &[1, 2, 3, 4, 5, 6]);
            assert!(
                fit.identifiability.weak.is_empty(),
                "{:?}",
                fit.identifiability.weak
            );
            assert_eq!(fit.axes_covariance.nrows(), 24);
        });
    }
}

#[test]
fn exact_sweeps_and_configurations_together_give_every_axis() {
    let scenario = perturbed(0.0, 2);
    let sweeps = scenario.measure(3);
    let general = configurations(&scenario, 20, 8);
    catalogue(&scenario, |nominal| {
        let (problem, fit) = solve_measured(
            Some(&sweeps),
            Some(&general),
            Some(nominal),
            &scenario.protocol.home_deg,
            MlOptions::default(),
            &SolveOptions::default(),
        )
        .expect("solves");
        // 4 sweeps of 7 poses and 20 configurations, the two markers shared by all.
        assert_eq!(problem.configurations.len(), 48);
        assert_eq!(problem.marker_names.len(), 2);
        assert_chain_exact(&scenario, &fit, &[1, 2, 3, 4, 5, 6]);
    });
}

#[test]
fn a_marker_on_the_last_axis_leaves_it_unobservable_and_named() {
    let mut scenario = perturbed(0.0, 1);
    // On joint 6's axis, 80 mm from its point nearest the flange's origin.
    let (_, axis6) = *scenario.true_axes().last().expect("joint 6");
    let flange = scenario.base_to_measurement
        * scenario
            .robot
            .chain
            .link_pose("flange", &scenario.protocol.home_deg)
            .expect("a flange");
    let on_axis = axis6.nearest_point(&flange.translation.vector) + axis6.direction * 80.0;
    let local = flange.inverse() * Point3::from(on_axis);
    scenario.markers = vec![("tip".to_string(), local.coords)];
    let results = solve_each(&scenario.measure(1), CHAIN, &SolveOptions::default());
    let joint6 = results.last().expect("joint 6");
    match joint6 {
        Err(SolveError {
            joint: 6,
            problem: JointProblem::Unobservable { direction },
        }) => assert!(direction.contains("joint 6"), "{direction}"),
        other => panic!("joint 6 is not observable, got {other:?}"),
    }
    assert!(results[..3].iter().all(Result::is_ok), "{results:?}");

    // With noise the circle is noise: the fit finds joint 6's direction undetermined.
    let mut noisy = scenario.clone();
    noisy.noise.sigma_mm = 0.3;
    let results = solve_each(&noisy.measure(2), CHAIN, &SolveOptions::default());
    match results.last().expect("joint 6") {
        Err(SolveError {
            joint: 6,
            problem: JointProblem::Unobservable { direction },
        }) => assert!(direction.contains("joint 6's axis"), "{direction}"),
        other => panic!("joint 6 is not observable, got {other:?}"),
    }
}

#[test]
fn a_joint_swept_less_than_the_minimum_rotation_is_listed_not_solved() {
    let mut scenario = perturbed(0.0, 2);
    scenario.protocol.step_deg = 0.1;
    let results = solve_each(&scenario.measure(1), CHAIN, &SolveOptions::default());
    for result in results {
        assert!(
            matches!(
                result,
                Err(SolveError {
                    problem: JointProblem::NotMoved { .. },
                    ..
                })
            ),
            "{result:?}"
        );
    }
}

/// Per axis: the RMS direction (deg) and point (mm) errors over the trials, and the RMS of
/// the reported standard deviations.
struct Spread {
    direction: Vec<f64>,
    point: Vec<f64>,
    direction_std: Vec<f64>,
    point_std: Vec<f64>,
}

fn spread(scenario: &Scenario, trials: &[Vec<AxisEstimate>]) -> Spread {
    let errors: Vec<_> = trials
        .iter()
        .map(|axes| axis_errors(axes, &scenario.true_axes()))
        .collect();
    let per_axis = |f: &dyn Fn(&axiscal::experiment::montecarlo::AxisError) -> f64| -> Vec<f64> {
        (0..4)
            .map(|a| rms(errors.iter().map(|e| f(&e[a]))))
            .collect()
    };
    // Every axis within 4 of its reported sigma, in every trial.
    for e in errors.iter().flatten() {
        assert!(
            e.direction_deg < 4.0 * e.direction_std_deg.expect("a std")
                && e.point_mm < 4.0 * e.point_std_mm.expect("a std"),
            "{e:?}"
        );
    }
    Spread {
        direction: per_axis(&|e| e.direction_deg),
        point: per_axis(&|e| e.point_mm),
        direction_std: per_axis(&|e| e.direction_std_deg.unwrap_or(0.0)),
        point_std: per_axis(&|e| e.point_std_mm.unwrap_or(0.0)),
    }
}

#[test]
fn seeded_trials_match_the_reported_spread_and_beat_ml_on_sweeps_with_five_markers() {
    let scenario = perturbed(0.3, 5);
    let trials = 200;
    let run = |estimator: Estimator| -> Vec<Vec<AxisEstimate>> {
        use rayon::prelude::*;
        (1..=trials)
            .into_par_iter()
            .map(|seed| {
                solve(&scenario.measure(seed), estimator, &SolveOptions::default()).expect("solves")
            })
            .collect()
    };
    let chain = spread(&scenario, &run(CHAIN));
    let ml = spread(&scenario, &run(ML));
    for a in 0..4 {
        let joint = a + 3;
        println!(
            "joint {joint}: chain {:.5} deg {:.4} mm (reported {:.5} deg {:.4} mm), ml {:.5} deg {:.4} mm",
            chain.direction[a],
            chain.point[a],
            chain.direction_std[a],
            chain.point_std[a],
            ml.direction[a],
            ml.point[a]
        );
        for (reported, spread, what) in [
            (chain.direction_std[a], chain.direction[a], "direction"),
            (chain.point_std[a], chain.point[a], "point"),
        ] {
            assert!(
                (reported / spread - 1.0).abs() < 0.1,
                "joint {joint} {what}: reported {reported} against a spread of {spread}"
            );
        }
        assert!(
            chain.direction[a] <= ml.direction[a] && chain.point[a] <= ml.point[a],
            "joint {joint}: chain is worse than ml"
        );
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    assert!(mean(&chain.point) < mean(&ml.point));
    assert!(mean(&chain.direction) < mean(&ml.direction));
}
