//! The camera's noise: the covariance of one sample of a marker position, which the fit
//! whitens residuals by, the delta method pushes through the per-pose estimators and the
//! rigidity check scales each distance by. Optical systems see depth worse than across, so
//! the covariance need not be isotropic, and with a camera model it depends on where the
//! marker is.

use nalgebra::{Matrix3, Vector3};

use crate::io::measurements::Measurements;

/// Where a fixed covariance came from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CovarianceOrigin {
    /// Three sigmas along the measurement frame's axes (`--sigma-xyz`).
    Diagonal,
    /// A full matrix given by the user (`--noise-cov`).
    Given,
    /// Pooled from the samples' spread about their means; `dof` is its degrees of freedom
    /// (samples minus means), so each variance has a relative standard deviation of
    /// sqrt(2 / dof).
    FromSamples { dof: f64 },
}

/// The per-sample noise of a measured marker position, mm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NoiseModel {
    /// The same sigma along every direction.
    Isotropic { sigma_mm: f64 },
    /// One covariance for every observation, in the measurement frame, mm^2.
    Covariance {
        covariance_mm2: Matrix3<f64>,
        origin: CovarianceOrigin,
    },
    /// A camera at `position_mm`: `sigma_depth_mm` along each observation's line of sight
    /// from it, `sigma_lateral_mm` across.
    Camera {
        position_mm: Vector3<f64>,
        sigma_lateral_mm: f64,
        sigma_depth_mm: f64,
    },
}

/// Why a covariance cannot describe noise.
#[derive(Debug, Clone, PartialEq)]
pub enum CovarianceProblem {
    NotFinite,
    NotSymmetric {
        row: usize,
        column: usize,
        upper: f64,
        lower: f64,
    },
    NotPositiveDefinite {
        smallest: f64,
    },
}

impl CovarianceProblem {
    /// What is wrong, in a sentence.
    pub fn message(&self) -> String {
        match self {
            CovarianceProblem::NotFinite => "the covariance has a non-finite entry".to_string(),
            CovarianceProblem::NotSymmetric {
                row,
                column,
                upper,
                lower,
            } => format!(
                "the covariance is not symmetric: entry ({row}, {column}) is {upper} but ({column}, {row}) is {lower}"
            ),
            CovarianceProblem::NotPositiveDefinite { smallest } => format!(
                "the covariance is not positive definite: its smallest eigenvalue is {smallest:e} mm^2"
            ),
        }
    }
}

/// The per-sample covariance pooled over every marker of every pose from the samples' spread
/// about their means, each observation weighed by its degrees of freedom (samples minus one;
/// effective samples minus one for a take's correlated frames), with their sum. It sees only the
/// jitter between samples, not what stays the same within a pose. `None` unless every
/// observation averages at least two samples and the pooled matrix is a covariance.
pub fn pooled_sample_covariance(measurements: &Measurements) -> Option<NoiseModel> {
    let mut scatter = Matrix3::zeros();
    let mut dof = 0.0;
    for observation in measurements
        .joints
        .iter()
        .flat_map(|j| &j.poses)
        .flat_map(|p| p.markers.iter().flatten())
    {
        if observation.samples < 2 {
            return None;
        }
        scatter += observation.sample_covariance_mm2 * observation.covariance_dof;
        dof += observation.covariance_dof;
    }
    if dof <= 0.0 {
        return None;
    }
    let covariance_mm2 = scatter / dof;
    check_covariance(&covariance_mm2).ok()?;
    Some(NoiseModel::Covariance {
        covariance_mm2,
        origin: CovarianceOrigin::FromSamples { dof },
    })
}

/// Checks that `covariance` (mm^2) is finite, symmetric (to a relative 1e-9) and positive
/// definite: a covariance the fit can invert.
pub fn check_covariance(covariance: &Matrix3<f64>) -> Result<(), CovarianceProblem> {
    if !covariance.iter().all(|v| v.is_finite()) {
        return Err(CovarianceProblem::NotFinite);
    }
    let size = covariance.amax();
    for row in 0..3 {
        for column in (row + 1)..3 {
            let (upper, lower) = (covariance[(row, column)], covariance[(column, row)]);
            if (upper - lower).abs() > 1e-9 * size {
                return Err(CovarianceProblem::NotSymmetric {
                    row,
                    column,
                    upper,
                    lower,
                });
            }
        }
    }
    let smallest = covariance.symmetric_eigenvalues().min();
    if !(smallest > 1e-12 * size && smallest > 0.0) {
        return Err(CovarianceProblem::NotPositiveDefinite { smallest });
    }
    Ok(())
}

impl NoiseModel {
    /// The same camera for data moved by `offset` (the solver's centred frame): a camera's
    /// position moves with them, a covariance does not.
    pub fn shifted(self, offset: &Vector3<f64>) -> NoiseModel {
        match self {
            NoiseModel::Camera {
                position_mm,
                sigma_lateral_mm,
                sigma_depth_mm,
            } => NoiseModel::Camera {
                position_mm: position_mm + offset,
                sigma_lateral_mm,
                sigma_depth_mm,
            },
            other => other,
        }
    }

    /// The diagonal model of three per-axis sigmas.
    pub fn diagonal(sigma_xyz_mm: [f64; 3]) -> NoiseModel {
        NoiseModel::Covariance {
            covariance_mm2: Matrix3::from_diagonal(&Vector3::from(sigma_xyz_mm.map(|s| s * s))),
            origin: CovarianceOrigin::Diagonal,
        }
    }

    /// The covariance of one sample of a marker at `position` (mm^2).
    pub fn covariance_at(&self, position: &Vector3<f64>) -> Matrix3<f64> {
        match *self {
            NoiseModel::Isotropic { sigma_mm } => Matrix3::identity() * (sigma_mm * sigma_mm),
            NoiseModel::Covariance { covariance_mm2, .. } => covariance_mm2,
            NoiseModel::Camera {
                position_mm,
                sigma_lateral_mm,
                sigma_depth_mm,
            } => {
                let lateral = sigma_lateral_mm * sigma_lateral_mm;
                let sight = (position - position_mm)
                    .try_normalize(1e-9)
                    .unwrap_or_else(Vector3::z);
                Matrix3::identity() * lateral
                    + sight * sight.transpose() * (sigma_depth_mm * sigma_depth_mm - lateral)
            }
        }
    }

    /// The RMS of the three principal sigmas, mm: the one number a report's `sigma_mm`
    /// gives for a model that is not isotropic (the sigma itself for an isotropic one).
    pub fn rms_sigma_mm(&self) -> f64 {
        match *self {
            NoiseModel::Isotropic { sigma_mm } => sigma_mm,
            NoiseModel::Covariance { covariance_mm2, .. } => (covariance_mm2.trace() / 3.0).sqrt(),
            NoiseModel::Camera {
                sigma_lateral_mm,
                sigma_depth_mm,
                ..
            } => ((2.0 * sigma_lateral_mm.powi(2) + sigma_depth_mm.powi(2)) / 3.0).sqrt(),
        }
    }

    /// The model's name, as reports and the command line spell it.
    pub fn kind(&self) -> &'static str {
        match self {
            NoiseModel::Isotropic { .. } => "isotropic",
            NoiseModel::Covariance {
                origin: CovarianceOrigin::Diagonal,
                ..
            } => "diagonal",
            NoiseModel::Covariance {
                origin: CovarianceOrigin::Given,
                ..
            } => "covariance",
            NoiseModel::Covariance {
                origin: CovarianceOrigin::FromSamples { .. },
                ..
            } => "from-samples",
            NoiseModel::Camera { .. } => "camera",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_camera_model_is_deep_along_the_line_of_sight() {
        let camera = NoiseModel::Camera {
            position_mm: Vector3::new(0.0, 0.0, -2000.0),
            sigma_lateral_mm: 0.2,
            sigma_depth_mm: 0.8,
        };
        let marker = Vector3::new(300.0, -400.0, 0.0);
        let sight = (marker - Vector3::new(0.0, 0.0, -2000.0)).normalize();
        let s = camera.covariance_at(&marker);
        assert!((sight.dot(&(s * sight)) - 0.64).abs() < 1e-12);
        let across = sight.cross(&Vector3::x()).normalize();
        assert!((across.dot(&(s * across)) - 0.04).abs() < 1e-12);
        assert!((s.trace() - (0.64 + 2.0 * 0.04)).abs() < 1e-12);
        assert!((camera.rms_sigma_mm() - (0.72f64 / 3.0).sqrt()).abs() < 1e-12);
        let diagonal = NoiseModel::diagonal([0.2, 0.2, 0.8]);
        let expected = Matrix3::from_diagonal(&Vector3::new(0.04, 0.04, 0.64));
        assert!((diagonal.covariance_at(&marker) - expected).amax() < 1e-15);
        assert!((diagonal.rms_sigma_mm() - camera.rms_sigma_mm()).abs() < 1e-15);
    }

    #[test]
    fn pooled_samples_estimate_the_camera_covariance() {
        use crate::experiment::montecarlo::Scenario;
        let truth = Matrix3::new(0.04, 0.01, 0.0, 0.01, 0.09, -0.02, 0.0, -0.02, 0.64);
        let mut scenario = Scenario::paper();
        scenario.noise.samples = 20;
        scenario.camera = Some(NoiseModel::Covariance {
            covariance_mm2: truth,
            origin: CovarianceOrigin::Given,
        });
        let Some(NoiseModel::Covariance {
            covariance_mm2,
            origin: CovarianceOrigin::FromSamples { dof },
        }) = pooled_sample_covariance(&scenario.measure(4))
        else {
            panic!("20 samples per pose give a pooled covariance");
        };
        // 4 joints x 7 poses x 5 markers x 19.
        assert!((dof - 2660.0).abs() < 1e-9);
        // Each entry within 4 of its standard deviations, sqrt((s_ij^2 + s_ii s_jj) / dof).
        for i in 0..3 {
            for j in 0..3 {
                let std = ((truth[(i, j)].powi(2) + truth[(i, i)] * truth[(j, j)]) / dof).sqrt();
                assert!(
                    (covariance_mm2[(i, j)] - truth[(i, j)]).abs() < 4.0 * std,
                    "{covariance_mm2}"
                );
            }
        }
        scenario.noise.samples = 1;
        assert_eq!(pooled_sample_covariance(&scenario.measure(4)), None);
    }

    #[test]
    fn only_finite_symmetric_positive_definite_matrices_are_covariances() {
        let good = Matrix3::new(0.04, 0.01, 0.0, 0.01, 0.09, 0.0, 0.0, 0.0, 0.64);
        assert_eq!(check_covariance(&good), Ok(()));
        let mut skew = good;
        skew[(0, 1)] = 0.02;
        assert!(matches!(
            check_covariance(&skew),
            Err(CovarianceProblem::NotSymmetric {
                row: 0,
                column: 1,
                ..
            })
        ));
        let singular = Matrix3::new(1.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0);
        assert!(matches!(
            check_covariance(&singular),
            Err(CovarianceProblem::NotPositiveDefinite { .. })
        ));
        assert!(matches!(
            check_covariance(&(-good)),
            Err(CovarianceProblem::NotPositiveDefinite { .. })
        ));
        let mut nan = good;
        nan[(2, 2)] = f64::NAN;
        assert_eq!(check_covariance(&nan), Err(CovarianceProblem::NotFinite));
    }
}
