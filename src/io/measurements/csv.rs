//! The long-format measurement CSV that `solve` reads, parsed in one pass over its lines.
//!
//! One row per marker per sample: `joint,pose,marker,x,y,z` (millimetres), optionally `sample`,
//! `angle_deg` (the commanded angle of the moving joint) and `effective_samples` (a row that is
//! a mean worth that many independent samples, as `import` writes a recording's still pose).
//! The file is read and split into lines by the one text reader ([`crate::io::lines`]: its
//! size and line length bounded, lines numbered as an editor shows them); samples of one
//! marker in one pose are averaged as the rows are read, so memory beyond the file's bytes
//! grows with poses x markers, not with rows.

use std::collections::HashMap;
use std::path::Path;

use super::rows::{
    Record, Rows, check_field_count, check_table_size, header_names, parse_index,
    parse_joint_number, parse_point, text_field,
};
use super::{JointMeasurements, Measurements, Pose, SampleMean};
use crate::io::InputError;
use crate::io::lines::{MAX_LINE_BYTES, read_lines_file};
use crate::limits::{MAX_ANGLE_DEG, MAX_EFFECTIVE_SAMPLES};

/// The columns a measurement file must have, in the order the documentation lists them.
pub const REQUIRED_COLUMNS: [&str; 6] = ["joint", "pose", "marker", "x", "y", "z"];
/// The columns a measurement file may have.
pub const OPTIONAL_COLUMNS: [&str; 3] = ["sample", "angle_deg", "effective_samples"];

const COLUMN_HINT: &str = "the header must name the columns joint,pose,marker,x,y,z and may add sample,angle_deg,effective_samples, in any order";

/// Reads a measurement file from disk.
pub fn read_measurements(path: &Path) -> Result<Measurements, InputError> {
    parse_measurements(
        &read_lines_file(path, "measurement file", MAX_LINE_BYTES)?,
        path,
    )
}

#[derive(Clone, Copy)]
struct Columns {
    joint: usize,
    pose: usize,
    marker: usize,
    xyz: [usize; 3],
    sample: Option<usize>,
    angle: Option<usize>,
    weight: Option<usize>,
}

/// The samples of one marker in one pose, with the rows seen for duplicate checks.
struct Accumulator {
    joint: u32,
    pose: u32,
    marker: u32,
    mean: SampleMean,
    missing: usize,
    /// (sample number, line) of every row, present or missing.
    rows: Vec<(u32, u64)>,
}

/// What the previous row resolved to.
#[derive(Clone, Copy)]
struct LastRow {
    joint: u32,
    pose: u32,
    commanded_deg: Option<f64>,
    slot: usize,
}

struct PoseInfo {
    commanded_deg: Option<f64>,
    angle_line: u64,
    first_line: u64,
}

/// Parses a measurement CSV's bytes; `path` is used in error messages.
pub fn parse_measurements(bytes: &[u8], path: &Path) -> Result<Measurements, InputError> {
    let mut csv = Rows::new(bytes, path);
    let mut record = Vec::new();
    let header_line = match csv.next(&mut record)? {
        Some(line) => line,
        None => {
            return Err(InputError::new(
                path,
                "the file is empty: no header row",
                COLUMN_HINT,
            ));
        }
    };
    let (columns, names) = parse_header(&record, header_line, path)?;

    let mut marker_ids: HashMap<String, u32> = HashMap::new();
    let mut marker_names: Vec<String> = Vec::new();
    let mut slots: HashMap<(u32, u32, u32), usize> = HashMap::new();
    let mut accumulators: Vec<Accumulator> = Vec::new();
    let mut poses: HashMap<(u32, u32), PoseInfo> = HashMap::new();
    let mut rows = 0u64;
    let mut last: Option<LastRow> = None;
    let mut last_marker = 0u32;

    while let Some(line) = csv.next(&mut record)? {
        check_field_count(&record, &names, path, line)?;
        rows += 1;
        let field = |column: usize| text_field(&record, column, &names, path, line);
        let joint = parse_joint_number(
            field(columns.joint)?,
            path,
            line,
            "number the joints as the robot's revolute joints, 1 for the one at the base",
        )?;
        let pose = parse_index(field(columns.pose)?, path, line, "pose")?;
        let marker_name = field(columns.marker)?;
        if marker_name.is_empty() {
            return Err(InputError::new(
                path,
                "the marker name is empty",
                "name every marker, e.g. L1",
            )
            .at_line(line)
            .in_column("marker"));
        }
        let sample = match columns.sample {
            Some(c) => parse_index(field(c)?, path, line, "sample")?,
            None => 0,
        };
        let point = parse_point(field, columns.xyz, path, line)?;
        let weight = match columns.weight {
            Some(c) => parse_weight(field(c)?, path, line)?,
            None => 1.0,
        };
        let commanded = match columns.angle {
            Some(c) => parse_angle(field(c)?, path, line)?,
            None => None,
        };

        // Rows usually come grouped by pose and marker: skip the hash lookups while they do.
        let same_pose = last.is_some_and(|l| l.joint == joint && l.pose == pose);
        let pose_command = match last {
            Some(l) if same_pose => l.commanded_deg,
            _ => {
                if !poses.contains_key(&(joint, pose)) {
                    check_table_size(poses.len() + 1, marker_names.len(), path, line)?;
                }
                poses
                    .entry((joint, pose))
                    .or_insert(PoseInfo {
                        commanded_deg: commanded,
                        angle_line: line,
                        first_line: line,
                    })
                    .commanded_deg
            }
        };
        if pose_command != commanded {
            let info = &poses[&(joint, pose)];
            return Err(InputError::new(
                path,
                format!(
                    "joint {joint} pose {pose} has angle_deg {} here but {} on line {}",
                    show_angle(commanded),
                    show_angle(info.commanded_deg),
                    info.angle_line
                ),
                "give every row of one pose the same commanded angle",
            )
            .at_line(line)
            .in_column("angle_deg"));
        }

        let same_marker = last.is_some() && marker_names[last_marker as usize] == marker_name;
        let marker = if same_marker {
            last_marker
        } else {
            match marker_ids.get(marker_name) {
                Some(&id) => id,
                None => {
                    check_table_size(poses.len(), marker_names.len() + 1, path, line)?;
                    let id = marker_names.len() as u32;
                    marker_ids.insert(marker_name.to_string(), id);
                    marker_names.push(marker_name.to_string());
                    id
                }
            }
        };
        let slot = match last {
            Some(l) if same_pose && same_marker => l.slot,
            _ => *slots.entry((joint, pose, marker)).or_insert_with(|| {
                accumulators.push(Accumulator {
                    joint,
                    pose,
                    marker,
                    mean: SampleMean::default(),
                    missing: 0,
                    rows: Vec::new(),
                });
                accumulators.len() - 1
            }),
        };
        last = Some(LastRow {
            joint,
            pose,
            commanded_deg: pose_command,
            slot,
        });
        last_marker = marker;
        let acc = &mut accumulators[slot];
        acc.rows.push((sample, line));
        if let Some(point) = point {
            acc.mean.add_weighted(&point, weight);
        } else {
            acc.missing += 1;
        }
    }

    if rows == 0 {
        return Err(InputError::new(
            path,
            "the file has a header but no data rows",
            "add one row per marker per sample",
        ));
    }
    check_duplicates(
        &mut accumulators,
        &marker_names,
        columns.sample.is_some(),
        path,
    )?;
    assemble(accumulators, poses, marker_names, rows, path)
}

fn parse_header(
    record: &Record,
    line: u64,
    path: &Path,
) -> Result<(Columns, Vec<String>), InputError> {
    let names = header_names(record, line, path)?;
    let mut index: HashMap<&str, usize> = HashMap::new();
    for (i, name) in names.iter().enumerate() {
        if name == "travel_mm" || super::joint_column(name).is_some() {
            return Err(InputError::new(
                path,
                format!("column '{name}': this file is one joint turned at a time, by angle_deg"),
                "give whole configurations (and a prismatic joint's travel, qN_mm) in the configuration layout: pose,marker,x,y,z,q1_deg,q2_mm,... (see the validation file)",
            )
            .at_line(line));
        }
        if !REQUIRED_COLUMNS.contains(&name.as_str()) && !OPTIONAL_COLUMNS.contains(&name.as_str())
        {
            let what = if name.is_empty() {
                "an empty column name".to_string()
            } else {
                format!("unknown column '{name}'")
            };
            return Err(InputError::new(path, what, COLUMN_HINT).at_line(line));
        }
        if index.insert(name, i).is_some() {
            return Err(InputError::new(
                path,
                format!("column '{name}' appears twice"),
                COLUMN_HINT,
            )
            .at_line(line));
        }
    }
    let missing: Vec<&str> = REQUIRED_COLUMNS
        .iter()
        .copied()
        .filter(|c| !index.contains_key(c))
        .collect();
    if !missing.is_empty() {
        return Err(InputError::new(
            path,
            format!(
                "the header lacks the column(s) {} (is the first non-comment line a header?)",
                missing.join(",")
            ),
            COLUMN_HINT,
        )
        .at_line(line));
    }
    let columns = Columns {
        joint: index["joint"],
        pose: index["pose"],
        marker: index["marker"],
        xyz: [index["x"], index["y"], index["z"]],
        sample: index.get("sample").copied(),
        angle: index.get("angle_deg").copied(),
        weight: index.get("effective_samples").copied(),
    };
    Ok((columns, names))
}

fn parse_angle(text: &str, path: &Path, line: u64) -> Result<Option<f64>, InputError> {
    if text.is_empty() {
        return Ok(None);
    }
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v.abs() <= MAX_ANGLE_DEG => Ok(Some(v)),
        _ => Err(InputError::new(
            path,
            format!("'{text}' is not a finite angle within +-{MAX_ANGLE_DEG} deg"),
            "angle_deg is the commanded joint angle in degrees, or empty when unknown",
        )
        .at_line(line)
        .in_column("angle_deg")),
    }
}

/// A row's effective sample count: a number above 0, at most [`MAX_EFFECTIVE_SAMPLES`].
fn parse_weight(text: &str, path: &Path, line: u64) -> Result<f64, InputError> {
    match text.parse::<f64>() {
        Ok(v) if v > 0.0 && v <= MAX_EFFECTIVE_SAMPLES => Ok(v),
        _ => Err(InputError::new(
            path,
            format!(
                "'{text}' is not a positive number up to {MAX_EFFECTIVE_SAMPLES:e} (limits::MAX_EFFECTIVE_SAMPLES)"
            ),
            "effective_samples is how many independent samples the row's mean is worth, such as 1 or 37.5",
        )
        .at_line(line)
        .in_column("effective_samples")),
    }
}

fn show_angle(angle: Option<f64>) -> String {
    angle.map_or_else(|| "empty".to_string(), |a| a.to_string())
}

fn check_duplicates(
    accumulators: &mut [Accumulator],
    marker_names: &[String],
    has_sample_column: bool,
    path: &Path,
) -> Result<(), InputError> {
    for acc in accumulators.iter_mut() {
        if acc.rows.len() < 2 {
            continue;
        }
        acc.rows.sort_unstable();
        if let Some(pair) = acc.rows.windows(2).find(|w| w[0].0 == w[1].0) {
            let (first, second) = (pair[0].1.min(pair[1].1), pair[0].1.max(pair[1].1));
            let marker = &marker_names[acc.marker as usize];
            let (what, hint) = if has_sample_column {
                (
                    format!(
                        "joint {} pose {} marker {marker} sample {} appears twice (also on line {first})",
                        acc.joint, acc.pose, pair[0].0
                    ),
                    "number the samples of one marker in one pose 0, 1, 2, ...",
                )
            } else {
                (
                    format!(
                        "joint {} pose {} marker {marker} appears twice (also on line {first})",
                        acc.joint, acc.pose
                    ),
                    "add a 'sample' column to give several samples of one marker in one pose",
                )
            };
            return Err(InputError::new(path, what, hint).at_line(second));
        }
    }
    Ok(())
}

fn assemble(
    accumulators: Vec<Accumulator>,
    poses: HashMap<(u32, u32), PoseInfo>,
    marker_names: Vec<String>,
    rows: u64,
    path: &Path,
) -> Result<Measurements, InputError> {
    let mut by_pose: HashMap<(u32, u32), Pose> = poses
        .into_iter()
        .map(|((joint, pose), info)| {
            (
                (joint, pose),
                Pose {
                    pose,
                    commanded_deg: info.commanded_deg,
                    markers: vec![None; marker_names.len()],
                    missing_samples: 0,
                    first_line: info.first_line,
                },
            )
        })
        .collect();
    for acc in accumulators {
        let pose = by_pose
            .get_mut(&(acc.joint, acc.pose))
            .expect("every accumulator's pose was registered when its row was read");
        pose.missing_samples += acc.missing;
        pose.markers[acc.marker as usize] = acc.mean.observation();
    }

    let mut joints: Vec<JointMeasurements> = Vec::new();
    let mut keys: Vec<(u32, u32)> = by_pose.keys().copied().collect();
    keys.sort_unstable();
    for (joint, pose_number) in keys {
        let pose = by_pose
            .remove(&(joint, pose_number))
            .expect("keys were taken from the map");
        match joints.last_mut() {
            Some(j) if j.joint == joint => j.poses.push(pose),
            _ => joints.push(JointMeasurements {
                joint,
                poses: vec![pose],
            }),
        }
    }
    for j in &joints {
        let first = &j.poses[0];
        if first.pose != 0 {
            return Err(InputError::new(
                path,
                format!(
                    "joint {} has no pose 0; pose 0 is the reference pose of each joint",
                    j.joint
                ),
                "number the poses of each joint from 0 (the reference) upwards",
            )
            .at_line(first.first_line));
        }
        if j.poses.len() < 2 {
            return Err(InputError::new(
                path,
                format!(
                    "joint {} has only one pose; an axis needs the reference pose and at least one rotated pose",
                    j.joint
                ),
                "measure the joint at two or more angles, or leave it out of the file",
            )
            .at_line(first.first_line));
        }
    }
    Ok(Measurements {
        source: path.to_path_buf(),
        marker_names,
        joints,
        rows,
    })
}
