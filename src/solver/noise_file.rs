//! A camera's noise covariance from a file (`--noise-cov`), JSON, per sample, in mm^2, in the
//! measurement frame: `{"covariance_mm2": [[xx, xy, xz], [yx, yy, yz], [zx, zy, zz]]}`.

use std::path::Path;

use nalgebra::Matrix3;
use serde::Deserialize;

use super::noise::check_covariance;
use super::{CovarianceOrigin, NoiseModel};
use crate::io::InputError;

const FORMAT_HINT: &str = "a noise covariance is JSON, per sample, in mm^2, in the measurement frame: \
     {\"covariance_mm2\": [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]}, symmetric and positive definite";

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CovarianceFile {
    covariance_mm2: [[f64; 3]; 3],
}

/// Parses a noise covariance file; `path` names it in errors.
pub fn parse_noise_covariance(text: &str, path: &Path) -> Result<NoiseModel, InputError> {
    let file: CovarianceFile = serde_json::from_str(text).map_err(|e| {
        InputError::new(path, format!("not a noise covariance: {e}"), FORMAT_HINT)
            .at_line(e.line() as u64)
    })?;
    let covariance_mm2 = Matrix3::from_fn(|i, j| file.covariance_mm2[i][j]);
    check_covariance(&covariance_mm2)
        .map_err(|problem| InputError::new(path, problem.message(), FORMAT_HINT))?;
    Ok(NoiseModel::Covariance {
        covariance_mm2,
        origin: CovarianceOrigin::Given,
    })
}

/// Reads a noise covariance file.
pub fn read_noise_covariance(path: &Path) -> Result<NoiseModel, InputError> {
    let text = crate::io::lines::read_text(path, "noise covariance")?;
    parse_noise_covariance(&text, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_covariance_file_is_checked_and_its_errors_name_it() {
        let path = Path::new("camera.json");
        let model = parse_noise_covariance(
            r#"{"covariance_mm2": [[0.04, 0, 0], [0, 0.04, 0], [0, 0, 0.64]]}"#,
            path,
        )
        .expect("valid");
        assert!((model.rms_sigma_mm() - (0.72f64 / 3.0).sqrt()).abs() < 1e-12);
        for (text, expected) in [
            (
                r#"{"covariance_mm2": [[0.04, 0.01, 0], [0, 0.04, 0], [0, 0, 0.64]]}"#,
                "not symmetric",
            ),
            (
                r#"{"covariance_mm2": [[1, 2, 0], [2, 1, 0], [0, 0, 1]]}"#,
                "not positive definite",
            ),
            (
                r#"{"covariance_mm2": [[1, 0], [0, 1]]}"#,
                "not a noise covariance",
            ),
            (
                r#"{"covariance": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}"#,
                "not a noise covariance",
            ),
            (
                r#"{"covariance_mm2": [[1e400, 0, 0], [0, 1, 0], [0, 0, 1]]}"#,
                "camera.json",
            ),
        ] {
            let error = parse_noise_covariance(text, path)
                .expect_err(text)
                .to_string();
            assert!(
                error.contains(expected) && error.contains("camera.json"),
                "{error}"
            );
        }
    }
}
