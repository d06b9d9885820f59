//! The covariance of a per-pose estimate (the paper's or Kabsch) by the delta method: the
//! estimator differentiated numerically with respect to every measured coordinate, and the
//! measurement noise pushed through that Jacobian to first order.
//!
//! This is the uncertainty of that estimator itself, larger than the Cramer-Rao bound the
//! maximum-likelihood fit reaches; the noise comes from the given noise model (each
//! coordinate's full covariance, so a camera's depth noise counts where it acts), or is
//! isotropic at the level of the maximum-likelihood residuals (the model both share).

use nalgebra::{Matrix3x4, Matrix4, Vector3, Vector4};

use super::ml::AxisCovariance;
use super::noise::NoiseModel;
use super::per_pose::{RotationEstimator, solve_rigid_joint};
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

/// The delta-method covariance of `estimate` under `noise` per sample; `joint` holds the
/// poses the rigid-body check kept, its reference first, and `pin` is the estimate's axis pin.
pub fn per_pose_covariance(
    joint: &JointMeasurements,
    marker_names: &[String],
    estimator: RotationEstimator,
    options: &SolveOptions,
    estimate: &AxisEstimate,
    noise: &NoiseModel,
    pin: &Vector3<f64>,
) -> Option<AxisCovariance> {
    let basis = normal_basis(&estimate.direction);
    let mut covariance = Matrix4::zeros();
    let mut data = joint.clone();
    for pose in 0..joint.poses.len() {
        for marker in 0..marker_names.len() {
            let Some(observation) = joint.poses[pose].markers[marker].as_ref() else {
                continue;
            };
            let variance =
                noise.covariance_at(&observation.position) / observation.effective_samples;
            // Rows: d(deviation)/d(coordinate) for x, y, z.
            let mut gradients = Matrix3x4::zeros();
            for coordinate in 0..3 {
                let mut solve_moved = |step: f64| {
                    let mut moved_position = observation.position;
                    moved_position[coordinate] += step;
                    set_position(&mut data, pose, marker, moved_position);
                    let moved = solve_rigid_joint(&data, estimator, options, pin).ok();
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
                gradients.set_row(coordinate, &((plus - minus) / (2.0 * STEP_MM)).transpose());
            }
            covariance += gradients.transpose() * variance * gradients;
        }
    }
    Some(AxisCovariance { basis, covariance })
}

fn set_position(data: &mut JointMeasurements, pose: usize, marker: usize, position: Vector3<f64>) {
    if let Some(slot) = data.poses[pose].markers[marker].as_mut() {
        slot.position = position;
    }
}
