//! Maximum-likelihood fit of one revolute axis over all poses and markers of a joint.
//!
//! Model (docs/method.md): x_jk = R(e, phi_k) (p_j - s) + s, with phi_0 = 0, under Gaussian noise
//! whose covariance is the camera's per-sample one divided by the samples averaged: every
//! residual is weighed by its inverse (whitened), so a camera that sees depth worse than across
//! counts each direction for what it is worth. Unknowns: the axis (2 for the
//! direction, 2 for where it crosses the plane normal to it), the angles phi_1..phi_n and the
//! marker positions p_j in the reference pose. Levenberg-Marquardt with the analytic Jacobian;
//! as in bundle adjustment, each marker's three coordinates form their own block, eliminated by
//! a Schur complement, so one iteration costs a small dense solve of 4 + n unknowns. A marker
//! missing from a pose simply has no residual there.

use nalgebra::{DMatrix, DVector, Matrix3, Matrix4, Vector3};

mod covariance;

pub use covariance::{AxisCovariance, along};

use super::checks::median_in_place;
use super::noise::NoiseModel;
use crate::geometry::{normal_basis, rotation_about};
use crate::limits::{MAX_ML_ITERATIONS, MAX_ROBUST_ROUNDS};

/// One averaged marker position: marker `marker` seen in pose `pose` (indices into the fit's
/// markers and poses; pose 0 is the reference, at angle 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    pub pose: usize,
    pub marker: usize,
    pub position: Vector3<f64>,
    /// The inverse covariance of `position` (samples averaged over the per-sample covariance),
    /// in units of the fit's noise scale: its weight.
    pub information: Matrix3<f64>,
}

impl Observation {
    /// The residual's length in standard deviations (at noise scale 1).
    fn whitened_norm(&self, residual: &Vector3<f64>) -> f64 {
        residual.dot(&(self.information * residual)).max(0.0).sqrt()
    }
}

/// Where the iteration starts: an axis and each pose's angle (radians; `angles[0]` is 0).
#[derive(Debug, Clone, PartialEq)]
pub struct MlStart {
    pub direction: Vector3<f64>,
    pub point: Vector3<f64>,
    pub angles: Vec<f64>,
}

/// Robust losses on the whitened 3D residual of one observation (its length in standard
/// deviations under the observation's own covariance).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RobustLoss {
    Huber,
    Cauchy,
}

/// Tuning constant of both losses: about the 97th percentile of the norm of a 3D standard
/// normal (chi with 3 degrees of freedom), so inliers keep full weight.
pub const ROBUST_THRESHOLD: f64 = 3.0;
/// Median of the chi distribution with 3 degrees of freedom: turns a median residual norm
/// into a per-coordinate sigma.
pub(crate) const CHI3_MEDIAN: f64 = 1.538;

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MlOptions {
    pub robust: Option<RobustLoss>,
}

/// Why the fit gives no answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MlFailure {
    /// More unknowns than the data determine, or normal equations that are singular at the
    /// solution (no covariance).
    Underdetermined,
    /// Still moving when its iteration bound was reached: its last iterate is no answer.
    NotConverged {
        /// Which loop: "Levenberg-Marquardt" or "robust reweighting".
        fit: &'static str,
        iterations: usize,
        /// The constant of [`crate::limits`] that bounds it.
        limit: &'static str,
    },
}

/// How many iterations each loop of the fit may take.
#[derive(Debug, Clone, Copy)]
struct IterationBounds {
    /// Levenberg-Marquardt iterations of one minimisation.
    steps: usize,
    /// Reweighting rounds of a robust fit.
    rounds: usize,
}

impl IterationBounds {
    const LIMITS: Self = Self {
        steps: MAX_ML_ITERATIONS,
        rounds: MAX_ROBUST_ROUNDS,
    };
}

/// The solution of the fit.
#[derive(Debug, Clone, PartialEq)]
pub struct MlFit {
    pub direction: Vector3<f64>,
    /// The axis point nearest the origin.
    pub point: Vector3<f64>,
    /// Angle of every pose, radians (`angles[0]` = 0).
    pub angles: Vec<f64>,
    /// Marker positions in the reference pose.
    pub markers: Vec<Vector3<f64>>,
    /// Measured minus modelled position, per observation, mm.
    pub residuals: Vec<Vector3<f64>>,
    /// Robust weight per observation (1 without a robust loss).
    pub weights: Vec<f64>,
    /// The noise relative to the observations' information: 1 when their covariance was
    /// given, else estimated from the residuals (then a per-sample sigma in mm, for unit
    /// information per sample).
    pub scale: f64,
    pub scale_estimated: bool,
    /// Residual degrees of freedom: coordinates observed minus unknowns.
    pub dof: usize,
    pub covariance: AxisCovariance,
    /// The covariance of the angles of poses 1..n, rad^2.
    pub angle_covariance: DMatrix<f64>,
    pub iterations: usize,
}

/// The current estimate.
#[derive(Debug, Clone)]
struct State {
    e: Vector3<f64>,
    s: Vector3<f64>,
    angles: Vec<f64>,
    markers: Vec<Vector3<f64>>,
}

impl State {
    fn rotations(&self) -> Vec<Matrix3<f64>> {
        self.angles
            .iter()
            .map(|&a| rotation_about(&self.e, a))
            .collect()
    }

    fn residual(&self, rotations: &[Matrix3<f64>], o: &Observation) -> Vector3<f64> {
        o.position - (rotations[o.pose] * (self.markers[o.marker] - self.s) + self.s)
    }

    fn cost(&self, observations: &[Observation], weights: &[f64]) -> f64 {
        let rotations = self.rotations();
        observations
            .iter()
            .zip(weights)
            .map(|(o, w)| {
                let r = self.residual(&rotations, o);
                w * r.dot(&(o.information * r))
            })
            .sum()
    }
}

/// The Gauss-Newton system, with the marker blocks already eliminated.
struct Reduced {
    /// Schur complement over the global unknowns (axis 4, then angles 1..n).
    schur: DMatrix<f64>,
    rhs: DVector<f64>,
    couplings: Vec<MarkerBlock>,
}

/// Per marker: the coupling W_j (globals x 3), the inverse of its damped 3 x 3 block
/// V_j = sum R^T Info R (`None` for a marker no observation sees) and the gradient b_j.
type MarkerBlock = (DMatrix<f64>, Option<Matrix3<f64>>, Vector3<f64>);

/// The normal equations at `state`, damped by `lambda` (Marquardt: diagonal scaled by 1 + lambda).
fn reduced_system(
    state: &State,
    observations: &[Observation],
    weights: &[f64],
    lambda: f64,
) -> Reduced {
    let poses = state.angles.len();
    let globals = 3 + poses;
    let basis = normal_basis(&state.e);
    let rotations = state.rotations();
    let mut u = DMatrix::<f64>::zeros(globals, globals);
    let mut b = DVector::<f64>::zeros(globals);
    let mut blocks: Vec<(DMatrix<f64>, Matrix3<f64>, Vector3<f64>)> = (0..state.markers.len())
        .map(|_| {
            (
                DMatrix::zeros(globals, 3),
                Matrix3::zeros(),
                Vector3::zeros(),
            )
        })
        .collect();
    let mut columns: [Vector3<f64>; 5] = [Vector3::zeros(); 5];
    let mut weighted: [Vector3<f64>; 5] = [Vector3::zeros(); 5];
    let mut indices: [usize; 5] = [0, 1, 2, 3, 0];
    for (o, &w) in observations.iter().zip(weights) {
        let r_k = &rotations[o.pose];
        let (sin, cos) = state.angles[o.pose].sin_cos();
        let q = state.markers[o.marker] - state.s;
        let rq = r_k * q;
        let residual = o.position - (rq + state.s);
        for (i, wi) in basis.iter().enumerate() {
            columns[i] =
                wi.cross(&q) * sin + (wi * state.e.dot(&q) + state.e * wi.dot(&q)) * (1.0 - cos);
            columns[2 + i] = wi - r_k * wi;
        }
        let count = if o.pose > 0 {
            columns[4] = state.e.cross(&rq);
            indices[4] = 3 + o.pose;
            5
        } else {
            4
        };
        let information = o.information * w;
        for a in 0..count {
            weighted[a] = information * columns[a];
        }
        for a in 0..count {
            let ia = indices[a];
            b[ia] += weighted[a].dot(&residual);
            for c in a..count {
                let v = weighted[a].dot(&columns[c]);
                u[(ia, indices[c])] += v;
                if c != a {
                    u[(indices[c], ia)] += v;
                }
            }
        }
        let (coupling, block, gradient) = &mut blocks[o.marker];
        let rt = r_k.transpose();
        for a in 0..count {
            let row = rt * weighted[a];
            for c in 0..3 {
                coupling[(indices[a], c)] += row[c];
            }
        }
        *block += rt * information * r_k;
        *gradient += rt * (information * residual);
    }
    for i in 0..globals {
        u[(i, i)] *= 1.0 + lambda;
    }
    let mut schur = u;
    let mut rhs = b;
    let couplings = blocks
        .into_iter()
        .map(|(coupling, mut block, gradient)| {
            for i in 0..3 {
                block[(i, i)] *= 1.0 + lambda;
            }
            let inverse = block.try_inverse().filter(|_| block.trace() > 0.0);
            if let Some(inverse) = &inverse {
                let coupled = &coupling * inverse;
                schur -= &coupled * coupling.transpose();
                rhs -= &coupled * gradient;
            }
            (coupling, inverse, gradient)
        })
        .collect();
    Reduced {
        schur,
        rhs,
        couplings,
    }
}

/// One damped step from `state`; `None` when the system is singular.
fn step(state: &State, reduced: &Reduced) -> Option<State> {
    let delta = reduced.schur.clone().cholesky()?.solve(&reduced.rhs);
    let basis = normal_basis(&state.e);
    let mut next = state.clone();
    next.e = (state.e + basis[0] * delta[0] + basis[1] * delta[1]).normalize();
    next.s = state.s + basis[0] * delta[2] + basis[1] * delta[3];
    for k in 1..state.angles.len() {
        next.angles[k] += delta[3 + k];
    }
    for (j, (coupling, inverse, gradient)) in reduced.couplings.iter().enumerate() {
        if let Some(inverse) = inverse {
            let back = coupling.transpose() * &delta;
            next.markers[j] += inverse * (gradient - Vector3::new(back[0], back[1], back[2]));
        }
    }
    Some(next)
}

/// The damping past which no step is tried: a step damped this much is a gradient step of
/// relative size 1e-12, so when even it does not lower the cost the iterate is a minimum to
/// the cost's rounding, which is convergence, not a failure.
const MAX_DAMPING: f64 = 1e12;

/// Levenberg-Marquardt to convergence with fixed observation weights, in at most
/// `max_iterations` iterations. It has converged when an accepted step lowers the cost by no
/// more than its rounding, or when no damped step lowers it at all (see [`MAX_DAMPING`]).
fn minimise(
    mut state: State,
    observations: &[Observation],
    weights: &[f64],
    max_iterations: usize,
) -> Result<(State, usize), MlFailure> {
    let mut lambda = 1e-6;
    let mut cost = state.cost(observations, weights);
    let mut iterations = 0;
    loop {
        if lambda >= MAX_DAMPING {
            return Ok((state, iterations));
        }
        if iterations == max_iterations {
            return Err(MlFailure::NotConverged {
                fit: "Levenberg-Marquardt",
                iterations,
                limit: "MAX_ML_ITERATIONS",
            });
        }
        iterations += 1;
        let reduced = reduced_system(&state, observations, weights, lambda);
        let Some(next) = step(&state, &reduced) else {
            lambda *= 10.0;
            continue;
        };
        let next_cost = next.cost(observations, weights);
        if next_cost <= cost {
            let improvement = cost - next_cost;
            state = next;
            cost = next_cost;
            lambda = (lambda * 0.1).max(1e-15);
            if improvement <= 1e-15 * cost.max(f64::MIN_POSITIVE) || cost == 0.0 {
                return Ok((state, iterations));
            }
        } else {
            lambda *= 10.0;
        }
    }
}

pub(crate) fn robust_weight(loss: RobustLoss, u: f64) -> f64 {
    match loss {
        RobustLoss::Huber if u <= ROBUST_THRESHOLD => 1.0,
        RobustLoss::Huber => ROBUST_THRESHOLD / u,
        RobustLoss::Cauchy => 1.0 / (1.0 + (u / ROBUST_THRESHOLD).powi(2)),
    }
}

/// Fits the axis. Every marker index in `observations` must be below `markers`, every pose
/// index below `start.angles.len()`. With `known_scale` the observations' information is
/// absolute (their covariance was given); otherwise it is relative and the noise scale is
/// estimated from the residuals. Fails when the problem has no unique solution, or when a loop
/// reaches its bound ([`MAX_ML_ITERATIONS`], [`MAX_ROBUST_ROUNDS`]) still moving.
pub fn fit_axis(
    observations: &[Observation],
    markers: usize,
    start: &MlStart,
    options: &MlOptions,
    known_scale: bool,
) -> Result<MlFit, MlFailure> {
    fit_axis_within(
        observations,
        markers,
        start,
        options,
        known_scale,
        IterationBounds::LIMITS,
    )
}

/// [`fit_axis`] under other iteration bounds (for tests of the bounds themselves).
fn fit_axis_within(
    observations: &[Observation],
    markers: usize,
    start: &MlStart,
    options: &MlOptions,
    known_scale: bool,
    bounds: IterationBounds,
) -> Result<MlFit, MlFailure> {
    let poses = start.angles.len();
    let e = start
        .direction
        .try_normalize(1e-12)
        .ok_or(MlFailure::Underdetermined)?;
    // Markers start where the reference saw them, or turned back from the first pose that did.
    let mut initial = vec![None; markers];
    for o in observations {
        if initial[o.marker].is_none() || o.pose == 0 {
            let back = rotation_about(&e, start.angles[o.pose]).transpose();
            initial[o.marker] = Some(back * (o.position - start.point) + start.point);
        }
    }
    let state = State {
        e,
        s: start.point,
        angles: start.angles.clone(),
        markers: initial
            .into_iter()
            .map(|p| p.unwrap_or_else(Vector3::zeros))
            .collect(),
    };
    let unknowns = 3 + poses + 3 * markers;
    let dof = (3 * observations.len())
        .checked_sub(unknowns)
        .ok_or(MlFailure::Underdetermined)?;

    let (mut state, mut iterations) = minimise(
        state,
        observations,
        &vec![1.0; observations.len()],
        bounds.steps,
    )?;
    let mut robust_weights = vec![1.0; observations.len()];
    let mut robust_scale = None;
    if let Some(loss) = options.robust {
        // Iteratively reweighted least squares with a robust scale, until no weight changes.
        let mut settled = false;
        for _ in 0..bounds.rounds {
            let rotations = state.rotations();
            let norms: Vec<f64> = observations
                .iter()
                .map(|o| o.whitened_norm(&state.residual(&rotations, o)))
                .collect();
            let scale = if known_scale {
                1.0
            } else {
                (median_in_place(&mut norms.clone()) / CHI3_MEDIAN).max(f64::MIN_POSITIVE)
            };
            robust_scale = Some(scale);
            let next: Vec<f64> = norms
                .iter()
                .map(|n| robust_weight(loss, n / scale))
                .collect();
            let change = next
                .iter()
                .zip(&robust_weights)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            robust_weights = next;
            let (refit, more) = minimise(state, observations, &robust_weights, bounds.steps)?;
            state = refit;
            iterations += more;
            if change < 1e-6 {
                settled = true;
                break;
            }
        }
        if !settled {
            return Err(MlFailure::NotConverged {
                fit: "robust reweighting",
                iterations: bounds.rounds,
                limit: "MAX_ROBUST_ROUNDS",
            });
        }
    }
    let scale = match (known_scale, robust_scale) {
        (true, _) => 1.0,
        (false, Some(robust)) => robust,
        (false, None) if dof > 0 => (state.cost(observations, &robust_weights) / dof as f64).sqrt(),
        (false, None) => 0.0,
    };
    let (covariance, angle_covariance) =
        global_covariance(&state, observations, &robust_weights, scale)
            .ok_or(MlFailure::Underdetermined)?;
    let point = state.s - state.e * state.s.dot(&state.e);
    let rotations = state.rotations();
    let residuals = observations
        .iter()
        .map(|o| state.residual(&rotations, o))
        .collect();
    Ok(MlFit {
        direction: state.e,
        point,
        covariance,
        angle_covariance,
        angles: state.angles,
        markers: state.markers,
        residuals,
        weights: robust_weights,
        scale,
        scale_estimated: !known_scale,
        dof,
        iterations,
    })
}

/// Whether a fitted observation lies beyond `sigmas` standard deviations of its model, under
/// its own covariance times `scale`^2.
pub fn is_outlier(o: &Observation, residual: &Vector3<f64>, scale: f64, sigmas: f64) -> bool {
    o.whitened_norm(residual) > sigmas * scale
}

/// The Cramer-Rao bound of the axis under `noise` (per sample, `samples` averaged per pose):
/// the covariance an unbiased estimator cannot beat, (J^T Info J)^-1 at the true parameters,
/// before anything is measured. `true_markers` are the reference-pose positions, `angles` the
/// true angles. `None` where the model's covariance is singular or the axis unobservable.
pub fn cramer_rao_bound(
    direction: &Vector3<f64>,
    point: &Vector3<f64>,
    angles: &[f64],
    true_markers: &[Vector3<f64>],
    samples: f64,
    noise: &NoiseModel,
) -> Option<AxisCovariance> {
    let e = direction.try_normalize(1e-12)?;
    let state = State {
        e,
        s: *point,
        angles: angles.to_vec(),
        markers: true_markers.to_vec(),
    };
    let rotations = state.rotations();
    let mut observations = Vec::with_capacity(angles.len() * true_markers.len());
    for (k, rotation) in rotations.iter().enumerate() {
        for (j, p) in true_markers.iter().enumerate() {
            let position = rotation * (p - point) + point;
            observations.push(Observation {
                pose: k,
                marker: j,
                position,
                information: noise.covariance_at(&position).try_inverse()? * samples,
            });
        }
    }
    axis_covariance(&state, &observations, &vec![1.0; observations.len()], 1.0)
}

/// scale^2 (J^T Info J)^-1 of the axis unknowns at `state`, with the position part moved from s to
/// the axis point nearest the origin (a distance t along e: the shift there is ds + t de).
fn axis_covariance(
    state: &State,
    observations: &[Observation],
    weights: &[f64],
    scale: f64,
) -> Option<AxisCovariance> {
    global_covariance(state, observations, weights, scale).map(|(axis, _)| axis)
}

/// The covariance of the axis (as [`axis_covariance`]) and of the angles of poses 1..n
/// (rad^2), from one inverse of the reduced normal equations.
fn global_covariance(
    state: &State,
    observations: &[Observation],
    weights: &[f64],
    scale: f64,
) -> Option<(AxisCovariance, DMatrix<f64>)> {
    let reduced = reduced_system(state, observations, weights, 0.0);
    let inverse = reduced.schur.cholesky()?.inverse() * (scale * scale);
    let at_s = Matrix4::from_fn(|i, j| inverse[(i, j)]);
    let angles = inverse
        .view((4, 4), (inverse.nrows() - 4, inverse.ncols() - 4))
        .into_owned();
    let at_s = AxisCovariance {
        basis: normal_basis(&state.e),
        covariance: at_s,
    };
    Some((at_s.along(-state.s.dot(&state.e)), angles))
}

#[cfg(test)]
mod tests;
