//! The ghost layer: the calibrated robot drawn translucent over the nominal one, so that a
//! calibration's deviation is seen on the links themselves and not only on the axes.
//!
//! The ghost is the calibrated URDF that `solve --export-urdf` writes (the same
//! [`calibrated_urdf`] text, read back like any model). Each of its links is drawn `k` times
//! as far from the nominal link as it really is, its pose's deviation (a rotation vector and
//! a shift, in the nominal link's frame) scaled by the figure's exaggeration. That is the
//! calibrated axes layer's rule: at the measured configuration a joint's exaggerated frame
//! lies exactly on its drawn calibrated axis (the axis tilted `k` times as far, through the
//! point `k` times as far from the nominal joint origin). Scaling poses and not the exported
//! axes keeps the export's own check of a reversed axis (45 deg) off exaggerated tilts.

use nalgebra::{Isometry3, Translation3, UnitQuaternion};

use super::meshes::MeshLibrary;
use super::robot::add_visuals;
use super::scene::{Layer, LegendEntry, Scene, Shading};
use super::style::{GHOST, GHOST_OPACITY};
use super::warning::Warning;
use crate::calibration::calibrated_urdf;
use crate::calibration::report::Report;
use crate::robot::{RobotModel, parse_urdf};

/// The calibrated robot of `report` (solved on `model`), as the exported URDF's model.
pub fn ghost_model(model: &RobotModel, report: &Report) -> Result<RobotModel, Warning> {
    let not_drawn = |reason: String| Warning::GhostNotDrawn { reason };
    let text = calibrated_urdf(model, report).map_err(|e| not_drawn(e.to_string()))?;
    parse_urdf(&text, &model.source).map_err(|e| not_drawn(e.to_string()))
}

/// `calibrated` moved `k` times as far from `nominal` as it is: the deviation
/// `nominal^-1 * calibrated` with its rotation vector and its shift scaled by `k`.
fn exaggerated_pose(
    nominal: &Isometry3<f64>,
    calibrated: &Isometry3<f64>,
    k: f64,
) -> Isometry3<f64> {
    let deviation = nominal.inverse() * calibrated;
    nominal
        * Isometry3::from_parts(
            Translation3::from(deviation.translation.vector * k),
            UnitQuaternion::from_scaled_axis(deviation.rotation.scaled_axis() * k),
        )
}

/// Where the ghost draws each link (mm, base frame) at `q_deg` with deviations scaled by
/// `exaggerate`: `ghost`'s link exaggerated from `model`'s, or `ghost`'s own for a link the
/// nominal model lacks.
pub fn ghost_link_poses<'a>(
    model: &'a RobotModel,
    ghost: &'a RobotModel,
    q_deg: &[f64],
    exaggerate: f64,
) -> impl Fn(&str) -> Option<Isometry3<f64>> + 'a {
    let nominal = model.chain.poses(q_deg);
    let calibrated = ghost.chain.poses(q_deg);
    move |name| {
        let c = calibrated.get(name)?;
        Some(
            nominal
                .get(name)
                .map_or(c, |n| exaggerated_pose(&n, &c, exaggerate)),
        )
    }
}

/// Adds the ghost of `report`'s calibrated robot at joint angles `q_deg` (deviations scaled
/// by `exaggerate`): every visual of the exported URDF on [`Layer::Ghost`], in the ghost
/// colour and [`Shading::Translucent`], left out of the camera's framing (a large
/// exaggeration must not move the camera, nor must showing the ghost). Returns why it could
/// not be drawn, if it could not.
pub fn add_ghost(
    scene: &mut Scene,
    model: &RobotModel,
    report: &Report,
    meshes: Option<&MeshLibrary>,
    q_deg: &[f64],
    exaggerate: f64,
) -> Vec<Warning> {
    let placed = report
        .nominal
        .as_ref()
        .is_some_and(|n| n.base_to_measurement.is_some());
    if !placed {
        // Nothing calibrated can be placed, and `build` already said so.
        return Vec::new();
    }
    let ghost = match ghost_model(model, report) {
        Ok(ghost) => ghost,
        Err(warning) => return vec![warning],
    };
    let poses = ghost_link_poses(model, &ghost, q_deg, exaggerate);
    let first = scene.items.len();
    // The nominal robot's own visuals already warned of any mesh they miss.
    let _ = add_visuals(scene, &ghost.urdf, &poses, meshes, Layer::Ghost);
    for item in &mut scene.items[first..] {
        item.colour = GHOST;
        item.shading = Shading::Translucent;
        item.framed = false;
    }
    let exaggeration = if (exaggerate - 1.0).abs() > 1e-9 {
        format!(", deviations x{exaggerate}")
    } else {
        String::new()
    };
    // The swatch as the ghost looks over the background.
    let swatch = scene.background.truncate().lerp(GHOST, GHOST_OPACITY);
    scene.legend.push(LegendEntry {
        colour: swatch,
        text: format!("calibrated robot, translucent{exaggeration}"),
        layer: Layer::Ghost,
    });
    Vec::new()
}
