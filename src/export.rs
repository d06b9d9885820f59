//! The calibrated URDF: the nominal model with every calibrated joint placed on its measured
//! axis, expressed in the robot base frame. Links, visuals and limits are left as they are.
//!
//! Each calibrated joint keeps its local axis vector; its frame is turned by the smallest
//! rotation that carries the nominal axis onto the measured one, and moved onto the measured
//! line at the point nearest the nominal joint origin. Every later joint origin is re-expressed
//! relative to its moved parent, so the world placement of what was not calibrated is kept.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion};

use crate::dh::{Line, angle_between};
use crate::model::{RobotModel, pose_to_isometry};
use crate::report::Report;

/// URDF lengths are metres; axiscal works in millimetres.
const M_PER_MM: f64 = 1e-3;

/// Why a calibrated model could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExportError {
    #[error(
        "joint {joint}: the measured axis points {angle_deg:.1} deg away from the nominal one; \
         a calibration moves an axis by a few degrees, so the data or the joint numbering is wrong \
         (check the sign of angle_deg and that joint numbers count the model's revolute joints from the base)"
    )]
    Reversed { joint: u32, angle_deg: f64 },
    #[error("joint {joint} of the measurements is not a revolute joint of the model")]
    UnknownJoint { joint: u32 },
}

/// Largest tilt accepted between a nominal and a measured axis.
const MAX_TILT_DEG: f64 = 45.0;

fn to_pose(transform: &Isometry3<f64>) -> urdf_rs::Pose {
    let t = transform.translation.vector * M_PER_MM;
    let (roll, pitch, yaw) = transform.rotation.to_rotation_matrix().euler_angles();
    urdf_rs::Pose {
        xyz: urdf_rs::Vec3([t.x, t.y, t.z]),
        rpy: urdf_rs::Vec3([roll, pitch, yaw]),
    }
}

/// The calibrated robot. `measured` are axes in the measurement frame; `base_to_measurement`
/// maps the robot base into it; `home_deg` is the configuration they were measured in.
pub fn calibrated_robot(
    model: &RobotModel,
    home_deg: &[f64],
    base_to_measurement: &Isometry3<f64>,
    measured: &[(u32, Line)],
) -> Result<urdf_rs::Robot, ExportError> {
    if let Some((joint, _)) = measured
        .iter()
        .find(|(j, _)| !model.chain.iter().any(|c| c.number == *j))
    {
        return Err(ExportError::UnknownJoint { joint: *joint });
    }
    let to_base = base_to_measurement.inverse();
    let mut robot = model.urdf.clone();
    let mut nominal_child = Isometry3::identity();
    let mut new_child = Isometry3::identity();
    for joint in &model.chain {
        let nominal_frame = nominal_child * joint.origin;
        let new_frame = match measured.iter().find(|(j, _)| *j == joint.number) {
            None => nominal_frame,
            Some((_, line)) => {
                let direction = to_base.rotation * line.direction;
                let point = (to_base * Point3::from(line.point)).coords;
                let in_base = Line::new(point, direction);
                let nominal_axis = nominal_frame.rotation * joint.axis;
                let tilt = angle_between(&nominal_axis, &in_base.direction).to_degrees();
                if tilt > MAX_TILT_DEG {
                    return Err(ExportError::Reversed {
                        joint: joint.number,
                        angle_deg: tilt,
                    });
                }
                let turn = UnitQuaternion::rotation_between(&nominal_axis, &in_base.direction)
                    .unwrap_or_else(UnitQuaternion::identity);
                Isometry3::from_parts(
                    Translation3::from(in_base.nearest_point(&nominal_frame.translation.vector)),
                    turn * nominal_frame.rotation,
                )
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
        let turn = UnitQuaternion::from_axis_angle(
            &nalgebra::Unit::new_normalize(joint.axis),
            q.to_radians(),
        );
        nominal_child = nominal_frame * turn;
        new_child = new_frame * turn;
    }
    Ok(robot)
}

/// The calibrated robot as URDF text, with a comment saying where it came from.
pub fn calibrated_urdf_text(robot: &urdf_rs::Robot, provenance: &str) -> anyhow::Result<String> {
    let body = urdf_rs::write_to_string(robot)
        .map_err(|e| anyhow::anyhow!("cannot write the calibrated URDF: {e}"))?;
    let comment = provenance.replace("--", "- -");
    Ok(format!(
        "<?xml version=\"1.0\"?>\n<!-- {comment} -->\n{body}\n"
    ))
}

/// The calibrated URDF for a report made with `--model`: its axes, home configuration and
/// base_to_measurement.
pub fn calibrated_urdf_from_report(model: &RobotModel, report: &Report) -> anyhow::Result<String> {
    let nominal = report.nominal.as_ref().ok_or_else(|| {
        anyhow::anyhow!("a calibrated URDF needs the nominal model: pass --model FILE.urdf")
    })?;
    let base_to_measurement = nominal.base_to_measurement_isometry().ok_or_else(|| {
        anyhow::anyhow!(
            "a calibrated URDF needs the robot base placed in the measurement frame, which takes at least two non-parallel measured axes"
        )
    })?;
    let measured: Vec<(u32, Line)> = report
        .axes
        .iter()
        .map(|a| (a.joint, Line::new(a.point.into(), a.direction.into())))
        .collect();
    let robot = calibrated_robot(model, &nominal.home_deg, &base_to_measurement, &measured)?;
    let joints: Vec<String> = measured.iter().map(|(j, _)| j.to_string()).collect();
    calibrated_urdf_text(
        &robot,
        &format!(
            "Calibrated by axiscal {} (method {}) from {}: joints {} placed on their measured axes, in the base frame of {}.",
            report.axiscal_version,
            report.method,
            report.measurements,
            joints.join(", "),
            nominal.model
        ),
    )
}
