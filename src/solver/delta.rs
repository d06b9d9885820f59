//! The covariance of a per-pose estimate (the paper's or Kabsch) by the delta method: the
//! estimator differentiated numerically with respect to every measured coordinate, and the
//! measurement noise pushed through that Jacobian to first order.
//!
//! This is the uncertainty of that estimator itself, larger than the Cramer-Rao bound the
//! maximum-likelihood fit reaches; the noise level comes from the maximum-likelihood residuals
//! (the model both share), or from `--sigma`.

use nalgebra::{Matrix4, Vector3, Vector4};

use super::ml::AxisCovariance;
use super::per_pose::{RotationEstimator, solve_joint_per_pose};
use super::{AxisEstimate, SolveOptions};
use crate::geometry::normal_basis;
use crate::io::measurements::JointMeasurements;

/// Coordinate step of the central differences, mm: far below any noise, far above rounding.
const STEP_MM: f64 = 1e-5;

/// Tilt of `direction` and shift of the axis through `point` at the plane through `centre`
/// normal to `axis`, in `basis`.
fn deviation(
    centre: &Vector3<f64>,
    axis: &Vector3<f64>,
    basis: &[Vector3<f64>; 2],
    direction: &Vector3<f64>,
    point: &Vector3<f64>,
) -> Vector4<f64> {
    let along = direction.dot(axis);
    let crossing = point + direction * ((centre - point).dot(axis) / along);
    let shift = crossing - centre;
    Vector4::new(
        direction.dot(&basis[0]),
        direction.dot(&basis[1]),
        shift.dot(&basis[0]),
        shift.dot(&basis[1]),
    )
}

/// The delta-method covariance of `estimate` for noise `sigma_mm` per sample per coordinate.
pub fn per_pose_covariance(
    joint: &JointMeasurements,
    marker_names: &[String],
    estimator: RotationEstimator,
    options: &SolveOptions,
    estimate: &AxisEstimate,
    sigma_mm: f64,
) -> Option<AxisCovariance> {
    let basis = normal_basis(&estimate.direction);
    let mut covariance = Matrix4::zeros();
    let mut data = joint.clone();
    for pose in 0..joint.poses.len() {
        for marker in 0..marker_names.len() {
            let Some(observation) = joint.poses[pose].markers[marker].as_ref() else {
                continue;
            };
            let variance = sigma_mm * sigma_mm / observation.effective_samples;
            for coordinate in 0..3 {
                let mut solve_moved = |step: f64| {
                    let mut moved_position = observation.position;
                    moved_position[coordinate] += step;
                    set_position(&mut data, pose, marker, moved_position);
                    let moved = solve_joint_per_pose(&data, marker_names, estimator, options).ok();
                    set_position(&mut data, pose, marker, observation.position);
                    moved.map(|m| {
                        deviation(
                            &estimate.point,
                            &estimate.direction,
                            &basis,
                            &m.direction,
                            &m.point,
                        )
                    })
                };
                let (plus, minus) = (solve_moved(STEP_MM)?, solve_moved(-STEP_MM)?);
                let gradient = (plus - minus) / (2.0 * STEP_MM);
                covariance += gradient * gradient.transpose() * variance;
            }
        }
    }
    Some(AxisCovariance { basis, covariance })
}

fn set_position(data: &mut JointMeasurements, pose: usize, marker: usize, position: Vector3<f64>) {
    if let Some(slot) = data.poses[pose].markers[marker].as_mut() {
        slot.position = position;
    }
}
