//! The whole `solve` job: measurements -> axes -> DH table -> report.

use anyhow::Result;

use crate::dh::{DhOptions, UncertainLine, dh_from_axes, dh_with_std};
use crate::measurements::Measurements;
use crate::model::RobotModel;
use crate::report::{AxisReport, DhReport, NominalReport, Report, ReportOptions, dh_difference};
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
    /// Joint angles (degrees, by joint number) at which the nominal model's axes are taken.
    pub home_deg: Vec<f64>,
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
    let nominal_rows = model.map(|m| {
        dh_from_axes(
            &m.axes(&options.home_deg),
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
        NominalReport {
            model: m.source.display().to_string(),
            difference: dh_difference(&dh, &nominal_dh),
            dh: nominal_dh,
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
