//! Levenberg-Marquardt on the whitened residuals of the whole chain, with robust
//! reweighting and, when no noise is given, the full 3x3 residual covariance estimated in
//! rounds (fit, estimate, whiten by it, fit again).
//!
//! The normal equations are dense: with 1-5 markers a problem has 4J + 3M ~ 40 unknowns, and
//! eliminating the markers' 3x3 blocks (as `ml` does for its many angles) saves nothing
//! worth its bookkeeping at that size (a 40 x 40 Cholesky is microseconds; forming the
//! system over the observations is what costs).

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use super::model::{ChainState, Layout};
use super::problem::ChainProblem;
use crate::limits::MAX_NOISE_ROUNDS;
use crate::solver::ml::{CHI3_MEDIAN, RobustLoss, robust_weight};
use crate::solver::noise::{NoiseModel, check_covariance};

/// Per coordinate, the residual degrees of freedom below which the full 3x3 covariance is not
/// estimated (each variance would be off by more than sqrt(2 / 20) = 32%): one isotropic
/// sigma is, and the fit says so.
pub const MIN_COVARIANCE_DOF: f64 = 20.0;
/// Where no damped step lowers the cost, the iterate is a minimum to rounding (see `ml`).
const MAX_DAMPING: f64 = 1e12;

/// The noise the covariances were computed under.
#[derive(Debug, Clone, PartialEq)]
pub enum NoiseUsed {
    /// Given by the user.
    Given(NoiseModel),
    /// The full per-sample covariance pooled over every residual, with its degrees of
    /// freedom per coordinate (observations minus unknowns / 3).
    Estimated {
        covariance_mm2: Matrix3<f64>,
        dof: f64,
    },
    /// One sigma estimated from the residuals, and why not a full covariance.
    EstimatedIsotropic {
        sigma_mm: f64,
        dof: f64,
        why: String,
    },
}

impl NoiseUsed {
    /// The per-sample covariance at `position`, mm^2.
    fn covariance_at(&self, position: &Vector3<f64>) -> Matrix3<f64> {
        match self {
            NoiseUsed::Given(model) => model.covariance_at(position),
            NoiseUsed::Estimated { covariance_mm2, .. } => *covariance_mm2,
            NoiseUsed::EstimatedIsotropic { sigma_mm, .. } => {
                Matrix3::identity() * sigma_mm.powi(2)
            }
        }
    }

    /// The model it amounts to, as the rest of the solver takes it.
    pub fn model(&self) -> NoiseModel {
        match self {
            NoiseUsed::Given(model) => *model,
            NoiseUsed::Estimated {
                covariance_mm2,
                dof,
            } => NoiseModel::Covariance {
                covariance_mm2: *covariance_mm2,
                origin: crate::solver::CovarianceOrigin::FromSamples { dof: *dof },
            },
            NoiseUsed::EstimatedIsotropic { sigma_mm, .. } => NoiseModel::Isotropic {
                sigma_mm: *sigma_mm,
            },
        }
    }

    pub fn estimated(&self) -> bool {
        !matches!(self, NoiseUsed::Given(_))
    }
}

/// What the fit was told.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitSettings {
    pub robust: Option<RobustLoss>,
    pub noise: Option<NoiseModel>,
    pub max_iterations: usize,
    pub max_robust_rounds: usize,
}

/// Why the fit gives no answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FitFailure {
    Underdetermined,
    NotConverged {
        fit: &'static str,
        iterations: usize,
        limit: &'static str,
    },
}

/// The converged fit.
#[derive(Debug, Clone)]
pub struct Fitted {
    pub state: ChainState,
    pub residuals: Vec<Vector3<f64>>,
    pub weights: Vec<f64>,
    pub noise: NoiseUsed,
    /// J^T Info J at the solution under the noise used (absolute information, mm and rad).
    pub normal: DMatrix<f64>,
    /// Residual degrees of freedom: coordinates minus unknowns.
    pub dof: usize,
    pub iterations: usize,
}

/// Observation information matrices (inverse covariance times effective samples).
fn informations(problem: &ChainProblem, noise: &NoiseUsed) -> Vec<Matrix3<f64>> {
    problem
        .observations
        .iter()
        .map(|o| {
            noise
                .covariance_at(&o.position)
                .try_inverse()
                .unwrap_or_else(Matrix3::zeros)
                * o.effective_samples
        })
        .collect()
}

/// The normal equations J^T W J, J^T W r and the cost at `state`.
pub fn normal_equations(
    problem: &ChainProblem,
    state: &ChainState,
    layout: &Layout,
    informations: &[Matrix3<f64>],
    weights: &[f64],
) -> (DMatrix<f64>, DVector<f64>, f64) {
    let mut normal = DMatrix::zeros(layout.len, layout.len);
    let mut gradient = DVector::zeros(layout.len);
    let mut cost = 0.0;
    let mut weighted = Vec::new();
    for ((o, information), &w) in problem.observations.iter().zip(informations).zip(weights) {
        let turns = &problem.configurations[o.configuration].turns;
        let prediction = state.predict(layout, turns, o.marker);
        let residual = o.position - prediction.position;
        let information = information * w;
        cost += residual.dot(&(information * residual));
        weighted.clear();
        weighted.extend(
            prediction
                .columns
                .iter()
                .map(|(i, c)| (*i, information * c)),
        );
        for (a, (ia, wa)) in weighted.iter().enumerate() {
            gradient[*ia] += wa.dot(&residual);
            for (ib, cb) in &prediction.columns[a..] {
                normal[(*ia, *ib)] += wa.dot(cb);
            }
        }
    }
    // Only one triangle was summed per pair; the columns' order differs between observations.
    for i in 0..layout.len {
        for j in (i + 1)..layout.len {
            let sum = normal[(i, j)] + normal[(j, i)];
            normal[(i, j)] = sum;
            normal[(j, i)] = sum;
        }
    }
    (normal, gradient, cost)
}

fn cost(
    problem: &ChainProblem,
    state: &ChainState,
    informations: &[Matrix3<f64>],
    weights: &[f64],
) -> f64 {
    problem
        .observations
        .iter()
        .zip(informations.iter().zip(weights))
        .map(|(o, (information, w))| {
            let r = o.position
                - state.position(&problem.configurations[o.configuration].turns, o.marker);
            w * r.dot(&(information * r))
        })
        .sum()
}

/// Levenberg-Marquardt to convergence under fixed informations and weights.
fn minimise(
    problem: &ChainProblem,
    mut state: ChainState,
    layout: &Layout,
    informations: &[Matrix3<f64>],
    weights: &[f64],
    max_iterations: usize,
) -> Result<(ChainState, usize), FitFailure> {
    let mut lambda = 1e-6;
    let mut iterations = 0;
    let (mut normal, mut gradient, mut current) =
        normal_equations(problem, &state, layout, informations, weights);
    loop {
        if lambda >= MAX_DAMPING || current == 0.0 {
            return Ok((state, iterations));
        }
        if iterations == max_iterations {
            return Err(FitFailure::NotConverged {
                fit: "Levenberg-Marquardt",
                iterations,
                limit: "MAX_ML_ITERATIONS",
            });
        }
        iterations += 1;
        let largest = normal.diagonal().max().max(f64::MIN_POSITIVE);
        let mut damped = normal.clone();
        for i in 0..layout.len {
            damped[(i, i)] += lambda * normal[(i, i)].max(1e-12 * largest);
        }
        let Some(cholesky) = damped.cholesky() else {
            lambda *= 10.0;
            continue;
        };
        let next = state.stepped(layout, &cholesky.solve(&gradient));
        let next_cost = cost(problem, &next, informations, weights);
        if next_cost <= current {
            let improvement = current - next_cost;
            state = next;
            lambda = (lambda * 0.1).max(1e-15);
            if improvement <= 1e-15 * current.max(f64::MIN_POSITIVE) {
                return Ok((state, iterations));
            }
            (normal, gradient, current) =
                normal_equations(problem, &state, layout, informations, weights);
        } else {
            lambda *= 10.0;
        }
    }
}

fn residuals(problem: &ChainProblem, state: &ChainState) -> Vec<Vector3<f64>> {
    problem
        .observations
        .iter()
        .map(|o| {
            o.position - state.position(&problem.configurations[o.configuration].turns, o.marker)
        })
        .collect()
}

/// The noise estimated from `residuals` (weighted): the full covariance where the degrees of
/// freedom allow, else one sigma; `unknowns` is the parameter count.
fn estimate_noise(
    problem: &ChainProblem,
    residuals: &[Vector3<f64>],
    weights: &[f64],
    unknowns: usize,
) -> NoiseUsed {
    let mut scatter = Matrix3::zeros();
    let mut count = 0.0;
    for ((o, r), w) in problem.observations.iter().zip(residuals).zip(weights) {
        scatter += r * r.transpose() * (w * o.effective_samples);
        count += w;
    }
    let dof = count - unknowns as f64 / 3.0;
    // A floor far below any camera's noise, so that exact data keep a finite information.
    const FLOOR_MM2: f64 = 1e-24;
    let isotropic = |why: String| NoiseUsed::EstimatedIsotropic {
        sigma_mm: (scatter.trace() / (3.0 * dof).max(1.0))
            .max(FLOOR_MM2)
            .sqrt(),
        dof: 3.0 * dof,
        why,
    };
    if dof < MIN_COVARIANCE_DOF {
        return isotropic(format!(
            "{dof:.0} residual degrees of freedom per coordinate are too few for a full covariance (it takes {MIN_COVARIANCE_DOF}); one sigma was estimated"
        ));
    }
    let covariance_mm2 = scatter / dof;
    match check_covariance(&covariance_mm2) {
        Ok(()) if covariance_mm2.trace() > 3.0 * FLOOR_MM2 => NoiseUsed::Estimated {
            covariance_mm2,
            dof,
        },
        Ok(()) => isotropic("the residuals vanish (exact data)".to_string()),
        Err(problem) => isotropic(format!(
            "the residual covariance is no covariance ({}); one sigma was estimated",
            problem.message()
        )),
    }
}

/// Fits `state` (a start) under `layout`.
pub fn fit(
    problem: &ChainProblem,
    state: ChainState,
    layout: &Layout,
    settings: &FitSettings,
) -> Result<Fitted, FitFailure> {
    let n = problem.observations.len();
    let dof = (3 * n)
        .checked_sub(layout.len)
        .ok_or(FitFailure::Underdetermined)?;
    let mut noise = match settings.noise {
        Some(model) => NoiseUsed::Given(model),
        None => NoiseUsed::EstimatedIsotropic {
            sigma_mm: 1.0,
            dof: dof as f64,
            why: String::new(),
        },
    };
    let mut weights = vec![1.0; n];
    let mut state = state;
    let mut iterations = 0;
    let mut settled_noise = false;
    for _ in 0..MAX_NOISE_ROUNDS {
        let infos = informations(problem, &noise);
        let (fitted, more) = minimise(
            problem,
            state,
            layout,
            &infos,
            &weights,
            settings.max_iterations,
        )?;
        state = fitted;
        iterations += more;
        if let Some(loss) = settings.robust {
            let mut settled = false;
            for _ in 0..settings.max_robust_rounds {
                let r = residuals(problem, &state);
                let norms: Vec<f64> = problem
                    .observations
                    .iter()
                    .zip(&r)
                    .zip(&infos)
                    .map(|((_, r), info)| r.dot(&(info * r)).max(0.0).sqrt())
                    .collect();
                let scale = if noise.estimated() {
                    let mut sorted = norms.clone();
                    sorted.sort_by(f64::total_cmp);
                    (sorted[sorted.len() / 2] / CHI3_MEDIAN).max(f64::MIN_POSITIVE)
                } else {
                    1.0
                };
                let next: Vec<f64> = norms
                    .iter()
                    .map(|u| robust_weight(loss, u / scale))
                    .collect();
                let change = next
                    .iter()
                    .zip(&weights)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                weights = next;
                let (refit, more) = minimise(
                    problem,
                    state,
                    layout,
                    &infos,
                    &weights,
                    settings.max_iterations,
                )?;
                state = refit;
                iterations += more;
                if change < 1e-6 {
                    settled = true;
                    break;
                }
            }
            if !settled {
                return Err(FitFailure::NotConverged {
                    fit: "robust reweighting",
                    iterations: settings.max_robust_rounds,
                    limit: "MAX_ROBUST_ROUNDS",
                });
            }
        }
        if !noise.estimated() {
            settled_noise = true;
            break;
        }
        let next = estimate_noise(problem, &residuals(problem, &state), &weights, layout.len);
        let change =
            (next.covariance_at(&Vector3::zeros()) - noise.covariance_at(&Vector3::zeros())).amax()
                / next
                    .covariance_at(&Vector3::zeros())
                    .amax()
                    .max(f64::MIN_POSITIVE);
        let isotropic = matches!(next, NoiseUsed::EstimatedIsotropic { .. });
        noise = next;
        // An isotropic estimate does not change the minimiser; a full one does until it settles.
        if isotropic || change < 1e-6 {
            settled_noise = true;
            break;
        }
    }
    if !settled_noise {
        return Err(FitFailure::NotConverged {
            fit: "noise covariance estimate",
            iterations: MAX_NOISE_ROUNDS,
            limit: "MAX_NOISE_ROUNDS",
        });
    }
    let infos = informations(problem, &noise);
    let (normal, _, _) = normal_equations(problem, &state, layout, &infos, &weights);
    Ok(Fitted {
        residuals: residuals(problem, &state),
        state,
        weights,
        noise,
        normal,
        dof,
        iterations,
    })
}
