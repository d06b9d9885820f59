//! Has the robot changed? Two reports of one robot compared joint by joint, each change
//! weighed by both reports' covariances.
//!
//! Per joint the change is a 4-vector: the direction's tilt (rad) and the axis' shift (mm),
//! each along two directions normal to the old axis. Each report's covariance is in its own
//! basis and at its own point (the axis point nearest the origin), so the new one is rotated
//! into the old basis and both are moved along the axis to where their sum is smallest: the
//! place the markers pinned the axis down, inside the measured range. There the change `v`
//! and the summed covariance `S` give the Mahalanobis distance d^2 = v^T S^-1 v, which is
//! chi-squared with 4 degrees of freedom when nothing changed. A joint is flagged where d^2
//! passes the chi-squared quantile at `alpha / m` (Bonferroni over the m joints compared), so
//! that a robot that did not change is flagged in at most `alpha` of comparisons. Where every
//! flagged change is one rigid motion of all the axes (a camera set up anew, which without a
//! model no base fit tells apart), the comparison says so.

use nalgebra::{Matrix2, Matrix3, Matrix4, Rotation3, Vector3, Vector4, Vector6};
use serde::Serialize;

use super::format::COMPARISON;
use super::report::{AxisReport, DhReport, Report};
use crate::geometry::{angle_between, proper_rotation, wrap_deg};
use crate::limits::MAX_FRAME_FIT_ITERATIONS;
use crate::solver::along;
use crate::solver::statistics::{chi2_quantile_above, chi2_survival};

/// How two reports are compared.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompareOptions {
    /// The false-alarm rate for the whole robot, in (0, 1).
    pub alpha: f64,
    /// Fit the new report's frame onto the old one by the axes that did not change, instead
    /// of refusing reports measured in different frames.
    pub align: bool,
}

impl Default for CompareOptions {
    fn default() -> Self {
        Self {
            alpha: 0.001,
            align: false,
        }
    }
}

/// Why two reports cannot be compared.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CompareError {
    #[error("the reports have no joint in common (old: {old:?}, new: {new:?})")]
    NothingInCommon { old: Vec<u32>, new: Vec<u32> },
    #[error(
        "joint {joint} of the {which} report has no covariance (solved without uncertainties), so its change cannot be weighed"
    )]
    NoCovariance { joint: u32, which: &'static str },
    #[error("joint {joint}: the two reports' covariances are singular together")]
    Singular { joint: u32 },
    #[error("the reports are of different robots: their nominal DH tables differ ({detail})")]
    DifferentModels { detail: String },
    #[error(
        "the reports were measured in different frames: their robot bases are {translation_mm:.1} mm and {rotation_deg:.2} deg apart"
    )]
    DifferentFrames {
        translation_mm: f64,
        rotation_deg: f64,
    },
    #[error(
        "the frames cannot be fitted: no two non-parallel axes agree under one rigid motion (a fit needs two unchanged axes)"
    )]
    NoAlignment,
    #[error("the false-alarm rate alpha {alpha} is not between 0 and 1")]
    Alpha { alpha: f64 },
    #[error(
        "the fit of the new frame onto the old one by joints {joints:?} did not converge in {iterations} Gauss-Newton iterations \
         (limits::MAX_FRAME_FIT_ITERATIONS): compare without --align in one measurement frame, or check that the reports are of one robot"
    )]
    AlignmentNotConverged { joints: Vec<u32>, iterations: usize },
}

/// The change of one joint's axis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointChange {
    pub joint: u32,
    /// Angle between the old and new directions, degrees, and its standard deviation (RMS).
    pub direction_change_deg: f64,
    pub direction_std_deg: f64,
    /// How far the new axis passes from the old one at `compared_at_mm`, and its standard
    /// deviation (RMS in the plane normal to the axis).
    pub position_change_mm: f64,
    pub position_std_mm: f64,
    /// The point of the old axis where positions are compared (old report's frame, mm).
    pub compared_at_mm: [f64; 3],
    /// Mahalanobis distance squared of the 4-vector change; chi-squared, 4 dof, when nothing
    /// changed.
    pub d2: f64,
    /// The chance of a d^2 at least this large when nothing changed.
    pub p_value: f64,
    /// d^2 beyond the robot-wide threshold.
    pub significant: bool,
}

/// The change of one DH parameter, for information (the verdict rests on the axes).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DhChange {
    pub joint: u32,
    pub parameter: &'static str,
    pub old: f64,
    pub new: f64,
    pub change: f64,
    /// Both reports' standard deviations combined, where both give one.
    pub std: Option<f64>,
}

/// The rigid motion that carries the new report's frame onto the old one (`--align`, or the
/// one that would).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Alignment {
    /// 4 x 4, row-major, mm.
    pub old_from_new: [[f64; 4]; 4],
    pub rotation_deg: f64,
    pub translation_mm: f64,
    /// The joints the fit used: those consistent with it.
    pub joints: Vec<u32>,
}

/// The comparison, as `compare` prints it and writes it as JSON.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// "axiscal-comparison", and the format's major version (see [`super::format`]).
    pub format: &'static str,
    pub format_version: u32,
    pub alpha: f64,
    /// The d^2 above which a joint is flagged: chi-squared (4 dof) quantile at 1 - alpha / m.
    pub threshold_d2: f64,
    pub joints: Vec<JointChange>,
    /// Joints that only one report holds: listed, not compared.
    pub only_old: Vec<u32>,
    pub only_new: Vec<u32>,
    pub dh: Vec<DhChange>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alignment: Option<Alignment>,
    /// Without `--align`, where joints were flagged: the one rigid motion that lays every
    /// compared axis on its old one within its uncertainty. The measurement frame (the
    /// camera) moved, not the robot, as far as the axes tell.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub one_rigid_motion: Option<Alignment>,
    /// The joints flagged.
    pub changed: Vec<u32>,
}

/// One axis as compared: direction, point, basis and covariance (at `point`).
#[derive(Debug, Clone, Copy)]
struct Axis {
    direction: Vector3<f64>,
    point: Vector3<f64>,
    basis: [Vector3<f64>; 2],
    covariance: Matrix4<f64>,
}

impl Axis {
    fn of(report: &AxisReport, which: &'static str) -> Result<Self, CompareError> {
        let missing = CompareError::NoCovariance {
            joint: report.joint,
            which,
        };
        let (Some(c), Some(b)) = (report.covariance, report.covariance_basis) else {
            return Err(missing);
        };
        Ok(Self {
            direction: Vector3::from(report.direction).normalize(),
            point: Vector3::from(report.point),
            basis: [Vector3::from(b[0]), Vector3::from(b[1])],
            covariance: Matrix4::from_fn(|i, j| c[i][j]),
        })
    }

    fn moved(&self, old_from_new: &Rotation3<f64>, translation: &Vector3<f64>) -> Self {
        Self {
            direction: old_from_new * self.direction,
            point: old_from_new * self.point + translation,
            basis: self.basis.map(|b| old_from_new * b),
            covariance: self.covariance,
        }
    }

    /// Where along the axis (from `point`) the position is best known.
    fn precision_centre(&self) -> Vector3<f64> {
        self.point + self.direction * best_offset(&self.covariance)
    }
}

/// The offset along the axis that minimises the trace of the shift covariance.
fn best_offset(covariance: &Matrix4<f64>) -> f64 {
    let tilt = covariance[(0, 0)] + covariance[(1, 1)];
    let cross = covariance[(2, 0)] + covariance[(3, 1)];
    if tilt > 0.0 { -cross / tilt } else { 0.0 }
}

/// The change from `old` to `new` (both in the old frame) and its covariance.
fn change(old: &Axis, new: &Axis) -> (Vector4<f64>, Matrix4<f64>, Vector3<f64>) {
    let mut new = *new;
    if new.direction.dot(&old.direction) < 0.0 {
        new.direction = -new.direction;
    }
    // The new covariance's basis coordinates, in the old basis.
    let r = Matrix2::from_fn(|i, j| old.basis[i].dot(&new.basis[j]));
    let mut t = Matrix4::zeros();
    t.fixed_view_mut::<2, 2>(0, 0).copy_from(&r);
    t.fixed_view_mut::<2, 2>(2, 2).copy_from(&r);
    let new_covariance = t * new.covariance * t.transpose();
    // Both at the old point: the new axis' point nearest it is this far along the new axis.
    let offset = (old.point - new.point).dot(&new.direction);
    let at_old_point = old.covariance + along(&new_covariance, offset);
    let best = best_offset(&at_old_point);
    let summed = along(&at_old_point, best);
    let on_old = old.point + old.direction * best;
    let on_new = new.point + new.direction * (on_old - new.point).dot(&new.direction);
    let tilt = new.direction - old.direction;
    let shift = on_new - on_old;
    let v = Vector4::new(
        old.basis[0].dot(&tilt),
        old.basis[1].dot(&tilt),
        old.basis[0].dot(&shift),
        old.basis[1].dot(&shift),
    );
    (v, summed, on_old)
}

fn joint_change(
    joint: u32,
    old: &Axis,
    new: &Axis,
    threshold_d2: f64,
) -> Result<JointChange, CompareError> {
    let (v, s, at) = change(old, new);
    let d2 = s
        .cholesky()
        .map(|c| v.dot(&c.solve(&v)))
        .ok_or(CompareError::Singular { joint })?;
    let shift = Vector3::from([v[2], v[3], 0.0]);
    Ok(JointChange {
        joint,
        direction_change_deg: angle_between(&old.direction, &new.direction)
            .min(angle_between(&old.direction, &-new.direction))
            .to_degrees(),
        direction_std_deg: (s[(0, 0)] + s[(1, 1)]).sqrt().to_degrees(),
        position_change_mm: shift.norm(),
        position_std_mm: (s[(2, 2)] + s[(3, 3)]).sqrt(),
        compared_at_mm: at.into(),
        d2,
        p_value: chi2_survival(d2, 4),
        significant: d2 > threshold_d2,
    })
}

/// The DH parameters both reports give, with their changes.
fn dh_changes(old: &[DhReport], new: &[DhReport]) -> Vec<DhChange> {
    type Get = fn(&DhReport) -> (Option<f64>, Option<f64>);
    let parameters: [(&str, Get, bool); 5] = [
        ("a_mm", |r| (r.a_mm, r.a_std_mm), false),
        ("b_mm", |r| (r.b_mm, r.b_std_mm), false),
        ("alpha_deg", |r| (r.alpha_deg, r.alpha_std_deg), true),
        ("beta_deg", |r| (r.beta_deg, r.beta_std_deg), true),
        ("theta_deg", |r| (r.theta_deg, r.theta_std_deg), true),
    ];
    let mut changes = Vec::new();
    for o in old {
        let Some(n) = new.iter().find(|n| n.joint == o.joint) else {
            continue;
        };
        for (parameter, get, angle) in parameters {
            let ((Some(a), sa), (Some(b), sb)) = (get(o), get(n)) else {
                continue;
            };
            let change = if angle { wrap_deg(b - a) } else { b - a };
            changes.push(DhChange {
                joint: o.joint,
                parameter,
                old: a,
                new: b,
                change,
                std: sa.zip(sb).map(|(sa, sb)| sa.hypot(sb)),
            });
        }
    }
    changes
}

/// Refuses reports of different robots (nominal DH tables that differ), and, without an
/// alignment, reports whose robot bases sit apart in their measurement frames.
fn check_same_setup(old: &Report, new: &Report, align: bool) -> Result<(), CompareError> {
    let (Some(a), Some(b)) = (&old.nominal, &new.nominal) else {
        return Ok(());
    };
    let value = |r: &DhReport| [r.a_mm, r.b_mm, r.alpha_deg, r.beta_deg];
    for row in &a.dh {
        let Some(other) = b.dh.iter().find(|o| o.joint == row.joint) else {
            continue;
        };
        for (x, y) in value(row).iter().zip(value(other)) {
            let differs = match (x, y) {
                (Some(x), Some(y)) => (x - y).abs() > 1e-6,
                (None, None) => false,
                _ => true,
            };
            if differs {
                return Err(CompareError::DifferentModels {
                    detail: format!(
                        "joint {}: {} in {}, {} in {}",
                        row.joint,
                        shown(*x),
                        a.model,
                        shown(y),
                        b.model
                    ),
                });
            }
        }
    }
    if align {
        return Ok(());
    }
    if let (Some(x), Some(y)) = (
        a.measurement_from_base_isometry(),
        b.measurement_from_base_isometry(),
    ) {
        let apart = x.inverse() * y;
        let (translation_mm, rotation_deg) = (
            apart.translation.vector.norm(),
            apart.rotation.angle().to_degrees(),
        );
        // A recalibration moves the fitted base by far less; a camera set up anew, by much more.
        if translation_mm > FRAME_TOLERANCE_MM || rotation_deg > FRAME_TOLERANCE_DEG {
            return Err(CompareError::DifferentFrames {
                translation_mm,
                rotation_deg,
            });
        }
    }
    Ok(())
}

/// Robot bases further apart than this are taken for different measurement frames.
pub const FRAME_TOLERANCE_MM: f64 = 10.0;
pub const FRAME_TOLERANCE_DEG: f64 = 1.0;

fn shown(value: Option<f64>) -> String {
    value.map_or_else(|| "none".to_string(), |v| format!("{v}"))
}

/// Compares `new` with `old`, joint by joint.
pub fn compare(
    old: &Report,
    new: &Report,
    options: &CompareOptions,
) -> Result<Comparison, CompareError> {
    if !(options.alpha > 0.0 && options.alpha < 1.0) {
        return Err(CompareError::Alpha {
            alpha: options.alpha,
        });
    }
    check_same_setup(old, new, options.align)?;
    let common: Vec<u32> = old
        .axes
        .iter()
        .map(|a| a.joint)
        .filter(|j| new.axes.iter().any(|b| b.joint == *j))
        .collect();
    let joints_of = |r: &Report| r.axes.iter().map(|a| a.joint).collect::<Vec<_>>();
    if common.is_empty() {
        return Err(CompareError::NothingInCommon {
            old: joints_of(old),
            new: joints_of(new),
        });
    }
    let pairs: Vec<(u32, Axis, Axis)> = common
        .iter()
        .map(|&joint| {
            let find = |r: &Report, which| {
                r.axes
                    .iter()
                    .find(|a| a.joint == joint)
                    .map(|a| Axis::of(a, which))
                    .expect("a common joint")
            };
            Ok((joint, find(old, "old")?, find(new, "new")?))
        })
        .collect::<Result<_, CompareError>>()?;
    let threshold_d2 = chi2_quantile_above(options.alpha / common.len() as f64, 4);
    let (pairs, alignment) = if options.align {
        let fit = align(&pairs, options.alpha)?;
        let moved = pairs
            .iter()
            .map(|(j, o, n)| (*j, *o, n.moved(&fit.rotation, &fit.translation)))
            .collect::<Vec<_>>();
        (moved, Some(fit.alignment()))
    } else {
        (pairs, None)
    };
    let joints = pairs
        .iter()
        .map(|(j, o, n)| joint_change(*j, o, n, threshold_d2))
        .collect::<Result<Vec<_>, _>>()?;
    let changed: Vec<u32> = joints
        .iter()
        .filter(|c| c.significant)
        .map(|c| c.joint)
        .collect();
    let one_motion = if alignment.is_none() && !changed.is_empty() {
        one_rigid_motion(&pairs, options.alpha, threshold_d2)
    } else {
        None
    };
    let only = |a: &Report, b: &Report| {
        joints_of(a)
            .into_iter()
            .filter(|j| !b.axes.iter().any(|x| x.joint == *j))
            .collect::<Vec<_>>()
    };
    Ok(Comparison {
        format: COMPARISON.name,
        format_version: COMPARISON.version,
        alpha: options.alpha,
        threshold_d2,
        joints,
        only_old: only(old, new),
        only_new: only(new, old),
        dh: dh_changes(&old.dh, &new.dh),
        alignment,
        one_rigid_motion: one_motion,
        changed,
    })
}

/// The rigid motion old <- new fitted to the axes of `pairs` that did not change: the
/// largest set of joints (with two non-parallel axes) that one rigid motion lays on their old
/// axes within their uncertainty, its summed d^2 under chi-squared with 4 m - 6 degrees of
/// freedom at `alpha`; of sets that large, the best fitting. A joint that moved fits no such
/// set, so it cannot drag the fit. Every subset is tried: robots have a handful of joints.
fn align(pairs: &[(u32, Axis, Axis)], alpha: f64) -> Result<RigidFit, CompareError> {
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
    pairs: &[(u32, Axis, Axis)],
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
fn one_rigid_motion(
    pairs: &[(u32, Axis, Axis)],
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
    fn alignment(self) -> Alignment {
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
struct RigidFit {
    rotation: Rotation3<f64>,
    translation: Vector3<f64>,
    joints: Vec<u32>,
}

/// The joints that `--align` tries subsets of (2^n fits), at most.
const MAX_ALIGNED_JOINTS: usize = 12;

/// Whether the old axes of `indices` include two more than 10 degrees from parallel.
fn non_parallel(indices: &[usize], pairs: &[(u32, Axis, Axis)]) -> bool {
    indices.iter().any(|&a| {
        indices.iter().any(|&b| {
            let angle = angle_between(&pairs[a].1.direction, &pairs[b].1.direction).to_degrees();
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
fn fit_lines(
    indices: &[usize],
    pairs: &[(u32, Axis, Axis)],
) -> Result<Option<Motion>, CompareError> {
    fit_lines_within(indices, pairs, MAX_FRAME_FIT_ITERATIONS)
}

/// [`fit_lines`] in at most `max_iterations` Gauss-Newton iterations.
fn fit_lines_within(
    indices: &[usize],
    pairs: &[(u32, Axis, Axis)],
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
    pairs: &[(u32, Axis, Axis)],
    max_iterations: usize,
) -> Option<(Rotation3<f64>, Vector3<f64>, bool)> {
    // Directions are taken as they are: each report orients its axes by the joint's turning
    // sense, which no change of frame reverses.
    let points: Vec<(Vector3<f64>, Vector3<f64>)> = indices
        .iter()
        .flat_map(|&k| {
            let (_, old, new) = &pairs[k];
            let (qo, qn) = (old.precision_centre(), new.precision_centre());
            [-1.0, 1.0].map(|s| {
                (
                    qo + old.direction * (s * START_LENGTH_MM),
                    qn + new.direction * (s * START_LENGTH_MM),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_frame_fit_still_moving_at_its_bound_is_an_error() {
        let covariance = Matrix4::from_diagonal(&Vector4::new(1e-6, 1e-6, 1e-2, 1e-2));
        let turn = Rotation3::from_euler_angles(0.01, -0.02, 0.03);
        let shift = Vector3::new(4.0, -2.0, 7.0);
        let pairs: Vec<(u32, Axis, Axis)> = [
            ([1.0, 0.0, 0.0], [0.0, 0.0, 0.0], 0.0),
            ([0.0, 0.0, 1.0], [0.0, 300.0, 0.0], 0.3),
            ([0.0, 1.0, 0.2], [200.0, 0.0, 500.0], -0.5),
        ]
        .into_iter()
        .enumerate()
        .map(|(i, (direction, point, wobble))| {
            let old = axis(direction, point, covariance);
            let moved = turn * (old.point + Vector3::new(wobble, -wobble, 0.0)) + shift;
            let new = axis((turn * old.direction).into(), moved.into(), covariance);
            (i as u32 + 1, old, new)
        })
        .collect();
        assert!(matches!(
            fit_lines_within(&[0, 1, 2], &pairs, 1),
            Err(CompareError::AlignmentNotConverged { iterations: 1, ref joints }) if joints == &[1, 2, 3]
        ));
        let (rotation, _) = fit_lines(&[0, 1, 2], &pairs)
            .expect("converges")
            .expect("three axes fix the motion");
        // old <- new undoes the turn (2 degrees), but for what the 0.5 mm misfits tilt.
        assert!(
            (rotation * turn).angle() < 5e-3,
            "{}",
            (rotation * turn).angle()
        );
    }

    fn axis(direction: [f64; 3], point: [f64; 3], covariance: Matrix4<f64>) -> Axis {
        let direction = Vector3::from(direction).normalize();
        Axis {
            direction,
            point: point.into(),
            basis: crate::geometry::normal_basis(&direction),
            covariance,
        }
    }

    #[test]
    fn a_known_change_gives_its_closed_form_distance() {
        // Tilt variance 1e-6 rad^2 and shift variance 0.01 mm^2 each, uncorrelated, in both.
        let c = Matrix4::from_diagonal(&Vector4::new(1e-6, 1e-6, 0.01, 0.01));
        let old = axis([0.0, 0.0, 1.0], [0.0, 0.0, 0.0], c);
        // Shifted 0.3 mm along x: d^2 = 0.3^2 / (2 * 0.01) = 4.5.
        let shifted = axis([0.0, 0.0, 1.0], [0.3, 0.0, 0.0], c);
        let change = joint_change(1, &old, &shifted, 18.0).expect("compares");
        assert!((change.d2 - 4.5).abs() < 1e-9, "{}", change.d2);
        assert!((change.position_change_mm - 0.3).abs() < 1e-12);
        assert!((change.position_std_mm - 0.2).abs() < 1e-12);
        assert!(!change.significant);
        // Tilted 0.005 rad: d^2 = 0.005^2 / 2e-6 = 12.5, and the angle is 0.005 rad.
        let tilted = axis([0.005, 0.0, 1.0], [0.0, 0.0, 0.0], c);
        let change = joint_change(1, &old, &tilted, 12.0).expect("compares");
        assert!((change.d2 - 12.5).abs() < 1e-3, "{}", change.d2);
        assert!((change.direction_change_deg - 0.005f64.atan().to_degrees()).abs() < 1e-9);
        assert!(change.significant);
        // A reversed direction is the same axis.
        let reversed = axis([0.0, 0.0, -1.0], [0.0, 0.0, 0.0], c);
        assert!(joint_change(1, &old, &reversed, 18.0).expect("compares").d2 < 1e-12);
    }

    #[test]
    fn covariances_are_compared_where_the_axis_is_best_known() {
        // Known best 500 mm along the axis: the shift there is s + 500 t, with no tilt-shift
        // correlation there. The same covariance expressed at the origin correlates them.
        let at_markers = Matrix4::from_diagonal(&Vector4::new(1e-6, 1e-6, 0.01, 0.01));
        let at_origin = along(&at_markers, -500.0);
        let old = axis([0.0, 0.0, 1.0], [0.0, 0.0, 0.0], at_origin);
        assert!((old.precision_centre() - Vector3::new(0.0, 0.0, 500.0)).norm() < 1e-9);
        // A new axis through the same point 500 mm up but shifted 0.3 mm there.
        let new = axis([0.0, 0.0, 1.0], [0.3, 0.0, 0.0], at_origin);
        let change = joint_change(1, &old, &new, 18.0).expect("compares");
        assert!((change.compared_at_mm[2] - 500.0).abs() < 1e-6);
        assert!((change.d2 - 4.5).abs() < 1e-6, "{}", change.d2);
    }

    #[test]
    fn a_rigid_motion_is_recovered_from_the_axes() {
        let c = Matrix4::from_diagonal(&Vector4::new(1e-8, 1e-8, 1e-4, 1e-4));
        let olds = [
            axis([0.0, 0.0, 1.0], [100.0, 0.0, 0.0], c),
            axis([1.0, 0.0, 0.0], [0.0, 200.0, 50.0], c),
            axis([0.0, 1.0, 0.2], [300.0, 0.0, 100.0], c),
        ];
        let rotation = Rotation3::new(Vector3::new(0.3, -0.2, 0.5));
        let translation = Vector3::new(250.0, -40.0, 900.0);
        // The new frame sees each axis moved by the inverse motion.
        let inverse = rotation.inverse();
        let pairs: Vec<(u32, Axis, Axis)> = olds
            .iter()
            .enumerate()
            .map(|(k, o)| {
                (
                    k as u32 + 1,
                    *o,
                    o.moved(&inverse, &(inverse * -translation)),
                )
            })
            .collect();
        let fit = align(&pairs, 0.001).expect("aligns");
        assert!((fit.rotation.matrix() - rotation.matrix()).norm() < 1e-9);
        assert!((fit.translation - translation).norm() < 1e-6);
        assert_eq!(fit.joints, [1, 2, 3]);
    }
}
