//! The numeric core: marker measurements in, joint axes out (nalgebra, f64, no GPU types).

pub mod checks;
pub mod lsq;
pub mod per_pose;
pub mod polar;
pub mod rotation;

use nalgebra::{Matrix3, Vector3};

pub use per_pose::{RotationEstimator, solve_per_pose};

/// Acceptance thresholds of the solver; the defaults are the paper's where it gives one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveOptions {
    /// Largest accepted entry of E = U - I (the paper accepted 1%).
    pub max_polar_error: f64,
    /// Poses that turn less than this (degrees) from the reference define no axis.
    pub min_rotation_deg: f64,
    /// Largest accepted condition number of the centred marker cloud (near-planar markers).
    pub max_condition: f64,
    /// A distance between two markers that changes by more than this many noise standard
    /// deviations across poses marks a swapped or moved marker.
    pub rigidity_sigmas: f64,
}

impl Default for SolveOptions {
    fn default() -> Self {
        SolveOptions {
            max_polar_error: 0.01,
            min_rotation_deg: 1.0,
            max_condition: 20.0,
            rigidity_sigmas: 8.0,
        }
    }
}

/// The fit of one pose against the reference pose.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseFit {
    pub pose: u32,
    /// Measured rotation from the reference, degrees, signed about the joint's axis direction.
    pub angle_deg: f64,
    /// Commanded rotation from the reference pose (angle_deg of this pose minus pose 0's).
    pub commanded_deg: Option<f64>,
    /// Largest entry of E = U - I from the polar decomposition (the paper's method only).
    pub polar_error: Option<f64>,
    /// RMS distance between the measured centred markers and the rotated reference ones, mm.
    pub rms_residual_mm: f64,
    /// Markers in common with the reference pose.
    pub markers: usize,
    /// The orthogonal factor O_k: the filtered rotation from the reference.
    pub rotation: Matrix3<f64>,
    /// This pose's axis estimate e_k, oriented by the commanded motion.
    pub axis: Vector3<f64>,
    /// Centroid of the common markers in the reference pose (c) and in this pose (c'_k), mm.
    pub reference_centroid: Vector3<f64>,
    pub centroid: Vector3<f64>,
}

/// A pose left out of the fit, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct RejectedPose {
    pub pose: u32,
    pub reason: String,
}

/// How the raw samples of one joint looked.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleSummary {
    pub min_samples: usize,
    pub max_samples: usize,
    /// RMS over markers and poses of each marker's sample spread, mm.
    pub rms_spread_mm: f64,
    /// Samples left out because their coordinates were empty or NaN.
    pub missing_samples: usize,
}

/// One calibrated joint axis.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisEstimate {
    pub joint: u32,
    /// Unit direction, a positive commanded step turning right-handed about it.
    pub direction: Vector3<f64>,
    /// The point of the axis nearest the measurement frame's origin, mm.
    pub point: Vector3<f64>,
    pub poses: Vec<PoseFit>,
    pub rejected: Vec<RejectedPose>,
    /// Markers seen in the reference pose.
    pub reference_markers: usize,
    /// Condition number of the centred reference marker cloud (1 for an isotropic cloud).
    pub condition: f64,
    /// Singular values of the centred reference cloud, largest first, mm.
    pub singular_values: [f64; 3],
    /// Robust noise level of inter-marker distances across poses, mm.
    pub distance_noise_mm: f64,
    pub samples: SampleSummary,
}

/// A joint that cannot be calibrated from its data.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("joint {joint}: {message}\n  hint: {hint}")]
pub struct JointError {
    pub joint: u32,
    pub message: String,
    pub hint: String,
}
