//! What `--method chain` adds to the report: the noise the fit used (estimated by default),
//! what the data determine, and the covariance of all axes together. A new field within
//! format version 1 (see [`super::format`]): readers that do not know it ignore it.

use serde::{Deserialize, Serialize};

use crate::solver::chain::ChainFit;
use crate::solver::chain::fit::NoiseUsed;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChainReport {
    /// "given", "estimated-covariance" (the full 3x3, pooled over all residuals) or
    /// "estimated-isotropic" (one sigma, where the data support no more: `noise_note` says why).
    pub noise_model: String,
    /// The per-sample covariance the uncertainties assume, mm^2 (at the origin, for a camera).
    pub noise_covariance_mm2: [[f64; 3]; 3],
    /// Degrees of freedom of an estimated covariance, per coordinate.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_dof: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_note: Option<String>,
    pub rms_residual_mm: f64,
    /// Coordinates observed minus unknowns.
    pub dof: usize,
    pub iterations: usize,
    /// Of the whitened Jacobian at the solution, largest first, with angles as mm at
    /// `reach_mm` (the RMS distance of the observations from their centre).
    pub singular_values: Vec<f64>,
    /// Largest over smallest singular value; null when the smallest is 0.
    pub condition: Option<f64>,
    pub reach_mm: f64,
    /// Every direction below the noise floor, in words (its joints are in `failed_joints`).
    pub undetermined: Vec<String>,
    /// The joints of `axes_covariance`, 4 rows each.
    pub covariance_joints: Vec<u32>,
    /// The covariance of all axes together: per joint its tilts (rad) along its
    /// `covariance_basis`, then its shifts (mm) along it at its `point`, as each axis'
    /// `covariance` (which is the diagonal block).
    pub axes_covariance: Vec<Vec<f64>>,
}

impl From<&ChainFit> for ChainReport {
    fn from(fit: &ChainFit) -> Self {
        let covariance = fit.noise.model().covariance_at(&nalgebra::Vector3::zeros());
        let (noise_model, noise_dof, noise_note) = match &fit.noise {
            NoiseUsed::Given(_) => ("given", None, None),
            NoiseUsed::Estimated { dof, .. } => ("estimated-covariance", Some(*dof), None),
            NoiseUsed::EstimatedIsotropic { dof, why, .. } => {
                ("estimated-isotropic", Some(*dof / 3.0), Some(why.clone()))
            }
        };
        let identifiability = &fit.identifiability;
        ChainReport {
            noise_model: noise_model.to_string(),
            noise_covariance_mm2: std::array::from_fn(|i| {
                std::array::from_fn(|j| covariance[(i, j)])
            }),
            noise_dof,
            noise_note,
            rms_residual_mm: fit.rms_residual_mm,
            dof: fit.dof,
            iterations: fit.iterations,
            singular_values: identifiability.singular_values.clone(),
            condition: Some(identifiability.condition).filter(|c| c.is_finite()),
            reach_mm: identifiability.reach_mm,
            undetermined: identifiability.weak.iter().map(|w| w.words()).collect(),
            covariance_joints: fit.joints.iter().map(|j| j.joint).collect(),
            axes_covariance: fit
                .axes_covariance
                .row_iter()
                .map(|row| row.iter().copied().collect())
                .collect(),
        }
    }
}
