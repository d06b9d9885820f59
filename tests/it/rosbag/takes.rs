//! The calibration takes (calib_*) imported and solved to the axes of the same data as a
//! TRC with a joint log, and their clock reported.

use super::*;

/// Runs axiscal; panics with its output unless it succeeds. Returns stdout and stderr.
fn run_ok(args: &[&std::ffi::OsStr]) -> (String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_axiscal"))
        .args(args)
        .output()
        .unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    );
    assert!(out.status.success(), "{args:?}\n{stdout}\n{stderr}");
    (stdout, stderr)
}

/// Runs axiscal expecting a failure; returns stderr.
fn run_failing(args: &[&std::ffi::OsStr]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_axiscal"))
        .args(args)
        .output()
        .unwrap();
    assert!(!out.status.success(), "{args:?} succeeded");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn os(items: &[&str]) -> Vec<std::ffi::OsString> {
    items.iter().map(Into::into).collect()
}

/// A joint's number and axis (direction and point).
type Axis = (u64, [f64; 3], [f64; 3]);
type Axes = Vec<Axis>;

/// Each joint's axis (direction and point) in a JSON report.
fn report_axes(path: &Path) -> Axes {
    let report: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let vector = |v: &Value| [0, 1, 2].map(|i| v[i].as_f64().unwrap());
    report["axes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| {
            (
                a["joint"].as_u64().unwrap(),
                vector(&a["direction"]),
                vector(&a["point"]),
            )
        })
        .collect()
}

/// Solves `input` with `extra` arguments into a report in `dir`, returning its axes and
/// what axiscal printed.
fn solved(dir: &Path, name: &str, input: &Path, extra: &[&str]) -> (Axes, String) {
    let report = dir.join(format!("{name}.json"));
    let mut args = vec!["solve".into(), input.as_os_str().to_owned()];
    args.extend(os(extra));
    args.extend(os(&["-o"]));
    args.push(report.as_os_str().to_owned());
    let refs: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_os_str()).collect();
    let (stdout, stderr) = run_ok(&refs);
    (report_axes(&report), stdout + &stderr)
}

fn assert_same_axes(a: &[Axis], b: &[Axis], what: &str) {
    assert_eq!(
        a.iter().map(|x| x.0).collect::<Vec<_>>(),
        [4, 5, 6],
        "{what}: the swept joints"
    );
    assert_eq!(a.len(), b.len(), "{what}");
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x.0, y.0, "{what}");
        for i in 0..3 {
            assert!(
                (x.1[i] - y.1[i]).abs() < 1e-9,
                "{what}: joint {} direction {:?} against {:?}",
                x.0,
                x.1,
                y.1
            );
            assert!(
                (x.2[i] - y.2[i]).abs() < 1e-9,
                "{what}: joint {} point {:?} against {:?}",
                x.0,
                x.2,
                y.2
            );
        }
    }
}

/// The TRC of the same take with its joint log, solved as any recording is.
fn trc_axes(dir: &Path, trc: &str) -> Axes {
    let log = data("calib_joints.csv");
    solved(
        dir,
        trc,
        &data(trc),
        &["--joint-log", log.to_str().unwrap()],
    )
    .0
}

#[test]
fn point_stamped_markers_solve_to_the_axes_of_the_same_take_as_a_trc() {
    let dir = tempfile::tempdir().unwrap();
    let expected = trc_axes(dir.path(), "calib_points.trc");
    let topics = ["--marker-topic", "/mocap/m1", "/mocap/m2", "/mocap/m3"];
    let (axes, printed) = solved(dir.path(), "db3", &data("calib_points_db3"), &topics);
    assert_same_axes(&axes, &expected, "the SQLite3 bag of PointStamped markers");
    for said in [
        "paired by header stamp",
        "no model given: joints numbered in the order of /joint_states: 1 shoulder_pan_joint, 2 shoulder_lift_joint",
        "16 still poses in 480 frames",
    ] {
        assert!(printed.contains(said), "{said}\n{printed}");
    }
    assert!(!printed.contains("warning"), "{printed}");
    // import writes the same take's measurement file, markers named by their topics.
    let csv = dir.path().join("m.csv");
    let mut args = vec!["import".into(), data("calib_points_db3").into_os_string()];
    args.extend(os(&topics));
    args.extend(os(&["-o"]));
    args.push(csv.clone().into_os_string());
    run_ok(&args.iter().map(|a| a.as_os_str()).collect::<Vec<_>>());
    let written = std::fs::read_to_string(&csv).unwrap();
    assert!(
        written.contains(",m1,") && written.contains(",m3,"),
        "{written}"
    );
    let (axes, _) = solved(dir.path(), "csv", &csv, &[]);
    assert_same_axes(
        &axes,
        &expected,
        "the measurement file imported from the bag",
    );
}

#[test]
fn a_tracked_body_solves_to_the_axes_of_its_virtual_points_from_pose_and_tf() {
    let dir = tempfile::tempdir().unwrap();
    let expected = trc_axes(dir.path(), "calib_body.trc");
    let (axes, printed) = solved(
        dir.path(),
        "pose",
        &data("calib_pose_zstd.mcap"),
        &["--pose-topic", "/vrpn_mocap/flange/pose"],
    );
    assert_same_axes(&axes, &expected, "PoseStamped in a zstd MCAP");
    assert!(printed.contains("paired by header stamp"), "{printed}");
    let (axes, _) = solved(
        dir.path(),
        "tf",
        &data("calib_tf_mcap"),
        &["--tf-child", "flange_mocap"],
    );
    assert_same_axes(&axes, &expected, "/tf in an MCAP rosbag2 folder");
}

#[test]
fn import_writes_the_pose_file_of_a_tracked_body() {
    let dir = tempfile::tempdir().unwrap();
    let poses = dir.path().join("poses.csv");
    let mut args = os(&["import"]);
    args.push(data("calib_pose_zstd.mcap").into_os_string());
    args.extend(os(&["--pose-topic", "/vrpn_mocap/flange/pose", "-o"]));
    args.push(poses.clone().into_os_string());
    run_ok(&args.iter().map(|a| a.as_os_str()).collect::<Vec<_>>());
    let text = std::fs::read_to_string(&poses).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    assert_eq!(
        lines.next(),
        Some("joint,pose,body,sample,q1_deg,q2_deg,q3_deg,q4_deg,q5_deg,q6_deg,x,y,z,qw,qx,qy,qz")
    );
    let home_deg = [0.1f64, -0.5, 0.7, 0.2, 0.3, -0.1].map(f64::to_degrees);
    let mut poses_seen = std::collections::BTreeSet::new();
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        let number = |i: usize| cells[i].parse::<f64>().unwrap();
        let (joint, pose) = (number(0) as usize, number(1));
        assert_eq!(cells[2], "/vrpn_mocap/flange/pose");
        poses_seen.insert((joint, pose as u32));
        for j in 1..=6 {
            let expected = home_deg[j - 1] + if j == joint { 10.0 * pose } else { 0.0 };
            assert!((number(3 + j) - expected).abs() < 1e-9, "{line}");
        }
        let q: f64 = (13..17).map(|i| number(i) * number(i)).sum();
        assert!((q - 1.0).abs() < 1e-12 && number(13) >= 0.0, "{line}");
    }
    let expected: std::collections::BTreeSet<_> = [4, 5, 6]
        .into_iter()
        .flat_map(|j| (0..5).map(move |k| (j, k)))
        .collect();
    assert_eq!(poses_seen, expected);
}

#[test]
fn a_topic_missing_or_empty_is_an_error_listing_the_topics() {
    let bag = data("calib_points_db3");
    for (topic, said) in [
        ("/mocap/m9", "no topic /mocap/m9 in the bag; it has"),
        (
            "/mocap/lost",
            "topic /mocap/lost has no messages; the bag's topics:",
        ),
    ] {
        let mut args = os(&["solve"]);
        args.push(bag.clone().into_os_string());
        args.extend(os(&["--marker-topic", topic]));
        let stderr = run_failing(&args.iter().map(|a| a.as_os_str()).collect::<Vec<_>>());
        assert!(
            stderr.contains(said) && stderr.contains("/mocap/m1"),
            "{stderr}"
        );
    }
}

fn points_take(bag: &str) -> Result<BagTake, BagError> {
    let options = BagTakeOptions {
        joint_topic: "/joint_states".into(),
        measured: Measured::Markers(vec![
            "/mocap/m1".into(),
            "/mocap/m2".into(),
            "/mocap/m3".into(),
        ]),
        joint_names: None,
        max_gap_s: 0.5,
        limits: Limits::default(),
    };
    BagTake::read(&Bag::open(&data(bag)).unwrap(), &options)
}

#[test]
fn a_clock_jump_is_refused_and_stamps_out_of_order_are_reported() {
    let error = points_take("clock_jump.mcap").unwrap_err().to_string();
    assert!(
        error.contains("the clock of /mocap/m1 jumps back by 4.960 s"),
        "{error}"
    );
    let take = points_take("clock_out_of_order.mcap").unwrap();
    assert_eq!(take.clock, Clock::HeaderStamp);
    assert!(
        take.notes.iter().any(|n| n.contains(
            "3 messages of /mocap/m1 are stamped before the one before them (by up to 15.0 ms)"
        )),
        "{:?}",
        take.notes
    );
    assert_eq!(take.recording.frames(), 40);
    assert_eq!(take.recording.rate_hz, 25.0);
}

#[test]
fn joint_states_that_move_during_a_still_pose_are_named() {
    let take = points_take("calib_points_db3").unwrap();
    // Still at home for the first 20 frames (0-0.76 s); joint 4 steps from 0.8 s.
    assert_eq!(
        take.joint_motion_during(&[(0.0, 0.76)], 0.05, 0.5),
        Vec::<String>::new()
    );
    let moving = take.joint_motion_during(&[(0.0, 0.76), (0.7, 1.0)], 0.05, 0.5);
    assert_eq!(moving.len(), 1, "{moving:?}");
    assert!(
        moving[0].starts_with("still pose 2 (0.70-1.00 s): the markers are still, but joint 4 (wrist_1_joint) moves by"),
        "{moving:?}"
    );
}
