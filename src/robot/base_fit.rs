//! The rigid transform from the robot base to the measurement frame that best fits the
//! nominal joint axes onto the measured ones: a line-to-line least squares.
//!
//! Per axis the residual is the tilt between the directions, scaled by [`TILT_SCALE_MM`] so
//! that angles and distances weigh alike, and the distance of the measured axis point from the
//! mapped nominal axis. Two non-parallel axes fix all six degrees of freedom.

use nalgebra::{
    DMatrix, DVector, Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3,
};

use super::RobotError;
use crate::geometry::{Line, angle_between, proper_rotation};
use crate::limits::MAX_FRAME_FIT_ITERATIONS;

/// A tilt of 1 mrad weighs like a miss of this many mm (1 m lever).
pub const TILT_SCALE_MM: f64 = 1000.0;

/// The fitted transform and how well each axis fits.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameFit {
    /// Maps robot-base coordinates to measurement coordinates (mm).
    pub base_to_measurement: Isometry3<f64>,
    /// Per joint: angle between the mapped nominal and measured directions (deg) and distance
    /// of the measured axis point from the mapped nominal axis (mm).
    pub residuals: Vec<(u32, f64, f64)>,
}

fn residuals(transform: &Isometry3<f64>, pairs: &[(Line, Line)]) -> DVector<f64> {
    let mut r = DVector::zeros(6 * pairs.len());
    for (i, (nominal, measured)) in pairs.iter().enumerate() {
        let d = transform.rotation * nominal.direction;
        let p = transform * nalgebra::Point3::from(nominal.point);
        let tilt = (d - measured.direction) * TILT_SCALE_MM;
        let offset = measured.point - p.coords;
        let miss = offset - d * offset.dot(&d);
        r.fixed_rows_mut::<3>(6 * i).copy_from(&tilt);
        r.fixed_rows_mut::<3>(6 * i + 3).copy_from(&miss);
    }
    r
}

/// A first guess: the rotation that best aligns the directions (Kabsch on unit vectors), then
/// the translation that best puts the measured points on the rotated nominal lines.
fn initial_guess(pairs: &[(Line, Line)]) -> Option<Isometry3<f64>> {
    let h: Matrix3<f64> = pairs
        .iter()
        .map(|(n, m)| m.direction * n.direction.transpose())
        .sum();
    // Closed form: `from_matrix` iterates without a bound.
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
        proper_rotation(&h)?,
    ));
    let mut normal = Matrix3::zeros();
    let mut rhs = Vector3::zeros();
    for (n, m) in pairs {
        let d = rotation * n.direction;
        let projector = Matrix3::identity() - d * d.transpose();
        normal += projector;
        rhs += projector * (m.point - rotation * n.point);
    }
    let t = normal.try_inverse()? * rhs;
    Some(Isometry3::from_parts(Translation3::from(t), rotation))
}

/// Fits the transform; `Ok(None)` with fewer than two axes or when they are all parallel, an
/// error when the fit is still moving after [`MAX_FRAME_FIT_ITERATIONS`] iterations.
pub fn fit_base_to_measurement(
    pairs: &[(u32, Line, Line)],
) -> Result<Option<FrameFit>, RobotError> {
    fit_within(pairs, MAX_FRAME_FIT_ITERATIONS)
}

/// [`fit_base_to_measurement`] in at most `max_iterations` Gauss-Newton iterations.
fn fit_within(
    pairs: &[(u32, Line, Line)],
    max_iterations: usize,
) -> Result<Option<FrameFit>, RobotError> {
    let lines: Vec<(Line, Line)> = pairs.iter().map(|(_, n, m)| (*n, *m)).collect();
    if lines.len() < 2 {
        return Ok(None);
    }
    let Some(mut transform) = initial_guess(&lines) else {
        return Ok(None);
    };
    // Gauss-Newton on a small rotation vector and translation, numeric Jacobian.
    let perturb = |t: &Isometry3<f64>, delta: &[f64; 6]| {
        let rotation = UnitQuaternion::from_scaled_axis(Vector3::new(delta[0], delta[1], delta[2]));
        Isometry3::from_parts(
            Translation3::from(t.translation.vector + Vector3::new(delta[3], delta[4], delta[5])),
            rotation * t.rotation,
        )
    };
    let mut converged = false;
    for _ in 0..max_iterations {
        let r0 = residuals(&transform, &lines);
        let mut jacobian = DMatrix::zeros(r0.len(), 6);
        for k in 0..6 {
            let h = if k < 3 { 1e-7 } else { 1e-4 };
            let mut plus = [0.0; 6];
            plus[k] = h;
            let mut minus = [0.0; 6];
            minus[k] = -h;
            let column = (residuals(&perturb(&transform, &plus), &lines)
                - residuals(&perturb(&transform, &minus), &lines))
                / (2.0 * h);
            jacobian.set_column(k, &column);
        }
        let normal = jacobian.transpose() * &jacobian;
        let Some(cholesky) = normal.cholesky() else {
            return Ok(None);
        };
        let step = cholesky.solve(&(-jacobian.transpose() * &r0));
        let delta: [f64; 6] = std::array::from_fn(|i| step[i]);
        let next = perturb(&transform, &delta);
        let better = residuals(&next, &lines).norm_squared() <= r0.norm_squared();
        if better {
            transform = next;
        }
        // A step that no longer lowers the residual is at its minimum to rounding: the start is
        // the closed-form fit, already near it, where Gauss-Newton converges quadratically.
        if !better || step.norm() < 1e-12 {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(RobotError::BaseFitNotConverged {
            iterations: max_iterations,
        });
    }
    let residuals = pairs
        .iter()
        .map(|(joint, nominal, measured)| {
            let d = transform.rotation * nominal.direction;
            let p = transform * nalgebra::Point3::from(nominal.point);
            let mapped = Line::new(p.coords, d);
            (
                *joint,
                angle_between(&d, &measured.direction).to_degrees(),
                (measured.point - mapped.nearest_point(&measured.point)).norm(),
            )
        })
        .collect();
    Ok(Some(FrameFit {
        base_to_measurement: transform,
        residuals,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_base_fit_still_moving_at_its_bound_is_an_error() {
        // Two nominal axes along x and z through the origin, measured turned 2 degrees and moved
        // a few mm, and a third that fits them only roughly: the fit needs several steps.
        let turn = UnitQuaternion::from_euler_angles(0.02, -0.03, 0.035);
        let shift = Vector3::new(5.0, -3.0, 8.0);
        let pairs: Vec<(u32, Line, Line)> = [
            (Vector3::zeros(), Vector3::x()),
            (Vector3::new(0.0, 0.0, 300.0), Vector3::z()),
            (Vector3::new(100.0, 0.0, 500.0), Vector3::y()),
        ]
        .into_iter()
        .enumerate()
        .map(|(i, (point, direction))| {
            let wobble = Vector3::new(0.4, -0.7, 0.2) * i as f64;
            let measured = Line::new(turn * point + shift + wobble, turn * direction);
            (i as u32 + 1, Line::new(point, direction), measured)
        })
        .collect();
        assert_eq!(
            fit_within(&pairs, 1),
            Err(RobotError::BaseFitNotConverged { iterations: 1 })
        );
        let fit = fit_within(&pairs, MAX_FRAME_FIT_ITERATIONS)
            .expect("converges")
            .expect("three axes fix the frame");
        assert!((fit.base_to_measurement.translation.vector - shift).norm() < 2.0);
    }
}
