//! The paper's experiment, in one place: the protocol its wrist calibration followed, its
//! camera, the T-bracket, and where the robot stood in the measurement frame. Every default
//! of `simulate`, `plan`, `study` and `demo` comes from here.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use super::simulate::{Noise, Protocol};

/// The wrist joints the paper calibrated, one at a time.
pub const JOINTS: [u32; 4] = [3, 4, 5, 6];
/// The home configuration the wrist joints turned from (deg, joint 1 first).
pub const HOME_DEG: [f64; 6] = [0.0, 0.0, 0.0, 0.0, 30.0, 0.0];
/// Steps per joint, and the size of each.
pub const STEPS: usize = 6;
pub const STEP_DEG: f64 = 10.0;
/// The camera's noise per coordinate per sample, mm.
pub const SIGMA_MM: f64 = 0.3;
/// Samples the paper averaged per marker per pose.
pub const SAMPLES: usize = 50;
/// The bundled marker set of the paper's bent T-bracket.
pub const BRACKET: &str = "t-bracket";
/// docs/method.md's Monte Carlo of the estimators measures one sample per pose.
pub const MONTE_CARLO_SAMPLES: usize = 1;

/// The paper's protocol: wrist joints 3-6, six steps of 10 degrees from home.
pub fn protocol() -> Protocol {
    Protocol {
        joints: JOINTS.to_vec(),
        home_deg: HOME_DEG.to_vec(),
        steps: STEPS,
        step_deg: STEP_DEG,
    }
}

/// The paper's camera with `samples` averaged per pose.
pub fn noise(samples: usize) -> Noise {
    Noise {
        sigma_mm: SIGMA_MM,
        samples,
    }
}

/// The paper's T-bracket (`models/markers/t_bracket.json`), in the flange frame, mm.
pub fn bracket() -> Vec<(String, Vector3<f64>)> {
    crate::io::markers::load_marker_set(BRACKET)
        .expect("the bundled T-bracket is valid (a test parses every bundled set)")
        .markers
}

/// Where the robot base sits in the measurement frame (the calibration cube's edges): the cube
/// corner 700 mm ahead of the base, 267 mm to its right and 1200 mm up, turned 15 deg about
/// the vertical.
pub fn base_to_measurement() -> Isometry3<f64> {
    let base_from_cube = Isometry3::from_parts(
        Translation3::new(700.0, -267.0, 1200.0),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 15f64.to_radians()),
    );
    base_from_cube.inverse()
}
