//! The scene of a calibration figure, built from its inputs: the robot (URDF at a joint
//! configuration), the nominal and calibrated axes of a report, the marker cloud of its
//! measurements and the calibration cube. Everything lands in the robot base frame, metres,
//! glam f32. Data flow one way: report -> scene; the renderer only draws the result.
//!
//! One builder per layer: [`robot`] (visuals), [`axes`] (nominal and calibrated), [`markers`],
//! [`frame`] (grid and cube), [`errors`] (a validation's misses), [`ghost`] (the calibrated
//! robot, translucent); [`framing`] places the camera, [`overlay`] lays out the text, [`pick`]
//! finds the joint axis under a pixel.

pub mod axes;
pub mod demo;
pub mod errors;
pub mod frame;
pub mod framing;
pub mod ghost;
pub mod markers;
pub mod meshes;
pub mod overlay;
pub mod pick;
pub mod robot;
pub mod scene;
pub mod sources;
pub mod style;

use std::path::PathBuf;

use glam::{Mat4, Quat, Vec3};
use nalgebra::{Isometry3, Vector3};

use crate::assets::CALIBRATION_CUBE_URDF;
use crate::calibration::report::Report;
use crate::io::InputError;
use crate::io::measurements::Measurements;
use crate::robot::RobotModel;
use meshes::{MeshError, MeshLibrary};
use scene::{Layer, Scene};

/// The scale a calibrated axis' deviation from its nominal one may be drawn at: 1 is true
/// size; beyond 10000 a tenth of a millimetre is drawn a metre off, and the axes leave the
/// figure. The command line refuses, and the viewer's keys stop at, these bounds.
pub const EXAGGERATION: std::ops::RangeInclusive<f64> = 1.0..=1e4;

/// Why a figure's files could not be loaded, or its camera cannot draw it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FigureError {
    #[error(transparent)]
    Input(#[from] InputError),
    #[error(
        "{} is a folder without a report.json: name a report from `axiscal solve -o`, or a folder `axiscal demo` wrote",
        path.display()
    )]
    FolderWithoutReport { path: PathBuf },
    #[error(transparent)]
    JointCount(#[from] crate::robot::JointCount),
    #[error(
        "pose {pose} is not in the figure: {}",
        match poses {
            0 => "it has no measured poses (no measurements)".to_string(),
            1 => "its measurements have pose 0 only".to_string(),
            _ => format!("its measurements have poses 0 to {}", poses - 1),
        }
    )]
    NoSuchPose {
        pose: usize,
        /// How many poses the figure has (0 to `poses - 1`).
        poses: usize,
    },
    #[error("the camera's eye is at its target ({}, {}, {}): it looks in no direction", point[0], point[1], point[2])]
    CameraAtTarget { point: [f32; 3] },
    #[error(
        "the camera is not finite (eye {eye:?}, target {target:?}, field of view {fov_y_deg} deg): nothing can be drawn from it"
    )]
    CameraNotFinite {
        eye: [f32; 3],
        target: [f32; 3],
        fov_y_deg: f32,
    },
}

/// Something a figure could not draw; it is drawn without it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Warning {
    #[error(
        "link '{link}': mesh '{filename}' not drawn ({reason}); a 50 mm placeholder box stands in"
    )]
    MeshNotDrawn {
        link: String,
        filename: String,
        reason: MeshError,
    },
    #[error(
        "link '{link}': mesh '{filename}': {empty} of its {parts} parts have no triangles and are not drawn"
    )]
    MeshPartsEmpty {
        link: String,
        filename: String,
        empty: usize,
        parts: usize,
    },
    #[error(
        "link '{link}': mesh '{filename}': its binary STL header claims {claimed} triangles but the file holds {held}; \
         the {held} are drawn (is the file truncated or damaged? export it again)"
    )]
    StlCountMismatch {
        link: String,
        filename: String,
        claimed: u32,
        held: u64,
    },
    #[error(
        "link '{link}': mesh '{filename}': its material file was not read ({reason}); the mesh is drawn without it"
    )]
    MeshMaterialNotRead {
        link: String,
        filename: String,
        reason: String,
    },
    #[error(
        "link '{link}': its visual spans {size_m:.3e} m and leaves the {reach_m:.0} m box around the robot's links: \
         the figure is framed without it (is its mesh scale right?)"
    )]
    VisualOutlier {
        link: String,
        size_m: f32,
        reach_m: f32,
    },
    #[error(
        "the report of {measurements} has no base_to_measurement (it was solved without the nominal model): its axes and markers are not drawn"
    )]
    NoBaseFit { measurements: String },
    #[error("the ghost of the calibrated robot is not drawn: {reason}")]
    GhostNotDrawn { reason: String },
}

impl Warning {
    /// The one layer a warning is about, if it is about one: it matters only where that layer
    /// is shown (the ghost, hidden by default, must not warn a figure without it).
    pub fn layer(&self) -> Option<Layer> {
        match self {
            Warning::GhostNotDrawn { .. } => Some(Layer::Ghost),
            _ => None,
        }
    }
}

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

/// Millimetres (f64) to metres (f32), the scene's unit.
fn mm_to_m(v: &Vector3<f64>) -> Vec3 {
    Vec3::new(v.x as f32, v.y as f32, v.z as f32) * 1e-3
}

/// A rigid transform in millimetres as a scene transform in metres.
fn to_mat4(pose: &Isometry3<f64>) -> Mat4 {
    let t = mm_to_m(&pose.translation.vector);
    let q = pose.rotation;
    Mat4::from_rotation_translation(
        Quat::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32),
        t,
    )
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
    let Some(measurement_from_base) = report
        .nominal
        .as_ref()
        .and_then(|n| n.measurement_from_base_isometry())
    else {
        warnings.push(Warning::NoBaseFit {
            measurements: report.measurements.clone(),
        });
        return (scene, warnings);
    };
    let base_from_measurement = measurement_from_base.inverse();
    axes::add_calibrated(
        &mut scene,
        model,
        report,
        &base_from_measurement,
        &nominal_axes,
        q,
        inputs.exaggerate,
    );
    if let Some(m) = inputs.measurements {
        markers::add_markers(&mut scene, m, &base_from_measurement);
    }
    if let Some(cube) = inputs.cube {
        warnings.extend(frame::add_cube(&mut scene, cube, &base_from_measurement));
    }
    (scene, warnings)
}

/// The bundled calibration cube.
pub fn bundled_cube() -> Option<urdf_rs::Robot> {
    urdf_rs::read_from_string(CALIBRATION_CUBE_URDF).ok()
}
