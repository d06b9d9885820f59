//! A bag as a take: the measured topics (markers, or a tracked body's pose) as the frames of
//! a [`Recording`], the joint states as a [`JointLog`] on the same clock, and what the clock
//! did (which stamps paired them, gaps, messages out of order), so that still poses are found
//! and given their angles exactly as for any other recording with `--joint-log`.

mod clock;
mod collect;

use collect::Collected;

use super::{Bag, BagError, Message};
use crate::io::recordings::joint_log::JointLog;
use crate::io::recordings::{Limits, Recording};

/// Millimetres in a metre: ROS measures in metres, axiscal in millimetres.
pub(super) const MM_PER_METRE: f64 = 1000.0;
/// How far the virtual points of a tracked body lie from its origin along its axes, mm.
pub const BODY_POINT_MM: f64 = 100.0;
/// A stored unit quaternion whose norm is off 1 by more than this is refused.
pub(super) const QUATERNION_NORM_TOLERANCE: f64 = 1e-6;
/// The notes of one kind listed before "and N more".
pub(super) const SHOWN: usize = 5;

/// What the measured topics hold.
#[derive(Debug, Clone, PartialEq)]
pub enum Measured {
    /// Marker topics: `PointStamped` (one marker per topic, or per `frame_id` where a topic
    /// carries several), mocap4r2 `Markers` or `MarkerArray`.
    Markers(Vec<String>),
    /// A tracked body's `PoseStamped` or `TransformStamped` topic.
    Pose(String),
    /// A tracked body as the child frame `FRAME` of the transforms on `/tf`.
    TfChild(String),
}

/// Which topics to read, and how.
#[derive(Debug, Clone, PartialEq)]
pub struct BagTakeOptions {
    /// The `sensor_msgs/msg/JointState` topic.
    pub joint_topic: String,
    pub measured: Measured,
    /// The joints wanted by name, joint 1 first (the model's); `None`: the joint states'
    /// own names in their order.
    pub joint_names: Option<Vec<String>>,
    /// A gap in the measurements or the joint states longer than this (seconds: the shortest
    /// still pose) is reported.
    pub max_gap_s: f64,
    pub limits: Limits,
}

/// Which time the measurements and the joint states were paired by.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Clock {
    /// The messages' header stamps.
    HeaderStamp,
    /// When the recorder logged each message.
    LogTime,
}

/// A tracked body's pose in one frame: position (mm) and orientation (w, x, y, z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyPose {
    pub position_mm: [f64; 3],
    pub orientation_wxyz: [f64; 4],
}

/// A bag read as a take.
#[derive(Debug, Clone)]
pub struct BagTake {
    /// The markers over time (mm), frames on the measurements' clock from 0 s at the first;
    /// for a tracked body, four virtual points: its origin and [`BODY_POINT_MM`] along each
    /// of its axes.
    pub recording: Recording,
    /// For a tracked body: its name and its pose in each frame (`None` where not seen).
    pub body: Option<(String, Vec<Option<BodyPose>>)>,
    /// The joint angles (degrees; prismatic joints' metres as read, times 180/pi) over time,
    /// seconds on the recording's clock.
    pub joint_log: JointLog,
    /// The joints of the log, joint 1 first.
    pub joint_names: Vec<String>,
    pub clock: Clock,
    /// What the user should know: what was chosen, gaps, messages out of order, skipped ones.
    pub notes: Vec<String>,
    /// Per joint-state row: time (s), angles (deg) and velocities (deg/s, empty if not sent).
    pub(super) joint_rows: Vec<(f64, Vec<f64>, Vec<f64>)>,
}

impl BagTake {
    /// Reads the topics of `options` from `bag` (joint states and the measurements) and puts
    /// them on one clock.
    pub fn read(bag: &Bag, options: &BagTakeOptions) -> Result<BagTake, BagError> {
        let measured_topics: Vec<String> = match &options.measured {
            Measured::Markers(topics) => topics.clone(),
            Measured::Pose(topic) => vec![topic.clone()],
            Measured::TfChild(_) => vec!["/tf".to_owned()],
        };
        let mut topics: Vec<&str> = vec![options.joint_topic.as_str()];
        topics.extend(measured_topics.iter().map(String::as_str));
        let error = |what: String| BagError::Take {
            path: bag.path.clone(),
            what,
        };
        let mut collected = Collected::default();
        bag.read(Some(&topics), |topic, index, log_ns, message| {
            *collected.counts.entry(topic.to_owned()).or_default() += 1;
            if topic == options.joint_topic {
                return collected.joint_state(topic, index, log_ns, message, options, &error);
            }
            let slot = measured_topics.iter().position(|t| t == topic).unwrap_or(0);
            collected.measurement(slot, topic, log_ns, message, options, &error)
        })?;
        for topic in &topics {
            if !collected.counts.contains_key(*topic) {
                return Err(BagError::EmptyTopic {
                    path: bag.path.clone(),
                    topic: (*topic).to_owned(),
                    topics: bag_topics(bag)?,
                });
            }
        }
        if let Measured::TfChild(frame) = &options.measured
            && collected.messages.is_empty()
        {
            return Err(error(format!(
                "no transform on /tf has the child frame {frame}; its child frames are {}",
                tf_children(bag)?.join(", ")
            )));
        }
        collected.into_take(&measured_topics, options, &error)
    }

    /// For each still pose (its first and last time, seconds), what the joint states say
    /// against it: a joint whose angle changes by more than `tolerance_deg`, or whose
    /// velocity exceeds `tolerance_deg_s`, while the markers are still.
    pub fn joint_motion_during(
        &self,
        stills_s: &[(f64, f64)],
        tolerance_deg: f64,
        tolerance_deg_s: f64,
    ) -> Vec<String> {
        let mut disagreements = Vec::new();
        for (number, &(start, end)) in stills_s.iter().enumerate() {
            let first = self.joint_rows.partition_point(|row| row.0 < start);
            let last = self.joint_rows.partition_point(|row| row.0 <= end);
            let rows = &self.joint_rows[first..last];
            for (joint, name) in self.joint_names.iter().enumerate() {
                let angles = rows.iter().map(|row| row.1[joint]);
                let range =
                    angles.clone().fold(f64::MIN, f64::max) - angles.fold(f64::MAX, f64::min);
                let speed = rows
                    .iter()
                    .filter_map(|row| row.2.get(joint))
                    .fold(0.0_f64, |top, v| top.max(v.abs()));
                if rows.len() >= 2 && range > tolerance_deg {
                    disagreements.push(format!(
                        "still pose {} ({start:.2}-{end:.2} s): the markers are still, but joint {} ({name}) moves by {range:.3} deg",
                        number + 1,
                        joint + 1
                    ));
                } else if speed > tolerance_deg_s {
                    disagreements.push(format!(
                        "still pose {} ({start:.2}-{end:.2} s): the markers are still, but joint {} ({name}) reports a velocity of {speed:.3} deg/s",
                        number + 1,
                        joint + 1
                    ));
                }
            }
        }
        disagreements
    }
}

/// The bag's topics with their message counts, for errors.
fn bag_topics(bag: &Bag) -> Result<Vec<String>, BagError> {
    Ok(bag
        .summary()?
        .topics
        .iter()
        .map(|t| format!("{} ({}, {} messages)", t.name, t.type_name, t.count))
        .collect())
}

/// The child frames of the transforms on `/tf`.
fn tf_children(bag: &Bag) -> Result<Vec<String>, BagError> {
    let mut children: Vec<String> = Vec::new();
    bag.read(Some(&["/tf"]), |_, _, _, message| {
        if let Message::Transforms(all) = message {
            for t in all {
                if !children.contains(&t.child_frame_id) {
                    children.push(t.child_frame_id);
                }
            }
        }
        Ok(())
    })?;
    Ok(children)
}
