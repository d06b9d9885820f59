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

use nalgebra::{Matrix2, Matrix4, Vector3, Vector4};
use serde::Serialize;

use super::format::COMPARISON;
use super::report::{AxisReport, DhReport, Report};
use crate::geometry::{UncertainLine, angle_between, wrap_deg};
use crate::solver::along;
use crate::solver::statistics::{chi2_quantile_above, chi2_survival};

mod alignment;

use alignment::{align, one_rigid_motion};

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

/// The axis of `report` with its covariance; `which` report it is names it in the error where
/// it has none.
fn uncertain_axis(report: &AxisReport, which: &'static str) -> Result<UncertainLine, CompareError> {
    report.uncertain_line().ok_or(CompareError::NoCovariance {
        joint: report.joint,
        which,
    })
}

/// Where along the axis (from its point) the position is best known.
fn precision_centre(axis: &UncertainLine) -> Vector3<f64> {
    axis.line.point + axis.line.direction * best_offset(&axis.covariance)
}

/// The offset along the axis that minimises the trace of the shift covariance.
fn best_offset(covariance: &Matrix4<f64>) -> f64 {
    let tilt = covariance[(0, 0)] + covariance[(1, 1)];
    let cross = covariance[(2, 0)] + covariance[(3, 1)];
    if tilt > 0.0 { -cross / tilt } else { 0.0 }
}

/// The change from `old` to `new` (both in the old frame) and its covariance.
fn change(old: &UncertainLine, new: &UncertainLine) -> (Vector4<f64>, Matrix4<f64>, Vector3<f64>) {
    let mut new = *new;
    if new.line.direction.dot(&old.line.direction) < 0.0 {
        new.line.direction = -new.line.direction;
    }
    // The new covariance's basis coordinates, in the old basis.
    let r = Matrix2::from_fn(|i, j| old.basis[i].dot(&new.basis[j]));
    let mut t = Matrix4::zeros();
    t.fixed_view_mut::<2, 2>(0, 0).copy_from(&r);
    t.fixed_view_mut::<2, 2>(2, 2).copy_from(&r);
    let new_covariance = t * new.covariance * t.transpose();
    // Both at the old point: the new axis' point nearest it is this far along the new axis.
    let offset = (old.line.point - new.line.point).dot(&new.line.direction);
    let at_old_point = old.covariance + along(&new_covariance, offset);
    let best = best_offset(&at_old_point);
    let summed = along(&at_old_point, best);
    let on_old = old.line.point + old.line.direction * best;
    let on_new =
        new.line.point + new.line.direction * (on_old - new.line.point).dot(&new.line.direction);
    let tilt = new.line.direction - old.line.direction;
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
    old: &UncertainLine,
    new: &UncertainLine,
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
        direction_change_deg: angle_between(&old.line.direction, &new.line.direction)
            .min(angle_between(&old.line.direction, &-new.line.direction))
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
    let pairs: Vec<(u32, UncertainLine, UncertainLine)> = common
        .iter()
        .map(|&joint| {
            let find = |r: &Report, which| {
                r.axes
                    .iter()
                    .find(|a| a.joint == joint)
                    .map(|a| uncertain_axis(a, which))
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

#[cfg(test)]
mod tests;
