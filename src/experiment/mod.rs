//! Experiments with a known truth, before and instead of a real measurement: the paper's
//! protocol and defaults, the simulator and its validation poses, Monte Carlo trials and the
//! study built on them, the Cramer-Rao plan of an experiment, the demo, and a continuous take
//! simulated as a motion-capture system records it.

pub mod demo;
pub mod montecarlo;
pub mod paper;
pub mod plan;
pub mod simulate;
pub mod simulation;
pub mod study;
pub mod take;
pub mod validation_poses;

use crate::calibration::CalibrationError;
use crate::io::InputError;

/// Why an experiment could not be set up or its results written.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    #[error(transparent)]
    Input(#[from] InputError),
    #[error(transparent)]
    Calibration(#[from] CalibrationError),
    #[error("{robot} has no link '{link}' to mount the markers on")]
    NoMount { link: String, robot: String },
    #[error("joint {joint} is not a revolute joint of {robot} (it has {joints})")]
    NoJoint {
        joint: u32,
        robot: String,
        joints: usize,
    },
    #[error(
        "link '{link}' does not move when joint {joint} turns: mount the markers beyond every joint to calibrate"
    )]
    MountDoesNotMove { link: String, joint: u32 },
    #[error(
        "joint {joint}: the axis is not observable with '{markers}' (markers on the axis or on one line with it)"
    )]
    Unobservable { joint: u32, markers: String },
    #[error("cannot encode a result: {0}")]
    Json(#[from] serde_json::Error),
    #[error("cannot write a CSV row: {0}")]
    Csv(#[from] csv::Error),
    #[error(transparent)]
    Validation(#[from] crate::calibration::accuracy::ValidationError),
    /// Home angles that are not one per joint of the robot.
    #[error(transparent)]
    JointCount(#[from] crate::robot::JointCount),
    #[error("joint {joint} does not exist: the robot has joints 1 to {available}")]
    JointOutOfRange { joint: u32, available: usize },
    #[error(
        "the {what} file would have {rows} rows, more than the limit of {}: use fewer samples, steps, configurations or repeats",
        crate::limits::MAX_SIMULATED_ROWS
    )]
    TooManyRows { what: &'static str, rows: u64 },
    /// More validation poses (configurations times repeats) than a validation file may have.
    #[error(
        "{count} validation configurations measured {repeats} times each are more poses than a validation file may have ({})",
        crate::limits::MAX_POSES
    )]
    TooManyValidationPoses { count: usize, repeats: usize },
    /// A take longer than `import` reads (its reader's limits).
    #[error(
        "the take would have {frames:.0} frames of {markers} markers, more than a take may have ({} frames, {} points in all)",
        crate::io::recordings::Limits::default().max_frames,
        crate::io::recordings::Limits::default().max_total_points
    )]
    TakeTooLong { frames: f64, markers: u64 },
    /// A camera whose noise is not isotropic, for a take (whose noise is).
    #[error("a take's noise is isotropic: a camera whose noise is not makes measurement files")]
    AnisotropicTake,
    #[error("{}: a take is written as C3D or TRC; name the output TAKE.c3d or TAKE.trc", path.display())]
    TakeExtension { path: std::path::PathBuf },
}
