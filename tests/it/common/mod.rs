//! Helpers the behaviour tests share: the binary, the repository's files, the demo's
//! calibration and one lavapipe device. The benchmarks include this module too and use a part
//! of it, so parts unused by one of them are not dead code.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
#[cfg(feature = "cli")]
use std::process::{Command, Output};

use std::sync::OnceLock;

use axiscal::calibration::report::Report;
use axiscal::calibration::{CalibrationOptions, Method, calibrate};
use axiscal::experiment::montecarlo::Scenario;
use axiscal::experiment::paper;
use axiscal::experiment::simulate::{Noise, Protocol};
use axiscal::io::measurements::{Measurements, read_measurements};
use axiscal::robot::{RobotModel, load_urdf};
use nalgebra::Vector3;

/// A file of the repository, by its path from the root.
pub fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// A file of the project's shared data (`../shared/data/` beside the repository: third-party
/// recordings and calibration sets, never copied into the repository), or `None` where that
/// folder is absent, as in a user's own clone. A test that gets `None` says so in one line
/// (see [`shared_data_or_skip`]) and passes without checking.
pub fn shared_data(path: &str) -> Option<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    root.is_dir().then(|| root.join(path))
}

/// [`shared_data`], printing the one line that says the test checks nothing where the shared
/// data are absent.
pub fn shared_data_or_skip(path: &str) -> Option<PathBuf> {
    let found = shared_data(path);
    if found.is_none() {
        eprintln!(
            "../shared/data is absent (a clone without the project's shared data): not checked"
        );
    }
    found
}

/// The Python interpreter of the outside tools (`.ci/python-tools.txt`: ROS's xacro, ezc3d,
/// c3d) that `.ci/setup` installs into `target/python-tools`. Panics with the command that
/// installs them where they are missing: the README's test command runs it first.
pub fn python_tools() -> PathBuf {
    let python = repo("target/python-tools/bin/python");
    assert!(
        python.is_file(),
        "{} is missing: run `bash .ci/setup` (the README's test command does) to install the \
         Python tools of .ci/python-tools.txt",
        python.display()
    );
    python
}

/// Runs the axiscal binary with `args` in the repository root; its output whatever its exit
/// status, for the test to judge. The binary is built with the `cli` feature only.
#[cfg(feature = "cli")]
pub fn axiscal(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_axiscal"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the binary runs")
}

/// Runs the axiscal binary as [`axiscal`] does and asserts that it succeeded, showing its
/// arguments and stderr where it did not.
#[cfg(feature = "cli")]
pub fn ok(args: &[&str]) -> Output {
    let out = axiscal(args);
    assert!(
        out.status.success(),
        "axiscal {args:?}: {}",
        text(&out.stderr)
    );
    out
}

/// Output bytes as text, lossy: a message that is not UTF-8 still shows in an assertion.
pub fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The names of `model`'s chain joints, base to tip.
pub fn joint_names(model: &RobotModel) -> Vec<&str> {
    model
        .chain
        .joints()
        .iter()
        .map(|j| j.name.as_str())
        .collect()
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

/// The demo's calibration: the bundled AID 810, the bundled measurements and their ml
/// calibration, computed once a process and shared by every test that needs it.
pub struct Demo {
    pub model: RobotModel,
    pub report: Report,
    pub measurements: Measurements,
    /// The bundled calibration cube the demo's figure shows.
    #[cfg(feature = "render")]
    pub cube: urdf_rs::Robot,
}

pub fn demo() -> &'static Demo {
    static DEMO: OnceLock<Demo> = OnceLock::new();
    DEMO.get_or_init(|| {
        let model = load_urdf(&repo("models/motoman_aid810.urdf")).expect("model");
        let measurements = read_measurements(&bundled_csv()).expect("data");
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
            #[cfg(feature = "render")]
            cube: axiscal::figure::bundled_cube().expect("the bundled cube"),
        }
    })
}

#[cfg(feature = "render")]
#[allow(unused_imports)]
pub use figures::*;

#[cfg(feature = "render")]
mod figures {
    use std::sync::OnceLock;

    use axiscal::figure::meshes::MeshLibrary;
    use axiscal::figure::scene::Scene;
    use axiscal::figure::{FigureInputs, Warning, build};
    use axiscal::render::Renderer;
    use axiscal::robot::RobotModel;

    use super::Demo;

    /// One lavapipe device per test process, shared by every in-process test that draws (they
    /// may run in parallel).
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

/// An axis-aligned box in an SVG's pixels: left, top, right, bottom.
#[derive(Clone, Copy, Debug)]
pub struct SvgBox(pub f64, pub f64, pub f64, pub f64);

impl SvgBox {
    /// Whether the two boxes share more than an edge.
    pub fn overlaps(&self, other: &SvgBox) -> bool {
        self.0 < other.2 && other.0 < self.2 && self.1 < other.3 && other.1 < self.3
    }

    /// Whether `other` lies wholly inside this box.
    pub fn holds(&self, other: &SvgBox) -> bool {
        self.0 <= other.0 && other.2 <= self.2 && self.1 <= other.1 && other.3 <= self.3
    }
}

/// The box an element of a plotters SVG covers: a rect's, a polyline's points' (widened by half
/// its stroke) or a circle's; None for any other element.
pub fn svg_box(node: roxmltree::Node) -> Option<SvgBox> {
    let number = |name: &str| node.attribute(name).and_then(|v| v.parse::<f64>().ok());
    match node.tag_name().name() {
        "rect" => {
            let (x, y) = (number("x")?, number("y")?);
            Some(SvgBox(x, y, x + number("width")?, y + number("height")?))
        }
        "circle" => {
            let (x, y, r) = (number("cx")?, number("cy")?, number("r")?);
            Some(SvgBox(x - r, y - r, x + r, y + r))
        }
        "polyline" => {
            let half = number("stroke-width").unwrap_or(1.0) / 2.0;
            let points: Vec<(f64, f64)> = node
                .attribute("points")?
                .split_whitespace()
                .filter_map(|p| {
                    let (x, y) = p.split_once(',')?;
                    Some((x.parse().ok()?, y.parse().ok()?))
                })
                .collect();
            let fold = |f: fn(f64, f64) -> f64, start: f64, pick: fn(&(f64, f64)) -> f64| {
                points.iter().map(pick).fold(start, f)
            };
            Some(SvgBox(
                fold(f64::min, f64::INFINITY, |p| p.0) - half,
                fold(f64::min, f64::INFINITY, |p| p.1) - half,
                fold(f64::max, f64::NEG_INFINITY, |p| p.0) + half,
                fold(f64::max, f64::NEG_INFINITY, |p| p.1) + half,
            ))
        }
        _ => None,
    }
}

/// The frame of a plot's legend (`present::plots::LEGEND_FRAME`'s colour), with its index
/// among the SVG's descendants.
#[cfg(feature = "plots")]
pub fn legend_frame(doc: &roxmltree::Document) -> (usize, SvgBox) {
    let [r, g, b] = axiscal::present::plots::LEGEND_FRAME;
    let colour = format!("#{r:02X}{g:02X}{b:02X}");
    let frames: Vec<_> = doc
        .descendants()
        .enumerate()
        .filter(|(_, n)| n.has_tag_name("rect") && n.attribute("stroke") == Some(colour.as_str()))
        .collect();
    assert_eq!(frames.len(), 1, "one legend frame");
    let (index, node) = frames[0];
    (index, svg_box(node).expect("the frame is a rect"))
}
