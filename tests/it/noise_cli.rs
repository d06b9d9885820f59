//! The noise models on the command line: simulated with them, solved and planned with them,
//! recorded in the report, and refused with a clear message when malformed.

use common::{axiscal, text};
use std::path::Path;

use crate::common;

fn path(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

fn json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).expect("written")).expect("valid JSON")
}

const CAMERA: [&str; 6] = [
    "--camera-at",
    "400,2800,400",
    "--sigma-lateral",
    "0.2",
    "--sigma-depth",
    "0.8",
];

#[test]
fn a_camera_model_simulates_solves_and_is_recorded_in_the_report() {
    let dir = tempfile::tempdir().expect("temp dir");
    let data = dir.path().join("camera.csv");
    let mut simulate = vec![
        "simulate",
        "-o",
        path(&data),
        "--samples",
        "1",
        "--seed",
        "3",
    ];
    simulate.extend(CAMERA);
    let out = axiscal(&simulate);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let csv = std::fs::read_to_string(&data).expect("written");
    assert!(
        csv.contains("camera noise of 0.4899 mm RMS"),
        "{}",
        &csv[..400]
    );
    let report = dir.path().join("report.json");
    let mut solve = vec!["solve", path(&data), "-o", path(&report)];
    solve.extend(CAMERA);
    let out = axiscal(&solve);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let report = json(&report);
    let noise = &report["options"]["noise"];
    assert_eq!(noise["model"], "camera");
    assert_eq!(
        noise["camera_at_mm"],
        serde_json::json!([400.0, 2800.0, 400.0])
    );
    assert_eq!(noise["sigma_depth_mm"], 0.8);
    let rms = (0.72f64 / 3.0).sqrt();
    assert!((noise["rms_sigma_mm"].as_f64().expect("rms") - rms).abs() < 1e-12);
    for axis in report["axes"].as_array().expect("axes") {
        // Every report still gives sigma_mm: here the RMS of the principal sigmas.
        assert!((axis["sigma_mm"].as_f64().expect("sigma") - rms).abs() < 1e-12);
        assert_eq!(axis["sigma_estimated"], false);
        assert_eq!(axis["reference_pose"], 0);
    }
}

#[test]
fn sigma_xyz_is_the_diagonal_covariance_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("cov.json");
    std::fs::write(
        &file,
        r#"{"covariance_mm2": [[0.04, 0, 0], [0, 0.04, 0], [0, 0, 0.64]]}"#,
    )
    .expect("written");
    let bundled = common::bundled_csv();
    let solve = |noise: &[&str], name: &str| {
        let report = dir.path().join(name);
        let mut args = vec!["solve", path(&bundled), "-o", path(&report)];
        args.extend(noise);
        let out = axiscal(&args);
        assert!(out.status.success(), "{}", text(&out.stderr));
        json(&report)
    };
    let diagonal = solve(&["--sigma-xyz", "0.2,0.2,0.8"], "diagonal.json");
    let full = solve(&["--noise-cov", path(&file)], "full.json");
    assert_eq!(diagonal["options"]["noise"]["model"], "diagonal");
    assert_eq!(full["options"]["noise"]["model"], "covariance");
    let depth = |r: &serde_json::Value| r["options"]["noise"]["covariance_mm2"][2][2].as_f64();
    assert!((depth(&diagonal).expect("zz") - depth(&full).expect("zz")).abs() < 1e-15);
    for (a, b) in diagonal["axes"]
        .as_array()
        .expect("axes")
        .iter()
        .zip(full["axes"].as_array().expect("axes"))
    {
        for key in ["direction", "point"] {
            for i in 0..3 {
                let (x, y) = (
                    a[key][i].as_f64().expect("x"),
                    b[key][i].as_f64().expect("y"),
                );
                assert!((x - y).abs() < 1e-9, "{key}: {x} vs {y}");
            }
        }
        let (x, y) = (
            a["direction_std_deg"].as_f64().expect("std"),
            b["direction_std_deg"].as_f64().expect("std"),
        );
        assert!((x - y).abs() < 1e-9 * x);
    }
}

#[test]
fn malformed_noise_is_refused_with_what_is_wrong() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("skew.json");
    std::fs::write(
        &file,
        r#"{"covariance_mm2": [[0.04, 0.01, 0], [0, 0.04, 0], [0, 0, 0.64]]}"#,
    )
    .expect("written");
    let bundled = common::bundled_csv();
    let data = path(&bundled);
    for (args, expected) in [
        (
            vec!["solve", data, "--noise-cov", path(&file)],
            "not symmetric",
        ),
        (
            vec!["solve", data, "--noise-cov", "/nonexistent.json"],
            "cannot read the noise covariance",
        ),
        (
            vec!["solve", data, "--sigma-xyz", "0.2,0,0.8"],
            "each sigma must be above 0",
        ),
        (
            vec!["solve", data, "--sigma-xyz", "0.2,0.2"],
            "three numbers",
        ),
        (
            vec![
                "solve",
                data,
                "--sigma",
                "0.3",
                "--sigma-xyz",
                "0.2,0.2,0.8",
            ],
            "cannot be used with",
        ),
        (
            vec![
                "solve",
                data,
                "--camera-at",
                "0,0,0",
                "--sigma-lateral",
                "0.2",
            ],
            "--sigma-depth",
        ),
        (
            vec!["solve", data, "--noise", "from-samples", "--sigma", "0.3"],
            "cannot be used with",
        ),
        (
            vec!["plan", "--sigma-xyz", "0.2,inf,0.8"],
            "not a finite number",
        ),
    ] {
        let out = axiscal(&args);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let stderr = text(&out.stderr);
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
        if expected == "not symmetric" {
            assert!(stderr.contains("skew.json"), "{stderr}");
        }
    }
}

#[test]
fn noise_from_samples_pools_the_samples_spread() {
    let dir = tempfile::tempdir().expect("temp dir");
    let report = dir.path().join("report.json");
    let bundled = common::bundled_csv();
    let out = axiscal(&[
        "solve",
        path(&bundled),
        "--noise",
        "from-samples",
        "-o",
        path(&report),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let noise = json(&report)["options"]["noise"].clone();
    assert_eq!(noise["model"], "from-samples");
    // 4 joints x 7 poses x 5 markers x 49 degrees of freedom, at 0.3 mm per coordinate.
    let dof = noise["dof"].as_f64().expect("dof");
    assert!((dof - 6860.0).abs() < 1e-9, "{dof}");
    let relative = noise["variance_relative_std"].as_f64().expect("std");
    assert!((relative - (2.0f64 / 6860.0).sqrt()).abs() < 1e-12);
    for i in 0..3 {
        let variance = noise["covariance_mm2"][i][i].as_f64().expect("variance");
        assert!(
            (variance - 0.09).abs() < 4.0 * relative * 0.09,
            "{variance}"
        );
    }
    // One sample per pose has no spread to pool.
    let single = dir.path().join("single.csv");
    let out = axiscal(&["simulate", "-o", path(&single), "--samples", "1"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let out = axiscal(&["solve", path(&single), "--noise", "from-samples"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("two or more samples"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn plan_takes_the_noise_models() {
    let dir = tempfile::tempdir().expect("temp dir");
    let plan = |noise: &[&str], name: &str| {
        let out_path = dir.path().join(name);
        let mut args = vec!["plan", "--markers", "t-bracket", "-o", path(&out_path)];
        args.extend(noise);
        let out = axiscal(&args);
        assert!(out.status.success(), "{}", text(&out.stderr));
        json(&out_path)["marker_sets"][0]["axes"].clone()
    };
    // Three equal sigmas are the isotropic camera.
    let isotropic = plan(&["--sigma", "0.3"], "isotropic.json");
    let diagonal = plan(&["--sigma-xyz", "0.3,0.3,0.3"], "diagonal.json");
    let camera = plan(&CAMERA, "camera.json");
    for i in 0..4 {
        for key in ["direction_std_deg", "point_std_mm"] {
            let (a, b) = (
                isotropic[i][key].as_f64().expect("bound"),
                diagonal[i][key].as_f64().expect("bound"),
            );
            assert!((a - b).abs() < 1e-9 * a, "{key}: {a} vs {b}");
            assert!(camera[i][key].as_f64().expect("bound") > 0.0);
        }
    }
}

#[test]
fn noise_from_samples_of_a_take_counts_its_correlated_frames_for_what_they_are_worth() {
    let dir = tempfile::tempdir().expect("temp dir");
    let take = dir.path().join("take.c3d");
    let out = axiscal(&["simulate", "--take", "-o", path(&take), "--seed", "2"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let report = dir.path().join("report.json");
    let out = axiscal(&[
        "solve",
        path(&take),
        "--protocol",
        "joints=3,4,5,6,steps=6,step-deg=10,home-deg=0,0,0,0,30,0",
        "--noise",
        "from-samples",
        "-o",
        path(&report),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let noise = json(&report)["options"]["noise"].clone();
    // 4 joints x 7 poses x 5 markers of about 500 frames correlated 0.8 from one to the
    // next, each pose worth about 60 independent samples: about 140 x 59 degrees of freedom.
    let dof = noise["dof"].as_f64().expect("dof");
    assert!((7000.0..9000.0).contains(&dof), "{dof}");
    let relative = noise["variance_relative_std"].as_f64().expect("std");
    for i in 0..3 {
        // The take's 0.3 mm per frame, and a little more, most likely frames at the ends of a
        // still period where the robot still creeps (independent frames read the same).
        let variance = noise["covariance_mm2"][i][i].as_f64().expect("variance");
        assert!(
            variance > 0.09 * (1.0 - 4.0 * relative) && variance < 0.09 * 1.2,
            "{variance}"
        );
    }
}
