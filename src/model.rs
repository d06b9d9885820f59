//! Nominal robot models from URDF files: the serial chain of movable joints and its axes.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::dh::Line;
use crate::error::InputError;

/// URDF lengths are metres; axiscal works in millimetres.
const MM_PER_M: f64 = 1000.0;

/// One movable joint of the chain, numbered from 1 at the base.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainJoint {
    pub number: u32,
    pub name: String,
    /// The joint's fixed transform from its parent link (mm), composed with every fixed joint
    /// between it and the previous movable joint.
    pub origin: Isometry3<f64>,
    /// Unit axis in the joint frame.
    pub axis: Vector3<f64>,
}

/// A robot description read from URDF, reduced to its kinematic chain.
#[derive(Debug, Clone)]
pub struct RobotModel {
    pub source: PathBuf,
    pub urdf: urdf_rs::Robot,
    /// Root link to tip along the longest chain of revolute joints.
    pub chain: Vec<ChainJoint>,
}

/// The bundled Motoman AID 810 (`models/motoman_aid810.urdf`), for commands that default to it.
pub const AID810_URDF: &str = include_str!("../models/motoman_aid810.urdf");

/// Reads a URDF file and finds its serial chain of revolute joints.
pub fn load_urdf(path: &Path) -> Result<RobotModel, InputError> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        InputError::new(
            path,
            format!("cannot read the URDF file: {e}"),
            "check the path; the file must be UTF-8 XML",
        )
    })?;
    parse_urdf(&text, path)
}

/// The URDF at `path`, or the bundled Motoman AID 810 when there is none.
pub fn load_urdf_or_bundled(path: Option<&Path>) -> Result<RobotModel, InputError> {
    match path {
        Some(path) => load_urdf(path),
        None => parse_urdf(AID810_URDF, Path::new("models/motoman_aid810.urdf")),
    }
}

/// Parses URDF text; `path` names it in errors.
pub fn parse_urdf(text: &str, path: &Path) -> Result<RobotModel, InputError> {
    let urdf = urdf_rs::read_from_string(text).map_err(|e| {
        InputError::new(
            path,
            format!("not a valid URDF: {e}"),
            "the file must be a URDF <robot> with <link> and <joint> elements",
        )
    })?;
    let chain = serial_chain(&urdf, path)?;
    Ok(RobotModel {
        source: path.to_path_buf(),
        urdf,
        chain,
    })
}

/// A URDF origin (metres, roll-pitch-yaw) as a transform in millimetres.
pub fn pose_to_isometry(pose: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = *pose.xyz;
    let [roll, pitch, yaw] = *pose.rpy;
    Isometry3::from_parts(
        Translation3::new(x * MM_PER_M, y * MM_PER_M, z * MM_PER_M),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_euler_angles(roll, pitch, yaw)),
    )
}

fn is_revolute(joint: &urdf_rs::Joint) -> bool {
    matches!(
        joint.joint_type,
        urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous
    )
}

fn serial_chain(urdf: &urdf_rs::Robot, path: &Path) -> Result<Vec<ChainJoint>, InputError> {
    let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
    let mut has_parent: HashMap<&str, &str> = HashMap::new();
    for joint in &urdf.joints {
        children
            .entry(joint.parent.link.as_str())
            .or_default()
            .push(joint);
        if let Some(other) = has_parent.insert(joint.child.link.as_str(), joint.name.as_str()) {
            return Err(InputError::new(
                path,
                format!(
                    "link '{}' is the child of both joint '{other}' and joint '{}'",
                    joint.child.link, joint.name
                ),
                "a URDF must be a tree: give every link at most one parent joint",
            ));
        }
    }
    let roots: Vec<&str> = urdf
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|name| !has_parent.contains_key(name))
        .collect();
    let [root] = roots.as_slice() else {
        return Err(InputError::new(
            path,
            format!(
                "the URDF has {} root links ({}); expected one",
                roots.len(),
                roots.join(", ")
            ),
            "connect every link to the base through joints",
        ));
    };
    // Depth-first: the path from the root with the most revolute joints wins.
    fn longest<'a>(
        link: &str,
        children: &HashMap<&str, Vec<&'a urdf_rs::Joint>>,
        depth: usize,
    ) -> Vec<&'a urdf_rs::Joint> {
        if depth > 10_000 {
            return Vec::new();
        }
        let mut best: Vec<&urdf_rs::Joint> = Vec::new();
        let mut best_count = 0;
        for joint in children.get(link).map(Vec::as_slice).unwrap_or_default() {
            let mut path = vec![*joint];
            path.extend(longest(&joint.child.link, children, depth + 1));
            let count = path.iter().filter(|j| is_revolute(j)).count();
            if count > best_count {
                best_count = count;
                best = path;
            }
        }
        best
    }
    let path_joints = longest(root, &children, 0);
    let mut chain = Vec::new();
    let mut pending = Isometry3::identity();
    for joint in path_joints {
        let origin = pending * pose_to_isometry(&joint.origin);
        if is_revolute(joint) {
            let axis = Vector3::from(*joint.axis.xyz);
            let axis = axis.try_normalize(1e-12).ok_or_else(|| {
                InputError::new(
                    path,
                    format!("joint '{}' has a zero axis", joint.name),
                    "give the joint a non-zero <axis xyz=\"...\"/>",
                )
            })?;
            chain.push(ChainJoint {
                number: chain.len() as u32 + 1,
                name: joint.name.clone(),
                origin,
                axis,
            });
            pending = Isometry3::identity();
        } else {
            // Fixed joints (and prismatic ones, held at zero) fold into the next origin.
            pending = origin;
        }
    }
    if chain.is_empty() {
        return Err(InputError::new(
            path,
            "the URDF has no revolute joint",
            "axiscal calibrates revolute joints: the model needs at least one",
        ));
    }
    Ok(chain)
}

impl RobotModel {
    /// The pose of link `name` in the base frame (mm) at joint angles `q_deg` (by chain joint
    /// number; joints off the chain at 0). `None` for an unknown link.
    pub fn link_pose(&self, name: &str, q_deg: &[f64]) -> Option<Isometry3<f64>> {
        if !self.urdf.links.iter().any(|l| l.name == name) {
            return None;
        }
        let mut pose = Isometry3::identity();
        let mut link = name;
        // Walk up to the root; a tree has at most as many joints as links.
        for _ in 0..=self.urdf.joints.len() {
            let Some(joint) = self.urdf.joints.iter().find(|j| j.child.link == link) else {
                return Some(pose);
            };
            let mut local = pose_to_isometry(&joint.origin);
            if is_revolute(joint) {
                let q = self
                    .chain
                    .iter()
                    .find(|c| c.name == joint.name)
                    .and_then(|c| q_deg.get(c.number as usize - 1))
                    .copied()
                    .unwrap_or(0.0);
                let axis = Vector3::from(*joint.axis.xyz);
                if let Some(axis) = nalgebra::Unit::try_new(axis, 1e-12) {
                    local *= UnitQuaternion::from_axis_angle(&axis, q.to_radians());
                }
            }
            pose = local * pose;
            link = &joint.parent.link;
        }
        None
    }

    /// The joint axes (mm) in the robot base frame at joint angles `q_deg` (by joint number,
    /// missing ones 0).
    pub fn axes(&self, q_deg: &[f64]) -> Vec<(u32, Line)> {
        let mut frame = Isometry3::identity();
        self.chain
            .iter()
            .map(|joint| {
                frame *= joint.origin;
                let axis = frame.rotation * joint.axis;
                let line = Line::new(frame.translation.vector, axis);
                let q = q_deg.get(joint.number as usize - 1).copied().unwrap_or(0.0);
                frame *= UnitQuaternion::from_axis_angle(
                    &nalgebra::Unit::new_normalize(joint.axis),
                    q.to_radians(),
                );
                (joint.number, line)
            })
            .collect()
    }
}
