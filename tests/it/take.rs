//! A continuous take, as a motion-capture system records it: `simulate --take` writes one,
//! `import` segments it into still poses and joints, and `solve` on it finds the same axes as
//! on the per-pose measurement file of the same truth, within the uncertainties it reports.

use crate::common;

use std::path::Path;

use common::{axiscal, ok, text};
use serde_json::Value;

fn path(dir: &Path, name: &str) -> String {
    dir.join(name).to_str().expect("utf-8").to_owned()
}

fn json(path: &str) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("read")).expect("json")
}

const PROTOCOL: &str = "joints=3,4,5,6,steps=6,step-deg=10,home-deg=0,0,0,0,30,0";

/// (direction, point, direction std in degrees, point std in mm) of each joint's axis.
type Axis = ([f64; 3], [f64; 3], f64, f64);

fn axes(report: &Value) -> Vec<(u64, Axis)> {
    let vector = |v: &Value| [0, 1, 2].map(|i| v[i].as_f64().expect("a number"));
    report["axes"]
        .as_array()
        .expect("axes")
        .iter()
        .map(|axis| {
            (
                axis["joint"].as_u64().expect("joint"),
                (
                    vector(&axis["direction"]),
                    vector(&axis["point"]),
                    axis["direction_std_deg"].as_f64().expect("std"),
                    axis["point_std_mm"].as_f64().expect("std"),
                ),
            )
        })
        .collect()
}

/// The angle between two axes' directions (degrees) and the distance of `b`'s point from
/// `a`'s line (mm).
fn axis_difference(a: &Axis, b: &Axis) -> (f64, f64) {
    let dot: f64 = (0..3).map(|i| a.0[i] * b.0[i]).sum();
    let angle = dot.abs().min(1.0).acos().to_degrees();
    let offset: Vec<f64> = (0..3).map(|i| b.1[i] - a.1[i]).collect();
    let along: f64 = (0..3).map(|i| offset[i] * a.0[i]).sum();
    let distance = (offset.iter().map(|o| o * o).sum::<f64>() - along * along)
        .max(0.0)
        .sqrt();
    (angle, distance)
}

#[test]
fn a_simulated_take_solves_to_the_axes_of_its_per_pose_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    for (take, seed) in [("take.c3d", "3"), ("take.trc", "4")] {
        let (take, truth) = (path(dir.path(), take), path(dir.path(), "truth.json"));
        let (measurements, per_pose) =
            (path(dir.path(), "take.csv"), path(dir.path(), "poses.csv"));
        let (from_take, from_poses) = (
            path(dir.path(), "take.json"),
            path(dir.path(), "poses.json"),
        );
        ok(&[
            "simulate", "--take", "-o", &take, "--seed", seed, "--truth", &truth, "--force",
        ]);
        ok(&["simulate", "-o", &per_pose, "--seed", seed, "--force"]);
        let summary = text(
            &ok(&[
                "import",
                &take,
                "-o",
                &measurements,
                "--protocol",
                PROTOCOL,
                "--force",
            ])
            .stdout,
        );
        assert!(summary.contains("29 still poses"), "{summary}");
        assert!(
            summary.contains("is back home: it closes one sweep and is pose 0 of the next"),
            "{summary}"
        );
        // import + solve, and solve on the recording itself, agree exactly.
        ok(&["solve", &measurements, "-o", &from_take, "--force"]);
        let direct = path(dir.path(), "direct.json");
        ok(&[
            "solve",
            &take,
            "--protocol",
            PROTOCOL,
            "-o",
            &direct,
            "--force",
        ]);
        assert_eq!(axes(&json(&from_take)), axes(&json(&direct)));
        ok(&["solve", &per_pose, "-o", &from_poses, "--force"]);

        let truth: Vec<(u64, Axis)> = json(&truth)["axes"]
            .as_array()
            .expect("axes")
            .iter()
            .map(|axis| {
                let vector = |v: &Value| [0, 1, 2].map(|i| v[i].as_f64().expect("a number"));
                let joint = axis["joint"].as_u64().expect("joint");
                (
                    joint,
                    (vector(&axis["direction"]), vector(&axis["point"]), 0.0, 0.0),
                )
            })
            .collect();
        let (take_axes, pose_axes) = (axes(&json(&from_take)), axes(&json(&from_poses)));
        assert_eq!(take_axes.len(), 4);
        for ((joint, take_axis), (_, pose_axis)) in take_axes.iter().zip(&pose_axes) {
            let (_, true_axis) = truth.iter().find(|(j, _)| j == joint).expect("a true axis");
            // Against the truth: within 4 of the take's own reported sigmas (its effective
            // sample counts make them honest despite the correlated noise).
            let (angle, distance) = axis_difference(true_axis, take_axis);
            assert!(
                angle < 4.0 * take_axis.2,
                "{take} joint {joint}: {angle} deg, std {}",
                take_axis.2
            );
            assert!(
                distance < 4.0 * take_axis.3,
                "{take} joint {joint}: {distance} mm, std {}",
                take_axis.3
            );
            // Against the per-pose file: within 4 sigmas of the difference.
            let (angle, distance) = axis_difference(pose_axis, take_axis);
            assert!(
                angle < 4.0 * take_axis.2.hypot(pose_axis.2),
                "{take} joint {joint}: {angle} deg"
            );
            assert!(
                distance < 4.0 * take_axis.3.hypot(pose_axis.3),
                "{take} joint {joint}: {distance} mm"
            );
            // The take's uncertainty is of the per-pose file's size: 50 samples there, about
            // 500 frames worth 9 each here (AR(1) noise, rho 0.8).
            let ratio = take_axis.2 / pose_axis.2;
            assert!(
                (0.5..2.0).contains(&ratio),
                "{take} joint {joint}: std ratio {ratio}"
            );
        }
    }
}

#[test]
fn a_take_longer_than_65535_frames_round_trips_through_c3d() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (take, frames) = (path(dir.path(), "long.c3d"), path(dir.path(), "frames.csv"));
    let written = text(
        &ok(&[
            "simulate",
            "--take",
            "--still-s",
            "10",
            "-o",
            &take,
            "--dropouts",
            "0",
        ])
        .stdout,
    );
    assert!(written.contains("a take of 81"), "{written}");
    ok(&["import", &take, "--frames", "-o", &frames]);
    let frames_csv = std::fs::read_to_string(&frames).expect("frames");
    let rows: Vec<&str> = frames_csv.lines().skip(1).collect();
    let (count, last) = (rows.len(), rows.last().expect("rows"));
    let frame: u64 = last
        .split(',')
        .next()
        .and_then(|f| f.parse().ok())
        .expect("a frame");
    assert!(frame > 65_535, "{last}");
    assert_eq!(count as u64, frame * 5);
    let measurements = path(dir.path(), "long.csv");
    let summary = text(&ok(&["import", &take, "-o", &measurements, "--protocol", PROTOCOL]).stdout);
    assert!(summary.contains("29 still poses"), "{summary}");
}

#[test]
fn a_take_that_does_not_fit_the_protocol_says_where_and_what_was_expected() {
    let dir = tempfile::tempdir().expect("temp dir");
    let take = path(dir.path(), "take.trc");
    ok(&["simulate", "--take", "-o", &take]);
    let out_csv = path(dir.path(), "m.csv");
    for (protocol, expected) in [
        ("joints=3,4,5", "expected 3 sweeps, one per joint [3, 4, 5]"),
        ("joints=3,4,5,6,steps=5", "the sweep of joint 3 (0.00-"),
    ] {
        let out = axiscal(&["import", &take, "-o", &out_csv, "--protocol", protocol]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{stderr}");
        assert!(
            stderr.contains(expected) && stderr.contains("--protocol"),
            "{protocol}: {stderr}"
        );
        assert!(!Path::new(&out_csv).exists());
    }
    let out = axiscal(&[
        "import",
        &take,
        "-o",
        &out_csv,
        "--protocol",
        "joints=3,steps",
    ]);
    assert_eq!(out.status.code(), Some(1));
}

#[test]
fn a_joint_log_names_the_joints_and_gives_the_commanded_angles() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (take, log) = (path(dir.path(), "take.c3d"), path(dir.path(), "log.csv"));
    ok(&["simulate", "--take", "-o", &take, "--joint-log", &log]);
    let measurements = path(dir.path(), "m.csv");
    let summary = text(&ok(&["import", &take, "-o", &measurements, "--joint-log", &log]).stdout);
    assert!(
        summary.contains("joint 5: still poses 15, 16, 17, 18, 19, 20, 21 (commanded 30, 40, 50, 60, 70, 80, 90 deg)"),
        "{summary}"
    );
    let report = path(dir.path(), "r.json");
    ok(&["solve", &measurements, "-o", &report]);
    let joints: Vec<u64> = axes(&json(&report)).iter().map(|(j, _)| *j).collect();
    assert_eq!(joints, [3, 4, 5, 6]);
}

/// The readers of the Python registry, run on `take` by the interpreter of
/// `target/python-tools`: for each, the frame count and the first marker's first and last
/// points, as JSON.
const READ_WITH_EZC3D_AND_C3D: &str = r#"
import json, sys, warnings
warnings.simplefilter("ignore")
import c3d, ezc3d
path = sys.argv[1]
points = ezc3d.c3d(path)["data"]["points"]
found = {"ezc3d": {"frames": points.shape[2],
                   "first": points[:3, 0, 0].tolist(), "last": points[:3, 0, -1].tolist()}}
with open(path, "rb") as handle:
    reader = c3d.Reader(handle)
    frames = [p[0, :3].tolist() for _, p, _ in reader.read_frames()]
found["c3d"] = {"frames": len(frames), "first": frames[0], "last": frames[-1]}
print(json.dumps(found))
"#;

/// A take longer than 65,535 frames, which the header's 16-bit words cannot count, is
/// written so that the Python registry's two readers (ezc3d 1.7.2, which refuses a
/// POINT:FRAMES that is no integer, and `c3d` 0.6.0) read every frame as axiscal does.
#[test]
fn a_long_take_is_read_whole_by_ezc3d_and_c3d() {
    let dir = tempfile::tempdir().expect("temp dir");
    let markers = path(dir.path(), "three.json");
    std::fs::write(
        &markers,
        r#"{"name": "three", "description": "three markers", "frame": "tool0", "markers": [
            {"name": "A", "position_mm": [0, 0, 60]}, {"name": "B", "position_mm": [50, 0, 60]},
            {"name": "C", "position_mm": [0, 50, 60]}]}"#,
    )
    .expect("marker set");
    let (take, frames) = (path(dir.path(), "long.c3d"), path(dir.path(), "frames.csv"));
    let written = text(
        &ok(&[
            "simulate",
            "--take",
            "-o",
            &take,
            "--still-s",
            "20",
            "--markers",
            &markers,
            "--joints",
            "6",
            "--steps",
            "2",
            "--rate-hz",
            "1000",
            "--dropouts",
            "0",
        ])
        .stdout,
    );
    let count: usize = written
        .strip_prefix("a take of ")
        .and_then(|rest| rest.split(' ').next())
        .and_then(|count| count.parse().ok())
        .unwrap_or_else(|| panic!("{written}"));
    assert!(count > 65_535, "{written}");

    ok(&["import", &take, "--frames", "-o", &frames]);
    let ours: Vec<[f64; 3]> = std::fs::read_to_string(&frames)
        .expect("frames")
        .lines()
        .skip(1)
        .filter(|row| row.split(',').nth(2) == Some("A"))
        .map(|row| {
            let fields: Vec<f64> = row
                .split(',')
                .skip(3)
                .map(|field| field.parse().expect("a point"))
                .collect();
            [fields[0], fields[1], fields[2]]
        })
        .collect();
    assert_eq!(ours.len(), count);

    let out = std::process::Command::new(common::python_tools())
        .args(["-c", READ_WITH_EZC3D_AND_C3D, &take])
        .output()
        .expect("python runs");
    assert!(out.status.success(), "{}", text(&out.stderr));
    let found: Value = serde_json::from_slice(&out.stdout).expect("json");
    for reader in ["ezc3d", "c3d"] {
        let found = &found[reader];
        assert_eq!(
            found["frames"].as_u64(),
            Some(count as u64),
            "{reader}: {found}"
        );
        for (key, expected) in [("first", ours[0]), ("last", ours[count - 1])] {
            for axis in 0..3 {
                let value = found[key][axis].as_f64().expect("a coordinate");
                assert!(
                    (value - expected[axis]).abs() < 1e-9,
                    "{reader} {key}: {found} vs {expected:?}"
                );
            }
        }
    }
}

/// A take whose C3D labels repeat one (L3 twice): `import` names the second `L3 (2)` and
/// says so, and `solve` takes the measurements it writes, each marker under its own name.
#[test]
fn a_take_with_a_repeated_label_imports_into_measurements_that_solve() {
    let dir = tempfile::tempdir().expect("temp dir");
    let take = path(dir.path(), "take.c3d");
    ok(&["simulate", "--take", "-o", &take, "--dropouts", "0"]);
    let mut bytes = std::fs::read(&take).expect("take");
    let at = bytes
        .windows(10)
        .position(|window| window == b"L1L2L3L4L5")
        .expect("POINT:LABELS");
    bytes[at + 6..at + 8].copy_from_slice(b"L3");
    std::fs::write(&take, &bytes).expect("write");

    let measurements = path(dir.path(), "m.csv");
    let out = ok(&["import", &take, "-o", &measurements, "--protocol", PROTOCOL]);
    assert!(
        text(&out.stderr).contains(
            "POINT:LABELS names 1 point(s) like an earlier one: they are read as 'L3 (2)'"
        ),
        "{}",
        text(&out.stderr)
    );
    let report = path(dir.path(), "r.json");
    ok(&["solve", &measurements, "-o", &report]);
    let markers: Vec<String> = json(&report)["home_markers"]["markers"]
        .as_array()
        .expect("home markers")
        .iter()
        .map(|marker| marker["marker"].as_str().expect("a name").to_owned())
        .collect();
    assert_eq!(markers, ["L1", "L2", "L3", "L3 (2)", "L5"]);
}

#[test]
fn a_joint_log_without_a_swept_joint_is_refused_naming_the_sweep() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (take, log) = (path(dir.path(), "take.c3d"), path(dir.path(), "log.csv"));
    ok(&["simulate", "--take", "-o", &take, "--joint-log", &log]);
    // The take turns joints 3, 4, 5 and 6; this log stops at q4 (time_s,q1_deg..q4_deg).
    let short_log = path(dir.path(), "q1-q4.csv");
    let lines: Vec<String> = std::fs::read_to_string(&log)
        .expect("log")
        .lines()
        .map(|line| line.split(',').take(5).collect::<Vec<_>>().join(","))
        .collect();
    assert_eq!(lines[0], "time_s,q1_deg,q2_deg,q3_deg,q4_deg");
    std::fs::write(&short_log, lines.join("\n") + "\n").expect("write");
    let out_csv = path(dir.path(), "m.csv");
    for command in [
        vec!["import", &take, "-o", &out_csv, "--joint-log", &short_log],
        vec!["solve", &take, "-o", &out_csv, "--joint-log", &short_log],
    ] {
        let out = axiscal(&command);
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{command:?}: {stderr}");
        // Joint 5's sweep (pose 0 at its home, 30 deg, then 40 to 90): the third, still
        // poses 15 to 21, which 0.1 numbered joint 4 with "commanded" angles of joint 4.
        assert!(
            stderr.contains("the sweep of 7 poses at ")
                && stderr.contains("(still poses 15 to 21)")
                && stderr.contains("its markers turn by 60.")
                && stderr.contains("no angle of the joint log changes by more than 0.0 deg")
                && stderr.contains("the log gives joints 1 to 4"),
            "{command:?}: {stderr}"
        );
        assert!(!Path::new(&out_csv).exists());
    }
}

#[test]
fn a_sweep_the_joint_log_gives_to_a_joint_already_swept_is_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (take, log) = (path(dir.path(), "take.c3d"), path(dir.path(), "log.csv"));
    ok(&["simulate", "--take", "-o", &take, "--joint-log", &log]);
    // A log whose q4 column mixes in joint 5's angles (q4 + 2 (q5 - 30)): over joint 5's
    // sweep it changes more than q5 does.
    let mixed = path(dir.path(), "mixed.csv");
    let lines: Vec<String> = std::fs::read_to_string(&log)
        .expect("log")
        .lines()
        .map(|line| {
            let mut fields: Vec<String> = line.split(',').map(str::to_owned).collect();
            if let (Ok(q4), Ok(q5)) = (fields[4].parse::<f64>(), fields[5].parse::<f64>()) {
                fields[4] = (q4 + 2.0 * (q5 - 30.0)).to_string();
            }
            fields.join(",")
        })
        .collect();
    std::fs::write(&mixed, lines.join("\n") + "\n").expect("write");
    let out = axiscal(&[
        "import",
        &take,
        "-o",
        &path(dir.path(), "m.csv"),
        "--joint-log",
        &mixed,
    ]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("(still poses 15 to 21)")
            && stderr
                .contains("the joint log says it turns joint 4, as does the sweep of 7 poses at")
            && stderr.contains("(still poses 8 to 14)"),
        "{stderr}"
    );
}

/// `take` (a TRC file) with every marker of frames `first..=last` (TRC frame numbers) left
/// empty, as a tracker writes frames in which it saw none.
fn hide_frames(take: &str, first: u64, last: u64) -> String {
    let text = std::fs::read_to_string(take).expect("take");
    let mut out = String::new();
    for line in text.lines() {
        let fields: Vec<&str> = line.split('\t').collect();
        let frame = fields[0].parse::<u64>().ok();
        if frame.is_some_and(|frame| (first..=last).contains(&frame)) && fields.len() > 2 {
            let empty = vec![""; fields.len() - 2];
            out.push_str(&[&fields[..2], &empty].concat().join("\t"));
        } else {
            out.push_str(line);
        }
        out.push('\n');
    }
    out
}

#[test]
fn a_hold_no_camera_saw_makes_no_still_pose() {
    let dir = tempfile::tempdir().expect("temp dir");
    let take = path(dir.path(), "take.trc");
    ok(&["simulate", "--take", "-o", &take, "--dropouts", "0"]);
    // 240 Hz, 2 s holds, 10 deg steps at 10 deg/s: joint 3's second step (to 20 deg) moves
    // over frames 1201-1440 and holds over frames 1441-1920. Hide the whole hold.
    let hidden = path(dir.path(), "hidden.trc");
    std::fs::write(&hidden, hide_frames(&take, 1441, 1920)).expect("write");
    let out_csv = path(dir.path(), "m.csv");
    let summary = text(
        &ok(&[
            "import",
            &hidden,
            "-o",
            &out_csv,
            "--protocol",
            "joints=3,4,5,6",
        ])
        .stdout,
    );
    // 28 of the 29 holds: the frames before the hidden one, in motion, made no pose of it.
    assert!(summary.contains("28 still poses"), "{summary}");
    assert!(
        summary.contains("joint 3: still poses 1, 2, 3, 4, 5, 6 ("),
        "{summary}"
    );
    assert!(
        summary.contains("6.00-8.00 s (480 frames): no marker seen in any of these frames"),
        "{summary}"
    );
    // With the protocol's steps, the sweep is short of a pose: an error, not a made-up pose.
    let out = axiscal(&[
        "import",
        &hidden,
        "-o",
        &out_csv,
        "--protocol",
        PROTOCOL,
        "--force",
    ]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("the sweep of joint 3 (") && stderr.contains("6 still poses"),
        "{stderr}"
    );
}
