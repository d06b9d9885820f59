//! The demo: the paper's experiment simulated on the AID 810 whose wrist is its Table 2 robot,
//! solved by every estimator, set beside the paper's Tables 1 and 2 and the truth, and the ml
//! calibration validated at random configurations against the nominal model.

use std::fmt::Write as _;
use std::path::Path;

use super::ExperimentError;
use super::montecarlo::Scenario;
use super::paper;
use super::simulate::{measurements_from_rows, to_csv};
use super::validation::{ValidationPlan, validation_csv};
use crate::calibration::report::{DhReport, Report};
use crate::calibration::text::cell;
use crate::calibration::validation::{Validation, validate, validation_text};
use crate::calibration::{
    CalibrationOptions, Method, calibrate, calibrated_urdf, home_configuration,
};
use crate::geometry::{Line, wrap_deg};
use crate::io::measurements::{Measurements, parse_validation};
use crate::robot::RobotModel;
use crate::robot::dh::{DhOptions, DhRow, dh_from_axes};

/// The record of what the demo wrote into its folder, so that it overwrites only its own files.
pub const MANIFEST: &str = ".axiscal-demo";

/// The files of the demo's data and results, besides its figures.
pub const FILES: [&str; 7] = [
    "measurements.csv",
    "report.json",
    "report_kabsch.json",
    "report_paper.json",
    "calibrated.urdf",
    "validation.csv",
    "validation.json",
];

/// The demo's validation: this many random configurations of the measured joints, each
/// measured this many times (ISO 9283 repeatability).
const VALIDATION_POSES: usize = 20;
const VALIDATION_REPEATS: usize = 3;

/// The paper's Table 2 (calibrated), as printed: joint, then a, b, alpha; `None` for its
/// asterisks. It gives no theta.
pub const PAPER_TABLE_2: [(u32, [Option<f64>; 3]); 3] = [
    (3, [None, None, Some(89.6)]),
    (4, [Some(5.9), Some(962.1), Some(93.7)]),
    (5, [Some(9.3), Some(97.3), Some(93.2)]),
];

/// A DH parameter of a report row and its standard deviation.
type Parameter = fn(&DhReport) -> (Option<f64>, Option<f64>);

/// What the demo made, before anything is written.
pub struct Demo {
    /// The measurements, as if read from `measurements.csv` in the demo's folder.
    pub measurements: Measurements,
    /// One report per estimator, ml first.
    pub reports: Vec<(Method, Report)>,
    /// [`FILES`] with their contents.
    pub files: Vec<(String, Vec<u8>)>,
    /// The comparison with the paper's tables, and the validation's before/after table, for
    /// people.
    pub text: String,
    /// The ml report's validation at random configurations.
    pub validation: Validation,
}

/// Runs the paper's experiment on the Table 2 robot with `seed` and solves it with every
/// estimator against the nominal `model`; `folder` is where its files will be.
pub fn run(model: &RobotModel, folder: &Path, seed: u64) -> Result<Demo, ExperimentError> {
    let scenario = Scenario {
        noise: paper::noise(paper::SAMPLES),
        ..Scenario::paper()
    };
    let rows = scenario.simulate(seed);
    let mut measurements = measurements_from_rows(&rows, &scenario.markers);
    measurements.source = folder.join("measurements.csv");
    let names_only: Vec<String> = scenario.markers.iter().map(|(n, _)| n.clone()).collect();
    let comment = format!(
        "axiscal demo (seed {seed}): the paper's experiment on the Motoman AID 810 of its Table 2.\n\
         T-bracket with 5 LEDs, joints 3-6 turned 6 x 10 deg, sigma 0.3 mm, 50 samples per pose."
    );
    let csv = to_csv(&rows, &names_only, &comment, Some(4));

    let options = CalibrationOptions::default();
    let order = [Method::Ml, Method::Kabsch, Method::Paper];
    let reports: Vec<(Method, Report)> = order
        .into_iter()
        .map(|m| calibrate(&measurements, m, Some(model), &options).map(|r| (m, r)))
        .collect::<Result<_, _>>()?;
    let urdf = calibrated_urdf(model, &reports[0].1)?;
    let mut files = vec![("measurements.csv".to_string(), csv.into_bytes())];
    for ((_, report), name) in reports.iter().zip(&FILES[1..4]) {
        files.push((name.to_string(), serde_json::to_vec_pretty(report)?));
    }
    files.push(("calibrated.urdf".to_string(), urdf.into_bytes()));
    let plan = ValidationPlan {
        joints: scenario.protocol.joints.clone(),
        home_deg: scenario.protocol.home_deg.clone(),
        limits_deg: model.limits_deg(),
        count: VALIDATION_POSES,
        repeats: VALIDATION_REPEATS,
        gain_error: 0.0,
    };
    let validation_rows = scenario.simulate_validation(&plan, seed);
    let validation_text_csv = validation_csv(
        &validation_rows,
        &names_only,
        &format!(
            "axiscal demo (seed {seed}): {VALIDATION_POSES} random configurations of joints 3-6 within the model's limits, each measured {VALIDATION_REPEATS} times."
        ),
        4,
    );
    let data = parse_validation(
        validation_text_csv.as_bytes(),
        &folder.join("validation.csv"),
    )?;
    let validation = validate(
        &reports[0].1,
        model,
        &data,
        &folder.join("report.json").display().to_string(),
    )?;
    files.push((
        "validation.csv".to_string(),
        validation_text_csv.into_bytes(),
    ));
    files.push((
        "validation.json".to_string(),
        serde_json::to_vec_pretty(&validation)?,
    ));

    let home = home_configuration(&measurements, Some(model), &[]);
    let true_axes: Vec<(u32, Line)> = scenario
        .robot
        .chain
        .axes(&home)
        .into_iter()
        .map(|(j, l)| (j, l.transformed(&scenario.measurement_from_base)))
        .collect();
    let truth = dh_from_axes(&true_axes, None, None, &[], &DhOptions::default());
    let mut text = format!(
        "axiscal demo: the paper's experiment simulated on the Motoman AID 810 whose wrist is its Table 2 robot\n\
         (T-bracket with 5 LEDs, joints 3-6 turned 6 x 10 deg, camera noise 0.3 mm, 50 samples per pose, seed {seed}),\n\
         solved by every estimator. The full ml report is in report.json; `axiscal solve` prints it.\n"
    );
    text.push_str(&comparison(&reports, &truth));
    text.push('\n');
    text.push_str(&validation_text(&validation, false));
    Ok(Demo {
        measurements,
        reports,
        files,
        text,
        validation,
    })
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
    let parameters: [(&str, Parameter, usize); 4] = [
        ("a mm", |r| (r.a_mm, r.a_std_mm), 0),
        ("b mm", |r| (r.b_mm, r.b_std_mm), 1),
        ("alpha deg", |r| (r.alpha_deg, r.alpha_std_deg), 2),
        ("theta deg", |r| (r.theta_deg, r.theta_std_deg), 3),
    ];
    for (joint, table2) in PAPER_TABLE_2 {
        let _ = writeln!(out, "  joint {joint}");
        for (name, get, index) in &parameters {
            let nominal_value = nominal
                .iter()
                .find(|r| r.joint == joint)
                .and_then(|r| get(r).0);
            let truth_row = truth.iter().find(|r| r.joint == joint);
            let truth_value =
                truth_row.and_then(|r| [r.a_mm, r.b_mm, r.alpha_deg, r.theta_deg][*index]);
            let mut line = format!(
                "    {name:>9}: Table 1 {:>7}  Table 2 {:>7}  truth {:>8}",
                cell(nominal_value, 1),
                cell(table2.get(*index).copied().flatten(), 1),
                cell(truth_value, 2)
            );
            for (method, report) in reports {
                let row = report.dh.iter().find(|r| r.joint == joint);
                let (value, std) = row.map(get).unwrap_or((None, None));
                let error = value
                    .zip(truth_value)
                    .map(|(v, t)| if *index >= 2 { wrap_deg(v - t) } else { v - t });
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
