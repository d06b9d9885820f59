//! The calibration job: measurements -> axes -> DH table -> report, and the calibrated URDF
//! from a report. The report ([`report`]) is the JSON contract other tools read (its tables
//! and page for people are in [`crate::present`]); [`accuracy`] compares the calibrated and
//! nominal models' predictions with markers measured at general configurations.

pub mod accuracy;
pub mod chain;
pub mod compare;
pub mod format;
mod home;
pub mod report;

use nalgebra::Vector3;

use crate::geometry::{Line, UncertainLine};
use crate::io::measurements::Measurements;
use crate::robot::dh::{DhOptions, dh_from_axes, dh_with_std};
use crate::robot::{
    JointCount, RobotError, RobotModel, YamlStyle, calibrated_robot, calibrated_urdf_text,
    exported_robot, fit_base_to_measurement, kinematics_yaml,
};
use crate::solver::{MlOptions, SolveError, SolveOptions, solve_each};
use report::{
    AxisReport, BaseFitResidual, DhReport, FailedJointReport, NominalReport, Report, ReportOptions,
    dh_difference, rows_of,
};

pub use crate::solver::Method;

/// Why a calibration or its URDF could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CalibrationError {
    #[error(transparent)]
    Solve(#[from] SolveError),
    #[error(transparent)]
    Robot(#[from] RobotError),
    /// `--home-deg` with the wrong count for the model.
    #[error("the home configuration: {0}")]
    HomeCount(JointCount),
    /// A home configuration without a model that stops before a measured joint.
    #[error(
        "the home configuration has {given} joint angles, but joint {joint} was measured; it takes one angle per joint, joint 1 first"
    )]
    HomeTooShort { given: usize, joint: u32 },
    /// Measured joints beyond the model's chain: their axes could be neither compared nor
    /// placed, and would vanish from the DH table.
    #[error(
        "the measurements hold joint(s) {} that {model} does not have; its {} revolute joints, from the base, are: {}",
        joints.iter().map(u32::to_string).collect::<Vec<_>>().join(", "),
        names.len(),
        names.iter().enumerate().map(|(i, name)| format!("{} {name}", i + 1)).collect::<Vec<_>>().join(", ")
    )]
    JointsNotInModel {
        joints: Vec<u32>,
        model: String,
        names: Vec<String>,
    },
    #[error("a calibrated URDF needs the nominal model the report was solved with")]
    NoNominalModel,
    #[error(
        "a calibrated URDF needs the robot base placed in the measurement frame, which takes at least two non-parallel measured axes"
    )]
    NoBaseFit,
}

/// Everything `solve` needs besides the data.
#[derive(Debug, Clone, Default)]
pub struct CalibrationOptions {
    pub solve: SolveOptions,
    pub dh: DhOptions,
    pub ml: MlOptions,
    /// Joint angles (degrees, joint 1 first) of the home configuration; empty to read them
    /// from the reference poses.
    pub home_deg: Vec<f64>,
}

/// The configuration the measured axes were taken in: `given` when not empty, else each
/// measured joint's commanded angle in its reference pose (the protocol turns one joint from
/// home while the others stay there), else 0.
pub fn home_configuration(
    measurements: &Measurements,
    model: Option<&RobotModel>,
    given: &[f64],
) -> Vec<f64> {
    if !given.is_empty() {
        return given.to_vec();
    }
    let joints = model.map_or(0, |m| m.chain.len()).max(
        measurements
            .joints
            .iter()
            .map(|j| j.joint as usize)
            .max()
            .unwrap_or(0),
    );
    let mut home = vec![0.0; joints];
    for joint in &measurements.joints {
        if let (Some(angle), Some(slot)) = (
            joint.poses[0].commanded_deg,
            home.get_mut((joint.joint as usize).wrapping_sub(1)),
        ) {
            *slot = angle;
        }
    }
    home
}

/// Calibrates every joint in `measurements` and builds the report; with a `model`, its
/// nominal DH table and the robot base fitted into the measurement frame come with it. A
/// joint that cannot be solved is listed in `failed_joints` while the others are reported;
/// only when no joint can be solved is it an error.
///
/// ```
/// use std::path::Path;
/// use axiscal::calibration::{CalibrationOptions, Method, calibrate};
/// use axiscal::io::measurements::read_measurements;
///
/// let data = read_measurements(Path::new("tests/data/aid810_wrist.csv")).unwrap();
/// let report = calibrate(&data, Method::Kabsch, None, &CalibrationOptions::default()).unwrap();
/// let joints: Vec<u32> = report.axes.iter().map(|a| a.joint).collect();
/// assert_eq!(joints, [3, 4, 5, 6]);
/// // The paper's Table 2 gives alpha4 = 93.7 degrees.
/// let alpha4 = report.dh.iter().find(|r| r.joint == 4).unwrap().alpha_deg.unwrap();
/// assert!((alpha4 - 93.7).abs() < 0.2);
/// ```
pub fn calibrate(
    measurements: &Measurements,
    method: Method,
    model: Option<&RobotModel>,
    options: &CalibrationOptions,
) -> Result<Report, CalibrationError> {
    check_inputs(measurements, model, &options.home_deg)?;
    let (solved, chain_fit) = match method {
        Method::Chain => {
            crate::solver::chain::solve_sweeps_fitted(measurements, options.ml, &options.solve)
        }
        _ => (
            solve_each(measurements, method.estimator(options.ml), &options.solve),
            None,
        ),
    };
    let (axes, failed): (Vec<_>, Vec<_>) = solved.into_iter().partition(Result::is_ok);
    let axes: Vec<_> = axes.into_iter().filter_map(Result::ok).collect();
    let failed: Vec<SolveError> = failed.into_iter().filter_map(Result::err).collect();
    if axes.is_empty()
        && let Some(first) = failed.first()
    {
        return Err(first.clone().into());
    }
    let home_deg = home_configuration(measurements, model, &options.home_deg);
    let nominal_rows = model.map(|m| {
        dh_from_axes(
            &m.chain.axes(&home_deg),
            None,
            Some(Vector3::zeros()),
            &[],
            &options.dh,
        )
    });
    let lines: Vec<_> = axes
        .iter()
        .map(|a| (a.joint, Line::new(a.point, a.direction)))
        .collect();
    let uncertain: Option<Vec<UncertainLine>> = axes
        .iter()
        .zip(&lines)
        .map(|(a, (joint, line))| a.uncertainty.map(|u| u.covariance.on_line(*joint, *line)))
        .collect();
    let dh: Vec<DhReport> = match uncertain {
        Some(axes) => dh_with_std(&axes, nominal_rows.as_deref(), None, &options.dh)
            .iter()
            .map(|(row, std)| DhReport::from(row).with_std(std))
            .collect(),
        None => dh_from_axes(&lines, nominal_rows.as_deref(), None, &[], &options.dh)
            .iter()
            .map(DhReport::from)
            .collect(),
    };
    let nominal = model
        .zip(nominal_rows)
        .map(|(m, rows)| -> Result<NominalReport, CalibrationError> {
            let nominal_dh: Vec<DhReport> = rows.iter().map(DhReport::from).collect();
            let nominal_axes = m.chain.axes(&home_deg);
            let pairs: Vec<(u32, Line, Line)> = lines
                .iter()
                .filter_map(|(joint, measured)| {
                    let (_, nominal) = nominal_axes.iter().find(|(j, _)| j == joint)?;
                    Some((*joint, *nominal, *measured))
                })
                .collect();
            let fit = fit_base_to_measurement(&pairs)?;
            Ok(NominalReport {
                model: m.source.display().to_string(),
                home_deg: home_deg.clone(),
                difference: dh_difference(&dh, &nominal_dh),
                dh: nominal_dh,
                base_to_measurement: fit
                    .as_ref()
                    .map(|f| rows_of(&f.base_to_measurement.to_homogeneous())),
                base_fit_residuals: fit
                    .map(|f| {
                        f.residuals
                            .iter()
                            .map(|&(joint, angle_deg, distance_mm)| BaseFitResidual {
                                joint,
                                angle_deg,
                                distance_mm,
                            })
                            .collect()
                    })
                    .unwrap_or_default(),
            })
        })
        .transpose()?;
    Ok(Report {
        format: format::REPORT.name(),
        format_version: format::REPORT.version,
        method: method.name().to_string(),
        axiscal_version: env!("CARGO_PKG_VERSION").to_string(),
        measurements: measurements.source.display().to_string(),
        options: ReportOptions::new(&options.solve, &options.dh),
        axes: axes.iter().map(AxisReport::from).collect(),
        dh,
        failed_joints: failed.iter().map(FailedJointReport::from).collect(),
        home_markers: home::home_markers(measurements, &axes, &home_deg),
        nominal,
        chain: chain_fit.as_ref().map(chain::ChainReport::from),
    })
}

/// Cross-checks the measurements, the model and the home configuration before anything is
/// solved: every measured joint must be one of the model's, and a given home configuration
/// must have one angle per joint of the model (without a model, one per joint up to the
/// last measured one). A silent mismatch would put joints at 0 (a base fit off by 100 mm) or
/// drop measured axes from the DH table.
fn check_inputs(
    measurements: &Measurements,
    model: Option<&RobotModel>,
    home_deg: &[f64],
) -> Result<(), CalibrationError> {
    let last_measured = measurements
        .joints
        .iter()
        .map(|j| j.joint)
        .max()
        .unwrap_or(0);
    let Some(model) = model else {
        if !home_deg.is_empty() && home_deg.len() < last_measured as usize {
            return Err(CalibrationError::HomeTooShort {
                given: home_deg.len(),
                joint: last_measured,
            });
        }
        return Ok(());
    };
    let names: Vec<String> = model
        .chain
        .joints()
        .iter()
        .map(|j| j.name.clone())
        .collect();
    let missing: Vec<u32> = measurements
        .joints
        .iter()
        .map(|j| j.joint)
        .filter(|&j| j as usize > names.len())
        .collect();
    if !missing.is_empty() {
        return Err(CalibrationError::JointsNotInModel {
            joints: missing,
            model: model.source.display().to_string(),
            names,
        });
    }
    if !home_deg.is_empty() {
        model
            .chain
            .check_angles(home_deg)
            .map_err(CalibrationError::HomeCount)?;
    }
    Ok(())
}

/// The calibrated robot for a report made with a nominal `model`, and the joints measured.
fn calibrated(
    model: &RobotModel,
    report: &Report,
) -> Result<(urdf_rs::Robot, Vec<u32>), CalibrationError> {
    let nominal = report
        .nominal
        .as_ref()
        .ok_or(CalibrationError::NoNominalModel)?;
    let base_to_measurement = nominal
        .measurement_from_base_isometry()
        .ok_or(CalibrationError::NoBaseFit)?;
    let measured: Vec<(u32, Line)> = report
        .axes
        .iter()
        .map(|a| (a.joint, Line::new(a.point.into(), a.direction.into())))
        .collect();
    let robot = calibrated_robot(model, &nominal.home_deg, &base_to_measurement, &measured)?;
    Ok((robot, measured.iter().map(|(j, _)| *j).collect()))
}

/// Where a calibration came from, in a sentence.
fn provenance(report: &Report, joints: &[u32], model: &RobotModel) -> String {
    let joints: Vec<String> = joints.iter().map(u32::to_string).collect();
    format!(
        "Calibrated by axiscal {} (method {}) from {}: joints {} placed on their measured axes, in the base frame of {}.",
        report.axiscal_version,
        report.method,
        report.measurements,
        joints.join(", "),
        model.source.display()
    )
}

/// The calibrated URDF for a report made with a nominal `model`: its axes, home
/// configuration and `base_to_measurement`. It is the model's own text with the origins of
/// the joints that moved rewritten (see [`crate::robot::calibrated_urdf_text`]).
pub fn calibrated_urdf(model: &RobotModel, report: &Report) -> Result<String, CalibrationError> {
    let (robot, joints) = calibrated(model, report)?;
    Ok(calibrated_urdf_text(
        model,
        &robot,
        &joints,
        &provenance(report, &joints, model),
    )?)
}

/// The calibration YAML: every revolute joint's origin in the calibrated URDF (calibrated,
/// moved to stay in place, or nominal), with a header naming `report_name`, the report it
/// came from.
pub fn calibration_yaml(
    model: &RobotModel,
    report: &Report,
    style: YamlStyle,
    report_name: &str,
) -> Result<String, CalibrationError> {
    let (robot, joints) = calibrated(model, report)?;
    let header = [
        provenance(report, &joints, model),
        format!("Report: {report_name}"),
        "Joint origins in their parent link: x, y, z in metres, roll, pitch, yaw in radians, as in the calibrated URDF.".to_string(),
    ];
    let exported = exported_robot(model, &robot);
    Ok(kinematics_yaml(&exported, &model.chain, style, &header)?)
}
