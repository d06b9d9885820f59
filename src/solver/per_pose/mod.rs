//! The per-pose pipeline of the paper, per joint: a rotation for every pose against the
//! reference, its axis from the linear invariants, the normalised mean direction (eq. 8) and the
//! axis point (eq. 9-10, corrected). The paper estimates each rotation by least squares and
//! polar filtering; `kabsch` by the optimal rotation. The rest is shared.

use std::collections::HashMap;

use nalgebra::{Matrix3, Vector3};

mod single_pose;

pub use single_pose::{
    RotationFailure, RotationFit, fit_rotation, fit_rotation_kabsch, kabsch_rotation,
};

use super::checks::{SeenMarker, centred, cloud_singular_values, condition_number, rigidity_check};
use super::error::{JointProblem, SolveError, rigidity_reason};
use super::lsq::ThinQr;
use super::{AxisEstimate, PoseFit, RejectedPose, SampleSummary, SolveOptions};
use crate::geometry::wrap_deg;
use crate::io::measurements::{JointMeasurements, Pose};

/// Above this condition number a cloud is flat: the sign of det sum r'_j r_j^T is then noise,
/// so the optimal rotation corrects it instead of refusing the pose as mirrored. Fixed, not
/// `--max-condition`, which only says what the paper's method accepts.
pub const FLAT_CONDITION: f64 = 20.0;

/// Which point the last row of eq. 10a, e^T s0 = 0, takes the axis point nearest (see
/// [`axis_point`]: the choice moves the line).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AxisPin {
    /// The paper's: the measurement frame's origin.
    MeasurementOrigin,
    /// The centre of the joint's markers (their mean over the poses used, rounded to the mm).
    DataCentre,
}

/// How each pose's rotation from the reference is estimated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RotationEstimator {
    /// The paper's: unconstrained least squares for Q, then its polar factor.
    LeastSquaresPolar,
    /// The optimal rotation: the det-corrected polar factor of sum r'_j r_j^T.
    Kabsch,
}

impl RotationEstimator {
    /// Markers a pose needs: the paper's m > 3 for an overdetermined Q; three non-collinear
    /// markers fix a rotation.
    pub fn min_markers(self) -> usize {
        match self {
            RotationEstimator::LeastSquaresPolar => 4,
            RotationEstimator::Kabsch => 3,
        }
    }

    /// Where eq. 10a pins the axis point: the paper's method as the paper states it, in the
    /// measurement frame; Kabsch at the markers, where the axis is observed and where a seeded
    /// study (README, The method) finds its line 1.1 to 3.7 times more accurate so pinned.
    pub fn axis_pin(self) -> AxisPin {
        match self {
            RotationEstimator::LeastSquaresPolar => AxisPin::MeasurementOrigin,
            RotationEstimator::Kabsch => AxisPin::DataCentre,
        }
    }

    /// The degeneracy that matters: least squares for Q needs a cloud that is not flat
    /// (s1 / s3); the optimal rotation only one that is not a line (s1 / s2).
    fn conditioning(self, singular_values: &[f64; 3]) -> f64 {
        match self {
            RotationEstimator::LeastSquaresPolar => condition_number(singular_values),
            RotationEstimator::Kabsch => {
                if singular_values[1] == 0.0 {
                    f64::INFINITY
                } else {
                    singular_values[0] / singular_values[1]
                }
            }
        }
    }
}

/// The unconstrained least-squares map Q~ minimising sum |Q r_j - r'_j|^2 (eq. 1-4).
///
/// Row i of Q solves A q_i = (r'_j)_i with A the m x 3 matrix of reference vectors r_j, so the
/// one QR of A in `qr` serves all three rows. `moved[j]` pairs with row j of A.
pub fn least_squares_map(qr: &ThinQr, moved: &[Vector3<f64>]) -> Option<Matrix3<f64>> {
    let mut q = Matrix3::zeros();
    let mut rhs = vec![0.0; moved.len()];
    for row in 0..3 {
        for (slot, r) in rhs.iter_mut().zip(moved) {
            *slot = r[row];
        }
        let solution = qr.solve_in_place(&mut rhs)?;
        q.set_row(row, &solution.transpose());
    }
    Some(q)
}

/// The right-hand side b_k of eq. 10b, with the sign corrected (docs/method.md): from
/// x' = O (x - s0) + s0 + d e and e^T O = e^T, d = e^T (c'_k - c) and
/// (O - I) s0 = O c - c' + d e.
pub fn axis_point_rhs(
    rotation: &Matrix3<f64>,
    reference_centroid: &Vector3<f64>,
    centroid: &Vector3<f64>,
    direction: &Vector3<f64>,
) -> Vector3<f64> {
    let axial_shift = (centroid - reference_centroid).dot(direction);
    rotation * reference_centroid - centroid + direction * axial_shift
}

/// Least-squares solution of the stacked (3n+1) x 3 system of eq. 9-10a: rows O_k - I with
/// right-hand sides `rhs[k]`, and e^T s0 = e^T `pin`, which picks the axis point nearest `pin`
/// (the paper's e^T s0 = 0 for a pin at the origin).
///
/// With noise the rows O_k - I are not exactly singular along e, so the pin moves the line,
/// not only the point on it: by about the tilt between the per-pose axes and their mean times
/// the pin's distance along the axis from the markers.
pub fn axis_point(
    rotations: &[Matrix3<f64>],
    rhs: &[Vector3<f64>],
    direction: &Vector3<f64>,
    pin: &Vector3<f64>,
) -> Option<Vector3<f64>> {
    let mut rows = Vec::with_capacity(3 * rotations.len() + 1);
    let mut b = Vec::with_capacity(3 * rotations.len() + 1);
    for (o, bk) in rotations.iter().zip(rhs) {
        let a = o - Matrix3::identity();
        for i in 0..3 {
            rows.push(a.row(i).transpose());
            b.push(bk[i]);
        }
    }
    rows.push(*direction);
    b.push(direction.dot(pin));
    ThinQr::new(&rows)?.solve_in_place(&mut b)
}

/// The normalised mean of the per-pose directions (eq. 8).
pub fn mean_direction(directions: &[Vector3<f64>]) -> Option<Vector3<f64>> {
    let f: Vector3<f64> = directions.iter().sum();
    f.try_normalize(0.0)
}

fn marker_list(names: &[String], ids: &[usize]) -> Vec<String> {
    ids.iter().map(|&id| names[id].clone()).collect()
}

/// The centroid of the markers `ids` of a pose, and their positions relative to it.
fn centred_markers(pose: &Pose, ids: &[usize]) -> (Vector3<f64>, Vec<Vector3<f64>>) {
    let points: Vec<Vector3<f64>> = ids
        .iter()
        .filter_map(|&id| pose.markers[id].as_ref().map(|o| o.position))
        .collect();
    debug_assert_eq!(
        points.len(),
        ids.len(),
        "every id is a marker seen in the pose"
    );
    centred(&points)
}

/// The reference pose restricted to some markers, factorised once for all poses that see them.
struct ReferenceSubset {
    qr: ThinQr,
    centroid: Vector3<f64>,
    centred: Vec<Vector3<f64>>,
    /// Whether the cloud is too thin for least squares (what the optimal rotation tolerates).
    flat: bool,
}

/// A joint's poses after the rigid-body check: the consistent ones, the reference first.
#[derive(Debug, Clone)]
pub(crate) struct RigidPoses {
    pub joint: JointMeasurements,
    /// The poses left out, and why.
    pub rejected: Vec<RejectedPose>,
    /// Robust noise level of inter-marker distances across poses, mm.
    pub distance_noise_mm: f64,
}

/// The rigid-body check of a joint (see [`rigidity_check`]): each distance tested against its
/// own variance under the noise model (`options`' given one, or isotropic with a scale
/// estimated from the changes). Poses that disagree are left out with their reason; a
/// reference that is the odd one is replaced by the first consistent pose, which is said in
/// its reason. Fails only when fewer than two poses agree.
pub(crate) fn rigid_poses(
    joint: &JointMeasurements,
    marker_names: &[String],
    options: &SolveOptions,
) -> Result<RigidPoses, SolveError> {
    let noise = options.given_noise();
    let clouds: Vec<Vec<Option<SeenMarker>>> = joint
        .poses
        .iter()
        .map(|pose| {
            pose.markers
                .iter()
                .map(|o| {
                    o.as_ref().map(|o| SeenMarker {
                        position: o.position,
                        covariance: noise
                            .map_or_else(Matrix3::identity, |n| n.covariance_at(&o.position))
                            / o.effective_samples,
                    })
                })
                .collect()
        })
        .collect();
    let report = rigidity_check(&clouds, options.rigidity_sigmas, noise.is_some());
    let mut rejected: Vec<RejectedPose> = report
        .violations
        .iter()
        .map(|v| {
            let why = rigidity_reason(
                &marker_list(marker_names, &v.markers),
                v.largest_change_mm,
                v.change_std_mm,
                v.disagrees_with,
                v.compared_with,
            );
            let reason = if v.pose_index == 0 {
                format!(
                    "the reference pose is the odd one: {why}; pose {} is the reference instead",
                    joint.poses[report.reference].pose
                )
            } else {
                why
            };
            RejectedPose {
                pose: joint.poses[v.pose_index].pose,
                reason,
            }
        })
        .collect();
    rejected.sort_by_key(|r| r.pose);
    if report.consistent.len() < 2 {
        return Err(SolveError {
            joint: joint.joint,
            problem: JointProblem::NotRigid { rejected },
        });
    }
    Ok(RigidPoses {
        joint: JointMeasurements {
            joint: joint.joint,
            poses: report
                .consistent
                .iter()
                .map(|&k| joint.poses[k].clone())
                .collect(),
        },
        rejected,
        distance_noise_mm: report.noise_mm,
    })
}

/// One joint through the per-pose pipeline, after the rigid-body check; `pin` (in the data's
/// frame) is the point whose nearest axis point eq. 10a picks (the paper's: the origin).
pub fn solve_joint_per_pose(
    joint: &JointMeasurements,
    marker_names: &[String],
    estimator: RotationEstimator,
    options: &SolveOptions,
    pin: &Vector3<f64>,
) -> Result<AxisEstimate, SolveError> {
    let rigid = rigid_poses(joint, marker_names, options)?;
    let mut estimate =
        solve_rigid_joint(&rigid.joint, estimator, options, pin).map_err(|mut e| {
            if let JointProblem::NoUsablePose { rejected } = &mut e.problem {
                rejected.extend(rigid.rejected.iter().cloned());
                rejected.sort_by_key(|r| r.pose);
            }
            e
        })?;
    estimate.rejected.extend(rigid.rejected);
    estimate.rejected.sort_by_key(|r| r.pose);
    estimate.distance_noise_mm = rigid.distance_noise_mm;
    Ok(estimate)
}

/// One joint through the per-pose pipeline, its poses taken as rigid (`poses[0]` the
/// reference), the axis point pinned nearest `pin`.
pub(crate) fn solve_rigid_joint(
    joint: &JointMeasurements,
    estimator: RotationEstimator,
    options: &SolveOptions,
    pin: &Vector3<f64>,
) -> Result<AxisEstimate, SolveError> {
    let j = joint.joint;
    let fail = |problem| SolveError { joint: j, problem };
    let min_markers = estimator.min_markers();
    let reference = &joint.poses[0];
    let reference_ids: Vec<usize> = reference.seen().collect();
    if reference_ids.len() < min_markers {
        return Err(fail(JointProblem::TooFewMarkers {
            found: reference_ids.len(),
            needed: min_markers,
        }));
    }
    let (_, reference_cloud) = centred_markers(reference, &reference_ids);
    let singular_values = cloud_singular_values(&reference_cloud);
    let condition = condition_number(&singular_values);
    if estimator.conditioning(&singular_values) > options.max_condition {
        return Err(fail(match estimator {
            RotationEstimator::LeastSquaresPolar => JointProblem::FlatCloud {
                condition,
                singular_values,
                max_condition: options.max_condition,
            },
            RotationEstimator::Kabsch => JointProblem::LineCloud {
                singular_values,
                max_condition: options.max_condition,
            },
        }));
    }
    let mut rejected: Vec<RejectedPose> = Vec::new();

    let reference_command = reference.commanded_deg;
    // One QR per distinct set of markers in common with the reference; usually just one.
    let mut factorisations: HashMap<Vec<usize>, Option<ReferenceSubset>> = HashMap::new();
    let mut fits: Vec<PoseFit> = Vec::new();
    for pose in joint.poses.iter().skip(1) {
        let reject = |reason: String| RejectedPose {
            pose: pose.pose,
            reason,
        };
        let common: Vec<usize> = reference_ids
            .iter()
            .copied()
            .filter(|&id| pose.markers[id].is_some())
            .collect();
        if common.len() < min_markers {
            rejected.push(reject(format!(
                "only {} marker(s) in common with the reference pose (need {min_markers})",
                common.len()
            )));
            continue;
        }
        let entry = factorisations.entry(common.clone()).or_insert_with(|| {
            let (c, r) = centred_markers(reference, &common);
            let s = cloud_singular_values(&r);
            if estimator.conditioning(&s) > options.max_condition {
                None
            } else {
                ThinQr::new(&r).map(|qr| ReferenceSubset {
                    qr,
                    centroid: c,
                    centred: r,
                    flat: condition_number(&s) > FLAT_CONDITION,
                })
            }
        });
        let Some(subset) = entry.as_ref() else {
            rejected.push(reject(format!(
                "the {} markers in common with the reference are too close to a {} (conditioning above max_condition {})",
                common.len(),
                if min_markers == 4 { "plane" } else { "line" },
                options.max_condition
            )));
            continue;
        };
        let (c_prime, moved) = centred_markers(pose, &common);
        let fit = match estimator {
            RotationEstimator::LeastSquaresPolar => {
                fit_rotation(&subset.qr, &subset.centred, &moved)
            }
            RotationEstimator::Kabsch => fit_rotation_kabsch(&subset.centred, &moved, subset.flat),
        };
        let commanded_deg = match (pose.commanded_deg, reference_command) {
            (Some(a), Some(a0)) => Some(a - a0),
            _ => None,
        };
        let no_rotation = |measured: String| {
            if whole_turns(commanded_deg, options.min_rotation_deg.max(1e-9)) {
                format!(
                    "carries no axis information (a whole number of turns from the reference): commanded {} deg, measured {measured}",
                    commanded_deg.unwrap_or_default()
                )
            } else {
                format!(
                    "rotation of {measured} from the reference is below min_rotation_deg {}: too small to define an axis",
                    options.min_rotation_deg
                )
            }
        };
        let fit = match fit {
            Ok(fit) => fit,
            Err(RotationFailure::Reflection { determinant }) => {
                rejected.push(reject(format!(
                    "the best linear map has det {determinant:.3e} < 0: its polar factor is a reflection, not a rotation \
                     (mislabelled or mirrored markers)"
                )));
                continue;
            }
            Err(RotationFailure::Singular) => {
                rejected.push(reject(
                    "the markers give a singular map from the reference".to_string(),
                ));
                continue;
            }
            Err(RotationFailure::NoRotation) => {
                rejected.push(reject(no_rotation("0 deg".to_string())));
                continue;
            }
            Err(RotationFailure::NotConverged { iterations }) => {
                rejected.push(reject(format!(
                    "the polar decomposition of the map from the reference did not converge in {iterations} Newton iterations \
                     (limits::MAX_POLAR_ITERATIONS): the map is singular to rounding"
                )));
                continue;
            }
        };
        if let Some(error) = fit.polar_error.filter(|e| *e > options.max_polar_error) {
            rejected.push(reject(format!(
                "polar error {error:.2e} (largest entry of E = U - I) above max_polar_error {}",
                options.max_polar_error
            )));
            continue;
        }
        let angle_deg = fit.angle.to_degrees();
        if angle_deg < options.min_rotation_deg {
            rejected.push(reject(no_rotation(format!("{angle_deg:.3} deg"))));
            continue;
        }
        fits.push(PoseFit {
            pose: pose.pose,
            angle_deg,
            commanded_deg,
            polar_error: fit.polar_error,
            rms_residual_mm: fit.rms_residual,
            markers: common.len(),
            rotation: fit.rotation,
            axis: fit.axis,
            reference_centroid: subset.centroid,
            centroid: c_prime,
        });
    }
    rejected.sort_by_key(|r| r.pose);
    if fits.is_empty() {
        return Err(fail(JointProblem::NoUsablePose { rejected }));
    }
    orient_by_command(&mut fits);

    let directions: Vec<Vector3<f64>> = fits.iter().map(|f| f.axis).collect();
    let direction =
        mean_direction(&directions).ok_or_else(|| fail(JointProblem::DirectionsCancel))?;
    let rotations: Vec<Matrix3<f64>> = fits.iter().map(|f| f.rotation).collect();
    let rhs: Vec<Vector3<f64>> = fits
        .iter()
        .map(|f| axis_point_rhs(&f.rotation, &f.reference_centroid, &f.centroid, &direction))
        .collect();
    let point = axis_point(&rotations, &rhs, &direction, pin)
        .ok_or_else(|| fail(JointProblem::SingularAxisPoint))?;

    Ok(AxisEstimate {
        joint: j,
        direction,
        point,
        poses: fits,
        rejected,
        reference_pose: reference.pose,
        reference_markers: reference_ids.len(),
        condition,
        singular_values,
        // The rigid-body check's, which [`solve_joint_per_pose`] sets.
        distance_noise_mm: 0.0,
        samples: summarize_samples(joint),
        uncertainty: None,
        outliers: Vec::new(),
        gain: None,
    })
}

/// Orients each pose's axis by the commanded motion, a positive commanded step turning
/// right-handed about +e, and unwraps its measured angle by the commanded one.
///
/// A rotation gives its axis and an angle in [0, 180] only: a step of 200 deg comes out as
/// 160 deg about -e, one of 288 deg as 72 deg about -e. So the sign of a commanded step cannot
/// orient a pose's axis alone (the sweep 0, 144, 288, ... would give axes of both signs,
/// which average into a wrong direction). Instead every axis is first turned towards the
/// axis of the pose turned furthest (whose line is best determined); then the sign of them
/// all is the one under which the measured angles agree with the commanded ones modulo a
/// full turn, each pose weighted by sin(commanded) sin(measured), so that poses near a half
/// turn, whose sign is noise, count for nothing. Without commanded angles the first pose
/// sets the sign. Last, each measured angle is moved by whole turns to the one nearest its
/// commanded angle (a step of 200 deg is reported as about 200, not -160).
fn orient_by_command(fits: &mut [PoseFit]) {
    let Some(anchor) = fits
        .iter()
        .max_by(|a, b| a.angle_deg.total_cmp(&b.angle_deg))
        .map(|f| f.axis)
    else {
        return;
    };
    for fit in fits.iter_mut() {
        if fit.axis.dot(&anchor) < 0.0 {
            fit.axis = -fit.axis;
            fit.angle_deg = -fit.angle_deg;
        }
    }
    let agreement: f64 = fits
        .iter()
        .filter_map(|f| {
            f.commanded_deg
                .map(|c| c.to_radians().sin() * f.angle_deg.to_radians().sin())
        })
        .sum();
    let flip = if agreement != 0.0 {
        agreement < 0.0
    } else {
        fits[0].angle_deg < 0.0
    };
    for fit in fits.iter_mut() {
        if flip {
            fit.axis = -fit.axis;
            fit.angle_deg = -fit.angle_deg;
        }
        if let Some(commanded) = fit.commanded_deg {
            fit.angle_deg = unwrap_deg(fit.angle_deg, commanded);
        }
    }
}

/// `angle` (degrees) moved by whole turns to the value nearest `commanded`.
pub(crate) fn unwrap_deg(angle: f64, commanded: f64) -> f64 {
    angle + 360.0 * ((commanded - angle) / 360.0).round()
}

/// Whether a commanded step is a whole number of turns (and at least one) within `tolerance_deg`:
/// such a pose returns the joint where the reference has it and carries no axis information.
fn whole_turns(commanded_deg: Option<f64>, tolerance_deg: f64) -> bool {
    commanded_deg.is_some_and(|c| c.abs() >= 180.0 && wrap_deg(c).abs() < tolerance_deg)
}

pub(crate) fn summarize_samples(joint: &JointMeasurements) -> SampleSummary {
    let mut min_samples = usize::MAX;
    let mut max_samples = 0;
    let mut sum_sq = 0.0;
    let mut count = 0usize;
    let mut missing_samples = 0;
    for pose in &joint.poses {
        missing_samples += pose.missing_samples;
        for obs in pose.markers.iter().flatten() {
            min_samples = min_samples.min(obs.samples);
            max_samples = max_samples.max(obs.samples);
            sum_sq += obs.spread_mm * obs.spread_mm;
            count += 1;
        }
    }
    SampleSummary {
        min_samples: if count == 0 { 0 } else { min_samples },
        max_samples,
        rms_spread_mm: if count == 0 {
            0.0
        } else {
            (sum_sq / count as f64).sqrt()
        },
        missing_samples,
    }
}

#[cfg(test)]
mod tests;
