//! Simulated measurements with a known truth: the paper's joint-by-joint protocol on a robot
//! given as a DH chain or a URDF model.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::dh::Line;
use crate::kinematics::{DhChain, DhLink};
use crate::model::RobotModel;

/// What the simulator needs of a robot: where the markers' mount is and where the axes are.
pub trait Robot: Sync {
    /// Movable joints, numbered 1..=joints.
    fn joints(&self) -> usize;
    /// Pose of the marker mount in the robot base frame (mm) at joint angles `q_deg`.
    fn mount(&self, q_deg: &[f64]) -> Isometry3<f64>;
    /// Every joint axis in the robot base frame at `q_deg`.
    fn axes(&self, q_deg: &[f64]) -> Vec<(u32, Line)>;
}

impl Robot for DhChain {
    fn joints(&self) -> usize {
        self.links.len()
    }

    /// The flange: the frame after the last link.
    fn mount(&self, q_deg: &[f64]) -> Isometry3<f64> {
        self.frames(q_deg)[self.links.len()]
    }

    fn axes(&self, q_deg: &[f64]) -> Vec<(u32, Line)> {
        DhChain::axes(self, &Isometry3::identity(), q_deg)
    }
}

/// A URDF robot with its markers mounted on one of its links.
pub struct MountedUrdf<'a> {
    pub model: &'a RobotModel,
    pub link: String,
}

impl MountedUrdf<'_> {
    /// Checks that the link exists.
    pub fn new<'a>(model: &'a RobotModel, link: &str) -> anyhow::Result<MountedUrdf<'a>> {
        if model.link_pose(link, &[]).is_none() {
            anyhow::bail!(
                "{} has no link '{link}' to mount the markers on",
                model.source.display()
            );
        }
        Ok(MountedUrdf {
            model,
            link: link.to_string(),
        })
    }
}

impl Robot for MountedUrdf<'_> {
    fn joints(&self) -> usize {
        self.model.chain.len()
    }

    fn mount(&self, q_deg: &[f64]) -> Isometry3<f64> {
        self.model
            .link_pose(&self.link, q_deg)
            .expect("the link was checked when mounting")
    }

    fn axes(&self, q_deg: &[f64]) -> Vec<(u32, Line)> {
        self.model.axes(q_deg)
    }
}

/// Random manufacturing errors on a DH chain: a and b get Gaussian errors of `sigma_mm`,
/// alpha of `sigma_deg` (a stays a length: |a + error|). Deterministic for a seed.
pub fn perturb(chain: &DhChain, sigma_mm: f64, sigma_deg: f64, seed: u64) -> DhChain {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let unit = Normal::new(0.0, 1.0).expect("unit normal");
    DhChain {
        links: chain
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

/// The nominal AID 810 of the paper's Table 1, with the theta offsets of the bundled URDF.
pub fn aid810_nominal() -> DhChain {
    let mut chain = aid810_table2();
    for (link, (a_mm, b_mm, alpha_deg)) in chain.links.iter_mut().zip([
        (0.0, 785.0, 90.0),
        (670.0, 0.0, 0.0),
        (0.0, 0.0, 90.0),
        (0.0, 950.0, 90.0),
        (0.0, 90.0, 90.0),
        (0.0, 0.0, 0.0),
    ]) {
        (link.a_mm, link.b_mm, link.alpha_deg) = (a_mm, b_mm, alpha_deg);
    }
    chain
}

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

/// What goes wrong besides Gaussian noise.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Disturbances {
    /// Probability that a sample of a marker is not seen (written with empty coordinates).
    pub occlusion: f64,
    /// Probability that a sample is an outlier (a reflection taken for the LED) ...
    pub outlier_rate: f64,
    /// ... displaced this far in a random direction, mm.
    pub outlier_mm: f64,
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

/// Simulates the protocol: marker positions in the measurement frame, with noise and the
/// disturbances, for a seed. `base_pose` maps the robot base into the measurement frame.
pub fn simulate(
    robot: &impl Robot,
    base_pose: &Isometry3<f64>,
    markers: &[(String, Vector3<f64>)],
    protocol: &Protocol,
    camera: &Camera,
    disturbances: &Disturbances,
    seed: u64,
) -> Vec<SimulatedRow> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let noise = Normal::new(0.0, camera.sigma_mm.max(0.0)).expect("a non-negative sigma");
    let unit = Normal::new(0.0, 1.0).expect("unit normal");
    let mut rows = Vec::new();
    let n = robot.joints();
    for &joint in &protocol.joints {
        let index = joint as usize - 1;
        for pose in 0..=protocol.steps {
            let mut q: Vec<f64> = (0..n)
                .map(|i| protocol.home_deg.get(i).copied().unwrap_or(0.0))
                .collect();
            q[index] += pose as f64 * protocol.step_deg;
            let mount = base_pose * robot.mount(&q);
            for (marker, (_, local)) in markers.iter().enumerate() {
                let truth = mount * nalgebra::Point3::from(*local);
                for sample in 0..camera.samples {
                    let mut position =
                        truth.coords + Vector3::from_fn(|_, _| noise.sample(&mut rng));
                    // Drawn only when asked for, so that undisturbed files stay the same.
                    if disturbances.outlier_rate > 0.0
                        && rng.random::<f64>() < disturbances.outlier_rate
                    {
                        let direction = Vector3::from_fn(|_, _| unit.sample(&mut rng)).normalize();
                        position += direction * disturbances.outlier_mm;
                    }
                    let occluded = disturbances.occlusion > 0.0
                        && rng.random::<f64>() < disturbances.occlusion;
                    rows.push(SimulatedRow {
                        joint,
                        pose: pose as u32,
                        marker,
                        sample: sample as u32,
                        angle_deg: q[index],
                        position: (!occluded).then_some(position),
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
        let [x, y, z] = match row.position {
            Some(p) => [coordinate(p.x), coordinate(p.y), coordinate(p.z)],
            None => Default::default(),
        };
        out.push_str(&format!(
            "{},{},{},{},{},{x},{y},{z}\n",
            row.joint, row.pose, marker_names[row.marker], row.sample, row.angle_deg,
        ));
    }
    out
}
