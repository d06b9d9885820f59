//! A report read back is checked before anything builds on it: its geometry in range and its
//! covariances usable, so that a hand-edited or corrupted file is an error naming what is wrong.

use super::Report;
use crate::limits::{MAX_ANGLE_DEG, MAX_COORDINATE_MM};

impl Report {
    /// What a figure or a validation builds on, in range (JSON holds no NaN, but any size): the
    /// axes' points and the home markers within [`MAX_COORDINATE_MM`], unit directions, angles
    /// within [`MAX_ANGLE_DEG`], and a rigid `base_to_measurement`. A transform of 1e300 used
    /// to hang the renderer.
    pub(super) fn check_geometry(&self) -> Result<(), String> {
        let in_range = |v: &[f64]| v.iter().all(|c| c.abs() <= MAX_COORDINATE_MM);
        let angles = |v: &[f64]| v.iter().all(|a| a.abs() <= MAX_ANGLE_DEG);
        for axis in &self.axes {
            let norm = nalgebra::Vector3::from(axis.direction).norm();
            if !in_range(&axis.point) || (norm - 1.0).abs() > 1e-6 {
                return Err(format!(
                    "joint {}'s axis is not a unit direction through a point within +-{MAX_COORDINATE_MM:e} mm",
                    axis.joint
                ));
            }
        }
        if let Some(home) = &self.home_markers {
            if !angles(&home.home_deg) {
                return Err(format!(
                    "home_markers.home_deg holds an angle beyond +-{MAX_ANGLE_DEG} deg"
                ));
            }
            if let Some(marker) = home.markers.iter().find(|m| !in_range(&m.position)) {
                return Err(format!(
                    "home marker {} is beyond +-{MAX_COORDINATE_MM:e} mm",
                    marker.marker
                ));
            }
        }
        let Some(nominal) = &self.nominal else {
            return Ok(());
        };
        if !angles(&nominal.home_deg) {
            return Err(format!(
                "nominal.home_deg holds an angle beyond +-{MAX_ANGLE_DEG} deg"
            ));
        }
        if let Some(m) = nominal.base_to_measurement {
            let h = nalgebra::Matrix4::from_fn(|i, j| m[i][j]);
            let rotation = h.fixed_view::<3, 3>(0, 0);
            let orthonormal =
                (rotation.transpose() * rotation - nalgebra::Matrix3::identity()).amax() < 1e-6
                    && rotation.determinant() > 0.0;
            let translation = [h[(0, 3)], h[(1, 3)], h[(2, 3)]];
            if !orthonormal || !in_range(&translation) || m[3] != [0.0, 0.0, 0.0, 1.0] {
                return Err(format!(
                    "base_to_measurement is not a rigid transform (a rotation, a translation within +-{MAX_COORDINATE_MM:e} mm, last row 0 0 0 1)"
                ));
            }
        }
        Ok(())
    }
}

impl Report {
    /// Every axis' covariance as `compare` and `validate` weigh by it: given with its basis
    /// (two unit vectors normal to the axis and to each other), symmetric and positive
    /// definite. A covariance of -I used to surface as "singular together" in a comparison,
    /// naming neither report; a slightly indefinite one was used as it was.
    pub(super) fn check_covariances(&self) -> Result<(), String> {
        for axis in &self.axes {
            let joint = axis.joint;
            let (c, basis) = match (axis.covariance, axis.covariance_basis) {
                (None, None) => continue,
                (Some(c), Some(basis)) => (c, basis),
                (Some(_), None) => {
                    return Err(format!(
                        "joint {joint} has a covariance but no covariance_basis to read it in"
                    ));
                }
                (None, Some(_)) => {
                    return Err(format!(
                        "joint {joint} has a covariance_basis but no covariance"
                    ));
                }
            };
            covariance_problem(&c, &basis, &axis.direction)
                .map_or(Ok(()), |problem| Err(format!("joint {joint}'s {problem}")))?;
        }
        Ok(())
    }
}

/// What is wrong with a 4 x 4 covariance in `basis` of an axis along `direction`, if anything.
fn covariance_problem(
    c: &[[f64; 4]; 4],
    basis: &[[f64; 3]; 2],
    direction: &[f64; 3],
) -> Option<String> {
    use nalgebra::Vector3;
    let [b0, b1] = basis.map(Vector3::from);
    let d = Vector3::from(*direction);
    let unit = |v: &Vector3<f64>| (v.norm() - 1.0).abs() <= 1e-6;
    if !unit(&b0)
        || !unit(&b1)
        || [b0.dot(&b1), b0.dot(&d), b1.dot(&d)]
            .iter()
            .any(|x| x.abs() > 1e-6)
    {
        return Some(
            "covariance_basis is not two unit vectors normal to each other and to the axis"
                .to_string(),
        );
    }
    const NAMES: [&str; 4] = ["tilt 0", "tilt 1", "shift 0", "shift 1"];
    if let Some(i) = (0..4).find(|&i| c[i][i] <= 0.0) {
        return Some(format!(
            "covariance is not positive definite: the variance of {} (entry [{i}][{i}]) is {}",
            NAMES[i], c[i][i]
        ));
    }
    // Relative to the entries' scale (rad^2 beside mm^2): the solver writes it symmetric to
    // rounding. Square roots first, so that no product overflows.
    let scale = |i: usize, j: usize| c[i][i].sqrt() * c[j][j].sqrt();
    let asymmetric = (0..4)
        .flat_map(|i| (i + 1..4).map(move |j| (i, j)))
        .find(|&(i, j)| (c[i][j] - c[j][i]).abs() > 1e-9 * scale(i, j));
    if let Some((i, j)) = asymmetric {
        return Some(format!(
            "covariance is not symmetric: entry [{i}][{j}] is {} but [{j}][{i}] is {}",
            c[i][j], c[j][i]
        ));
    }
    // The correlations, whose Cholesky factor exists exactly when the covariance is positive
    // definite, without the units' scales in the way.
    let correlation = nalgebra::Matrix4::from_fn(|i, j| 0.5 * (c[i][j] + c[j][i]) / scale(i, j));
    if correlation.cholesky().is_none() {
        // Bounded: an eigen-decomposition may iterate for ever on a matrix it cannot reduce.
        let smallest = correlation
            .try_symmetric_eigen(f64::EPSILON, crate::limits::MAX_ITERATIONS)
            .map(|e| e.eigenvalues.min())
            .filter(|v| v.is_finite())
            .map_or_else(String::new, |v| {
                format!(": its correlation matrix has the eigenvalue {v:.3e}")
            });
        return Some(format!("covariance is not positive definite{smallest}"));
    }
    None
}
