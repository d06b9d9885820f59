//! A laser tracker's point list as a user brings it: written the way tracker software exports
//! (a title, a header with units, tabs, metres, reference points that are no marker), placed
//! by a naming rule or by a name table, imported and solved. It must give the axes that the
//! same means give as a measurement file.

use crate::common;

use std::fmt::Write;
use std::path::Path;

use axiscal::calibration::report::Report;
use axiscal::io::measurements::read_measurements;
use common::{axiscal, ok};

fn path(p: &Path) -> &str {
    p.to_str().expect("utf-8")
}

/// The bundled file's pose means, as (name, joint, pose, marker, x, y, z in mm).
fn means() -> Vec<(String, u32, u32, String, [f64; 3])> {
    let m = read_measurements(&common::bundled_csv()).expect("bundled data");
    let mut points = Vec::new();
    for joint in &m.joints {
        for pose in &joint.poses {
            for (id, observation) in pose.markers.iter().enumerate() {
                let o = observation.as_ref().expect("every marker seen");
                let marker = &m.marker_names[id];
                points.push((
                    format!("J{}_P{}_{marker}", joint.joint, pose.pose),
                    joint.joint,
                    pose.pose,
                    marker.clone(),
                    [o.position.x, o.position.y, o.position.z],
                ));
            }
        }
    }
    points
}

fn report(path: &Path) -> Report {
    serde_json::from_str(&std::fs::read_to_string(path).expect("report")).expect("a report")
}

fn same_axes(a: &Report, b: &Report) {
    assert_eq!(a.axes.len(), 4);
    assert_eq!(a.axes.len(), b.axes.len());
    for (x, y) in a.axes.iter().zip(&b.axes) {
        assert_eq!(x.joint, y.joint);
        for k in 0..3 {
            assert!(
                (x.direction[k] - y.direction[k]).abs() < 1e-9,
                "joint {}",
                x.joint
            );
            assert!((x.point[k] - y.point[k]).abs() < 1e-6, "joint {}", x.joint);
        }
        let angles = |r: &axiscal::calibration::report::AxisReport| -> Vec<Option<f64>> {
            r.poses.iter().map(|p| p.commanded_deg).collect()
        };
        assert_eq!(angles(x), angles(y), "joint {}", x.joint);
    }
}

const PROTOCOL: &str = "steps=6,step-deg=10,home-deg=0,0,0,0,30,0";

#[test]
fn a_tracker_list_solves_like_its_measurement_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    let points = means();
    // The reference: the same means as a measurement file.
    let mut csv = String::from("joint,pose,marker,angle_deg,x,y,z\n");
    for (_, joint, pose, marker, [x, y, z]) in &points {
        let home = if *joint == 5 { 30.0 } else { 0.0 };
        let angle = home + 10.0 * f64::from(*pose);
        writeln!(csv, "{joint},{pose},{marker},{angle},{x},{y},{z}").expect("write");
    }
    let reference_csv = dir.path().join("means.csv");
    std::fs::write(&reference_csv, csv).expect("write");
    let reference_json = dir.path().join("reference.json");
    ok(&["solve", path(&reference_csv), "-o", path(&reference_json)]);
    let reference = report(&reference_json);

    // As SpatialAnalyzer-like software exports it: a title, a header with units, tabs,
    // metres, nests between the markers.
    let mut list = String::from("// Job 42: wrist calibration\nPoint Name\tX [m]\tY [m]\tZ [m]\n");
    for (k, (name, _, _, _, [x, y, z])) in points.iter().enumerate() {
        if k % 7 == 0 {
            writeln!(list, "NEST_{k}\t0.5\t0.5\t0.0").expect("write");
        }
        writeln!(
            list,
            "{name}\t{:.12}\t{:.12}\t{:.12}",
            x / 1e3,
            y / 1e3,
            z / 1e3
        )
        .expect("write");
    }
    let list_path = dir.path().join("tracker.txt");
    std::fs::write(&list_path, list).expect("write");

    // Imported, then solved ...
    let imported = dir.path().join("imported.csv");
    let out = ok(&[
        "import",
        path(&list_path),
        "--units",
        "m",
        "--protocol",
        PROTOCOL,
        "-o",
        path(&imported),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("140 points placed: 28 poses of 5 markers, joints 3 (7 poses)"),
        "{stdout}"
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("20 point(s) the naming does not place")
            && stderr.contains("'NEST_0' (line 3)"),
        "{stderr}"
    );
    let imported_json = dir.path().join("imported.json");
    ok(&["solve", path(&imported), "-o", path(&imported_json)]);
    same_axes(&report(&imported_json), &reference);

    // ... or solved directly, placed by a name table instead of a rule.
    let mut table = String::from("point;joint;pose;marker\n");
    let mut renamed = String::from("Point Name\tX [m]\tY [m]\tZ [m]\n");
    for (k, (_, joint, pose, marker, [x, y, z])) in points.iter().enumerate() {
        writeln!(table, "SP{k:04};{joint};{pose};{marker}").expect("write");
        writeln!(
            renamed,
            "SP{k:04}\t{:.12}\t{:.12}\t{:.12}",
            x / 1e3,
            y / 1e3,
            z / 1e3
        )
        .expect("write");
    }
    let table_path = dir.path().join("names.csv");
    std::fs::write(&table_path, table).expect("write");
    let renamed_path = dir.path().join("renamed.txt");
    std::fs::write(&renamed_path, renamed).expect("write");
    let direct_json = dir.path().join("direct.json");
    ok(&[
        "solve",
        path(&renamed_path),
        "--name-table",
        path(&table_path),
        "--units",
        "m",
        "--protocol",
        PROTOCOL,
        "-o",
        path(&direct_json),
    ]);
    same_axes(&report(&direct_json), &reference);
}

#[test]
fn point_list_slips_are_refused_clearly() {
    let dir = tempfile::tempdir().expect("temp dir");
    let list = dir.path().join("list.txt");
    std::fs::write(
        &list,
        "Name,X [m],Y [m],Z [m]\nJ3_P0_A,0.1,0.2,0.3\nJ3_P0_B,0.1,0.2,x\n",
    )
    .expect("write");
    let output = dir.path().join("m.csv");
    let refused = |extra: &[&str], expected: &str| {
        let mut args = vec!["import", path(&list), "-o", path(&output)];
        args.extend_from_slice(extra);
        let out = axiscal(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
        assert!(!output.exists(), "nothing is written");
    };
    // The header states metres; the list is read in mm unless told.
    refused(&[], "read the list in m (--units m)");
    refused(&["--units", "m"], "list.txt:3");
    refused(&["--units", "parsec"], "unknown length unit 'parsec'");
    refused(&["--naming", "P{pose}_{marker}"], "it has no {joint}");
    refused(&["--units", "m", "--frames"], "a point list has none");
    std::fs::write(&list, "J3_P0_A,1,2,3\nJ3_P1_A,1,2,4\n").expect("write");
    refused(
        &["--protocol", "joints=3"],
        "point names give each point's joint",
    );
    refused(&["--protocol", "steps=2"], "poses [0, 1, 2]");
    // A point list given to solve without a naming is not taken for a measurement file.
    let out = axiscal(&["solve", path(&list)]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("--format point-list"), "{stderr}");
    // List options for a measurement file are refused, not ignored.
    let out = axiscal(&["solve", path(&common::bundled_csv()), "--units", "m"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("a measurement file gives its poses"),
        "{stderr}"
    );
}
