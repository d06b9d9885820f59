//! A continuous take turned into measurements: its still poses ([`segment`]), grouped into
//! joints by the axis of the rotation between consecutive poses (a change of axis starts the
//! next joint), numbered and given commanded angles by a [`TakeProtocol`] or a joint log.
//!
//! Each pose's marker positions are the means over its still period. Frames of one period are
//! autocorrelated (vibration, tracker filtering), so the mean of n frames is worth n / tau
//! independent samples, tau the integrated autocorrelation time; the measurements carry that
//! effective count, and the solver weighs each mean by it.

mod group;
pub mod segment;

use std::fmt::Write;
use std::path::Path;

use group::group;
pub use segment::{DroppedFrames, Segmentation, StillOptions, StillPose, segment};

use super::TakeError;
use crate::io::measurements::{JointMeasurements, MarkerObservation, Measurements, Pose};
use crate::io::recordings::Recording;
use crate::io::recordings::joint_log::JointLog;

/// What the take is expected to hold: the joints in the order they were turned, and
/// optionally the steps of each sweep and the home angles.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TakeProtocol {
    /// The joints' numbers in the order they were turned; `None`: number the groups 1, 2, ...
    /// (or by the joint log).
    pub joints: Option<Vec<u32>>,
    /// Steps of each sweep after pose 0.
    pub steps: Option<usize>,
    /// The commanded step, degrees.
    pub step_deg: Option<f64>,
    /// Home angles, degrees, joint 1 first (0 where not given).
    pub home_deg: Vec<f64>,
}

/// How the poses are grouped into joints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroupOptions {
    /// The rotation axis changes (a new joint starts) where its direction turns by more than
    /// this, degrees ...
    pub axis_tol_deg: f64,
    /// ... or the axis line moves by more than this near the markers, mm.
    pub axis_tol_mm: f64,
}

impl Default for GroupOptions {
    fn default() -> Self {
        Self {
            axis_tol_deg: 5.0,
            axis_tol_mm: 10.0,
        }
    }
}

/// One joint's sweep: indices of still poses, pose 0 first, and their commanded angles.
#[derive(Debug, Clone, PartialEq)]
pub struct JointSweep {
    pub joint: u32,
    pub poses: Vec<usize>,
    pub angles_deg: Option<Vec<f64>>,
}

/// A take as measurements: its segmentation, the sweeps, and notes on what each home was
/// used for.
#[derive(Debug, Clone, PartialEq)]
pub struct TakeMeasurements {
    pub segmentation: Segmentation,
    pub sweeps: Vec<JointSweep>,
    pub notes: Vec<String>,
    pub measurements: Measurements,
}

/// A time span for messages, seconds.
pub(crate) fn span(recording: &Recording, frames: &std::ops::Range<usize>) -> String {
    format!(
        "{:.2}-{:.2} s",
        recording.time_s(frames.start),
        recording.time_s(frames.end.saturating_sub(1))
    )
}

pub(crate) fn take_error(part: String, problem: String, expected: String) -> TakeError {
    TakeError {
        part,
        problem,
        expected,
    }
}

/// Which joint each sweep turns: the protocol's order, else the joint whose logged angle
/// changes most over the sweep, else 1, 2, ... A sweep over which no logged angle changes
/// by half the turn its markers show is refused (the log lacks the joint it turns), and so
/// are two sweeps of one joint.
fn joint_numbers(
    recording: &Recording,
    segmentation: &Segmentation,
    sweeps: &[Vec<usize>],
    protocol: &TakeProtocol,
    log: Option<&JointLog>,
) -> Result<Vec<u32>, TakeError> {
    let poses = &segmentation.poses;
    let frames =
        |sweep: &[usize]| poses[sweep[0]].frames.start..poses[sweep[sweep.len() - 1]].frames.end;
    let describe = |sweep: &[usize]| {
        format!(
            "{} poses at {} (still poses {} to {})",
            sweep.len(),
            span(recording, &frames(sweep)),
            sweep[0] + 1,
            sweep[sweep.len() - 1] + 1
        )
    };
    let joints = if let Some(joints) = &protocol.joints {
        if joints.len() != sweeps.len() {
            return Err(take_error(
                "the whole take".into(),
                format!(
                    "{} sweeps about distinct axes ({})",
                    sweeps.len(),
                    sweeps
                        .iter()
                        .map(|sweep| describe(sweep))
                        .collect::<Vec<_>>()
                        .join("; ")
                ),
                format!("{} sweeps, one per joint {joints:?}", joints.len()),
            ));
        }
        joints.clone()
    } else if let Some(log) = log {
        sweeps
            .iter()
            .map(|sweep| logged_joint(recording, segmentation, log, sweep, &describe(sweep)))
            .collect::<Result<_, _>>()?
    } else {
        (1..=sweeps.len() as u32).collect()
    };
    for (later, joint) in joints.iter().enumerate() {
        if let Some(earlier) = joints[..later].iter().position(|j| j == joint) {
            let by = if protocol.joints.is_some() {
                "the protocol"
            } else {
                "the joint log"
            };
            return Err(take_error(
                format!("the sweep of {}", describe(&sweeps[later])),
                format!(
                    "{by} says it turns joint {joint}, as does the sweep of {}",
                    describe(&sweeps[earlier])
                ),
                "one sweep per joint: each joint's axis is found from one sweep".into(),
            ));
        }
    }
    Ok(joints)
}

/// The joint whose logged angle changes most over `sweep` (`described` for messages); an
/// error where that change is under half the largest turn of the sweep's markers from its
/// pose 0 (no logged angle follows the motion).
fn logged_joint(
    recording: &Recording,
    segmentation: &Segmentation,
    log: &JointLog,
    sweep: &[usize],
    described: &str,
) -> Result<u32, TakeError> {
    let angles: Vec<Vec<f64>> = sweep
        .iter()
        .map(|&pose| logged_angles(recording, segmentation, log, pose))
        .collect::<Result<_, _>>()?;
    let range = |joint: usize| {
        let values = angles.iter().map(|a| a[joint]);
        values.clone().fold(f64::MIN, f64::max) - values.fold(f64::MAX, f64::min)
    };
    let moving = (0..log.joints()).max_by(|&a, &b| range(a).total_cmp(&range(b)));
    let change = moving.map_or(0.0, range);
    let poses = &segmentation.poses;
    let turn = sweep[1..]
        .iter()
        .filter_map(|&pose| group::turn_deg(&poses[sweep[0]], &poses[pose]))
        .fold(0.0, f64::max);
    match moving {
        Some(moving) if change > 0.0 && change >= turn / 2.0 => Ok(moving as u32 + 1),
        _ => Err(take_error(
            format!("the sweep of {described}"),
            format!(
                "its markers turn by {turn:.1} deg, but no angle of the joint log changes by more than {change:.1} deg over it (the log gives joints 1 to {})",
                log.joints()
            ),
            "a joint log with the angle of every joint the take turns, or a protocol that numbers the sweeps".into(),
        )),
    }
}

fn logged_angles(
    recording: &Recording,
    segmentation: &Segmentation,
    log: &JointLog,
    pose: usize,
) -> Result<Vec<f64>, TakeError> {
    let frames = &segmentation.poses[pose].frames;
    let (t0, t1) = (
        recording.time_s(frames.start),
        recording.time_s(frames.end.saturating_sub(1)),
    );
    log.angles_during(t0, t1).ok_or_else(|| {
        let (first, last) = log.time_span_s();
        take_error(
            format!("still pose {} ({})", pose + 1, span(recording, frames)),
            format!("the joint log covers {first:.2}-{last:.2} s only"),
            "a joint log over the whole take, on the recording's clock".into(),
        )
    })
}

/// The take as measurements: segmented, grouped, numbered and given angles.
pub fn take_measurements(
    recording: &Recording,
    source: &Path,
    still: &StillOptions,
    grouping: &GroupOptions,
    protocol: &TakeProtocol,
    log: Option<&JointLog>,
) -> Result<TakeMeasurements, TakeError> {
    let segmentation = segment(recording, still);
    let mut notes = Vec::new();
    let groups = group(recording, &segmentation, grouping, &mut notes)?;
    let joints = joint_numbers(recording, &segmentation, &groups, protocol, log)?;
    let mut sweeps = Vec::with_capacity(groups.len());
    for (poses, joint) in groups.into_iter().zip(joints) {
        let frames = segmentation.poses[poses[0]].frames.start
            ..segmentation.poses[poses[poses.len() - 1]].frames.end;
        if let Some(steps) = protocol.steps
            && poses.len() != steps + 1
        {
            return Err(take_error(
                format!("the sweep of joint {joint} ({})", span(recording, &frames)),
                format!("{} still poses", poses.len()),
                format!("pose 0 and {steps} steps: {} still poses", steps + 1),
            ));
        }
        let home = protocol
            .home_deg
            .get(joint as usize - 1)
            .copied()
            .unwrap_or(0.0);
        let angles_deg = match (log, protocol.step_deg) {
            (Some(log), _) => Some(
                poses
                    .iter()
                    .map(|&pose| {
                        let angles = logged_angles(recording, &segmentation, log, pose)?;
                        angles.get(joint as usize - 1).copied().ok_or_else(|| {
                            take_error(
                                "the joint log".into(),
                                format!("angles of {} joints", log.joints()),
                                format!("an angle of joint {joint}"),
                            )
                        })
                    })
                    .collect::<Result<Vec<f64>, _>>()?,
            ),
            (None, Some(step)) => Some((0..poses.len()).map(|k| home + k as f64 * step).collect()),
            (None, None) => None,
        };
        sweeps.push(JointSweep {
            joint,
            poses,
            angles_deg,
        });
    }
    let measurements = to_measurements(recording, &segmentation, &sweeps, source);
    Ok(TakeMeasurements {
        segmentation,
        sweeps,
        notes,
        measurements,
    })
}

fn to_measurements(
    recording: &Recording,
    segmentation: &Segmentation,
    sweeps: &[JointSweep],
    source: &Path,
) -> Measurements {
    let mut joints: Vec<JointMeasurements> = sweeps
        .iter()
        .map(|sweep| JointMeasurements {
            joint: sweep.joint,
            poses: sweep
                .poses
                .iter()
                .enumerate()
                .map(|(k, &index)| {
                    let still = &segmentation.poses[index];
                    Pose {
                        pose: k as u32,
                        commanded_deg: sweep.angles_deg.as_ref().map(|a| a[k]),
                        markers: (0..recording.labels.len())
                            .map(|marker| {
                                still.positions[marker].map(|position| MarkerObservation {
                                    position,
                                    samples: still.seen[marker],
                                    effective_samples: still.effective_samples(marker),
                                    spread_mm: still.covariance_mm2[marker].trace().max(0.0).sqrt(),
                                    sample_covariance_mm2: still.frame_covariance_mm2(marker),
                                    covariance_dof: (still.effective_samples(marker) - 1.0)
                                        .max(0.0),
                                })
                            })
                            .collect(),
                        missing_samples: still.frames.len() * recording.labels.len()
                            - still.seen.iter().sum::<usize>(),
                        first_line: 0,
                    }
                })
                .collect(),
        })
        .collect();
    joints.sort_by_key(|joint| joint.joint);
    Measurements {
        source: source.to_path_buf(),
        marker_names: recording.labels.clone(),
        joints,
        rows: recording.frames() as u64,
    }
}

/// The summary table: still poses (times, frames, markers, effective samples, what each was
/// used for), the sweeps, what was dropped and why.
pub fn summary(recording: &Recording, take: &TakeMeasurements) -> String {
    let segmentation = &take.segmentation;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{} still poses in {} frames ({:.1} s); noise {:.3} mm per coordinate (robust, from the stillest blocks)",
        segmentation.poses.len(),
        recording.frames(),
        recording.frames() as f64 / recording.rate_hz,
        segmentation.sigma_mm
    );
    let mut used: Vec<Vec<String>> = vec![Vec::new(); segmentation.poses.len()];
    for sweep in &take.sweeps {
        for (k, &pose) in sweep.poses.iter().enumerate() {
            used[pose].push(format!("joint {} pose {k}", sweep.joint));
        }
    }
    let _ = writeln!(
        out,
        "  pose   start s     end s  frames  markers  tau frames  n_eff  used as"
    );
    for (index, pose) in segmentation.poses.iter().enumerate() {
        let used = if used[index].is_empty() {
            "not used".to_owned()
        } else {
            used[index].join(", ")
        };
        let n_eff = pose.frames.len() as f64 / pose.correlation_frames;
        let _ = writeln!(
            out,
            "  {:>4}  {:>8.3}  {:>8.3}  {:>6}  {:>3}/{:<3}  {:>10.1}  {:>5.0}  {used}",
            index + 1,
            recording.time_s(pose.frames.start),
            recording.time_s(pose.frames.end - 1),
            pose.frames.len(),
            pose.markers_seen(),
            recording.labels.len(),
            pose.correlation_frames,
            n_eff
        );
    }
    for sweep in &take.sweeps {
        let angles = match &sweep.angles_deg {
            Some(angles) => format!(
                "commanded {} deg",
                angles
                    .iter()
                    .map(|a| format!("{a}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            None => "no commanded angles".to_owned(),
        };
        let _ = writeln!(
            out,
            "joint {}: still poses {} ({angles})",
            sweep.joint,
            sweep
                .poses
                .iter()
                .map(|p| (p + 1).to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    for note in &take.notes {
        let _ = writeln!(out, "note: {note}");
    }
    let dropped: usize = segmentation.dropped.iter().map(|d| d.frames.len()).sum();
    let _ = writeln!(out, "dropped {dropped} frames:");
    for d in &segmentation.dropped {
        let _ = writeln!(
            out,
            "  {} ({} frames): {}",
            span(recording, &d.frames),
            d.frames.len(),
            d.reason
        );
    }
    out
}
