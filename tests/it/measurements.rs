//! The measurement CSV: what it accepts, what it averages, and how it refuses bad input.

use std::path::Path;

use crate::common;

use axiscal::io::InputError;
use axiscal::io::measurements::{Measurements, parse_measurements, read_measurements};

fn parse(text: &str) -> Result<Measurements, InputError> {
    parse_measurements(text.as_bytes(), Path::new("m.csv"))
}

fn parse_err(text: &[u8]) -> InputError {
    parse_measurements(text, Path::new("m.csv")).expect_err("the input is bad")
}

const TWO_POSES: &str = "joint,pose,marker,x,y,z
1,0,A,0,0,0
1,0,B,1,0,0
1,1,A,0,0,0
1,1,B,0,1,0
";

#[test]
fn reads_the_minimal_format() {
    let m = parse(TWO_POSES).expect("valid");
    assert_eq!(m.rows, 4);
    assert_eq!(m.marker_names, vec!["A", "B"]);
    assert_eq!(m.joints.len(), 1);
    let joint = &m.joints[0];
    assert_eq!(joint.joint, 1);
    assert_eq!(joint.poses.len(), 2);
    let b = joint.poses[1].markers[1].as_ref().expect("B seen");
    assert_eq!(b.position, nalgebra::Vector3::new(0.0, 1.0, 0.0));
    assert_eq!(b.samples, 1);
    assert_eq!(b.spread_mm, 0.0);
    assert_eq!(joint.poses[1].commanded_deg, None);
}

#[test]
fn column_order_is_free_and_comments_and_blank_lines_are_skipped() {
    let text = "# exported by a camera system\n\
                z,y,x,marker,angle_deg,sample,pose,joint\n\
                # reference pose\n\
                3,2,1,A,0,0,0,4\n\
                \n\
                3,2,1,B,0,0,0,4\n\
                6,5,4,A,10,0,1,4\n\
                6,5,4,B,10,0,1,4\n";
    let m = parse(text).expect("valid");
    let pose = &m.joints[0].poses[1];
    assert_eq!(m.joints[0].joint, 4);
    assert_eq!(pose.commanded_deg, Some(10.0));
    let a = pose.markers[0].as_ref().expect("A seen");
    assert_eq!(a.position, nalgebra::Vector3::new(4.0, 5.0, 6.0));
    assert_eq!(pose.first_line, 7);
}

#[test]
fn spaces_around_fields_are_ignored() {
    let m =
        parse("joint , pose, marker ,x,y,z\n 1, 0, A , 1.5, -2 ,3\n1,1,A,1,2,3\n").expect("valid");
    let a = m.joints[0].poses[0].markers[0].as_ref().expect("A seen");
    assert_eq!(a.position, nalgebra::Vector3::new(1.5, -2.0, 3.0));
    assert_eq!(m.marker_names, vec!["A"]);
}

#[test]
fn samples_are_averaged_with_their_spread() {
    let mut text = String::from("joint,pose,marker,sample,x,y,z\n");
    for pose in 0..2 {
        for marker in ["A", "B"] {
            // Samples at +-1 mm along x about (10, 20, 30): mean exact, spread 1 mm.
            text.push_str(&format!(
                "2,{pose},{marker},0,9,20,30\n2,{pose},{marker},1,11,20,30\n"
            ));
        }
    }
    let m = parse(&text).expect("valid");
    let a = m.joints[0].poses[0].markers[0].as_ref().expect("A seen");
    assert_eq!(a.samples, 2);
    assert!((a.position - nalgebra::Vector3::new(10.0, 20.0, 30.0)).norm() < 1e-12);
    assert!((a.spread_mm - 1.0).abs() < 1e-12);
}

#[test]
fn missing_markers_are_left_out_of_their_pose() {
    let text = "joint,pose,marker,sample,x,y,z
1,0,A,0,1,2,3
1,0,B,0,4,5,6
1,1,A,0,,,
1,1,B,0,NaN,5,6
1,1,B,1,4,5,6
1,1,C,0,7,8,9
";
    let m = parse(text).expect("valid");
    let pose = &m.joints[0].poses[1];
    assert!(
        pose.markers[0].is_none(),
        "A has only an empty row in pose 1"
    );
    assert_eq!(pose.markers[1].as_ref().expect("B seen").samples, 1);
    assert_eq!(pose.missing_samples, 2);
    assert!(
        m.joints[0].poses[0].markers[2].is_none(),
        "C is not in pose 0"
    );
    assert_eq!(pose.seen().collect::<Vec<_>>(), vec![1, 2]);
}

#[test]
fn a_non_numeric_coordinate_names_line_and_column() {
    let e = parse_err(b"joint,pose,marker,x,y,z\n1,0,A,1,2,3\n1,0,B,1,two,3\n");
    assert_eq!(e.line, Some(3));
    assert_eq!(e.column.as_deref(), Some("y"));
    let text = e.to_string();
    assert!(
        text.starts_with("m.csv:3, column 'y': 'two' is not a number"),
        "{text}"
    );
    assert!(text.contains("hint:"));
}

#[test]
fn infinity_is_refused() {
    let e = parse_err(b"joint,pose,marker,x,y,z\n1,0,A,1,2,inf\n");
    assert_eq!((e.line, e.column.as_deref()), (Some(2), Some("z")));
    assert!(e.message.contains("infinite"));
    let e = parse_err(b"joint,pose,marker,x,y,z\n1,0,A,-Infinity,2,3\n");
    assert_eq!(e.column.as_deref(), Some("x"));
}

#[test]
fn bad_indices_and_angles_are_refused() {
    let e = parse_err(b"joint,pose,marker,x,y,z\nfour,0,A,1,2,3\n");
    assert_eq!(e.column.as_deref(), Some("joint"));
    // Joint 0 and joint numbers no arm has (4294967295 once allocated 34 GB) are refused.
    for joint in ["0", "65", "4294967295"] {
        let e = parse_err(format!("joint,pose,marker,x,y,z\n{joint},0,A,1,2,3\n").as_bytes());
        assert_eq!(
            (e.line, e.column.as_deref()),
            (Some(2), Some("joint")),
            "{e}"
        );
        assert!(e.to_string().contains("numbered 1 to 64"), "{e}");
    }
    let e = parse_err(b"joint,pose,marker,x,y,z\n1,-1,A,1,2,3\n");
    assert_eq!(e.column.as_deref(), Some("pose"));
    let e = parse_err(b"joint,pose,marker,sample,x,y,z\n1,0,A,1.5,1,2,3\n");
    assert_eq!(e.column.as_deref(), Some("sample"));
    let e = parse_err(b"joint,pose,marker,angle_deg,x,y,z\n1,0,A,ten,1,2,3\n");
    assert_eq!(e.column.as_deref(), Some("angle_deg"));
    let e = parse_err(b"joint,pose,marker,x,y,z\n1,0,,1,2,3\n");
    assert_eq!(e.column.as_deref(), Some("marker"));
}

#[test]
fn an_angle_that_changes_within_a_pose_is_refused() {
    let e = parse_err(b"joint,pose,marker,angle_deg,x,y,z\n1,0,A,0,1,2,3\n1,0,B,5,1,2,3\n");
    assert_eq!(e.line, Some(3));
    assert!(e.message.contains("on line 2"), "{}", e.message);
}

#[test]
fn duplicate_rows_are_refused_with_both_lines() {
    let e =
        parse_err(b"joint,pose,marker,sample,x,y,z\n1,0,A,0,1,2,3\n1,0,B,0,1,2,3\n1,0,A,0,1,2,3\n");
    assert_eq!(e.line, Some(4));
    assert!(
        e.message
            .contains("sample 0 appears twice (also on line 2)"),
        "{}",
        e.message
    );
    // Without a sample column a repeated marker is a duplicate, and the hint says what to add.
    let e = parse_err(b"joint,pose,marker,x,y,z\n1,0,A,1,2,3\n1,0,A,1,2,3\n");
    assert_eq!(e.line, Some(3));
    assert!(e.hint.contains("'sample' column"));
}

#[test]
fn a_joint_needs_a_reference_and_a_second_pose() {
    let e = parse_err(b"joint,pose,marker,x,y,z\n1,0,A,1,2,3\n1,0,B,1,2,3\n");
    assert!(
        e.message.contains("joint 1 has only one pose"),
        "{}",
        e.message
    );
    assert_eq!(e.line, Some(2));
    let e = parse_err(b"joint,pose,marker,x,y,z\n1,1,A,1,2,3\n1,2,A,1,2,3\n");
    assert!(e.message.contains("no pose 0"), "{}", e.message);
}

#[test]
fn the_column_set_is_checked() {
    let e = parse_err(b"joint,pose,marker,x,y,z,temperature\n");
    assert!(e.message.contains("unknown column 'temperature'"));
    assert_eq!(e.line, Some(1));
    let e = parse_err(b"joint,pose,x,y,z\n1,0,1,2,3\n");
    assert!(
        e.message.contains("lacks the column(s) marker"),
        "{}",
        e.message
    );
    let e = parse_err(b"joint,pose,marker,x,x,y,z\n");
    assert!(e.message.contains("'x' appears twice"));
    // A file without a header: its first row is read as one and found wanting.
    let e = parse_err(b"1,0,A,1,2,3\n");
    assert!(e.message.contains("unknown column '1'"), "{}", e.message);
    // Header names are case-insensitive and a UTF-8 byte-order mark is ignored.
    let m = parse_measurements(
        "\u{feff}Joint,Pose,Marker,X,Y,Z\n1,0,A,1,2,3\n1,1,A,1,2,3\n".as_bytes(),
        Path::new("m.csv"),
    );
    assert!(m.is_ok(), "{m:?}");
}

#[test]
fn empty_inputs_are_refused() {
    assert!(parse_err(b"").message.contains("empty"));
    assert!(parse_err(b"# only a comment\n\n").message.contains("empty"));
    assert!(
        parse_err(b"joint,pose,marker,x,y,z\n")
            .message
            .contains("no data rows")
    );
}

#[test]
fn a_ragged_row_is_refused() {
    let e = parse_err(b"joint,pose,marker,x,y,z\n1,0,A,1,2\n");
    assert_eq!(e.line, Some(2));
    assert!(e.message.contains("5 fields but the header has 6"));
}

#[test]
fn non_utf8_text_is_refused_with_its_place() {
    let e = parse_err(b"joint,pose,marker,x,y,z\n1,0,\xff\xfe,1,2,3\n");
    assert_eq!((e.line, e.column.as_deref()), (Some(2), Some("marker")));
    assert!(e.hint.contains("UTF-8"));
    let e = parse_err(b"joint,pose,mark\xe9r,x,y,z\n");
    assert!(e.message.contains("UTF-8"));
}

#[test]
fn a_missing_file_is_a_clear_error() {
    let e = read_measurements(Path::new("/nonexistent/m.csv")).expect_err("no such file");
    assert!(
        e.to_string()
            .starts_with("/nonexistent/m.csv: cannot read the measurement file")
    );
}

#[test]
fn the_bundled_measurements_parse() {
    let m = read_measurements(&common::bundled_csv()).expect("bundled data are valid");
    assert_eq!(
        m.joints.iter().map(|j| j.joint).collect::<Vec<_>>(),
        vec![3, 4, 5, 6]
    );
    for joint in &m.joints {
        assert_eq!(joint.poses.len(), 7);
        for pose in &joint.poses {
            assert_eq!(pose.seen().count(), 5);
            assert!(pose.markers.iter().flatten().all(|o| o.samples == 50));
        }
    }
}

/// Marker names that a CSV must quote, or that hold spaces.
const AWKWARD_NAMES: [&str; 4] = [
    "L1, left",
    "5\" bracket",
    "top marker",
    "\"quoted\",and, more",
];

#[test]
fn marker_names_with_commas_quotes_and_spaces_survive_every_csv_axiscal_writes() {
    use axiscal::experiment::simulate::{SimulatedRow, to_csv};
    use axiscal::experiment::validation_poses::{ValidationRow, validation_csv};
    use axiscal::io::measurements::{measurements_csv, parse_validation};
    use nalgebra::Vector3;

    let names: Vec<String> = AWKWARD_NAMES.iter().map(|n| n.to_string()).collect();
    let position = |pose: u32, marker: usize, sample: u32| {
        Vector3::new(
            10.0 * marker as f64 + f64::from(sample),
            f64::from(pose),
            -0.25 * marker as f64,
        )
    };
    // simulate's measurement file: two poses, two samples each, one marker occluded once.
    let mut rows = Vec::new();
    for pose in 0..2 {
        for marker in 0..names.len() {
            for sample in 0..2 {
                rows.push(SimulatedRow {
                    joint: 2,
                    pose,
                    marker,
                    sample,
                    angle_deg: 10.0 * f64::from(pose),
                    position: ((pose, marker, sample) != (1, 3, 1))
                        .then(|| position(pose, marker, sample)),
                });
            }
        }
    }
    let text = to_csv(&rows, &names, "awkward names", None);
    let read = parse(&text).expect("simulate's file reads back");
    assert_eq!(read.marker_names, names, "{text}");
    assert_eq!(read.rows, rows.len() as u64);
    let pose1 = &read.joints[0].poses[1];
    assert_eq!(pose1.markers[3].as_ref().expect("seen once").samples, 1);
    let mean = pose1.markers[2].as_ref().expect("seen").position;
    assert!(
        (mean - Vector3::new(20.5, 1.0, -0.5)).norm() < 1e-12,
        "{mean}"
    );

    // import's measurement file, written from what was read: the same names and means.
    let again = parse(&measurements_csv(&read, "written back")).expect("reads back");
    assert_eq!(again.marker_names, names);
    for (a, b) in read.joints[0].poses.iter().zip(&again.joints[0].poses) {
        for (x, y) in a.markers.iter().zip(&b.markers) {
            let (x, y) = (x.as_ref().expect("seen"), y.as_ref().expect("seen"));
            assert!((x.position - y.position).norm() < 1e-12);
        }
    }

    // The validation file.
    let validation_rows: Vec<ValidationRow> = (0..names.len())
        .map(|marker| ValidationRow {
            pose: 0,
            marker,
            sample: 0,
            q_deg: vec![0.0, 5.0],
            position: position(0, marker, 0),
        })
        .collect();
    let text = validation_csv(&validation_rows, &names, "awkward names", 3);
    let data = parse_validation(text.as_bytes(), Path::new("v.csv")).expect("reads back");
    assert_eq!(data.marker_names, names, "{text}");
    assert_eq!(data.poses[0].q_deg, [0.0, 5.0]);
}
