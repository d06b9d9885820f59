//! The demo: the paper's experiment simulated on the AID 810 whose wrist is its Table 2 robot,
//! solved by every estimator, set beside the paper's Tables 1 and 2 and the truth.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use crate::calibrate::{CalibrationOptions, Method, calibrate, home_configuration};
use crate::dh::{DhRow, wrap_deg};
use crate::export::calibrated_urdf_from_report;
use crate::model::RobotModel;
use crate::montecarlo::measurements_from_rows;
use crate::output::OwnedFolder;
use crate::report::{DhReport, Report, cell};
use crate::simulate::{
    Camera, Disturbances, Protocol, aid810_table2, paper_base_pose, simulate, t_bracket, to_csv,
};

/// The record of what the demo wrote into its folder, so that it overwrites only its own files.
const MANIFEST: &str = ".axiscal-demo";

/// The paper's Table 2 (calibrated), as printed: joint, then a, b, alpha; `None` for its
/// asterisks.
pub const PAPER_TABLE_2: [(u32, [Option<f64>; 3]); 3] = [
    (3, [None, None, Some(89.6)]),
    (4, [Some(5.9), Some(962.1), Some(93.7)]),
    (5, [Some(9.3), Some(97.3), Some(93.2)]),
];

/// A DH parameter of a report row and its standard deviation.
type Parameter = fn(&DhReport) -> (Option<f64>, Option<f64>);

/// What the demo made.
pub struct DemoOutput {
    pub text: String,
    pub files: Vec<PathBuf>,
}

/// Runs the demo into `folder`.
pub fn run_demo(model: &RobotModel, folder: &Path, seed: u64, force: bool) -> Result<DemoOutput> {
    let names = [
        "measurements.csv",
        "report.json",
        "report_kabsch.json",
        "report_paper.json",
        "calibrated.urdf",
        "arm.png",
        "wrist.png",
        "markers.png",
    ];
    let names: Vec<String> = names.iter().map(|n| n.to_string()).collect();
    let mut out = OwnedFolder::open(folder, MANIFEST, &names, force)?;
    let robot = aid810_table2();
    let base = paper_base_pose();
    let markers = t_bracket();
    let protocol = Protocol::paper_wrist();
    let camera = Camera {
        sigma_mm: 0.3,
        samples: 50,
    };
    let rows = simulate(
        &robot,
        &base,
        &markers,
        &protocol,
        &camera,
        &Disturbances::default(),
        seed,
    );
    let mut measurements = measurements_from_rows(&rows, &markers);
    let csv_path = folder.join("measurements.csv");
    measurements.source = csv_path.clone();
    let names_only: Vec<String> = markers.iter().map(|(n, _)| n.clone()).collect();
    let comment = format!(
        "axiscal demo (seed {seed}): the paper's experiment on the Motoman AID 810 of its Table 2.\n\
         T-bracket with 5 LEDs, joints 3-6 turned 6 x 10 deg, sigma 0.3 mm, 50 samples per pose."
    );
    let csv = to_csv(&rows, &names_only, &comment, Some(4));

    let options = CalibrationOptions::default();
    let reports: Vec<(Method, Report)> = [Method::Ml, Method::Kabsch, Method::Paper]
        .into_iter()
        .map(|m| calibrate(&measurements, m, Some(model), &options).map(|r| (m, r)))
        .collect::<Result<_>>()?;
    let urdf = calibrated_urdf_from_report(model, &reports[0].1)?;
    let figures = demo_figures(model, &reports[0].1, &measurements)?;

    // Write everything only once all of it has been computed.
    out.write("measurements.csv", csv.as_bytes())?;
    for ((method, report), name) in reports.iter().zip(&names[1..4]) {
        let json = serde_json::to_string_pretty(report)
            .with_context(|| format!("cannot encode the {} report", method.name()))?;
        out.write(name, json.as_bytes())?;
    }
    out.write("calibrated.urdf", urdf.as_bytes())?;
    for (name, png) in &figures {
        out.write(name, png)?;
    }
    let files = out.finish()?;

    let truth = crate::dh::dh_from_axes(
        &robot.axes(&base, &home_configuration(&measurements, Some(model), &[])),
        None,
        None,
        &[],
        &crate::dh::DhOptions::default(),
    );
    let mut text = format!(
        "axiscal demo: the paper's experiment simulated on the Motoman AID 810 whose wrist is its Table 2 robot\n\
         (T-bracket with 5 LEDs, joints 3-6 turned 6 x 10 deg, camera noise 0.3 mm, 50 samples per pose, seed {seed}),\n\
         solved by every estimator. The full ml report is in report.json; `axiscal solve` prints it.\n"
    );
    text.push_str(&comparison(&reports, &truth));
    Ok(DemoOutput { text, files })
}

/// The side-by-side table: Table 1, Table 2, the truth, then every estimator with its standard
/// deviation and its error against the truth.
fn comparison(reports: &[(Method, Report)], truth: &[DhRow]) -> String {
    let mut out = String::new();
    let nominal = reports[0]
        .1
        .nominal
        .as_ref()
        .map(|n| n.dh.clone())
        .unwrap_or_default();
    let _ = writeln!(
        out,
        "\nThe paper's tables beside axiscal (estimate +- 1 sigma as reported [error against the simulated truth])"
    );
    let parameters: [(&str, Parameter, usize); 3] = [
        ("a mm", |r| (r.a_mm, r.a_std_mm), 0),
        ("b mm", |r| (r.b_mm, r.b_std_mm), 1),
        ("alpha deg", |r| (r.alpha_deg, r.alpha_std_deg), 2),
    ];
    for (joint, table2) in PAPER_TABLE_2 {
        let _ = writeln!(out, "  joint {joint}");
        for (name, get, index) in &parameters {
            let nominal_value = nominal
                .iter()
                .find(|r| r.joint == joint)
                .and_then(|r| get(r).0);
            let truth_row = truth.iter().find(|r| r.joint == joint);
            let truth_value = truth_row.and_then(|r| [r.a_mm, r.b_mm, r.alpha_deg][*index]);
            let mut line = format!(
                "    {name:>9}: Table 1 {:>7}  Table 2 {:>7}  truth {:>8}",
                cell(nominal_value, 1),
                cell(table2[*index], 1),
                cell(truth_value, 2)
            );
            for (method, report) in reports {
                let row = report.dh.iter().find(|r| r.joint == joint);
                let (value, std) = row.map(get).unwrap_or((None, None));
                let error = value
                    .zip(truth_value)
                    .map(|(v, t)| if *index == 2 { wrap_deg(v - t) } else { v - t });
                let estimate = match (value, std, error) {
                    (Some(v), Some(s), Some(e)) => format!("{v:>8.2} +-{s:<5.2} [{e:>+6.2}]"),
                    (Some(v), _, _) => format!("{v:>8.2}"),
                    _ => format!("{:>8}", "*"),
                };
                let _ = write!(line, " | {:<6} {estimate:<27}", method.name());
            }
            let _ = writeln!(out, "{}", line.trim_end());
        }
    }
    out
}

/// The demo's figures, drawn offscreen: the whole arm with both axis sets, a wrist close-up with
/// the deviations exaggerated ten times, and the marker arcs inside the calibration cube.
pub fn demo_figures(
    model: &RobotModel,
    report: &Report,
    measurements: &crate::measurements::Measurements,
) -> Result<Vec<(&'static str, Vec<u8>)>> {
    use crate::figure::{FigureInputs, View, build, bundled_cube, frame_camera};
    use crate::scene::Layer;
    let renderer = crate::render::Renderer::new()?;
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
    let all = Layer::ALL;
    let mut figures = Vec::new();
    let mut arm = scene_for(1.0);
    arm.title = Some("Motoman AID 810: nominal and calibrated joint axes".to_string());
    let camera = frame_camera(&arm, View::Iso, &all, 35.0, 16.0 / 9.0);
    figures.push((
        "arm.png",
        renderer.render(&arm, &camera, 1600, 900)?.to_png()?,
    ));
    let mut wrist = scene_for(10.0);
    wrist.title =
        Some("The wrist: deviations from the nominal axes exaggerated ten times".to_string());
    let camera = frame_camera(&wrist, View::Wrist, &all, 35.0, 16.0 / 9.0);
    figures.push((
        "wrist.png",
        renderer.render(&wrist, &camera, 1600, 900)?.to_png()?,
    ));
    let layers = [Layer::Markers, Layer::Cube, Layer::Calibrated];
    let mut markers = scene_for(1.0).filtered(&layers);
    markers.title =
        Some("The T-bracket's markers, pose by pose, in the calibration cube".to_string());
    let camera = frame_camera(
        &markers,
        View::Iso,
        &[Layer::Markers, Layer::Cube],
        35.0,
        16.0 / 9.0,
    );
    figures.push((
        "markers.png",
        renderer.render(&markers, &camera, 1600, 900)?.to_png()?,
    ));
    Ok(figures)
}
