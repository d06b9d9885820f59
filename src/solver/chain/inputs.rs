//! The chain from what was measured: sweeps, general configurations or both
//! ([`solve_measured`]), and `--method chain` on a measurement file as the per-joint
//! estimators are called ([`solve_sweeps`]: one [`AxisEstimate`], or why not, per joint).

use nalgebra::Vector3;

use super::problem::{ChainProblem, Source};
use super::start::{Nominal, circle_point_line, nominal_starts};
use super::{ChainFit, ChainOptions, solve_chain};
use crate::geometry::{Line, rotation_about};
use crate::io::measurements::{JointMeasurements, Measurements, ValidationData};
use crate::solver::checks::{centred, cloud_singular_values, condition_number};
use crate::solver::per_pose::summarize_samples;
use crate::solver::{
    AxisEstimate, AxisUncertainty, Estimator, JointProblem, MlOptions, OUTLIER_SIGMAS, Outlier,
    PoseFit, SolveError, SolveOptions, solve_each,
};

/// Solves every joint of `measurements` in one fit of the whole chain, started from each
/// joint's `ml` fit (the circle-point method where `ml` cannot solve it, as with 1 or 2
/// markers).
pub fn solve_sweeps(
    measurements: &Measurements,
    ml: MlOptions,
    options: &SolveOptions,
) -> Vec<Result<AxisEstimate, SolveError>> {
    solve_sweeps_fitted(measurements, ml, options).0
}

/// [`solve_sweeps`] with the chain's own fit (`None` where nothing could be solved).
pub fn solve_sweeps_fitted(
    measurements: &Measurements,
    ml: MlOptions,
    options: &SolveOptions,
) -> (Vec<Result<AxisEstimate, SolveError>>, Option<ChainFit>) {
    let per_joint = solve_each(measurements, Estimator::MaximumLikelihood(ml), options);
    let solved = solve_from(Some(measurements), None, None, &[], &per_joint, ml, options);
    let (problem, fit) = match solved {
        Ok(solved) => solved,
        Err(error) => {
            let failed = measurements.joints.iter().map(|_| Err(error.clone()));
            return (failed.collect(), None);
        }
    };
    let estimates = measurements
        .joints
        .iter()
        .zip(&per_joint)
        .map(|(joint, template)| {
            if let Some(error) = fit.failed.iter().find(|e| e.joint == joint.joint) {
                return Err(error.clone());
            }
            estimate(&problem, &fit, joint, template.as_ref().ok()).ok_or(SolveError {
                joint: joint.joint,
                problem: JointProblem::Underdetermined,
            })
        })
        .collect();
    (estimates, Some(fit))
}

/// The chain fitted to `sweeps` and `general` configurations together (either may be absent),
/// at the home configuration `home_deg` (see [`ChainProblem::new`]). Swept joints start from
/// their `ml` fit, or by the circle-point method where that fails (1 or 2 markers); joints
/// seen only in general configurations from the `nominal` model.
pub fn solve_measured(
    sweeps: Option<&Measurements>,
    general: Option<&ValidationData>,
    nominal: Option<&Nominal>,
    home_deg: &[f64],
    ml: MlOptions,
    options: &SolveOptions,
) -> Result<(ChainProblem, ChainFit), SolveError> {
    let per_joint = sweeps.map_or_else(Vec::new, |m| {
        solve_each(m, Estimator::MaximumLikelihood(ml), options)
    });
    solve_from(sweeps, general, nominal, home_deg, &per_joint, ml, options)
}

fn solve_from(
    sweeps: Option<&Measurements>,
    general: Option<&ValidationData>,
    nominal: Option<&Nominal>,
    home_deg: &[f64],
    per_joint: &[Result<AxisEstimate, SolveError>],
    ml: MlOptions,
    options: &SolveOptions,
) -> Result<(ChainProblem, ChainFit), SolveError> {
    let problem = ChainProblem::new(sweeps, general, home_deg);
    let from_nominal = nominal.map(|n| nominal_starts(&problem, n, home_deg));
    let starts: Vec<Result<Line, JointProblem>> = problem
        .joints
        .iter()
        .enumerate()
        .map(|(index, joint)| {
            let from_ml = sweeps
                .into_iter()
                .flat_map(|m| m.joints.iter().zip(per_joint))
                .find(|(j, _)| j.joint == joint.joint)
                .and_then(|(_, fit)| fit.as_ref().ok())
                .map(|fit| Line::new(fit.point, fit.direction));
            if let Some(line) = from_ml {
                return Ok(line);
            }
            let swept = problem.sweep_of(joint.joint).next().is_some();
            match (swept, &from_nominal) {
                (true, _) | (false, None) => circle_point_line(&problem, index),
                (false, Some(starts)) => starts[index].clone(),
            }
        })
        .collect();
    let chain_options = ChainOptions {
        robust: ml.robust,
        noise: options.given_noise(),
        gains: false,
        min_rotation_deg: options.min_rotation_deg,
    };
    let fit = solve_chain(&problem, &starts, &chain_options)?;
    Ok((problem, fit))
}

/// The estimate of one swept joint from the chain's fit, in the per-joint estimators' terms.
fn estimate(
    problem: &ChainProblem,
    fit: &ChainFit,
    joint: &JointMeasurements,
    per_joint: Option<&AxisEstimate>,
) -> Option<AxisEstimate> {
    let solved = fit.joints.iter().find(|j| j.joint == joint.joint)?;
    let index = problem.joints.iter().position(|j| j.joint == joint.joint)?;
    let reference = joint.poses.first()?;
    let reference_turn = problem
        .configurations
        .iter()
        .find(|c| {
            c.source
                == Source::Sweep {
                    joint: joint.joint,
                    pose: reference.pose,
                }
        })?
        .turns[index];
    let seen_positions =
        |pose: &crate::io::measurements::Pose, ids: &[usize]| -> Vec<Vector3<f64>> {
            ids.iter()
                .filter_map(|&id| pose.markers[id].as_ref().map(|o| o.position))
                .collect()
        };
    let reference_ids: Vec<usize> = reference.seen().collect();
    let (_, reference_cloud) = centred(&seen_positions(reference, &reference_ids));
    let singular_values = cloud_singular_values(&reference_cloud);
    let gain = solved.gain.map_or(1.0, |(g, _)| g);
    let poses = joint
        .poses
        .iter()
        .skip(1)
        .filter_map(|pose| {
            let k = problem.configurations.iter().position(|c| {
                c.source
                    == Source::Sweep {
                        joint: joint.joint,
                        pose: pose.pose,
                    }
            })?;
            let commanded = problem.configurations[k].turns[index] - reference_turn;
            let residuals: Vec<f64> = problem
                .observations
                .iter()
                .zip(&fit.residuals)
                .filter(|(o, _)| o.configuration == k)
                .map(|(_, r)| r.norm_squared())
                .collect();
            let common: Vec<usize> = pose
                .seen()
                .filter(|id| reference.markers[*id].is_some())
                .collect();
            let (reference_centroid, _) = centred(&seen_positions(reference, &common));
            let (centroid, _) = centred(&seen_positions(pose, &common));
            Some(PoseFit {
                pose: pose.pose,
                angle_deg: (gain * commanded).to_degrees(),
                commanded_deg: Some(commanded.to_degrees()),
                polar_error: None,
                rms_residual_mm: (residuals.iter().sum::<f64>() / residuals.len().max(1) as f64)
                    .sqrt(),
                markers: residuals.len(),
                rotation: rotation_about(&solved.direction, gain * commanded),
                axis: solved.direction,
                reference_centroid,
                centroid,
            })
        })
        .collect();
    Some(AxisEstimate {
        joint: joint.joint,
        direction: solved.direction,
        point: solved.point,
        poses,
        rejected: Vec::new(),
        reference_pose: reference.pose,
        reference_markers: reference_ids.len(),
        condition: condition_number(&singular_values),
        singular_values,
        // The rigidity check's noise of the distances, where the per-joint start measured it.
        distance_noise_mm: per_joint.map_or(0.0, |e| e.distance_noise_mm),
        samples: summarize_samples(joint),
        uncertainty: Some(AxisUncertainty {
            covariance: solved.covariance,
            sigma_mm: fit.noise.model().rms_sigma_mm(),
            sigma_estimated: fit.noise.estimated(),
        }),
        outliers: outliers(problem, fit, joint.joint),
        gain: None,
    })
}

/// The observations of the sweep of `joint` beyond [`OUTLIER_SIGMAS`] under the noise used
/// (only a robust fit lets one stay that far).
fn outliers(problem: &ChainProblem, fit: &ChainFit, joint: u32) -> Vec<Outlier> {
    let noise = fit.noise.model();
    problem
        .observations
        .iter()
        .zip(fit.residuals.iter().zip(&fit.weights))
        .filter_map(|(o, (r, w))| {
            let Source::Sweep { joint: j, pose } = problem.configurations[o.configuration].source
            else {
                return None;
            };
            let information = noise.covariance_at(&o.position).try_inverse()? * o.effective_samples;
            let whitened = r.dot(&(information * r)).max(0.0).sqrt();
            (j == joint && *w < 1.0 && whitened > OUTLIER_SIGMAS).then(|| Outlier {
                pose,
                marker: problem.marker_names[o.marker].clone(),
                residual_mm: r.norm(),
                weight: *w,
            })
        })
        .collect()
}
