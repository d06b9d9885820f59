//! `compare` on calibrations of known robots: unchanged robots are flagged in about alpha of
//! seeded pairs, with d^2 distributed as chi-squared with 4 degrees of freedom; one tilted
//! axis is found, alone, with the DH change it must make; a camera set up anew is refused, or
//! fitted away with --align without the tilted axis dragging the fit.

mod common;

use std::process::Command;

use axiscal::calibration::compare::{CompareError, CompareOptions, compare};
use axiscal::calibration::report::Report;
use axiscal::calibration::{CalibrationOptions, Method, calibrate};
use axiscal::experiment::montecarlo::Scenario;
use axiscal::experiment::simulate::{MountedRobot, Noise};
use axiscal::robot::{Chain, RobotModel, XacroInputs, aid810, load_model_or_bundled};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// The paper's protocol with 50 samples per pose: a joint's direction sigma near 0.01 deg.
fn scenario() -> Scenario {
    Scenario {
        noise: Noise {
            sigma_mm: 0.3,
            samples: 50,
        },
        ..Scenario::paper()
    }
}

/// The Table 2 robot with joint 6's axis tilted by `deg` (the twist between axes 5 and 6).
fn tilted(deg: f64) -> Scenario {
    let mut table = aid810::table2();
    table.links[4].alpha_deg += deg;
    Scenario {
        robot: MountedRobot::new(Chain::from_dh(&table), "flange", "tilted".to_string())
            .expect("mounts"),
        ..scenario()
    }
}

fn report(scenario: &Scenario, seed: u64, model: Option<&RobotModel>) -> Report {
    calibrate(
        &scenario.measure(seed),
        Method::Ml,
        model,
        &CalibrationOptions::default(),
    )
    .expect("solves")
}

#[test]
fn an_unchanged_robot_is_flagged_in_about_alpha_of_pairs() {
    let scenario = scenario();
    let pairs = 100;
    let alpha = 0.2;
    let (mut flagged, mut d2) = (0usize, Vec::new());
    let mut flagged_at_default = 0;
    for k in 0..pairs {
        let old = report(&scenario, 1000 + 2 * k, None);
        let new = report(&scenario, 1001 + 2 * k, None);
        let options = CompareOptions {
            alpha,
            ..CompareOptions::default()
        };
        let c = compare(&old, &new, &options).expect("compares");
        flagged += usize::from(!c.changed.is_empty());
        d2.extend(c.joints.iter().map(|j| j.d2));
        let strict = compare(&old, &new, &CompareOptions::default()).expect("compares");
        flagged_at_default += usize::from(!strict.changed.is_empty());
    }
    // Bonferroni keeps the robot-wide rate at or a little below alpha (here 0.2 over 4
    // joints: 1 - (1 - 0.05)^4 = 0.185 for independent joints).
    let rate = flagged as f64 / pairs as f64;
    assert!((0.09..=0.29).contains(&rate), "flagged in {rate} of pairs");
    assert!(
        flagged_at_default <= 2,
        "{flagged_at_default} of {pairs} at alpha 0.001"
    );
    // d^2 is chi-squared with 4 dof: mean 4, variance 8 (so the mean of 400 is 4 +- 0.14).
    let mean = d2.iter().sum::<f64>() / d2.len() as f64;
    assert!((3.5..4.6).contains(&mean), "mean d2 {mean}");
    let above_95 = d2.iter().filter(|&&d| d > 9.4877).count() as f64 / d2.len() as f64;
    eprintln!(
        "{pairs} pairs: flagged {rate} at alpha {alpha}, {flagged_at_default} at 0.001; mean d2 {mean:.3}, {above_95} above the 95% quantile"
    );
    assert!(
        (0.02..0.09).contains(&above_95),
        "{above_95} above the 95% quantile"
    );
}

#[test]
fn a_tilted_axis_is_found_alone_with_the_dh_change_it_makes() {
    let old = report(&scenario(), 7, None);
    let new = report(&tilted(0.2), 8, None);
    let c = compare(&old, &new, &CompareOptions::default()).expect("compares");
    assert_eq!(c.changed, [6], "{}", c.text());
    let joint6 = c.joints.iter().find(|j| j.joint == 6).expect("joint 6");
    assert!(
        (joint6.direction_change_deg - 0.2).abs() < 3.0 * joint6.direction_std_deg,
        "{joint6:?}"
    );
    assert!(joint6.direction_std_deg < 0.03, "{joint6:?}");
    // The twist between axes 5 and 6 is joint 5's alpha: it moves by the tilt; joint 4's
    // parameters do not move.
    let alpha5 =
        c.dh.iter()
            .find(|d| d.joint == 5 && d.parameter == "alpha_deg")
            .expect("alpha 5");
    let std = alpha5.std.expect("a sigma");
    assert!((alpha5.change - 0.2).abs() < 3.0 * std, "{alpha5:?}");
    for d in c.dh.iter().filter(|d| d.joint == 4) {
        assert!(
            d.change.abs() < 4.0 * d.std.expect("a sigma"),
            "joint 4 {} moved: {d:?}",
            d.parameter
        );
    }
}

#[test]
fn a_camera_set_up_anew_is_refused_or_fitted_away() {
    let model = load_model_or_bundled(None, &XacroInputs::default()).expect("bundled model");
    let old = report(&scenario(), 21, Some(&model));
    let moved_camera = Isometry3::from_parts(
        Translation3::new(120.0, -60.0, 35.0),
        UnitQuaternion::from_scaled_axis(Vector3::new(0.05, -0.1, 0.2)),
    ) * scenario().measurement_from_base;
    let new = report(
        &Scenario {
            measurement_from_base: moved_camera,
            ..tilted(0.2)
        },
        22,
        Some(&model),
    );
    match compare(&old, &new, &CompareOptions::default()) {
        Err(CompareError::DifferentFrames { translation_mm, .. }) => {
            assert!(translation_mm > 50.0, "{translation_mm}")
        }
        other => panic!("not refused: {other:?}"),
    }
    let options = CompareOptions {
        align: true,
        ..CompareOptions::default()
    };
    // Another robot is refused even with --align.
    let mut other_robot = new.clone();
    if let Some(nominal) = other_robot.nominal.as_mut() {
        nominal.dh[1].a_mm = nominal.dh[1].a_mm.map(|a| a + 5.0);
    }
    assert!(matches!(
        compare(&old, &other_robot, &options),
        Err(CompareError::DifferentModels { .. })
    ));
    let c = compare(&old, &new, &options).expect("aligns");
    let alignment = c.alignment.as_ref().expect("an alignment");
    assert_eq!(alignment.joints, [3, 4, 5], "{}", c.text());
    assert_eq!(c.changed, [6], "{}", c.text());
    // The fit undoes the camera's move: 0.23 rad is 13.2 degrees.
    let expected_deg = Vector3::new(0.05f64, -0.1, 0.2).norm().to_degrees();
    assert!(
        (alignment.rotation_deg - expected_deg).abs() < 0.05,
        "{}",
        alignment.rotation_deg
    );
}

#[test]
fn the_command_exits_3_on_a_change_and_0_without() {
    let dir = tempfile::tempdir().expect("temp dir");
    let write = |name: &str, report: &Report| {
        let path = dir.path().join(name);
        std::fs::write(&path, serde_json::to_vec(report).expect("json")).expect("write");
        path
    };
    let old = write("old.json", &report(&scenario(), 31, None));
    let same = write("same.json", &report(&scenario(), 32, None));
    let tilted = write("tilted.json", &report(&tilted(0.2), 33, None));
    let run = |args: &[&std::path::Path], extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_axiscal"))
            .arg("compare")
            .args(args)
            .args(extra)
            .output()
            .expect("runs")
    };
    let out = run(&[&old, &same], &[]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("no joint changed"));
    let changes = dir.path().join("changes.json");
    let out = run(&[&old, &tilted], &["-o", changes.to_str().expect("utf-8")]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(3), "{stdout}");
    assert!(
        stdout.contains("CHANGED") && stdout.contains("changed: joint(s) [6]"),
        "{stdout}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&changes).expect("written")).expect("json");
    assert_eq!(json["changed"], serde_json::json!([6]));
    // Bad input is 1: a file that is no report, an alpha out of range.
    let not_a_report = dir.path().join("plan.json");
    std::fs::write(
        &not_a_report,
        "{\n  \"method\": \"ml\",\n  \"axes\": 3\n}\n",
    )
    .expect("write");
    let out = run(&[&old, &not_a_report], &[]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("plan.json:") && stderr.contains("not an axiscal report"),
        "{stderr}"
    );
    let out = run(&[&old, &same], &["--alpha", "1.5"]);
    assert_eq!(out.status.code(), Some(1));
}
