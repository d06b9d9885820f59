//! A continuous take of the joint-by-joint protocol, as a motion-capture system records it:
//! still at home, then each joint stepped through its sweep and back home, the motion between
//! poses smooth, the camera's noise correlated from frame to frame (AR(1)), and a few dropouts.

use nalgebra::{Isometry3, Point3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::experiment::simulate::{MountedRobot, Protocol};
use crate::io::recordings::Recording;

/// How the take is recorded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TakeRecording {
    pub rate_hz: f64,
    /// How long the robot holds each pose, seconds.
    pub still_s: f64,
    /// Joint speed between poses, degrees per second (a smooth start and stop).
    pub speed_deg_s: f64,
    /// The noise's standard deviation per coordinate, mm ...
    pub sigma_mm: f64,
    /// ... and its correlation from one frame to the next (0: independent frames).
    pub correlation: f64,
    /// Probability per marker and frame that a dropout starts ...
    pub dropout_rate: f64,
    /// ... lasting up to this many frames.
    pub dropout_frames: usize,
}

impl Default for TakeRecording {
    fn default() -> Self {
        Self {
            rate_hz: 240.0,
            still_s: 2.0,
            speed_deg_s: 10.0,
            sigma_mm: 0.3,
            correlation: 0.8,
            dropout_rate: 1e-4,
            dropout_frames: 24,
        }
    }
}

/// The joint angles of every frame: still at home, each joint's sweep and its return home.
fn schedule(protocol: &Protocol, joints: usize, take: &TakeRecording) -> Vec<Vec<f64>> {
    let home: Vec<f64> = (0..joints)
        .map(|i| protocol.home_deg.get(i).copied().unwrap_or(0.0))
        .collect();
    let still = (take.still_s * take.rate_hz).round().max(1.0) as usize;
    let mut frames: Vec<Vec<f64>> = vec![home.clone(); still];
    let hold_and_move = |frames: &mut Vec<Vec<f64>>, index: usize, from: f64, to: f64| {
        let moving = ((to - from).abs() / take.speed_deg_s * take.rate_hz).ceil() as usize;
        for f in 1..=moving {
            // A cosine profile: no jerk at the start or the end.
            let s = 0.5 - 0.5 * (std::f64::consts::PI * f as f64 / moving as f64).cos();
            let mut q = home.clone();
            q[index] = from + (to - from) * s;
            frames.push(q);
        }
        let mut q = home.clone();
        q[index] = to;
        frames.extend(std::iter::repeat_n(q, still));
    };
    for &joint in &protocol.joints {
        let index = joint as usize - 1;
        for step in 1..=protocol.steps {
            let from = home[index] + (step - 1) as f64 * protocol.step_deg;
            hold_and_move(&mut frames, index, from, from + protocol.step_deg);
        }
        let last = home[index] + protocol.steps as f64 * protocol.step_deg;
        hold_and_move(&mut frames, index, last, home[index]);
    }
    frames
}

/// Simulates the take for a seed; `markers` are in the mount's frame.
pub fn simulate_take(
    robot: &MountedRobot,
    base_to_measurement: &Isometry3<f64>,
    markers: &[(String, Vector3<f64>)],
    protocol: &Protocol,
    take: &TakeRecording,
    seed: u64,
) -> Recording {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let rho = take.correlation.clamp(0.0, 0.999);
    let innovation = Normal::new(0.0, take.sigma_mm.max(0.0) * (1.0 - rho * rho).sqrt())
        .expect("a non-negative sigma");
    let start = Normal::new(0.0, take.sigma_mm.max(0.0)).expect("a non-negative sigma");
    let mut noise: Vec<Vector3<f64>> = markers
        .iter()
        .map(|_| Vector3::from_fn(|_, _| start.sample(&mut rng)))
        .collect();
    let mut dropout_left = vec![0usize; markers.len()];
    let frames = schedule(protocol, robot.chain.len(), take);
    let mut points = Vec::with_capacity(frames.len() * markers.len());
    for q in &frames {
        let mount = base_to_measurement * robot.mount_pose(q);
        for (marker, (_, local)) in markers.iter().enumerate() {
            noise[marker] =
                noise[marker] * rho + Vector3::from_fn(|_, _| innovation.sample(&mut rng));
            if dropout_left[marker] == 0
                && take.dropout_rate > 0.0
                && rng.random::<f64>() < take.dropout_rate
            {
                dropout_left[marker] = 1 + rng.random_range(0..take.dropout_frames.max(1));
            }
            if dropout_left[marker] > 0 {
                dropout_left[marker] -= 1;
                points.push([f64::NAN; 3]);
            } else {
                let p = (mount * Point3::from(*local)).coords + noise[marker];
                points.push([p.x, p.y, p.z]);
            }
        }
    }
    Recording {
        format: "simulated take".into(),
        rate_hz: take.rate_hz,
        first_frame: 1,
        start_time_s: 0.0,
        labels: markers.iter().map(|(name, _)| name.clone()).collect(),
        points,
        warnings: Vec::new(),
    }
}

/// The robot controller's log of the take: `time_s,q1_deg,...` every `every` frames, on the
/// take's clock, as [`crate::io::recordings::joint_log`] reads it.
pub fn take_joint_log(
    robot: &MountedRobot,
    protocol: &Protocol,
    take: &TakeRecording,
    every: usize,
) -> String {
    let joints = robot.chain.len();
    let mut out = String::from("time_s");
    for joint in 1..=joints {
        out.push_str(&format!(",q{joint}_deg"));
    }
    out.push('\n');
    for (index, q) in schedule(protocol, joints, take)
        .iter()
        .enumerate()
        .step_by(every.max(1))
    {
        out.push_str(&format!("{}", index as f64 / take.rate_hz));
        for angle in q {
            out.push_str(&format!(",{angle}"));
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_schedule_holds_every_pose_and_returns_home() {
        let protocol = Protocol {
            joints: vec![2, 1],
            home_deg: vec![5.0, 0.0],
            steps: 2,
            step_deg: 10.0,
        };
        let take = TakeRecording {
            rate_hz: 10.0,
            still_s: 1.0,
            speed_deg_s: 10.0,
            ..TakeRecording::default()
        };
        let frames = schedule(&protocol, 2, &take);
        // Home, then per joint two steps of 10 frames' motion and the return (20 frames),
        // each followed by 10 still frames.
        assert_eq!(frames.len(), 10 + 2 * (10 + 10 + 10 + 10 + 20 + 10));
        assert_eq!(frames[9], [5.0, 0.0]);
        assert_eq!(frames[29], [5.0, 10.0]);
        assert_eq!(frames[49], [5.0, 20.0]);
        assert_eq!(frames[79], [5.0, 0.0]);
        assert_eq!(frames[99], [15.0, 0.0]);
        assert_eq!(*frames.last().unwrap(), [5.0, 0.0]);
    }
}
