//! One pose's rotation from the reference: the paper's least squares and polar filter, or
//! the optimal rotation (Kabsch), with its axis and angle.

use nalgebra::{Matrix3, Vector3};

use super::super::lsq::ThinQr;
use super::super::polar::{PolarFailure, polar_decomposition};
use super::super::rotation::axis_angle;
use super::least_squares_map;
use crate::geometry::proper_rotation;

/// The single-pose estimate: Q~ by least squares, O by the polar decomposition, axis and angle.
#[derive(Debug, Clone, PartialEq)]
pub struct RotationFit {
    pub rotation: Matrix3<f64>,
    /// Largest entry of E = U - I, for the paper's estimator.
    pub polar_error: Option<f64>,
    /// Unit axis and angle (radians, in [0, pi]) of `rotation`.
    pub axis: Vector3<f64>,
    pub angle: f64,
    pub rms_residual: f64,
}

/// Why a single pose gave no rotation.
#[derive(Debug, Clone, PartialEq)]
pub enum RotationFailure {
    Singular,
    Reflection {
        determinant: f64,
    },
    NoRotation,
    /// The polar decomposition was still moving after this many Newton iterations.
    NotConverged {
        iterations: usize,
    },
}

impl From<PolarFailure> for RotationFailure {
    fn from(failure: PolarFailure) -> Self {
        match failure {
            PolarFailure::Singular => Self::Singular,
            PolarFailure::NotConverged { iterations } => Self::NotConverged { iterations },
        }
    }
}

/// Fits one pose: `reference` and `moved` are the centred marker vectors r_j and r'_j.
pub fn fit_rotation(
    qr: &ThinQr,
    reference: &[Vector3<f64>],
    moved: &[Vector3<f64>],
) -> Result<RotationFit, RotationFailure> {
    let q = least_squares_map(qr, moved).ok_or(RotationFailure::Singular)?;
    let determinant = q.determinant();
    if determinant < 0.0 {
        return Err(RotationFailure::Reflection { determinant });
    }
    let polar = polar_decomposition(&q)?;
    let rotation = polar.orthogonal;
    finish_fit(rotation, Some(polar.max_error()), reference, moved)
}

/// Fits one pose by the optimal rotation: the polar factor of H = sum r'_j r_j^T, corrected to
/// det +1 (Kabsch). For a 3D cloud (`flat` false) a negative det H means the pose is mirrored
/// and is refused like the paper's reflections; for a flat cloud its sign is noise.
pub fn fit_rotation_kabsch(
    reference: &[Vector3<f64>],
    moved: &[Vector3<f64>],
    flat: bool,
) -> Result<RotationFit, RotationFailure> {
    let rotation = kabsch_rotation(reference, moved, flat)?;
    finish_fit(rotation, None, reference, moved)
}

fn finish_fit(
    rotation: Matrix3<f64>,
    polar_error: Option<f64>,
    reference: &[Vector3<f64>],
    moved: &[Vector3<f64>],
) -> Result<RotationFit, RotationFailure> {
    let axis = axis_angle(&rotation).ok_or(RotationFailure::NoRotation)?;
    let sum_sq: f64 = reference
        .iter()
        .zip(moved)
        .map(|(r, rp)| (rp - rotation * r).norm_squared())
        .sum();
    Ok(RotationFit {
        rotation,
        polar_error,
        axis: axis.axis,
        angle: axis.angle,
        rms_residual: (sum_sq / reference.len() as f64).sqrt(),
    })
}

/// The det-corrected optimal rotation taking `reference` onto `moved` (both centred).
pub fn kabsch_rotation(
    reference: &[Vector3<f64>],
    moved: &[Vector3<f64>],
    flat: bool,
) -> Result<Matrix3<f64>, RotationFailure> {
    let h: Matrix3<f64> = moved
        .iter()
        .zip(reference)
        .map(|(rp, r)| rp * r.transpose())
        .sum();
    let determinant = h.determinant();
    if determinant < 0.0 && !flat {
        return Err(RotationFailure::Reflection { determinant });
    }
    proper_rotation(&h).ok_or(RotationFailure::Singular)
}
