//! The demo: the paper's experiment simulated on the AID 810 whose wrist is its Table 2 robot,
//! solved by every estimator, set beside the paper's Tables 1 and 2 and the truth, and the ml
//! calibration validated at random configurations against the nominal model.

use std::path::Path;

use super::ExperimentError;
use super::montecarlo::Scenario;
use super::paper;
use super::simulate::{measurements_from_rows, to_csv};
use super::validation_poses::{ValidationPlan, validation_csv};
use crate::calibration::accuracy::{Validation, validate};
use crate::calibration::report::Report;
use crate::calibration::{
    CalibrationOptions, Method, calibrate, calibrated_urdf, home_configuration,
};
use crate::geometry::Line;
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

/// What the demo made, before anything is written.
pub struct Demo {
    /// The measurements, as if read from `measurements.csv` in the demo's folder.
    pub measurements: Measurements,
    /// One report per estimator, ml first.
    pub reports: Vec<(Method, Report)>,
    /// [`FILES`] with their contents.
    pub files: Vec<(String, Vec<u8>)>,
    /// The simulated robot's true DH rows, in the measurement frame.
    pub truth: Vec<DhRow>,
    /// The seed the camera noise was drawn with.
    pub seed: u64,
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
        .map(|(j, l)| (j, l.transformed(&scenario.base_to_measurement)))
        .collect();
    let truth = dh_from_axes(&true_axes, None, None, &[], &DhOptions::default());
    Ok(Demo {
        measurements,
        reports,
        files,
        truth,
        seed,
        validation,
    })
}
