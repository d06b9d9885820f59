use super::*;

/// Four markers turned about the z axis through (10, 0, 0) to four angles, each position
/// off by a few hundredths of a mm (a fixed pattern, so that the fit has residuals), and
/// `outlier` mm added to one observation; with a start some degrees and mm away.
fn turned_markers(outlier: f64) -> (Vec<Observation>, MlStart) {
    let axis = Vector3::z();
    let point = Vector3::new(10.0, 0.0, 0.0);
    let markers = [
        Vector3::new(100.0, 0.0, 0.0),
        Vector3::new(0.0, 80.0, 20.0),
        Vector3::new(-60.0, -40.0, 50.0),
        Vector3::new(30.0, 30.0, -40.0),
    ];
    let angles = [0.0, 0.3, 0.6, 0.9];
    let mut observations = Vec::new();
    for (pose, &angle) in angles.iter().enumerate() {
        for (marker, p) in markers.iter().enumerate() {
            let wobble = 0.03 * ((pose * 4 + marker) as f64).sin();
            observations.push(Observation {
                pose,
                marker,
                position: rotation_about(&axis, angle) * (p - point)
                    + point
                    + Vector3::new(wobble, -wobble, 0.5 * wobble),
                information: Matrix3::identity(),
            });
        }
    }
    observations[9].position.x += outlier;
    let start = MlStart {
        direction: Vector3::new(0.05, -0.03, 1.0),
        point: Vector3::new(12.0, 1.0, 0.0),
        angles: vec![0.0, 0.28, 0.62, 0.88],
    };
    (observations, start)
}

#[test]
fn a_fit_still_moving_at_its_bound_is_not_converged_not_an_answer() {
    let (observations, start) = turned_markers(0.0);
    let fit = |steps| {
        fit_axis_within(
            &observations,
            4,
            &start,
            &MlOptions::default(),
            false,
            IterationBounds { steps, rounds: 1 },
        )
    };
    assert_eq!(
        fit(1),
        Err(MlFailure::NotConverged {
            fit: "Levenberg-Marquardt",
            iterations: 1,
            limit: "MAX_ML_ITERATIONS",
        })
    );
    let converged = fit(MAX_ML_ITERATIONS).expect("converges");
    assert!(
        converged.iterations < 20,
        "{} iterations",
        converged.iterations
    );
    assert!(converged.direction.z > 0.9999, "{}", converged.direction);
}

#[test]
fn robust_weights_that_have_not_settled_at_the_bound_are_not_converged() {
    let (observations, start) = turned_markers(20.0);
    let options = MlOptions {
        robust: Some(RobustLoss::Cauchy),
    };
    let fit = |rounds| {
        fit_axis_within(
            &observations,
            4,
            &start,
            &options,
            false,
            IterationBounds {
                steps: MAX_ML_ITERATIONS,
                rounds,
            },
        )
    };
    assert_eq!(
        fit(1),
        Err(MlFailure::NotConverged {
            fit: "robust reweighting",
            iterations: 1,
            limit: "MAX_ROBUST_ROUNDS",
        })
    );
    // Reweighting converges linearly: here its weights change 0.75 times as much each
    // round, and settle (below 1e-6) after 30 rounds and within 60.
    assert!(fit(30).is_err());
    assert!(fit(60).is_ok());
    let settled = fit(MAX_ROBUST_ROUNDS).expect("the weights settle");
    assert!(
        settled.weights[9] < 0.1,
        "the outlier's weight {}",
        settled.weights[9]
    );
}
