//! The frame fit of `--align`: the rigid motion that lays the new axes on the old ones where
//! they did not change, and the note that every flagged change is one such motion.

use nalgebra::{Matrix3, Rotation3, Vector3, Vector6};

use super::{Alignment, CompareError, change, joint_change, precision_centre};
use crate::geometry::{UncertainLine, angle_between, proper_rotation};
use crate::limits::MAX_FRAME_FIT_ITERATIONS;
use crate::solver::statistics::chi2_quantile_above;

/// The rigid motion old <- new fitted to the axes of `pairs` that did not change: the
/// largest set of joints (with two non-parallel axes) that one rigid motion lays on their old
/// axes within their uncertainty, its summed d^2 under chi-squared with 4 m - 6 degrees of
/// freedom at `alpha`; of sets that large, the best fitting. A joint that moved fits no such
/// set, so it cannot drag the fit. Every subset is tried: robots have a handful of joints.
pub(super) fn align(
    pairs: &[(u32, UncertainLine, UncertainLine)],
    alpha: f64,
) -> Result<RigidFit, CompareError> {
    let n = pairs.len().min(MAX_ALIGNED_JOINTS);
    let mut best: Option<(f64, RigidFit)> = None;
    for mask in 1u32..(1 << n) {
        let set: Vec<usize> = (0..n).filter(|k| mask & (1 << k) != 0).collect();
        if best.as_ref().is_some_and(|b| b.1.joints.len() > set.len()) {
            continue;
        }
        let Some((total, fit)) = consistent_fit(&set, pairs, alpha)? else {
            continue;
        };
        let better = best
            .as_ref()
            .is_none_or(|b| set.len() > b.1.joints.len() || total < b.0);
        if better {
            best = Some((total, fit));
        }
    }
    best.map(|(_, fit)| fit).ok_or(CompareError::NoAlignment)
}

/// The rigid motion that lays the new axes of `set` on their old ones, and their summed d^2
/// after it, where it does so within their uncertainty (that sum under chi-squared with
/// 4 m - 6 degrees of freedom at `alpha`); `None` for fewer than two axes, parallel axes,
/// axes that fix no motion, or a fit that leaves them apart.
fn consistent_fit(
    set: &[usize],
    pairs: &[(u32, UncertainLine, UncertainLine)],
    alpha: f64,
) -> Result<Option<(f64, RigidFit)>, CompareError> {
    if set.len() < 2 || !non_parallel(set, pairs) {
        return Ok(None);
    }
    let Some((rotation, translation)) = fit_lines(set, pairs)? else {
        return Ok(None);
    };
    let total: f64 = set
        .iter()
        .map(|&k| {
            let (joint, old, new) = &pairs[k];
            joint_change(
                *joint,
                old,
                &new.moved(&rotation, &translation),
                f64::INFINITY,
            )
            .map_or(f64::INFINITY, |c| c.d2)
        })
        .sum();
    let dof = 4 * set.len() as u32 - 6;
    if total > chi2_quantile_above(alpha, dof) {
        return Ok(None);
    }
    let joints = set.iter().map(|&k| pairs[k].0).collect();
    Ok(Some((
        total,
        RigidFit {
            rotation,
            translation,
            joints,
        },
    )))
}

/// Without `--align`, where joints were flagged: the one rigid motion that lays every
/// compared axis on its old one within its uncertainty (their summed d^2, and each joint's
/// own test), if there is one. Then the axes tell a
/// camera that moved, not a robot that changed (the DH parameters would not have moved).
pub(super) fn one_rigid_motion(
    pairs: &[(u32, UncertainLine, UncertainLine)],
    alpha: f64,
    threshold_d2: f64,
) -> Option<Alignment> {
    let all: Vec<usize> = (0..pairs.len()).collect();
    // A fit that does not converge says nothing either way: no note.
    let (_, fit) = consistent_fit(&all, pairs, alpha).ok()??;
    // And after it no joint is flagged.
    let cleared = pairs.iter().all(|(joint, old, new)| {
        joint_change(
            *joint,
            old,
            &new.moved(&fit.rotation, &fit.translation),
            threshold_d2,
        )
        .is_ok_and(|c| !c.significant)
    });
    cleared.then(|| fit.alignment())
}

impl RigidFit {
    /// The fit as the comparison reports it.
    pub(super) fn alignment(self) -> Alignment {
        let mut h = [[0.0; 4]; 4];
        for (i, row) in h.iter_mut().enumerate().take(3) {
            for (j, cell) in row.iter_mut().enumerate().take(3) {
                *cell = self.rotation[(i, j)];
            }
            row[3] = self.translation[i];
        }
        h[3][3] = 1.0;
        Alignment {
            old_from_new: h,
            rotation_deg: nalgebra::UnitQuaternion::from_rotation_matrix(&self.rotation)
                .angle()
                .to_degrees(),
            translation_mm: self.translation.norm(),
            joints: self.joints,
        }
    }
}

/// A rigid motion: a rotation, then a translation (mm).
type Motion = (Rotation3<f64>, Vector3<f64>);

/// The rigid motion old <- new that `--align` found, and the joints it fits.
pub(super) struct RigidFit {
    pub(super) rotation: Rotation3<f64>,
    pub(super) translation: Vector3<f64>,
    pub(super) joints: Vec<u32>,
}

/// The joints that `--align` tries subsets of (2^n fits), at most.
const MAX_ALIGNED_JOINTS: usize = 12;

/// Whether the old axes of `indices` include two more than 10 degrees from parallel.
fn non_parallel(indices: &[usize], pairs: &[(u32, UncertainLine, UncertainLine)]) -> bool {
    indices.iter().any(|&a| {
        indices.iter().any(|&b| {
            let angle =
                angle_between(&pairs[a].1.line.direction, &pairs[b].1.line.direction).to_degrees();
            (10.0..170.0).contains(&angle)
        })
    })
}

/// Half the length, mm, of the stretch of each axis that starts the fit (Kabsch on its ends).
const START_LENGTH_MM: f64 = 100.0;

/// The rigid motion that best lays the new axes of `indices` on the old ones: the sum of
/// their d^2 (each change whitened by its summed covariance, as the test weighs it) is
/// minimised by Gauss-Newton, from Kabsch on a stretch of each axis around its best-known
/// point. `Ok(None)` where the axes fix no motion (singular), an error where the fit is still
/// moving after [`MAX_FRAME_FIT_ITERATIONS`] iterations.
pub(super) fn fit_lines(
    indices: &[usize],
    pairs: &[(u32, UncertainLine, UncertainLine)],
) -> Result<Option<Motion>, CompareError> {
    fit_lines_within(indices, pairs, MAX_FRAME_FIT_ITERATIONS)
}

/// [`fit_lines`] in at most `max_iterations` Gauss-Newton iterations.
pub(super) fn fit_lines_within(
    indices: &[usize],
    pairs: &[(u32, UncertainLine, UncertainLine)],
    max_iterations: usize,
) -> Result<Option<Motion>, CompareError> {
    match gauss_newton_lines(indices, pairs, max_iterations) {
        None => Ok(None),
        Some((rotation, translation, true)) => Ok(Some((rotation, translation))),
        Some((_, _, false)) => Err(CompareError::AlignmentNotConverged {
            joints: indices.iter().map(|&k| pairs[k].0).collect(),
            iterations: max_iterations,
        }),
    }
}

/// The iteration of [`fit_lines`]: its last iterate and whether it converged; `None` where a
/// system is singular.
fn gauss_newton_lines(
    indices: &[usize],
    pairs: &[(u32, UncertainLine, UncertainLine)],
    max_iterations: usize,
) -> Option<(Rotation3<f64>, Vector3<f64>, bool)> {
    // Directions are taken as they are: each report orients its axes by the joint's turning
    // sense, which no change of frame reverses.
    let points: Vec<(Vector3<f64>, Vector3<f64>)> = indices
        .iter()
        .flat_map(|&k| {
            let (_, old, new) = &pairs[k];
            let (qo, qn) = (precision_centre(old), precision_centre(new));
            [-1.0, 1.0].map(|s| {
                (
                    qo + old.line.direction * (s * START_LENGTH_MM),
                    qn + new.line.direction * (s * START_LENGTH_MM),
                )
            })
        })
        .collect();
    let n = points.len() as f64;
    let centre_old = points.iter().map(|p| p.0).sum::<Vector3<f64>>() / n;
    let centre_new = points.iter().map(|p| p.1).sum::<Vector3<f64>>() / n;
    let h: Matrix3<f64> = points
        .iter()
        .map(|(o, m)| (o - centre_old) * (m - centre_new).transpose())
        .sum();
    let mut rotation = Rotation3::from_matrix_unchecked(proper_rotation(&h)?);
    let mut translation = centre_old - rotation * centre_new;
    let residuals = |rotation: &Rotation3<f64>, translation: &Vector3<f64>| -> Option<Vec<f64>> {
        let mut out = Vec::with_capacity(4 * indices.len());
        for &k in indices {
            let (_, old, new) = &pairs[k];
            let (v, s, _) = change(old, &new.moved(rotation, translation));
            let whitened = s.cholesky()?.l().solve_lower_triangular(&v)?;
            out.extend(whitened.iter());
        }
        Some(out)
    };
    const STEP: f64 = 1e-7;
    for _ in 0..max_iterations {
        let r0 = residuals(&rotation, &translation)?;
        let moved = |delta: &Vector6<f64>| {
            let turn = Rotation3::new(Vector3::new(delta[0], delta[1], delta[2]));
            (
                turn * rotation,
                turn * translation + Vector3::new(delta[3], delta[4], delta[5]),
            )
        };
        let mut j = nalgebra::DMatrix::zeros(r0.len(), 6);
        for k in 0..6 {
            let mut delta = Vector6::zeros();
            // Turns in radians, shifts in mm: steps of like effect 100 mm from the origin.
            delta[k] = if k < 3 { STEP } else { STEP * 100.0 };
            let (r, t) = moved(&delta);
            for (i, (a, b)) in residuals(&r, &t)?.iter().zip(&r0).enumerate() {
                j[(i, k)] = (a - b) / delta[k];
            }
        }
        let cost: f64 = r0.iter().map(|v| v * v).sum();
        let r = nalgebra::DVector::from_vec(r0);
        let step = (j.transpose() * &j)
            .cholesky()?
            .solve(&(-(j.transpose() * r)));
        let (r, t) = moved(&Vector6::from_iterator(step.iter().copied()));
        let next_cost: f64 = residuals(&r, &t)?.iter().map(|v| v * v).sum();
        if next_cost <= cost {
            rotation = r;
            translation = t;
        }
        // Converged when the step is below rounding, or when it lowers the cost by no more
        // than the cost's rounding: the numeric Jacobian's error leaves Gauss-Newton stepping
        // about the minimum by a little, forever, where the axes do not fit exactly.
        if step.norm() < 1e-10 || next_cost >= cost * (1.0 - 1e-12) {
            return Some((rotation, translation, true));
        }
    }
    Some((rotation, translation, false))
}
