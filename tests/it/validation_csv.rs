//! The validation CSV: what it accepts, what it averages, and how it refuses bad input (the
//! file, line and column, and what to do).

use std::path::Path;

use axiscal::io::InputError;
use axiscal::io::measurements::{ValidationData, parse_validation};

fn parse(text: &str) -> Result<ValidationData, InputError> {
    parse_validation(text.as_bytes(), Path::new("v.csv"))
}

fn parse_err(text: &str) -> InputError {
    parse(text).expect_err("the input is bad")
}

const TWO_POSES: &str = "# validation poses
pose,marker,sample,q1_deg,q2_deg,x,y,z
0,A,0,10,-20,1,2,3
0,A,1,10,-20,3,2,1
0,B,0,10,-20,0,0,0
1,A,0,0,45.5,4,5,6
1,B,0,0,45.5,,,
";

#[test]
fn reads_poses_with_every_joint_angle_and_averages_samples() {
    let v = parse(TWO_POSES).expect("valid");
    assert_eq!(v.joints, 2);
    assert_eq!(v.marker_names, ["A", "B"]);
    assert_eq!(v.poses.len(), 2);
    assert_eq!(v.poses[0].q_deg, [10.0, -20.0]);
    assert_eq!(v.poses[1].q_deg, [0.0, 45.5]);
    let a = v.poses[0].markers[0].as_ref().expect("A seen");
    assert_eq!(a.position, nalgebra::Vector3::new(2.0, 2.0, 2.0));
    assert_eq!(a.samples, 2);
    // An empty coordinate is a marker not seen.
    assert!(v.poses[1].markers[1].is_none());
    assert_eq!(v.poses[1].first_line, 6);
}

#[test]
fn joint_columns_may_come_in_any_order_with_any_case() {
    let v = parse("Q2_DEG,x,y,z,marker,pose,q1_deg\n5,1,2,3,A,0,7\n").expect("valid");
    assert_eq!(v.poses[0].q_deg, [7.0, 5.0]);
}

/// The error is at `line` and `column` and its message contains `what`.
fn assert_error(text: &str, line: Option<u64>, column: Option<&str>, what: &str) {
    let e = parse_err(text);
    assert_eq!(e.line, line, "{e}");
    assert_eq!(e.column.as_deref(), column, "{e}");
    assert!(e.message.contains(what), "{e}");
    assert!(!e.hint.is_empty(), "{e}");
    assert!(e.to_string().starts_with("v.csv"), "{e}");
}

#[test]
fn a_bad_header_is_refused_with_what_it_should_be() {
    assert_error("", None, None, "empty");
    assert_error(
        "pose,marker,x,y,z\n",
        Some(1),
        None,
        "no joint angle column",
    );
    assert_error(
        "pose,marker,x,y,q1_deg\n",
        Some(1),
        None,
        "lacks the column(s) z",
    );
    assert_error(
        "pose,marker,x,y,z,q1_deg,q3_deg\n",
        Some(1),
        None,
        "no q2_deg",
    );
    assert_error(
        "pose,marker,x,y,z,q1_deg,joint\n",
        Some(1),
        None,
        "unknown column 'joint'",
    );
    assert_error(
        "pose,marker,x,y,z,q1_deg,q01_deg\n",
        Some(1),
        None,
        "unknown column",
    );
    assert_error(
        "pose,marker,x,y,z,q1_deg,x\n",
        Some(1),
        None,
        "appears twice",
    );
    assert_error(
        "pose,marker,x,y,z,q65_deg\n",
        Some(1),
        None,
        "limit of 64 joints",
    );
    assert_error("pose,marker,x,y,z,q1_deg\n", None, None, "no data rows");
}

#[test]
fn bad_rows_are_refused_at_their_line_and_column() {
    let header = "pose,marker,x,y,z,q1_deg,q2_deg\n";
    let bad = |row: &str| format!("{header}0,A,1,2,3,0,0\n{row}\n");
    assert_error(&bad("0,B,1,2,3,0"), Some(3), None, "fields");
    assert_error(
        &bad("x,B,1,2,3,0,0"),
        Some(3),
        Some("pose"),
        "not a whole number",
    );
    assert_error(&bad("0,,1,2,3,0,0"), Some(3), Some("marker"), "empty");
    assert_error(&bad("0,B,1,2,inf,0,0"), Some(3), Some("z"), "infinite");
    assert_error(&bad("0,B,1,two,3,0,0"), Some(3), Some("y"), "not a number");
    assert_error(
        &bad("0,B,1,2,3,0,"),
        Some(3),
        Some("q2_deg"),
        "not a joint angle",
    );
    assert_error(
        &bad("0,B,1,2,3,0,NaN"),
        Some(3),
        Some("q2_deg"),
        "not a joint angle",
    );
    assert_error(
        &bad("0,B,1,2,3,0,4000"),
        Some(3),
        Some("q2_deg"),
        "not a joint angle",
    );
    assert_error(
        &bad("0,B,1,2,3,0,1"),
        Some(3),
        Some("q2_deg"),
        "q2_deg 1 here but 0 on line 2",
    );
    assert_error(
        &bad("0,A,1,2,3,0,0"),
        Some(3),
        None,
        "appears twice (also on line 2)",
    );
}

#[test]
fn a_repeated_sample_is_refused() {
    let text = "pose,marker,sample,x,y,z,q1_deg\n0,A,0,1,2,3,0\n0,A,0,1,2,3,0\n";
    assert_error(text, Some(3), None, "sample 0 appears twice");
}
