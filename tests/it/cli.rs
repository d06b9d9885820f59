//! The command line as a user runs it: real files in, real files out, clear errors.

use common::{axiscal, text};
use std::path::PathBuf;
use std::process::Command;

use crate::common;

fn bundled() -> PathBuf {
    common::bundled_csv()
}

#[test]
fn solve_prints_the_table_and_writes_the_json_contract() {
    let dir = tempfile::tempdir().expect("temp dir");
    let report = dir.path().join("report.json");
    let out = axiscal(&[
        "solve",
        bundled().to_str().expect("utf-8 path"),
        "--method",
        "paper",
        "--model",
        "models/motoman_aid810.urdf",
        "-o",
        report.to_str().expect("utf-8 path"),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(stdout.contains("Denavit-Hartenberg"), "{stdout}");
    assert!(stdout.contains("a nom"), "{stdout}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).expect("report written"))
            .expect("valid JSON");
    assert_eq!(json["method"], "paper");
    let axes = json["axes"].as_array().expect("axes");
    assert_eq!(axes.len(), 4);
    for axis in axes {
        let d: Vec<f64> = axis["direction"]
            .as_array()
            .expect("direction")
            .iter()
            .map(|v| v.as_f64().expect("number"))
            .collect();
        assert!(
            (d.iter().map(|v| v * v).sum::<f64>() - 1.0).abs() < 1e-12,
            "unit direction"
        );
        assert_eq!(axis["point"].as_array().expect("point").len(), 3);
        let poses = axis["poses"].as_array().expect("poses");
        assert_eq!(poses.len(), 6);
        for key in [
            "pose",
            "angle_deg",
            "commanded_deg",
            "polar_error",
            "rms_residual_mm",
            "markers",
        ] {
            assert!(poses[0].get(key).is_some(), "pose field {key}");
        }
        // Each pose turned 10 deg further, measured within a fraction of a degree.
        for (k, pose) in poses.iter().enumerate() {
            let measured = pose["angle_deg"].as_f64().expect("angle");
            assert!((measured - 10.0 * (k + 1) as f64).abs() < 0.5, "{measured}");
        }
    }
    let dh = json["dh"].as_array().expect("dh");
    let joint4 = dh.iter().find(|r| r["joint"] == 4).expect("joint 4 row");
    for key in ["a_mm", "b_mm", "alpha_deg"] {
        assert!(joint4[key].is_number(), "{key} of joint 4");
    }
    let joint3 = dh.iter().find(|r| r["joint"] == 3).expect("joint 3 row");
    assert!(
        joint3["b_mm"].is_null(),
        "b3 cannot be computed without axis 2"
    );
    assert!(json["nominal"]["dh"].is_array());
    // base_to_measurement: a 4 x 4 row-major rigid transform.
    let matrix = json["nominal"]["base_to_measurement"]
        .as_array()
        .expect("base_to_measurement");
    assert_eq!(matrix.len(), 4);
    assert_eq!(matrix[3], serde_json::json!([0.0, 0.0, 0.0, 1.0]));

    // Refuses to overwrite without --force, and leaves the file as it was.
    let before = std::fs::read(&report).expect("report");
    let again = axiscal(&[
        "solve",
        bundled().to_str().expect("utf-8"),
        "-o",
        report.to_str().expect("utf-8"),
    ]);
    assert!(!again.status.success());
    assert!(
        text(&again.stderr).contains("--force"),
        "{}",
        text(&again.stderr)
    );
    assert_eq!(std::fs::read(&report).expect("report"), before);
    let forced = axiscal(&[
        "solve",
        bundled().to_str().expect("utf-8"),
        "-o",
        report.to_str().expect("utf-8"),
        "--force",
    ]);
    assert!(forced.status.success());
    // No temporary file is left behind.
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, vec!["report.json"]);
}

#[test]
fn bad_input_is_an_error_message_not_a_panic() {
    let dir = tempfile::tempdir().expect("temp dir");
    let bad = dir.path().join("bad.csv");
    std::fs::write(
        &bad,
        "joint,pose,marker,x,y,z\n1,0,A,1,2,3\n1,1,A,1,oops,3\n",
    )
    .expect("write");
    let out = axiscal(&["solve", bad.to_str().expect("utf-8")]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("bad.csv:3, column 'y': 'oops' is not a number"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");

    let out = axiscal(&["solve", "/nonexistent.csv"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("cannot read the measurement file"));

    let out = axiscal(&[
        "solve",
        bundled().to_str().expect("utf-8"),
        "--model",
        "/nonexistent.urdf",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("cannot read the URDF"));

    let out = axiscal(&[
        "solve",
        bundled().to_str().expect("utf-8"),
        "--max-polar-error",
        "-1",
    ]);
    assert!(!out.status.success());
    assert!(!text(&out.stderr).contains("panicked"));
}

#[test]
fn simulate_is_deterministic_and_refuses_to_overwrite() {
    let dir = tempfile::tempdir().expect("temp dir");
    let a = dir.path().join("a.csv");
    let b = dir.path().join("b.csv");
    let truth = dir.path().join("truth.json");
    for (path, extra) in [(&a, Some(&truth)), (&b, None)] {
        let mut args = vec![
            "simulate",
            "--seed",
            "42",
            "--samples",
            "3",
            "-o",
            path.to_str().expect("utf-8"),
        ];
        if let Some(t) = extra {
            args.extend(["--truth", t.to_str().expect("utf-8")]);
        }
        let out = axiscal(&args);
        assert!(out.status.success(), "{}", text(&out.stderr));
    }
    assert_eq!(std::fs::read(&a).expect("a"), std::fs::read(&b).expect("b"));
    // The bundled file is what this command writes for seed 1.
    let regenerated = dir.path().join("bundled.csv");
    let out = axiscal(&[
        "simulate",
        "--seed",
        "1",
        "-o",
        regenerated.to_str().expect("utf-8"),
    ]);
    assert!(out.status.success());
    assert_eq!(
        std::fs::read(&regenerated).expect("regenerated"),
        std::fs::read(bundled()).expect("bundled")
    );
    let out = axiscal(&["simulate", "-o", a.to_str().expect("utf-8")]);
    assert!(!out.status.success());
    assert!(text(&out.stderr).contains("already exists"));
    let truth: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&truth).expect("truth")).expect("json");
    assert_eq!(truth["axes"].as_array().expect("axes").len(), 6);
}

#[test]
fn the_demo_writes_its_folder_and_only_overwrites_its_own_files() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out_dir = dir.path().join("demo");
    let run = |force: bool| {
        let mut args = vec!["demo", "--out", out_dir.to_str().expect("utf-8")];
        if force {
            args.push("--force");
        }
        axiscal(&args)
    };
    let first = run(false);
    assert!(first.status.success(), "{}", text(&first.stderr));
    let stdout = text(&first.stdout);
    assert!(stdout.contains("Table 2"), "{stdout}");
    for name in [
        "measurements.csv",
        "report.json",
        "report_kabsch.json",
        "report_paper.json",
        "calibrated.urdf",
        "validation.csv",
        "validation.json",
        "report.html",
    ] {
        assert!(out_dir.join(name).is_file(), "{name}");
    }
    // The before/after table: nominal tens of mm, calibrated near the noise floor.
    assert!(stdout.contains("expected (calibrated)"), "{stdout}");
    let validation: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out_dir.join("validation.json")).expect("validation"),
    )
    .expect("json");
    let rms = |model: &str| {
        validation["overall"][model]["rms_mm"]
            .as_f64()
            .expect("rms")
    };
    assert!(
        rms("nominal") > 10.0 && rms("calibrated") < 0.5,
        "{validation}"
    );
    // Every estimate of the Table 2 parameters is within 4 of its own sigmas of the truth.
    let report: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out_dir.join("report.json")).expect("report"),
    )
    .expect("json");
    for (joint, key, truth) in [
        (3, "alpha_deg", 89.6),
        (4, "a_mm", 5.9),
        (4, "b_mm", 962.1),
        (4, "alpha_deg", 93.7),
        (5, "a_mm", 9.3),
        (5, "b_mm", 97.3),
        (5, "alpha_deg", 93.2),
    ] {
        let row = report["dh"]
            .as_array()
            .expect("dh")
            .iter()
            .find(|r| r["joint"] == joint)
            .expect("row");
        let value = row[key].as_f64().expect("value");
        let std_key = key.replace("_mm", "_std_mm").replace("_deg", "_std_deg");
        let std = row[std_key.as_str()].as_f64().expect("std");
        assert!(
            (value - truth).abs() < 4.0 * std,
            "joint {joint} {key}: {value} +- {std} vs {truth}"
        );
    }
    // Running again replaces its own files.
    assert!(run(false).status.success());
    // A file it did not write is refused, unless forced.
    let foreign = dir.path().join("foreign");
    std::fs::create_dir_all(&foreign).expect("dir");
    std::fs::write(foreign.join("report.json"), "mine").expect("write");
    let refused = axiscal(&["demo", "--out", foreign.to_str().expect("utf-8")]);
    assert!(!refused.status.success());
    assert!(
        text(&refused.stderr).contains("not written by axiscal"),
        "{}",
        text(&refused.stderr)
    );
    assert_eq!(
        std::fs::read_to_string(foreign.join("report.json")).expect("kept"),
        "mine"
    );
    assert!(
        axiscal(&["demo", "--out", foreign.to_str().expect("utf-8"), "--force"])
            .status
            .success()
    );
}

#[test]
fn the_study_writes_its_tables_plots_and_findings() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out_dir = dir.path().join("study");
    let out = axiscal(&[
        "study",
        "--factors",
        "bracket,arc",
        "--trials",
        "3",
        "--out",
        out_dir.to_str().expect("utf-8"),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("software test"));
    for name in [
        "trials.csv",
        "summary.csv",
        "software_test.csv",
        "findings.txt",
    ] {
        assert!(out_dir.join(name).is_file(), "{name}");
    }
    // The plots come with the plots feature, and only then.
    for name in ["bracket.png", "arc_deg.png", "bracket.svg", "arc_deg.svg"] {
        assert_eq!(
            out_dir.join(name).is_file(),
            cfg!(feature = "plots"),
            "{name}"
        );
    }
    let trials = std::fs::read_to_string(out_dir.join("trials.csv")).expect("trials");
    // 2 factors (3 + 4 levels) x 3 trials x 3 estimators x 4 joints, plus the header.
    assert_eq!(trials.lines().count(), 7 * 3 * 3 * 4 + 1);
    assert!(trials.starts_with("factor,level,x,estimator,trial,joint,direction_error_deg"));
    // The summary as JSON names its format, with what was run.
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out_dir.join("summary.json")).expect("summary.json"),
    )
    .expect("json");
    assert_eq!(summary["format"], "axiscal-study-summary");
    assert_eq!(summary["format_version"], 1);
    assert_eq!(
        summary["factors"],
        serde_json::json!(["bracket", "arc_deg"])
    );
    assert_eq!(summary["trials"], 3);
    let csv = std::fs::read_to_string(out_dir.join("summary.csv")).expect("summary.csv");
    assert_eq!(
        summary["rows"].as_array().expect("rows").len(),
        csv.lines().count() - 1
    );
}

#[test]
fn ctrl_c_stops_a_study_without_writing_anything() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out_dir = dir.path().join("study");
    let child = Command::new(env!("CARGO_BIN_EXE_axiscal"))
        .args([
            "study",
            "--trials",
            "100000",
            "--out",
            out_dir.to_str().expect("utf-8"),
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("starts");
    std::thread::sleep(std::time::Duration::from_millis(700));
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(sent.success());
    let out = child.wait_with_output().expect("ends");
    assert_eq!(out.status.code(), Some(130), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("cancelled: nothing was written"));
    assert!(!out_dir.exists() || std::fs::read_dir(&out_dir).expect("dir").next().is_none());
}

#[cfg(feature = "render")]
#[test]
fn render_writes_a_png_and_explains_a_missing_gpu() {
    let dir = tempfile::tempdir().expect("temp dir");
    let report = dir.path().join("report.json");
    let out = axiscal(&[
        "solve",
        bundled().to_str().expect("utf-8"),
        "--model",
        "models/motoman_aid810.urdf",
        "-o",
        report.to_str().expect("utf-8"),
    ]);
    assert!(out.status.success());
    let figure = dir.path().join("wrist.png");
    let out = axiscal(&[
        "render",
        report.to_str().expect("utf-8"),
        "--camera",
        "wrist",
        "--exaggerate",
        "10",
        "--width",
        "640",
        "--height",
        "360",
        "-o",
        figure.to_str().expect("utf-8"),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let png = image::open(&figure).expect("a PNG").to_rgba8();
    assert_eq!(png.dimensions(), (640, 360));
    // Refuses to overwrite, as every output does.
    let again = axiscal(&["render", "-o", figure.to_str().expect("utf-8")]);
    assert!(!again.status.success() && text(&again.stderr).contains("--force"));
    // No Vulkan adapter: the error names the package to install.
    let out = Command::new(env!("CARGO_BIN_EXE_axiscal"))
        .args([
            "render",
            "-o",
            dir.path().join("none.png").to_str().expect("utf-8"),
        ])
        .env("WGPU_BACKEND", "gl")
        .output()
        .expect("runs");
    // Exit 4: the machine cannot run it, which is not bad input.
    assert_eq!(out.status.code(), Some(4));
    assert!(
        text(&out.stderr).contains("mesa-vulkan-drivers"),
        "{}",
        text(&out.stderr)
    );
}

/// A partial result exits 2, writes the report of the joints that were solved and lists the
/// failed ones; usage errors exit 1, help 0.
#[test]
fn exit_codes_tell_a_partial_result_from_bad_input() {
    let dir = tempfile::tempdir().expect("temp dir");
    let data = dir.path().join("one_sample.csv");
    let report = dir.path().join("report.json");
    let path = |p: &PathBuf| p.to_str().expect("utf-8").to_string();
    let simulated = axiscal(&[
        "simulate",
        "--samples",
        "1",
        "--seed",
        "7",
        "-o",
        &path(&data),
    ]);
    assert!(simulated.status.success(), "{}", text(&simulated.stderr));
    let out = axiscal(&[
        "solve",
        &path(&data),
        "--method",
        "paper",
        "-o",
        &path(&report),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("could not be calibrated"));
    assert!(text(&out.stderr).contains("--max-polar-error"));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).expect("written")).expect("json");
    let failed = json["failed_joints"].as_array().expect("failed_joints");
    assert!(!failed.is_empty());
    assert_eq!(
        failed.len() + json["axes"].as_array().expect("axes").len(),
        4,
        "every joint solved or listed"
    );
    assert_eq!(axiscal(&["solve", "--no-such-flag"]).status.code(), Some(1));
    assert_eq!(
        axiscal(&["solve", "--sigma", "-1", "x.csv"]).status.code(),
        Some(1)
    );
    assert_eq!(axiscal(&["--help"]).status.code(), Some(0));
}

mod exports;
