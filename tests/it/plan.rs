//! Experiment planning from the Cramer-Rao bound.

use std::path::Path;

use axiscal::assets::{AID810_URDF, MARKER_SETS as BUNDLED};
use axiscal::experiment::plan::{Experiment, plan};
use axiscal::io::markers::{load_marker_set, parse_marker_set};
use axiscal::robot::parse_urdf;
use axiscal::solver::NoiseModel;

fn experiment() -> Experiment {
    Experiment {
        joints: vec![3, 4, 5, 6],
        home_deg: vec![0.0, 0.0, 0.0, 0.0, 30.0, 0.0],
        steps: 6,
        step_deg: 10.0,
        noise: NoiseModel::Isotropic { sigma_mm: 0.3 },
        samples: 1,
    }
}

#[test]
fn every_bundled_marker_set_parses() {
    for (name, _) in BUNDLED {
        let set = load_marker_set(name).expect("bundled sets are valid");
        assert_eq!(set.frame, "tool0");
        assert!(set.markers.len() >= 5, "{name}");
    }
    let e = parse_marker_set("{\"name\": \"x\"}", Path::new("x.json")).expect_err("no markers");
    assert!(e.to_string().contains("x.json"));
    let e = load_marker_set("/nonexistent.json").expect_err("missing");
    assert!(e.hint.contains("t-bracket"));
}

#[test]
fn bounds_scale_with_noise_samples_and_arc() {
    let model = parse_urdf(AID810_URDF, Path::new("aid810.urdf")).expect("bundled model");
    let bracket = load_marker_set("t-bracket").expect("bundled");
    let base = plan(&model, &bracket, &experiment()).expect("plans");
    let quieter = plan(
        &model,
        &bracket,
        &Experiment {
            noise: NoiseModel::Isotropic { sigma_mm: 0.1 },
            samples: 9,
            ..experiment()
        },
    )
    .expect("plans");
    for (a, b) in base.axes.iter().zip(&quieter.axes) {
        // sigma / sqrt(samples): 0.3 -> 0.1 / 3.
        assert!((b.direction_std_deg / a.direction_std_deg - 1.0 / 9.0).abs() < 1e-9);
        assert!((b.point_std_mm / a.point_std_mm - 1.0 / 9.0).abs() < 1e-9);
    }
    // Doubling the arc (6 x 20 deg) helps the direction by between arc^-1 and arc^-2 (docs/method.md:
    // roughly arc^-1.5; the exponent depends on how far the markers sit from the axis).
    let wider = plan(
        &model,
        &bracket,
        &Experiment {
            step_deg: 20.0,
            ..experiment()
        },
    )
    .expect("plans");
    for (a, b) in base.axes.iter().zip(&wider.axes) {
        let gain = a.direction_std_deg / b.direction_std_deg;
        assert!((1.7..3.6).contains(&gain), "joint {}: gain {gain}", a.joint);
    }
    // DH bounds exist for what the axes determine: b4, b5 and every a and alpha of 3..5.
    let joint4 = base.dh.iter().find(|r| r.joint == 4).expect("row 4");
    assert!(
        joint4.a_std_mm.is_some() && joint4.b_std_mm.is_some() && joint4.alpha_std_deg.is_some()
    );
    assert!(
        base.dh
            .iter()
            .find(|r| r.joint == 3)
            .expect("row 3")
            .b_std_mm
            .is_none()
    );
}

#[test]
fn markers_must_move_with_the_joint() {
    let model = parse_urdf(AID810_URDF, Path::new("aid810.urdf")).expect("bundled model");
    let text = r#"{"name": "on the turret", "frame": "link_1",
        "markers": [{"name": "A", "position_mm": [100, 0, 0]}, {"name": "B", "position_mm": [0, 100, 0]},
                    {"name": "C", "position_mm": [0, 0, 100]}, {"name": "D", "position_mm": [50, 50, 50]}]}"#;
    let turret = parse_marker_set(text, Path::new("turret.json")).expect("valid");
    let e = plan(&model, &turret, &experiment()).expect_err("link_1 does not move with joint 3");
    assert!(
        e.to_string().contains("does not move when joint 3 turns"),
        "{e}"
    );
    let elsewhere = parse_marker_set(&text.replace("link_1", "no_such_link"), Path::new("x.json"))
        .expect("valid");
    let e = plan(&model, &elsewhere, &experiment()).expect_err("unknown link");
    assert!(e.to_string().contains("no_such_link"), "{e}");
}

#[cfg(feature = "cli")]
#[test]
fn plan_writes_an_object_that_names_its_format() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("plan.json");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_axiscal"))
        .args([
            "plan",
            "--markers",
            "t-bracket,cube",
            "--samples",
            "5",
            "-o",
        ])
        .arg(&path)
        .output()
        .expect("runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).expect("written")).expect("json");
    assert_eq!(json["format"], "axiscal-plan");
    assert_eq!(json["format_version"], 1);
    assert_eq!(json["joints"], serde_json::json!([3, 4, 5, 6]));
    assert_eq!(json["samples"], 5);
    assert_eq!(json["noise"]["model"], "isotropic");
    let sets = json["marker_sets"].as_array().expect("the marker sets");
    let names: Vec<&str> = sets
        .iter()
        .filter_map(|s| s["marker_set"].as_str())
        .collect();
    assert_eq!(names, ["T-bracket", "cube"]);
    // The bounds are the library's.
    let model = parse_urdf(AID810_URDF, Path::new("aid810.urdf")).expect("urdf");
    let experiment = Experiment {
        samples: 5,
        ..experiment()
    };
    let bounds = plan(&model, &load_marker_set("cube").expect("cube"), &experiment).expect("plan");
    for (axis, written) in bounds
        .axes
        .iter()
        .zip(sets[1]["axes"].as_array().expect("axes"))
    {
        assert_eq!(written["joint"], axis.joint);
        let std = written["direction_std_deg"].as_f64().expect("a number");
        assert!(
            (std - axis.direction_std_deg).abs() <= 1e-12 * std,
            "{std} {axis:?}"
        );
    }
}
