//! Forward kinematics of a DH chain: the joint axes of a robot at a configuration.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::dh::Line;

/// One link of a distal DH chain (mm, degrees): frame i to i+1 is
/// Rz(theta_offset + q_i) Tz(b) Tx(a) Rx(alpha).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DhLink {
    pub a_mm: f64,
    pub b_mm: f64,
    pub alpha_deg: f64,
    pub theta_offset_deg: f64,
}

impl DhLink {
    /// The transform from frame i to frame i+1 at joint angle `q_deg`.
    pub fn transform(&self, q_deg: f64) -> Isometry3<f64> {
        let rz = UnitQuaternion::from_axis_angle(
            &Vector3::z_axis(),
            (self.theta_offset_deg + q_deg).to_radians(),
        );
        let rx = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), self.alpha_deg.to_radians());
        Isometry3::from_parts(
            Translation3::from(rz * Vector3::new(self.a_mm, 0.0, self.b_mm)),
            rz * rx,
        )
    }
}

/// A serial chain of revolute joints numbered 1..n; frame 1 is the robot base.
#[derive(Debug, Clone, PartialEq)]
pub struct DhChain {
    pub links: Vec<DhLink>,
}

impl DhChain {
    /// Frames 1..=n+1 in the base frame at joint angles `q_deg` (missing angles are 0).
    pub fn frames(&self, q_deg: &[f64]) -> Vec<Isometry3<f64>> {
        let mut frames = Vec::with_capacity(self.links.len() + 1);
        let mut current = Isometry3::identity();
        frames.push(current);
        for (i, link) in self.links.iter().enumerate() {
            current *= link.transform(q_deg.get(i).copied().unwrap_or(0.0));
            frames.push(current);
        }
        frames
    }

    /// The axis of every joint (numbered from 1) in the frame `base_pose` maps the base into.
    pub fn axes(&self, base_pose: &Isometry3<f64>, q_deg: &[f64]) -> Vec<(u32, Line)> {
        self.frames(q_deg)
            .iter()
            .take(self.links.len())
            .enumerate()
            .map(|(i, frame)| {
                let world = base_pose * frame;
                let axis = world.rotation * Vector3::z();
                ((i + 1) as u32, Line::new(world.translation.vector, axis))
            })
            .collect()
    }
}
