//! `axiscal import` as a user runs it: real recordings in, their frames out, checked against
//! what independent readers make of the same files (tests/data/c3d/README.md,
//! tests/data/recordings/README.md).

mod common;

use common::{axiscal, text};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

fn data(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(path)
}

/// One row of a frames CSV: frame, time (where the file has it), marker, and the point
/// (`None` where invalid: empty or NaN).
type Row = (u64, Option<f64>, String, Option<[f64; 3]>);

fn read_rows(path: &Path) -> Vec<Row> {
    let mut reader =
        csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let headers = reader.headers().expect("a header").clone();
    let column = |name: &str| headers.iter().position(|h| h == name);
    let (frame, time, marker) = (
        column("frame").expect("frame"),
        column("time_s"),
        column("marker").expect("marker"),
    );
    let xyz = ["x", "y", "z"].map(|axis| column(axis).expect("x, y, z"));
    reader
        .records()
        .map(|record| {
            let record = record.expect("a record");
            let number = |at: usize| record[at].parse::<f64>().ok().filter(|v| !v.is_nan());
            let point = xyz.map(number);
            (
                record[frame].parse().expect("a frame number"),
                time.and_then(number),
                record[marker].to_owned(),
                point
                    .iter()
                    .all(Option::is_some)
                    .then(|| point.map(|c| c.unwrap_or_default())),
            )
        })
        .collect()
}

/// Imports `recording` with --frames and returns its rows.
fn import_frames(recording: &Path) -> Vec<Row> {
    let dir = tempfile::tempdir().expect("temp dir");
    let frames = dir.path().join("frames.csv");
    let out = axiscal(&[
        "import",
        recording.to_str().expect("utf-8"),
        "--frames",
        "-o",
        frames.to_str().expect("utf-8"),
    ]);
    assert!(
        out.status.success(),
        "{}: {}",
        recording.display(),
        text(&out.stderr)
    );
    read_rows(&frames)
}

/// Where our reader and the references part ways because the reference breaks the C3D guide
/// (tests/data/c3d/README.md): gaps that ezc3d reads as points at the origin.
const GAPS_THE_REFERENCE_READS_AS_POINTS: [(&str, usize); 1] = [("Capture0002", 818)];

#[test]
fn every_c3d_sample_imports_and_matches_its_reference() {
    let names = [
        "pc_int",
        "pc_real",
        "dec_real",
        "sgi_int",
        "evart",
        "codamotion_gaitwands_19970212",
        "Capture0002",
        "basketball",
    ];
    for name in names {
        let rows = import_frames(&data(&format!("c3d/{name}.c3d")));
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(data(&format!("c3d/reference/{name}.json"))).expect("summary"),
        )
        .expect("json");
        let scale = summary["point_scale"].as_f64().expect("point_scale");
        let rate = summary["rate_hz"].as_f64().expect("rate_hz");
        let tolerance = if scale > 0.0 { scale / 2.0 } else { 1e-4 };
        let reference = read_rows(&data(&format!("c3d/reference/{name}.csv")));
        assert_eq!(rows.len(), reference.len(), "{name}: points");
        let mut gaps_read_as_points = 0;
        for ((frame, time, marker, point), (ref_frame, _, ref_marker, ref_point)) in
            rows.iter().zip(&reference)
        {
            let at = format!("{name}: frame {frame}, {marker}");
            assert_eq!((frame, marker), (ref_frame, ref_marker), "{at}");
            // Frame 1 at time 0, as the C3D guide numbers frames.
            let expected_time = (frame - 1) as f64 / rate;
            assert!(
                (time.expect("a time") - expected_time).abs() < 1e-9,
                "{at}: time {time:?}"
            );
            match (point, ref_point) {
                (None, Some([0.0, 0.0, 0.0])) => gaps_read_as_points += 1,
                (Some(point), Some(expected)) => {
                    for axis in 0..3 {
                        assert!(
                            (point[axis] - expected[axis]).abs() <= tolerance,
                            "{at}: {point:?} vs {expected:?}"
                        );
                    }
                }
                (None, None) => {}
                _ => panic!("{at}: {point:?}, the reference {ref_point:?}"),
            }
        }
        let known = GAPS_THE_REFERENCE_READS_AS_POINTS
            .iter()
            .find(|(file, _)| *file == name);
        assert_eq!(
            gaps_read_as_points,
            known.map_or(0, |(_, n)| *n),
            "{name}: gaps"
        );
    }
}

#[test]
fn one_trial_in_four_formats_imports_alike_to_the_storage_precision() {
    let [pc_int, pc_real, dec_real, sgi_int] = ["pc_int", "pc_real", "dec_real", "sgi_int"]
        .map(|name| import_frames(&data(&format!("c3d/{name}.c3d"))));
    // The same storage in another byte order: the same text.
    assert_eq!(pc_int, sgi_int);
    assert_eq!(pc_real, dec_real);
    // Integer and float storage: within one step of the integer scale (0.2812 mm).
    let scale = 0.28125;
    assert_eq!(pc_int.len(), pc_real.len());
    for (integer, float) in pc_int.iter().zip(&pc_real) {
        assert_eq!((integer.0, &integer.2), (float.0, &float.2));
        match (integer.3, float.3) {
            (Some(a), Some(b)) => assert!(
                (0..3).all(|i| (a[i] - b[i]).abs() <= scale * (1.0 + 1e-9)),
                "{a:?} vs {b:?}"
            ),
            (a, b) => assert_eq!(
                a.is_some(),
                b.is_some(),
                "frame {}, {}",
                integer.0,
                integer.2
            ),
        }
    }
}

#[test]
fn trc_samples_match_their_references() {
    for name in ["pose2sim_Balancing_for_IK", "pose2sim_Standing_for_Scaling"] {
        let rows = import_frames(&data(&format!("recordings/{name}.trc")));
        let reference = read_rows(&data(&format!("recordings/{name}.reference.csv")));
        assert_eq!(rows.len(), reference.len(), "{name}");
        for (row, expected) in rows.iter().zip(&reference) {
            assert_eq!((row.0, &row.2), (expected.0, &expected.2), "{name}");
            let (time, expected_time) = (row.1.expect("time"), expected.1.expect("time"));
            assert!(
                (time - expected_time).abs() < 1e-12,
                "{name}: {time} vs {expected_time}"
            );
            match (row.3, expected.3) {
                (Some(a), Some(b)) => assert!(
                    (0..3).all(|i| (a[i] - b[i]).abs() <= 1e-9 * b[i].abs().max(1.0)),
                    "{name}: {a:?} vs {b:?}"
                ),
                (a, b) => assert_eq!(
                    a.is_some(),
                    b.is_some(),
                    "{name}: frame {}, {}",
                    row.0,
                    row.2
                ),
            }
        }
    }
}

/// Runs `import --frames` on `bytes` written to a file called `name`; returns stderr.
fn import_error(name: &str, bytes: &[u8], extra: &[&str]) -> String {
    let dir = tempfile::tempdir().expect("temp dir");
    let input = dir.path().join(name);
    std::fs::write(&input, bytes).expect("write");
    let output = dir.path().join("frames.csv");
    let mut args = vec![
        "import",
        input.to_str().expect("utf-8"),
        "--frames",
        "-o",
        output.to_str().expect("utf-8"),
    ];
    args.extend_from_slice(extra);
    let out = axiscal(&args);
    assert_eq!(out.status.code(), Some(1), "{name}: {}", text(&out.stderr));
    assert!(!output.exists(), "{name}: nothing is written");
    text(&out.stderr)
}

#[test]
fn bad_recordings_are_refused_saying_where_and_why() {
    let c3d = std::fs::read(data("c3d/pc_real.c3d")).expect("sample");
    let stderr = import_error("cut.c3d", &c3d[..c3d.len() / 2], &[]);
    assert!(
        stderr.contains("cut.c3d, byte ") && stderr.contains("truncated"),
        "{stderr}"
    );

    let trc = "PathFileType\t4\t(X/Y/Z)\tx.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n100\t100\t2\t1\tmm\nFrame#\tTime\tA\n\t\tX1\tY1\tZ1\n1\t0\t1\t2\t3\n2\t0.01\t1\tx\t3\n";
    let stderr = import_error("bad.trc", trc.as_bytes(), &[]);
    assert!(
        stderr.contains("bad.trc:7, column 'field 4'") && stderr.contains("hint:"),
        "{stderr}"
    );

    let stderr = import_error("ours.csv", b"joint,pose,marker,x,y,z\n3,0,A,1,2,3\n", &[]);
    assert!(
        stderr.contains("already an axiscal measurement file"),
        "{stderr}"
    );

    let stderr = import_error("forced.csv", b"hello\n", &["--format", "vicon"]);
    assert!(stderr.contains("forced.csv:"), "{stderr}");
    let stderr = import_error("steps.c3d", &c3d, &["--protocol", "step-deg=10"]);
    assert!(stderr.contains("step-deg needs joints="), "{stderr}");
    let stderr = import_error("units.c3d", &c3d, &["--units", "m"]);
    assert!(stderr.contains("--units are for point lists"), "{stderr}");
    let stderr = import_error("x.csv", b"hello\n", &["--format", "nope"]);
    assert!(stderr.contains("unknown format 'nope'"), "{stderr}");
}

#[test]
fn an_existing_output_is_kept_without_force() {
    let dir = tempfile::tempdir().expect("temp dir");
    let output = dir.path().join("frames.csv");
    std::fs::write(&output, "mine").expect("write");
    let recording = data("c3d/basketball.c3d");
    let args = [
        "import",
        recording.to_str().expect("utf-8"),
        "--frames",
        "-o",
        output.to_str().expect("utf-8"),
    ];
    let out = axiscal(&args);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("--force"),
        "{}",
        text(&out.stderr)
    );
    assert_eq!(std::fs::read_to_string(&output).expect("read"), "mine");
    let forced: Vec<&str> = args.iter().copied().chain(["--force"]).collect();
    assert!(axiscal(&forced).status.success());
    let rows: HashMap<u64, usize> =
        read_rows(&output)
            .iter()
            .fold(HashMap::new(), |mut frames, row| {
                *frames.entry(row.0).or_default() += 1;
                frames
            });
    assert_eq!(rows.len(), 34);
    assert!(rows.values().all(|&n| n == 22));
}
