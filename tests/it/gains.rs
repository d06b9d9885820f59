//! Joint gains: the maximum-likelihood angles against the commanded ones find an encoder's
//! scale error, with a standard deviation that is what it says.

use axiscal::calibration::{CalibrationOptions, Method, calibrate};
use axiscal::experiment::montecarlo::{Scenario, run_trials};
use axiscal::experiment::simulate::{Disturbances, Noise};
use axiscal::solver::{Estimator, MlOptions, SolveOptions};

fn with_gain(gain_error: f64, samples: usize) -> Scenario {
    Scenario {
        noise: Noise {
            sigma_mm: 0.3,
            samples,
        },
        disturbances: Disturbances {
            gain_error,
            ..Disturbances::default()
        },
        ..Scenario::paper()
    }
}

#[test]
fn a_joint_that_turns_three_tenths_of_a_percent_too_far_is_found() {
    let scenario = with_gain(0.003, 50);
    let report = calibrate(
        &scenario.measure(11),
        Method::Ml,
        None,
        &CalibrationOptions::default(),
    )
    .expect("solves");
    for axis in &report.axes {
        let gain = axis
            .gain
            .as_ref()
            .expect("ml with commanded angles gives a gain");
        assert!(
            (gain.error - 0.003).abs() < 3.0 * gain.scale_std,
            "joint {}: {} +- {}",
            axis.joint,
            gain.error,
            gain.scale_std
        );
        assert!(gain.significant, "joint {}: {gain:?}", axis.joint);
        assert_eq!(gain.residuals.len(), 6);
        // What is left after the scale is the noise: hundredths of a degree, not the 0.18
        // degrees a 0.3% error makes at 60 degrees.
        for r in &gain.residuals {
            assert!(r.residual_deg.abs() < 0.05, "{r:?}");
        }
    }
    // A perfect encoder is not called off.
    let clean = calibrate(
        &with_gain(0.0, 50).measure(11),
        Method::Ml,
        None,
        &CalibrationOptions::default(),
    )
    .expect("solves");
    let flagged = clean
        .axes
        .iter()
        .filter(|a| a.gain.as_ref().is_some_and(|g| g.significant))
        .count();
    assert!(
        flagged <= 1,
        "{flagged} of 4 joints flagged without a gain error"
    );
}

#[test]
fn the_gains_standard_deviation_is_what_it_says() {
    let truth = 0.002;
    let scenario = with_gain(truth, 1);
    let ml = Estimator::MaximumLikelihood(MlOptions::default());
    let options = SolveOptions {
        max_polar_error: 1.0,
        ..SolveOptions::default()
    };
    let mut within = 0;
    let mut total = 0;
    for trial in run_trials(&scenario, ml, &options, 200, 1) {
        for axis in trial.expect("solves") {
            let gain = axis.gain.expect("a gain");
            total += 1;
            if (gain.scale - (1.0 + truth)).abs() <= gain.scale_std {
                within += 1;
            }
        }
    }
    let fraction = within as f64 / total as f64;
    println!("{within} of {total} gain estimates within one reported sigma");
    // 800 estimates: 68.3% +- 1.6% (one binomial sigma); allow 3.5 of them.
    assert!(
        (fraction - 0.683).abs() < 0.058,
        "{within} of {total} within one reported sigma"
    );
}
