//! Experiment planning: the Cramer-Rao bound of every axis and DH parameter of a proposed
//! experiment, before anything is measured, to choose the bracket and the arc.

use nalgebra::{Point3, Vector3};
use serde::Serialize;

use super::ExperimentError;
use crate::calibration::format::PLAN;
use crate::calibration::report::NoiseReport;
use crate::geometry::Line;
use crate::io::markers::MarkerSet;
use crate::robot::RobotModel;
use crate::robot::dh::{DhOptions, dh_from_axes, dh_with_std};
use crate::solver::{NoiseModel, cramer_rao_bound};

/// A proposed experiment: one joint at a time turned from home while the camera looks.
#[derive(Debug, Clone, PartialEq)]
pub struct Experiment {
    pub joints: Vec<u32>,
    pub home_deg: Vec<f64>,
    pub steps: usize,
    pub step_deg: f64,
    /// The camera's noise per sample.
    pub noise: NoiseModel,
    /// Samples averaged per marker per pose.
    pub samples: usize,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AxisBound {
    pub joint: u32,
    /// The bound on the RMS direction error, degrees.
    pub direction_std_deg: f64,
    /// The bound on the RMS miss of the axis point nearest the base origin, mm.
    pub point_std_mm: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DhBound {
    pub joint: u32,
    pub a_std_mm: Option<f64>,
    pub b_std_mm: Option<f64>,
    pub alpha_std_deg: Option<f64>,
    pub beta_std_deg: Option<f64>,
    /// The joint's zero offset, where its two neighbours define it.
    pub theta_std_deg: Option<f64>,
}

/// The bounds for one marker set.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Plan {
    pub marker_set: String,
    pub markers: usize,
    pub axes: Vec<AxisBound>,
    pub dh: Vec<DhBound>,
}

/// What `plan -o` writes: the experiment, and the bounds of each marker set.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanFile {
    /// "axiscal-plan", and the format's major version (see [`crate::calibration::format`]).
    pub format: &'static str,
    pub format_version: u32,
    pub axiscal_version: &'static str,
    /// The robot model the experiment is planned on.
    pub model: String,
    pub joints: Vec<u32>,
    pub home_deg: Vec<f64>,
    pub steps: usize,
    pub step_deg: f64,
    /// The camera's noise per sample, as a report records it.
    pub noise: NoiseReport,
    pub samples: usize,
    /// The bounds, one entry per marker set, in the order given.
    pub marker_sets: Vec<Plan>,
}

impl PlanFile {
    pub fn new(model: &RobotModel, experiment: &Experiment, plans: Vec<Plan>) -> Self {
        PlanFile {
            format: PLAN.name,
            format_version: PLAN.version,
            axiscal_version: env!("CARGO_PKG_VERSION"),
            model: model.source.display().to_string(),
            joints: experiment.joints.clone(),
            home_deg: experiment.home_deg.clone(),
            steps: experiment.steps,
            step_deg: experiment.step_deg,
            noise: NoiseReport::new(Some(&experiment.noise)),
            samples: experiment.samples,
            marker_sets: plans,
        }
    }
}

/// The Cramer-Rao bounds of `experiment` with `markers` on `model`.
pub fn plan(
    model: &RobotModel,
    markers: &MarkerSet,
    experiment: &Experiment,
) -> Result<Plan, ExperimentError> {
    let home = &experiment.home_deg;
    let mount = |q: &[f64]| {
        model
            .chain
            .link_pose(&markers.frame, q)
            .ok_or_else(|| ExperimentError::NoMount {
                link: markers.frame.clone(),
                robot: format!(
                    "{} (the link the marker set '{}' is mounted on)",
                    model.source.display(),
                    markers.name
                ),
            })
    };
    let at_home = mount(home)?;
    let reference: Vec<Vector3<f64>> = markers
        .markers
        .iter()
        .map(|(_, p)| (at_home * Point3::from(*p)).coords)
        .collect();
    let axes = model.chain.axes(home);
    let angles: Vec<f64> = (0..=experiment.steps)
        .map(|k| (k as f64 * experiment.step_deg).to_radians())
        .collect();
    let mut lines = Vec::new();
    let mut bounds = Vec::new();
    for &joint in &experiment.joints {
        let Some((_, axis)) = axes.iter().find(|(j, _)| *j == joint) else {
            return Err(ExperimentError::NoJoint {
                joint,
                robot: model.source.display().to_string(),
                joints: axes.len(),
            });
        };
        let mut turned = home.clone();
        turned.resize(axes.len().max(turned.len()), 0.0);
        turned[joint as usize - 1] += experiment.step_deg;
        if (mount(&turned)?.translation.vector - at_home.translation.vector).norm() < 1e-9
            && (mount(&turned)?.rotation.angle_to(&at_home.rotation)) < 1e-12
        {
            return Err(ExperimentError::MountDoesNotMove {
                link: markers.frame.clone(),
                joint,
            });
        }
        let point = axis.nearest_point(&Vector3::zeros());
        let bound = cramer_rao_bound(
            &axis.direction,
            &point,
            &angles,
            &reference,
            experiment.samples as f64,
            &experiment.noise,
        )
        .ok_or_else(|| ExperimentError::Unobservable {
            joint,
            markers: markers.name.clone(),
        })?;
        bounds.push(AxisBound {
            joint,
            direction_std_deg: bound.direction_std_deg(),
            point_std_mm: bound.point_std_mm(),
        });
        lines.push(bound.on_line(joint, Line::new(point, axis.direction)));
    }
    let options = DhOptions::default();
    let nominal = dh_from_axes(&axes, None, Some(Vector3::zeros()), &[], &options);
    let dh = dh_with_std(&lines, Some(&nominal), None, &options)
        .into_iter()
        .map(|(row, std)| DhBound {
            joint: row.joint,
            a_std_mm: std.a_mm,
            b_std_mm: std.b_mm,
            alpha_std_deg: std.alpha_deg,
            beta_std_deg: std.beta_deg,
            theta_std_deg: std.theta_deg,
        })
        .collect();
    Ok(Plan {
        marker_set: markers.name.clone(),
        markers: markers.markers.len(),
        axes: bounds,
        dh,
    })
}
