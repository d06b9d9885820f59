//! The simulator: the same experiment through a URDF or a DH chain, disturbances, DH errors.

use crate::common;

use axiscal::calibration::{CalibrationOptions, Method, calibrate};
use axiscal::experiment::paper;
use axiscal::experiment::simulate::{
    Disturbances, MountedRobot, Noise, measurements_from_rows, perturb, simulate,
};
use axiscal::robot::dh::{DhOptions, DhTable, dh_from_axes};
use axiscal::robot::{Chain, aid810, load_urdf};
use common::{protocol, repo};

fn exact() -> Noise {
    Noise {
        sigma_mm: 0.0,
        samples: 1,
    }
}

fn dh_robot(table: &DhTable) -> MountedRobot {
    MountedRobot::new(Chain::from_dh(table), "flange", "a DH robot".to_string())
        .expect("a DH robot has a flange")
}

#[test]
fn the_urdf_and_the_dh_chain_simulate_the_same_experiment() {
    let model = load_urdf(&repo("models/motoman_aid810.urdf")).expect("loads");
    let urdf = MountedRobot::new(model.chain.clone(), "tool0", "the URDF".to_string())
        .expect("tool0 exists");
    let protocol = protocol(&[1, 2, 3, 4, 5, 6]);
    let none = Disturbances::default();
    let base = paper::base_to_measurement();
    let from_urdf = simulate(
        &urdf,
        &base,
        &paper::bracket(),
        &protocol,
        &exact(),
        &none,
        1,
    );
    let from_dh = simulate(
        &dh_robot(&aid810::nominal()),
        &base,
        &paper::bracket(),
        &protocol,
        &exact(),
        &none,
        1,
    );
    assert_eq!(from_urdf.len(), 6 * 7 * 5);
    for (u, d) in from_urdf.iter().zip(&from_dh) {
        assert_eq!((u.joint, u.pose, u.marker), (d.joint, d.pose, d.marker));
        let (u, d) = (u.position.expect("seen"), d.position.expect("seen"));
        assert!((u - d).norm() < 1e-9, "{u} vs {d}");
    }
    assert!(MountedRobot::new(model.chain, "no_such_link", "the URDF".to_string()).is_err());
}

#[test]
fn occlusions_leave_markers_out_and_outliers_are_displaced() {
    let robot = dh_robot(&aid810::nominal());
    let protocol = paper::protocol();
    let noise = Noise {
        sigma_mm: 0.0,
        samples: 20,
    };
    let disturbed = Disturbances {
        occlusion: 0.2,
        outlier_rate: 0.05,
        outlier_mm: 20.0,
        ..Disturbances::default()
    };
    let base = paper::base_to_measurement();
    let rows = simulate(
        &robot,
        &base,
        &paper::bracket(),
        &protocol,
        &noise,
        &disturbed,
        3,
    );
    let clean = simulate(
        &robot,
        &base,
        &paper::bracket(),
        &protocol,
        &noise,
        &Disturbances::default(),
        3,
    );
    let occluded = rows.iter().filter(|r| r.position.is_none()).count() as f64 / rows.len() as f64;
    assert!(
        (occluded - 0.2).abs() < 0.03,
        "occluded fraction {occluded}"
    );
    let displaced: Vec<f64> = rows
        .iter()
        .zip(&clean)
        .filter_map(|(r, c)| Some((r.position? - c.position?).norm()))
        .filter(|d| *d > 1e-9)
        .collect();
    let fraction = displaced.len() as f64 / rows.len() as f64;
    assert!(
        (fraction - 0.05 * 0.8).abs() < 0.015,
        "outlier fraction {fraction}"
    );
    assert!(displaced.iter().all(|d| (d - 20.0).abs() < 1e-9));
}

/// Simulated rows average like the CSV reader averages them, spread included.
#[test]
fn simulated_samples_average_with_their_spread() {
    let noise = Noise {
        sigma_mm: 0.3,
        samples: 50,
    };
    let rows = simulate(
        &dh_robot(&aid810::table2()),
        &paper::base_to_measurement(),
        &paper::bracket(),
        &protocol(&[4]),
        &noise,
        &Disturbances::default(),
        5,
    );
    let data = measurements_from_rows(&rows, &paper::bracket());
    let observation = data.joints[0].poses[0].markers[0].as_ref().expect("seen");
    assert_eq!(observation.samples, 50);
    // The RMS distance of 3D Gaussian samples from their mean: sigma sqrt(3 (n - 1) / n).
    let expected = 0.3 * (3.0f64 * 49.0 / 50.0).sqrt();
    assert!(
        (observation.spread_mm - expected).abs() < 0.1,
        "spread {} vs {expected}",
        observation.spread_mm
    );
}

#[test]
fn random_dh_errors_are_seeded_and_recovered_from_noise_free_data() {
    let nominal = aid810::nominal();
    let a = perturb(&nominal, 1.0, 0.5, 7);
    assert_eq!(a, perturb(&nominal, 1.0, 0.5, 7));
    assert_ne!(a, perturb(&nominal, 1.0, 0.5, 8));
    let protocol = protocol(&[1, 2, 3, 4, 5, 6]);
    let base = paper::base_to_measurement();
    let rows = simulate(
        &dh_robot(&a),
        &base,
        &paper::bracket(),
        &protocol,
        &exact(),
        &Disturbances::default(),
        1,
    );
    let data = measurements_from_rows(&rows, &paper::bracket());
    let report =
        calibrate(&data, Method::Ml, None, &CalibrationOptions::default()).expect("solves");
    // The truth: the perturbed chain's own line geometry (b of parallel-ish pairs is convention).
    let true_axes: Vec<_> = Chain::from_dh(&a)
        .axes(&protocol.home_deg)
        .into_iter()
        .map(|(j, l)| (j, l.transformed(&base)))
        .collect();
    let truth = dh_from_axes(&true_axes, None, None, &[], &DhOptions::default());
    for row in &report.dh {
        let t = truth.iter().find(|t| t.joint == row.joint).expect("row");
        for (got, want) in [
            (row.a_mm, t.a_mm),
            (row.b_mm, t.b_mm),
            (row.alpha_deg, t.alpha_deg),
        ] {
            if let (Some(g), Some(w)) = (got, want) {
                assert!((g - w).abs() < 1e-6, "joint {}: {g} vs {w}", row.joint);
            }
        }
    }
    // Away from parallel neighbours, the chain's own a and alpha come back.
    for row in report.dh.iter().filter(|r| r.beta_deg.is_none()) {
        let link = &a.links[row.joint as usize - 1];
        assert!(
            (row.a_mm.expect("a") - link.a_mm).abs() < 1e-6,
            "joint {}",
            row.joint
        );
        assert!(
            (row.alpha_deg.expect("alpha") - link.alpha_deg).abs() < 1e-6,
            "joint {}",
            row.joint
        );
    }
}
