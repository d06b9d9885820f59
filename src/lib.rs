//! axiscal: calibrates the joint axes of robot arms from 3D marker measurements.
//!
//! Data flows one way, and the modules are its stages:
//!
//! - [`io`]: measurements in (the measurement CSV, marker sets), files out atomically;
//! - [`acquire`]: a file in (a recording, a point list, a measurement file), measurements out;
//! - [`solver`]: the numeric core, marker measurements to joint axes with uncertainties;
//! - [`robot`]: URDF models, the one forward kinematics, DH geometry, the base fit, URDF out;
//! - [`calibration`]: the solve job and its report;
//! - [`experiment`]: the paper's protocol, the simulator, Monte Carlo, study, plan and demo;
//! - [`present`]: every text, table, HTML page and plot people read, from the results above;
//! - [`figure`]: the scene of a figure, built from a report (no GPU);
//! - [`render`]: wgpu drawing a scene into pixels;
//! - [`viewer`]: a window on the renderer.
//!
//! [`geometry`] is the line and rotation maths every stage shares; [`limits`] holds every
//! documented bound on what an input may ask for. The numeric core (`io`,
//! `solver`, `robot`, `calibration`, `experiment`) builds without the `render`, `viewer` and
//! `plots` features, and knows nothing of rendering or of the command line.

pub mod acquire;
pub mod assets;
pub mod calibration;
pub mod experiment;
#[cfg(feature = "render")]
pub mod figure;
pub mod geometry;
pub mod io;
pub mod limits;
pub mod present;
#[cfg(feature = "render")]
pub mod render;
pub mod robot;
pub mod solver;
#[cfg(feature = "viewer")]
pub mod viewer;

/// A closed set of named choices (estimators, layers, camera presets, study factors), so that
/// reports, scripts and the command line spell them alike.
pub trait Choice: Copy + 'static {
    /// Every choice, in the order they are listed.
    const ALL: &'static [Self];
    /// The name it is written as.
    fn name(self) -> &'static str;
    /// What it is, in a line.
    fn description(self) -> &'static str;
    /// The choice of this name.
    fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|c| c.name() == name)
    }
}
