//! Hostile sizes and numbers: every one is refused where it enters, with the limit in the
//! message and exit code 1, in bounded time, and large offsets solve like small ones.

use std::path::{Path, PathBuf};
#[cfg(feature = "cli")]
use std::process::Output;
#[cfg(any(feature = "cli", feature = "xacro"))]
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

#[cfg(feature = "cli")]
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
        ("MAX_NOISE_ROUNDS", limits::MAX_NOISE_ROUNDS as f64),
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
// The limits enforced, by what they bound.

#[cfg(all(feature = "cli", feature = "render"))]
mod figures;
mod models;
mod numbers;
#[cfg(feature = "cli")]
mod sizes;
