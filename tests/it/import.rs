//! `axiscal import` as a user runs it: real recordings in, their frames out, checked against
//! what independent readers make of the same files (tests/data/c3d/README.md,
//! tests/data/recordings/README.md). The c3d.org samples and the vendors' mocap exports are
//! the project's shared data beside the repository (`../shared/data/c3d/`,
//! `../shared/data/mocap/`, each with its references); where that folder is absent the
//! tests that need it say so and check nothing.

use crate::common;

use axiscal::io::recordings::{Recording, c3d_bytes};
use common::{axiscal, shared_data_or_skip, text};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

fn data(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(path)
}

/// A small C3D take of our own writer: `frames` frames of three markers moving apart.
fn own_c3d(frames: usize) -> Vec<u8> {
    let labels: Vec<String> = ["A", "B", "C"].map(String::from).to_vec();
    let points = (0..frames * labels.len())
        .map(|i| [i as f64, 100.0 + i as f64, -50.0])
        .collect();
    c3d_bytes(&Recording {
        format: String::new(),
        rate_hz: 100.0,
        first_frame: 1,
        start_time_s: 0.0,
        labels,
        points,
        warnings: Vec::new(),
    })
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
    let Some(samples) = shared_data_or_skip("c3d") else {
        return;
    };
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
        let rows = import_frames(&samples.join(format!("{name}.c3d")));
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(samples.join(format!("reference/{name}.json")))
                .expect("summary"),
        )
        .expect("json");
        let scale = summary["point_scale"].as_f64().expect("point_scale");
        let rate = summary["rate_hz"].as_f64().expect("rate_hz");
        let tolerance = if scale > 0.0 { scale / 2.0 } else { 1e-4 };
        let reference = read_rows(&samples.join(format!("reference/{name}.csv")));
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
    let Some(samples) = shared_data_or_skip("c3d") else {
        return;
    };
    let [pc_int, pc_real, dec_real, sgi_int] = ["pc_int", "pc_real", "dec_real", "sgi_int"]
        .map(|name| import_frames(&samples.join(format!("{name}.c3d"))));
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
    let c3d = own_c3d(200);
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
    let recording = dir.path().join("take.c3d");
    std::fs::write(&recording, own_c3d(34)).expect("write");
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
    assert!(rows.values().all(|&n| n == 3));
}

/// Imports `recording` with --frames: its rows, and what it printed (stdout, stderr).
fn import_frames_saying(recording: &Path) -> (Vec<Row>, String, String) {
    let dir = tempfile::tempdir().expect("temp dir");
    let frames = dir.path().join("frames.csv");
    let out = axiscal(&[
        "import",
        recording.to_str().expect("utf-8"),
        "--frames",
        "-o",
        frames.to_str().expect("utf-8"),
    ]);
    let (stdout, stderr) = (text(&out.stdout), text(&out.stderr));
    assert!(out.status.success(), "{}: {stderr}", recording.display());
    (read_rows(&frames), stdout, stderr)
}

/// The vendors' exports of `../shared/data/mocap/` (Motive 1.x to 3.x, Vicon Nexus and the
/// older Vicon layout, TRC from EVaRT, Cortex and Mokka), each against its reference
/// `FILE.frames.csv`, made by an independent reader of the standard library alone: every
/// point to 1e-6 mm, every gap a gap, the frames and names in order, and the time to the
/// file's millisecond (Motive 3 rounds its time column to 1 ms at 360 Hz).
#[test]
fn every_mocap_export_imports_and_matches_its_reference() {
    let Some(mocap) = shared_data_or_skip("mocap") else {
        return;
    };
    // (file, what the summary line says, a warning it must print, points, missing points)
    let exports = [
        (
            "motive_v1.21_rigidbody_markers_m.csv",
            "format version 1.21",
            None,
            3000,
            750,
        ),
        (
            "motive_v1.23_m2x_rigidbody_markers_m_crlf.csv",
            "format version 1.23",
            None,
            3992,
            4,
        ),
        (
            "motive_v1.23_m3x_unlabeled_markers_mm.csv",
            "units mm",
            None,
            24354,
            2049,
        ),
        (
            "vicon_nexus_trajectories_2subjects.csv",
            "Vicon Nexus CSV",
            None,
            29580,
            305,
        ),
        (
            "vicon_legacy_TRAJECTORIES_fieldnum.csv",
            "older TRAJECTORIES layout",
            None,
            38775,
            0,
        ),
        ("trc_evart_subject01_walk1.trc", "TRC", None, 6191, 0),
        ("trc_evart_init100_frame101.trc", "TRC", None, 2640, 0),
        (
            "trc_cortex8_walk_extra_names_crlf.trc",
            "TRC",
            Some(
                "names 55 markers where NumMarkers and the X/Y/Z row say 28: the 27 names after the first 28 (V_Mid_ASIS, V_Mid_PSIS, V_Pelvis_Origin, ...) have no coordinates and are left out",
            ),
            5152,
            0,
        ),
        ("trc_mokka_blanks_missing.trc", "TRC", None, 18560, 15005),
    ];
    for (name, format, warning, points, missing) in exports {
        let (rows, stdout, stderr) = import_frames_saying(&mocap.join(name));
        assert!(stdout.contains(format), "{name}: {stdout}");
        match warning {
            Some(warning) => assert!(stderr.contains(warning), "{name}: {stderr}"),
            None => assert!(!stderr.contains("warning"), "{name}: {stderr}"),
        }
        let reference = read_rows(&mocap.join(format!("{name}.frames.csv")));
        assert_eq!(
            (rows.len(), reference.len()),
            (points, points),
            "{name}: points"
        );
        let gaps = reference.iter().filter(|row| row.3.is_none()).count();
        assert_eq!(gaps, missing, "{name}: the reference's gaps");
        for (row, expected) in rows.iter().zip(&reference) {
            let at = format!("{name}: frame {}, {}", expected.0, expected.2);
            // A Motive rigid-body marker with a measured marker's name is told apart.
            let marker = row.2.strip_suffix(" (rigid body)").unwrap_or(&row.2);
            assert_eq!((row.0, marker), (expected.0, expected.2.as_str()), "{at}");
            let (time, expected_time) = (row.1.expect("time"), expected.1.expect("time"));
            assert!(
                (time - expected_time).abs() <= 0.5e-3 + 1e-9,
                "{at}: time {time}"
            );
            match (row.3, expected.3) {
                (Some(a), Some(b)) => assert!(
                    (0..3).all(|i| (a[i] - b[i]).abs() <= 1e-6),
                    "{at}: {a:?} vs {b:?}"
                ),
                (a, b) => assert_eq!(a.is_some(), b.is_some(), "{at}: {a:?} vs {b:?}"),
            }
        }
    }
}

/// Motive 3's default export holds no asset columns at all (its reference is a header):
/// refused, saying so and what to tick.
#[test]
fn a_motive_export_without_markers_is_refused_clearly() {
    let Some(mocap) = shared_data_or_skip("mocap") else {
        return;
    };
    let bytes = std::fs::read(mocap.join("motive_v1.23_m3x_no_columns_mm.csv")).expect("export");
    let stderr = import_error("no_columns.csv", &bytes, &[]);
    assert!(
        stderr.contains("no_columns.csv:7") && stderr.contains("holds no marker positions"),
        "{stderr}"
    );
    assert!(
        stderr.contains("Markers (or Rigid Body Markers) ticked"),
        "{stderr}"
    );
}

/// c3d.org's standing.C3D names ten of its 38 points twice (two marker sets): the later
/// ones are read as `NAME (2)`, said in a warning, so every point keeps its own name.
#[test]
fn repeated_c3d_labels_are_made_unique_and_said() {
    let Some(samples) = shared_data_or_skip("c3d") else {
        return;
    };
    let (rows, _, stderr) = import_frames_saying(&samples.join("standing.C3D"));
    assert!(
        stderr.contains("warning: ")
            && stderr.contains("POINT:LABELS names 10 point(s) like an earlier one: they are read as 'r should (2)', 'l should (2)', 'c7 (2)', 'sacrum (2)', 'r asis (2)', ..."),
        "{stderr}"
    );
    let first_frame: Vec<&str> = rows
        .iter()
        .take_while(|row| row.0 == rows[0].0)
        .map(|row| row.2.as_str())
        .collect();
    assert_eq!(first_frame.len(), 38);
    let mut unique = first_frame.clone();
    unique.sort_unstable();
    unique.dedup();
    assert_eq!(unique.len(), 38, "{first_frame:?}");
    assert_eq!(
        (first_frame[0], first_frame[22]),
        ("r should", "r should (2)")
    );
}

/// `bytes`, an Intel C3D file, with POINT:SCALE (a float) set to `scale`.
fn with_point_scale(mut bytes: Vec<u8>, scale: f32) -> Vec<u8> {
    let mut at = (usize::from(bytes[0]) - 1) * 512 + 4;
    let mut records = Vec::new();
    loop {
        let length = usize::from((bytes[at] as i8).unsigned_abs());
        if length == 0 {
            break;
        }
        let (id, name) = (bytes[at + 1] as i8, bytes[at + 2..at + 2 + length].to_vec());
        let offset_at = at + 2 + length;
        records.push((id, name, offset_at + 2));
        let next = i16::from_le_bytes([bytes[offset_at], bytes[offset_at + 1]]);
        if next <= 0 {
            break;
        }
        at = offset_at + next as usize;
    }
    let point = records
        .iter()
        .find(|(id, name, _)| *id < 0 && name == b"POINT")
        .map(|(id, _, _)| -id)
        .expect("a POINT group");
    let (_, _, value) = records
        .iter()
        .find(|(id, name, _)| *id == point && name == b"SCALE")
        .expect("POINT:SCALE");
    assert_eq!(&bytes[*value..*value + 2], [4, 0], "a float scalar");
    bytes[value + 2..value + 6].copy_from_slice(&scale.to_le_bytes());
    bytes
}

/// A take whose points lie beyond the coordinate range every input keeps to (1e9 mm, the
/// Limits of docs/cli.md) is misread: refused where it is read, naming the frame and the marker,
/// before a take's segmentation or --protocol could be blamed.
#[test]
fn points_beyond_the_coordinate_range_are_refused_where_they_are_read() {
    let trc = "PathFileType\t4\t(X/Y/Z)\tx.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n100\t100\t2\t1\tm\nFrame#\tTime\tA\n\t\tX1\tY1\tZ1\n1\t0\t1\t2\t3\n2\t0.01\t1\t1e13\t3\n";
    let stderr = import_error("far.trc", trc.as_bytes(), &[]);
    assert!(
        stderr.contains("far.trc: frame 2, marker 'A': the point (1000, 10000000000000000, 3000) mm is beyond the coordinate range of +-1e9 mm"),
        "{stderr}"
    );
    let Some(samples) = shared_data_or_skip("c3d") else {
        return;
    };
    let scaled = with_point_scale(
        std::fs::read(samples.join("pc_int.c3d")).expect("sample"),
        1e12,
    );
    let dir = tempfile::tempdir().expect("temp dir");
    let (take, output) = (dir.path().join("scaled.c3d"), dir.path().join("m.csv"));
    std::fs::write(&take, &scaled).expect("write");
    let (take, output) = (
        take.to_str().expect("utf-8"),
        output.to_str().expect("utf-8"),
    );
    for extra in [&[][..], &["--protocol", "joints=3,4,5,6"]] {
        let out = axiscal(&[&["import", take, "-o", output][..], extra].concat());
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{stderr}");
        assert!(
            stderr.contains("scaled.c3d: frame 1, marker '")
                && stderr.contains("beyond the coordinate range")
                && stderr.contains("POINT:SCALE")
                && !stderr.contains("protocol"),
            "{stderr}"
        );
    }
}
