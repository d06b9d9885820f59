//! The calibrated URDF: the nominal model with every calibrated joint placed on its measured
//! axis, expressed in the robot base frame. Links, visuals and limits are left as they are,
//! and the text is the model's own with only the moved joints' origins edited.
//!
//! Each calibrated joint keeps its local axis vector; its frame is turned by the smallest
//! rotation that carries the nominal axis onto the measured one, and moved onto the measured
//! line at the point nearest the nominal joint origin. Every later joint origin is re-expressed
//! relative to its moved parent, so the world placement of what was not calibrated is kept.

use nalgebra::{Isometry3, Translation3, UnitQuaternion};

use super::RobotError;
use super::urdf::{RobotModel, pose_to_isometry};
use super::urdf_text::{as_exported, edit_urdf_text};
use crate::geometry::{Line, MM_PER_M, angle_between};
use crate::io::measurements::JointKind;

/// Largest tilt accepted between a nominal and a measured axis.
const MAX_TILT_DEG: f64 = 45.0;

fn to_pose(transform: &Isometry3<f64>) -> urdf_rs::Pose {
    let t = transform.translation.vector * (1.0 / MM_PER_M);
    let (roll, pitch, yaw) = transform.rotation.to_rotation_matrix().euler_angles();
    urdf_rs::Pose {
        xyz: urdf_rs::Vec3([t.x, t.y, t.z]),
        rpy: urdf_rs::Vec3([roll, pitch, yaw]),
    }
}

/// The calibrated robot. `measured` are axes in the measurement frame;
/// `base_to_measurement` maps the robot base into it; `home_deg` is the configuration they
/// were measured in.
pub fn calibrated_robot(
    model: &RobotModel,
    home_deg: &[f64],
    base_to_measurement: &Isometry3<f64>,
    measured: &[(u32, Line)],
) -> Result<urdf_rs::Robot, RobotError> {
    let joints = model.chain.joints();
    if let Some((joint, _)) = measured
        .iter()
        .find(|(j, _)| !joints.iter().any(|c| c.number == *j))
    {
        return Err(RobotError::UnknownJoint { joint: *joint });
    }
    let measurement_to_base = base_to_measurement.inverse();
    let mut robot = model.urdf.clone();
    let mut new_child = Isometry3::identity();
    for (joint, nominal_frame) in joints.iter().zip(model.chain.joint_frames(home_deg)) {
        let new_frame = match measured.iter().find(|(j, _)| *j == joint.number) {
            None => nominal_frame,
            Some((_, line)) => {
                let in_base = line.transformed(&measurement_to_base);
                let nominal_axis = nominal_frame.rotation * *joint.axis;
                let tilt = angle_between(&nominal_axis, &in_base.direction).to_degrees();
                if tilt > MAX_TILT_DEG {
                    return Err(RobotError::Reversed {
                        joint: joint.number,
                        angle_deg: tilt,
                    });
                }
                let turn = UnitQuaternion::rotation_between(&nominal_axis, &in_base.direction)
                    .unwrap_or_else(UnitQuaternion::identity);
                // A prismatic joint's line is a direction: where it passes is not measured.
                let at = match joint.kind {
                    JointKind::Revolute => in_base.nearest_point(&nominal_frame.translation.vector),
                    JointKind::Prismatic => nominal_frame.translation.vector,
                };
                Isometry3::from_parts(Translation3::from(at), turn * nominal_frame.rotation)
            }
        };
        // joint.origin folds in the fixed joints before it; keep those, replace the joint's own.
        let urdf_joint = robot
            .joints
            .iter_mut()
            .find(|j| j.name == joint.name)
            .expect("chain joints come from this robot");
        let fixed_before = joint.origin * pose_to_isometry(&urdf_joint.origin).inverse();
        urdf_joint.origin = to_pose(&((new_child * fixed_before).inverse() * new_frame));
        let q = home_deg
            .get(joint.number as usize - 1)
            .copied()
            .unwrap_or(0.0);
        new_child = joint.moved(&new_frame, q);
    }
    Ok(robot)
}

/// The calibrated robot as URDF text: the model's own text with the origins of the joints
/// that moved rewritten in place (see [`edit_urdf_text`]) and `provenance` as a comment.
/// `measured` are the joint numbers placed on measured axes.
pub fn calibrated_urdf_text(
    model: &RobotModel,
    robot: &urdf_rs::Robot,
    measured: &[u32],
    provenance: &str,
) -> Result<String, RobotError> {
    let names: Vec<&str> = model
        .chain
        .joints()
        .iter()
        .filter(|j| measured.contains(&j.number))
        .map(|j| j.name.as_str())
        .collect();
    edit_urdf_text(&model.text, &model.urdf, robot, &names, provenance)
}

/// The joint origins the calibrated URDF text holds: those of `robot` where they moved, the
/// model's own elsewhere.
pub fn exported_robot(model: &RobotModel, robot: &urdf_rs::Robot) -> urdf_rs::Robot {
    as_exported(&model.urdf, robot)
}
