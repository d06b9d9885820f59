//! The calibration report: the JSON contract other tools read (people read it through
//! [`crate::present`]).
//!
//! Field names here are a contract: add fields freely, never rename these.

use serde::{Deserialize, Serialize};

mod checks;
mod convert;

use super::format::{Format, REPORT, check_format};
use crate::geometry::wrap_deg;
use crate::robot::dh::DhOptions;
use crate::solver::{CovarianceOrigin, JointProblem, NoiseModel, SolveError, SolveOptions};

/// A calibration, as `solve -o` writes it.
///
/// ```
/// use std::path::Path;
/// use axiscal::calibration::report::Report;
/// use axiscal::calibration::{CalibrationOptions, Method, calibrate};
/// use axiscal::io::measurements::read_measurements;
/// use axiscal::robot::{XacroInputs, load_model_or_bundled};
///
/// let data = read_measurements(Path::new("tests/data/aid810_wrist.csv")).unwrap();
/// let model = load_model_or_bundled(None, &XacroInputs::default()).unwrap();
/// let report = calibrate(&data, Method::Ml, Some(&model), &CalibrationOptions::default()).unwrap();
/// let json = serde_json::to_string(&report).unwrap();
/// // The contract's names, as other tools read them.
/// assert!(json.contains("\"base_to_measurement\"") && json.contains("\"direction_std_deg\""));
/// let back: Report = serde_json::from_str(&json).unwrap();
/// assert_eq!(back.axes.len(), 4);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// "axiscal-report", and the format's major version (see [`super::format`]); a report
    /// written before they existed reads as version 1.
    #[serde(default = "report_format")]
    pub format: String,
    #[serde(default = "first_version")]
    pub format_version: u32,
    pub method: String,
    pub axiscal_version: String,
    /// The measurement file this report was computed from.
    pub measurements: String,
    pub options: ReportOptions,
    pub axes: Vec<AxisReport>,
    pub dh: Vec<DhReport>,
    /// The joints the data could not calibrate (their DH parameters are left out); empty
    /// when every joint was solved.
    #[serde(default)]
    pub failed_joints: Vec<FailedJointReport>,
    /// The markers measured at the home configuration, which `validate` moves by the
    /// measured axes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub home_markers: Option<HomeMarkersReport>,
    /// The nominal table from `--model`, when given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nominal: Option<NominalReport>,
    /// `--method chain`: its noise, identifiability and the covariance of all axes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub chain: Option<super::chain::ChainReport>,
}

fn report_format() -> String {
    super::format::REPORT.name()
}

/// The version of a file written before versions were: 1.
pub(crate) fn first_version() -> u32 {
    1
}

/// Where the markers were at the home configuration (mm, measurement frame): the mean of the
/// pose-0 positions of the joints measured from one home.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HomeMarkersReport {
    /// The joint angles (deg, joint 1 first) of that home configuration.
    pub home_deg: Vec<f64>,
    /// The joints whose pose 0 was averaged.
    pub joints: Vec<u32>,
    /// Joints whose pose 0 was elsewhere (not at that home), left out.
    #[serde(default)]
    pub other_homes: Vec<OtherHomeReport>,
    pub markers: Vec<HomeMarkerReport>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OtherHomeReport {
    pub joint: u32,
    /// The farthest a marker of its pose 0 was from the first averaged joint's, mm; null
    /// with no marker in common.
    pub distance_mm: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HomeMarkerReport {
    pub marker: String,
    pub position: [f64; 3],
    /// How many independent samples the position is the mean of.
    pub samples: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReportOptions {
    pub max_polar_error: f64,
    pub min_rotation_deg: f64,
    pub max_condition: f64,
    pub rigidity_sigmas: f64,
    pub parallel_tol_deg: f64,
    pub intersect_tol_mm: f64,
    /// The camera noise model the fit and the uncertainties used (absent from reports made
    /// before noise models: those were isotropic).
    #[serde(default)]
    pub noise: NoiseReport,
}

/// A noise model as the report records it: `model` names it, the fields it uses are set.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct NoiseReport {
    /// "isotropic", "diagonal" (--sigma-xyz), "covariance" (--noise-cov), "camera"
    /// (--camera-at) or "from-samples" (--noise from-samples).
    pub model: String,
    /// Isotropic: the given sigma per coordinate, mm; null when estimated from the residuals.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma_mm: Option<f64>,
    /// The per-sample covariance in the measurement frame (mm^2), for the fixed models.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub covariance_mm2: Option<[[f64; 3]; 3]>,
    /// The camera model: where the camera is (mm) and its lateral and depth sigmas (mm).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub camera_at_mm: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma_lateral_mm: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma_depth_mm: Option<f64>,
    /// The RMS of the three principal sigmas (what each axis' `sigma_mm` gives), mm; null
    /// when estimated.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rms_sigma_mm: Option<f64>,
    /// From the samples: the pooled estimate's degrees of freedom and the relative standard
    /// deviation of each of its variances, sqrt(2 / dof).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dof: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub variance_relative_std: Option<f64>,
}

impl NoiseReport {
    /// The report of the noise `given`, or of an isotropic noise estimated from the residuals.
    pub fn new(given: Option<&NoiseModel>) -> Self {
        let Some(model) = given else {
            return NoiseReport {
                model: "isotropic".to_string(),
                ..NoiseReport::default()
            };
        };
        let mut report = NoiseReport {
            model: model.kind().to_string(),
            rms_sigma_mm: Some(model.rms_sigma_mm()),
            ..NoiseReport::default()
        };
        match *model {
            NoiseModel::Isotropic { sigma_mm } => report.sigma_mm = Some(sigma_mm),
            NoiseModel::Covariance {
                covariance_mm2,
                origin,
            } => {
                report.covariance_mm2 = Some(std::array::from_fn(|i| {
                    std::array::from_fn(|j| covariance_mm2[(i, j)])
                }));
                if let CovarianceOrigin::FromSamples { dof } = origin {
                    report.dof = Some(dof);
                    report.variance_relative_std = Some((2.0 / dof).sqrt());
                }
            }
            NoiseModel::Camera {
                position_mm,
                sigma_lateral_mm,
                sigma_depth_mm,
            } => {
                report.camera_at_mm = Some(xyz(&position_mm));
                report.sigma_lateral_mm = Some(sigma_lateral_mm);
                report.sigma_depth_mm = Some(sigma_depth_mm);
            }
        }
        report
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AxisReport {
    pub joint: u32,
    pub direction: [f64; 3],
    pub point: [f64; 3],
    pub poses: Vec<PoseReport>,
    pub rejected_poses: Vec<RejectedReport>,
    /// The pose the others were compared with: 0, unless the rigid-body check found pose 0
    /// the odd one (its entry in `rejected_poses` says so).
    #[serde(default)]
    pub reference_pose: u32,
    pub reference_markers: usize,
    /// Condition number of the centred reference marker cloud.
    pub marker_cloud_condition: f64,
    pub marker_cloud_singular_values_mm: [f64; 3],
    /// Robust noise level of inter-marker distances across poses.
    pub distance_noise_mm: f64,
    pub samples: SamplesReport,
    /// Expected RMS angle between this direction and the true one (sqrt of the trace of the
    /// direction's covariance), degrees; null where the method gives no covariance.
    pub direction_std_deg: Option<f64>,
    /// Expected RMS miss of `point` in the plane normal to the axis, mm.
    pub point_std_mm: Option<f64>,
    /// Per-sample noise per coordinate behind those figures, mm (for a noise model that is not
    /// isotropic, the RMS of its three principal sigmas; `options.noise` describes the model),
    /// and whether it was estimated from the residuals (else given).
    pub sigma_mm: Option<f64>,
    pub sigma_estimated: Option<bool>,
    /// The 4 x 4 covariance (row-major): direction tilt (rad) along `covariance_basis[0]` and
    /// `[1]`, then the point's shift (mm) along them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub covariance: Option<[[f64; 4]; 4]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub covariance_basis: Option<[[f64; 3]; 2]>,
    /// With --robust: observations more than 5 standard deviations off the fit, with the
    /// weight the loss gave them.
    #[serde(default)]
    pub outliers: Vec<OutlierReport>,
    /// The fitted angles against the commanded ones (ml with commanded angles only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gain: Option<GainReport>,
}

/// How far a joint turns for what it is commanded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GainReport {
    /// Fitted over commanded angle (1 for a perfect encoder), and its standard deviation.
    pub scale: f64,
    pub scale_std: f64,
    /// `scale - 1`: 0.003 is a joint that turns 0.3% more than commanded.
    pub error: f64,
    /// Whether the error is beyond 3 standard deviations.
    pub significant: bool,
    pub residuals: Vec<PoseAngleResidual>,
}

/// A pose's fitted angle minus the scaled commanded one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoseAngleResidual {
    pub pose: u32,
    pub residual_deg: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OutlierReport {
    pub pose: u32,
    pub marker: String,
    pub residual_mm: f64,
    pub weight: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoseReport {
    pub pose: u32,
    pub angle_deg: f64,
    pub commanded_deg: Option<f64>,
    /// Largest entry of E = U - I (the paper's method; null for the others).
    pub polar_error: Option<f64>,
    pub rms_residual_mm: f64,
    pub markers: usize,
    /// This pose's own axis estimate e_k (before averaging).
    pub direction: [f64; 3],
}

/// A joint that could not be calibrated, and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FailedJointReport {
    pub joint: u32,
    pub reason: String,
    pub hint: String,
    /// Every pose's reason, where the joint failed because no pose could be used or no two
    /// agreed.
    #[serde(default)]
    pub rejected_poses: Vec<RejectedReport>,
}

impl From<&SolveError> for FailedJointReport {
    fn from(e: &SolveError) -> Self {
        let rejected_poses = match &e.problem {
            JointProblem::NoUsablePose { rejected } | JointProblem::NotRigid { rejected } => {
                rejected
                    .iter()
                    .map(|r| RejectedReport {
                        pose: r.pose,
                        reason: r.reason.clone(),
                    })
                    .collect()
            }
            _ => Vec::new(),
        };
        FailedJointReport {
            joint: e.joint,
            reason: e.problem.message(),
            hint: e.problem.hint().to_string(),
            rejected_poses,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RejectedReport {
    pub pose: u32,
    pub reason: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SamplesReport {
    /// Fewest and most samples averaged into one marker position.
    pub min_per_marker: usize,
    pub max_per_marker: usize,
    /// RMS over markers of the samples' spread about their mean.
    pub rms_spread_mm: f64,
    pub missing: usize,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DhReport {
    pub joint: u32,
    pub a_mm: Option<f64>,
    pub b_mm: Option<f64>,
    pub alpha_deg: Option<f64>,
    #[serde(default)]
    pub beta_deg: Option<f64>,
    /// DH theta at the home configuration (deg): the angle about this joint's axis from the
    /// normal shared with the previous axis to the one shared with the next; null where those
    /// neighbours do not define it. Calibrated minus nominal is the joint's zero offset.
    #[serde(default)]
    pub theta_deg: Option<f64>,
    /// One standard deviation of each parameter, propagated to first order from the axes'
    /// covariances (present where the method gives them).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub a_std_mm: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub b_std_mm: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_std_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beta_std_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta_std_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NominalReport {
    pub model: String,
    pub dh: Vec<DhReport>,
    /// Calibrated minus nominal, for every parameter both define.
    pub difference: Vec<DhReport>,
    /// The joint angles (deg) at which the axes were measured and the model evaluated.
    pub home_deg: Vec<f64>,
    /// The rigid transform (4 x 4, row-major, mm) taking robot-base coordinates to the
    /// measurement frame that best fits the nominal axes to the measured ones; null with fewer
    /// than two non-parallel measured axes. Named `base_to_measurement` in the JSON.
    pub base_to_measurement: Option<[[f64; 4]; 4]>,
    /// How far each measured axis is from its nominal one after that transform.
    pub base_fit_residuals: Vec<BaseFitResidual>,
}

impl NominalReport {
    /// `base_to_measurement` as a rigid transform, when the report has one.
    pub fn measurement_from_base_isometry(&self) -> Option<nalgebra::Isometry3<f64>> {
        let m = self.base_to_measurement?;
        let h = nalgebra::Matrix4::from_fn(|i, j| m[i][j]);
        Some(nalgebra::Isometry3::from_parts(
            nalgebra::Translation3::new(h[(0, 3)], h[(1, 3)], h[(2, 3)]),
            // Bounded: `from_matrix` iterates for ever on a matrix it cannot polish (a NaN).
            nalgebra::UnitQuaternion::from_matrix_eps(
                &h.fixed_view::<3, 3>(0, 0).into_owned(),
                f64::EPSILON,
                crate::limits::MAX_ITERATIONS,
                nalgebra::UnitQuaternion::identity(),
            ),
        ))
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BaseFitResidual {
    pub joint: u32,
    pub angle_deg: f64,
    pub distance_mm: f64,
}

fn xyz(v: &nalgebra::Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// Reads a report that `solve -o` wrote; a file that is not one, of a newer format version,
/// whose geometry is out of range or whose covariances are not covariances is an error.
pub fn read_report(path: &std::path::Path) -> Result<Report, crate::io::InputError> {
    let text = crate::io::lines::read_text(path, "report")?;
    parse_report(&text, path)
}

/// Parses a report's JSON text; `path` names it in errors, which give the line at fault.
/// Geometry out of range is refused, and so is a covariance that is not symmetric positive
/// definite (a comparison or a validation would weigh by it).
pub fn parse_report(text: &str, path: &std::path::Path) -> Result<Report, crate::io::InputError> {
    let report: Report = parse_json(text, path, "report", REPORT)?;
    report
        .check_geometry()
        .and_then(|()| report.check_covariances())
        .map_err(|problem| crate::io::InputError::new(path, problem, REPORT_HINT))?;
    Ok(report)
}

const REPORT_HINT: &str = "pass a report that `axiscal solve -o REPORT.json` wrote";

/// Reads a JSON file axiscal wrote (a report, a validation) in `format`: `what` names it in
/// the errors, and the hint says which command writes one, so every such file fails the
/// same way.
pub(crate) fn read_json<T: serde::de::DeserializeOwned>(
    path: &std::path::Path,
    what: &str,
    format: Format,
) -> Result<T, crate::io::InputError> {
    let text = crate::io::lines::read_text(path, what)?;
    parse_json(&text, path, what, format)
}

/// [`read_json`] on text already read: its format and version are checked first, and an
/// error gives the line at fault.
fn parse_json<T: serde::de::DeserializeOwned>(
    text: &str,
    path: &std::path::Path,
    what: &str,
    format: Format,
) -> Result<T, crate::io::InputError> {
    use crate::io::InputError;
    check_format(text, path, format)?;
    serde_json::from_str(text).map_err(|e| {
        let hint = format!("pass a {what} that `{}` wrote", format.written_by);
        let located = InputError::new(path, format!("not an axiscal {what}: {e}"), hint);
        match e.line() {
            0 => located,
            line => located.at_line(line as u64),
        }
    })
}

/// A 4 x 4 matrix as rows, the report's row-major layout.
pub fn rows_of(m: &nalgebra::Matrix4<f64>) -> [[f64; 4]; 4] {
    std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]))
}

impl Report {
    /// The joint angles (deg, joint 1 first) the axes were measured at; none without a model.
    pub fn home_deg(&self) -> &[f64] {
        self.nominal.as_ref().map_or(&[], |n| n.home_deg.as_slice())
    }
}

impl ReportOptions {
    pub fn new(solve: &SolveOptions, dh: &DhOptions) -> Self {
        ReportOptions {
            max_polar_error: solve.max_polar_error,
            min_rotation_deg: solve.min_rotation_deg,
            max_condition: solve.max_condition,
            rigidity_sigmas: solve.rigidity_sigmas,
            parallel_tol_deg: dh.parallel_tol_deg,
            intersect_tol_mm: dh.intersect_tol_mm,
            noise: NoiseReport::new(solve.given_noise().as_ref()),
        }
    }
}

/// Calibrated minus nominal, joint by joint; angles wrapped into (-180, 180].
pub fn dh_difference(calibrated: &[DhReport], nominal: &[DhReport]) -> Vec<DhReport> {
    let diff = |c: Option<f64>, n: Option<f64>| c.zip(n).map(|(c, n)| c - n);
    calibrated
        .iter()
        .filter_map(|c| {
            let n = nominal.iter().find(|n| n.joint == c.joint)?;
            Some(DhReport {
                joint: c.joint,
                a_mm: diff(c.a_mm, n.a_mm),
                b_mm: diff(c.b_mm, n.b_mm),
                alpha_deg: diff(c.alpha_deg, n.alpha_deg).map(wrap_deg),
                beta_deg: diff(c.beta_deg, n.beta_deg.or(c.beta_deg.map(|_| 0.0))),
                theta_deg: diff(c.theta_deg, n.theta_deg).map(wrap_deg),
                a_std_mm: c.a_std_mm,
                b_std_mm: c.b_std_mm,
                alpha_std_deg: c.alpha_std_deg,
                beta_std_deg: c.beta_std_deg,
                theta_std_deg: c.theta_std_deg,
                notes: Vec::new(),
            })
        })
        .collect()
}
