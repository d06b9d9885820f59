//! Why a figure cannot be made: its files, its pose, its camera.

use std::path::PathBuf;

use crate::io::InputError;

/// Why a figure's files could not be loaded, or its camera cannot draw it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FigureError {
    #[error(transparent)]
    Input(#[from] InputError),
    #[error(
        "{} is a folder without a report.json: name a report from `axiscal solve -o`, or a folder `axiscal demo` wrote",
        path.display()
    )]
    FolderWithoutReport { path: PathBuf },
    #[error(transparent)]
    JointCount(#[from] crate::robot::JointCount),
    #[error(
        "pose {pose} is not in the figure: {}",
        match poses {
            0 => "it has no measured poses (no measurements)".to_string(),
            1 => "its measurements have pose 0 only".to_string(),
            _ => format!("its measurements have poses 0 to {}", poses - 1),
        }
    )]
    NoSuchPose {
        pose: usize,
        /// How many poses the figure has (0 to `poses - 1`).
        poses: usize,
    },
    #[error("the camera's eye is at its target ({}, {}, {}): it looks in no direction", point[0], point[1], point[2])]
    CameraAtTarget { point: [f32; 3] },
    #[error(
        "the camera is not finite (eye {eye:?}, target {target:?}, field of view {fov_y_deg} deg): nothing can be drawn from it"
    )]
    CameraNotFinite {
        eye: [f32; 3],
        target: [f32; 3],
        fov_y_deg: f32,
    },
}
