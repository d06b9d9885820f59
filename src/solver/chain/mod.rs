//! The whole-chain fit (`--method chain`): one maximum-likelihood fit of every measured axis
//! and every marker's home position over all the data at once, sweeps and general
//! configurations alike, by the product of exponentials that `validate` predicts with
//! ([`model`]). The markers are shared by every sweep (they sit on one flange and every sweep
//! starts from one home), so each axis is fitted with every pose's information about them.
//!
//! The steps: the problem from the files ([`problem`]); a start for every joint ([`start`]:
//! per-joint `ml` or the circle-point method on sweeps, the nominal model on general
//! configurations); Levenberg-Marquardt on whitened residuals under the noise model given or,
//! by default, the full residual covariance estimated ([`fit`]); then what the data determine
//! ([`identify`]). A joint that turned less than the minimum rotation, or that the data leave
//! undetermined (a marker on its axis), is listed as failed, not solved.

pub mod fit;
pub mod identify;
mod inputs;
pub mod model;
pub mod problem;
pub mod start;
#[cfg(test)]
mod tests;

use nalgebra::{DMatrix, Matrix4, Vector3};

use self::fit::{FitFailure, FitSettings, NoiseUsed};
use self::identify::{Identifiability, identifiability, length_scales, parameters, reach_mm};
use self::model::{ChainState, JointKind, JointState, Layout};
use self::problem::{ChainProblem, LeftOut};
use super::ml::{AxisCovariance, RobustLoss, along};
use super::noise::NoiseModel;
use super::{JointProblem, SolveError};
use crate::geometry::{Line, normal_basis};
use crate::limits::{MAX_ML_ITERATIONS, MAX_ROBUST_ROUNDS};

pub use inputs::{solve_measured, solve_sweeps, solve_sweeps_fitted};
pub use start::Nominal;

/// How the chain is fitted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainOptions {
    pub robust: Option<RobustLoss>,
    /// The per-sample noise; `None` to estimate its full covariance from the residuals.
    pub noise: Option<NoiseModel>,
    /// Fit each joint's gain (actual over commanded motion).
    pub gains: bool,
    /// Joints that turn less than this over all the data (degrees) are not solved.
    pub min_rotation_deg: f64,
}

impl Default for ChainOptions {
    fn default() -> Self {
        ChainOptions {
            robust: None,
            noise: None,
            gains: false,
            min_rotation_deg: 1.0,
        }
    }
}

/// Prismatic joints that travel less than this (mm) over all the data are not solved.
pub const MIN_TRAVEL_MM: f64 = 1.0;

/// One solved joint.
#[derive(Debug, Clone, PartialEq)]
pub struct JointFit {
    pub joint: u32,
    pub kind: JointKind,
    pub direction: Vector3<f64>,
    /// The line's point nearest the measurement frame's origin (revolute), mm.
    pub point: Vector3<f64>,
    /// The covariance of the line at `point` (a prismatic joint's shift block is zero).
    pub covariance: AxisCovariance,
    /// The fitted gain and its standard deviation, when gains are fitted.
    pub gain: Option<(f64, f64)>,
}

/// The solution of the whole chain.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainFit {
    pub joints: Vec<JointFit>,
    /// Joints of the problem that were not solved, and why.
    pub failed: Vec<SolveError>,
    /// Every marker's home position, mm (by the problem's marker ids).
    pub markers: Vec<Vector3<f64>>,
    pub marker_names: Vec<String>,
    pub noise: NoiseUsed,
    /// The covariance of every solved axis together, 4 parameters per joint in `joints`'
    /// order (as each [`JointFit::covariance`]: tilts, then shifts at its point).
    pub axes_covariance: DMatrix<f64>,
    pub identifiability: Identifiability,
    /// Per observation of the problem: measured minus modelled, mm, and its robust weight.
    pub residuals: Vec<Vector3<f64>>,
    pub weights: Vec<f64>,
    pub rms_residual_mm: f64,
    pub dof: usize,
    pub iterations: usize,
}

fn failure(joint: u32, failure: FitFailure) -> SolveError {
    SolveError {
        joint,
        problem: match failure {
            FitFailure::Underdetermined => JointProblem::Underdetermined,
            FitFailure::NotConverged {
                fit,
                iterations,
                limit,
            } => JointProblem::NotConverged {
                fit,
                iterations,
                limit,
            },
        },
    }
}

/// Fits the chain of `problem` from `starts` (one line per problem joint, or why there is
/// none: such a joint is not solved, and configurations that move it are left out).
/// Fails, naming the first joint, only where nothing can be solved.
pub fn solve_chain(
    problem: &ChainProblem,
    starts: &[Result<Line, JointProblem>],
    options: &ChainOptions,
) -> Result<ChainFit, SolveError> {
    let mut failed: Vec<SolveError> = problem
        .left_out
        .iter()
        .map(|(joint, why)| SolveError {
            joint: *joint,
            problem: match why {
                LeftOut::NoCommandedAngles { pose } => {
                    JointProblem::NoCommandedAngles { pose: *pose }
                }
            },
        })
        .collect();
    let ranges = problem.turn_ranges();
    let mut free = vec![false; problem.joints.len()];
    for (j, joint) in problem.joints.iter().enumerate() {
        let (range, floor, shown) = match joint.kind {
            JointKind::Revolute => (
                ranges[j],
                options.min_rotation_deg.to_radians(),
                ranges[j].to_degrees(),
            ),
            JointKind::Prismatic => (ranges[j], MIN_TRAVEL_MM, ranges[j]),
        };
        if range < floor {
            failed.push(SolveError {
                joint: joint.joint,
                problem: JointProblem::NotMoved {
                    range_deg: shown,
                    min_deg: options.min_rotation_deg,
                },
            });
        } else if let Err(problem) = &starts[j] {
            failed.push(SolveError {
                joint: joint.joint,
                problem: problem.clone(),
            });
        } else {
            free[j] = true;
        }
    }
    // Configurations that move a joint without a start cannot be predicted.
    let usable: Vec<bool> = problem
        .configurations
        .iter()
        .map(|c| {
            c.turns
                .iter()
                .zip(starts)
                .all(|(t, s)| *t == 0.0 || s.is_ok())
        })
        .collect();
    let mut problem = problem.clone();
    problem.observations.retain(|o| usable[o.configuration]);
    let joints: Vec<JointState> = problem
        .joints
        .iter()
        .zip(starts)
        .map(|(joint, start)| {
            let line = start
                .clone()
                .unwrap_or_else(|_| Line::new(Vector3::zeros(), Vector3::z()));
            JointState {
                kind: joint.kind,
                direction: line.direction,
                point: line.point,
                gain: 1.0,
            }
        })
        .collect();
    let first_joint = problem.joints.first().map_or(0, |j| j.joint);
    loop {
        let state = start_markers(&problem, joints.clone());
        let layout = Layout::new(&state.joints, &free, options.gains, state.markers.len());
        let settings = FitSettings {
            robust: options.robust,
            noise: options.noise,
            max_iterations: MAX_ML_ITERATIONS,
            max_robust_rounds: MAX_ROBUST_ROUNDS,
        };
        let named = free
            .iter()
            .position(|&f| f)
            .map_or(first_joint, |j| problem.joints[j].joint);
        if !free.iter().any(|&f| f) {
            return Err(failed.into_iter().next().unwrap_or(SolveError {
                joint: first_joint,
                problem: JointProblem::Underdetermined,
            }));
        }
        let fitted =
            fit::fit(&problem, state, &layout, &settings).map_err(|f| failure(named, f))?;
        let reach = reach_mm(&problem);
        let names = parameters(&problem, &fitted.state, &layout);
        let scales = length_scales(&layout, reach);
        let identified = identifiability(&fitted.normal, &names, &scales, reach);
        // The joint most involved in the weakest undetermined direction is held, and the rest
        // refitted without it.
        if let Some((weak, joint)) = identified
            .weak
            .iter()
            .rev()
            .find_map(|w| w.main_joint().map(|j| (w, j)))
        {
            let index = problem
                .joints
                .iter()
                .position(|j| j.joint == joint)
                .expect("a problem joint");
            free[index] = false;
            failed.push(SolveError {
                joint,
                problem: JointProblem::Unobservable {
                    direction: weak.words(),
                },
            });
            continue;
        }
        failed.sort_by_key(|e| e.joint);
        return Ok(assemble(&problem, fitted, &layout, identified, failed));
    }
}

/// Every marker's home position from its observations under the joints' start: each seen
/// position moved back home by the model, averaged.
fn start_markers(problem: &ChainProblem, joints: Vec<JointState>) -> ChainState {
    let mut state = ChainState {
        joints,
        markers: vec![Vector3::zeros(); problem.marker_names.len()],
    };
    let mut counts = vec![0usize; problem.marker_names.len()];
    let mut sums = vec![Vector3::zeros(); problem.marker_names.len()];
    for o in &problem.observations {
        sums[o.marker] +=
            state.home_of(&problem.configurations[o.configuration].turns, &o.position);
        counts[o.marker] += 1;
    }
    for ((marker, sum), count) in state.markers.iter_mut().zip(sums).zip(counts) {
        if count > 0 {
            *marker = sum / count as f64;
        }
    }
    state
}

/// The covariance blocks moved to each line's point nearest the origin, and the solution.
fn assemble(
    problem: &ChainProblem,
    fitted: fit::Fitted,
    layout: &Layout,
    identifiability: Identifiability,
    failed: Vec<SolveError>,
) -> ChainFit {
    let covariance = fitted
        .normal
        .clone()
        .cholesky()
        .map(|c| c.inverse())
        .unwrap_or_else(|| pseudo_inverse(&fitted.normal));
    let solved: Vec<usize> = (0..problem.joints.len())
        .filter(|&j| layout.line[j].is_some())
        .collect();
    // Rows of the axes' covariance: each joint's tilts and shifts moved to its point.
    let mut transform = DMatrix::zeros(4 * solved.len(), layout.len);
    let mut joints = Vec::with_capacity(solved.len());
    for (slot, &j) in solved.iter().enumerate() {
        let state = &fitted.state.joints[j];
        let first = layout.line[j].expect("a solved joint");
        let (point, t) = match state.kind {
            JointKind::Revolute => {
                let t = -state.point.dot(&state.direction);
                (state.point + state.direction * t, t)
            }
            JointKind::Prismatic => (state.point, 0.0),
        };
        for i in 0..2 {
            transform[(4 * slot + i, first + i)] = 1.0;
            if state.kind == JointKind::Revolute {
                transform[(4 * slot + 2 + i, first + 2 + i)] = 1.0;
                transform[(4 * slot + 2 + i, first + i)] = t;
            }
        }
        let at_s = Matrix4::from_fn(|a, b| {
            let index = |k: usize| {
                if k < 2 || state.kind == JointKind::Revolute {
                    Some(first + k)
                } else {
                    None
                }
            };
            match (index(a), index(b)) {
                (Some(x), Some(y)) => covariance[(x, y)],
                _ => 0.0,
            }
        });
        joints.push(JointFit {
            joint: problem.joints[j].joint,
            kind: state.kind,
            direction: state.direction,
            point,
            covariance: AxisCovariance {
                basis: normal_basis(&state.direction),
                covariance: along(&at_s, t),
            },
            gain: layout.gain[j].map(|g| (state.gain, covariance[(g, g)].max(0.0).sqrt())),
        });
    }
    let axes_covariance = &transform * &covariance * transform.transpose();
    let n = fitted.residuals.len().max(1) as f64;
    let rms_residual_mm = (fitted
        .residuals
        .iter()
        .map(|r| r.norm_squared())
        .sum::<f64>()
        / n)
        .sqrt();
    ChainFit {
        joints,
        failed,
        markers: fitted.state.markers,
        marker_names: problem.marker_names.clone(),
        noise: fitted.noise,
        axes_covariance,
        identifiability,
        residuals: fitted.residuals,
        weights: fitted.weights,
        rms_residual_mm,
        dof: fitted.dof,
        iterations: fitted.iterations,
    }
}

/// The inverse over the determined directions (eigenvalues above 1e-12 of the largest).
fn pseudo_inverse(normal: &DMatrix<f64>) -> DMatrix<f64> {
    let eigen = normal.clone().symmetric_eigen();
    let largest = eigen.eigenvalues.max();
    let mut inverse = DMatrix::zeros(normal.nrows(), normal.ncols());
    for (k, &value) in eigen.eigenvalues.iter().enumerate() {
        if value > 1e-12 * largest {
            let v = eigen.eigenvectors.column(k);
            inverse += v * v.transpose() / value;
        }
    }
    inverse
}
