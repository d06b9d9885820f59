//! Seeded Monte Carlo of the paper's method on its own protocol: the errors are what the
//! maths says they are, and they scale with the camera noise.

use axiscal::experiment::montecarlo::{Scenario, axis_errors};
use axiscal::experiment::simulate::Noise;
use axiscal::solver::{Estimator, RotationEstimator, SolveOptions, solve};

/// RMS direction error (deg) and RMS distance of the estimated point from the true axis (mm),
/// per joint 3..6, over `trials` seeds.
fn paper_errors(sigma_mm: f64, trials: u64) -> Vec<(f64, f64)> {
    let scenario = Scenario {
        noise: Noise {
            sigma_mm,
            samples: 1,
        },
        ..Scenario::paper()
    };
    let truth = scenario.true_axes();
    // Single samples: at sigma 0.3 some poses exceed the paper's 1% polar threshold; keep all.
    let options = SolveOptions {
        max_polar_error: 1.0,
        uncertainties: false,
        ..SolveOptions::default()
    };
    let paper = Estimator::PerPose(RotationEstimator::LeastSquaresPolar);
    let mut sums = vec![(0.0, 0.0); scenario.protocol.joints.len()];
    for seed in 0..trials {
        let axes = solve(&scenario.measure(1000 + seed), paper, &options).expect("solvable");
        for (sum, error) in sums.iter_mut().zip(axis_errors(&axes, &truth)) {
            sum.0 += error.direction_deg * error.direction_deg;
            sum.1 += error.point_mm * error.point_mm;
        }
    }
    sums.iter()
        .map(|(a, p)| ((a / trials as f64).sqrt(), (p / trials as f64).sqrt()))
        .collect()
}

#[test]
fn paper_method_errors_match_the_known_figures_and_scale_with_noise() {
    let at_03 = paper_errors(0.3, 100);
    let at_01 = paper_errors(0.1, 100);
    println!("sigma 0.3: {at_03:?}\nsigma 0.1: {at_01:?}");
    for ((d3, p3), (d1, p1)) in at_03.iter().zip(&at_01) {
        // docs/method.md measured 0.58-0.73 deg and 2.0-6.6 mm on a similar T-bracket.
        assert!((0.45..1.2).contains(d3), "direction RMS {d3} deg");
        assert!((0.5..10.0).contains(p3), "position RMS {p3} mm");
        // Linear in sigma: a third of the noise, a third of the error (within Monte Carlo spread).
        assert!(
            (2.4..3.6).contains(&(d3 / d1)),
            "direction ratio {}",
            d3 / d1
        );
        assert!(
            (2.4..3.6).contains(&(p3 / p1)),
            "position ratio {}",
            p3 / p1
        );
    }
}
