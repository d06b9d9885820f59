//! The geometry every layer shares: lines (joint axes), angles, a basis normal to a direction,
//! rotations about an axis and the rigid rotation that best maps one set of directions onto
//! another. nalgebra, f64, millimetres and radians.

use nalgebra::{Isometry3, Matrix3, Matrix4, Point3, Rotation3, Vector3};

use crate::limits::MAX_ITERATIONS;

/// Millimetres in a metre: axiscal measures in millimetres, URDF and the renderer in metres.
pub const MM_PER_M: f64 = 1000.0;

/// An infinite line: a joint axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    pub point: Vector3<f64>,
    /// Unit direction.
    pub direction: Vector3<f64>,
}

impl Line {
    /// The line through `point` along `direction` (normalised here).
    pub fn new(point: Vector3<f64>, direction: Vector3<f64>) -> Self {
        Line {
            point,
            direction: direction.normalize(),
        }
    }

    /// The point of the line nearest `p`.
    pub fn nearest_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.point + self.direction * (p - self.point).dot(&self.direction)
    }

    /// The line moved by the rigid transform `t` (into another frame).
    pub fn transformed(&self, t: &Isometry3<f64>) -> Line {
        Line::new(
            (t * Point3::from(self.point)).coords,
            t.rotation * self.direction,
        )
    }
}

/// A joint axis with its covariance, as the solver estimates it, a report keeps it and the DH
/// propagation, the validation and the comparison read it: the tilt of the direction (rad)
/// along `basis[0]` and `basis[1]`, then the shift (mm) along them of the line's point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UncertainLine {
    pub joint: u32,
    pub line: Line,
    pub basis: [Vector3<f64>; 2],
    /// Row/column order: tilt along basis[0], basis[1], shift along basis[0], basis[1].
    pub covariance: Matrix4<f64>,
}

impl UncertainLine {
    /// The line moved by `delta` (tilt, tilt, shift, shift) in its covariance's coordinates.
    pub fn perturbed(&self, delta: &[f64; 4]) -> Line {
        let [b0, b1] = self.basis;
        Line::new(
            self.line.point + b0 * delta[2] + b1 * delta[3],
            self.line.direction + b0 * delta[0] + b1 * delta[1],
        )
    }

    /// The axis in another frame: turned by `rotation`, then shifted by `translation` (mm). The
    /// covariance, in the axis' own basis, moves with it unchanged.
    pub fn moved(&self, rotation: &Rotation3<f64>, translation: &Vector3<f64>) -> Self {
        Self {
            line: Line {
                point: rotation * self.line.point + translation,
                direction: rotation * self.line.direction,
            },
            basis: self.basis.map(|b| rotation * b),
            ..*self
        }
    }
}

/// Where the common perpendicular of two non-parallel lines meets each of them.
pub fn feet_of_common_perpendicular(a: &Line, b: &Line) -> (Vector3<f64>, Vector3<f64>) {
    let w = a.point - b.point;
    let c = a.direction.dot(&b.direction);
    let (d, e) = (a.direction.dot(&w), b.direction.dot(&w));
    let denominator = 1.0 - c * c;
    (
        a.point + a.direction * ((c * e - d) / denominator),
        b.point + b.direction * ((e - c * d) / denominator),
    )
}

/// The angle between two vectors, radians, accurate at small angles too (acos is not).
pub fn angle_between(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}

/// Signed angle of a (degrees) wrapped into (-180, 180].
pub fn wrap_deg(a: f64) -> f64 {
    let w = (a + 180.0).rem_euclid(360.0) - 180.0;
    if w == -180.0 { 180.0 } else { w }
}

/// Two unit vectors completing the unit vector `e` to a right-handed orthonormal basis
/// (`e` x first = second). The same `e` always gives the same basis, so covariances written
/// in it can be compared.
pub fn normal_basis(e: &Vector3<f64>) -> [Vector3<f64>; 2] {
    let helper = if e.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let w1 = e.cross(&helper).normalize();
    [w1, e.cross(&w1)]
}

/// Rodrigues: the rotation by `angle` (radians) about the unit vector `e`.
pub fn rotation_about(e: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (sin, cos) = angle.sin_cos();
    Matrix3::identity() * cos + e.cross_matrix() * sin + e * e.transpose() * (1.0 - cos)
}

/// The proper rotation nearest `h` = sum of `to_j from_j^T` (Kabsch, Horn): its polar factor
/// from the SVD, with the sign of the smallest singular direction corrected to det +1.
/// `None` when `h` is not finite, the SVD does not converge in [`MAX_ITERATIONS`] sweeps (nalgebra's
/// own loop has no bound, and never ends on a NaN) or `h` has rank below 2 (the rotation is
/// then not determined).
pub fn proper_rotation(h: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    if !h.iter().all(|v| v.is_finite()) {
        return None;
    }
    let svd = h.try_svd(true, true, f64::EPSILON, MAX_ITERATIONS)?;
    let (u, v_t) = svd.u.zip(svd.v_t)?;
    if svd.singular_values.iter().filter(|s| **s > 0.0).count() < 2 {
        return None;
    }
    let mut correction = Matrix3::identity();
    if (u * v_t).determinant() < 0.0 {
        correction[(2, 2)] = -1.0;
    }
    Some(u * correction * v_t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrapping_keeps_angles_in_the_half_open_turn() {
        assert_eq!(wrap_deg(180.0), 180.0);
        assert_eq!(wrap_deg(-180.0), 180.0);
        assert_eq!(wrap_deg(190.0), -170.0);
        assert_eq!(wrap_deg(-370.0), -10.0);
    }

    #[test]
    fn small_angles_keep_their_digits() {
        let a = Vector3::x();
        let b = Vector3::new(1.0, 1e-9, 0.0);
        assert!((angle_between(&a, &b) - 1e-9).abs() < 1e-20);
    }

    #[test]
    fn the_normal_basis_is_right_handed_and_orthonormal() {
        for e in [
            Vector3::x(),
            Vector3::y(),
            Vector3::new(0.3, -0.4, 0.866).normalize(),
        ] {
            let [u, v] = normal_basis(&e);
            assert!(u.dot(&e).abs() < 1e-15 && v.dot(&e).abs() < 1e-15);
            assert!((u.norm() - 1.0).abs() < 1e-15 && (v.norm() - 1.0).abs() < 1e-15);
            assert!((e.cross(&u) - v).norm() < 1e-15);
        }
    }

    #[test]
    fn rodrigues_turns_right_handed() {
        let r = rotation_about(&Vector3::z(), std::f64::consts::FRAC_PI_2);
        assert!((r * Vector3::x() - Vector3::y()).norm() < 1e-15);
    }

    #[test]
    fn the_nearest_rotation_of_a_rotated_set_is_that_rotation() {
        let truth = rotation_about(&Vector3::new(1.0, 2.0, 3.0).normalize(), 0.7);
        let from = [Vector3::x(), Vector3::y(), Vector3::new(0.0, 0.0, 2.0)];
        let h: Matrix3<f64> = from.iter().map(|f| (truth * f) * f.transpose()).sum();
        let found = proper_rotation(&h).expect("rank 3");
        assert!((found - truth).norm() < 1e-12);
        // A mirrored set still gives a proper rotation.
        let mirrored = h * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0));
        assert!((proper_rotation(&mirrored).expect("rank 3").determinant() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn feet_of_skew_lines() {
        let a = Line::new(Vector3::zeros(), Vector3::x());
        let b = Line::new(Vector3::new(0.0, 0.0, 5.0), Vector3::y());
        let (fa, fb) = feet_of_common_perpendicular(&a, &b);
        assert!(fa.norm() < 1e-15);
        assert!((fb - Vector3::new(0.0, 0.0, 5.0)).norm() < 1e-15);
    }
}
