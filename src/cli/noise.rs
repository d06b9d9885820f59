//! The camera's noise as `solve`, `plan` and `simulate` take it besides `--sigma`: per axis,
//! a full covariance from a file, or a camera whose depth noise lies along each line of sight.

use std::path::PathBuf;

use anyhow::Result;
use axiscal::solver::NoiseModel;
use axiscal::solver::noise_file::read_noise_covariance;
use clap::Args;

use super::args::{point_mm, sigma_mm, sigmas_mm};

#[derive(Args)]
pub struct NoiseModelArgs {
    /// Noise per sample along the measurement frame's x, y and z, mm (a diagonal covariance),
    /// instead of --sigma.
    #[arg(long, value_name = "SX,SY,SZ", value_parser = sigmas_mm,
          conflicts_with_all = ["sigma", "noise_cov", "camera_at"])]
    sigma_xyz: Option<[f64; 3]>,
    /// A full per-sample covariance in the measurement frame, mm^2, instead of --sigma: JSON
    /// {"covariance_mm2": [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]}.
    #[arg(long, value_name = "FILE.json", conflicts_with_all = ["sigma", "camera_at"])]
    noise_cov: Option<PathBuf>,
    /// A camera at X,Y,Z (mm, measurement frame) instead of --sigma: each observation has
    /// --sigma-depth along its line of sight from there and --sigma-lateral across it.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, value_parser = point_mm,
          requires_all = ["sigma_lateral", "sigma_depth"], conflicts_with = "sigma")]
    camera_at: Option<[f64; 3]>,
    /// The camera's noise per sample across the line of sight, mm.
    #[arg(long, value_name = "MM", value_parser = sigma_mm, requires = "camera_at")]
    sigma_lateral: Option<f64>,
    /// The camera's noise per sample along the line of sight, mm.
    #[arg(long, value_name = "MM", value_parser = sigma_mm, requires = "camera_at")]
    sigma_depth: Option<f64>,
}

impl NoiseModelArgs {
    /// The model these flags give; `None` where none of them is given.
    /// The file these options read, if any.
    pub fn inputs(&self) -> impl Iterator<Item = &std::path::Path> + Clone {
        self.noise_cov.as_deref().into_iter()
    }

    pub fn model(&self) -> Result<Option<NoiseModel>> {
        if let Some(sigmas) = self.sigma_xyz {
            return Ok(Some(NoiseModel::diagonal(sigmas)));
        }
        if let Some(path) = &self.noise_cov {
            return Ok(Some(read_noise_covariance(path)?));
        }
        Ok(self
            .camera_at
            .zip(self.sigma_lateral.zip(self.sigma_depth))
            .map(
                |(position, (sigma_lateral_mm, sigma_depth_mm))| NoiseModel::Camera {
                    position_mm: position.into(),
                    sigma_lateral_mm,
                    sigma_depth_mm,
                },
            ))
    }
}
