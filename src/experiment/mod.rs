//! Experiments with a known truth, before and instead of a real measurement: the paper's
//! protocol and defaults, the simulator and its validation poses, Monte Carlo trials and the
//! study built on them, the Cramer-Rao plan of an experiment, the demo, and
//! a recorded take turned into measurements.

pub mod demo;
pub mod montecarlo;
pub mod paper;
pub mod plan;
pub mod simulate;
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
    /// A recording that does not fit the protocol: which part, what it holds, what was expected.
    #[error("{part} of the recording: {problem}; expected {expected}")]
    Take {
        part: String,
        problem: String,
        expected: String,
    },
    #[error(transparent)]
    Validation(#[from] crate::calibration::accuracy::ValidationError),
}
