//! Nominal robot models from URDF files (urdf-rs): the description as read, and its
//! kinematics as a [`Chain`].

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::assets::{AID810_PATH, AID810_URDF};
use crate::io::InputError;
use crate::io::xml::check_xml_depth;
use crate::limits::{MAX_ANGLE_DEG, MAX_COORDINATE_MM, MAX_JOINTS};
use crate::robot::chain::{Chain, TreeJoint, TreeLink};
use crate::robot::xacro::{XacroInputs, expand_xacro, is_xacro};

/// URDF lengths are metres; axiscal works in millimetres.
const MM_PER_M: f64 = 1000.0;

/// A robot description read from URDF, with its kinematics.
#[derive(Debug, Clone)]
pub struct RobotModel {
    pub source: PathBuf,
    /// The description's text as read: the calibrated URDF is an edit of it.
    pub text: String,
    pub urdf: urdf_rs::Robot,
    /// Root link to tip along the longest chain of revolute joints.
    pub chain: Chain,
}

impl RobotModel {
    /// Each chain joint's range (lower, upper), degrees, joint 1 first: a continuous joint, or
    /// one without a usable limit, turns a full circle either way.
    pub fn limits_deg(&self) -> Vec<(f64, f64)> {
        self.chain
            .joints()
            .iter()
            .map(|chain_joint| {
                self.urdf
                    .joints
                    .iter()
                    .find(|j| j.name == chain_joint.name)
                    .filter(|j| j.joint_type == urdf_rs::JointType::Revolute)
                    .map(|j| (j.limit.lower.to_degrees(), j.limit.upper.to_degrees()))
                    .filter(|(lower, upper)| {
                        lower.is_finite() && upper.is_finite() && lower < upper
                    })
                    .unwrap_or((-180.0, 180.0))
            })
            .collect()
    }
}

/// Reads a URDF file (or expands a xacro template, with no args) and finds its serial chain of
/// revolute joints.
pub fn load_urdf(path: &Path) -> Result<RobotModel, InputError> {
    load_model(path, &XacroInputs::default())
}

/// Reads a URDF file, or expands the xacro template at `path` (see [`is_xacro`]) with
/// `xacro`'s args and packages, and finds its serial chain of revolute joints.
pub fn load_model(path: &Path, xacro: &XacroInputs) -> Result<RobotModel, InputError> {
    if is_xacro(path) {
        return parse_urdf(&expand_xacro(path, xacro)?, path);
    }
    parse_urdf(&crate::io::lines::read_text(path, "URDF file")?, path)
}

/// The model at `path` (a URDF, or a xacro template expanded with `xacro`), or the bundled
/// Motoman AID 810 when there is none.
pub fn load_model_or_bundled(
    path: Option<&Path>,
    xacro: &XacroInputs,
) -> Result<RobotModel, InputError> {
    match path {
        Some(path) => load_model(path, xacro),
        None => parse_urdf(AID810_URDF, Path::new(AID810_PATH)),
    }
}

/// Parses URDF text; `path` names it in errors.
pub fn parse_urdf(text: &str, path: &Path) -> Result<RobotModel, InputError> {
    check_xml_depth(text, path)?;
    let urdf = urdf_rs::read_from_string(text).map_err(|e| {
        InputError::new(
            path,
            format!("not a valid URDF: {e}"),
            "the file must be a URDF <robot> with <link> and <joint> elements",
        )
    })?;
    check_numbers(&urdf, path)?;
    let chain = kinematics(&urdf, path)?;
    Ok(RobotModel {
        source: path.to_path_buf(),
        text: text.to_string(),
        urdf,
        chain,
    })
}

/// Every joint origin and axis, and every visual and collision origin, finite and in range:
/// positions within [`MAX_COORDINATE_MM`], angles within [`MAX_ANGLE_DEG`], axes finite. A NaN
/// axis would stall the base fit and a NaN origin give a table of nulls.
fn check_numbers(urdf: &urdf_rs::Robot, path: &Path) -> Result<(), InputError> {
    let max_m = MAX_COORDINATE_MM / MM_PER_M;
    let max_rad = MAX_ANGLE_DEG.to_radians();
    let check_pose = |pose: &urdf_rs::Pose, what: &str| {
        let bad_xyz = pose.xyz.iter().find(|v| !v.is_finite() || v.abs() > max_m);
        let bad_rpy = pose
            .rpy
            .iter()
            .find(|v| !v.is_finite() || v.abs() > max_rad);
        match (bad_xyz, bad_rpy) {
            (None, None) => Ok(()),
            (Some(v), _) => Err(InputError::new(
                path,
                format!("{what} has an <origin xyz> of {v} m, not finite or beyond +-{max_m:e} m"),
                "give every origin finite coordinates in metres",
            )),
            (_, Some(v)) => Err(InputError::new(
                path,
                format!(
                    "{what} has an <origin rpy> of {v} rad, not finite or beyond +-{max_rad:.1} rad"
                ),
                "give every origin finite roll, pitch and yaw in radians",
            )),
        }
    };
    for joint in &urdf.joints {
        let what = format!("joint '{}'", joint.name);
        check_pose(&joint.origin, &what)?;
        if let Some(v) = joint.axis.xyz.iter().find(|v| !v.is_finite()) {
            return Err(InputError::new(
                path,
                format!("{what} has an <axis xyz> holding {v}"),
                "give the joint an axis of three finite numbers, such as <axis xyz=\"0 0 1\"/>",
            ));
        }
    }
    for link in &urdf.links {
        for visual in &link.visual {
            check_pose(&visual.origin, &format!("a visual of link '{}'", link.name))?;
        }
        for collision in &link.collision {
            check_pose(
                &collision.origin,
                &format!("a collision of link '{}'", link.name),
            )?;
        }
    }
    Ok(())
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

/// The path from `root` down the tree of `children` with the most revolute joints (the first
/// such child where several tie), ending at its last revolute joint. Depth first with an
/// explicit stack, each link after its children: a chain as long as the file holds (its
/// joint count bounds the stack) needs no call stack, which recursion would overflow.
fn longest<'a>(
    root: &'a str,
    children: &HashMap<&str, Vec<&'a urdf_rs::Joint>>,
) -> Vec<&'a urdf_rs::Joint> {
    fn below<'m, 'a>(
        children: &'m HashMap<&str, Vec<&'a urdf_rs::Joint>>,
        link: &str,
    ) -> &'m [&'a urdf_rs::Joint] {
        children.get(link).map(Vec::as_slice).unwrap_or_default()
    }
    // Per link: the revolute joints on its best path down, and that path's first joint.
    let mut best: HashMap<&'a str, (usize, Option<&'a urdf_rs::Joint>)> = HashMap::new();
    let mut stack = vec![(root, false)];
    while let Some((link, children_done)) = stack.pop() {
        if !children_done {
            stack.push((link, true));
            stack.extend(
                below(children, link)
                    .iter()
                    .map(|j| (j.child.link.as_str(), false)),
            );
            continue;
        }
        let mut choice = (0, None);
        for &joint in below(children, link) {
            let count = usize::from(is_revolute(joint))
                + best.get(joint.child.link.as_str()).map_or(0, |b| b.0);
            if count > choice.0 {
                choice = (count, Some(joint));
            }
        }
        best.insert(link, choice);
    }
    let mut path = Vec::new();
    let mut link = root;
    while let Some(&(_, Some(joint))) = best.get(link) {
        path.push(joint);
        link = joint.child.link.as_str();
    }
    path
}

fn kinematics(urdf: &urdf_rs::Robot, path: &Path) -> Result<Chain, InputError> {
    let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
    let mut has_parent: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
    let declared: std::collections::HashSet<&str> =
        urdf.links.iter().map(|l| l.name.as_str()).collect();
    for joint in &urdf.joints {
        if let Some(link) = [&joint.parent.link, &joint.child.link]
            .into_iter()
            .find(|l| !declared.contains(l.as_str()))
        {
            return Err(InputError::new(
                path,
                format!(
                    "joint '{}' names link '{link}', which the URDF does not declare",
                    joint.name
                ),
                "declare every link a joint connects with a <link name=\"...\"> element",
            ));
        }
        children
            .entry(joint.parent.link.as_str())
            .or_default()
            .push(joint);
        if let Some(other) = has_parent.insert(joint.child.link.as_str(), joint) {
            return Err(InputError::new(
                path,
                format!(
                    "link '{}' is the child of both joint '{}' and joint '{}'",
                    joint.child.link, other.name, joint.name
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
    let path_joints = longest(root, &children);
    let revolute = path_joints.iter().filter(|j| is_revolute(j)).count();
    if revolute > MAX_JOINTS {
        return Err(InputError::new(
            path,
            format!(
                "the URDF's chain has {revolute} revolute joints, more than the limit of {MAX_JOINTS}"
            ),
            "axiscal calibrates arms of up to that many joints: check the model",
        ));
    }
    if revolute == 0 {
        return Err(InputError::new(
            path,
            "the URDF has no revolute joint",
            "axiscal calibrates revolute joints: the model needs at least one",
        ));
    }
    let mut tree = Vec::with_capacity(urdf.links.len());
    for link in &urdf.links {
        let parent = match has_parent.get(link.name.as_str()) {
            None => None,
            Some(&joint) => {
                let axis = match Vector3::from(*joint.axis.xyz).try_normalize(1e-12) {
                    Some(axis) if is_revolute(joint) => Some(Unit::new_normalize(axis)),
                    None if is_revolute(joint)
                        && path_joints.iter().any(|p| std::ptr::eq(*p, joint)) =>
                    {
                        return Err(InputError::new(
                            path,
                            format!("joint '{}' has a zero axis", joint.name),
                            "give the joint a non-zero <axis xyz=\"...\"/>",
                        ));
                    }
                    // Off the chain a revolute joint stays at zero: its axis does not matter.
                    _ => None,
                };
                Some(TreeJoint {
                    parent: joint.parent.link.as_str(),
                    origin: pose_to_isometry(&joint.origin),
                    axis,
                })
            }
        };
        tree.push(TreeLink {
            name: &link.name,
            parent,
        });
    }
    let serial: Vec<(&str, &str)> = path_joints
        .iter()
        .map(|j| (j.child.link.as_str(), j.name.as_str()))
        .collect();
    Ok(Chain::from_tree(&tree, root, &serial))
}
