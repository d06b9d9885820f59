//! Nominal robot models from URDF files (urdf-rs): the description as read, and its
//! kinematics as a [`Chain`].

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::assets::{AID810_PATH, AID810_URDF};
use crate::geometry::MM_PER_M;
use crate::io::InputError;
use crate::io::measurements::JointKind;
use crate::io::xml::check_xml_depth;
use crate::limits::{MAX_ANGLE_DEG, MAX_COORDINATE_MM, MAX_JOINTS};
use crate::robot::chain::{Chain, TreeJoint, TreeLink};
use crate::robot::xacro::{XacroInputs, expand_xacro, is_xacro};

/// A robot description read from URDF, with its kinematics.
#[derive(Debug, Clone)]
pub struct RobotModel {
    pub source: PathBuf,
    /// The description's text as read: the calibrated URDF is an edit of it.
    pub text: String,
    pub urdf: urdf_rs::Robot,
    /// Root link to tip: the chain [`RobotModel::with_tip`] chose, or by default the path
    /// with the most revolute joints, ending at its last one (so a gripper's sliding fingers
    /// are not part of it), with every prismatic joint on the way (a lifting torso).
    pub chain: Chain,
}

/// The travel assumed for a prismatic joint whose URDF limit is unusable, mm either way.
const DEFAULT_TRAVEL_MM: f64 = 1000.0;

impl RobotModel {
    /// Each chain joint's range (lower, upper), joint 1 first: degrees for a revolute joint (a
    /// continuous one, or one without a usable limit, turns a full circle either way), mm for a
    /// prismatic one (+-1 m where its limit is unusable).
    pub fn limits_deg(&self) -> Vec<(f64, f64)> {
        self.chain
            .joints()
            .iter()
            .map(|chain_joint| {
                let joint = self.urdf.joints.iter().find(|j| j.name == chain_joint.name);
                let (range, scale) = match chain_joint.kind {
                    JointKind::Revolute => ((-180.0, 180.0), 1f64.to_degrees()),
                    JointKind::Prismatic => ((-DEFAULT_TRAVEL_MM, DEFAULT_TRAVEL_MM), MM_PER_M),
                };
                joint
                    .filter(|j| j.joint_type != urdf_rs::JointType::Continuous)
                    .map(|j| (j.limit.lower * scale, j.limit.upper * scale))
                    .filter(|(lower, upper)| {
                        lower.is_finite() && upper.is_finite() && lower < upper
                    })
                    .unwrap_or(range)
            })
            .collect()
    }

    /// The model with its chain ending at link `tip`: every revolute and prismatic joint from
    /// the root down to it, numbered from 1 at the root (TIAGo's torso and arm to
    /// `arm_7_link`, not its head). Errors name the links there are to choose from.
    pub fn with_tip(mut self, tip: &str) -> Result<RobotModel, InputError> {
        self.chain = kinematics(&self.urdf, &self.source, Some(tip))?;
        Ok(self)
    }

    /// The model with the chain `inputs.tip` asks for, or as it is.
    fn with_tip_given(self, inputs: &XacroInputs) -> Result<RobotModel, InputError> {
        match &inputs.tip {
            Some(tip) => self.with_tip(tip),
            None => Ok(self),
        }
    }

    /// How many chain joints move link `mount` (see [`Chain::joints_moving`]), checking that
    /// the model has it: the markers' link (`--mount`), any link of the robot.
    pub fn mount_joints(&self, mount: &str) -> Result<usize, InputError> {
        self.chain.joints_moving(mount).ok_or_else(|| {
            InputError::new(
                &self.source,
                format!("the model has no link '{mount}' to mount the markers on"),
                format!(
                    "give --mount one of the model's links: {}",
                    link_list(&self.urdf)
                ),
            )
        })
    }
}

/// The model's link names, for an error that asks for one.
fn link_list(urdf: &urdf_rs::Robot) -> String {
    let names: Vec<&str> = urdf.links.iter().map(|l| l.name.as_str()).collect();
    names.join(", ")
}

/// Reads a URDF file (or expands a xacro template, with no args) and finds its serial chain of
/// revolute joints.
pub fn load_urdf(path: &Path) -> Result<RobotModel, InputError> {
    load_model(path, &XacroInputs::default())
}

/// Reads a URDF file, or expands the xacro template at `path` (see [`is_xacro`]) with
/// `xacro`'s args and packages, and finds its serial chain of revolute joints.
pub fn load_model(path: &Path, xacro: &XacroInputs) -> Result<RobotModel, InputError> {
    let model = if is_xacro(path) {
        parse_urdf(&expand_xacro(path, xacro)?, path)?
    } else {
        parse_urdf(&crate::io::lines::read_text(path, "URDF file")?, path)?
    };
    model.with_tip_given(xacro)
}

/// The model at `path` (a URDF, or a xacro template expanded with `xacro`), or the bundled
/// Motoman AID 810 when there is none.
pub fn load_model_or_bundled(
    path: Option<&Path>,
    xacro: &XacroInputs,
) -> Result<RobotModel, InputError> {
    match path {
        Some(path) => load_model(path, xacro),
        None => parse_urdf(AID810_URDF, Path::new(AID810_PATH))?.with_tip_given(xacro),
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
    let chain = kinematics(&urdf, path, None)?;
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

fn is_prismatic(joint: &urdf_rs::Joint) -> bool {
    joint.joint_type == urdf_rs::JointType::Prismatic
}

/// How a joint moves; `None` for a fixed one (and a floating or planar one, which a serial
/// chain does not have and which stays at zero).
fn joint_kind(joint: &urdf_rs::Joint) -> Option<JointKind> {
    if is_revolute(joint) {
        Some(JointKind::Revolute)
    } else if is_prismatic(joint) {
        Some(JointKind::Prismatic)
    } else {
        None
    }
}

/// The path from `root` down the tree of `children` with the most joints that `counts` (the
/// first such child where several tie), ending at its last such joint. Depth first with an
/// explicit stack, each link after its children: a chain as long as the file holds (its
/// joint count bounds the stack) needs no call stack, which recursion would overflow.
fn longest<'a>(
    root: &'a str,
    children: &HashMap<&str, Vec<&'a urdf_rs::Joint>>,
    counts: fn(&urdf_rs::Joint) -> bool,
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
            let count =
                usize::from(counts(joint)) + best.get(joint.child.link.as_str()).map_or(0, |b| b.0);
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

/// The path from `root` down to `tip`, through each link's one parent joint.
fn path_to<'a>(
    root: &str,
    tip: &str,
    has_parent: &HashMap<&str, &'a urdf_rs::Joint>,
    urdf: &urdf_rs::Robot,
    path: &Path,
) -> Result<Vec<&'a urdf_rs::Joint>, InputError> {
    if !urdf.links.iter().any(|l| l.name == tip) {
        return Err(InputError::new(
            path,
            format!("the model has no link '{tip}' to end the chain at"),
            format!("give --tip one of the model's links: {}", link_list(urdf)),
        ));
    }
    let mut joints = Vec::new();
    let mut link = tip;
    // The tree was checked to have one root and one parent per link, so this ends there.
    while link != root {
        let joint = has_parent[link];
        joints.push(joint);
        link = joint.parent.link.as_str();
    }
    joints.reverse();
    Ok(joints)
}

fn kinematics(urdf: &urdf_rs::Robot, path: &Path, tip: Option<&str>) -> Result<Chain, InputError> {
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
    let mut path_joints = match tip {
        Some(tip) => path_to(root, tip, &has_parent, urdf, path)?,
        None => longest(root, &children, is_revolute),
    };
    if tip.is_none() && path_joints.is_empty() {
        // A table of linear stages: no revolute joint, so the longest run of prismatic ones.
        path_joints = longest(root, &children, is_prismatic);
    }
    let movable = path_joints
        .iter()
        .filter(|j| joint_kind(j).is_some())
        .count();
    if movable > MAX_JOINTS {
        return Err(InputError::new(
            path,
            format!(
                "the URDF's chain has {movable} revolute and prismatic joints, more than the limit of {MAX_JOINTS}"
            ),
            "axiscal calibrates arms of up to that many joints: check the model (or choose a shorter chain with --tip)",
        ));
    }
    if movable == 0 {
        let (what, hint) = match tip {
            Some(tip) => (
                format!("no revolute or prismatic joint lies between the root and link '{tip}'"),
                "give --tip a link that the joints to calibrate move",
            ),
            None => (
                "the URDF has no revolute joint, nor a prismatic one".to_string(),
                "axiscal calibrates revolute and prismatic joints: the model needs at least one",
            ),
        };
        return Err(InputError::new(path, what, hint));
    }
    let mut tree = Vec::with_capacity(urdf.links.len());
    for link in &urdf.links {
        let parent = match has_parent.get(link.name.as_str()) {
            None => None,
            Some(&joint) => {
                let on_chain = path_joints.iter().any(|p| std::ptr::eq(*p, joint));
                let motion = match (
                    joint_kind(joint),
                    Vector3::from(*joint.axis.xyz).try_normalize(1e-12),
                ) {
                    (Some(kind), Some(axis)) => Some((Unit::new_normalize(axis), kind)),
                    (Some(_), None) if on_chain => {
                        return Err(InputError::new(
                            path,
                            format!("joint '{}' has a zero axis", joint.name),
                            "give the joint a non-zero <axis xyz=\"...\"/>",
                        ));
                    }
                    // Off the chain a joint stays at zero: its axis does not matter.
                    _ => None,
                };
                Some(TreeJoint {
                    parent: joint.parent.link.as_str(),
                    origin: pose_to_isometry(&joint.origin),
                    motion,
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
