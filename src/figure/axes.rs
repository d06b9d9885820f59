//! The nominal and calibrated axis layers: each axis a shaft with an arrowhead at its positive
//! end, the calibrated ones moved with the joints and exaggerated on request, and the common
//! perpendiculars between calibrated neighbours. Axes are [`Shading::SeenThrough`]: the parts
//! inside a link are still drawn, faintly, so that no axis vanishes into the robot.

use glam::{Mat4, Quat, Vec3};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};

use super::scene::{Geometry, JointAxis, Layer, LegendEntry, Primitive, Scene, Shading, along};
use super::style::{
    AXIS_LENGTH_M, CALIBRATED, CALIBRATED_RADIUS_M, HEAD_LENGTH, HEAD_RADIUS, NOMINAL,
    NOMINAL_RADIUS_M, PERPENDICULAR,
};
use super::units::mm_to_m;
use crate::calibration::report::Report;
use crate::geometry::{Line, feet_of_common_perpendicular};
use crate::robot::RobotModel;

/// An axis as a shaft centred on `centre` along `direction` with an arrowhead at its positive
/// end; returns the segment it covers, from the shaft's start to the arrowhead's tip.
pub fn add_axis(
    scene: &mut Scene,
    centre: Vec3,
    direction: Vec3,
    length: f32,
    radius: f32,
    colour: Vec3,
    layer: Layer,
) -> (Vec3, Vec3) {
    let d = direction.normalize_or_zero();
    let (from, to) = (centre - d * length * 0.5, centre + d * length * 0.5);
    scene.add(
        Geometry::Primitive(Primitive::Cylinder),
        along(from, to, radius, true),
        colour,
        Shading::SeenThrough,
        layer,
    );
    let head = radius * HEAD_RADIUS;
    scene.add(
        Geometry::Primitive(Primitive::Cone),
        Mat4::from_scale_rotation_translation(
            Vec3::new(head, head, head * 3.5),
            Quat::from_rotation_arc(Vec3::Z, d),
            to,
        ),
        colour,
        Shading::SeenThrough,
        layer,
    );
    (from, to + d * radius * HEAD_LENGTH)
}

/// The nominal axes at their joints, labelled J1..Jn.
pub fn add_nominal(scene: &mut Scene, model: &RobotModel, nominal_axes: &[(u32, Line)]) {
    for (joint, line) in nominal_axes {
        let centre = mm_to_m(&line.point);
        let direction = mm_to_m(&line.direction) * 1e3;
        let (from, to) = add_axis(
            scene,
            centre,
            direction,
            AXIS_LENGTH_M,
            NOMINAL_RADIUS_M,
            NOMINAL,
            Layer::Nominal,
        );
        let axis = JointAxis {
            joint: *joint,
            from,
            to,
            radius: NOMINAL_RADIUS_M,
            layer: Layer::Nominal,
        };
        scene.joint_axes.push(axis);
        scene.labels.push(axis.label());
    }
    scene.legend.push(LegendEntry {
        colour: NOMINAL,
        text: format!("nominal axes ({})", model.urdf.name),
        layer: Layer::Nominal,
    });
}

/// The calibrated axis moved `k` times as far from the nominal one as it really is.
fn exaggerated(nominal: &Line, calibrated: &Line, anchor: &Vector3<f64>, k: f64) -> Line {
    let rotation = UnitQuaternion::rotation_between(&nominal.direction, &calibrated.direction)
        .unwrap_or_else(UnitQuaternion::identity);
    let direction =
        UnitQuaternion::from_scaled_axis(rotation.scaled_axis() * k) * nominal.direction;
    let from = nominal.nearest_point(anchor);
    let to = calibrated.nearest_point(anchor);
    Line::new(from + (to - from) * k, direction)
}

/// The report's axes in the robot base frame at the joint angles `q_deg`, each deviation from
/// its nominal axis scaled by `exaggerate`, with the common perpendiculars of neighbours; sets
/// the scene's wrist close-up box.
pub fn add_calibrated(
    scene: &mut Scene,
    model: &RobotModel,
    report: &Report,
    measurement_to_base: &Isometry3<f64>,
    nominal_axes: &[(u32, Line)],
    q_deg: &[f64],
    exaggerate: f64,
) {
    let joint_origin = |joint: u32| {
        nominal_axes
            .iter()
            .find(|(j, _)| *j == joint)
            .map(|(_, line)| line.point)
    };
    let measured_home: Vec<(u32, Line)> = report
        .axes
        .iter()
        .map(|axis| {
            let line = Line::new(axis.point.into(), axis.direction.into());
            (axis.joint, line.transformed(measurement_to_base))
        })
        .collect();
    let measured_now = model
        .chain
        .moved_axes(report.home_deg(), q_deg, &measured_home);
    let mut calibrated_lines = Vec::new();
    for (axis, (_, measured)) in report.axes.iter().zip(measured_now) {
        let line = match (
            nominal_axes.iter().find(|(j, _)| *j == axis.joint),
            joint_origin(axis.joint),
        ) {
            (Some((_, nominal)), Some(origin)) => {
                exaggerated(nominal, &measured, &origin, exaggerate)
            }
            _ => measured,
        };
        let centre = match joint_origin(axis.joint) {
            Some(origin) => line.nearest_point(&origin),
            None => line.point,
        };
        let (from, to) = add_axis(
            scene,
            mm_to_m(&centre),
            mm_to_m(&line.direction) * 1e3,
            AXIS_LENGTH_M * 1.2,
            CALIBRATED_RADIUS_M,
            CALIBRATED,
            Layer::Calibrated,
        );
        scene.joint_axes.push(JointAxis {
            joint: axis.joint,
            from,
            to,
            radius: CALIBRATED_RADIUS_M,
            layer: Layer::Calibrated,
        });
        calibrated_lines.push((axis.joint, line, centre));
    }
    // The wrist close-up: around where the last three calibrated axes pass their joints.
    let last: Vec<Vec3> = calibrated_lines
        .iter()
        .rev()
        .take(3)
        .map(|(_, _, centre)| mm_to_m(centre))
        .collect();
    if let Some(first) = last.first() {
        let (lo, hi) = last
            .iter()
            .fold((*first, *first), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
        scene.wrist = Some((lo - Vec3::splat(0.25), hi + Vec3::splat(0.25)));
    }
    // Common perpendiculars between calibrated neighbours.
    for pair in calibrated_lines.windows(2) {
        let ((j, a, _), (k, b, _)) = (&pair[0], &pair[1]);
        if *k == j + 1
            && a.direction.cross(&b.direction).norm() > 1e-3
            && let (fa, fb) = feet_of_common_perpendicular(a, b)
            && (fa - fb).norm() > 0.5
        {
            scene.add(
                Geometry::Primitive(Primitive::Rod),
                along(mm_to_m(&fa), mm_to_m(&fb), 0.003, true),
                PERPENDICULAR,
                Shading::Flat,
                Layer::Calibrated,
            );
        }
    }
    let exaggeration = if (exaggerate - 1.0).abs() > 1e-9 {
        format!(", deviations x{exaggerate}")
    } else {
        String::new()
    };
    scene.legend.push(LegendEntry {
        colour: CALIBRATED,
        text: format!("calibrated axes ({}){exaggeration}", report.method),
        layer: Layer::Calibrated,
    });
}
