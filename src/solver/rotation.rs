//! Axis and angle of a rotation matrix from its linear invariants (paper eq. 6-7).

use nalgebra::{Matrix3, Vector3};

/// vect(M): the axial vector of the skew part of M; for a rotation it is e sin(phi).
pub fn vect(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    ) * 0.5
}

/// A rotation by `angle` (radians, in [0, pi]) about the unit vector `axis`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisAngle {
    pub axis: Vector3<f64>,
    pub angle: f64,
}

/// Axis and angle of a rotation matrix; `None` for the identity, which has no axis.
///
/// phi = atan2(|vect O|, (tr O - 1) / 2) stays accurate at small angles, where the trace alone
/// loses half the digits. Past 90 degrees the axis comes from the symmetric part
/// (O + O^T) / 2 - cos(phi) I = (1 - cos(phi)) e e^T, which stays well conditioned up to 180
/// degrees where vect(O) vanishes; vect(O) then only picks the sign.
pub fn axis_angle(o: &Matrix3<f64>) -> Option<AxisAngle> {
    let v = vect(o);
    let sin = v.norm();
    let cos = (o.trace() - 1.0) * 0.5;
    let angle = sin.atan2(cos);
    if cos >= 0.0 {
        if sin == 0.0 {
            return None;
        }
        return Some(AxisAngle {
            axis: v / sin,
            angle,
        });
    }
    let outer = (o + o.transpose()) * 0.5 - Matrix3::identity() * cos;
    let k = outer.diagonal().imax();
    let column: Vector3<f64> = outer.column(k).into();
    let mut axis = column.normalize();
    if axis.dot(&v) < 0.0 {
        axis = -axis;
    }
    Some(AxisAngle { axis, angle })
}

#[cfg(test)]
mod tests {
    use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::solver::test_support::random_vector;

    #[test]
    fn vect_of_a_rotation_is_axis_times_sine() {
        let axis = Vector3::new(1.0, -2.0, 0.5).normalize();
        let phi = 0.7;
        let r = Rotation3::from_axis_angle(&Unit::new_normalize(axis), phi).into_inner();
        assert!((vect(&r) - axis * phi.sin()).norm() < 1e-15);
        assert!((r.trace() - (1.0 + 2.0 * phi.cos())).abs() < 1e-15);
    }

    #[test]
    fn axis_and_angle_are_accurate_from_tiny_angles_to_180_degrees() {
        let mut rng = ChaCha8Rng::seed_from_u64(15);
        let pi = std::f64::consts::PI;
        for phi in [
            1e-9,
            1e-6,
            1e-3,
            0.1,
            1.0,
            pi / 2.0,
            2.0,
            3.0,
            pi - 1e-4,
            pi - 1e-8,
            pi,
        ] {
            for _ in 0..50 {
                let axis = random_vector(&mut rng, 1.0).normalize();
                let r = Rotation3::from_axis_angle(&Unit::new_normalize(axis), phi).into_inner();
                let got = axis_angle(&r).expect("not the identity");
                assert!(
                    (got.angle - phi).abs() <= 4e-16 * phi.max(1.0) * 8.0,
                    "phi {phi}: angle {}",
                    got.angle
                );
                // At exactly 180 degrees +e and -e are the same rotation.
                let error = if phi == pi {
                    (got.axis - axis).norm().min((got.axis + axis).norm())
                } else {
                    (got.axis - axis).norm()
                };
                assert!(error < 1e-9, "phi {phi}: axis error {error:e}");
            }
        }
        assert!(axis_angle(&Matrix3::identity()).is_none());
    }
}
