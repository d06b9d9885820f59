//! The pose file: a tracked rigid body's pose (a motion-capture rigid body, a 6-DoF probe, a
//! camera seeing a board) at each robot configuration, one row per body per sample:
//!
//! `pose,body,x,y,z,qw,qx,qy,qz` with every joint's value (`q1_deg`, `q2_deg`, ...; `qN_mm`
//! for a prismatic joint), or `joint,pose,body,...` for sweeps (one joint moved at a time, its
//! commanded value in `angle_deg`, or `travel_mm` for a prismatic joint, where known; joint
//! columns may be given as well). Optional: `sample`, several samples of one body in one pose,
//! averaged.
//!
//! The position is the body frame's origin in the measurement frame, mm. The orientation is
//! the unit quaternion, scalar first (Hamilton), that turns the body frame into the
//! measurement frame: a point `p` fixed in the body is at `R(q) p + (x, y, z)`. `q` and `-q`
//! are the same rotation and both are accepted. Every quaternion must have a norm within
//! [`QUATERNION_NORM_TOLERANCE`] of 1 (a file that rounds its components to 6 digits is well
//! inside; a scaled or garbled one is not) and is normalised. A body not seen in a sample has
//! all seven fields empty (or NaN); a row with only some of them is refused.
//!
//! The file follows the measurement CSV's rules (see [`crate::io::measurements`]): `#`
//! comments, quoted fields, errors naming the file, line and column.

mod motive;
mod write;

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3, Vector4};

use crate::io::InputError;
use crate::io::lines::{MAX_LINE_BYTES, read_lines_file};
use crate::io::measurements::{
    JointKind, Record, Rows, check_field_count, check_table_size, header_names, joint_column,
    parse_coordinate, parse_index, parse_joint_number, parse_joint_value, text_field,
};
use crate::limits::MAX_JOINTS;

pub use motive::{BodyFrame, BodyTrack, read_motive_rigid_bodies};
pub use write::poses_csv;

/// How far from 1 a quaternion's norm may be (then it is normalised): a file that rounds its
/// components to 6 decimals is off by about 1e-6; a quaternion scaled, garbled or read from
/// Euler-angle columns is off by far more than 1e-3. (A limit of the pose file alone, so it
/// lives here rather than in [`crate::limits`].)
pub const QUATERNION_NORM_TOLERANCE: f64 = 1e-3;

/// The pose columns, in the order the documentation lists them.
pub const POSE_COLUMNS: [&str; 7] = ["x", "y", "z", "qw", "qx", "qy", "qz"];

const COLUMN_HINT: &str = "the header must name the columns pose,body,x,y,z,qw,qx,qy,qz and either joint (sweeps, with angle_deg or travel_mm where known) or q1_deg,q2_deg,... (one per joint, numbered from 1 without gaps; qN_mm for a prismatic joint), and may add sample, in any order";

/// The mean pose of one body in one pose of the robot.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyObservation {
    /// The body frame in the measurement frame (mm): the mean of the samples' positions and
    /// the normalised mean of their quaternions (each turned to the first one's side).
    pub pose: Isometry3<f64>,
    pub samples: usize,
    /// RMS distance of the samples' positions from their mean, mm (0 for one sample).
    pub spread_mm: f64,
    /// RMS angle of the samples' orientations from their mean, degrees (0 for one sample).
    pub spread_deg: f64,
}

/// One pose of the robot: its configuration and every body seen in it.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyPose {
    /// The joint moved in a sweep file; `None` in a file of configurations.
    pub joint: Option<u32>,
    pub pose: u32,
    /// A sweep's commanded value of its moving joint (`angle_deg` or `travel_mm`), where given.
    pub commanded: Option<(JointKind, f64)>,
    /// Every joint's value, joint 1 first, in the units of [`PoseFile::kinds`]; empty where
    /// the file has no joint columns.
    pub q: Vec<f64>,
    /// Indexed by body id (see [`PoseFile::body_names`]); `None` where it was not seen.
    pub bodies: Vec<Option<BodyObservation>>,
    /// Samples in which a body was not seen (all seven fields empty), left out.
    pub missing_samples: usize,
    /// The first line of the file that belongs to this pose (0 for data not read from a file).
    pub first_line: u64,
}

/// A whole pose file, poses sorted by (joint, pose).
#[derive(Debug, Clone, PartialEq)]
pub struct PoseFile {
    pub source: PathBuf,
    /// Body names in order of first appearance; a body id indexes this.
    pub body_names: Vec<String>,
    /// Each joint column's kind, joint 1 first (empty for a sweep file without them).
    pub kinds: Vec<JointKind>,
    pub poses: Vec<BodyPose>,
}

/// Reads a pose file from disk.
pub fn read_poses(path: &Path) -> Result<PoseFile, InputError> {
    parse_poses(&read_lines_file(path, "pose file", MAX_LINE_BYTES)?, path)
}

struct Columns {
    joint: Option<usize>,
    pose: usize,
    body: usize,
    sample: Option<usize>,
    angle: Option<usize>,
    travel: Option<usize>,
    /// x, y, z, qw, qx, qy, qz.
    fields: [usize; 7],
    q: Vec<usize>,
    kinds: Vec<JointKind>,
}

fn header_error(path: &Path, line: u64, what: impl Into<String>) -> InputError {
    InputError::new(path, what, COLUMN_HINT).at_line(line)
}

fn parse_header(names: &[String], line: u64, path: &Path) -> Result<Columns, InputError> {
    const NAMED: [&str; 6] = ["joint", "pose", "body", "sample", "angle_deg", "travel_mm"];
    let mut index: HashMap<&str, usize> = HashMap::new();
    let mut joints: Vec<(usize, usize, JointKind)> = Vec::new();
    for (i, name) in names.iter().enumerate() {
        if let Some((joint, kind)) = joint_column(name) {
            if joint > MAX_JOINTS {
                return Err(header_error(
                    path,
                    line,
                    format!("column '{name}' is beyond the limit of {MAX_JOINTS} joints"),
                ));
            }
            if let Some(&(_, other, _)) = joints.iter().find(|(j, _, _)| *j == joint) {
                return Err(header_error(
                    path,
                    line,
                    format!(
                        "the header has both '{}' and '{name}': joint {joint} is either revolute (deg) or prismatic (mm)",
                        names[other]
                    ),
                ));
            }
            joints.push((joint, i, kind));
        } else if !NAMED.contains(&name.as_str()) && !POSE_COLUMNS.contains(&name.as_str()) {
            let what = if name.is_empty() {
                "an empty column name".to_string()
            } else {
                format!("unknown column '{name}'")
            };
            return Err(header_error(path, line, what));
        }
        if index.insert(name, i).is_some() {
            return Err(header_error(
                path,
                line,
                format!("column '{name}' appears twice"),
            ));
        }
    }
    let missing: Vec<&str> = ["pose", "body"]
        .into_iter()
        .chain(POSE_COLUMNS)
        .filter(|c| !index.contains_key(c))
        .collect();
    if !missing.is_empty() {
        return Err(header_error(
            path,
            line,
            format!(
                "the header lacks the column(s) {} (is the first non-comment line a header?)",
                missing.join(",")
            ),
        ));
    }
    let joint = index.get("joint").copied();
    let (angle, travel) = (
        index.get("angle_deg").copied(),
        index.get("travel_mm").copied(),
    );
    if joint.is_none() && (angle.is_some() || travel.is_some()) {
        return Err(header_error(
            path,
            line,
            "angle_deg and travel_mm are a sweep's commanded value and need the joint column",
        ));
    }
    if joint.is_none() && joints.is_empty() {
        return Err(header_error(
            path,
            line,
            "the header has neither a joint column (sweeps) nor joint value columns (q1_deg, q2_deg, ...)",
        ));
    }
    joints.sort_unstable();
    if let Some(gap) = (1..=joints.len()).find(|&j| joints[j - 1].0 != j) {
        let last = joints[joints.len() - 1];
        return Err(header_error(
            path,
            line,
            format!(
                "the header has {} but no q{gap}_deg (or q{gap}_mm)",
                names[last.1]
            ),
        ));
    }
    Ok(Columns {
        joint,
        pose: index["pose"],
        body: index["body"],
        sample: index.get("sample").copied(),
        angle,
        travel,
        fields: POSE_COLUMNS.map(|c| index[c]),
        q: joints.iter().map(|&(_, i, _)| i).collect(),
        kinds: joints.iter().map(|&(_, _, kind)| kind).collect(),
    })
}

/// One sample's pose from its seven fields; `None` where all are empty or NaN (not seen).
fn parse_pose(
    record: &Record,
    columns: &Columns,
    names: &[String],
    path: &Path,
    line: u64,
) -> Result<Option<Isometry3<f64>>, InputError> {
    let mut values = [0.0; 7];
    let mut given = [false; 7];
    for (k, &c) in columns.fields.iter().enumerate() {
        if let Some(v) = parse_coordinate(
            text_field(record, c, names, path, line)?,
            path,
            line,
            POSE_COLUMNS[k],
        )? {
            values[k] = v;
            given[k] = true;
        }
    }
    if given.iter().all(|g| !g) {
        return Ok(None);
    }
    if let Some(k) = given.iter().position(|g| !g) {
        return Err(InputError::new(
            path,
            format!("{} is empty while other pose fields are given", POSE_COLUMNS[k]),
            "give all seven of x,y,z,qw,qx,qy,qz, or leave all seven empty for a body that was not seen",
        )
        .at_line(line)
        .in_column(POSE_COLUMNS[k]));
    }
    let [x, y, z, w, i, j, k] = values;
    let quaternion = Quaternion::new(w, i, j, k);
    let norm = quaternion.norm();
    if (norm - 1.0).abs() > QUATERNION_NORM_TOLERANCE {
        return Err(InputError::new(
            path,
            format!(
                "the quaternion ({w}, {i}, {j}, {k}) has norm {norm}, not 1 within {QUATERNION_NORM_TOLERANCE} (io::poses::QUATERNION_NORM_TOLERANCE)"
            ),
            "qw,qx,qy,qz is the unit quaternion (scalar first) turning the body frame into the measurement frame: check the column order and that the file holds quaternions, not Euler angles",
        )
        .at_line(line)
        .in_column("qw"));
    }
    Ok(Some(Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::new_normalize(quaternion),
    )))
}

/// The samples of one body in one pose.
#[derive(Default)]
struct Accumulator {
    positions: Vec<Vector3<f64>>,
    rotations: Vec<UnitQuaternion<f64>>,
    /// The line of every sample number.
    rows: HashMap<u32, u64>,
}

impl Accumulator {
    fn observation(&self) -> Option<BodyObservation> {
        let first = self.rotations.first()?;
        let n = self.positions.len() as f64;
        let position = self.positions.iter().sum::<Vector3<f64>>() / n;
        // Quaternions on one side of the first, averaged and normalised: the chordal mean,
        // which for the small spread of a still body is the rotation mean.
        let sum: Vector4<f64> = self
            .rotations
            .iter()
            .map(|r| {
                let v = r.as_ref().coords;
                if v.dot(&first.as_ref().coords) < 0.0 {
                    -v
                } else {
                    v
                }
            })
            .sum();
        let rotation = UnitQuaternion::new_normalize(Quaternion::from(sum));
        let rms = |squares: f64| (squares / n).sqrt();
        Some(BodyObservation {
            pose: Isometry3::from_parts(Translation3::from(position), rotation),
            samples: self.positions.len(),
            spread_mm: rms(self
                .positions
                .iter()
                .map(|p| (p - position).norm_squared())
                .sum()),
            spread_deg: rms(self
                .rotations
                .iter()
                .map(|r| r.angle_to(&rotation).powi(2))
                .sum())
            .to_degrees(),
        })
    }
}

struct PoseInfo {
    commanded: Option<(JointKind, f64)>,
    q: Vec<f64>,
    first_line: u64,
    missing: usize,
    bodies: HashMap<usize, Accumulator>,
}

/// The sweep's commanded value of a row: `angle_deg` or `travel_mm`, at most one of them.
fn parse_commanded(
    record: &Record,
    columns: &Columns,
    names: &[String],
    path: &Path,
    line: u64,
) -> Result<Option<(JointKind, f64)>, InputError> {
    let mut found = None;
    for (column, kind) in [
        (columns.angle, JointKind::Revolute),
        (columns.travel, JointKind::Prismatic),
    ] {
        let Some(c) = column else { continue };
        let text = text_field(record, c, names, path, line)?;
        if text.is_empty() {
            continue;
        }
        if found.is_some() {
            return Err(InputError::new(
                path,
                "the row gives both angle_deg and travel_mm",
                "a sweep's joint is revolute (angle_deg) or prismatic (travel_mm): leave the other empty",
            )
            .at_line(line)
            .in_column("travel_mm"));
        }
        found = Some((kind, parse_joint_value(text, kind, path, line, &names[c])?));
    }
    Ok(found)
}

/// Parses a pose file's bytes; `path` is used in error messages.
pub fn parse_poses(bytes: &[u8], path: &Path) -> Result<PoseFile, InputError> {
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

    let mut body_ids: HashMap<String, usize> = HashMap::new();
    let mut body_names: Vec<String> = Vec::new();
    let mut poses: HashMap<(u32, u32), PoseInfo> = HashMap::new();
    while let Some(line) = csv.next(&mut record)? {
        check_field_count(&record, &names, path, line)?;
        let field = |column: usize| text_field(&record, column, &names, path, line);
        let joint = match columns.joint {
            Some(c) => Some(parse_joint_number(
                field(c)?,
                path,
                line,
                "number the joints as the robot's movable joints, 1 for the one at the base",
            )?),
            None => None,
        };
        let pose = parse_index(field(columns.pose)?, path, line, "pose")?;
        let body_name = field(columns.body)?;
        if body_name.is_empty() {
            return Err(InputError::new(
                path,
                "the body name is empty",
                "name every tracked body, e.g. hand",
            )
            .at_line(line)
            .in_column("body"));
        }
        let sample = match columns.sample {
            Some(c) => parse_index(field(c)?, path, line, "sample")?,
            None => 0,
        };
        let commanded = parse_commanded(&record, &columns, &names, path, line)?;
        let q = columns
            .q
            .iter()
            .zip(&columns.kinds)
            .map(|(&c, &kind)| parse_joint_value(field(c)?, kind, path, line, &names[c]))
            .collect::<Result<Vec<f64>, InputError>>()?;
        let measured = parse_pose(&record, &columns, &names, path, line)?;

        let key = (joint.unwrap_or(0), pose);
        let pose_count = poses.len() + usize::from(!poses.contains_key(&key));
        check_table_size(pose_count, body_names.len(), path, line)?;
        let info = poses.entry(key).or_insert_with(|| PoseInfo {
            commanded,
            q: q.clone(),
            first_line: line,
            missing: 0,
            bodies: HashMap::new(),
        });
        let what = |j: Option<u32>| match j {
            Some(j) => format!("joint {j} pose {pose}"),
            None => format!("pose {pose}"),
        };
        if let Some(j) = (0..q.len()).find(|&j| q[j] != info.q[j]) {
            return Err(InputError::new(
                path,
                format!(
                    "{} has {} {} here but {} on line {}",
                    what(joint),
                    names[columns.q[j]],
                    q[j],
                    info.q[j],
                    info.first_line
                ),
                "give every row of one pose the same joint values (a pose measured again is a new pose number)",
            )
            .at_line(line)
            .in_column(names[columns.q[j]].clone()));
        }
        if commanded != info.commanded {
            let show = |c: Option<(JointKind, f64)>| {
                c.map_or("none".to_string(), |(kind, v)| {
                    format!("{v} {}", kind.unit())
                })
            };
            return Err(InputError::new(
                path,
                format!(
                    "{} has commanded value {} here but {} on line {}",
                    what(joint),
                    show(commanded),
                    show(info.commanded),
                    info.first_line
                ),
                "give every row of one pose the same angle_deg or travel_mm",
            )
            .at_line(line));
        }
        let next_id = body_names.len();
        if !body_ids.contains_key(body_name) {
            check_table_size(pose_count, next_id + 1, path, line)?;
        }
        let body = *body_ids.entry(body_name.to_string()).or_insert(next_id);
        if body == next_id {
            body_names.push(body_name.to_string());
        }
        let acc = info.bodies.entry(body).or_default();
        if let Some(&first) = acc.rows.get(&sample) {
            let hint = if columns.sample.is_some() {
                "number the samples of one body in one pose 0, 1, 2, ..."
            } else {
                "add a 'sample' column to give several samples of one body in one pose"
            };
            return Err(InputError::new(
                path,
                format!(
                    "{} body {body_name} sample {sample} appears twice (also on line {first})",
                    what(joint)
                ),
                hint,
            )
            .at_line(line));
        }
        acc.rows.insert(sample, line);
        match measured {
            Some(p) => {
                acc.positions.push(p.translation.vector);
                acc.rotations.push(p.rotation);
            }
            None => info.missing += 1,
        }
    }
    if poses.is_empty() {
        return Err(InputError::new(
            path,
            "the file has a header but no data rows",
            "add one row per body per sample",
        ));
    }
    let mut poses: Vec<((u32, u32), PoseInfo)> = poses.into_iter().collect();
    poses.sort_unstable_by_key(|(key, _)| *key);
    Ok(PoseFile {
        source: path.to_path_buf(),
        kinds: columns.kinds,
        poses: poses
            .into_iter()
            .map(|((joint, pose), info)| BodyPose {
                joint: columns.joint.map(|_| joint),
                pose,
                commanded: info.commanded,
                q: info.q,
                bodies: (0..body_names.len())
                    .map(|b| info.bodies.get(&b).and_then(Accumulator::observation))
                    .collect(),
                missing_samples: info.missing,
                first_line: info.first_line,
            })
            .collect(),
        body_names,
    })
}
