//! The demo's figure, shared by the tests that draw it and by the render benchmark: the
//! bundled AID 810, the bundled measurements and their ml calibration, computed once a process.

use std::path::Path;
use std::sync::OnceLock;

use axiscal::calibrate::{CalibrationOptions, Method, calibrate};
use axiscal::figure::{FigureInputs, build, bundled_cube};
use axiscal::measurements::{Measurements, read_measurements};
use axiscal::model::{RobotModel, load_urdf};
use axiscal::report::Report;
use axiscal::scene::Scene;

pub struct Demo {
    pub model: RobotModel,
    pub report: Report,
    pub measurements: Measurements,
    pub cube: urdf_rs::Robot,
}

pub fn demo() -> &'static Demo {
    static DEMO: OnceLock<Demo> = OnceLock::new();
    DEMO.get_or_init(|| {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let model = load_urdf(&root.join("models/motoman_aid810.urdf")).expect("model");
        let measurements =
            read_measurements(&root.join("tests/data/aid810_wrist.csv")).expect("data");
        let report = calibrate(
            &measurements,
            Method::Ml,
            Some(&model),
            &CalibrationOptions::default(),
        )
        .expect("solves");
        Demo {
            model,
            report,
            measurements,
            cube: bundled_cube().expect("the bundled cube"),
        }
    })
}

impl Demo {
    /// The whole figure at the measured configuration, deviations scaled by `exaggerate`.
    pub fn scene(&self, exaggerate: f64) -> Scene {
        build(&FigureInputs {
            model: &self.model,
            report: Some(&self.report),
            measurements: Some(&self.measurements),
            cube: Some(&self.cube),
            meshes: None,
            q_deg: self.report.home_deg().to_vec(),
            exaggerate,
        })
        .0
    }
}
