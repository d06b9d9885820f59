//! Seeded Monte Carlo of an estimator on simulated data with a known truth, in parallel.

use nalgebra::Vector3;
use rayon::prelude::*;

use super::paper;
pub use super::simulate::Scenario;
use super::simulate::{Disturbances, MountedRobot, Noise, measurements_from_rows};
use crate::geometry::{Line, angle_between};
use crate::io::measurements::Measurements;
use crate::robot::{Chain, aid810};
use crate::solver::{
    AxisCovariance, AxisEstimate, Estimator, NoiseModel, SolveError, SolveOptions,
    cramer_rao_bound, solve,
};

impl Scenario {
    /// The paper's experiment as docs/method.md simulates it: the Table 2 wrist, the T-bracket,
    /// 6 x 10 degrees per joint, 0.3 mm noise, one sample per pose.
    pub fn paper() -> Self {
        Scenario {
            robot: MountedRobot::new(
                Chain::from_dh(&aid810::table2()),
                "flange",
                "the Motoman AID 810 of the paper's Table 2".to_string(),
            )
            .expect("a DH robot has a flange"),
            base_to_measurement: paper::base_to_measurement(),
            markers: paper::bracket(),
            protocol: paper::protocol(),
            noise: paper::noise(paper::MONTE_CARLO_SAMPLES),
            camera: None,
            disturbances: Disturbances::default(),
        }
    }

    /// The per-sample noise the data are made with.
    pub fn noise_model(&self) -> NoiseModel {
        self.camera.unwrap_or(NoiseModel::Isotropic {
            sigma_mm: self.noise.sigma_mm,
        })
    }

    /// The true axes (measurement frame) of the measured joints, at home.
    pub fn true_axes(&self) -> Vec<(u32, Line)> {
        self.robot
            .chain
            .axes(&self.protocol.home_deg)
            .into_iter()
            .filter(|(j, _)| self.protocol.joints.contains(j))
            .map(|(j, line)| (j, line.transformed(&self.base_to_measurement)))
            .collect()
    }

    /// Measurements for one seed, straight from the simulator (no CSV round trip).
    pub fn measure(&self, seed: u64) -> Measurements {
        measurements_from_rows(&self.simulate(seed), &self.markers)
    }

    /// The Cramer-Rao bound of every measured axis, per joint.
    pub fn cramer_rao(&self) -> Vec<(u32, AxisCovariance)> {
        let exact = Scenario {
            noise: Noise {
                sigma_mm: 0.0,
                samples: 1,
            },
            camera: None,
            disturbances: Disturbances::default(),
            ..self.clone()
        }
        .measure(0);
        let angles: Vec<f64> = (0..=self.protocol.steps)
            .map(|k| (k as f64 * self.protocol.step_deg).to_radians())
            .collect();
        self.true_axes()
            .iter()
            .filter_map(|(joint, line)| {
                let data = exact.joints.iter().find(|j| j.joint == *joint)?;
                let reference: Vec<Vector3<f64>> = data.poses[0]
                    .markers
                    .iter()
                    .flatten()
                    .map(|o| o.position)
                    .collect();
                let point = line.nearest_point(&Vector3::zeros());
                cramer_rao_bound(
                    &line.direction,
                    &point,
                    &angles,
                    &reference,
                    self.noise.samples as f64,
                    &self.noise_model(),
                )
                .map(|bound| (*joint, bound))
            })
            .collect()
    }
}

/// How one estimate missed its true axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisError {
    pub joint: u32,
    /// Angle between estimated and true direction, degrees.
    pub direction_deg: f64,
    /// Distance of the estimated point from the true axis, mm.
    pub point_mm: f64,
    /// What the estimator said it expected (where it gives uncertainties).
    pub direction_std_deg: Option<f64>,
    pub point_std_mm: Option<f64>,
}

/// The errors of one estimate against the truth.
pub fn axis_errors(estimates: &[AxisEstimate], truth: &[(u32, Line)]) -> Vec<AxisError> {
    estimates
        .iter()
        .filter_map(|axis| {
            let (_, line) = truth.iter().find(|(j, _)| *j == axis.joint)?;
            Some(AxisError {
                joint: axis.joint,
                direction_deg: angle_between(&axis.direction, &line.direction).to_degrees(),
                point_mm: (axis.point - line.nearest_point(&axis.point)).norm(),
                direction_std_deg: axis.uncertainty.map(|u| u.covariance.direction_std_deg()),
                point_std_mm: axis.uncertainty.map(|u| u.covariance.point_std_mm()),
            })
        })
        .collect()
}

/// Runs `trials` seeded trials (seeds `first_seed..`) in parallel; each trial's estimates in
/// seed order. A trial whose solve fails gives its error.
pub fn run_trials(
    scenario: &Scenario,
    estimator: Estimator,
    options: &SolveOptions,
    trials: u64,
    first_seed: u64,
) -> Vec<Result<Vec<AxisEstimate>, SolveError>> {
    (first_seed..first_seed + trials)
        .into_par_iter()
        .map(|seed| solve(&scenario.measure(seed), estimator, options))
        .collect()
}

/// Root mean square of some values.
pub fn rms(values: impl IntoIterator<Item = f64>) -> f64 {
    let (sum, count) = values
        .into_iter()
        .fold((0.0, 0usize), |(s, n), v| (s + v * v, n + 1));
    if count == 0 {
        0.0
    } else {
        (sum / count as f64).sqrt()
    }
}
