//! Simulated measurements with a known truth: the joint-by-joint protocol on a robot given as
//! a DH table or a URDF model, measured by a noisy camera.

use nalgebra::{Isometry3, Point3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::Serialize;

use super::ExperimentError;
use crate::calibration::report::rows_of;
use crate::io::measurements::{CsvWriter, JointMeasurements, Measurements, Pose, SampleMean};
use crate::robot::dh::{DhLink, DhOptions, DhTable, dh_from_axes};
use crate::robot::{Chain, RobotModel};
use crate::solver::NoiseModel;

/// The joint-by-joint protocol: each listed joint turns from `home_deg` in `steps` steps of
/// `step_deg` while the others stay locked at home.
#[derive(Debug, Clone, PartialEq)]
pub struct Protocol {
    pub joints: Vec<u32>,
    pub home_deg: Vec<f64>,
    pub steps: usize,
    pub step_deg: f64,
}

/// The camera: independent Gaussian noise per coordinate and sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Noise {
    pub sigma_mm: f64,
    pub samples: usize,
}

/// What goes wrong besides Gaussian noise.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Disturbances {
    /// Probability that a sample of a marker is not seen (written with empty coordinates).
    pub occlusion: f64,
    /// Probability that a sample is an outlier (a reflection taken for the LED) ...
    pub outlier_rate: f64,
    /// ... displaced this far in a random direction, mm.
    pub outlier_mm: f64,
    /// Every measured joint turns this fraction more than commanded (an encoder's scale
    /// error); the files keep the commanded angles.
    pub gain_error: f64,
}

/// A robot as the simulator sees it: its kinematics and the link the markers are mounted on.
#[derive(Debug, Clone, PartialEq)]
pub struct MountedRobot {
    pub chain: Chain,
    pub mount: String,
    /// The robot in words, for the data file's header and the truth.
    pub described: String,
}

impl MountedRobot {
    /// Checks that the robot has the link `mount`.
    pub fn new(chain: Chain, mount: &str, described: String) -> Result<Self, ExperimentError> {
        if !chain.has_link(mount) {
            return Err(ExperimentError::NoMount {
                link: mount.to_string(),
                robot: described,
            });
        }
        Ok(MountedRobot {
            chain,
            mount: mount.to_string(),
            described,
        })
    }

    /// Where the markers' mount is in the robot base frame (mm) at `q_deg`.
    pub(crate) fn mount_pose(&self, q_deg: &[f64]) -> Isometry3<f64> {
        self.chain
            .link_pose(&self.mount, q_deg)
            .expect("the mount was checked when the robot was made")
    }
}

/// One row of a measurement file; `position` is `None` for an occluded sample.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulatedRow {
    pub joint: u32,
    pub pose: u32,
    pub marker: usize,
    pub sample: u32,
    pub angle_deg: f64,
    pub position: Option<Vector3<f64>>,
}

/// Random manufacturing errors on a DH table: a and b get Gaussian errors of `sigma_mm`,
/// alpha of `sigma_deg` (a stays a length: |a + error|). Deterministic for a seed.
pub fn perturb(table: &DhTable, sigma_mm: f64, sigma_deg: f64, seed: u64) -> DhTable {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let unit = Normal::new(0.0, 1.0).expect("unit normal");
    DhTable {
        links: table
            .links
            .iter()
            .map(|l| DhLink {
                a_mm: (l.a_mm + sigma_mm * unit.sample(&mut rng)).abs(),
                b_mm: l.b_mm + sigma_mm * unit.sample(&mut rng),
                alpha_deg: l.alpha_deg + sigma_deg * unit.sample(&mut rng),
                theta_offset_deg: l.theta_offset_deg,
            })
            .collect(),
    }
}

/// A simulated experiment: robot, where it stands, the bracket, the protocol and the camera.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    pub robot: MountedRobot,
    pub base_to_measurement: Isometry3<f64>,
    pub markers: Vec<(String, Vector3<f64>)>,
    pub protocol: Protocol,
    pub noise: Noise,
    /// A camera whose noise is not isotropic, in place of `noise.sigma_mm`.
    pub camera: Option<NoiseModel>,
    pub disturbances: Disturbances,
}

/// [`Scenario::simulate`] of an isotropic camera, the scenario given part by part.
pub fn simulate(
    robot: &MountedRobot,
    base_to_measurement: &Isometry3<f64>,
    markers: &[(String, Vector3<f64>)],
    protocol: &Protocol,
    noise: &Noise,
    disturbances: &Disturbances,
    seed: u64,
) -> Vec<SimulatedRow> {
    Scenario {
        robot: robot.clone(),
        base_to_measurement: *base_to_measurement,
        markers: markers.to_vec(),
        protocol: protocol.clone(),
        noise: *noise,
        camera: None,
        disturbances: *disturbances,
    }
    .simulate(seed)
}

impl Scenario {
    /// Simulates the protocol: marker positions in the measurement frame, with noise and the
    /// disturbances, for a seed. A camera whose noise is not isotropic draws each sample's
    /// noise from its covariance at the marker's true position instead of `noise.sigma_mm`
    /// (its `samples` still apply); without one, the draws are those of an isotropic camera.
    pub fn simulate(&self, seed: u64) -> Vec<SimulatedRow> {
        let Scenario {
            robot,
            base_to_measurement,
            markers,
            protocol,
            noise,
            camera,
            disturbances,
        } = self;
        let camera = camera.as_ref();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let gaussian = Normal::new(0.0, noise.sigma_mm.max(0.0)).expect("a non-negative sigma");
        let unit = Normal::new(0.0, 1.0).expect("unit normal");
        let mut rows = Vec::new();
        let n = robot.chain.len();
        for &joint in &protocol.joints {
            let index = joint as usize - 1;
            for pose in 0..=protocol.steps {
                let mut q: Vec<f64> = (0..n)
                    .map(|i| protocol.home_deg.get(i).copied().unwrap_or(0.0))
                    .collect();
                let commanded = q[index] + pose as f64 * protocol.step_deg;
                q[index] += pose as f64 * protocol.step_deg * (1.0 + disturbances.gain_error);
                let mount = base_to_measurement * robot.mount_pose(&q);
                for (marker, (_, local)) in markers.iter().enumerate() {
                    let truth = mount * Point3::from(*local);
                    // The square root of the camera's covariance there (a zero one has none).
                    let root = camera.map(|c| {
                        c.covariance_at(&truth.coords)
                            .cholesky()
                            .map_or_else(nalgebra::Matrix3::zeros, |l| l.l())
                    });
                    for sample in 0..noise.samples {
                        let mut position = truth.coords
                            + match &root {
                                Some(root) => root * Vector3::from_fn(|_, _| unit.sample(&mut rng)),
                                None => Vector3::from_fn(|_, _| gaussian.sample(&mut rng)),
                            };
                        // Drawn only when asked for, so that undisturbed files stay the same.
                        if disturbances.outlier_rate > 0.0
                            && rng.random::<f64>() < disturbances.outlier_rate
                        {
                            let direction =
                                Vector3::from_fn(|_, _| unit.sample(&mut rng)).normalize();
                            position += direction * disturbances.outlier_mm;
                        }
                        let occluded = disturbances.occlusion > 0.0
                            && rng.random::<f64>() < disturbances.occlusion;
                        rows.push(SimulatedRow {
                            joint,
                            pose: pose as u32,
                            marker,
                            sample: sample as u32,
                            angle_deg: commanded,
                            position: (!occluded).then_some(position),
                        });
                    }
                }
            }
        }
        rows
    }
}

/// Averages simulated rows into measurements, as the CSV parser would (rows come grouped by
/// joint and pose, as [`simulate`] writes them).
pub fn measurements_from_rows(
    rows: &[SimulatedRow],
    markers: &[(String, Vector3<f64>)],
) -> Measurements {
    let mut joints: Vec<JointMeasurements> = Vec::new();
    let mut means: Vec<SampleMean> = Vec::new();
    let finish = |joints: &mut Vec<JointMeasurements>, means: &[SampleMean]| {
        if let Some(pose) = joints.last_mut().and_then(|j| j.poses.last_mut()) {
            pose.markers = means.iter().map(SampleMean::observation).collect();
        }
    };
    for row in rows {
        let new_joint = joints.last().is_none_or(|j| j.joint != row.joint);
        let new_pose = new_joint
            || joints
                .last()
                .and_then(|j| j.poses.last())
                .is_none_or(|p| p.pose != row.pose);
        if new_pose {
            finish(&mut joints, &means);
            means = vec![SampleMean::default(); markers.len()];
        }
        if new_joint {
            joints.push(JointMeasurements {
                joint: row.joint,
                poses: Vec::new(),
            });
        }
        let joint = joints.last_mut().expect("pushed above");
        if new_pose {
            joint.poses.push(Pose {
                pose: row.pose,
                commanded_deg: Some(row.angle_deg),
                markers: Vec::new(),
                missing_samples: 0,
                first_line: 0,
            });
        }
        match row.position {
            Some(position) => means[row.marker].add(&position),
            None => {
                joint
                    .poses
                    .last_mut()
                    .expect("pushed above")
                    .missing_samples += 1
            }
        }
    }
    finish(&mut joints, &means);
    Measurements {
        source: "simulated".into(),
        marker_names: markers.iter().map(|(n, _)| n.clone()).collect(),
        joints,
        rows: rows.len() as u64,
    }
}

/// The rows as a measurement CSV that `solve` reads; coordinates rounded to `decimals`, or
/// written exactly (shortest round-trip form) with `None`.
pub fn to_csv(
    rows: &[SimulatedRow],
    marker_names: &[String],
    header_comment: &str,
    decimals: Option<usize>,
) -> String {
    let mut out = CsvWriter::new(
        header_comment,
        &[
            "joint",
            "pose",
            "marker",
            "sample",
            "angle_deg",
            "x",
            "y",
            "z",
        ],
    );
    let coordinate = |v: f64| match decimals {
        Some(d) => format!("{v:.d$}"),
        None => format!("{v}"),
    };
    for row in rows {
        let [x, y, z] = match row.position {
            Some(p) => [coordinate(p.x), coordinate(p.y), coordinate(p.z)],
            None => Default::default(),
        };
        out.field(row.joint)
            .field(row.pose)
            .field(&marker_names[row.marker])
            .field(row.sample)
            .field(row.angle_deg)
            .field(x)
            .field(y)
            .field(z)
            .end_row();
    }
    out.finish()
}

/// What a simulation was made from: the file `simulate --truth` writes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Truth {
    /// Always "measurement": the frame the axes are given in.
    pub frame: &'static str,
    pub robot: String,
    /// The robot base in the measurement frame (4 x 4, row-major, mm), named as in reports.
    pub base_to_measurement: [[f64; 4]; 4],
    pub home_deg: Vec<f64>,
    pub axes: Vec<TruthAxis>,
    pub dh: Vec<TruthDh>,
}

/// A true joint axis in the measurement frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TruthAxis {
    pub joint: u32,
    pub direction: [f64; 3],
    /// The axis point nearest the measurement frame's origin, mm.
    pub point: [f64; 3],
}

/// A true DH row: a DH robot's table (with its theta offset), or a URDF robot's axes as DH
/// parameters (with Hayati's beta where neighbours are parallel); null where undetermined.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TruthDh {
    pub joint: u32,
    pub a_mm: Option<f64>,
    pub b_mm: Option<f64>,
    pub alpha_deg: Option<f64>,
    pub beta_deg: Option<f64>,
    pub theta_offset_deg: Option<f64>,
}

/// The true DH rows of a DH table.
pub fn table_truth(table: &DhTable) -> Vec<TruthDh> {
    table
        .links
        .iter()
        .enumerate()
        .map(|(i, l)| TruthDh {
            joint: i as u32 + 1,
            a_mm: Some(l.a_mm),
            b_mm: Some(l.b_mm),
            alpha_deg: Some(l.alpha_deg),
            beta_deg: None,
            theta_offset_deg: Some(l.theta_offset_deg),
        })
        .collect()
}

/// The true DH rows of a URDF robot's axes at `home_deg`.
pub fn model_truth(model: &RobotModel, home_deg: &[f64]) -> Vec<TruthDh> {
    dh_from_axes(
        &model.chain.axes(home_deg),
        None,
        Some(Vector3::zeros()),
        &[],
        &DhOptions::default(),
    )
    .iter()
    .map(|r| TruthDh {
        joint: r.joint,
        a_mm: r.a_mm,
        b_mm: r.b_mm,
        alpha_deg: r.alpha_deg,
        beta_deg: r.beta_deg,
        theta_offset_deg: None,
    })
    .collect()
}

/// The truth of a simulation of `robot` placed by `base_to_measurement`.
pub fn truth(
    robot: &MountedRobot,
    base_to_measurement: &Isometry3<f64>,
    home_deg: &[f64],
    dh: Vec<TruthDh>,
) -> Truth {
    let axes = robot
        .chain
        .axes(home_deg)
        .iter()
        .map(|(joint, line)| {
            let measured = line.transformed(base_to_measurement);
            TruthAxis {
                joint: *joint,
                direction: measured.direction.into(),
                point: measured.nearest_point(&Vector3::zeros()).into(),
            }
        })
        .collect();
    Truth {
        frame: "measurement",
        robot: robot.described.clone(),
        base_to_measurement: rows_of(&base_to_measurement.to_homogeneous()),
        home_deg: home_deg.to_vec(),
        axes,
        dh,
    }
}
