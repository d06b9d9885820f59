//! The files a figure is drawn from (a report, its measurements, the robot model and its
//! meshes), loaded once, and how to tell that any of them changed on disk. `axiscal render`
//! and `axiscal view` load them the same way; the viewer reloads when they change.

use std::path::{Path, PathBuf};
use std::time::SystemTime;

use super::meshes::MeshLibrary;
use super::scene::Scene;
use super::{FigureError, FigureInputs, Warning, bundled_cube};
use crate::calibration::accuracy::{Validation, read_validation_json};
use crate::calibration::report::{Report, read_report};
use crate::io::measurements::{Measurements, read_measurements};
use crate::robot::{RobotModel, XacroInputs, load_model_or_bundled};

/// Where a figure's inputs are, as the user named them.
#[derive(Debug, Clone, Default)]
pub struct SourcePaths {
    /// A report from `solve --model`, or a folder `axiscal demo` wrote (its report.json).
    pub report: Option<PathBuf>,
    /// The robot's URDF; the bundled Motoman AID 810 without one.
    pub model: Option<PathBuf>,
    /// The measurements to draw; by default the file the report names.
    pub measurements: Option<PathBuf>,
    /// A xacro model's args, and where the model's packages are (its meshes, `$(find)`).
    pub xacro: XacroInputs,
    /// A validation from `validate -o` to draw (the errors layer); in a demo folder by default
    /// its validation.json.
    pub validation: Option<PathBuf>,
}

/// Everything loaded.
pub struct Sources {
    pub model: RobotModel,
    pub report: Option<Report>,
    pub measurements: Option<Measurements>,
    pub meshes: MeshLibrary,
    pub cube: Option<urdf_rs::Robot>,
    /// The report file read (inside a demo folder, its report.json).
    pub report_path: Option<PathBuf>,
    pub measurements_path: Option<PathBuf>,
    pub validation: Option<Validation>,
    pub validation_path: Option<PathBuf>,
}

impl Sources {
    pub fn load(paths: &SourcePaths) -> Result<Self, FigureError> {
        let model = load_model_or_bundled(paths.model.as_deref(), &paths.xacro)?;
        let in_folder = paths
            .report
            .as_ref()
            .filter(|p| p.is_dir())
            .map(|p| p.join("validation.json"))
            .filter(|p| p.is_file());
        let validation_path = paths.validation.clone().or(in_folder);
        let validation = validation_path
            .as_deref()
            .map(read_validation_json)
            .transpose()?;
        let report_path = match &paths.report {
            Some(p) if p.is_dir() => {
                let inside = p.join("report.json");
                if !inside.is_file() {
                    return Err(FigureError::FolderWithoutReport { path: p.clone() });
                }
                Some(inside)
            }
            other => other.clone(),
        };
        let report = report_path.as_deref().map(read_report).transpose()?;
        // The report names its measurements as they were given to `solve`: relative to where
        // it ran, or beside the report. Only a regular file: a pipe it was solved from (`-`,
        // `/dev/stdin`, `<(...)`) is gone, or is another's now.
        let measurements_path = paths.measurements.clone().or_else(|| {
            let named = PathBuf::from(&report.as_ref()?.measurements);
            if named.is_file() {
                return Some(named);
            }
            let beside = report_path.as_ref()?.parent()?.join(named.file_name()?);
            beside.is_file().then_some(beside)
        });
        let measurements = measurements_path
            .as_deref()
            .map(read_measurements)
            .transpose()?;
        let meshes = MeshLibrary::new(&model.source, paths.xacro.packages.clone());
        Ok(Sources {
            model,
            report,
            measurements,
            meshes,
            cube: bundled_cube(),
            report_path,
            measurements_path,
            validation,
            validation_path,
        })
    }

    /// The joint angles a user gave (deg, joint 1 first), refused unless there is exactly one
    /// per joint of the model: a wrong count is a slip (another robot's configuration), and
    /// padding or dropping would draw a pose nobody asked for.
    pub fn joint_angles(&self, angles: &[f64]) -> Result<Vec<f64>, FigureError> {
        self.model.chain.check_angles(angles)?;
        Ok(angles.to_vec())
    }

    /// `angles` (deg, joint 1 first) as one angle per joint of the model: missing ones 0,
    /// extra ones dropped.
    pub fn per_joint(&self, angles: &[f64]) -> Vec<f64> {
        (0..self.model.chain.len())
            .map(|i| angles.get(i).copied().unwrap_or(0.0))
            .collect()
    }

    /// The joint angles the report was measured at, one per joint of the model (all 0 without
    /// a report).
    pub fn home_deg(&self) -> Vec<f64> {
        self.per_joint(self.report.as_ref().map_or(&[], |r| r.home_deg()))
    }

    /// The whole figure at joint angles `q_deg` with deviations scaled by `exaggerate`, and
    /// warnings for what could not be drawn.
    pub fn scene(&self, q_deg: &[f64], exaggerate: f64) -> (Scene, Vec<Warning>) {
        let (mut scene, mut warnings) = super::build(&FigureInputs {
            model: &self.model,
            report: self.report.as_ref(),
            measurements: self.measurements.as_ref(),
            cube: self.cube.as_ref(),
            meshes: Some(&self.meshes),
            q_deg: q_deg.to_vec(),
            exaggerate,
        });
        let measurement_to_base = self
            .report
            .as_ref()
            .and_then(|r| r.nominal.as_ref())
            .and_then(|n| n.measurement_from_base_isometry())
            .map(|m| m.inverse());
        if let (Some(validation), Some(measurement_to_base)) =
            (&self.validation, measurement_to_base)
        {
            super::misses::add_misses(&mut scene, validation, &measurement_to_base, exaggerate);
        }
        if let Some(report) = &self.report {
            warnings.extend(super::ghost::add_ghost(
                &mut scene,
                &self.model,
                report,
                Some(&self.meshes),
                q_deg,
                exaggerate,
            ));
        }
        (scene, warnings)
    }

    /// The files to watch for changes: the report, the measurements and the model (the
    /// bundled model is not a file).
    pub fn watched(&self) -> Vec<PathBuf> {
        let mut files: Vec<PathBuf> = self
            .report_path
            .iter()
            .chain(&self.measurements_path)
            .chain(&self.validation_path)
            .cloned()
            .collect();
        if self.model.source.is_file() {
            files.push(self.model.source.clone());
        }
        files
    }
}

/// What a file looks like on disk now (None where it cannot be read), to tell it changed.
pub type Stamp = Option<(SystemTime, u64)>;

pub fn stamp(path: &Path) -> Stamp {
    let meta = std::fs::metadata(path).ok()?;
    Some((meta.modified().ok()?, meta.len()))
}
