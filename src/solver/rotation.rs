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
