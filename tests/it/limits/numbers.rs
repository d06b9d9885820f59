//! Numbers from flags and from files: absurd ones refused with their range, and data offset
//! by 1e9 mm solving like data near the origin.

use super::*;

// ----------------------------------------------------------------------------------------
// Numbers from flags.

#[cfg(feature = "cli")]
#[test]
fn absurd_numbers_from_flags_are_refused_with_their_range() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("out.csv");
    let out = path_str(&out);
    let noise = format!("0 to {} mm", limits::MAX_NOISE_MM);
    let angle = format!("{} deg", limits::MAX_ANGLE_DEG);
    let length = format!("{} mm", limits::MAX_COORDINATE_MM);
    for (args, expected) in [
        (vec!["--sigma", "1e308"], noise.as_str()),
        (
            vec!["--sigma-xyz", "1,1e308,1"],
            "at most 1000 mm, not 1e308",
        ),
        (vec!["--step-deg", "nan"], "not a finite number"),
        (vec!["--step-deg", "1e300"], angle.as_str()),
        (vec!["--home-deg", "0,0,0,0,1e300,0"], angle.as_str()),
        (
            vec!["--base-xyz", "nan,0,0", "--base-rpy-deg", "0,0,0"],
            "not a finite number",
        ),
        (
            vec!["--base-xyz", "1e300,0,0", "--base-rpy-deg", "0,0,0"],
            length.as_str(),
        ),
        (
            vec!["--base-xyz", "0,0,0", "--base-rpy-deg", "0,1e300,0"],
            angle.as_str(),
        ),
        (vec!["--outlier-mm", "nan"], "not a finite number"),
        (vec!["--outlier-mm", "1e300"], length.as_str()),
        (vec!["--dh-error-mm", "1e300"], noise.as_str()),
    ] {
        let mut all = vec!["simulate", "-o", out];
        all.extend(args);
        refused(&all, &[expected]);
    }
    let bundled = common::bundled_csv();
    refused(
        &["solve", path_str(&bundled), "--sigma", "1e308"],
        &[&noise],
    );
    refused(
        &["solve", path_str(&bundled), "--home-deg", "0,0,1e300"],
        &[&angle],
    );
}

// ----------------------------------------------------------------------------------------
// Numbers from files.

#[cfg(feature = "cli")]
#[test]
fn coordinates_beyond_the_range_are_refused_at_their_line() {
    let dir = tempfile::tempdir().expect("temp dir");
    let scaled = transformed_bundled(dir.path(), "scaled.csv", |v, _| format!("{:e}", v * 1e300));
    refused(
        &["solve", path_str(&scaled)],
        &[
            "scaled.csv:",
            "column 'x'",
            &format!("coordinate range of +-{:e} mm", limits::MAX_COORDINATE_MM),
        ],
    );
    let offset = transformed_bundled(dir.path(), "offset.csv", |v, _| format!("{}", v + 1e12));
    refused(
        &["solve", path_str(&offset)],
        &["offset.csv:", "coordinate range"],
    );
}

/// The axes of `path` by `method`.
fn axes(path: &Path, method: Method) -> Vec<axiscal::solver::AxisEstimate> {
    let measurements = read_measurements(path).expect("measurements");
    let estimator: Estimator = method.estimator(MlOptions::default());
    solve(&measurements, estimator, &SolveOptions::default()).expect("solved")
}

#[test]
fn data_offset_by_1e9_mm_solve_to_the_same_axes_moved() {
    let dir = tempfile::tempdir().expect("temp dir");
    // Within the coordinate range: the bundled markers lie within 1000 mm of the origin.
    let shift = Vector3::new(999_998_000.0, -999_998_000.0, 500_000_000.0);
    let moved = transformed_bundled(dir.path(), "moved.csv", |v, axis| {
        format!("{:.4}", v + shift[axis])
    });
    // The moved file's coordinates are its decimals rounded to f64 at 1e9, 6e-8 mm apart (the
    // noise is 0.3 mm): measured, the directions then agree to 0.7e-9 to 3.1e-9, and the
    // points to 1.3e-6 mm (that tilt over the markers' lever).
    for (method, tolerance) in [
        (Method::Ml, 1e-8),
        (Method::Kabsch, 1e-8),
        (Method::Paper, 1e-8),
    ] {
        let near = axes(&common::bundled_csv(), method);
        let far = axes(&moved, method);
        assert_eq!(near.len(), far.len());
        for (n, f) in near.iter().zip(&far) {
            assert_eq!(n.joint, f.joint);
            let tilt = (n.direction - f.direction).norm();
            eprintln!(
                "{method:?} joint {}: directions differ by {tilt:e}",
                n.joint
            );
            assert!(
                tilt < tolerance,
                "{method:?} joint {}: directions differ by {tilt:e}",
                n.joint
            );
            // The far axis passes through the near one's point moved. Not the paper's: its
            // eq. 10a pins the point nearest the measurement frame's origin, and with noise the
            // pin moves the line (tests/it/axis_pin.rs checks it against eq. 9-10 transcribed).
            let p = n.point + shift;
            let miss = (p - f.point) - f.direction * (p - f.point).dot(&f.direction);
            assert!(
                method == Method::Paper || miss.norm() < 1e-5,
                "{method:?} joint {}: the moved point is {:e} mm off the far axis",
                n.joint,
                miss.norm()
            );
            if let (Some(a), Some(b)) = (&n.uncertainty, &f.uncertainty) {
                let (sa, sb) = (
                    a.covariance.direction_std_deg(),
                    b.covariance.direction_std_deg(),
                );
                assert!((sa - sb).abs() < 1e-6 * sa, "{method:?}: {sa} against {sb}");
            }
        }
    }
}

#[cfg(feature = "cli")]
#[test]
fn a_report_whose_base_transform_is_absurd_is_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let report = dir.path().join("report.json");
    let bundled = common::bundled_csv();
    let model = common::repo("models/motoman_aid810.urdf");
    let out = axiscal(&[
        "solve",
        path_str(&bundled),
        "--model",
        path_str(&model),
        "-o",
        path_str(&report),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let validation = dir.path().join("validation.csv");
    let out = axiscal(&[
        "simulate",
        "-o",
        path_str(&dir.path().join("m.csv")),
        "--validation",
        "2",
        "--validation-output",
        path_str(&validation),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );

    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).expect("report")).expect("json");
    json["nominal"]["base_to_measurement"][0][3] = serde_json::json!(1e300);
    let absurd = dir.path().join("absurd.json");
    std::fs::write(&absurd, json.to_string()).expect("write");
    refused(
        &["validate", path_str(&absurd), path_str(&validation)],
        &[
            "absurd.json",
            "base_to_measurement is not a rigid transform",
        ],
    );
    json["nominal"]["base_to_measurement"][0][3] = serde_json::json!(0.0);
    json["nominal"]["base_to_measurement"][0][0] = serde_json::json!(1e300);
    std::fs::write(&absurd, json.to_string()).expect("write");
    refused(
        &["validate", path_str(&absurd), path_str(&validation)],
        &["base_to_measurement is not a rigid transform"],
    );
    #[cfg(feature = "render")]
    refused(
        &[
            "render",
            path_str(&absurd),
            "-o",
            path_str(&dir.path().join("fig.png")),
        ],
        &["base_to_measurement is not a rigid transform"],
    );
}
