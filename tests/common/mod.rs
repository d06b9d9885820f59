//! Helpers the behaviour tests share. Each test binary includes this module and uses a part
//! of it, so parts unused by one binary are not dead code.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use axiscal::experiment::montecarlo::Scenario;
use axiscal::experiment::paper;
use axiscal::experiment::simulate::{Noise, Protocol};
use axiscal::io::measurements::Measurements;
use nalgebra::Vector3;

/// A file of the repository, by its path from the root.
pub fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// Runs the axiscal binary with `args` in the repository root; its output whatever its exit
/// status, for the test to judge.
pub fn axiscal(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_axiscal"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the binary runs")
}

/// Output bytes as text, lossy: a message that is not UTF-8 still shows in an assertion.
pub fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The bundled measurements of the paper's experiment.
pub fn bundled_csv() -> PathBuf {
    repo("tests/data/aid810_wrist.csv")
}

/// Markers named L1, L2, ... at `points` (flange frame, mm).
pub fn markers(points: &[[f64; 3]]) -> Vec<(String, Vector3<f64>)> {
    points
        .iter()
        .enumerate()
        .map(|(i, p)| (format!("L{}", i + 1), Vector3::from(*p)))
        .collect()
}

/// The paper's protocol on `joints` only.
pub fn protocol(joints: &[u32]) -> Protocol {
    Protocol {
        joints: joints.to_vec(),
        ..paper::protocol()
    }
}

/// The paper's experiment with other markers, protocol and noise (one sample per pose),
/// measured for `seed`.
pub fn measure(
    markers: &[(String, Vector3<f64>)],
    protocol: &Protocol,
    sigma_mm: f64,
    seed: u64,
) -> Measurements {
    Scenario {
        markers: markers.to_vec(),
        protocol: protocol.clone(),
        noise: Noise {
            sigma_mm,
            samples: 1,
        },
        ..Scenario::paper()
    }
    .measure(seed)
}

#[cfg(feature = "render")]
#[allow(unused_imports)]
pub use figures::*;

#[cfg(feature = "render")]
mod figures {
    use std::sync::OnceLock;

    use axiscal::calibration::report::Report;
    use axiscal::calibration::{CalibrationOptions, Method, calibrate};
    use axiscal::figure::meshes::MeshLibrary;
    use axiscal::figure::scene::Scene;
    use axiscal::figure::{FigureInputs, Warning, build, bundled_cube};
    use axiscal::io::measurements::{Measurements, read_measurements};
    use axiscal::render::Renderer;
    use axiscal::robot::{RobotModel, load_urdf};

    /// One device per test process, shared by every test (they may run in parallel).
    pub fn renderer() -> &'static Renderer {
        static RENDERER: OnceLock<Renderer> = OnceLock::new();
        RENDERER.get_or_init(|| {
            Renderer::new().expect("a Vulkan adapter (install mesa-vulkan-drivers)")
        })
    }

    /// The figure of `model` alone (no report, measurements or cube) at `q_deg`, its mesh
    /// visuals loaded from `meshes`, with its warnings: the mesh tests' fixture robots.
    pub fn mesh_figure(
        model: &RobotModel,
        meshes: &MeshLibrary,
        q_deg: &[f64],
    ) -> (Scene, Vec<Warning>) {
        build(&FigureInputs {
            model,
            report: None,
            measurements: None,
            cube: None,
            meshes: Some(meshes),
            q_deg: q_deg.to_vec(),
            exaggerate: 1.0,
        })
    }

    /// The demo's figure: the bundled AID 810, the bundled measurements and their ml
    /// calibration, computed once a process.
    pub struct Demo {
        pub model: RobotModel,
        pub report: Report,
        pub measurements: Measurements,
        pub cube: urdf_rs::Robot,
    }

    pub fn demo() -> &'static Demo {
        static DEMO: OnceLock<Demo> = OnceLock::new();
        DEMO.get_or_init(|| {
            let model = load_urdf(&super::repo("models/motoman_aid810.urdf")).expect("model");
            let measurements = read_measurements(&super::bundled_csv()).expect("data");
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
}
