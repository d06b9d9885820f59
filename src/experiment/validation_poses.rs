//! Simulated validation data: the markers at random general configurations of the simulated
//! robot, for the same truth, base pose, bracket and camera as its calibration file, written
//! as the validation CSV that `validate` reads.

use nalgebra::{Isometry3, Matrix3, Point3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use super::simulate::{MountedRobot, Noise};
use crate::io::measurements::CsvWriter;
use crate::solver::NoiseModel;

/// Which configurations to measure: `count` of them, each measured `repeats` times (ISO 9283
/// repeats a pose to give its repeatability).
#[derive(Debug, Clone, PartialEq)]
pub struct ValidationPlan {
    /// The joints that move, uniformly within their limits; the others stay at home.
    pub joints: Vec<u32>,
    pub home_deg: Vec<f64>,
    /// Each chain joint's (lower, upper) limit, degrees.
    pub limits_deg: Vec<(f64, f64)>,
    pub count: usize,
    pub repeats: usize,
    /// Every moving joint turns this fraction more than commanded, as in the calibration.
    pub gain_error: f64,
}

/// One row of a validation file; `q_deg` are the commanded angles.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidationRow {
    pub pose: u32,
    pub marker: usize,
    pub sample: u32,
    pub q_deg: Vec<f64>,
    pub position: Vector3<f64>,
}

/// The plan's random configurations, commanded angles, in pose order (repeats adjacent).
pub fn configurations(plan: &ValidationPlan, joints: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(plan.count * plan.repeats);
    for _ in 0..plan.count {
        let mut q: Vec<f64> = (0..joints)
            .map(|i| plan.home_deg.get(i).copied().unwrap_or(0.0))
            .collect();
        for &joint in &plan.joints {
            let i = joint as usize - 1;
            let (lower, upper) = plan.limits_deg.get(i).copied().unwrap_or((-180.0, 180.0));
            // Rounded to 0.01 deg, as a controller is commanded.
            q[i] = ((lower + rng.random::<f64>() * (upper - lower)) * 100.0).round() / 100.0;
        }
        out.extend(std::iter::repeat_n(q, plan.repeats));
    }
    out
}

/// Measures the markers at every configuration of `plan`, with the camera's noise (`camera`'s
/// covariance at each marker where given, as [`super::simulate::Scenario::simulate`] draws it,
/// else `noise.sigma_mm`); its own random stream, so that the same seed as the calibration
/// gives independent noise.
pub fn simulate_validation(
    robot: &MountedRobot,
    base_to_measurement: &Isometry3<f64>,
    markers: &[(String, Vector3<f64>)],
    plan: &ValidationPlan,
    noise: &Noise,
    camera: Option<&NoiseModel>,
    seed: u64,
) -> Vec<ValidationRow> {
    let n = robot.chain.len();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(1);
    let gaussian = Normal::new(0.0, noise.sigma_mm.max(0.0)).expect("a non-negative sigma");
    let unit = Normal::new(0.0, 1.0).expect("unit normal");
    let mut rows = Vec::new();
    for (pose, commanded) in configurations(plan, n, seed).into_iter().enumerate() {
        let q: Vec<f64> = commanded
            .iter()
            .enumerate()
            .map(|(i, &c)| {
                let home = plan.home_deg.get(i).copied().unwrap_or(0.0);
                home + (c - home) * (1.0 + plan.gain_error)
            })
            .collect();
        let mount = base_to_measurement * robot.mount_pose(&q);
        for (marker, (_, local)) in markers.iter().enumerate() {
            let truth = mount * Point3::from(*local);
            let root = camera.map(|c| {
                c.covariance_at(&truth.coords)
                    .cholesky()
                    .map_or_else(Matrix3::zeros, |l| l.l())
            });
            for sample in 0..noise.samples {
                let error = match &root {
                    Some(root) => root * Vector3::from_fn(|_, _| unit.sample(&mut rng)),
                    None => Vector3::from_fn(|_, _| gaussian.sample(&mut rng)),
                };
                rows.push(ValidationRow {
                    pose: pose as u32,
                    marker,
                    sample: sample as u32,
                    q_deg: commanded.clone(),
                    position: truth.coords + error,
                });
            }
        }
    }
    rows
}

/// The rows as a validation CSV; coordinates rounded to `decimals`.
pub fn validation_csv(
    rows: &[ValidationRow],
    marker_names: &[String],
    header_comment: &str,
    decimals: usize,
) -> String {
    let joints = rows.first().map_or(0, |r| r.q_deg.len());
    let angles: Vec<String> = (1..=joints).map(|j| format!("q{j}_deg")).collect();
    let header: Vec<&str> = ["pose", "marker", "sample"]
        .into_iter()
        .chain(angles.iter().map(String::as_str))
        .chain(["x", "y", "z"])
        .collect();
    let mut out = CsvWriter::new(header_comment, &header);
    for row in rows {
        out.field(row.pose)
            .field(&marker_names[row.marker])
            .field(row.sample);
        for q in &row.q_deg {
            out.field(q);
        }
        let p = row.position;
        for c in [p.x, p.y, p.z] {
            out.field(format_args!("{c:.decimals$}"));
        }
        out.end_row();
    }
    out.finish()
}
