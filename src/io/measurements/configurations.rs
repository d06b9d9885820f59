//! The validation CSV that `validate` reads: markers measured at general configurations, one
//! row per marker per sample, `pose,marker,x,y,z` with every joint's value (`q1_deg`,
//! `q2_deg`, ... as numbered in the calibration file; `qN_mm` for a prismatic joint, its
//! travel in millimetres) and optionally `sample`. It follows the measurement CSV's rules (see
//! [`super::csv`]): errors name the file, line and column.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use super::rows::{
    Rows, check_field_count, check_table_size, header_names, parse_index, parse_point, text_field,
};
use super::{JointKind, MarkerObservation, SampleMean};
use crate::io::InputError;
use crate::io::lines::{MAX_LINE_BYTES, read_lines_file};
use crate::limits::{MAX_ANGLE_DEG, MAX_COORDINATE_MM, MAX_JOINTS};

const COLUMN_HINT: &str = "the header must name the columns pose,marker,x,y,z and q1_deg,q2_deg,... (one per joint, numbered from 1 without gaps; qN_mm for a prismatic joint) and may add sample, in any order";

/// One validation pose: the commanded configuration and every marker seen in it.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidationPose {
    pub pose: u32,
    /// Commanded value of every joint, joint 1 first: degrees, or millimetres for a prismatic
    /// joint (see [`ValidationData::kinds`]).
    pub q_deg: Vec<f64>,
    /// Indexed by marker id (see [`ValidationData::marker_names`]); `None` where not seen.
    pub markers: Vec<Option<MarkerObservation>>,
    /// The first line of the file that belongs to this pose.
    pub first_line: u64,
}

/// A whole validation file, poses sorted by number.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidationData {
    pub source: PathBuf,
    pub marker_names: Vec<String>,
    /// How many joint columns the file has.
    pub joints: usize,
    /// Each joint column's kind, joint 1 first: `qN_deg` revolute, `qN_mm` prismatic.
    pub kinds: Vec<JointKind>,
    pub poses: Vec<ValidationPose>,
}

/// Reads a validation file from disk.
pub fn read_validation(path: &Path) -> Result<ValidationData, InputError> {
    parse_validation(
        &read_lines_file(path, "validation file", MAX_LINE_BYTES)?,
        path,
    )
}

struct Columns {
    pose: usize,
    marker: usize,
    xyz: [usize; 3],
    sample: Option<usize>,
    /// Column of q1_deg (or q1_mm), q2_deg, ...
    q: Vec<usize>,
    kinds: Vec<JointKind>,
}

/// The joint number and kind of a `qN_deg` or `qN_mm` column name.
pub(crate) fn joint_column(name: &str) -> Option<(usize, JointKind)> {
    let rest = name.strip_prefix('q')?;
    let (digits, kind) = if let Some(digits) = rest.strip_suffix("_deg") {
        (digits, JointKind::Revolute)
    } else {
        (rest.strip_suffix("_mm")?, JointKind::Prismatic)
    };
    if digits.starts_with('0') || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    Some((digits.parse().ok()?, kind))
}

fn parse_header(names: &[String], line: u64, path: &Path) -> Result<Columns, InputError> {
    let mut index: HashMap<&str, usize> = HashMap::new();
    let mut joints: Vec<(usize, usize, JointKind)> = Vec::new();
    for (i, name) in names.iter().enumerate() {
        if let Some((joint, kind)) = joint_column(name) {
            if joint > MAX_JOINTS {
                return Err(InputError::new(
                    path,
                    format!("column '{name}' is beyond the limit of {MAX_JOINTS} joints"),
                    COLUMN_HINT,
                )
                .at_line(line));
            }
            if let Some(&(_, other, _)) = joints.iter().find(|(j, _, _)| *j == joint) {
                return Err(InputError::new(
                    path,
                    format!(
                        "the header has both '{}' and '{name}': joint {joint} is either revolute (deg) or prismatic (mm)",
                        names[other]
                    ),
                    COLUMN_HINT,
                )
                .at_line(line));
            }
            joints.push((joint, i, kind));
        } else if !["pose", "marker", "x", "y", "z", "sample"].contains(&name.as_str()) {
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
    let missing: Vec<&str> = ["pose", "marker", "x", "y", "z"]
        .into_iter()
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
    joints.sort_unstable();
    if joints.is_empty() {
        return Err(InputError::new(
            path,
            "the header has no joint angle column (q1_deg, q2_deg, ..., or qN_mm for a prismatic joint)",
            COLUMN_HINT,
        )
        .at_line(line));
    }
    if let Some(gap) = (1..=joints.len()).find(|&j| joints[j - 1].0 != j) {
        let last = joints[joints.len() - 1];
        return Err(InputError::new(
            path,
            format!(
                "the header has {} but no q{gap}_deg (or q{gap}_mm)",
                names[last.1]
            ),
            COLUMN_HINT,
        )
        .at_line(line));
    }
    Ok(Columns {
        pose: index["pose"],
        marker: index["marker"],
        xyz: [index["x"], index["y"], index["z"]],
        sample: index.get("sample").copied(),
        q: joints.iter().map(|&(_, i, _)| i).collect(),
        kinds: joints.iter().map(|&(_, _, kind)| kind).collect(),
    })
}

/// A joint's commanded value in its column's unit: an angle within [`MAX_ANGLE_DEG`] degrees
/// or a travel within [`MAX_COORDINATE_MM`] millimetres.
pub(crate) fn parse_joint_value(
    text: &str,
    kind: JointKind,
    path: &Path,
    line: u64,
    column: &str,
) -> Result<f64, InputError> {
    let (limit, what, unit) = match kind {
        JointKind::Revolute => (MAX_ANGLE_DEG, "angle", "degrees"),
        JointKind::Prismatic => (MAX_COORDINATE_MM, "travel", "millimetres"),
    };
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v.abs() <= limit => Ok(v),
        _ => Err(InputError::new(
            path,
            format!("'{text}' is not a joint {what}"),
            format!(
                "every {} column holds the commanded joint {what} in {unit} (finite, within +-{limit}), on every row",
                kind.column(0).replace('0', "N")
            ),
        )
        .at_line(line)
        .in_column(column)),
    }
}

/// The samples of one marker in one pose.
struct Accumulator {
    mean: SampleMean,
    /// The line of every sample number.
    rows: HashMap<u32, u64>,
}

struct PoseInfo {
    q_deg: Vec<f64>,
    first_line: u64,
    markers: HashMap<usize, Accumulator>,
}

/// Parses a validation CSV's bytes; `path` is used in error messages.
pub fn parse_validation(bytes: &[u8], path: &Path) -> Result<ValidationData, InputError> {
    let mut csv = Rows::new(bytes, path);
    let mut record = Vec::new();
    let Some(header_line) = csv.next(&mut record)? else {
        return Err(InputError::new(
            path,
            "the file is empty: no header row",
            COLUMN_HINT,
        ));
    };
    let names = header_names(&record, header_line, path)?;
    let columns = parse_header(&names, header_line, path)?;

    let mut marker_ids: HashMap<String, usize> = HashMap::new();
    let mut marker_names: Vec<String> = Vec::new();
    let mut poses: HashMap<u32, PoseInfo> = HashMap::new();
    while let Some(line) = csv.next(&mut record)? {
        check_field_count(&record, &names, path, line)?;
        let field = |column: usize| text_field(&record, column, &names, path, line);
        let pose = parse_index(field(columns.pose)?, path, line, "pose")?;
        let marker_name = field(columns.marker)?;
        if marker_name.is_empty() {
            return Err(InputError::new(
                path,
                "the marker name is empty",
                "name every marker as in the calibration file, e.g. L1",
            )
            .at_line(line)
            .in_column("marker"));
        }
        let sample = match columns.sample {
            Some(c) => parse_index(field(c)?, path, line, "sample")?,
            None => 0,
        };
        let point = parse_point(field, columns.xyz, path, line)?;
        let q_deg = columns
            .q
            .iter()
            .zip(&columns.kinds)
            .map(|(&c, &kind)| parse_joint_value(field(c)?, kind, path, line, &names[c]))
            .collect::<Result<Vec<f64>, InputError>>()?;
        let pose_count = poses.len() + usize::from(!poses.contains_key(&pose));
        check_table_size(pose_count, marker_names.len(), path, line)?;
        let info = poses.entry(pose).or_insert_with(|| PoseInfo {
            q_deg: q_deg.clone(),
            first_line: line,
            markers: HashMap::new(),
        });
        if let Some(j) = (0..q_deg.len()).find(|&j| q_deg[j] != info.q_deg[j]) {
            return Err(InputError::new(
                path,
                format!(
                    "pose {pose} has {} {} here but {} on line {}",
                    names[columns.q[j]],
                    q_deg[j],
                    info.q_deg[j],
                    info.first_line
                ),
                "give every row of one pose the same joint angles (a pose measured again is a new pose number)",
            )
            .at_line(line)
            .in_column(names[columns.q[j]].clone()));
        }
        let next_id = marker_names.len();
        if !marker_ids.contains_key(marker_name) {
            check_table_size(pose_count, next_id + 1, path, line)?;
        }
        let marker = *marker_ids.entry(marker_name.to_string()).or_insert(next_id);
        if marker == next_id {
            marker_names.push(marker_name.to_string());
        }
        let acc = info.markers.entry(marker).or_insert_with(|| Accumulator {
            mean: SampleMean::default(),
            rows: HashMap::new(),
        });
        if let Some(&first) = acc.rows.get(&sample) {
            let (what, hint) = if columns.sample.is_some() {
                (
                    format!(
                        "pose {pose} marker {marker_name} sample {sample} appears twice (also on line {first})"
                    ),
                    "number the samples of one marker in one pose 0, 1, 2, ...",
                )
            } else {
                (
                    format!(
                        "pose {pose} marker {marker_name} appears twice (also on line {first})"
                    ),
                    "add a 'sample' column to give several samples of one marker in one pose",
                )
            };
            return Err(InputError::new(path, what, hint).at_line(line));
        }
        acc.rows.insert(sample, line);
        if let Some(point) = point {
            acc.mean.add(&point);
        }
    }
    if poses.is_empty() {
        return Err(InputError::new(
            path,
            "the file has a header but no data rows",
            "add one row per marker per sample",
        ));
    }
    let mut poses: Vec<(u32, PoseInfo)> = poses.into_iter().collect();
    poses.sort_unstable_by_key(|(pose, _)| *pose);
    Ok(ValidationData {
        source: path.to_path_buf(),
        joints: columns.q.len(),
        kinds: columns.kinds,
        poses: poses
            .into_iter()
            .map(|(pose, info)| ValidationPose {
                pose,
                q_deg: info.q_deg,
                markers: (0..marker_names.len())
                    .map(|m| info.markers.get(&m).and_then(|a| a.mean.observation()))
                    .collect(),
                first_line: info.first_line,
            })
            .collect(),
        marker_names,
    })
}
