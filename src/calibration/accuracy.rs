//! Does the calibration make the robot more accurate? Every marker of a validation file
//! (general configurations) predicted by the calibrated model and by the nominal one, and the
//! position errors of both; the calibrated prediction's expected error from the report's
//! covariances beside them; ISO 9283 pose accuracy and repeatability where poses repeat.
//!
//! - Calibrated: the product of exponentials over the measured axes from the home
//!   configuration (nominal axes, placed by `base_to_measurement`, for joints not measured)
//!   applied to the markers' measured home positions. No DH table is involved.
//! - Nominal: the model's forward kinematics placed by `base_to_measurement`, the markers
//!   fixed to its last link where the home configuration puts them.

use std::path::PathBuf;

use nalgebra::{Isometry3, Matrix4, Point3, Vector3};
use serde::{Deserialize, Serialize};

use super::report::{AxisReport, Report};
use crate::geometry::{Line, UncertainLine};
use crate::io::measurements::ValidationData;
use crate::robot::RobotModel;

/// Why a validation could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ValidationError {
    #[error(
        "the report has no home marker positions (it was written by an older axiscal); solve the measurements again"
    )]
    NoHomeMarkers,
    #[error(
        "the report places no robot base in the measurement frame (base_to_measurement), which the nominal model needs"
    )]
    NoBaseFit,
    #[error(
        "{}: the file has {columns} joint columns but {model} has {joints} joints",
        path.display()
    )]
    JointCount {
        path: PathBuf,
        columns: usize,
        model: String,
        joints: usize,
    },
    #[error(
        "{}: none of its markers ({markers}) is in the report's home positions ({home})",
        path.display()
    )]
    NoCommonMarker {
        path: PathBuf,
        markers: String,
        home: String,
    },
}

/// Position errors of one model over a set of markers, mm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ErrorStats {
    pub rms_mm: f64,
    pub mean_mm: f64,
    /// 95th percentile (nearest rank).
    pub p95_mm: f64,
    pub max_mm: f64,
}

impl ErrorStats {
    /// The statistics of `errors`; all 0 for none.
    fn of(errors: &[f64]) -> Self {
        if errors.is_empty() {
            return ErrorStats {
                rms_mm: 0.0,
                mean_mm: 0.0,
                p95_mm: 0.0,
                max_mm: 0.0,
            };
        }
        let n = errors.len() as f64;
        let mut sorted = errors.to_vec();
        sorted.sort_unstable_by(f64::total_cmp);
        let rank = ((0.95 * n).ceil() as usize).clamp(1, sorted.len());
        ErrorStats {
            rms_mm: (errors.iter().map(|e| e * e).sum::<f64>() / n).sqrt(),
            mean_mm: errors.iter().sum::<f64>() / n,
            p95_mm: sorted[rank - 1],
            max_mm: sorted[sorted.len() - 1],
        }
    }
}

/// One model's errors beside the other's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    pub markers: usize,
    pub nominal: ErrorStats,
    pub calibrated: ErrorStats,
    /// The calibrated model's expected RMS error: the axes' covariances propagated to the
    /// markers, with the noise of the home positions and of the validation measurement; null
    /// where the report has no covariances.
    pub expected_rms_mm: Option<f64>,
    /// Nominal RMS over calibrated RMS.
    pub improvement: f64,
}

/// One validation pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoseValidation {
    pub pose: u32,
    pub q_deg: Vec<f64>,
    /// Joints away from home that were not calibrated: their nominal axis stood in, and their
    /// error is in no covariance.
    pub nominal_joints: Vec<u32>,
    #[serde(flatten)]
    pub errors: Comparison,
}

/// One marker of one pose: where it was measured and where each model put it (mm,
/// measurement frame).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MarkerPrediction {
    pub pose: u32,
    pub marker: String,
    pub measured: [f64; 3],
    pub calibrated: [f64; 3],
    pub nominal: [f64; 3],
    /// The calibrated prediction's expected error (RMS over repetitions), when known.
    pub expected_mm: Option<f64>,
}

impl MarkerPrediction {
    pub fn calibrated_error_mm(&self) -> f64 {
        (Vector3::from(self.calibrated) - Vector3::from(self.measured)).norm()
    }

    pub fn nominal_error_mm(&self) -> f64 {
        (Vector3::from(self.nominal) - Vector3::from(self.measured)).norm()
    }
}

/// ISO 9283 position accuracy and repeatability of one configuration measured several times,
/// of the markers' centroid (the markers seen in every repetition).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Iso9283Pose {
    pub poses: Vec<u32>,
    pub q_deg: Vec<f64>,
    /// Distance of the mean measured centroid from each model's prediction (AP_p), mm.
    pub nominal_ap_mm: f64,
    pub calibrated_ap_mm: f64,
    /// Mean distance of the measured centroids from their mean plus 3 standard deviations of
    /// that distance (RP_l), mm.
    pub rp_mm: f64,
}

/// The validation, as `validate -o` writes it. Field names are a contract like the report's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Validation {
    /// "axiscal-validation", and the format's major version (see [`super::format`]).
    #[serde(default = "validation_format")]
    pub format: String,
    #[serde(default = "super::report::first_version")]
    pub format_version: u32,
    pub validation: String,
    pub report: String,
    pub model: String,
    /// The configuration the calibrated model turns from, and the joints whose pose 0 gave
    /// the markers' home positions.
    pub home_deg: Vec<f64>,
    pub home_joints: Vec<u32>,
    /// Set where the joints' pose 0 were not all at one home: which was used.
    pub home_note: Option<String>,
    pub calibrated_joints: Vec<u32>,
    /// The noise per coordinate and sample the expected error assumes, mm.
    pub sigma_mm: Option<f64>,
    pub overall: Comparison,
    pub poses: Vec<PoseValidation>,
    #[serde(default)]
    pub iso9283: Vec<Iso9283Pose>,
    pub markers: Vec<MarkerPrediction>,
    /// The validation file's markers that the report's home positions do not hold (a marker
    /// renamed since the calibration): left out of every figure above.
    #[serde(default)]
    pub unknown_markers: Vec<UnknownMarker>,
}

fn validation_format() -> String {
    super::format::VALIDATION.name()
}

/// A marker of the validation file that the report does not know, and how many of the file's
/// observations it had.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UnknownMarker {
    pub marker: String,
    pub observations: usize,
}

/// One calibrated axis' motions at a pose with each parameter stepped up and down.
struct Sensitivity {
    covariance: Matrix4<f64>,
    plus: [Isometry3<f64>; 4],
    minus: [Isometry3<f64>; 4],
}

impl Sensitivity {
    /// The expected squared miss of `p` from this axis' covariance (first order).
    fn variance(&self, p: &Point3<f64>) -> f64 {
        let columns: [Vector3<f64>; 4] = std::array::from_fn(|k| {
            ((self.plus[k] * p).coords - (self.minus[k] * p).coords) / (2.0 * STEPS[k])
        });
        (0..4)
            .flat_map(|k| (0..4).map(move |l| (k, l)))
            .map(|(k, l)| self.covariance[(k, l)] * columns[k].dot(&columns[l]))
            .sum()
    }
}

/// Central-difference steps of the tilts (rad) and shifts (mm).
const STEPS: [f64; 4] = [1e-6, 1e-6, 1e-4, 1e-4];

/// Predicts every marker of `data` by the calibrated and the nominal model of `report` on
/// `model`, and compares with where it was measured.
pub fn validate(
    report: &Report,
    model: &RobotModel,
    data: &ValidationData,
    report_name: &str,
) -> Result<Validation, ValidationError> {
    let home = report
        .home_markers
        .as_ref()
        .ok_or(ValidationError::NoHomeMarkers)?;
    let base_to_measurement = report
        .nominal
        .as_ref()
        .and_then(|n| n.measurement_from_base_isometry())
        .ok_or(ValidationError::NoBaseFit)?;
    let chain = &model.chain;
    if data.joints != chain.len() {
        return Err(ValidationError::JointCount {
            path: data.source.clone(),
            columns: data.joints,
            model: model.source.display().to_string(),
            joints: chain.len(),
        });
    }
    let home_markers: Vec<Option<(Vector3<f64>, f64)>> = data
        .marker_names
        .iter()
        .map(|name| {
            let m = home.markers.iter().find(|m| &m.marker == name)?;
            Some((Vector3::from(m.position), m.samples))
        })
        .collect();
    if home_markers.iter().all(Option::is_none) {
        let names = |n: Vec<&str>| n.join(", ");
        return Err(ValidationError::NoCommonMarker {
            path: data.source.clone(),
            markers: names(data.marker_names.iter().map(String::as_str).collect()),
            home: names(home.markers.iter().map(|m| m.marker.as_str()).collect()),
        });
    }
    let home_deg: Vec<f64> = (0..chain.len())
        .map(|i| home.home_deg.get(i).copied().unwrap_or(0.0))
        .collect();
    let measurement_to_base = base_to_measurement.inverse();
    let axes: Vec<(u32, Line)> = report
        .axes
        .iter()
        .map(|a| (a.joint, Line::new(a.point.into(), a.direction.into())))
        .collect();
    let uncertain: Vec<UncertainLine> = report
        .axes
        .iter()
        .filter_map(AxisReport::uncertain_line)
        .collect();
    let sigma_mm = {
        let sigmas: Vec<f64> = report.axes.iter().filter_map(|a| a.sigma_mm).collect();
        (!sigmas.is_empty())
            .then(|| (sigmas.iter().map(|s| s * s).sum::<f64>() / sigmas.len() as f64).sqrt())
    };
    let covariances = (!uncertain.is_empty() && uncertain.len() == axes.len())
        .then_some(sigma_mm)
        .flatten();
    // The calibrated model's motion from home, in the measurement frame.
    let calibrated = |q: &[f64], axes: &[(u32, Line)]| -> Isometry3<f64> {
        let in_base: Vec<(u32, Line)> = axes
            .iter()
            .map(|(j, l)| (*j, l.transformed(&measurement_to_base)))
            .collect();
        base_to_measurement * chain.tip_motion(&home_deg, q, &in_base) * measurement_to_base
    };
    // A point at home in the measurement frame, in the frame of the nominal model's last link.
    let tip_from_measurement = chain.tip_pose(&home_deg).inverse() * measurement_to_base;

    let mut markers = Vec::new();
    let mut poses = Vec::new();
    let mut all = Errors::default();
    for pose in &data.poses {
        let q = &pose.q_deg;
        let cal = calibrated(q, &axes);
        let nom = base_to_measurement * chain.tip_pose(q) * tip_from_measurement;
        // Each calibrated axis' motion with its parameters moved either way by STEPS.
        let sensitivities: Vec<Sensitivity> = match covariances {
            Some(_) => uncertain
                .iter()
                .map(|u| {
                    let moved = |k: usize, sign: f64| {
                        let mut delta = [0.0; 4];
                        delta[k] = sign * STEPS[k];
                        let mut perturbed = axes.clone();
                        if let Some(slot) = perturbed.iter_mut().find(|(j, _)| *j == u.joint) {
                            slot.1 = u.perturbed(&delta);
                        }
                        calibrated(q, &perturbed)
                    };
                    Sensitivity {
                        covariance: u.covariance,
                        plus: std::array::from_fn(|k| moved(k, 1.0)),
                        minus: std::array::from_fn(|k| moved(k, -1.0)),
                    }
                })
                .collect(),
            None => Vec::new(),
        };
        let mut errors = Errors::default();
        for (m, observation) in pose.markers.iter().enumerate() {
            let (Some(observation), Some((at_home, home_samples))) = (observation, home_markers[m])
            else {
                continue;
            };
            let p = Point3::from(at_home);
            let predicted = (cal * p).coords;
            // The home position's and the measurement's noise (3 coordinates), then the axes'.
            let expected = covariances.map(|sigma| {
                let noise = 3.0
                    * sigma
                    * sigma
                    * (1.0 / home_samples + 1.0 / observation.effective_samples);
                noise + sensitivities.iter().map(|s| s.variance(&p)).sum::<f64>()
            });
            let prediction = MarkerPrediction {
                pose: pose.pose,
                marker: data.marker_names[m].clone(),
                measured: observation.position.into(),
                calibrated: predicted.into(),
                nominal: (nom * p).coords.into(),
                expected_mm: expected.map(f64::sqrt),
            };
            errors.add(&prediction, expected);
            all.add(&prediction, expected);
            markers.push(prediction);
        }
        let nominal_joints = (0..chain.len())
            .filter(|&i| q[i] != home_deg[i])
            .map(|i| i as u32 + 1)
            .filter(|j| !axes.iter().any(|(a, _)| a == j))
            .collect();
        poses.push(PoseValidation {
            pose: pose.pose,
            q_deg: q.clone(),
            nominal_joints,
            errors: errors.comparison(),
        });
    }
    let home_note = (!home.other_homes.is_empty()).then(|| {
        format!(
            "the joints' pose 0 were not all at one home configuration: the markers' home positions are the pose 0 of joints {} (joints {} were measured from elsewhere)",
            list(&home.joints),
            list(&home.other_homes.iter().map(|o| o.joint).collect::<Vec<_>>())
        )
    });
    let unknown_markers = data
        .marker_names
        .iter()
        .zip(&home_markers)
        .enumerate()
        .filter(|(_, (_, home))| home.is_none())
        .map(|(m, (name, _))| UnknownMarker {
            marker: name.clone(),
            observations: data
                .poses
                .iter()
                .filter(|p| p.markers.get(m).is_some_and(Option::is_some))
                .count(),
        })
        .collect();
    Ok(Validation {
        format: super::format::VALIDATION.name(),
        format_version: super::format::VALIDATION.version,
        validation: data.source.display().to_string(),
        report: report_name.to_string(),
        model: model.source.display().to_string(),
        home_deg,
        home_joints: home.joints.clone(),
        home_note,
        calibrated_joints: axes.iter().map(|(j, _)| *j).collect(),
        sigma_mm: covariances,
        overall: all.comparison(),
        iso9283: iso9283(&data.poses, &markers),
        poses,
        markers,
        unknown_markers,
    })
}

/// Numbers as "3, 4, 5".
fn list(joints: &[u32]) -> String {
    let text: Vec<String> = joints.iter().map(u32::to_string).collect();
    text.join(", ")
}

/// Errors collected over markers.
#[derive(Default)]
struct Errors {
    nominal: Vec<f64>,
    calibrated: Vec<f64>,
    /// Sum of expected squared errors, while every marker has one.
    expected: Option<f64>,
    any: bool,
}

impl Errors {
    fn add(&mut self, prediction: &MarkerPrediction, expected_variance: Option<f64>) {
        self.nominal.push(prediction.nominal_error_mm());
        self.calibrated.push(prediction.calibrated_error_mm());
        self.expected = match (self.any, self.expected, expected_variance) {
            (false, _, v) => v,
            (true, Some(sum), Some(v)) => Some(sum + v),
            _ => None,
        };
        self.any = true;
    }

    fn comparison(&self) -> Comparison {
        let (nominal, calibrated) = (
            ErrorStats::of(&self.nominal),
            ErrorStats::of(&self.calibrated),
        );
        Comparison {
            markers: self.calibrated.len(),
            nominal,
            calibrated,
            expected_rms_mm: self
                .expected
                .map(|sum| (sum / self.calibrated.len() as f64).sqrt()),
            improvement: nominal.rms_mm / calibrated.rms_mm,
        }
    }
}

/// ISO 9283 AP and RP for every configuration that `poses` measure more than once.
fn iso9283(
    poses: &[crate::io::measurements::ValidationPose],
    markers: &[MarkerPrediction],
) -> Vec<Iso9283Pose> {
    let mut groups: Vec<(Vec<f64>, Vec<u32>)> = Vec::new();
    for pose in poses {
        match groups.iter_mut().find(|(q, _)| *q == pose.q_deg) {
            Some((_, members)) => members.push(pose.pose),
            None => groups.push((pose.q_deg.clone(), vec![pose.pose])),
        }
    }
    groups
        .into_iter()
        .filter(|(_, members)| members.len() > 1)
        .filter_map(|(q_deg, members)| {
            let of = |pose: u32| markers.iter().filter(move |m| m.pose == pose);
            // The markers seen in every repetition.
            let common: Vec<&str> = of(members[0])
                .map(|m| m.marker.as_str())
                .filter(|name| members.iter().all(|&p| of(p).any(|m| m.marker == *name)))
                .collect();
            if common.is_empty() {
                return None;
            }
            let centroid = |pose: u32, get: fn(&MarkerPrediction) -> [f64; 3]| {
                of(pose)
                    .filter(|m| common.contains(&m.marker.as_str()))
                    .map(|m| Vector3::from(get(m)))
                    .sum::<Vector3<f64>>()
                    / common.len() as f64
            };
            let measured: Vec<Vector3<f64>> = members
                .iter()
                .map(|&p| centroid(p, |m| m.measured))
                .collect();
            let n = measured.len() as f64;
            let mean = measured.iter().sum::<Vector3<f64>>() / n;
            let distances: Vec<f64> = measured.iter().map(|x| (x - mean).norm()).collect();
            let mean_distance = distances.iter().sum::<f64>() / n;
            let spread = (distances
                .iter()
                .map(|l| (l - mean_distance).powi(2))
                .sum::<f64>()
                / (n - 1.0))
                .sqrt();
            Some(Iso9283Pose {
                nominal_ap_mm: (centroid(members[0], |m| m.nominal) - mean).norm(),
                calibrated_ap_mm: (centroid(members[0], |m| m.calibrated) - mean).norm(),
                rp_mm: mean_distance + 3.0 * spread,
                poses: members,
                q_deg,
            })
        })
        .collect()
}

/// ISO 9283 over every configuration measured more than once: the mean and the largest
/// nominal AP, calibrated AP and RP (mm), in that order; `None` without repeated poses.
pub fn iso9283_summary(v: &Validation) -> Option<[(f64, f64); 3]> {
    if v.iso9283.is_empty() {
        return None;
    }
    let column = |get: fn(&Iso9283Pose) -> f64| {
        let values: Vec<f64> = v.iso9283.iter().map(get).collect();
        (
            values.iter().sum::<f64>() / values.len() as f64,
            values.iter().copied().fold(0.0, f64::max),
        )
    };
    Some([
        column(|i| i.nominal_ap_mm),
        column(|i| i.calibrated_ap_mm),
        column(|i| i.rp_mm),
    ])
}

/// Reads a validation that `validate -o` wrote; a file that is not one is an error at its
/// line.
pub fn read_validation_json(path: &std::path::Path) -> Result<Validation, crate::io::InputError> {
    super::report::read_json(path, "validation", super::format::VALIDATION)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_that_is_not_a_validation_is_an_error_at_its_line() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("validation.json");
        std::fs::write(&path, "{\n  \"markers\": oops\n}\n").unwrap();
        let e = read_validation_json(&path).unwrap_err();
        assert_eq!(e.line, Some(2), "{e}");
        assert!(e.message.starts_with("not an axiscal validation"), "{e}");
        assert!(e.hint.contains("axiscal validate -o"), "{e}");
        let e = read_validation_json(&dir.path().join("missing.json")).unwrap_err();
        assert!(e.message.starts_with("cannot read the validation"), "{e}");
    }
}
