//! Hostile sizes and numbers: every one is refused where it enters, with the limit in the
//! message and exit code 1, in bounded time, and large offsets solve like small ones.

use std::path::{Path, PathBuf};
#[cfg(feature = "cli")]
use std::process::Output;
use std::time::{Duration, Instant};

use axiscal::io::measurements::read_measurements;
use axiscal::limits;
use axiscal::solver::{Estimator, Method, MlOptions, SolveOptions, solve};
use nalgebra::Vector3;

use crate::common;

/// Runs axiscal in the repository and checks that it ended within 60 s (debug build, two
/// busy cores: the hostile cases end in well under a second of their own).
#[cfg(feature = "cli")]
fn axiscal(args: &[&str]) -> Output {
    let start = Instant::now();
    let out = common::axiscal(args);
    assert!(
        start.elapsed() < Duration::from_secs(60),
        "axiscal {args:?} took {:?}",
        start.elapsed()
    );
    out
}

/// `args` must stop as bad input (exit 1, no panic) with every one of `expected` in stderr.
#[cfg(feature = "cli")]
fn refused(args: &[&str], expected: &[&str]) {
    let out = axiscal(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    for e in expected {
        assert!(stderr.contains(e), "{args:?}: expected '{e}' in: {stderr}");
    }
}

fn path_str(path: &Path) -> &str {
    path.to_str().expect("utf-8 path")
}

/// The bundled measurement file with every coordinate changed by `f`.
fn transformed_bundled(dir: &Path, name: &str, f: impl Fn(f64, usize) -> String) -> PathBuf {
    let text = std::fs::read_to_string(common::bundled_csv()).expect("bundled file");
    let mut out = String::new();
    let mut columns: Vec<String> = Vec::new();
    for line in text.lines() {
        if line.starts_with('#') || line.is_empty() {
            continue;
        }
        if columns.is_empty() {
            columns = line.split(',').map(str::to_string).collect();
            out.push_str(line);
            out.push('\n');
            continue;
        }
        let fields: Vec<String> = line
            .split(',')
            .zip(&columns)
            .map(
                |(value, column)| match ["x", "y", "z"].iter().position(|c| c == column) {
                    Some(axis) if !value.is_empty() => f(value.parse().expect("number"), axis),
                    _ => value.to_string(),
                },
            )
            .collect();
        out.push_str(&fields.join(","));
        out.push('\n');
    }
    let path = dir.join(name);
    std::fs::write(&path, out).expect("write");
    path
}

// ----------------------------------------------------------------------------------------
// The limits are documented, in one place.

/// Every `pub const` of `src/limits.rs` with its value, as the Limits table of docs/cli.md
/// must give it.
fn limit_values() -> Vec<(&'static str, f64)> {
    vec![
        ("MAX_JOINTS", limits::MAX_JOINTS as f64),
        ("MAX_ANGLE_DEG", limits::MAX_ANGLE_DEG),
        ("MAX_POSES", limits::MAX_POSES as f64),
        ("MAX_MARKERS", limits::MAX_MARKERS as f64),
        ("MAX_POSE_MARKERS", limits::MAX_POSE_MARKERS as f64),
        ("MAX_COORDINATE_MM", limits::MAX_COORDINATE_MM),
        ("MAX_NOISE_MM", limits::MAX_NOISE_MM),
        ("MAX_SAMPLES", limits::MAX_SAMPLES as f64),
        ("MAX_EFFECTIVE_SAMPLES", limits::MAX_EFFECTIVE_SAMPLES),
        ("MAX_STEPS", limits::MAX_STEPS as f64),
        ("MAX_SIMULATED_ROWS", limits::MAX_SIMULATED_ROWS as f64),
        ("MAX_TRIALS", limits::MAX_TRIALS as f64),
        ("MAX_DECIMALS", limits::MAX_DECIMALS as f64),
        ("MAX_XML_DEPTH", limits::MAX_XML_DEPTH as f64),
        ("MAX_IMAGE_PIXELS", limits::MAX_IMAGE_PIXELS as f64),
        ("MAX_ITERATIONS", limits::MAX_ITERATIONS as f64),
        ("MAX_ML_ITERATIONS", limits::MAX_ML_ITERATIONS as f64),
        ("MAX_ROBUST_ROUNDS", limits::MAX_ROBUST_ROUNDS as f64),
        (
            "MAX_FRAME_FIT_ITERATIONS",
            limits::MAX_FRAME_FIT_ITERATIONS as f64,
        ),
        ("MAX_POLAR_ITERATIONS", limits::MAX_POLAR_ITERATIONS as f64),
        ("MAX_FILE_BYTES", limits::MAX_FILE_BYTES as f64),
        ("MAX_LINE_BYTES", limits::MAX_LINE_BYTES as f64),
    ]
}

#[test]
fn the_limits_table_gives_every_limit_with_its_value() {
    let source = std::fs::read_to_string(common::repo("src/limits.rs")).expect("limits.rs");
    let declared: Vec<&str> = source
        .lines()
        .filter_map(|l| l.strip_prefix("pub const "))
        .map(|l| l.split(':').next().expect("a name"))
        .collect();
    let values = limit_values();
    let listed: Vec<&str> = values.iter().map(|(name, _)| *name).collect();
    assert_eq!(
        declared, listed,
        "this test lists every constant of src/limits.rs"
    );

    let reference = std::fs::read_to_string(common::repo("docs/cli.md")).expect("docs/cli.md");
    let table = reference
        .split("## Limits")
        .nth(1)
        .expect("a Limits section in docs/cli.md");
    for (name, value) in values {
        let row = table
            .lines()
            .take_while(|l| !l.starts_with('#'))
            .find(|l| l.contains(&format!("`{name}`")))
            .unwrap_or_else(|| panic!("the Limits table of docs/cli.md has no row for {name}"));
        // | what | value unit | `NAME` | where |
        let cell = row.split('|').nth(2).expect("a value column").trim();
        let number = cell.split_whitespace().next().expect("a value");
        let documented: f64 = number
            .replace(',', "")
            .parse()
            .unwrap_or_else(|_| panic!("{name}: '{number}' is not a number"));
        assert_eq!(documented, value, "{name} in docs/cli.md: {row}");
    }
}

// ----------------------------------------------------------------------------------------
// Sizes from files.

#[cfg(feature = "cli")]
#[test]
fn a_measurement_file_of_too_many_poses_or_markers_is_refused_before_it_is_held() {
    let dir = tempfile::tempdir().expect("temp dir");
    // 10^5 poses, each with a new marker: 2 MB, and 10^10 pose-marker slots if accepted.
    let mut text = String::from("joint,pose,marker,x,y,z\n");
    for pose in 0..100_000 {
        text.push_str(&format!("1,{pose},M{pose},1,2,3\n"));
    }
    let markers = dir.path().join("markers.csv");
    std::fs::write(&markers, &text).expect("write");
    refused(
        &["solve", path_str(&markers)],
        &[
            // Pose 1001 of 1000 markers so far: the table would pass its limit first.
            &format!("markers.csv:{}", limits::MAX_MARKERS + 2),
            &format!("more than the limit of {}", limits::MAX_POSE_MARKERS),
        ],
    );

    // Few markers, too many poses.
    let mut text = String::from("joint,pose,marker,x,y,z\n");
    for pose in 0..=limits::MAX_POSES {
        text.push_str(&format!("2,{pose},A,1,2,3\n"));
    }
    let poses = dir.path().join("poses.csv");
    std::fs::write(&poses, &text).expect("write");
    refused(
        &["solve", path_str(&poses)],
        &[&format!("more than {} poses", limits::MAX_POSES)],
    );

    // Each within its own limit, the product not: 2000 poses of 600 markers.
    let mut text = String::from("joint,pose,marker,x,y,z\n");
    for pose in 0..2000 {
        text.push_str(&format!("3,{pose},M{},1,2,3\n", pose % 600));
    }
    let table = dir.path().join("table.csv");
    std::fs::write(&table, &text).expect("write");
    refused(
        &["solve", path_str(&table)],
        &[&format!(
            "markers is more than the limit of {}",
            limits::MAX_POSE_MARKERS
        )],
    );
}

#[cfg(feature = "cli")]
#[test]
fn a_marker_set_of_too_many_markers_is_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let markers: Vec<String> = (0..=limits::MAX_MARKERS)
        .map(|i| format!(r#"{{"name": "M{i}", "position_mm": [{i}, 0, 0]}}"#))
        .collect();
    let set = dir.path().join("set.json");
    std::fs::write(
        &set,
        format!(
            r#"{{"name": "many", "frame": "link_6", "markers": [{}]}}"#,
            markers.join(",")
        ),
    )
    .expect("write");
    let out = dir.path().join("out.csv");
    refused(
        &[
            "simulate",
            "-o",
            path_str(&out),
            "--markers",
            path_str(&set),
        ],
        &[&format!("more than the limit of {}", limits::MAX_MARKERS)],
    );
    assert!(!out.exists());
}

// ----------------------------------------------------------------------------------------
// Sizes from flags.

#[cfg(feature = "cli")]
#[test]
fn counts_from_flags_are_refused_beyond_their_limits() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("out.csv");
    let out = path_str(&out);
    let samples = format!("at most {}", limits::MAX_SAMPLES);
    refused(
        &["simulate", "-o", out, "--samples", "1000000000"],
        &[&samples],
    );
    refused(&["plan", "--samples", "1000000000"], &[&samples]);
    let steps = format!("at most {}", limits::MAX_STEPS);
    refused(&["plan", "--steps", "1000000000"], &[&steps]);
    refused(&["simulate", "-o", out, "--steps", "1000000000"], &[&steps]);
    refused(
        &[
            "study",
            "--trials",
            "1000000000",
            "--out",
            path_str(dir.path()),
        ],
        &[&limits::MAX_TRIALS.to_string()],
    );
    refused(
        &["simulate", "-o", out, "--decimals", "100000"],
        &[&format!("0 to {}", limits::MAX_DECIMALS)],
    );
    // Each count within its limit, the file not: 4 joints x 7 poses x 5 markers x 100,000.
    refused(
        &["simulate", "-o", out, "--samples", "100000"],
        &[
            "14000000 rows",
            &format!("the limit of {}", limits::MAX_SIMULATED_ROWS),
        ],
    );
    refused(
        &["simulate", "-o", out, "--validation", "10000000"],
        &[&format!("at most {}", limits::MAX_POSES)],
    );
    refused(
        &[
            "simulate",
            "-o",
            out,
            "--validation",
            "200",
            "--validation-repeats",
            "200",
        ],
        &["40000 poses", &format!("({})", limits::MAX_POSES)],
    );
    let take = dir.path().join("take.c3d");
    refused(
        &[
            "simulate",
            "--take",
            "-o",
            path_str(&take),
            "--still-s",
            "1e9",
        ],
        &["frames", "--still-s"],
    );
    assert!(!dir.path().join("out.csv").exists() && !take.exists());
}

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

// ----------------------------------------------------------------------------------------
// Robot models.

/// The bundled AID 810 with the first `from` in its joints replaced by `to`.
fn edited_model(dir: &Path, name: &str, from: &str, to: &str) -> PathBuf {
    let text = std::fs::read_to_string(common::repo("models/motoman_aid810.urdf")).expect("urdf");
    let (links, joints) = text.split_at(text.find("<joint").expect("a joint"));
    assert!(
        joints.contains(from),
        "the bundled model's joints have {from}"
    );
    let path = dir.join(name);
    std::fs::write(&path, format!("{links}{}", joints.replacen(from, to, 1))).expect("write");
    path
}

#[cfg(feature = "cli")]
#[test]
fn non_finite_or_absurd_urdf_numbers_are_refused_where_they_are_read() {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = std::fs::read_to_string(common::repo("models/motoman_aid810.urdf")).expect("urdf");
    let axis = text
        .lines()
        .find(|l| l.contains("<axis xyz="))
        .expect("an axis")
        .trim()
        .to_string();
    // A joint's origin: the first origin after the first joint.
    let joints = &text[text.find("<joint").expect("a joint")..];
    let origin = joints
        .lines()
        .find(|l| l.contains("<origin xyz=") && l.contains("rpy"))
        .expect("an origin")
        .trim()
        .to_string();
    let bundled = common::bundled_csv();
    for (name, from, to, expected) in [
        (
            "nan_axis.urdf",
            axis.as_str(),
            r#"<axis xyz="nan 0 1"/>"#,
            "<axis xyz> holding NaN",
        ),
        (
            "nan_origin.urdf",
            origin.as_str(),
            r#"<origin xyz="NaN 0 0" rpy="0 0 0"/>"#,
            "<origin xyz> of NaN m",
        ),
        (
            "far_origin.urdf",
            origin.as_str(),
            r#"<origin xyz="1e306 0 0" rpy="0 0 0"/>"#,
            "beyond +-1e6 m",
        ),
        (
            "turned_origin.urdf",
            origin.as_str(),
            r#"<origin xyz="0 0 0" rpy="0 1e300 0"/>"#,
            "<origin rpy>",
        ),
    ] {
        let model = edited_model(dir.path(), name, from, to);
        refused(
            &["solve", path_str(&bundled), "--model", path_str(&model)],
            &[name, expected],
        );
    }
}

#[cfg(feature = "cli")]
#[test]
fn a_urdf_nested_20000_deep_is_an_error_not_a_stack_overflow() {
    let dir = tempfile::tempdir().expect("temp dir");
    let deep = format!(
        "<robot name=\"deep\">\n<link name=\"a\">{}{}</link>\n</robot>\n",
        "<visual>".repeat(20_000),
        "</visual>".repeat(20_000)
    );
    let path = dir.path().join("deep.urdf");
    std::fs::write(&path, deep).expect("write");
    refused(
        &[
            "solve",
            path_str(&common::bundled_csv()),
            "--model",
            path_str(&path),
        ],
        &[
            "deep.urdf",
            &format!("nested more than {} elements deep", limits::MAX_XML_DEPTH),
        ],
    );
    refused(
        &["plan", "--model", path_str(&path)],
        &[&format!("nested more than {}", limits::MAX_XML_DEPTH)],
    );
}

#[test]
fn a_chain_of_20000_joints_is_followed_to_its_end() {
    // 19,998 fixed joints, then two revolute ones: the chain search recursed per joint and
    // gave up silently at depth 10,000, so the model had "no revolute joint".
    let count = 20_000;
    let mut urdf = String::from("<robot name=\"long\">\n");
    for i in 0..=count {
        urdf.push_str(&format!("<link name=\"l{i}\"/>\n"));
    }
    for i in 0..count {
        let kind = if i >= count - 2 { "revolute" } else { "fixed" };
        urdf.push_str(&format!(
            "<joint name=\"j{i}\" type=\"{kind}\"><parent link=\"l{i}\"/><child link=\"l{}\"/>\
             <origin xyz=\"0 0 0.001\" rpy=\"0 0 0\"/><axis xyz=\"0 0 1\"/>\
             <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n",
            i + 1
        ));
    }
    urdf.push_str("</robot>\n");
    let model = axiscal::robot::parse_urdf(&urdf, Path::new("long.urdf")).expect("a long chain");
    let names = common::joint_names(&model);
    assert_eq!(names, ["j19998", "j19999"]);
}

#[cfg(feature = "xacro")]
#[test]
fn an_included_xacro_file_nested_30000_deep_or_an_endless_include_chain_is_an_error() {
    use axiscal::robot::{XacroInputs, load_model};
    let dir = tempfile::tempdir().expect("temp dir");
    let header =
        "<?xml version=\"1.0\"?>\n<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">";
    let write = |name: &str, body: &str| {
        let path = dir.path().join(name);
        std::fs::write(&path, format!("{header}\n{body}\n</robot>\n")).expect("write");
        path
    };
    // The template is shallow; the file it includes overflowed xmltree's stack (an abort).
    write(
        "deep.xacro",
        &("<a>".repeat(30_000) + &"</a>".repeat(30_000)),
    );
    let main = write(
        "main.urdf.xacro",
        "<xacro:include filename=\"deep.xacro\"/><link name=\"base\"/>",
    );
    let error = load_model(&main, &XacroInputs::default()).expect_err("too deep");
    let message = error.to_string();
    assert!(
        message.contains("deep.xacro")
            && message.contains(&format!(
                "nested more than {} elements deep",
                limits::MAX_XML_DEPTH
            )),
        "{message}"
    );
    // An included file that never ends was read until memory ran out.
    let endless = write(
        "endless.urdf.xacro",
        "<xacro:include filename=\"/dev/zero\"/><link name=\"base\"/>",
    );
    let error = load_model(&endless, &XacroInputs::default()).expect_err("no text");
    assert!(error.to_string().contains("NUL byte"), "{error}");
    // 300 files each including the next: xacro-rs's expansion depth ends the chain.
    for i in 0..300 {
        write(
            &format!("c{i}.xacro"),
            &format!("<xacro:include filename=\"c{}.xacro\"/>", i + 1),
        );
    }
    write("c300.xacro", "<link name=\"tip\"/>");
    let chain = write(
        "chain.urdf.xacro",
        "<xacro:include filename=\"c0.xacro\"/><link name=\"base\"/>",
    );
    let error = load_model(&chain, &XacroInputs::default()).expect_err("too long a chain");
    assert!(error.to_string().contains("recursion limit"), "{error}");
}

#[cfg(feature = "cli")]
#[test]
fn endless_inputs_are_refused_at_once_not_after_a_gigabyte() {
    // A text file with no line end is refused at its first line past MAX_LINE_BYTES (before,
    // /dev/zero was held up to MAX_FILE_BYTES, 1 GiB); a text read whole at its first NUL.
    let start = Instant::now();
    refused(
        &["solve", "/dev/zero"],
        &[
            "/dev/zero:1",
            &format!(
                "more than the limit of {} bytes long",
                limits::MAX_LINE_BYTES
            ),
        ],
    );
    refused(
        &[
            "solve",
            path_str(&common::bundled_csv()),
            "--model",
            "/dev/zero",
        ],
        &["/dev/zero", "NUL byte"],
    );
    refused(
        &["compare", "/dev/zero", "/dev/zero"],
        &["/dev/zero", "NUL byte"],
    );
    assert!(
        start.elapsed() < Duration::from_secs(20),
        "{:?}",
        start.elapsed()
    );
}

#[test]
fn an_effective_sample_count_beyond_the_limit_is_refused_at_its_line() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("weights.csv");
    std::fs::write(
        &path,
        "joint,pose,marker,effective_samples,x,y,z\n3,0,A,1,0,0,0\n3,0,B,1e9,1,0,0\n",
    )
    .expect("write");
    let error = read_measurements(&path).expect_err("1e9 samples");
    assert_eq!(error.line, Some(3), "{error}");
    assert!(
        error.message.contains("limits::MAX_EFFECTIVE_SAMPLES"),
        "{error}"
    );
}

// ----------------------------------------------------------------------------------------
// Figures.

#[cfg(feature = "cli")]
#[cfg(feature = "render")]
#[test]
fn render_refuses_an_image_beyond_the_memory_budget_and_non_finite_angles() {
    let dir = tempfile::tempdir().expect("temp dir");
    let figure = dir.path().join("fig.png");
    let out = axiscal(&[
        "render",
        "--width",
        "16384",
        "--height",
        "16384",
        "-o",
        path_str(&figure),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    if out.status.code() == Some(4) {
        eprintln!("no Vulkan adapter here: the image-size check was not run");
    } else {
        assert_eq!(out.status.code(), Some(1), "{stderr}");
        assert!(
            stderr.contains(&format!("limit of {} pixels", limits::MAX_IMAGE_PIXELS))
                || stderr.contains("pixels a side"),
            "{stderr}"
        );
    }
    assert!(!figure.exists());
    refused(
        &[
            "render",
            "--q-deg",
            "nan,0,0,0,0,0",
            "-o",
            path_str(&figure),
        ],
        &["not a finite number"],
    );
}

#[cfg(feature = "cli")]
#[cfg(feature = "render")]
#[test]
fn a_collada_mesh_nested_30000_deep_is_a_warning_not_a_stack_overflow() {
    // In UTF-8 and in both UTF-16s (which mesh-loader decodes by their byte-order mark: the
    // depth check once read only UTF-8, and a UTF-16 file overflowed the stack).
    let text = format!(
        "<?xml version=\"1.0\"?>\n<COLLADA version=\"1.4.1\">\n<library_visual_scenes><visual_scene id=\"s\">{}{}</visual_scene></library_visual_scenes>\n</COLLADA>\n",
        "<node>".repeat(30_000),
        "</node>".repeat(30_000)
    );
    let utf16 = |bom: [u8; 2], unit: fn(u16) -> [u8; 2]| {
        let mut bytes = bom.to_vec();
        bytes.extend(text.encode_utf16().flat_map(unit));
        bytes
    };
    let encodings = [
        ("UTF-8", text.clone().into_bytes()),
        ("UTF-16LE", utf16([0xFF, 0xFE], u16::to_le_bytes)),
        ("UTF-16BE", utf16([0xFE, 0xFF], u16::to_be_bytes)),
    ];
    for (encoding, bytes) in encodings {
        let dir = tempfile::tempdir().expect("temp dir");
        std::fs::write(dir.path().join("deep.dae"), bytes).expect("write");
        let model = dir.path().join("arm.urdf");
        std::fs::write(
            &model,
            r#"<robot name="arm">
  <link name="base"/>
  <link name="tip"><visual><geometry><mesh filename="deep.dae"/></geometry></visual></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="tip"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"#,
        )
        .expect("write");
        let figure = dir.path().join("fig.png");
        let out = axiscal(&[
            "render",
            "--model",
            path_str(&model),
            "--width",
            "64",
            "--height",
            "48",
            "-o",
            path_str(&figure),
        ]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        if out.status.code() == Some(4) {
            eprintln!("no Vulkan adapter here: {stderr}");
            return;
        }
        assert_eq!(out.status.code(), Some(0), "{encoding}: {stderr}");
        assert!(
            stderr.contains("deep.dae")
                && stderr.contains("line 3: <node> is nested more than 256"),
            "{encoding}: {stderr}"
        );
        assert!(figure.is_file(), "{encoding}");
    }
}
