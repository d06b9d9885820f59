//! Simulated measurements with a known truth: the paper's joint-by-joint protocol on a DH robot.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::kinematics::{DhChain, DhLink};

/// The Motoman AID 810 whose wrist is the paper's Table 2 robot; the rest is Table 1 (nominal).
/// theta offsets: +90 deg at joint 2 (upper arm up at zero), 180 deg at joint 5 (flange forward),
/// as in `models/motoman_aid810.urdf`.
pub fn aid810_table2() -> DhChain {
    let link = |a_mm, b_mm, alpha_deg, theta_offset_deg| DhLink {
        a_mm,
        b_mm,
        alpha_deg,
        theta_offset_deg,
    };
    DhChain {
        links: vec![
            link(0.0, 785.0, 90.0, 0.0),
            link(670.0, 0.0, 0.0, 90.0),
            link(0.0, 0.0, 89.6, 0.0),
            link(5.9, 962.1, 93.7, 0.0),
            link(9.3, 97.3, 93.2, 180.0),
            link(0.0, 0.0, 0.0, 0.0),
        ],
    }
}

/// The paper's T-bracket (`models/markers/t_bracket.json`), in the flange frame, mm.
pub fn t_bracket() -> Vec<(String, Vector3<f64>)> {
    crate::markers::load_marker_set("t-bracket")
        .expect("the bundled T-bracket is valid (a test parses every bundled set)")
        .markers
}

/// Where the robot base sits in the measurement frame (the calibration cube's edges): the cube
/// corner 700 mm ahead of the base, 267 mm to its right and 1200 mm up, turned 15 deg about
/// the vertical.
pub fn paper_base_pose() -> Isometry3<f64> {
    let cube_in_base = Isometry3::from_parts(
        Translation3::new(700.0, -267.0, 1200.0),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 15f64.to_radians()),
    );
    cube_in_base.inverse()
}

/// The joint-by-joint protocol: each listed joint turns from `home_deg` in `steps` steps of
/// `step_deg` while the others stay locked at home.
#[derive(Debug, Clone, PartialEq)]
pub struct Protocol {
    pub joints: Vec<u32>,
    pub home_deg: Vec<f64>,
    pub steps: usize,
    pub step_deg: f64,
}

impl Protocol {
    /// The paper's: wrist joints 3-6, six steps of 10 degrees.
    pub fn paper_wrist() -> Self {
        Protocol {
            joints: vec![3, 4, 5, 6],
            home_deg: vec![0.0, 0.0, 0.0, 0.0, 30.0, 0.0],
            steps: 6,
            step_deg: 10.0,
        }
    }
}

/// The camera: independent Gaussian noise per coordinate and sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    pub sigma_mm: f64,
    pub samples: usize,
}

/// One row of a measurement file.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulatedRow {
    pub joint: u32,
    pub pose: u32,
    pub marker: usize,
    pub sample: u32,
    pub angle_deg: f64,
    pub position: Vector3<f64>,
}

/// Simulates the protocol: marker positions in the measurement frame, with noise, for a seed.
pub fn simulate(
    robot: &DhChain,
    base_pose: &Isometry3<f64>,
    markers: &[(String, Vector3<f64>)],
    protocol: &Protocol,
    camera: &Camera,
    seed: u64,
) -> Vec<SimulatedRow> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let noise = Normal::new(0.0, camera.sigma_mm.max(0.0)).expect("a non-negative sigma");
    let mut rows = Vec::new();
    let n = robot.links.len();
    for &joint in &protocol.joints {
        let index = joint as usize - 1;
        for pose in 0..=protocol.steps {
            let mut q: Vec<f64> = (0..n)
                .map(|i| protocol.home_deg.get(i).copied().unwrap_or(0.0))
                .collect();
            q[index] += pose as f64 * protocol.step_deg;
            let flange = base_pose * robot.frames(&q)[n];
            for (marker, (_, local)) in markers.iter().enumerate() {
                let truth = flange * nalgebra::Point3::from(*local);
                for sample in 0..camera.samples {
                    let jitter = Vector3::from_fn(|_, _| noise.sample(&mut rng));
                    rows.push(SimulatedRow {
                        joint,
                        pose: pose as u32,
                        marker,
                        sample: sample as u32,
                        angle_deg: q[index],
                        position: truth.coords + jitter,
                    });
                }
            }
        }
    }
    rows
}

/// The rows as a measurement CSV that `solve` reads; coordinates rounded to `decimals`, or
/// written exactly (shortest round-trip form) with `None`.
pub fn to_csv(
    rows: &[SimulatedRow],
    marker_names: &[String],
    header_comment: &str,
    decimals: Option<usize>,
) -> String {
    let mut out = String::with_capacity(rows.len() * 64);
    for line in header_comment.lines() {
        out.push_str("# ");
        out.push_str(line);
        out.push('\n');
    }
    out.push_str("joint,pose,marker,sample,angle_deg,x,y,z\n");
    let coordinate = |v: f64| match decimals {
        Some(d) => format!("{v:.d$}"),
        None => format!("{v}"),
    };
    for row in rows {
        out.push_str(&format!(
            "{},{},{},{},{},{},{},{}\n",
            row.joint,
            row.pose,
            marker_names[row.marker],
            row.sample,
            row.angle_deg,
            coordinate(row.position.x),
            coordinate(row.position.y),
            coordinate(row.position.z)
        ));
    }
    out
}
