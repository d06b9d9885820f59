//! The read messages put on one clock: header stamps or log times, the frames at the
//! measurements' rate, and what the clock did (steps back, gaps, jumps).

use nalgebra::{UnitQuaternion, Vector3};

use super::collect::Collected;
use super::{
    BODY_POINT_MM, BagTake, BagTakeOptions, BodyPose, Clock, Measured, QUATERNION_NORM_TOLERANCE,
    SHOWN,
};
use crate::io::recordings::Recording;
use crate::io::recordings::joint_log::JointLog;
use crate::io::rosbag::BagError;

impl Collected {
    pub(super) fn into_take(
        self,
        measured_topics: &[String],
        options: &BagTakeOptions,
        error: &impl Fn(String) -> BagError,
    ) -> Result<BagTake, BagError> {
        let mut notes = Vec::new();
        let joint_names = match &options.joint_names {
            Some(names) => {
                notes.push(format!(
                    "joints matched to the model's by name: {}",
                    numbered(names)
                ));
                names.clone()
            }
            None => {
                let names = self.bag_joint_names.clone().unwrap_or_default();
                notes.push(format!(
                    "no model given: joints numbered in the order of {}: {} (--model M matches them to a model's joints by name)",
                    options.joint_topic,
                    numbered(&names)
                ));
                names
            }
        };
        if self.joints.is_empty() {
            return Err(error(format!(
                "no message of {} gives every joint wanted ({}); its joints are {}",
                options.joint_topic,
                joint_names.join(", "),
                self.bag_joint_names.unwrap_or_default().join(", ")
            )));
        }
        if self.skipped_joint_states > 0 {
            notes.push(format!(
                "{} messages of {} lack a joint wanted and were skipped",
                self.skipped_joint_states, options.joint_topic
            ));
        }
        if self.normalised > 0 {
            notes.push(format!(
                "{} orientations were not unit quaternions (off by more than {QUATERNION_NORM_TOLERANCE}) and were normalised",
                self.normalised
            ));
        }

        // Header stamps where every message has one and the two streams overlap in time.
        let unset = |ns: i64| ns <= 0;
        let span = |times: &mut dyn Iterator<Item = i64>| {
            times.fold((i64::MAX, i64::MIN), |(lo, hi), t| (lo.min(t), hi.max(t)))
        };
        let (m0, m1) = span(&mut self.messages.iter().map(|m| m.header_ns));
        let (j0, j1) = span(&mut self.joints.iter().map(|j| j.header_ns));
        let clock = if self.messages.iter().any(|m| unset(m.header_ns))
            || self.joints.iter().any(|j| unset(j.header_ns))
        {
            notes.push(
                "paired by log time: some header stamps are unset (0), so the recorder's log time is used for both".into(),
            );
            Clock::LogTime
        } else if m0 > j1 || j0 > m1 {
            notes.push(format!(
                "paired by log time: the header stamps of the measurements ({:.3}-{:.3} s) and of {} ({:.3}-{:.3} s) do not overlap: two clocks",
                m0 as f64 / 1e9,
                m1 as f64 / 1e9,
                options.joint_topic,
                j0 as f64 / 1e9,
                j1 as f64 / 1e9
            ));
            Clock::LogTime
        } else {
            notes.push("paired by header stamp".into());
            Clock::HeaderStamp
        };
        let time = |header_ns: i64, log_ns: u64| match clock {
            Clock::HeaderStamp => header_ns,
            Clock::LogTime => i64::try_from(log_ns).unwrap_or(i64::MAX),
        };

        // Per topic, the order the messages came in: a step back is reported; one longer
        // than a still pose is a clock jump, refused.
        let mut last: Vec<Option<(i64, usize)>> = vec![None; measured_topics.len()];
        let mut late = vec![(0u64, 0i64); measured_topics.len()];
        let mut periods: Vec<Vec<i64>> = vec![Vec::new(); measured_topics.len()];
        let max_gap_ns = (options.max_gap_s * 1e9) as i64;
        for (number, m) in self.messages.iter().enumerate() {
            let t = time(m.header_ns, m.log_ns);
            if let Some((before, at)) = last[m.topic] {
                let step = t - before;
                if step < 0 {
                    if -step > max_gap_ns {
                        return Err(error(format!(
                            "the clock of {} jumps back by {:.3} s between its messages {} and {} (from 0): two recordings mixed, or a clock reset; record again, or cut the bag at the jump (ros2 bag convert)",
                            measured_topics[m.topic],
                            -step as f64 / 1e9,
                            at,
                            number
                        )));
                    }
                    late[m.topic].0 += 1;
                    late[m.topic].1 = late[m.topic].1.max(-step);
                    continue;
                }
                if step > 0 {
                    periods[m.topic].push(step);
                }
            }
            last[m.topic] = Some((t, number));
        }
        for (topic, &(count, most)) in late.iter().enumerate() {
            if count > 0 {
                notes.push(format!(
                    "{count} messages of {} are stamped before the one before them (by up to {:.1} ms); each was placed by its stamp",
                    measured_topics[topic],
                    most as f64 / 1e6
                ));
            }
        }
        let mut medians: Vec<i64> = periods
            .iter_mut()
            .filter(|p| !p.is_empty())
            .map(|p| {
                p.sort_unstable();
                p[p.len() / 2]
            })
            .collect();
        medians.sort_unstable();
        let Some(&period_ns) = medians.get(medians.len() / 2) else {
            return Err(error(format!(
                "the measurements ({}) hold fewer than two distinct times",
                measured_topics.join(", ")
            )));
        };

        // The frames: each message at its stamp's nearest frame.
        let start_ns = self
            .messages
            .iter()
            .map(|m| time(m.header_ns, m.log_ns))
            .min()
            .unwrap_or(0);
        let frame_of = |t: i64| ((t - start_ns) as f64 / period_ns as f64).round() as u64;
        let frames = self
            .messages
            .iter()
            .map(|m| frame_of(time(m.header_ns, m.log_ns)))
            .max()
            .unwrap_or(0)
            + 1;
        let markers = self.keys.len();
        if frames > options.limits.max_frames
            || frames.saturating_mul(markers as u64) > options.limits.max_total_points
        {
            return Err(error(format!(
                "the measurements span {:.1} s at {:.1} Hz: {frames} frames of {markers} markers, more than the limits (Limits::max_frames, Limits::max_total_points); a clock jump forward?",
                (frames - 1) as f64 * period_ns as f64 / 1e9,
                1e9 / period_ns as f64
            )));
        }
        let mut points = vec![[f64::NAN; 3]; frames as usize * markers];
        let mut seen = vec![false; frames as usize];
        let mut repeated = 0u64;
        for (number, m) in self.messages.iter().enumerate() {
            let frame = frame_of(time(m.header_ns, m.log_ns)) as usize;
            seen[frame] = true;
            let end = self
                .messages
                .get(number + 1)
                .map_or(self.points.len(), |next| next.first_point);
            for &(marker, point) in &self.points[m.first_point..end] {
                let slot = &mut points[frame * markers + marker as usize];
                if slot[0].is_nan() {
                    *slot = point;
                } else {
                    repeated += 1;
                }
            }
        }
        if repeated > 0 {
            notes.push(format!(
                "{repeated} marker positions fell on a frame that already had that marker (stamps closer than the {:.1} ms period) and were left out",
                period_ns as f64 / 1e6
            ));
        }
        let seconds = |t: i64| (t - start_ns) as f64 / 1e9;
        let mut gaps = Vec::new();
        let mut previous = None;
        for (frame, _) in seen.iter().enumerate().filter(|(_, s)| **s) {
            if let Some(before) = previous
                && (frame - before) as f64 * period_ns as f64 / 1e9 > options.max_gap_s
            {
                gaps.push((
                    before as f64 * period_ns as f64 / 1e9,
                    frame as f64 * period_ns as f64 / 1e9,
                ));
            }
            previous = Some(frame);
        }
        report_gaps(&mut notes, "the measurements", &gaps);

        let labels = labels(&self, measured_topics);

        // The joint states on the same clock, in time order.
        let mut joints: Vec<(f64, Vec<f64>, Vec<f64>)> = self
            .joints
            .into_iter()
            .map(|j| {
                (
                    seconds(time(j.header_ns, j.log_ns)),
                    j.angles_deg,
                    j.velocities_deg_s,
                )
            })
            .collect();
        let late_joints = joints.windows(2).filter(|w| w[1].0 < w[0].0).count();
        let jump = joints
            .windows(2)
            .map(|w| w[0].0 - w[1].0)
            .fold(0.0, f64::max);
        if jump > options.max_gap_s {
            return Err(error(format!(
                "the clock of {} jumps back by {jump:.3} s: two recordings mixed, or a clock reset; record again, or cut the bag at the jump",
                options.joint_topic
            )));
        }
        if late_joints > 0 {
            notes.push(format!(
                "{late_joints} messages of {} are stamped before the one before them (by up to {:.1} ms); they were sorted by stamp",
                options.joint_topic,
                jump * 1e3
            ));
            joints.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
        let joint_gaps: Vec<(f64, f64)> = joints
            .windows(2)
            .filter(|w| w[1].0 - w[0].0 > options.max_gap_s)
            .map(|w| (w[0].0, w[1].0))
            .collect();
        report_gaps(&mut notes, &options.joint_topic, &joint_gaps);
        let joint_log = JointLog::from_rows(
            joint_names.len(),
            joints.iter().map(|(t, angles, _)| (*t, angles.clone())),
        )
        .ok_or_else(|| error(format!("{} gives no joint", options.joint_topic)))?;

        let rate_hz = 1e9 / period_ns as f64;
        let body = match &options.measured {
            Measured::Markers(_) => None,
            Measured::Pose(topic) => Some(topic.clone()),
            Measured::TfChild(frame) => Some(frame.clone()),
        }
        .map(|name| (name, body_poses(&points, markers)));
        let format = format!(
            "ROS 2 bag topics {}, frames by {} at {rate_hz:.1} Hz",
            measured_topics.join(", "),
            match clock {
                Clock::HeaderStamp => "header stamps",
                Clock::LogTime => "log times",
            }
        );
        Ok(BagTake {
            recording: Recording {
                format,
                rate_hz,
                first_frame: 1,
                start_time_s: 0.0,
                labels,
                points,
                warnings: Vec::new(),
            },
            body,
            joint_log,
            joint_names,
            clock,
            notes,
            joint_rows: joints,
        })
    }
}

/// The markers' labels: a PointStamped topic's last name (the whole topic where two end
/// alike) where it carries one frame_id, else its frame_ids; mocap markers by their names or
/// indices, MarkerArray markers as `ns/id`; a tracked body's points as `body_origin`,
/// `body_x`, ...
fn labels(collected: &Collected, topics: &[String]) -> Vec<String> {
    let short = |topic: &str| topic.rsplit('/').next().unwrap_or(topic).to_owned();
    let topic_name = |slot: usize| {
        let name = short(&topics[slot]);
        if topics.iter().filter(|t| short(t) == name).count() > 1 {
            topics[slot].trim_start_matches('/').to_owned()
        } else {
            name
        }
    };
    collected
        .keys
        .iter()
        .map(|(slot, key)| {
            if collected.body {
                format!("body_{key}")
            } else if collected.point_topics.contains(slot)
                && collected.keys.iter().filter(|(s, _)| s == slot).count() == 1
            {
                topic_name(*slot)
            } else {
                key.clone()
            }
        })
        .collect()
}

/// A tracked body's pose in each frame, from its four virtual points.
fn body_poses(points: &[[f64; 3]], markers: usize) -> Vec<Option<BodyPose>> {
    points
        .chunks_exact(markers.max(1))
        .map(|frame| {
            let [origin, x, y, _] = frame else {
                return None;
            };
            if origin[0].is_nan() {
                return None;
            }
            let axis = |p: &[f64; 3]| (Vector3::from(*p) - Vector3::from(*origin)) / BODY_POINT_MM;
            let (ax, ay) = (axis(x), axis(y));
            let rotation = nalgebra::Rotation3::from_basis_unchecked(&[ax, ay, ax.cross(&ay)]);
            let q = UnitQuaternion::from_rotation_matrix(&rotation);
            Some(BodyPose {
                position_mm: *origin,
                orientation_wxyz: [q.w, q.i, q.j, q.k],
            })
        })
        .collect()
}

fn report_gaps(notes: &mut Vec<String>, what: &str, gaps: &[(f64, f64)]) {
    if gaps.is_empty() {
        return;
    }
    let shown: Vec<String> = gaps
        .iter()
        .take(SHOWN)
        .map(|(a, b)| format!("{a:.2}-{b:.2} s"))
        .collect();
    let more = gaps.len().saturating_sub(SHOWN);
    notes.push(format!(
        "{} gap(s) in {what} longer than a still pose lasts: {}{}; no still pose spans one",
        gaps.len(),
        shown.join(", "),
        if more > 0 {
            format!(" and {more} more")
        } else {
            String::new()
        }
    ));
}

fn numbered(names: &[String]) -> String {
    names
        .iter()
        .enumerate()
        .map(|(k, name)| format!("{} {name}", k + 1))
        .collect::<Vec<_>>()
        .join(", ")
}
