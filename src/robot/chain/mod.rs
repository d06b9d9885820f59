//! The one forward kinematics: a robot's tree of links built once, from a URDF or a DH table,
//! and where every link and every joint axis is at a configuration. Millimetres, f64.
//!
//! A link's pose is its parent's pose, then its joint's fixed origin, then the joint's motion:
//! a rotation about its axis (revolute) or a travel along it (prismatic). The movable joints of
//! the serial chain from the root to the tip (the joints a calibration measures) are numbered
//! from 1; a configuration gives their values in that order, degrees for a revolute joint and
//! millimetres for a prismatic one. Joints off that chain (a gripper's fingers, another branch)
//! stay at zero.

use std::collections::HashMap;

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::geometry::Line;
use crate::io::measurements::JointKind;
use crate::robot::dh::DhTable;

/// A configuration whose count of joint values is not the chain's count of joints.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "{given} joint angles for a model with {} joints; it takes one per joint (deg, or mm for a prismatic joint), in this order: {}",
    joints.len(),
    joints.join(", ")
)]
pub struct JointCount {
    pub given: usize,
    /// The chain's joints by name, joint 1 first.
    pub joints: Vec<String>,
}

/// A file's joint columns that are not the chain's joints, in kind or in number.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "the joint columns {} do not match the model's joints {}: a revolute joint takes qN_deg, a prismatic one qN_mm",
    given.join(","),
    expected.join(", ")
)]
pub struct JointKinds {
    pub given: Vec<String>,
    pub expected: Vec<String>,
}

/// One movable joint of the serial chain, numbered from 1 at the base.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainJoint {
    pub number: u32,
    pub name: String,
    pub kind: JointKind,
    /// The joint frame in the frame of the previous chain joint's child link (mm), with every
    /// fixed joint between the two folded in.
    pub origin: Isometry3<f64>,
    /// Unit axis in the joint frame: what a revolute joint turns about and a prismatic one
    /// slides along.
    pub axis: Unit<Vector3<f64>>,
}

impl ChainJoint {
    /// `frame` (the joint frame) followed by the joint's own motion at `value`: deg for a
    /// revolute joint, mm for a prismatic one.
    pub fn moved(&self, frame: &Isometry3<f64>, value: f64) -> Isometry3<f64> {
        moved(frame, self.kind, &self.axis, value)
    }
}

/// `frame` then a rotation of `value` degrees about `axis`, or a travel of `value` mm along it.
fn moved(
    frame: &Isometry3<f64>,
    kind: JointKind,
    axis: &Unit<Vector3<f64>>,
    value: f64,
) -> Isometry3<f64> {
    match kind {
        JointKind::Revolute => frame * UnitQuaternion::from_axis_angle(axis, value.to_radians()),
        JointKind::Prismatic => frame * Translation3::from(axis.into_inner() * value),
    }
}

/// How a link's joint moves, if it moves.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Motion {
    axis: Unit<Vector3<f64>>,
    kind: JointKind,
    /// Which chain value moves it: `None` off the chain, where the joint stays at zero.
    index: Option<usize>,
}

/// How a link hangs from its parent.
#[derive(Debug, Clone, PartialEq)]
struct ParentJoint {
    link: usize,
    /// The joint frame in the parent link's frame.
    origin: Isometry3<f64>,
    /// `None` for a fixed joint.
    motion: Option<Motion>,
}

#[derive(Debug, Clone, PartialEq)]
struct Link {
    name: String,
    parent: Option<ParentJoint>,
}

/// A robot's kinematics, built once.
///
/// A planar arm of two 100 mm and 50 mm links, as a DH table:
///
/// ```
/// use axiscal::robot::Chain;
/// use axiscal::robot::dh::{DhLink, DhTable};
///
/// let link = |a_mm| DhLink { a_mm, b_mm: 0.0, alpha_deg: 0.0, theta_offset_deg: 0.0 };
/// let arm = Chain::from_dh(&DhTable { links: vec![link(100.0), link(50.0)] });
/// // Joint 1 at 90 degrees points the arm along y; the flange is 150 mm up it.
/// let flange = arm.link_pose("flange", &[90.0, 0.0]).unwrap();
/// assert!((flange.translation.y - 150.0).abs() < 1e-9);
/// // Joint 2's axis is where the first link ends.
/// let (_, axis2) = arm.axes(&[90.0, 0.0])[1];
/// assert!((axis2.point.y - 100.0).abs() < 1e-9);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    /// Parents before children; `links[0]` is the root.
    links: Vec<Link>,
    by_name: HashMap<String, usize>,
    joints: Vec<ChainJoint>,
}

/// Every link's pose in the base frame at one configuration (mm).
#[derive(Debug, Clone, PartialEq)]
pub struct LinkPoses<'a> {
    chain: &'a Chain,
    poses: Vec<Isometry3<f64>>,
}

impl LinkPoses<'_> {
    /// The pose of link `name`; `None` for a link the robot does not have.
    pub fn get(&self, name: &str) -> Option<Isometry3<f64>> {
        self.chain.by_name.get(name).map(|&i| self.poses[i])
    }
}

/// A link as a description gives it, before the tree is ordered.
pub(crate) struct TreeLink<'a> {
    pub name: &'a str,
    /// The joint it hangs from; `None` for the root.
    pub parent: Option<TreeJoint<'a>>,
}

/// A joint as a description gives it.
pub(crate) struct TreeJoint<'a> {
    pub parent: &'a str,
    pub origin: Isometry3<f64>,
    /// The axis of a revolute or prismatic joint, and which it is; `None` for a fixed one.
    pub motion: Option<(Unit<Vector3<f64>>, JointKind)>,
}

/// The value of chain joint `index` (0 first) in `q`; missing ones are 0.
fn value(q: &[f64], index: usize) -> f64 {
    q.get(index).copied().unwrap_or(0.0)
}

impl Chain {
    /// Orders `tree` from `root` and numbers the movable joints along `serial`: the path from
    /// the root to the tip as (child link, joint name) pairs.
    pub(crate) fn from_tree(tree: &[TreeLink], root: &str, serial: &[(&str, &str)]) -> Chain {
        let mut children: HashMap<&str, Vec<&TreeLink>> = HashMap::new();
        for link in tree {
            if let Some(joint) = &link.parent {
                children.entry(joint.parent).or_default().push(link);
            }
        }
        let mut links = vec![Link {
            name: root.to_string(),
            parent: None,
        }];
        let mut by_name = HashMap::from([(root.to_string(), 0)]);
        // Breadth-first, so that every parent comes before its children; the tree was checked
        // to have one root and one parent per link.
        let mut next = 0;
        while next < links.len() {
            let name = links[next].name.clone();
            for child in children
                .get(name.as_str())
                .map(Vec::as_slice)
                .unwrap_or_default()
            {
                let joint = child.parent.as_ref().expect("children have a parent");
                by_name.insert(child.name.to_string(), links.len());
                links.push(Link {
                    name: child.name.to_string(),
                    parent: Some(ParentJoint {
                        link: next,
                        origin: joint.origin,
                        motion: joint.motion.map(|(axis, kind)| Motion {
                            axis,
                            kind,
                            index: None,
                        }),
                    }),
                });
            }
            next += 1;
        }
        let mut joints = Vec::with_capacity(serial.len());
        let mut pending = Isometry3::identity();
        for &(child_name, joint_name) in serial {
            let child = by_name[child_name];
            let parent = links[child]
                .parent
                .as_mut()
                .expect("a chain link has a parent");
            let origin = pending * parent.origin;
            match &mut parent.motion {
                Some(motion) => {
                    motion.index = Some(joints.len());
                    joints.push(ChainJoint {
                        number: joints.len() as u32 + 1,
                        name: joint_name.to_string(),
                        kind: motion.kind,
                        origin,
                        axis: motion.axis,
                    });
                    pending = Isometry3::identity();
                }
                None => pending = origin,
            }
        }
        Chain {
            links,
            by_name,
            joints,
        }
    }

    /// A DH robot: links `base`, `link_1` .. `link_n` and `flange` (alias `tool0`), joint i
    /// turning about z of DH frame i.
    pub fn from_dh(table: &DhTable) -> Chain {
        let mut tree = vec![TreeLink {
            name: "base",
            parent: None,
        }];
        let names: Vec<String> = (1..=table.links.len())
            .map(|i| format!("link_{i}"))
            .chain(["flange".to_string()])
            .collect();
        let joint_names: Vec<String> = (1..=table.links.len())
            .map(|i| format!("joint_{i}"))
            .collect();
        // Joint i + 1 sits where link i's fixed part Rz(theta_offset) Tz(b) Tx(a) Rx(alpha)
        // ends; joint 1 at the base.
        let mut parent = "base";
        let mut origin = Isometry3::identity();
        for (i, name) in names.iter().enumerate() {
            let motion = (i < table.links.len()).then(|| (Vector3::z_axis(), JointKind::Revolute));
            tree.push(TreeLink {
                name,
                parent: Some(TreeJoint {
                    parent,
                    origin,
                    motion,
                }),
            });
            if let Some(link) = table.links.get(i) {
                origin = link.transform(0.0);
            }
            parent = name;
        }
        let serial: Vec<(&str, &str)> = names
            .iter()
            .zip(&joint_names)
            .map(|(l, j)| (l.as_str(), j.as_str()))
            .collect();
        let mut chain = Chain::from_tree(&tree, "base", &serial);
        chain
            .by_name
            .insert("tool0".to_string(), chain.links.len() - 1);
        chain
    }

    /// The movable joints of the serial chain, numbered from 1.
    pub fn joints(&self) -> &[ChainJoint] {
        &self.joints
    }

    /// Checks that `angles` (a configuration, joint 1 first) has one value per joint: a wrong
    /// count is a slip (another robot's configuration), and padding with zeros or dropping
    /// values would silently use a configuration nobody gave.
    pub fn check_angles(&self, angles: &[f64]) -> Result<(), JointCount> {
        if angles.len() == self.joints.len() {
            return Ok(());
        }
        Err(JointCount {
            given: angles.len(),
            joints: self.joints.iter().map(|j| j.name.clone()).collect(),
        })
    }

    /// Checks that a file's joint columns (`qN_deg`, `qN_mm`, joint 1 first) are the chain's
    /// joints' kinds: degrees given for a prismatic joint would be read as millimetres.
    pub fn check_kinds(&self, kinds: &[JointKind]) -> Result<(), JointKinds> {
        let wrong = self
            .joints
            .iter()
            .zip(kinds)
            .find(|(joint, kind)| joint.kind != **kind);
        match wrong {
            None if kinds.len() == self.joints.len() => Ok(()),
            _ => Err(JointKinds {
                given: kinds
                    .iter()
                    .enumerate()
                    .map(|(i, kind)| kind.column(i + 1))
                    .collect(),
                expected: self
                    .joints
                    .iter()
                    .map(|j| format!("{} ({})", j.kind.column(j.number as usize), j.name))
                    .collect(),
            }),
        }
    }

    /// How many movable joints the chain has.
    pub fn len(&self) -> usize {
        self.joints.len()
    }

    pub fn is_empty(&self) -> bool {
        self.joints.is_empty()
    }

    /// Whether the robot has a link of this name.
    pub fn has_link(&self, name: &str) -> bool {
        self.by_name.contains_key(name)
    }

    /// The frame of each chain joint in the base frame at `q` (values by joint number, deg or
    /// mm, missing ones 0), before its own motion: its axis is `frame.rotation * axis` through
    /// `frame.translation`.
    pub fn joint_frames(&self, q: &[f64]) -> Vec<Isometry3<f64>> {
        let mut frame = Isometry3::identity();
        self.joints
            .iter()
            .enumerate()
            .map(|(i, joint)| {
                frame *= joint.origin;
                let at = frame;
                frame = joint.moved(&frame, value(q, i));
                at
            })
            .collect()
    }

    /// Every link's pose in the base frame at `q`.
    pub fn poses(&self, q: &[f64]) -> LinkPoses<'_> {
        let mut poses: Vec<Isometry3<f64>> = Vec::with_capacity(self.links.len());
        for link in &self.links {
            let pose = match &link.parent {
                None => Isometry3::identity(),
                Some(parent) => {
                    let at = poses[parent.link] * parent.origin;
                    match parent.motion {
                        Some(Motion {
                            axis,
                            kind,
                            index: Some(index),
                        }) => moved(&at, kind, &axis, value(q, index)),
                        _ => at,
                    }
                }
            };
            poses.push(pose);
        }
        LinkPoses { chain: self, poses }
    }

    /// The pose of link `name` in the base frame at `q`; `None` for an unknown link.
    pub fn link_pose(&self, name: &str, q: &[f64]) -> Option<Isometry3<f64>> {
        self.has_link(name).then(|| self.poses(q).get(name))?
    }

    /// How many chain joints move link `name` (joints 1 to that count do, the rest do not):
    /// the chain's length for its last link and anything fixed to it, 0 for the base; `None`
    /// for an unknown link. Markers may sit on any link: this is where their motion ends.
    pub fn joints_moving(&self, name: &str) -> Option<usize> {
        let mut link = *self.by_name.get(name)?;
        while let Some(parent) = &self.links[link].parent {
            if let Some(index) = parent.motion.and_then(|m| m.index) {
                return Some(index + 1);
            }
            link = parent.link;
        }
        Some(0)
    }

    /// The chain joints' axes (mm) in the base frame at `q`: a prismatic joint's line is its
    /// direction of travel through its joint frame's origin.
    pub fn axes(&self, q: &[f64]) -> Vec<(u32, Line)> {
        self.joint_frames(q)
            .iter()
            .zip(&self.joints)
            .map(|(frame, joint)| {
                (
                    joint.number,
                    Line::new(frame.translation.vector, frame.rotation * *joint.axis),
                )
            })
            .collect()
    }

    /// Measured axes (base frame, at the configuration `home_deg` they were measured in) where
    /// they are at `q_deg`: each joint turns everything after it about its own axis (or moves
    /// it along its direction, for a prismatic joint), measured where it was and nominal
    /// elsewhere (the product of exponentials over the home axes). Axes of joints the chain
    /// does not have stay where they were measured.
    pub fn moved_axes(
        &self,
        home_deg: &[f64],
        q_deg: &[f64],
        measured: &[(u32, Line)],
    ) -> Vec<(u32, Line)> {
        let (before, _) = self.motions(home_deg, q_deg, measured);
        measured
            .iter()
            .map(|(joint, line)| {
                let moved = (*joint as usize)
                    .checked_sub(1)
                    .and_then(|i| before.get(i))
                    .map_or(*line, |motion| line.transformed(motion));
                (*joint, moved)
            })
            .collect()
    }

    /// The rigid motion (base frame) that turning from `home_deg` to `q_deg` gives the chain's
    /// last link, by the same product of exponentials as [`Chain::moved_axes`]: what moves a
    /// point measured on the tip at home to where it is at `q_deg`.
    pub fn tip_motion(
        &self,
        home_deg: &[f64],
        q_deg: &[f64],
        measured: &[(u32, Line)],
    ) -> Isometry3<f64> {
        self.motions(home_deg, q_deg, measured).1
    }

    /// The rigid motion (base frame) that moving from `home_deg` to `q_deg` gives link `mount`,
    /// by the product of exponentials of [`Chain::tip_motion`] over the joints that move it
    /// ([`Chain::joints_moving`]); `None` for an unknown link.
    pub fn mount_motion(
        &self,
        mount: &str,
        home_deg: &[f64],
        q_deg: &[f64],
        measured: &[(u32, Line)],
    ) -> Option<Isometry3<f64>> {
        let moving = self.joints_moving(mount)?;
        let (before, all) = self.motions(home_deg, q_deg, measured);
        Some(before.get(moving).copied().unwrap_or(all))
    }

    /// The motion before each chain joint turns (joint 1 first), and after the last.
    fn motions(
        &self,
        home_deg: &[f64],
        q_deg: &[f64],
        measured: &[(u32, Line)],
    ) -> (Vec<Isometry3<f64>>, Isometry3<f64>) {
        let mut motion = Isometry3::<f64>::identity();
        let mut before = Vec::with_capacity(self.joints.len());
        for (index, (joint, nominal)) in self.axes(home_deg).iter().enumerate() {
            before.push(motion);
            let home_line = measured
                .iter()
                .find(|(j, _)| j == joint)
                .map_or(*nominal, |(_, line)| *line);
            let step = value(q_deg, index) - value(home_deg, index);
            if step != 0.0 {
                motion *= match self.joints[index].kind {
                    JointKind::Revolute => {
                        let about = Translation3::from(home_line.point);
                        let rotation = UnitQuaternion::from_scaled_axis(
                            home_line.direction * step.to_radians(),
                        );
                        about * rotation * about.inverse()
                    }
                    JointKind::Prismatic => {
                        Translation3::from(home_line.direction * step) * Isometry3::identity()
                    }
                };
            }
        }
        (before, motion)
    }

    /// The pose of the chain's last link (after its joint's motion) in the base frame at
    /// `q`: the link a bracket beyond every joint hangs from; the base without joints.
    pub fn tip_pose(&self, q: &[f64]) -> Isometry3<f64> {
        match (self.joint_frames(q).last(), self.joints.last()) {
            (Some(frame), Some(joint)) => joint.moved(frame, value(q, self.joints.len() - 1)),
            _ => Isometry3::identity(),
        }
    }
}

#[cfg(test)]
mod tests;
