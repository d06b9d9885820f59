//! Marker measurements: every marker's averaged position in every pose of every joint, as the
//! solver takes them. They come from the long-format CSV ([`csv`]) or straight from the
//! simulator; both average samples with the one [`SampleMean`]. The validation file
//! ([`validation`]) holds markers at general configurations, read by the same rules.

mod configurations;
mod csv;
mod rows;
mod write;

use std::path::PathBuf;

use nalgebra::{Matrix3, Vector3};

pub use configurations::{ValidationData, ValidationPose, parse_validation, read_validation};
pub use csv::{OPTIONAL_COLUMNS, REQUIRED_COLUMNS, parse_measurements, read_measurements};
// The row rules the pose file shares.
pub(crate) use configurations::{joint_column, parse_joint_value};
pub(crate) use rows::{
    Record, Rows, check_field_count, check_table_size, header_names, parse_coordinate, parse_index,
    parse_joint_number, text_field,
};
pub use write::{CsvWriter, measurements_csv, serialized_csv};

/// How a joint moves, and so what its value in a configuration means.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum JointKind {
    /// Turns about its axis: its value is an angle in degrees (column `qN_deg`).
    Revolute,
    /// Slides along its axis: its value is a travel in millimetres (column `qN_mm`).
    Prismatic,
}

impl JointKind {
    /// The unit of the joint's value: `deg` or `mm`.
    pub fn unit(self) -> &'static str {
        match self {
            JointKind::Revolute => "deg",
            JointKind::Prismatic => "mm",
        }
    }

    /// The configuration column of joint `number` (1 for the joint at the base): `q3_deg`,
    /// `q1_mm`.
    pub fn column(self, number: usize) -> String {
        format!("q{number}_{}", self.unit())
    }
}

/// The averaged position of one marker in one pose.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerObservation {
    /// Mean of the samples, mm.
    pub position: Vector3<f64>,
    /// How many samples (rows) were averaged.
    pub samples: usize,
    /// How many independent samples the mean is worth, which the solver weighs it by: the sum
    /// of the rows' `effective_samples` (1 each where the file has no such column). Frames of a
    /// recording's still period are autocorrelated and are worth fewer than their count.
    pub effective_samples: f64,
    /// RMS distance of the samples from their mean, mm (0 for a single sample).
    pub spread_mm: f64,
    /// The covariance of one sample (of unit weight) estimated, unbiased, from these samples'
    /// spread about their mean, mm^2, with `covariance_dof` degrees of freedom (0, and a zero
    /// matrix, for a single sample): what `--noise from-samples` pools.
    pub sample_covariance_mm2: Matrix3<f64>,
    pub covariance_dof: f64,
}

/// The running mean and spread of one marker's samples in one pose (Welford: one pass, no
/// loss of precision to large coordinates).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleMean {
    count: usize,
    weight: f64,
    mean: Vector3<f64>,
    scatter: Matrix3<f64>,
}

impl Default for SampleMean {
    fn default() -> Self {
        SampleMean {
            count: 0,
            weight: 0.0,
            mean: Vector3::zeros(),
            scatter: Matrix3::zeros(),
        }
    }
}

impl SampleMean {
    pub fn add(&mut self, p: &Vector3<f64>) {
        self.add_weighted(p, 1.0);
    }

    /// Adds a sample that counts as `weight` independent ones (a mean of several, > 0).
    pub fn add_weighted(&mut self, p: &Vector3<f64>, weight: f64) {
        self.count += 1;
        self.weight += weight;
        let delta = p - self.mean;
        self.mean += delta * (weight / self.weight);
        self.scatter += delta * (p - self.mean).transpose() * weight;
    }

    /// The observation, or `None` before any sample.
    pub fn observation(&self) -> Option<MarkerObservation> {
        (self.count > 0).then(|| {
            // Welford's outer products are symmetric only up to rounding.
            let scatter = (self.scatter + self.scatter.transpose()) / 2.0;
            // A row worth w samples has the variance of one sample over w, so the weighted
            // scatter over count - 1 is the per-sample covariance.
            let dof = (self.count - 1) as f64;
            MarkerObservation {
                position: self.mean,
                samples: self.count,
                effective_samples: self.weight,
                spread_mm: (scatter.trace() / self.weight).max(0.0).sqrt(),
                sample_covariance_mm2: if dof > 0.0 {
                    scatter / dof
                } else {
                    Matrix3::zeros()
                },
                covariance_dof: dof,
            }
        })
    }
}

/// One pose of one joint: every marker seen in it.
#[derive(Debug, Clone, PartialEq)]
pub struct Pose {
    pub pose: u32,
    /// Commanded angle of the moving joint in this pose, degrees.
    pub commanded_deg: Option<f64>,
    /// Indexed by marker id (see [`Measurements::marker_names`]); `None` where the marker was not seen.
    pub markers: Vec<Option<MarkerObservation>>,
    /// Rows whose coordinates were empty or NaN: occluded samples, left out.
    pub missing_samples: usize,
    /// The first line of the file that belongs to this pose (0 for data not read from a file).
    pub first_line: u64,
}

impl Pose {
    /// Marker ids seen in this pose.
    pub fn seen(&self) -> impl Iterator<Item = usize> + '_ {
        self.markers
            .iter()
            .enumerate()
            .filter_map(|(id, obs)| obs.as_ref().map(|_| id))
    }
}

/// All poses of one joint, sorted by pose number; `poses[0]` is pose 0, the reference.
#[derive(Debug, Clone, PartialEq)]
pub struct JointMeasurements {
    pub joint: u32,
    pub poses: Vec<Pose>,
}

/// A whole measurement file.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurements {
    pub source: PathBuf,
    /// Marker names in order of first appearance; a marker id indexes this.
    pub marker_names: Vec<String>,
    /// Sorted by joint number.
    pub joints: Vec<JointMeasurements>,
    /// Data rows read (comments and blank lines excluded).
    pub rows: u64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sample_mean_has_the_population_spread() {
        let mut mean = SampleMean::default();
        assert!(mean.observation().is_none());
        for x in [1.0, 2.0, 3.0, 6.0] {
            mean.add(&Vector3::new(x, 0.0, 1e6));
        }
        let o = mean.observation().expect("samples");
        assert_eq!(o.samples, 4);
        assert!((o.position - Vector3::new(3.0, 0.0, 1e6)).norm() < 1e-9);
        // Deviations -2, -1, 0, 3: mean square 14 / 4.
        assert!((o.spread_mm - (14.0f64 / 4.0).sqrt()).abs() < 1e-12);
        // The unbiased per-sample variance: 14 / 3.
        assert!((o.sample_covariance_mm2[(0, 0)] - 14.0 / 3.0).abs() < 1e-12);
        assert_eq!(o.covariance_dof, 3.0);
        assert!(
            o.sample_covariance_mm2
                .iter()
                .enumerate()
                .all(|(i, v)| i == 0 || *v == 0.0)
        );
        assert_eq!(o.effective_samples, 4.0);
    }

    #[test]
    fn a_weighted_sample_counts_as_that_many() {
        let (mut weighted, mut repeated) = (SampleMean::default(), SampleMean::default());
        weighted.add_weighted(&Vector3::new(1.0, 0.0, 0.0), 3.0);
        weighted.add_weighted(&Vector3::new(5.0, 0.0, 0.0), 1.0);
        for x in [1.0, 1.0, 1.0, 5.0] {
            repeated.add(&Vector3::new(x, 0.0, 0.0));
        }
        let (w, r) = (
            weighted.observation().unwrap(),
            repeated.observation().unwrap(),
        );
        assert!((w.position - r.position).norm() < 1e-12);
        assert!((w.spread_mm - r.spread_mm).abs() < 1e-12);
        assert_eq!((w.samples, w.effective_samples), (2, 4.0));
    }
}
