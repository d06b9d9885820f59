//! The whole `solve` job: measurements -> axes -> DH table -> report.

use anyhow::Result;

use crate::dh::{DhOptions, Line, UncertainLine, dh_from_axes, dh_with_std};
use crate::frame_fit::fit_base_to_measurement;
use crate::measurements::Measurements;
use crate::model::RobotModel;
use crate::report::{
    AxisReport, BaseFitResidual, DhReport, NominalReport, Report, ReportOptions, dh_difference,
    rows_of,
};
use crate::solver::{Estimator, MlOptions, RotationEstimator, SolveOptions, solve};

/// The estimators `solve` offers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    /// The paper's: least squares for Q, polar filtering, mean of the per-pose axes.
    Paper,
    /// The optimal rotation per pose (Kabsch), then the paper's averaging and axis point.
    Kabsch,
    /// One maximum-likelihood fit over all poses and markers of a joint, started from kabsch.
    Ml,
}

impl Method {
    pub fn name(self) -> &'static str {
        match self {
            Method::Paper => "paper",
            Method::Kabsch => "kabsch",
            Method::Ml => "ml",
        }
    }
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

/// The configuration the measured axes were taken in: `--home-deg` when given, else each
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

/// Calibrates every joint in `measurements` and builds the report.
pub fn calibrate(
    measurements: &Measurements,
    method: Method,
    model: Option<&RobotModel>,
    options: &CalibrationOptions,
) -> Result<Report> {
    let estimator = match method {
        Method::Paper => Estimator::PerPose(RotationEstimator::LeastSquaresPolar),
        Method::Kabsch => Estimator::PerPose(RotationEstimator::Kabsch),
        Method::Ml => Estimator::MaximumLikelihood(options.ml),
    };
    let axes = solve(measurements, estimator, &options.solve)?;
    let home_deg = home_configuration(measurements, model, &options.home_deg);
    let nominal_rows = model.map(|m| {
        dh_from_axes(
            &m.axes(&home_deg),
            None,
            Some(nalgebra::Vector3::zeros()),
            &[],
            &options.dh,
        )
    });
    let lines: Vec<_> = axes
        .iter()
        .map(|a| (a.joint, crate::dh::Line::new(a.point, a.direction)))
        .collect();
    let uncertain: Option<Vec<UncertainLine>> = axes
        .iter()
        .zip(&lines)
        .map(|(a, (joint, line))| {
            a.uncertainty.map(|u| UncertainLine {
                joint: *joint,
                line: *line,
                basis: u.covariance.basis,
                covariance: u.covariance.covariance,
            })
        })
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
    let nominal = model.zip(nominal_rows).map(|(m, rows)| {
        let nominal_dh: Vec<DhReport> = rows.iter().map(DhReport::from).collect();
        let nominal_axes = m.axes(&home_deg);
        let pairs: Vec<(u32, Line, Line)> = lines
            .iter()
            .filter_map(|(joint, measured)| {
                let (_, nominal) = nominal_axes.iter().find(|(j, _)| j == joint)?;
                Some((*joint, *nominal, *measured))
            })
            .collect();
        let fit = fit_base_to_measurement(&pairs);
        NominalReport {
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
        }
    });
    Ok(Report {
        method: method.name().to_string(),
        axiscal_version: env!("CARGO_PKG_VERSION").to_string(),
        measurements: measurements.source.display().to_string(),
        options: ReportOptions::new(&options.solve, &options.dh),
        axes: axes.iter().map(AxisReport::from).collect(),
        dh,
        nominal,
    })
}
