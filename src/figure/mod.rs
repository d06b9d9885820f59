//! The scene of a calibration figure, built from its inputs: the robot (URDF at a joint
//! configuration), the nominal and calibrated axes of a report, the marker cloud of its
//! measurements and the calibration cube. Everything lands in the robot base frame, metres,
//! glam f32. Data flow one way: report -> scene; the renderer only draws the result.
//!
//! [`scene`] describes what is drawn and imports nothing of the figure but [`style`] and
//! [`error`]; everything else is built on it. One builder per layer: [`robot`] (visuals),
//! [`axes`] (nominal and calibrated), [`markers`], [`frame`] (grid and cube), [`misses`] (a
//! validation's misses, the errors layer), [`ghost`] (the calibrated robot, translucent);
//! [`framing`] places the camera, [`overlay`] lays out the text, [`pick`] finds the joint axis
//! under a pixel.

pub mod axes;
pub mod demo;
pub mod error;
pub mod frame;
pub mod framing;
pub mod ghost;
pub mod markers;
pub mod meshes;
pub mod misses;
pub mod overlay;
pub mod pick;
pub mod robot;
pub mod scene;
pub mod sources;
pub mod style;
mod units;
pub mod warning;

use crate::assets::CALIBRATION_CUBE_URDF;
use crate::calibration::report::Report;
use crate::io::measurements::Measurements;
use crate::robot::RobotModel;
pub use error::FigureError;
use meshes::MeshLibrary;
use scene::{Layer, Scene};
pub use warning::Warning;

/// The scale a calibrated axis' deviation from its nominal one may be drawn at: 1 is true
/// size; beyond 10000 a tenth of a millimetre is drawn a metre off, and the axes leave the
/// figure. The command line refuses, and the viewer's keys stop at, these bounds.
pub const EXAGGERATION: std::ops::RangeInclusive<f64> = 1.0..=1e4;

/// What a figure is made of.
pub struct FigureInputs<'a> {
    pub model: &'a RobotModel,
    pub report: Option<&'a Report>,
    pub measurements: Option<&'a Measurements>,
    /// The calibration cube's URDF (its link frame is the measurement frame).
    pub cube: Option<&'a urdf_rs::Robot>,
    /// Where the robot's mesh files are; without it meshes are placeholders.
    pub meshes: Option<&'a MeshLibrary>,
    /// Joint angles, degrees, joint 1 first.
    pub q_deg: Vec<f64>,
    /// Each calibrated axis' deviation from its nominal one is scaled by this.
    pub exaggerate: f64,
}

/// The whole figure; warnings say what could not be drawn.
pub fn build(inputs: &FigureInputs) -> (Scene, Vec<Warning>) {
    let mut scene = Scene::new();
    let model = inputs.model;
    let q = &inputs.q_deg;
    let poses = model.chain.poses(q);
    let mut warnings = robot::add_visuals(
        &mut scene,
        &model.urdf,
        &|name| poses.get(name),
        inputs.meshes,
        Layer::Robot,
    );
    frame::add_grid(&mut scene);
    let nominal_axes = model.chain.axes(q);
    axes::add_nominal(&mut scene, model, &nominal_axes);

    let Some(report) = inputs.report else {
        return (scene, warnings);
    };
    let Some(base_to_measurement) = report
        .nominal
        .as_ref()
        .and_then(|n| n.measurement_from_base_isometry())
    else {
        warnings.push(Warning::NoBaseFit {
            measurements: report.measurements.clone(),
        });
        return (scene, warnings);
    };
    let measurement_to_base = base_to_measurement.inverse();
    axes::add_calibrated(
        &mut scene,
        model,
        report,
        &measurement_to_base,
        &nominal_axes,
        q,
        inputs.exaggerate,
    );
    if let Some(m) = inputs.measurements {
        markers::add_markers(&mut scene, m, &measurement_to_base);
    }
    if let Some(cube) = inputs.cube {
        warnings.extend(frame::add_cube(&mut scene, cube, &measurement_to_base));
    }
    (scene, warnings)
}

/// The bundled calibration cube.
pub fn bundled_cube() -> Option<urdf_rs::Robot> {
    urdf_rs::read_from_string(CALIBRATION_CUBE_URDF).ok()
}
