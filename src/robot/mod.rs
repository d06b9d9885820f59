//! The robot: nominal models from URDF, the one forward kinematics for URDF and DH robots,
//! Denavit-Hartenberg geometry from measured axes, the fit of the robot base into the
//! measurement frame, and the calibrated URDF (and its kinematics YAML) out. xacro templates
//! come in expanded.

pub mod aid810;
mod base_fit;
mod chain;
pub mod dh;
mod export;
mod packages;
mod registration;
mod urdf;
mod urdf_text;
mod xacro;
mod yaml;

pub use crate::io::measurements::JointKind;
pub use base_fit::{FrameFit, TILT_SCALE_MM, fit_base_to_measurement};
pub use chain::{Chain, ChainJoint, JointCount, JointKinds, LinkPoses};
pub use export::{calibrated_robot, calibrated_urdf_text, exported_robot};
pub use packages::PackageFinder;
pub use registration::{Registration, register_point};
pub use urdf::{
    RobotModel, load_model, load_model_or_bundled, load_urdf, parse_urdf, pose_to_isometry,
};
pub use xacro::{XacroInputs, expand_xacro, is_xacro};
pub use yaml::{YamlStyle, kinematics_yaml, ur_hash};

use crate::io::InputError;

/// Why a robot could not be read, placed or written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RobotError {
    /// The description itself is wrong.
    #[error(transparent)]
    Input(#[from] InputError),
    #[error("{model} has no link '{link}'")]
    UnknownLink { link: String, model: String },
    #[error(
        "joint {joint}: the measured axis points {angle_deg:.1} deg away from the nominal one; \
         a calibration moves an axis by a few degrees, so the data or the joint numbering is wrong \
         (check the sign of angle_deg and that joint numbers count the model's revolute and prismatic joints from the base)"
    )]
    Reversed { joint: u32, angle_deg: f64 },
    #[error(
        "joint {joint} of the measurements is not a revolute or prismatic joint of the model's chain"
    )]
    UnknownJoint { joint: u32 },
    #[error(transparent)]
    JointCount(#[from] JointCount),
    #[error("cannot register the model to the measured points: {message}")]
    Registration { message: String },
    #[error("cannot write the calibrated URDF: {message}")]
    Write { message: String },
    #[error("cannot write the kinematics YAML (--export-yaml): {message}")]
    Yaml { message: String },
    #[error(
        "the fit of the robot base into the measurement frame did not converge in {iterations} Gauss-Newton iterations \
         (limits::MAX_FRAME_FIT_ITERATIONS): the measured axes fit no rigid placement of the model's axes; \
         check --home-deg (the configuration the axes were measured at) and that the model is the measured robot"
    )]
    BaseFitNotConverged { iterations: usize },
}
