//! The numeric core: marker measurements in, joint axes out (nalgebra, f64, no GPU types).
//!
//! [`solve`] runs an [`Estimator`] over every joint; [`Method`] names the three this crate
//! offers. The paper's steps are public one by one ([`lsq`], [`polar`], [`rotation`],
//! [`per_pose`], [`checks`]) so that each can be run and measured alone; the
//! maximum-likelihood fit is internal, with its [`cramer_rao_bound`] public for planning.

pub mod chain;
pub mod checks;
mod delta;
mod error;
mod estimator;
pub mod lsq;
mod ml;
pub mod noise;
pub mod noise_file;
pub mod per_pose;
pub mod polar;
pub mod rotation;
pub mod statistics;
#[cfg(test)]
mod test_support;

use nalgebra::{Matrix3, Vector3};

pub use error::{JointProblem, SolveError};
pub use estimator::Method;
pub use ml::{AxisCovariance, MlOptions, RobustLoss, along, cramer_rao_bound};
pub use noise::{CovarianceOrigin, NoiseModel};
pub use per_pose::RotationEstimator;

use crate::geometry::rotation_about;
use crate::io::measurements::{JointMeasurements, Measurements, Pose};

/// Acceptance thresholds of the solver (the defaults are the paper's where it gives one), and
/// the noise level when it is known.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveOptions {
    /// Largest accepted entry of E = U - I (the paper accepted 1%).
    pub max_polar_error: f64,
    /// Poses that turn less than this (degrees) from the reference define no axis.
    pub min_rotation_deg: f64,
    /// Largest accepted condition number of the centred marker cloud (near-planar markers).
    pub max_condition: f64,
    /// A distance between two markers that changes by more than this many noise standard
    /// deviations across poses marks a swapped or moved marker.
    pub rigidity_sigmas: f64,
    /// Per-sample camera noise per coordinate (mm) for the uncertainties; estimated from the
    /// maximum-likelihood residuals when `None` (and no `noise_model` is given).
    pub sigma_mm: Option<f64>,
    /// A camera noise that is not isotropic (per axis, a full covariance, a camera model or
    /// pooled from the samples): when set it replaces `sigma_mm`, and the fit whitens by it.
    pub noise_model: Option<NoiseModel>,
    /// Whether the per-pose methods compute their (delta-method) covariances, a re-solve per
    /// measured coordinate; Monte Carlo studies that only need the estimates turn this off.
    pub uncertainties: bool,
}

impl Default for SolveOptions {
    fn default() -> Self {
        SolveOptions {
            max_polar_error: 0.01,
            min_rotation_deg: 1.0,
            max_condition: per_pose::FLAT_CONDITION,
            rigidity_sigmas: 8.0,
            sigma_mm: None,
            noise_model: None,
            uncertainties: true,
        }
    }
}

impl SolveOptions {
    /// The noise given, if any: `noise_model`, else an isotropic `sigma_mm`; `None` when the
    /// noise is to be estimated from the residuals.
    pub fn given_noise(&self) -> Option<NoiseModel> {
        self.noise_model.or(self
            .sigma_mm
            .map(|sigma_mm| NoiseModel::Isotropic { sigma_mm }))
    }
}

/// The fit of one pose against the reference pose.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseFit {
    pub pose: u32,
    /// Measured rotation from the reference, degrees, signed about the joint's axis direction.
    pub angle_deg: f64,
    /// Commanded rotation from the reference pose (angle_deg of this pose minus pose 0's).
    pub commanded_deg: Option<f64>,
    /// Largest entry of E = U - I from the polar decomposition (the paper's method only).
    pub polar_error: Option<f64>,
    /// RMS distance between the measured centred markers and the rotated reference ones, mm.
    pub rms_residual_mm: f64,
    /// Markers in common with the reference pose.
    pub markers: usize,
    /// The orthogonal factor O_k: the filtered rotation from the reference.
    pub rotation: Matrix3<f64>,
    /// This pose's axis estimate e_k, oriented by the commanded motion.
    pub axis: Vector3<f64>,
    /// Centroid of the common markers in the reference pose (c) and in this pose (c'_k), mm.
    pub reference_centroid: Vector3<f64>,
    pub centroid: Vector3<f64>,
}

/// A pose left out of the fit, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct RejectedPose {
    pub pose: u32,
    pub reason: String,
}

/// How the raw samples of one joint looked.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleSummary {
    pub min_samples: usize,
    pub max_samples: usize,
    /// RMS over markers and poses of each marker's sample spread, mm.
    pub rms_spread_mm: f64,
    /// Samples left out because their coordinates were empty or NaN.
    pub missing_samples: usize,
}

/// One calibrated joint axis.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisEstimate {
    pub joint: u32,
    /// Unit direction, a positive commanded step turning right-handed about it.
    pub direction: Vector3<f64>,
    /// The point of the axis nearest the measurement frame's origin, mm.
    pub point: Vector3<f64>,
    pub poses: Vec<PoseFit>,
    pub rejected: Vec<RejectedPose>,
    /// The pose the others were compared with: pose 0, unless the rigid-body check found it
    /// the odd one (its entry in `rejected` says so).
    pub reference_pose: u32,
    /// Markers seen in the reference pose.
    pub reference_markers: usize,
    /// Condition number of the centred reference marker cloud (1 for an isotropic cloud).
    pub condition: f64,
    /// Singular values of the centred reference cloud, largest first, mm.
    pub singular_values: [f64; 3],
    /// Robust noise level of inter-marker distances across poses, mm.
    pub distance_noise_mm: f64,
    pub samples: SampleSummary,
    /// The axis covariance and the noise it was scaled by, where the method gives one.
    pub uncertainty: Option<AxisUncertainty>,
    /// With a robust loss: observations beyond [`OUTLIER_SIGMAS`] standard deviations.
    pub outliers: Vec<Outlier>,
    /// The measured angles against the commanded ones (maximum likelihood, with commanded
    /// angles only).
    pub gain: Option<JointGain>,
}

/// How far a joint turns for what it is commanded: the slope of the fitted angles over the
/// commanded ones (1 for a perfect encoder), by generalised least squares under the fit's
/// own covariance of the angles.
#[derive(Debug, Clone, PartialEq)]
pub struct JointGain {
    /// Measured over commanded angle; the gain error is `scale - 1`.
    pub scale: f64,
    pub scale_std: f64,
    /// Whether the scale is more than [`GAIN_SIGMAS`] standard deviations from 1.
    pub significant: bool,
    /// Per pose: its number, and its measured minus scale times commanded angle, degrees.
    pub residuals_deg: Vec<(u32, f64)>,
}

/// A gain error is called significant beyond this many standard deviations (a false alarm
/// about once in 370 joints).
pub const GAIN_SIGMAS: f64 = 3.0;

/// The gain of a joint from its fitted angles `measured` (rad, poses 1..n) with covariance
/// `covariance` and the commanded angles `commanded` (rad, from the reference pose).
fn joint_gain(
    poses: &[u32],
    measured: &[f64],
    commanded: &[f64],
    covariance: &nalgebra::DMatrix<f64>,
) -> Option<JointGain> {
    let c = nalgebra::DVector::from_column_slice(commanded);
    let a = nalgebra::DVector::from_column_slice(measured);
    let weighted = covariance.clone().cholesky()?.solve(&c);
    let information = weighted.dot(&c);
    if !(information.is_finite() && information > 0.0) {
        return None;
    }
    let scale = weighted.dot(&a) / information;
    let scale_std = information.recip().sqrt();
    Some(JointGain {
        scale,
        scale_std,
        significant: (scale - 1.0).abs() > GAIN_SIGMAS * scale_std,
        residuals_deg: poses
            .iter()
            .zip(measured.iter().zip(commanded))
            .map(|(&pose, (m, c))| (pose, (m - scale * c).to_degrees()))
            .collect(),
    })
}

/// How well the data determine an axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisUncertainty {
    pub covariance: AxisCovariance,
    /// Per-sample noise per coordinate the covariance assumes, mm (for a model that is not
    /// isotropic, the RMS of its three principal sigmas).
    pub sigma_mm: f64,
    /// Whether `sigma_mm` was estimated from the residuals (otherwise given).
    pub sigma_estimated: bool,
}

/// One marker in one pose that the robust fit found far off its model.
#[derive(Debug, Clone, PartialEq)]
pub struct Outlier {
    pub pose: u32,
    pub marker: String,
    pub residual_mm: f64,
    pub weight: f64,
}

/// The estimators.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Estimator {
    PerPose(RotationEstimator),
    MaximumLikelihood(MlOptions),
    /// One fit of the whole chain over every joint at once ([`chain`]).
    Chain(MlOptions),
}

/// Solves every joint in the file; the first joint that cannot be solved fails it all
/// ([`solve_each`] keeps the joints that could be solved).
///
/// Noise-free data give the true axis to rounding:
///
/// ```
/// use axiscal::experiment::montecarlo::{Scenario, axis_errors};
/// use axiscal::experiment::simulate::Noise;
/// use axiscal::solver::{Estimator, MlOptions, SolveOptions, solve};
///
/// let exact = Scenario {
///     noise: Noise { sigma_mm: 0.0, samples: 1 },
///     ..Scenario::paper()
/// };
/// let axes = solve(
///     &exact.measure(1),
///     Estimator::MaximumLikelihood(MlOptions::default()),
///     &SolveOptions::default(),
/// )
/// .unwrap();
/// for error in axis_errors(&axes, &exact.true_axes()) {
///     assert!(error.direction_deg < 1e-7 && error.point_mm < 1e-6);
/// }
/// ```
pub fn solve(
    measurements: &Measurements,
    estimator: Estimator,
    options: &SolveOptions,
) -> Result<Vec<AxisEstimate>, SolveError> {
    solve_each(measurements, estimator, options)
        .into_iter()
        .collect()
}

/// Solves every joint in the file on its own: one joint's bad data leave the others' axes.
///
/// Each joint is solved in a frame centred on its own markers (their mean, rounded to the mm)
/// and its axis moved back: coordinates far from the origin (up to the 1e9 mm of
/// [`crate::limits::MAX_COORDINATE_MM`]) lose no digits to the fits' products and rotations.
///
/// Where the per-pose axis point is pinned (eq. 10a's last row, [`per_pose::AxisPin`]) moves
/// the line. The paper's method pins it at the measurement frame's origin, as the paper
/// states it: its line is eq. 9-10's in the measurement frame, which depends on where that
/// origin lies. Kabsch pins it at the centre of the poses the fit used, so that its axes (like
/// `ml`'s, which need no pin) solve as the same data near the origin do; a centre that counted a rejected
/// pose's markers would let that pose move the point (by 7e-4 mm for one marker off by 25 mm
/// under 0.3 mm of noise), so such a joint is solved once more about the centre of the others.
pub fn solve_each(
    measurements: &Measurements,
    estimator: Estimator,
    options: &SolveOptions,
) -> Vec<Result<AxisEstimate, SolveError>> {
    let names = &measurements.marker_names;
    let pin = match estimator {
        Estimator::PerPose(rotation) => rotation.axis_pin(),
        // The fit's line does not depend on the frame; its Kabsch start is pinned at the centre.
        Estimator::MaximumLikelihood(_) => per_pose::AxisPin::DataCentre,
        Estimator::Chain(ml) => return chain::solve_sweeps(measurements, ml, options),
    };
    measurements
        .joints
        .iter()
        .map(|joint| {
            let solve_about = |centre: Vector3<f64>| {
                let local = shifted(joint, &-centre);
                let options = SolveOptions {
                    noise_model: options.noise_model.map(|model| model.shifted(&-centre)),
                    ..*options
                };
                // The pin in the centred frame.
                let pin = match pin {
                    per_pose::AxisPin::MeasurementOrigin => -centre,
                    per_pose::AxisPin::DataCentre => Vector3::zeros(),
                };
                let estimate = match estimator {
                    Estimator::PerPose(rotation) => solve_joint_per_pose_with_uncertainty(
                        &local, names, rotation, &options, &pin,
                    ),
                    Estimator::MaximumLikelihood(ml) => {
                        solve_joint_ml(&local, names, &options, &ml)
                    }
                    Estimator::Chain(_) => unreachable!("the chain is solved whole, above"),
                }?;
                Ok(estimate.moved_by(&centre))
            };
            let centre = data_centre(joint, |_| true);
            let estimate = solve_about(centre)?;
            if pin == per_pose::AxisPin::MeasurementOrigin {
                return Ok(estimate);
            }
            let used = data_centre(joint, |pose| {
                !estimate.rejected.iter().any(|r| r.pose == pose.pose)
            });
            if used == centre {
                Ok(estimate)
            } else {
                solve_about(used)
            }
        })
        .collect()
}

/// The mean of every marker seen in the poses of `joint` that `counts`, rounded to the mm (so
/// that the data's offsets from it are exact differences); zero when none is seen.
fn data_centre(joint: &JointMeasurements, counts: impl Fn(&Pose) -> bool) -> Vector3<f64> {
    let (sum, count) = joint
        .poses
        .iter()
        .filter(|p| counts(p))
        .flat_map(|p| p.markers.iter().flatten())
        .fold((Vector3::zeros(), 0usize), |(sum, n), m| {
            (sum + m.position, n + 1)
        });
    if count == 0 {
        Vector3::zeros()
    } else {
        (sum / count as f64).map(f64::round)
    }
}

/// `joint` with every marker position moved by `offset`.
fn shifted(joint: &JointMeasurements, offset: &Vector3<f64>) -> JointMeasurements {
    let mut moved = joint.clone();
    for marker in moved
        .poses
        .iter_mut()
        .flat_map(|p| p.markers.iter_mut().flatten())
    {
        marker.position += offset;
    }
    moved
}

impl AxisEstimate {
    /// The estimate of data moved by `offset`: the axis and the centroids moved, the point
    /// again the axis point nearest the origin, and its covariance carried there along the
    /// axis.
    fn moved_by(mut self, offset: &Vector3<f64>) -> AxisEstimate {
        let on_axis = self.point + offset;
        let along = -on_axis.dot(&self.direction);
        self.point = on_axis + self.direction * along;
        for pose in &mut self.poses {
            pose.reference_centroid += offset;
            pose.centroid += offset;
        }
        if let Some(uncertainty) = &mut self.uncertainty {
            uncertainty.covariance = uncertainty.covariance.along(along);
        }
        self
    }
}

/// One joint through a per-pose estimator, its axis point pinned nearest `pin`, with its
/// delta-method covariance when asked for.
fn solve_joint_per_pose_with_uncertainty(
    joint: &JointMeasurements,
    names: &[String],
    rotation: RotationEstimator,
    options: &SolveOptions,
    pin: &Vector3<f64>,
) -> Result<AxisEstimate, SolveError> {
    let mut estimate = per_pose::solve_joint_per_pose(joint, names, rotation, options, pin)?;
    if !options.uncertainties {
        return Ok(estimate);
    }
    // The poses the estimate used, for the delta method's re-solves.
    let rigid = per_pose::rigid_poses(joint, names, options)?;
    let noise = match options.given_noise() {
        Some(noise) => Some((noise, false)),
        None => solve_joint_ml(joint, names, options, &MlOptions::default())
            .ok()
            .and_then(|ml| ml.uncertainty)
            .map(|u| {
                (
                    NoiseModel::Isotropic {
                        sigma_mm: u.sigma_mm,
                    },
                    true,
                )
            }),
    };
    estimate.uncertainty = noise.and_then(|(noise, sigma_estimated)| {
        delta::per_pose_covariance(
            &rigid.joint,
            names,
            rotation,
            options,
            &estimate,
            &noise,
            pin,
        )
        .map(|covariance| AxisUncertainty {
            covariance,
            sigma_mm: noise.rms_sigma_mm(),
            sigma_estimated,
        })
    });
    Ok(estimate)
}

/// With a robust loss, observations whose residual exceeds this many standard deviations are
/// reported as outliers (a 3D Gaussian residual gets there once in 50000).
pub const OUTLIER_SIGMAS: f64 = 5.0;

/// One joint by maximum likelihood, started from (and using the poses accepted by) Kabsch.
/// Every residual is whitened by its observation's covariance under the given noise model
/// (isotropic, with the scale estimated from the residuals, when none is given).
pub fn solve_joint_ml(
    joint: &JointMeasurements,
    marker_names: &[String],
    options: &SolveOptions,
    ml: &MlOptions,
) -> Result<AxisEstimate, SolveError> {
    let start = per_pose::solve_joint_per_pose(
        joint,
        marker_names,
        RotationEstimator::Kabsch,
        options,
        &Vector3::zeros(),
    )?;
    let reference = joint
        .poses
        .iter()
        .find(|p| p.pose == start.reference_pose)
        .expect("the reference is one of the joint's poses");
    let noise = options.given_noise();
    let used: Vec<&Pose> = std::iter::once(reference)
        .chain(
            start
                .poses
                .iter()
                .filter_map(|fit| joint.poses.iter().find(|p| p.pose == fit.pose)),
        )
        .collect();
    // Markers seen at least twice carry information about the axis.
    let seen_twice: Vec<usize> = (0..marker_names.len())
        .filter(|&id| used.iter().filter(|p| p.markers[id].is_some()).count() >= 2)
        .collect();
    let observations: Vec<ml::Observation> = used
        .iter()
        .enumerate()
        .flat_map(|(k, pose)| {
            seen_twice
                .iter()
                .enumerate()
                .filter_map(move |(local, &id)| {
                    pose.markers[id].as_ref().map(|o| ml::Observation {
                        pose: k,
                        marker: local,
                        position: o.position,
                        information: noise.map_or_else(Matrix3::identity, |n| {
                            n.covariance_at(&o.position)
                                .try_inverse()
                                .unwrap_or_else(Matrix3::zeros)
                        }) * o.effective_samples,
                    })
                })
        })
        .collect();
    let angles: Vec<f64> = std::iter::once(0.0)
        .chain(start.poses.iter().map(|p| p.angle_deg.to_radians()))
        .collect();
    let initial = ml::MlStart {
        direction: start.direction,
        point: start.point,
        angles,
    };
    let fit = ml::fit_axis(
        &observations,
        seen_twice.len(),
        &initial,
        ml,
        noise.is_some(),
    )
    .map_err(|failure| SolveError {
        joint: joint.joint,
        problem: match failure {
            ml::MlFailure::Underdetermined => JointProblem::Underdetermined,
            ml::MlFailure::NotConverged {
                fit,
                iterations,
                limit,
            } => JointProblem::NotConverged {
                fit,
                iterations,
                limit,
            },
        },
    })?;

    let mut poses = Vec::with_capacity(start.poses.len());
    for (k, per_pose_fit) in start.poses.iter().enumerate().map(|(i, f)| (i + 1, f)) {
        let in_pose: Vec<usize> = (0..observations.len())
            .filter(|&i| observations[i].pose == k)
            .collect();
        let sum_sq: f64 = in_pose
            .iter()
            .map(|&i| fit.residuals[i].norm_squared())
            .sum();
        poses.push(PoseFit {
            angle_deg: fit.angles[k].to_degrees(),
            polar_error: None,
            rms_residual_mm: (sum_sq / in_pose.len().max(1) as f64).sqrt(),
            markers: in_pose.len(),
            rotation: rotation_about(&fit.direction, fit.angles[k]),
            axis: fit.direction,
            ..per_pose_fit.clone()
        });
    }
    let outliers = observations
        .iter()
        .zip(fit.weights.iter().zip(&fit.residuals))
        .filter(|(o, (_, r))| {
            ml.robust.is_some() && ml::is_outlier(o, r, fit.scale, OUTLIER_SIGMAS)
        })
        .map(|(o, (w, r))| Outlier {
            pose: used[o.pose].pose,
            marker: marker_names[seen_twice[o.marker]].clone(),
            residual_mm: r.norm(),
            weight: *w,
        })
        .collect();
    let commanded: Option<Vec<f64>> = start
        .poses
        .iter()
        .map(|p| p.commanded_deg.map(f64::to_radians))
        .collect();
    let gain = commanded
        .filter(|c| c.iter().any(|&a| a != 0.0))
        .and_then(|commanded| {
            let numbers: Vec<u32> = start.poses.iter().map(|p| p.pose).collect();
            joint_gain(
                &numbers,
                &fit.angles[1..],
                &commanded,
                &fit.angle_covariance,
            )
        });
    Ok(AxisEstimate {
        direction: fit.direction,
        point: fit.point,
        poses,
        gain,
        uncertainty: Some(AxisUncertainty {
            covariance: fit.covariance,
            sigma_mm: noise.map_or(fit.scale, |n| n.rms_sigma_mm()),
            sigma_estimated: fit.scale_estimated,
        }),
        outliers,
        ..start
    })
}
