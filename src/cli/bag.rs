//! ROS 2 bags in `import` and `solve`: which topics hold the joint states and the
//! measurements, and the bag as a take (the library's [`BagTake`]) whose still poses become
//! a measurement file, or a tracked body's pose file.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Result;
#[cfg(feature = "rosbag")]
use axiscal::io::rosbag::BagTake;
use clap::Args;

use axiscal::acquire::TakeOptions;

/// Which topics of a ROS 2 bag are read: shared by `import` and `solve`.
#[derive(Args)]
#[cfg_attr(not(feature = "rosbag"), allow(dead_code))]
pub struct BagTopicArgs {
    /// A ROS 2 bag's sensor_msgs/msg/JointState topic.
    #[arg(long, value_name = "TOPIC", default_value = "/joint_states")]
    joint_topic: String,
    /// A bag's marker topics: geometry_msgs/msg/PointStamped (one marker per topic, or per
    /// frame_id), mocap4r2_msgs/msg/Markers or visualization_msgs/msg/MarkerArray.
    #[arg(long, value_name = "TOPIC", num_args = 1.., conflicts_with_all = ["pose_topic", "tf_child"])]
    marker_topic: Vec<String>,
    /// A bag's tracked body: a geometry_msgs/msg/PoseStamped or TransformStamped topic.
    #[arg(long, value_name = "TOPIC", conflicts_with = "tf_child")]
    pose_topic: Option<String>,
    /// A bag's tracked body as the child frame FRAME of the transforms on /tf.
    #[arg(long, value_name = "FRAME")]
    tf_child: Option<String>,
}

/// `import BAG`'s own options.
#[derive(Args)]
#[cfg_attr(not(feature = "rosbag"), allow(dead_code))]
pub struct BagImportArgs {
    #[command(flatten)]
    topics: BagTopicArgs,
    /// A ROS 2 bag's robot (URDF): its joints matched to the joint states by name, joint 1
    /// first. Without it, the joint states' own order.
    #[arg(long, value_name = "FILE.urdf")]
    model: Option<PathBuf>,
}

#[cfg(feature = "rosbag")]
mod read {
    use std::path::Path;

    use anyhow::{Context, Result, bail};
    use axiscal::acquire::{
        GroupOptions, StillOptions, TakeMeasurements, TakeProtocol, segment, summary,
        take_measurements,
    };
    use axiscal::io::recordings::Limits;
    use axiscal::io::rosbag::{Bag, BagTake, BagTakeOptions, Measured, PoseRow, pose_file_csv};
    use axiscal::robot::{XacroInputs, load_model};

    use super::BagTopicArgs;
    use crate::cli::console;

    /// A still pose's joints agree when none changes by more than this, degrees ...
    const STILL_JOINT_DEG: f64 = 0.05;
    /// ... and none reports a velocity above this, degrees per second.
    const STILL_JOINT_DEG_S: f64 = 0.5;

    /// The bag as a take, its notes printed.
    pub fn take(
        path: &Path,
        topics: &BagTopicArgs,
        model: Option<&Path>,
        xacro: &XacroInputs,
        min_still_s: f64,
    ) -> Result<BagTake> {
        let measured = match (&topics.pose_topic, &topics.tf_child) {
            (Some(topic), _) => Measured::Pose(topic.clone()),
            (None, Some(frame)) => Measured::TfChild(frame.clone()),
            (None, None) if topics.marker_topic.is_empty() => bail!(
                "{}: say which topics hold the measurements: --marker-topic T ..., --pose-topic T or --tf-child FRAME (import BAG --list shows the bag's topics)",
                path.display()
            ),
            (None, None) => Measured::Markers(topics.marker_topic.clone()),
        };
        let joint_names = match model {
            Some(model) => Some(
                load_model(model, xacro)?
                    .chain
                    .joints()
                    .iter()
                    .map(|joint| joint.name.clone())
                    .collect(),
            ),
            None => None,
        };
        let options = BagTakeOptions {
            joint_topic: topics.joint_topic.clone(),
            measured,
            joint_names,
            max_gap_s: min_still_s,
            limits: Limits::default(),
        };
        let take = BagTake::read(&Bag::open(path)?, &options)?;
        let recording = &take.recording;
        say!(
            "{}: {}, {} frames of {} points; {} joints",
            path.display(),
            recording.format,
            recording.frames(),
            recording.labels.len(),
            take.joint_names.len()
        );
        for note in &take.notes {
            say!("note: {note}");
        }
        Ok(take)
    }

    /// The take's still poses as measurements, as for any recording with a joint log; the
    /// still poses where the joint states say the robot moved are listed as warnings.
    pub fn measure(
        path: &Path,
        take: &BagTake,
        still: &StillOptions,
        grouping: &GroupOptions,
        protocol: &TakeProtocol,
    ) -> Result<TakeMeasurements> {
        let measured = take_measurements(
            &take.recording,
            path,
            still,
            grouping,
            protocol,
            Some(&take.joint_log),
        )
        .with_context(|| {
            format!(
                "{}: the take does not fit (--protocol, --min-still-s, --k-sigma and --axis-tol-deg set what is expected)",
                path.display()
            )
        })?;
        console::print_text(&summary(&take.recording, &measured));
        warn_joint_motion(take, &stills(take, &measured.segmentation));
        Ok(measured)
    }

    fn stills(take: &BagTake, segmentation: &axiscal::acquire::Segmentation) -> Vec<(f64, f64)> {
        segmentation
            .poses
            .iter()
            .map(|pose| {
                (
                    take.recording.time_s(pose.frames.start),
                    take.recording.time_s(pose.frames.end - 1),
                )
            })
            .collect()
    }

    fn warn_joint_motion(take: &BagTake, stills: &[(f64, f64)]) {
        for disagreement in take.joint_motion_during(stills, STILL_JOINT_DEG, STILL_JOINT_DEG_S) {
            tell!("warning: {disagreement}");
        }
    }

    /// A tracked body's pose file: each still pose's samples with its joint angles; sweeps
    /// where the poses group into joints, else general configurations.
    pub fn pose_file(
        path: &Path,
        take: &BagTake,
        still: &StillOptions,
        grouping: &GroupOptions,
        protocol: &TakeProtocol,
    ) -> Result<String> {
        let Some((body, poses)) = &take.body else {
            bail!("{}: no tracked body read", path.display());
        };
        let recording = &take.recording;
        let (segmentation, sweeps) = match take_measurements(
            recording,
            path,
            still,
            grouping,
            protocol,
            Some(&take.joint_log),
        ) {
            Ok(measured) => {
                console::print_text(&summary(recording, &measured));
                let sweeps = measured
                    .sweeps
                    .iter()
                    .flat_map(|s| {
                        s.poses
                            .iter()
                            .enumerate()
                            .map(move |(k, &index)| (Some(s.joint), k as u32, index))
                    })
                    .collect::<Vec<_>>();
                (measured.segmentation, sweeps)
            }
            Err(error) => {
                say!(
                    "note: the still poses do not group into one sweep per joint ({error}); written as general configurations"
                );
                let segmentation = segment(recording, still);
                let all = (0..segmentation.poses.len())
                    .map(|index| (None, index as u32, index))
                    .collect();
                (segmentation, all)
            }
        };
        warn_joint_motion(take, &stills(take, &segmentation));
        let mut rows = Vec::new();
        for (joint, pose, index) in sweeps {
            let frames = segmentation.poses[index].frames.clone();
            let (t0, t1) = (
                recording.time_s(frames.start),
                recording.time_s(frames.end - 1),
            );
            let angles_deg = take.joint_log.angles_during(t0, t1).with_context(|| {
                let (first, last) = take.joint_log.time_span_s();
                format!(
                    "{}: still pose {} ({t0:.2}-{t1:.2} s): the joint states cover {first:.2}-{last:.2} s only",
                    path.display(),
                    index + 1
                )
            })?;
            for (sample, body) in frames.filter_map(|frame| poses[frame]).enumerate() {
                rows.push(PoseRow {
                    joint,
                    pose,
                    sample: sample as u32,
                    angles_deg: angles_deg.clone(),
                    body,
                });
            }
        }
        let comment = format!(
            "Imported by axiscal {} from the ROS 2 bag {} ({}).\nEach row is one sample of a still pose: the body's position (mm) and orientation (unit quaternion, w >= 0) in the tracker's frame.",
            env!("CARGO_PKG_VERSION"),
            path.display(),
            recording.format
        );
        Ok(pose_file_csv(body, take.joint_names.len(), &rows, &comment))
    }
}

/// `import BAG`: the measurement file of its markers, or the pose file of its tracked body.
#[cfg(feature = "rosbag")]
pub fn import(
    path: &Path,
    output: &Path,
    force: bool,
    bag: &BagImportArgs,
    take: &TakeOptions,
) -> Result<ExitCode> {
    use axiscal::io::measurements::measurements_csv;

    let (still, grouping, protocol) = bag_options(take)?;
    let xacro = axiscal::robot::XacroInputs::default();
    let read = read::take(
        path,
        &bag.topics,
        bag.model.as_deref(),
        &xacro,
        still.min_still_s,
    )?;
    let text = if read.body.is_some() {
        read::pose_file(path, &read, &still, &grouping, &protocol)?
    } else {
        let measured = read::measure(path, &read, &still, &grouping, &protocol)?;
        let comment = format!(
            "Imported by axiscal {} from the ROS 2 bag {} ({}).\nEach row is a still pose's mean; effective_samples is how many independent samples it is worth.",
            env!("CARGO_PKG_VERSION"),
            path.display(),
            read.recording.format
        );
        measurements_csv(&measured.measurements, &comment)
    };
    super::outputs::write(output, text.as_bytes(), force)?;
    say!("wrote {}", super::outputs::named(output));
    Ok(ExitCode::SUCCESS)
}

/// `solve BAG`: its still poses as measurements, in memory (a tracked body's as its four
/// virtual points).
#[cfg(feature = "rosbag")]
pub fn measurements(
    path: &Path,
    topics: &BagTopicArgs,
    model: Option<&Path>,
    xacro: &axiscal::robot::XacroInputs,
    take: &TakeOptions,
) -> Result<axiscal::io::measurements::Measurements> {
    let (still, grouping, protocol) = bag_options(take)?;
    let read: BagTake = read::take(path, topics, model, xacro, still.min_still_s)?;
    Ok(read::measure(path, &read, &still, &grouping, &protocol)?.measurements)
}

#[cfg(not(feature = "rosbag"))]
pub fn import(
    path: &Path,
    _output: &Path,
    _force: bool,
    _bag: &BagImportArgs,
    _take: &TakeOptions,
) -> Result<ExitCode> {
    anyhow::bail!(
        "{}: this axiscal was built without ROS 2 bags (cargo feature rosbag)",
        path.display()
    )
}

#[cfg(not(feature = "rosbag"))]
pub fn measurements(
    path: &Path,
    _topics: &BagTopicArgs,
    _model: Option<&Path>,
    _xacro: &axiscal::robot::XacroInputs,
    _take: &TakeOptions,
) -> Result<axiscal::io::measurements::Measurements> {
    anyhow::bail!(
        "{}: this axiscal was built without ROS 2 bags (cargo feature rosbag)",
        path.display()
    )
}

/// The take's still-pose, grouping and protocol options for a bag, whose joint states give
/// the angles: a joint log or a point list's options are refused.
#[cfg(feature = "rosbag")]
fn bag_options(
    take: &TakeOptions,
) -> Result<(
    axiscal::acquire::StillOptions,
    axiscal::acquire::GroupOptions,
    axiscal::acquire::TakeProtocol,
)> {
    if take.for_point_list() || take.joint_log.is_some() {
        anyhow::bail!(
            "--joint-log, --naming, --name-table and --units are not for ROS 2 bags: the bag's joint states give the angles"
        );
    }
    let protocol = take.protocol.clone().unwrap_or_default();
    Ok((take.still, take.grouping, protocol))
}
