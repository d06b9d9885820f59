//! The estimators against the truth and against the Cramer-Rao bound, by seeded Monte Carlo
//! on the paper's protocol (docs/method.md: T-bracket, 6 x 10 deg, sigma 0.3 mm, one sample).

use axiscal::experiment::montecarlo::{Scenario, axis_errors, rms, run_trials};
use axiscal::solver::{Estimator, MlOptions, RotationEstimator, SolveOptions};

const TRIALS: u64 = 400;

/// Per joint: (joint, RMS direction error deg, RMS point error mm, RMS reported direction
/// std, RMS reported point std).
type JointSummary = (u32, f64, f64, Option<f64>, Option<f64>);

fn study(scenario: &Scenario, estimator: Estimator, trials: u64) -> Vec<JointSummary> {
    // The paper's 1% polar threshold would drop single-sample poses; compare on all of them.
    let options = SolveOptions {
        max_polar_error: 1.0,
        ..SolveOptions::default()
    };
    let truth = scenario.true_axes();
    let outcomes: Vec<_> = run_trials(scenario, estimator, &options, trials, 10_000)
        .into_iter()
        .map(|t| axis_errors(&t.expect("every trial solves"), &truth))
        .collect();
    truth
        .iter()
        .map(|(joint, _)| {
            let errors: Vec<_> = outcomes
                .iter()
                .flatten()
                .filter(|e| e.joint == *joint)
                .collect();
            assert_eq!(errors.len() as u64, trials);
            let reported = |f: fn(&axiscal::experiment::montecarlo::AxisError) -> Option<f64>| {
                errors
                    .iter()
                    .map(|e| f(e))
                    .collect::<Option<Vec<f64>>>()
                    .map(rms)
            };
            (
                *joint,
                rms(errors.iter().map(|e| e.direction_deg)),
                rms(errors.iter().map(|e| e.point_mm)),
                reported(|e| e.direction_std_deg),
                reported(|e| e.point_std_mm),
            )
        })
        .collect()
}

#[test]
fn ml_reaches_the_cramer_rao_bound_and_beats_the_paper_fourfold() {
    let scenario = Scenario::paper();
    let bound = scenario.cramer_rao();
    let ml = study(
        &scenario,
        Estimator::MaximumLikelihood(MlOptions::default()),
        TRIALS,
    );
    let paper = study(
        &scenario,
        Estimator::PerPose(RotationEstimator::LeastSquaresPolar),
        TRIALS,
    );
    let kabsch = study(
        &scenario,
        Estimator::PerPose(RotationEstimator::Kabsch),
        TRIALS,
    );
    println!("joint | CRB dir deg, pos mm | ml dir, pos | kabsch dir, pos | paper dir, pos");
    for (((joint, b), m), (p, k)) in bound.iter().zip(&ml).zip(paper.iter().zip(&kabsch)) {
        let (bd, bp) = (b.direction_std_deg(), b.point_std_mm());
        println!(
            "{joint} | {bd:.4} {bp:.3} | {:.4} {:.3} | {:.4} {:.3} | {:.4} {:.3}",
            m.1, m.2, k.1, k.2, p.1, p.2
        );
        assert_eq!(m.0, *joint);
        assert!(
            (m.1 / bd - 1.0).abs() < 0.10,
            "joint {joint}: ml direction {} vs bound {bd}",
            m.1
        );
        assert!(
            (m.2 / bp - 1.0).abs() < 0.10,
            "joint {joint}: ml point {} vs bound {bp}",
            m.2
        );
        assert!(
            p.1 >= 4.0 * m.1,
            "joint {joint}: paper {} vs ml {}",
            p.1,
            m.1
        );
        assert!(
            k.1 > m.1 && p.1 > k.1,
            "kabsch sits between the paper and ml"
        );
    }
}

#[test]
fn reported_uncertainties_match_the_monte_carlo_spread() {
    let scenario = Scenario::paper();
    // The per-pose methods' delta-method covariances cost a re-solve per coordinate: 200 trials.
    for (estimator, trials) in [
        (Estimator::MaximumLikelihood(MlOptions::default()), TRIALS),
        (Estimator::PerPose(RotationEstimator::Kabsch), 200),
        (
            Estimator::PerPose(RotationEstimator::LeastSquaresPolar),
            200,
        ),
    ] {
        for (joint, direction, point, direction_std, point_std) in
            study(&scenario, estimator, trials)
        {
            let (direction_std, point_std) = (
                direction_std.expect("every method reports"),
                point_std.expect("every method reports"),
            );
            println!(
                "{estimator:?} joint {joint}: direction {direction:.4} vs reported {direction_std:.4}; point {point:.3} vs {point_std:.3}"
            );
            assert!(
                (direction_std / direction - 1.0).abs() < 0.2,
                "{estimator:?} joint {joint} direction"
            );
            assert!(
                (point_std / point - 1.0).abs() < 0.2,
                "{estimator:?} joint {joint} point"
            );
        }
    }
}

#[test]
fn reported_dh_standard_deviations_match_the_monte_carlo_spread() {
    use axiscal::geometry::Line;
    use axiscal::geometry::UncertainLine;
    use axiscal::robot::dh::{DhOptions, dh_with_std};
    let scenario = Scenario::paper();
    let options = SolveOptions::default();
    let trials = run_trials(
        &scenario,
        Estimator::MaximumLikelihood(MlOptions::default()),
        &options,
        TRIALS,
        20_000,
    );
    // (joint, parameter) -> values and reported standard deviations over the trials.
    let mut values: std::collections::BTreeMap<(u32, usize), (Vec<f64>, Vec<f64>)> =
        Default::default();
    for trial in trials {
        let axes = trial.expect("solves");
        let lines: Vec<UncertainLine> = axes
            .iter()
            .map(|a| {
                let u = a.uncertainty.expect("ml reports");
                UncertainLine {
                    joint: a.joint,
                    line: Line::new(a.point, a.direction),
                    basis: u.covariance.basis,
                    covariance: u.covariance.covariance,
                }
            })
            .collect();
        for (row, std) in dh_with_std(&lines, None, None, &DhOptions::default()) {
            let pairs = [
                (row.a_mm, std.a_mm),
                (row.b_mm, std.b_mm),
                (row.alpha_deg, std.alpha_deg),
            ];
            for (parameter, (value, s)) in pairs.iter().enumerate() {
                if let (Some(v), Some(s)) = (value, s) {
                    let entry = values.entry((row.joint, parameter)).or_default();
                    entry.0.push(*v);
                    entry.1.push(*s);
                }
            }
        }
    }
    let mut checked = 0;
    for ((joint, parameter), (v, s)) in &values {
        // a3 is 0 in truth: |distance| is not Gaussian there, and its linearisation says so.
        if (*joint, *parameter) == (3, 0) {
            continue;
        }
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        let spread =
            (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt();
        let reported = rms(s.iter().copied());
        println!(
            "joint {joint} {}: spread {spread:.4}, reported {reported:.4}",
            ["a", "b", "alpha"][*parameter]
        );
        assert!(
            (reported / spread - 1.0).abs() < 0.2,
            "joint {joint} parameter {parameter}: {reported} vs {spread}"
        );
        checked += 1;
    }
    assert_eq!(checked, 7, "alpha3, a4, b4, alpha4, a5, b5 and alpha5");
}
