//! The simulator: the same experiment through a URDF or a DH chain, disturbances, DH errors.

use std::path::Path;

use axiscal::calibrate::{CalibrationOptions, Method, calibrate};
use axiscal::dh::{DhOptions, dh_from_axes};
use axiscal::model::load_urdf;
use axiscal::montecarlo::measurements_from_rows;
use axiscal::simulate::{
    Camera, Disturbances, MountedUrdf, Protocol, aid810_nominal, paper_base_pose, perturb,
    simulate, t_bracket,
};

fn exact() -> Camera {
    Camera {
        sigma_mm: 0.0,
        samples: 1,
    }
}

#[test]
fn the_urdf_and_the_dh_chain_simulate_the_same_experiment() {
    let model =
        load_urdf(&Path::new(env!("CARGO_MANIFEST_DIR")).join("models/motoman_aid810.urdf"))
            .expect("loads");
    let urdf = MountedUrdf::new(&model, "tool0").expect("tool0 exists");
    let protocol = Protocol {
        joints: vec![1, 2, 3, 4, 5, 6],
        ..Protocol::paper_wrist()
    };
    let none = Disturbances::default();
    let from_urdf = simulate(
        &urdf,
        &paper_base_pose(),
        &t_bracket(),
        &protocol,
        &exact(),
        &none,
        1,
    );
    let from_dh = simulate(
        &aid810_nominal(),
        &paper_base_pose(),
        &t_bracket(),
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
    assert!(MountedUrdf::new(&model, "no_such_link").is_err());
}

#[test]
fn occlusions_leave_markers_out_and_outliers_are_displaced() {
    let robot = aid810_nominal();
    let protocol = Protocol::paper_wrist();
    let camera = Camera {
        sigma_mm: 0.0,
        samples: 20,
    };
    let disturbed = Disturbances {
        occlusion: 0.2,
        outlier_rate: 0.05,
        outlier_mm: 20.0,
    };
    let rows = simulate(
        &robot,
        &paper_base_pose(),
        &t_bracket(),
        &protocol,
        &camera,
        &disturbed,
        3,
    );
    let clean = simulate(
        &robot,
        &paper_base_pose(),
        &t_bracket(),
        &protocol,
        &camera,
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

#[test]
fn random_dh_errors_are_seeded_and_recovered_from_noise_free_data() {
    let nominal = aid810_nominal();
    let a = perturb(&nominal, 1.0, 0.5, 7);
    assert_eq!(a, perturb(&nominal, 1.0, 0.5, 7));
    assert_ne!(a, perturb(&nominal, 1.0, 0.5, 8));
    let protocol = Protocol {
        joints: vec![1, 2, 3, 4, 5, 6],
        ..Protocol::paper_wrist()
    };
    let rows = simulate(
        &a,
        &paper_base_pose(),
        &t_bracket(),
        &protocol,
        &exact(),
        &Disturbances::default(),
        1,
    );
    let data = measurements_from_rows(&rows, &t_bracket());
    let report =
        calibrate(&data, Method::Ml, None, &CalibrationOptions::default()).expect("solves");
    // The truth: the perturbed chain's own line geometry (b of parallel-ish pairs is convention).
    let truth = dh_from_axes(
        &a.axes(&paper_base_pose(), &protocol.home_deg),
        None,
        None,
        &[],
        &DhOptions::default(),
    );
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
