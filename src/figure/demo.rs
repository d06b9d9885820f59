//! The demo's figures: the whole arm with both axis sets, a wrist close-up with the deviations
//! exaggerated ten times (the axes and the calibrated robot's translucent ghost), and the
//! marker arcs inside the calibration cube.

use super::framing::{View, frame_camera};
use super::ghost::add_ghost;
use super::scene::{Camera, Layer, Scene};
use super::{FigureInputs, build, bundled_cube};
use crate::calibration::report::Report;
use crate::io::measurements::Measurements;
use crate::robot::RobotModel;

/// The files the demo's figures are written to.
pub const FIGURES: [&str; 3] = ["arm.png", "wrist.png", "markers.png"];
/// Their size in pixels.
pub const SIZE: (u32, u32) = (1600, 900);

/// One figure: what it shows and from where.
pub struct Figure {
    pub name: &'static str,
    pub scene: Scene,
    pub camera: Camera,
}

/// The demo's three figures of `report` and its `measurements` on the nominal `model`.
pub fn figures(model: &RobotModel, report: &Report, measurements: &Measurements) -> Vec<Figure> {
    let cube = bundled_cube();
    let home = report.home_deg().to_vec();
    let scene_for = |exaggerate: f64| {
        build(&FigureInputs {
            model,
            report: Some(report),
            measurements: Some(measurements),
            cube: cube.as_ref(),
            meshes: None,
            q_deg: home.clone(),
            exaggerate,
        })
        .0
    };
    let aspect = SIZE.0 as f32 / SIZE.1 as f32;
    let all = Layer::ALL;
    let mut arm = scene_for(1.0);
    arm.title = Some("Motoman AID 810: nominal and calibrated joint axes".to_string());
    let arm_camera = frame_camera(&arm, View::Iso, &all, 35.0, aspect);
    let mut wrist = scene_for(10.0);
    // Its warnings are the figure's own (a ghost is refused only past a 45 deg tilt).
    let _ = add_ghost(&mut wrist, model, report, None, &home, 10.0);
    wrist.title = Some(
        "The wrist: deviations from the nominal axes, and the calibrated robot (translucent), exaggerated ten times"
            .to_string(),
    );
    let wrist_camera = frame_camera(&wrist, View::Wrist, &all, 35.0, aspect);
    let mut markers = scene_for(1.0).filtered(&[
        Layer::Markers,
        Layer::Cube,
        Layer::Calibrated,
        Layer::Labels,
    ]);
    markers.title =
        Some("The T-bracket's markers, pose by pose, in the calibration cube".to_string());
    let markers_camera = frame_camera(
        &markers,
        View::Iso,
        &[Layer::Markers, Layer::Cube],
        35.0,
        aspect,
    );
    vec![
        Figure {
            name: FIGURES[0],
            scene: arm,
            camera: arm_camera,
        },
        Figure {
            name: FIGURES[1],
            scene: wrist,
            camera: wrist_camera,
        },
        Figure {
            name: FIGURES[2],
            scene: markers,
            camera: markers_camera,
        },
    ]
}
