//! The report's rows from the solver's estimates and the DH table, and an axis of the report
//! back as the line with its covariance that the validation and the comparison weigh by.

use nalgebra::{Matrix4, Vector3};

use super::{
    AxisReport, DhReport, GainReport, OutlierReport, PoseAngleResidual, PoseReport, RejectedReport,
    SamplesReport, rows_of, xyz,
};
use crate::geometry::{Line, UncertainLine};
use crate::robot::dh::{DhRow, DhStd};
use crate::solver::AxisEstimate;

impl From<&DhRow> for DhReport {
    fn from(row: &DhRow) -> Self {
        DhReport {
            joint: row.joint,
            a_mm: row.a_mm,
            b_mm: row.b_mm,
            alpha_deg: row.alpha_deg,
            beta_deg: row.beta_deg,
            theta_deg: row.theta_deg,
            a_std_mm: None,
            b_std_mm: None,
            alpha_std_deg: None,
            beta_std_deg: None,
            theta_std_deg: None,
            notes: row.notes.clone(),
        }
    }
}

impl DhReport {
    /// Attaches standard deviations.
    pub fn with_std(mut self, std: &DhStd) -> Self {
        self.a_std_mm = std.a_mm;
        self.b_std_mm = std.b_mm;
        self.alpha_std_deg = std.alpha_deg;
        self.beta_std_deg = std.beta_deg;
        self.theta_std_deg = std.theta_deg;
        self
    }
}

impl AxisReport {
    /// The axis with its covariance, where the report gives one.
    pub fn uncertain_line(&self) -> Option<UncertainLine> {
        let (c, b) = (self.covariance?, self.covariance_basis?);
        Some(UncertainLine {
            joint: self.joint,
            line: Line::new(self.point.into(), self.direction.into()),
            basis: b.map(Vector3::from),
            covariance: Matrix4::from_fn(|i, j| c[i][j]),
        })
    }
}

impl From<&AxisEstimate> for AxisReport {
    fn from(axis: &AxisEstimate) -> Self {
        let u = axis.uncertainty.as_ref();
        AxisReport {
            joint: axis.joint,
            direction: xyz(&axis.direction),
            point: xyz(&axis.point),
            poses: axis
                .poses
                .iter()
                .map(|p| PoseReport {
                    pose: p.pose,
                    angle_deg: p.angle_deg,
                    commanded_deg: p.commanded_deg,
                    polar_error: p.polar_error,
                    rms_residual_mm: p.rms_residual_mm,
                    markers: p.markers,
                    direction: xyz(&p.axis),
                })
                .collect(),
            rejected_poses: axis
                .rejected
                .iter()
                .map(|r| RejectedReport {
                    pose: r.pose,
                    reason: r.reason.clone(),
                })
                .collect(),
            reference_pose: axis.reference_pose,
            reference_markers: axis.reference_markers,
            marker_cloud_condition: axis.condition,
            marker_cloud_singular_values_mm: axis.singular_values,
            distance_noise_mm: axis.distance_noise_mm,
            samples: SamplesReport {
                min_per_marker: axis.samples.min_samples,
                max_per_marker: axis.samples.max_samples,
                rms_spread_mm: axis.samples.rms_spread_mm,
                missing: axis.samples.missing_samples,
            },
            direction_std_deg: u.map(|u| u.covariance.direction_std_deg()),
            point_std_mm: u.map(|u| u.covariance.point_std_mm()),
            sigma_mm: u.map(|u| u.sigma_mm),
            sigma_estimated: u.map(|u| u.sigma_estimated),
            covariance: u.map(|u| rows_of(&u.covariance.covariance)),
            covariance_basis: u.map(|u| u.covariance.basis.map(|b| xyz(&b))),
            outliers: axis
                .outliers
                .iter()
                .map(|o| OutlierReport {
                    pose: o.pose,
                    marker: o.marker.clone(),
                    residual_mm: o.residual_mm,
                    weight: o.weight,
                })
                .collect(),
            gain: axis.gain.as_ref().map(|g| GainReport {
                scale: g.scale,
                scale_std: g.scale_std,
                error: g.scale - 1.0,
                significant: g.significant,
                residuals: g
                    .residuals_deg
                    .iter()
                    .map(|&(pose, residual_deg)| PoseAngleResidual { pose, residual_deg })
                    .collect(),
            }),
        }
    }
}
