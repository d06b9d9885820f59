//! The estimators against the truth and against the Cramer-Rao bound, by seeded Monte Carlo
//! on the paper's protocol (METHOD.md: T-bracket, 6 x 10 deg, sigma 0.3 mm, one sample).

use axiscal::montecarlo::{Scenario, axis_errors, rms, run_trials};
use axiscal::solver::{Estimator, MlOptions, RotationEstimator, SolveOptions};

const TRIALS: u64 = 400;

/// Per joint: (RMS direction error deg, RMS point error mm, RMS reported direction std,
/// RMS reported point std).
fn study(scenario: &Scenario, estimator: Estimator) -> Vec<(u32, f64, f64, Option<f64>, Option<f64>)> {
    // The paper's 1% polar threshold would drop single-sample poses; compare on all of them.
    let options = SolveOptions { max_polar_error: 1.0, ..SolveOptions::default() };
    let truth = scenario.true_axes();
    let trials: Vec<_> = run_trials(scenario, estimator, &options, TRIALS, 10_000)
        .into_iter()
        .map(|t| axis_errors(&t.expect("every trial solves"), &truth))
        .collect();
    truth
        .iter()
        .map(|(joint, _)| {
            let errors: Vec<_> = trials.iter().flatten().filter(|e| e.joint == *joint).collect();
            assert_eq!(errors.len() as u64, TRIALS);
            let reported = |f: fn(&axiscal::montecarlo::AxisError) -> Option<f64>| {
                errors.iter().map(|e| f(e)).collect::<Option<Vec<f64>>>().map(rms)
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
    let ml = study(&scenario, Estimator::MaximumLikelihood(MlOptions::default()));
    let paper = study(&scenario, Estimator::PerPose(RotationEstimator::LeastSquaresPolar));
    let kabsch = study(&scenario, Estimator::PerPose(RotationEstimator::Kabsch));
    println!("joint | CRB dir deg, pos mm | ml dir, pos | kabsch dir, pos | paper dir, pos");
    for (((joint, b), m), (p, k)) in bound.iter().zip(&ml).zip(paper.iter().zip(&kabsch)) {
        let (bd, bp) = (b.direction_std_deg(), b.point_std_mm());
        println!(
            "{joint} | {bd:.4} {bp:.3} | {:.4} {:.3} | {:.4} {:.3} | {:.4} {:.3}",
            m.1, m.2, k.1, k.2, p.1, p.2
        );
        assert_eq!(m.0, *joint);
        assert!((m.1 / bd - 1.0).abs() < 0.10, "joint {joint}: ml direction {} vs bound {bd}", m.1);
        assert!((m.2 / bp - 1.0).abs() < 0.10, "joint {joint}: ml point {} vs bound {bp}", m.2);
        assert!(p.1 >= 4.0 * m.1, "joint {joint}: paper {} vs ml {}", p.1, m.1);
        assert!(k.1 > m.1 && p.1 > k.1, "kabsch sits between the paper and ml");
    }
}

#[test]
fn reported_uncertainties_match_the_monte_carlo_spread() {
    let scenario = Scenario::paper();
    for (joint, direction, point, direction_std, point_std) in
        study(&scenario, Estimator::MaximumLikelihood(MlOptions::default()))
    {
        let (direction_std, point_std) = (direction_std.expect("ml reports"), point_std.expect("ml reports"));
        println!("{joint}: direction {direction:.4} vs reported {direction_std:.4}; point {point:.3} vs {point_std:.3}");
        assert!((direction_std / direction - 1.0).abs() < 0.2, "joint {joint} direction");
        assert!((point_std / point - 1.0).abs() < 0.2, "joint {joint} point");
    }
}
