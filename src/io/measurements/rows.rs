//! The row rules every comma-separated file of axiscal shares (the measurement file, the
//! validation file, the pose file): comment and blank lines skipped, one field per header
//! column, indices, coordinates and the table's size checked where they are read.

use std::borrow::Cow;
use std::path::Path;

use nalgebra::Vector3;

use super::REQUIRED_COLUMNS;
use crate::io::InputError;
use crate::io::lines::{Lines, MAX_LINE_BYTES, Separator};
use crate::limits::{MAX_COORDINATE_MM, MAX_JOINTS, MAX_MARKERS, MAX_POSE_MARKERS, MAX_POSES};

/// Every pose holds a slot for every marker (see [`assemble`], and the validation file's
/// poses): a file may name at most
/// [`MAX_POSES`] poses, [`MAX_MARKERS`] markers and [`MAX_POSE_MARKERS`] of both multiplied,
/// checked as each new one is read, before anything is allocated for it.
pub(crate) fn check_table_size(
    poses: usize,
    markers: usize,
    path: &Path,
    line: u64,
) -> Result<(), InputError> {
    let problem = if poses > MAX_POSES {
        format!("more than {MAX_POSES} poses")
    } else if markers > MAX_MARKERS {
        format!("more than {MAX_MARKERS} marker names")
    } else if poses * markers > MAX_POSE_MARKERS {
        format!(
            "{poses} poses times {markers} markers is more than the limit of {MAX_POSE_MARKERS}"
        )
    } else {
        return Ok(());
    };
    Err(InputError::new(
        path,
        format!("the file has {problem}"),
        "a calibration measures a few markers in a few dozen poses per joint: check the joint, pose and marker columns, or split the file",
    )
    .at_line(line))
}

/// The rows of a comma-separated file: its lines as a text editor numbers them, without
/// blank lines and comment lines (whose first non-blank character is `#`), split into fields
/// (a field in double quotes may hold commas).
pub(crate) struct Rows<'a> {
    lines: Lines<'a>,
    path: &'a Path,
}

/// One row's fields, trimmed of spaces.
pub(crate) type Record<'a> = Vec<Cow<'a, [u8]>>;

impl<'a> Rows<'a> {
    pub(crate) fn new(bytes: &'a [u8], path: &'a Path) -> Self {
        Rows {
            lines: Lines::new(bytes, MAX_LINE_BYTES),
            path,
        }
    }

    /// Splits the next row into `record`; returns its line number, or `None` at the end.
    pub(crate) fn next(&mut self, record: &mut Record<'a>) -> Result<Option<u64>, InputError> {
        for line in self.lines.by_ref() {
            let line = line.map_err(|e| e.in_file(self.path))?;
            let text = line.text.trim_ascii_start();
            if text.is_empty() || text.starts_with(b"#") {
                continue;
            }
            line.split_into(Separator::Byte(b','), record)
                .map_err(|e| e.in_file(self.path))?;
            return Ok(Some(line.number));
        }
        Ok(None)
    }
}

/// A row must have one field per header column.
pub(crate) fn check_field_count(
    record: &Record,
    names: &[String],
    path: &Path,
    line: u64,
) -> Result<(), InputError> {
    if record.len() == names.len() {
        return Ok(());
    }
    Err(InputError::new(
        path,
        format!(
            "this row has {} fields but the header has {}",
            record.len(),
            names.len()
        ),
        "every row needs one field per header column (leave a field empty, not out)",
    )
    .at_line(line))
}

/// Field `column` of `record` as trimmed text.
pub(crate) fn text_field<'r>(
    record: &'r Record,
    column: usize,
    names: &[String],
    path: &Path,
    line: u64,
) -> Result<&'r str, InputError> {
    std::str::from_utf8(record[column].trim_ascii()).map_err(|_| {
        InputError::new(
            path,
            "the field is not valid UTF-8 text",
            "save the file as UTF-8",
        )
        .at_line(line)
        .in_column(names[column].clone())
    })
}

/// The header's column names, lower case (a UTF-8 byte order mark is skipped by [`Lines`]).
pub(crate) fn header_names(
    record: &Record,
    line: u64,
    path: &Path,
) -> Result<Vec<String>, InputError> {
    let mut names = Vec::with_capacity(record.len());
    for raw in record {
        let name = std::str::from_utf8(raw.trim_ascii()).map_err(|_| {
            InputError::new(
                path,
                "the header is not valid UTF-8 text",
                "save the file as UTF-8",
            )
            .at_line(line)
        })?;
        names.push(name.to_ascii_lowercase());
    }
    Ok(names)
}

pub(crate) fn parse_index(
    text: &str,
    path: &Path,
    line: u64,
    column: &str,
) -> Result<u32, InputError> {
    text.parse::<u32>().map_err(|_| {
        InputError::new(
            path,
            format!("'{text}' is not a whole number"),
            format!("{column} must be a non-negative integer such as 0, 1, 2"),
        )
        .at_line(line)
        .in_column(column)
    })
}

/// A row's joint number from the `joint` column: 1 (the joint at the base) to `MAX_JOINTS`;
/// `hint` says how the file's joints are numbered.
pub(crate) fn parse_joint_number(
    text: &str,
    path: &Path,
    line: u64,
    hint: &str,
) -> Result<u32, InputError> {
    let joint = parse_index(text, path, line, "joint")?;
    if joint == 0 || joint as usize > MAX_JOINTS {
        return Err(InputError::new(
            path,
            format!("joint {joint}: joints are numbered 1 to {MAX_JOINTS} from the base"),
            hint,
        )
        .at_line(line)
        .in_column("joint"));
    }
    Ok(joint)
}

/// A row's point from its x, y and z columns (`field` gives a column's text), mm; `None`
/// where any coordinate is empty or NaN (an occluded marker). Every coordinate is checked,
/// in order, even after an empty one.
pub(crate) fn parse_point<'a>(
    field: impl Fn(usize) -> Result<&'a str, InputError>,
    xyz: [usize; 3],
    path: &Path,
    line: u64,
) -> Result<Option<Vector3<f64>>, InputError> {
    let mut point = Vector3::zeros();
    let mut present = true;
    for (axis, &c) in xyz.iter().enumerate() {
        match parse_coordinate(field(c)?, path, line, REQUIRED_COLUMNS[3 + axis])? {
            Some(v) => point[axis] = v,
            None => present = false,
        }
    }
    Ok(present.then_some(point))
}

/// A coordinate in mm; `None` for an occluded marker (empty field or NaN).
pub(crate) fn parse_coordinate(
    text: &str,
    path: &Path,
    line: u64,
    column: &str,
) -> Result<Option<f64>, InputError> {
    if text.is_empty() {
        return Ok(None);
    }
    let value = text.parse::<f64>().map_err(|_| {
        InputError::new(
            path,
            format!("'{text}' is not a number"),
            "coordinates are decimal millimetres such as -12.5; leave the field empty (or NaN) for a marker that was not seen",
        )
        .at_line(line)
        .in_column(column)
    })?;
    if value.is_nan() {
        Ok(None)
    } else if value.is_infinite() {
        Err(InputError::new(
            path,
            format!("'{text}' is infinite"),
            "leave the field empty (or NaN) for a marker that was not seen",
        )
        .at_line(line)
        .in_column(column))
    } else if value.abs() > MAX_COORDINATE_MM {
        Err(InputError::new(
            path,
            format!("{text} mm is beyond the coordinate range of +-{MAX_COORDINATE_MM:e} mm"),
            "coordinates are millimetres: check the file's units and scale",
        )
        .at_line(line)
        .in_column(column))
    } else {
        Ok(Some(value))
    }
}
