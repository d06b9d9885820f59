//! The messages of the wanted topics as read, before they are put on one clock: joint
//! states by name, markers by key, a tracked body as its four virtual points.

use std::collections::HashMap;

use nalgebra::{Quaternion, UnitQuaternion, Vector3};

use super::{BODY_POINT_MM, BagTakeOptions, MM_PER_METRE, Measured, QUATERNION_NORM_TOLERANCE};
use crate::io::rosbag::{BagError, Message};

/// A measurement message as read: both its times and where its points begin.
pub(super) struct Stamped {
    pub(super) topic: usize,
    pub(super) header_ns: i64,
    pub(super) log_ns: u64,
    pub(super) first_point: usize,
}

/// A joint-state message as read.
pub(super) struct JointRow {
    pub(super) header_ns: i64,
    pub(super) log_ns: u64,
    pub(super) angles_deg: Vec<f64>,
    pub(super) velocities_deg_s: Vec<f64>,
}

/// Everything read from the bag before it is put on one clock.
#[derive(Default)]
pub(super) struct Collected {
    pub(super) messages: Vec<Stamped>,
    /// The marker (index into `keys`) and position (mm) of each point, in message order.
    pub(super) points: Vec<(u32, [f64; 3])>,
    /// Each marker's (topic, key): a PointStamped's frame_id, a mocap marker's name or index,
    /// a MarkerArray marker's `ns/id`.
    pub(super) keys: Vec<(usize, String)>,
    /// Per topic, each key's marker.
    pub(super) by_key: HashMap<usize, HashMap<String, u32>>,
    pub(super) joints: Vec<JointRow>,
    /// The joint states' names (the first message's), and how many messages lacked a wanted
    /// joint.
    pub(super) bag_joint_names: Option<Vec<String>>,
    pub(super) skipped_joint_states: u64,
    /// Per topic, messages read.
    pub(super) counts: HashMap<String, u64>,
    /// A quaternion that was not unit, normalised.
    pub(super) normalised: u64,
    /// The topics read as PointStamped (their markers keyed by frame_id).
    pub(super) point_topics: Vec<usize>,
    /// Whether the points are a tracked body's.
    pub(super) body: bool,
}

impl Collected {
    pub(super) fn joint_state(
        &mut self,
        topic: &str,
        index: u64,
        log_ns: u64,
        message: Message,
        options: &BagTakeOptions,
        error: &impl Fn(String) -> BagError,
    ) -> Result<(), BagError> {
        let Message::JointState(state) = message else {
            return Err(error(format!(
                "--joint-topic {topic} is not of type sensor_msgs/msg/JointState"
            )));
        };
        if state.position.len() != state.name.len() {
            return Err(error(format!(
                "{topic}, message {index} (from 0): {} names but {} positions",
                state.name.len(),
                state.position.len()
            )));
        }
        let wanted = match (&options.joint_names, &self.bag_joint_names) {
            (Some(names), _) => names.clone(),
            (None, Some(names)) => names.clone(),
            (None, None) => {
                if state.name.len() > options.limits.max_points {
                    return Err(error(format!(
                        "{topic} names {} joints, more than the limit of {} (Limits::max_points)",
                        state.name.len(),
                        options.limits.max_points
                    )));
                }
                state.name.clone()
            }
        };
        if self.bag_joint_names.is_none() {
            self.bag_joint_names = Some(state.name.clone());
        }
        let columns: Option<Vec<usize>> = wanted
            .iter()
            .map(|name| state.name.iter().position(|n| n == name))
            .collect();
        let Some(columns) = columns else {
            self.skipped_joint_states += 1;
            return Ok(());
        };
        let velocities = state.velocity.len() == state.name.len();
        let degrees = |radians: f64| radians * (180.0 / std::f64::consts::PI);
        let angles_deg: Vec<f64> = columns
            .iter()
            .map(|&c| degrees(state.position[c]))
            .collect();
        if angles_deg.iter().any(|a| !a.is_finite()) {
            return Err(error(format!(
                "{topic}, message {index} (from 0): a position that is no finite number"
            )));
        }
        if self.joints.len() as u64 >= options.limits.max_frames {
            return Err(error(format!(
                "{topic} has more than {} messages (Limits::max_frames)",
                options.limits.max_frames
            )));
        }
        self.joints.push(JointRow {
            header_ns: state.header.stamp_ns(),
            log_ns,
            angles_deg,
            velocities_deg_s: if velocities {
                columns
                    .iter()
                    .map(|&c| degrees(state.velocity[c]))
                    .collect()
            } else {
                Vec::new()
            },
        });
        Ok(())
    }

    pub(super) fn measurement(
        &mut self,
        slot: usize,
        topic: &str,
        log_ns: u64,
        message: Message,
        options: &BagTakeOptions,
        error: &impl Fn(String) -> BagError,
    ) -> Result<(), BagError> {
        let mm = |p: [f64; 3]| p.map(|c| c * MM_PER_METRE);
        let mut points: Vec<(String, [f64; 3])> = Vec::new();
        let header_ns;
        match (&options.measured, message) {
            (Measured::Markers(_), Message::PointStamped(m)) => {
                header_ns = m.header.stamp_ns();
                if !self.point_topics.contains(&slot) {
                    self.point_topics.push(slot);
                }
                points.push((m.header.frame_id, mm(m.point)));
            }
            (Measured::Markers(_), Message::MocapMarkers(m)) => {
                header_ns = m.header.stamp_ns();
                for marker in m.markers {
                    let key = match marker.id_type {
                        1 => format!("marker_{}", marker.marker_index),
                        _ if marker.marker_name.is_empty() => {
                            format!("marker_{}", marker.marker_index)
                        }
                        _ => marker.marker_name,
                    };
                    points.push((key, mm(marker.translation)));
                }
            }
            (Measured::Markers(_), Message::MarkerArray(all)) => {
                header_ns = all.first().map_or(0, |m| m.header.stamp_ns());
                for m in all {
                    let key = if m.ns.is_empty() {
                        m.id.to_string()
                    } else {
                        format!("{}/{}", m.ns, m.id)
                    };
                    points.push((key, mm(m.pose.position)));
                }
            }
            (Measured::Pose(_), Message::PoseStamped(m)) => {
                header_ns = m.header.stamp_ns();
                self.body(
                    m.pose.position,
                    m.pose.orientation,
                    topic,
                    &mut points,
                    error,
                )?;
            }
            (Measured::Pose(_), Message::TransformStamped(m)) => {
                header_ns = m.header.stamp_ns();
                self.body(m.translation, m.rotation, topic, &mut points, error)?;
            }
            (Measured::TfChild(frame), Message::Transforms(all)) => {
                let Some(t) = all.into_iter().find(|t| t.child_frame_id == *frame) else {
                    return Ok(());
                };
                header_ns = t.header.stamp_ns();
                self.body(t.translation, t.rotation, topic, &mut points, error)?;
            }
            (measured, _) => {
                let takes = match measured {
                    Measured::Markers(_) => {
                        "--marker-topic takes geometry_msgs/msg/PointStamped, mocap4r2_msgs/msg/Markers and visualization_msgs/msg/MarkerArray"
                    }
                    Measured::Pose(_) => {
                        "--pose-topic takes geometry_msgs/msg/PoseStamped and geometry_msgs/msg/TransformStamped"
                    }
                    Measured::TfChild(_) => "--tf-child reads /tf as tf2_msgs/msg/TFMessage",
                };
                return Err(error(format!("topic {topic} is of another type: {takes}")));
            }
        }
        let total = self.points.len() as u64 + points.len() as u64;
        if total > options.limits.max_total_points {
            return Err(error(format!(
                "more than {} marker positions in all (Limits::max_total_points)",
                options.limits.max_total_points
            )));
        }
        self.messages.push(Stamped {
            topic: slot,
            header_ns,
            log_ns,
            first_point: self.points.len(),
        });
        for (key, point) in points {
            let markers = self.by_key.entry(slot).or_default();
            let marker = match markers.get(&key) {
                Some(&marker) => marker,
                None => {
                    if self.keys.len() >= options.limits.max_points {
                        return Err(error(format!(
                            "more than {} markers (Limits::max_points)",
                            options.limits.max_points
                        )));
                    }
                    let marker = self.keys.len() as u32;
                    self.keys.push((slot, key.clone()));
                    markers.insert(key, marker);
                    marker
                }
            };
            self.points.push((marker, point));
        }
        Ok(())
    }

    /// A tracked body's pose (metres, quaternion x, y, z, w) as its four virtual points.
    fn body(
        &mut self,
        position_m: [f64; 3],
        xyzw: [f64; 4],
        topic: &str,
        points: &mut Vec<(String, [f64; 3])>,
        error: &impl Fn(String) -> BagError,
    ) -> Result<(), BagError> {
        let [x, y, z, w] = xyzw;
        let norm = (x * x + y * y + z * z + w * w).sqrt();
        if !(norm.is_finite() && position_m.iter().all(|c| c.is_finite())) || norm == 0.0 {
            return Err(error(format!(
                "{topic}: a pose that is no finite position and orientation: {position_m:?}, {xyzw:?}"
            )));
        }
        self.body = true;
        if (norm - 1.0).abs() > QUATERNION_NORM_TOLERANCE {
            self.normalised += 1;
        }
        let rotation = UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z));
        let origin = Vector3::from(position_m) * MM_PER_METRE;
        points.push(("origin".to_owned(), origin.into()));
        for (name, axis) in [
            ("x", Vector3::x()),
            ("y", Vector3::y()),
            ("z", Vector3::z()),
        ] {
            let point = origin + rotation * axis * BODY_POINT_MM;
            points.push((name.to_owned(), point.into()));
        }
        Ok(())
    }
}
