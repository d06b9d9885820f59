//! An axis' covariance in its own basis: tilt of the direction, shift of the point.

use nalgebra::{Matrix4, Vector3};

use crate::geometry::{Line, UncertainLine};

/// The covariance of an axis: first the direction's tilt (radians) along `basis[0]` and
/// `basis[1]`, then the shift (mm) along them of where the axis crosses the plane normal to it
/// through its point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisCovariance {
    pub basis: [Vector3<f64>; 2],
    pub covariance: Matrix4<f64>,
}

impl AxisCovariance {
    /// sqrt(trace) of the direction block: the expected RMS angle to the truth, degrees.
    pub fn direction_std_deg(&self) -> f64 {
        (self.covariance[(0, 0)] + self.covariance[(1, 1)])
            .max(0.0)
            .sqrt()
            .to_degrees()
    }

    /// The covariance at the axis point a distance `t` along the direction from this one: the
    /// shift there is the shift here plus `t` times the tilt.
    pub fn along(&self, t: f64) -> AxisCovariance {
        AxisCovariance {
            basis: self.basis,
            covariance: along(&self.covariance, t),
        }
    }

    /// sqrt(trace) of the position block: the expected RMS miss of the axis point, mm.
    pub fn point_std_mm(&self) -> f64 {
        (self.covariance[(2, 2)] + self.covariance[(3, 3)])
            .max(0.0)
            .sqrt()
    }

    /// This covariance on the axis `line` of `joint`, whose point it was taken at.
    pub fn on_line(&self, joint: u32, line: Line) -> UncertainLine {
        UncertainLine {
            joint,
            line,
            basis: self.basis,
            covariance: self.covariance,
        }
    }
}

/// A covariance of tilt and shift (as [`AxisCovariance`]'s) at a point `t` further along the
/// axis: the shift there is the shift here plus t times the tilt.
pub fn along(covariance: &Matrix4<f64>, t: f64) -> Matrix4<f64> {
    let mut m = Matrix4::identity();
    m[(2, 0)] = t;
    m[(3, 1)] = t;
    m * covariance * m.transpose()
}
