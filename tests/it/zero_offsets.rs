//! DH theta at home: the joint zero offsets a calibration reports, recovered from the axes of
//! a DH robot with known thetas, and their standard deviations against the Monte Carlo spread.

use axiscal::experiment::montecarlo::{Scenario, rms, run_trials};
use axiscal::geometry::UncertainLine;
use axiscal::geometry::{Line, wrap_deg};
use axiscal::robot::Chain;
use axiscal::robot::dh::{DhLink, DhOptions, DhTable, dh_from_axes, dh_with_std};
use axiscal::solver::{Estimator, MlOptions, SolveOptions};

fn link(a_mm: f64, b_mm: f64, alpha_deg: f64, theta_offset_deg: f64) -> DhLink {
    DhLink {
        a_mm,
        b_mm,
        alpha_deg,
        theta_offset_deg,
    }
}

#[test]
fn theta_at_home_is_the_dh_theta_offset_plus_the_home_angle() {
    let table = DhTable {
        links: vec![
            link(30.0, 400.0, 80.0, 0.0),
            link(500.0, 20.0, -10.0, 7.5),
            link(40.0, -60.0, 95.0, -123.0),
            link(12.0, 700.0, -88.0, 33.25),
            link(8.0, 90.0, 91.0, 179.0),
            link(0.0, 50.0, 0.0, 0.0),
        ],
    };
    let home = [5.0, -20.0, 40.0, 10.0, -70.0, 0.0];
    let axes = Chain::from_dh(&table).axes(&home);
    let rows = dh_from_axes(&axes, None, None, &[], &DhOptions::default());
    for row in &rows {
        let i = row.joint as usize - 1;
        match row.joint {
            // Joint 1 has no previous axis, joint 6 no next one.
            1 | 6 => assert_eq!(row.theta_deg, None, "joint {}", row.joint),
            _ => {
                let expected = table.links[i].theta_offset_deg + home[i];
                let got = row.theta_deg.expect("defined");
                assert!(
                    wrap_deg(got - expected).abs() < 1e-9,
                    "joint {}: {got} vs {expected}",
                    row.joint
                );
            }
        }
    }
    assert_eq!(rows.iter().filter(|r| r.theta_deg.is_some()).count(), 4);
}

#[test]
fn theta_is_undefined_next_to_parallel_axes() {
    let table = DhTable {
        links: vec![
            link(30.0, 400.0, 80.0, 0.0),
            link(500.0, 20.0, 0.0, 7.5),
            link(40.0, -60.0, 95.0, -123.0),
            link(12.0, 700.0, -88.0, 33.25),
        ],
    };
    let rows = dh_from_axes(
        &Chain::from_dh(&table).axes(&[]),
        None,
        None,
        &[],
        &DhOptions::default(),
    );
    // Axes 2 and 3 are parallel: theta 2 and theta 3 each need that pair's normal.
    let theta = |j: u32| rows.iter().find(|r| r.joint == j).and_then(|r| r.theta_deg);
    assert_eq!(theta(2), None);
    assert_eq!(theta(3), None);
}

#[test]
fn reported_theta_standard_deviations_match_the_monte_carlo_spread() {
    const TRIALS: u64 = 200;
    let scenario = Scenario::paper();
    let trials = run_trials(
        &scenario,
        Estimator::MaximumLikelihood(MlOptions::default()),
        &SolveOptions::default(),
        TRIALS,
        30_000,
    );
    let truth = dh_from_axes(
        &scenario.true_axes(),
        None,
        None,
        &[],
        &DhOptions::default(),
    );
    let mut values: std::collections::BTreeMap<u32, (Vec<f64>, Vec<f64>)> = Default::default();
    for trial in trials {
        let lines: Vec<UncertainLine> = trial
            .expect("solves")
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
        for (row, std) in dh_with_std(&lines, Some(&truth), None, &DhOptions::default()) {
            if let (Some(theta), Some(s)) = (row.theta_deg, std.theta_deg) {
                let entry = values.entry(row.joint).or_default();
                entry.0.push(theta);
                entry.1.push(s);
            }
        }
    }
    // Joints 3 to 6 measured: theta 4 and theta 5 have both neighbours.
    assert_eq!(values.keys().copied().collect::<Vec<_>>(), [4, 5]);
    for (joint, (v, s)) in &values {
        assert_eq!(
            v.len(),
            TRIALS as usize,
            "joint {joint}: defined in every trial"
        );
        let true_theta = truth
            .iter()
            .find(|r| r.joint == *joint)
            .and_then(|r| r.theta_deg)
            .expect("truth");
        let offsets: Vec<f64> = v.iter().map(|t| wrap_deg(t - true_theta)).collect();
        let mean = offsets.iter().sum::<f64>() / offsets.len() as f64;
        let spread = (offsets.iter().map(|x| (x - mean).powi(2)).sum::<f64>()
            / (offsets.len() - 1) as f64)
            .sqrt();
        let reported = rms(s.iter().copied());
        println!(
            "joint {joint} theta: spread {spread:.4} deg, reported {reported:.4} deg, bias {mean:.4} deg"
        );
        assert!(
            (reported / spread - 1.0).abs() < 0.1,
            "joint {joint}: {reported} vs {spread}"
        );
        assert!(
            mean.abs() < 4.0 * spread / (TRIALS as f64).sqrt(),
            "joint {joint}: unbiased"
        );
    }
}
