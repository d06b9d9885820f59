//! The rigid bodies of an OptiTrack Motive CSV export: each body's pose in every frame, the
//! input of a pose file once each still period is paired with the robot's configuration.
//!
//! Motive writes a rigid body as eight columns of Type `Rigid Body`: Rotation X, Y, Z, W (a
//! unit quaternion, scalar last, turning the body frame into the capture frame: the same
//! rotation as the pose file's qw,qx,qy,qz), Position X, Y, Z (the body's pivot) and an error
//! column, under the header rows the marker reader (`io::recordings`) reads: Type, Name and
//! ID (unlabelled in format 1.21), the Rotation/Position row and the `Frame,Time` row.
//! Only `Rotation Type,Quaternion` exports are read (Euler-angle exports are refused with the
//! setting that writes quaternions); lengths are scaled by `Length Units` (metres where the
//! file does not say, Motive's default). A body not tracked in a frame has empty fields.

use std::borrow::Cow;
use std::path::Path;

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};

use super::QUATERNION_NORM_TOLERANCE;
use crate::io::InputError;
use crate::io::lines::{Lines, MAX_LINE_BYTES, Separator, read_lines_file};

const HINT: &str = "export the take from Motive as CSV with rigid bodies and Rotation Type Quaternion: a line of Format Version and other settings, the Type, Name and ID rows, the Rotation/Position row and Frame,Time,...";
/// Header rows a Motive export has at most; more means this is no export.
const MAX_HEADER_ROWS: usize = 12;

/// The rigid bodies of a take: their poses frame by frame (mm).
#[derive(Debug, Clone, PartialEq)]
pub struct BodyTrack {
    pub body_names: Vec<String>,
    pub frames: Vec<BodyFrame>,
}

/// One frame of a take.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyFrame {
    pub frame: u64,
    pub time_s: f64,
    /// Indexed by body; `None` where it was not tracked.
    pub bodies: Vec<Option<Isometry3<f64>>>,
}

/// One rigid body's columns: rotation x, y, z, w, then position x, y, z.
struct BodyColumns {
    name: String,
    columns: [usize; 7],
}

type Fields<'a> = Vec<Cow<'a, [u8]>>;

/// Splits the next non-blank line into `fields`; its line number, or `None` at the end.
fn next_row<'a>(
    lines: &mut Lines<'a>,
    fields: &mut Fields<'a>,
    path: &Path,
) -> Result<Option<u64>, InputError> {
    for line in lines.by_ref() {
        let line = line.map_err(|e| e.in_file(path))?;
        if line.text.trim_ascii().is_empty() {
            continue;
        }
        line.split_into(Separator::Byte(b','), fields)
            .map_err(|e| e.in_file(path))?;
        return Ok(Some(line.number));
    }
    Ok(None)
}

/// Field `c` of a header row, or empty.
fn cell(row: &[String], c: usize) -> &str {
    row.get(c).map(String::as_str).unwrap_or_default()
}

fn text(field: &[u8]) -> String {
    String::from_utf8_lossy(field.trim_ascii()).into_owned()
}

/// Reads the rigid bodies of the Motive CSV export at `path`.
pub fn read_motive_rigid_bodies(path: &Path) -> Result<BodyTrack, InputError> {
    let bytes = read_lines_file(path, "Motive export", MAX_LINE_BYTES)?;
    let error = |line: u64, what: String| InputError::new(path, what, HINT).at_line(line);
    let mut lines = Lines::new(&bytes, MAX_LINE_BYTES);
    let mut fields: Fields = Vec::new();
    let Some(first) = next_row(&mut lines, &mut fields, path)? else {
        return Err(error(1, "the file is empty".to_string()));
    };
    let setting = |key: &str, fields: &Fields| {
        fields
            .chunks(2)
            .find(|pair| text(&pair[0]).eq_ignore_ascii_case(key))
            .and_then(|pair| pair.get(1).map(|v| text(v)))
    };
    if !fields
        .first()
        .is_some_and(|f| text(f).eq_ignore_ascii_case("Format Version"))
    {
        return Err(error(
            first,
            "this is not a Motive export: its first line does not start with Format Version"
                .to_string(),
        ));
    }
    if let Some(rotation) = setting("Rotation Type", &fields)
        && !rotation.eq_ignore_ascii_case("Quaternion")
    {
        return Err(InputError::new(
            path,
            format!("the rigid bodies' rotations are {rotation}, not quaternions"),
            "export again with Rotation Type Quaternion (Motive's export dialog): an Euler-angle order is easily misread",
        )
        .at_line(first));
    }
    let scale = match setting("Length Units", &fields).as_deref() {
        None => 1000.0,
        Some(unit) => match unit.to_ascii_lowercase().as_str() {
            "meters" => 1000.0,
            "centimeters" => 10.0,
            "millimeters" => 1.0,
            "inches" => 25.4,
            other => {
                return Err(error(first, format!("unknown Length Units '{other}'")));
            }
        },
    };

    // The header rows up to the one that starts with Frame.
    let mut header: Vec<(u64, Vec<String>)> = Vec::new();
    let frame_row = loop {
        let Some(line) = next_row(&mut lines, &mut fields, path)? else {
            return Err(error(
                first,
                "the file ends before its Frame,Time row".to_string(),
            ));
        };
        let row: Vec<String> = fields.iter().map(|f| text(f)).collect();
        if row.first().is_some_and(|f| f.eq_ignore_ascii_case("Frame")) {
            break row;
        }
        if header.len() == MAX_HEADER_ROWS {
            return Err(error(
                line,
                format!("more than {MAX_HEADER_ROWS} header rows before Frame,Time"),
            ));
        }
        header.push((line, row));
    };
    let Some((kind_line, kind_row)) = header.pop() else {
        return Err(error(
            first,
            "the header has no Rotation/Position row".to_string(),
        ));
    };
    // Labelled rows (Motive 2 and later) by their label; unlabelled ones (format 1.21) are
    // Type, Name and ID in that order.
    let labelled = |label: &str| {
        header
            .iter()
            .find(|(_, r)| r.get(1).is_some_and(|f| f.eq_ignore_ascii_case(label)))
    };
    let unlabelled: Vec<&(u64, Vec<String>)> = header
        .iter()
        .filter(|(_, r)| r.get(1).is_none_or(|f| f.is_empty()))
        .collect();
    let row_of = |label: &str, order: usize| labelled(label).or(unlabelled.get(order).copied());
    let (Some((_, types)), Some((_, names))) = (row_of("Type", 0), row_of("Name", 1)) else {
        return Err(error(
            kind_line,
            "the header lacks its Type and Name rows".to_string(),
        ));
    };
    let ids = row_of("ID", 2)
        .map(|(_, r)| r.as_slice())
        .unwrap_or_default();

    let mut bodies: Vec<BodyColumns> = Vec::new();
    let mut c = 2;
    while c < frame_row.len() {
        if !cell(types, c).eq_ignore_ascii_case("Rigid Body") {
            c += 1;
            continue;
        }
        let (name, id) = (cell(names, c), cell(ids, c));
        let mut columns = [usize::MAX; 7];
        let mut end = c;
        while end < frame_row.len()
            && cell(types, end).eq_ignore_ascii_case("Rigid Body")
            && cell(names, end) == name
            && cell(ids, end) == id
        {
            let slot = match (
                cell(&kind_row, end).to_ascii_lowercase().as_str(),
                frame_row[end].to_ascii_uppercase().as_str(),
            ) {
                ("rotation", "X") => Some(0),
                ("rotation", "Y") => Some(1),
                ("rotation", "Z") => Some(2),
                ("rotation", "W") => Some(3),
                ("position", "X") => Some(4),
                ("position", "Y") => Some(5),
                ("position", "Z") => Some(6),
                _ => None,
            };
            if let Some(slot) = slot {
                columns[slot] = end;
            }
            end += 1;
        }
        if columns.contains(&usize::MAX) {
            return Err(error(
                kind_line,
                format!(
                    "rigid body '{name}' lacks some of its Rotation X,Y,Z,W and Position X,Y,Z columns"
                ),
            ));
        }
        bodies.push(BodyColumns {
            name: name.to_string(),
            columns,
        });
        c = end;
    }

    let mut frames = Vec::new();
    while let Some(line) = next_row(&mut lines, &mut fields, path)? {
        let number = |c: usize, what: &str| -> Result<Option<f64>, InputError> {
            let t = fields.get(c).map(|f| text(f)).unwrap_or_default();
            if t.is_empty() {
                return Ok(None);
            }
            match t.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(Some(v)),
                _ => Err(error(
                    line,
                    format!("'{t}' in column {} ({what}) is not a finite number", c + 1),
                )),
            }
        };
        let frame = fields
            .first()
            .map(|f| text(f))
            .and_then(|t| t.parse::<u64>().ok())
            .ok_or_else(|| error(line, "the frame number is not a whole number".to_string()))?;
        let time_s = number(1, "the time")?.unwrap_or(f64::NAN);
        let mut poses = Vec::with_capacity(bodies.len());
        for body in &bodies {
            let mut values = [0.0; 7];
            let mut given = 0;
            for (value, &column) in values.iter_mut().zip(&body.columns) {
                if let Some(v) = number(column, &body.name)? {
                    *value = v;
                    given += 1;
                }
            }
            if given == 0 {
                poses.push(None);
                continue;
            }
            if given < 7 {
                return Err(error(
                    line,
                    format!(
                        "rigid body '{}' has only {given} of its 7 pose fields",
                        body.name
                    ),
                ));
            }
            let [x, y, z, w, px, py, pz] = values;
            let q = Quaternion::new(w, x, y, z);
            if (q.norm() - 1.0).abs() > QUATERNION_NORM_TOLERANCE {
                return Err(error(
                    line,
                    format!(
                        "rigid body '{}' has a rotation of norm {}, not a unit quaternion (io::poses::QUATERNION_NORM_TOLERANCE)",
                        body.name,
                        q.norm()
                    ),
                ));
            }
            poses.push(Some(Isometry3::from_parts(
                Translation3::new(px * scale, py * scale, pz * scale),
                UnitQuaternion::new_normalize(q),
            )));
        }
        frames.push(BodyFrame {
            frame,
            time_s,
            bodies: poses,
        });
    }
    Ok(BodyTrack {
        body_names: bodies.into_iter().map(|b| b.name).collect(),
        frames,
    })
}
