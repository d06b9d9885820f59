//! What the chain fit is given: every configuration the markers were seen in, as each joint's
//! commanded motion from home, from any mix of sweeps (the measurement file: one joint at a
//! time) and general configurations (the validation file's layout: every joint's angle per
//! pose), with the markers matched by name.

use nalgebra::Vector3;

use super::model::JointKind;
use crate::io::measurements::{Measurements, ValidationData};

/// Where a configuration came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// Pose `pose` of the sweep of joint `joint` (the measurement file).
    Sweep { joint: u32, pose: u32 },
    /// Pose `pose` of the general configurations (the validation file's layout).
    General { pose: u32 },
}

/// One configuration: each problem joint's commanded motion from home (radians for a
/// revolute joint, mm for a prismatic one).
#[derive(Debug, Clone, PartialEq)]
pub struct Configuration {
    pub source: Source,
    pub turns: Vec<f64>,
}

/// One averaged marker position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainObservation {
    pub configuration: usize,
    pub marker: usize,
    pub position: Vector3<f64>,
    /// How many independent samples the mean is worth (its weight).
    pub effective_samples: f64,
}

/// A joint of the problem: its number (from 1 at the base) and kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ChainJoint {
    pub joint: u32,
    pub kind: JointKind,
}

/// The whole problem: joints in chain order (base first), markers by name, configurations
/// and the observations of the markers in them.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainProblem {
    pub joints: Vec<ChainJoint>,
    pub marker_names: Vec<String>,
    pub configurations: Vec<Configuration>,
    pub observations: Vec<ChainObservation>,
    /// Sweeps left out, and why (a sweep without commanded angles).
    pub left_out: Vec<(u32, LeftOut)>,
}

/// Why a sweep could not enter the problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LeftOut {
    /// A pose has no commanded angle: the chain model needs every configuration's angles.
    NoCommandedAngles { pose: u32 },
}

impl ChainProblem {
    /// The problem of `sweeps` and `general` configurations together (either may be absent),
    /// every joint revolute. `home_deg` (joint 1 first) is the home configuration the axes
    /// are fitted at; a joint it does not cover is at home in its sweep's pose 0, else at 0.
    pub fn new(
        sweeps: Option<&Measurements>,
        general: Option<&ValidationData>,
        home_deg: &[f64],
    ) -> ChainProblem {
        let mut numbers: Vec<u32> = sweeps
            .iter()
            .flat_map(|m| m.joints.iter().map(|j| j.joint))
            .chain(general.iter().flat_map(|g| 1..=g.joints as u32))
            .collect();
        numbers.sort_unstable();
        numbers.dedup();
        let home: Vec<f64> = numbers
            .iter()
            .map(|&number| {
                home_deg
                    .get(number as usize - 1)
                    .copied()
                    .or_else(|| {
                        sweeps?
                            .joints
                            .iter()
                            .find(|j| j.joint == number)?
                            .poses
                            .first()?
                            .commanded_deg
                    })
                    .unwrap_or(0.0)
            })
            .collect();
        let mut problem = ChainProblem {
            joints: numbers
                .iter()
                .map(|&joint| ChainJoint {
                    joint,
                    kind: JointKind::Revolute,
                })
                .collect(),
            marker_names: Vec::new(),
            configurations: Vec::new(),
            observations: Vec::new(),
            left_out: Vec::new(),
        };
        if let Some(sweeps) = sweeps {
            let ids = problem.marker_ids(&sweeps.marker_names);
            for joint in &sweeps.joints {
                let index = numbers
                    .iter()
                    .position(|&n| n == joint.joint)
                    .expect("every swept joint is a problem joint");
                if let Some(pose) = joint.poses.iter().find(|p| p.commanded_deg.is_none()) {
                    problem
                        .left_out
                        .push((joint.joint, LeftOut::NoCommandedAngles { pose: pose.pose }));
                    continue;
                }
                for pose in &joint.poses {
                    let mut turns = vec![0.0; numbers.len()];
                    turns[index] = (pose.commanded_deg.unwrap_or(0.0) - home[index]).to_radians();
                    problem.add(
                        Source::Sweep {
                            joint: joint.joint,
                            pose: pose.pose,
                        },
                        turns,
                        &ids,
                        &pose.markers,
                    );
                }
            }
        }
        if let Some(general) = general {
            let ids = problem.marker_ids(&general.marker_names);
            for pose in &general.poses {
                let turns = numbers
                    .iter()
                    .zip(&home)
                    .map(|(&n, h)| {
                        pose.q_deg
                            .get(n as usize - 1)
                            .map_or(0.0, |q| (q - h).to_radians())
                    })
                    .collect();
                problem.add(
                    Source::General { pose: pose.pose },
                    turns,
                    &ids,
                    &pose.markers,
                );
            }
        }
        problem
    }

    /// The problem's marker id of every name in `names`, adding the new ones.
    fn marker_ids(&mut self, names: &[String]) -> Vec<usize> {
        names
            .iter()
            .map(|name| {
                self.marker_names
                    .iter()
                    .position(|n| n == name)
                    .unwrap_or_else(|| {
                        self.marker_names.push(name.clone());
                        self.marker_names.len() - 1
                    })
            })
            .collect()
    }

    fn add(
        &mut self,
        source: Source,
        turns: Vec<f64>,
        ids: &[usize],
        markers: &[Option<crate::io::measurements::MarkerObservation>],
    ) {
        let configuration = self.configurations.len();
        self.configurations.push(Configuration { source, turns });
        for (local, observation) in markers.iter().enumerate() {
            if let Some(o) = observation {
                self.observations.push(ChainObservation {
                    configuration,
                    marker: ids[local],
                    position: o.position,
                    effective_samples: o.effective_samples,
                });
            }
        }
    }

    /// How far each joint's commanded motion ranges over the configurations (radians or mm).
    pub fn turn_ranges(&self) -> Vec<f64> {
        (0..self.joints.len())
            .map(|j| {
                let turns = self.configurations.iter().map(|c| c.turns[j]);
                let (low, high) = turns.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), t| {
                    (l.min(t), h.max(t))
                });
                if high >= low { high - low } else { 0.0 }
            })
            .collect()
    }

    /// The configurations of the sweep of joint `joint`.
    pub fn sweep_of(&self, joint: u32) -> impl Iterator<Item = usize> + '_ {
        self.configurations
            .iter()
            .enumerate()
            .filter(move |(_, c)| matches!(c.source, Source::Sweep { joint: j, .. } if j == joint))
            .map(|(k, _)| k)
    }
}
