//! Seeded Monte Carlo of an estimator on simulated data with a known truth, in parallel.

use nalgebra::{Isometry3, Vector3};
use rayon::prelude::*;

use crate::dh::{Line, angle_between};
use crate::kinematics::DhChain;
use crate::measurements::{JointMeasurements, MarkerObservation, Measurements, Pose};
use crate::simulate::{
    Camera, Disturbances, Protocol, SimulatedRow, aid810_table2, paper_base_pose, simulate,
    t_bracket,
};
use crate::solver::ml::{AxisCovariance, cramer_rao_bound};
use crate::solver::{AxisEstimate, Estimator, JointError, SolveOptions, solve};

/// A simulated experiment: robot, where it stands, the bracket, the protocol and the camera.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    pub robot: DhChain,
    pub base_pose: Isometry3<f64>,
    pub markers: Vec<(String, Vector3<f64>)>,
    pub protocol: Protocol,
    pub camera: Camera,
    pub disturbances: Disturbances,
}

impl Scenario {
    /// The paper's experiment as METHOD.md simulates it: the Table 2 wrist, the T-bracket,
    /// 6 x 10 degrees per joint, 0.3 mm noise, one sample per pose.
    pub fn paper() -> Self {
        Scenario {
            robot: aid810_table2(),
            base_pose: paper_base_pose(),
            markers: t_bracket(),
            protocol: Protocol::paper_wrist(),
            camera: Camera {
                sigma_mm: 0.3,
                samples: 1,
            },
            disturbances: Disturbances::default(),
        }
    }

    /// The true axes (measurement frame) of the measured joints, at home.
    pub fn true_axes(&self) -> Vec<(u32, Line)> {
        self.robot
            .axes(&self.base_pose, &self.protocol.home_deg)
            .into_iter()
            .filter(|(j, _)| self.protocol.joints.contains(j))
            .collect()
    }

    /// Measurements for one seed, straight from the simulator (no CSV round trip).
    pub fn measure(&self, seed: u64) -> Measurements {
        let rows = simulate(
            &self.robot,
            &self.base_pose,
            &self.markers,
            &self.protocol,
            &self.camera,
            &self.disturbances,
            seed,
        );
        measurements_from_rows(&rows, &self.markers)
    }

    /// The Cramer-Rao bound of every measured axis, per joint.
    pub fn cramer_rao(&self) -> Vec<(u32, AxisCovariance)> {
        let exact = Scenario {
            camera: Camera {
                sigma_mm: 0.0,
                samples: 1,
            },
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
                    self.camera.samples as f64,
                    self.camera.sigma_mm,
                )
                .map(|bound| (*joint, bound))
            })
            .collect()
    }
}

/// Averages simulated rows into measurements, as the CSV parser would.
pub fn measurements_from_rows(
    rows: &[SimulatedRow],
    markers: &[(String, Vector3<f64>)],
) -> Measurements {
    let mut joints: Vec<JointMeasurements> = Vec::new();
    for row in rows {
        if joints.last().is_none_or(|j| j.joint != row.joint) {
            joints.push(JointMeasurements {
                joint: row.joint,
                poses: Vec::new(),
            });
        }
        let joint = joints.last_mut().expect("pushed above");
        if joint.poses.last().is_none_or(|p| p.pose != row.pose) {
            joint.poses.push(Pose {
                pose: row.pose,
                commanded_deg: Some(row.angle_deg),
                markers: vec![None; markers.len()],
                missing_samples: 0,
                first_line: 0,
            });
        }
        let pose = joint.poses.last_mut().expect("pushed above");
        let Some(position) = row.position else {
            pose.missing_samples += 1;
            continue;
        };
        let slot = &mut pose.markers[row.marker];
        match slot {
            None => {
                *slot = Some(MarkerObservation {
                    position,
                    samples: 1,
                    spread_mm: 0.0,
                })
            }
            Some(obs) => {
                obs.samples += 1;
                obs.position += (position - obs.position) / obs.samples as f64;
            }
        }
    }
    Measurements {
        source: "simulated".into(),
        marker_names: markers.iter().map(|(n, _)| n.clone()).collect(),
        joints,
        rows: rows.len() as u64,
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
) -> Vec<Result<Vec<AxisEstimate>, JointError>> {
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
