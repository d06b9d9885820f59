//! `compare` on calibrations of known robots: unchanged robots are flagged in about alpha of
//! seeded pairs, with d^2 distributed as chi-squared with 4 degrees of freedom; one tilted
//! axis is found, alone, with the DH change it must make; a camera set up anew is refused, or
//! fitted away with --align without the tilted axis dragging the fit, and without a model it
//! is said to be one rigid motion; a report whose covariance is not one, or of a newer format,
//! is refused by name.

#[cfg(feature = "cli")]
use std::path::{Path, PathBuf};
#[cfg(feature = "cli")]
use std::process::Command;

use axiscal::calibration::compare::{CompareError, CompareOptions, compare};
use axiscal::calibration::report::Report;
use axiscal::calibration::{CalibrationOptions, Method, calibrate};
use axiscal::experiment::montecarlo::Scenario;
use axiscal::experiment::simulate::{MountedRobot, Noise};
use axiscal::robot::{Chain, RobotModel, XacroInputs, aid810, load_model_or_bundled};
#[cfg(feature = "cli")]
use nalgebra::Matrix4;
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
    ) * scenario().base_to_measurement;
    let new = report(
        &Scenario {
            base_to_measurement: moved_camera,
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

#[cfg(feature = "cli")]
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

#[test]
fn a_moved_camera_without_a_model_is_said_to_be_one_rigid_motion() {
    // Without --model no base fit tells the frames apart: every joint is flagged, but one
    // rigid motion lays every axis on its old one, and the comparison says so.
    let moved_camera = Isometry3::from_parts(
        Translation3::new(120.0, -60.0, 35.0),
        UnitQuaternion::from_scaled_axis(Vector3::new(0.05, -0.1, 0.2)),
    ) * scenario().base_to_measurement;
    let moved = |scenario: Scenario| Scenario {
        base_to_measurement: moved_camera,
        ..scenario
    };
    let old = report(&scenario(), 41, None);
    let new = report(&moved(scenario()), 42, None);
    let c = compare(&old, &new, &CompareOptions::default()).expect("compares");
    assert_eq!(c.changed, [3, 4, 5, 6], "{}", c.text());
    let motion = c.one_rigid_motion.as_ref().expect("one rigid motion");
    assert_eq!(motion.joints, [3, 4, 5, 6]);
    let expected_deg = Vector3::new(0.05f64, -0.1, 0.2).norm().to_degrees();
    assert!(
        (motion.rotation_deg - expected_deg).abs() < 0.05,
        "{}",
        motion.rotation_deg
    );
    let text = c.text();
    assert!(
        text.contains("one rigid motion")
            && text.contains("camera moved")
            && text.contains("--align")
            && text.contains("--model"),
        "{text}"
    );
    // With --align the same reports show no change, and say nothing of a motion.
    let aligned = CompareOptions {
        align: true,
        ..CompareOptions::default()
    };
    let c = compare(&old, &new, &aligned).expect("aligns");
    assert!(c.changed.is_empty(), "{}", c.text());
    assert!(c.one_rigid_motion.is_none());
    // A robot that changed as well as the camera fits no one motion: nothing is said.
    let both = report(&moved(tilted(0.2)), 43, None);
    let c = compare(&old, &both, &CompareOptions::default()).expect("compares");
    assert!(!c.changed.is_empty());
    assert!(c.one_rigid_motion.is_none(), "{}", c.text());
    // Unmoved and unchanged: nothing flagged, nothing to say.
    let same = report(&scenario(), 44, None);
    let c = compare(&old, &same, &CompareOptions::default()).expect("compares");
    assert!(c.changed.is_empty() && c.one_rigid_motion.is_none());
}

#[cfg(feature = "cli")]
/// `report` with joint `joint`'s covariance changed by `change`, written to `dir/name`.
fn with_covariance(
    dir: &Path,
    name: &str,
    report: &Report,
    joint: u32,
    change: impl Fn(&mut [[f64; 4]; 4]),
) -> PathBuf {
    let mut report = report.clone();
    let axis = report
        .axes
        .iter_mut()
        .find(|a| a.joint == joint)
        .expect("the joint");
    change(axis.covariance.as_mut().expect("a covariance"));
    let path = dir.join(name);
    std::fs::write(&path, serde_json::to_vec_pretty(&report).expect("json")).expect("write");
    path
}

#[cfg(feature = "cli")]
fn compare_files(old: &Path, new: &Path) -> (Option<i32>, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_axiscal"))
        .arg("compare")
        .args([old, new])
        .output()
        .expect("runs");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[cfg(feature = "cli")]
#[test]
fn a_report_whose_covariance_is_not_one_is_refused_naming_the_report_and_the_joint() {
    let dir = tempfile::tempdir().expect("temp dir");
    let report = report(&scenario(), 51, None);
    let old = with_covariance(dir.path(), "old.json", &report, 3, |_| {});
    // -I: used to be "covariances are singular together", naming neither report.
    let minus_identity = with_covariance(dir.path(), "minus_identity.json", &report, 4, |c| {
        *c = std::array::from_fn(|i| std::array::from_fn(|j| if i == j { -1.0 } else { 0.0 }))
    });
    // One entry off its mirror by 1e-6 of the scale.
    let asymmetric = with_covariance(dir.path(), "asymmetric.json", &report, 5, |c| {
        c[0][2] += 1e-6 * (c[0][0] * c[2][2]).sqrt()
    });
    // The smallest eigenvalue pushed just below zero: an indefinite matrix that looks right.
    let indefinite = with_covariance(dir.path(), "indefinite.json", &report, 6, |c| {
        let m = Matrix4::from_fn(|i, j| c[i][j]);
        let eigen = m.symmetric_eigen();
        let k = eigen.eigenvalues.imin();
        let v = eigen.eigenvectors.column(k);
        let shifted = m - v * v.transpose() * (eigen.eigenvalues[k] * 1.01);
        assert!(shifted.symmetric_eigenvalues().min() < 0.0);
        *c = std::array::from_fn(|i| {
            std::array::from_fn(|j| 0.5 * (shifted[(i, j)] + shifted[(j, i)]))
        });
    });
    for (path, joint, problem) in [
        (
            &minus_identity,
            4,
            "is not positive definite: the variance of tilt 0",
        ),
        (&asymmetric, 5, "is not symmetric: entry [0][2]"),
        (
            &indefinite,
            6,
            "is not positive definite: its correlation matrix",
        ),
    ] {
        let (code, stderr) = compare_files(&old, path);
        assert_eq!(code, Some(1), "{stderr}");
        let name = path.file_name().and_then(|n| n.to_str()).expect("a name");
        assert!(
            stderr.contains(&format!("{name}: joint {joint}'s covariance {problem}")),
            "{stderr}"
        );
        // Read by every command, not only compare.
        let e = axiscal::calibration::report::read_report(path).expect_err("refused");
        assert!(e.message.contains(problem), "{e}");
    }
    let (code, stderr) = compare_files(&old, &old);
    assert_eq!(code, Some(0), "{stderr}");
}

#[cfg(feature = "cli")]
#[test]
fn a_report_names_its_format_and_a_newer_major_version_is_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let report = report(&scenario(), 61, None);
    let mut json: serde_json::Value = serde_json::to_value(&report).expect("json");
    assert_eq!(json["format"], "axiscal-report");
    assert_eq!(json["format_version"], 1);
    let old = dir.path().join("old.json");
    std::fs::write(&old, serde_json::to_vec_pretty(&json).expect("json")).expect("write");
    // A report from before the fields existed reads as version 1.
    let unversioned = dir.path().join("unversioned.json");
    let object = json.as_object_mut().expect("an object");
    object.remove("format");
    object.remove("format_version");
    std::fs::write(
        &unversioned,
        serde_json::to_vec_pretty(&json).expect("json"),
    )
    .expect("write");
    let (code, stderr) = compare_files(&old, &unversioned);
    assert_eq!(code, Some(0), "{stderr}");
    // A newer major version is refused, with the file and what to do.
    json["format"] = "axiscal-report".into();
    json["format_version"] = 2.into();
    let newer = dir.path().join("newer.json");
    std::fs::write(&newer, serde_json::to_vec_pretty(&json).expect("json")).expect("write");
    let (code, stderr) = compare_files(&old, &newer);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(
        stderr.contains("newer.json: axiscal-report format_version 2 is newer than this axiscal")
            && stderr.contains("reads versions up to 1")
            && stderr.contains("hint: read it with a later axiscal"),
        "{stderr}"
    );
    // Another of axiscal's files is named for what it is.
    let comparison = dir.path().join("changes.json");
    let out = Command::new(env!("CARGO_BIN_EXE_axiscal"))
        .arg("compare")
        .args([&old, &old])
        .arg("-o")
        .arg(&comparison)
        .output()
        .expect("runs");
    assert!(out.status.success());
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&comparison).expect("written"))
            .expect("json");
    assert_eq!(written["format"], "axiscal-comparison");
    assert_eq!(written["format_version"], 1);
    let (code, stderr) = compare_files(&old, &comparison);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(
        stderr.contains(
            "changes.json: not an axiscal report: its format is axiscal-comparison, which `axiscal compare -o CHANGES.json` writes"
        ),
        "{stderr}"
    );
}
