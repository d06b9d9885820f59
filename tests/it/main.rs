//! The behaviour tests, one module per subject, in one test binary: linked once instead of
//! forty times, and sharing one lavapipe device and one demo calibration (`common`). A module
//! that needs a feature is compiled only with it; a test that runs the `axiscal` binary needs
//! the `cli` feature (the binary's own), so `--no-default-features` tests the numeric core
//! alone. `tests/fuzz/main.rs` is a binary of its own: it runs each reader in a child process.

mod common;

// The numeric core: solver, models, files and the experiments.
mod axis_pin;
mod bad_inputs;
mod chain;
mod chains;
mod compare;
mod datasets;
mod degenerate;
mod docs;
mod estimators;
mod export;
mod gains;
mod limits;
mod measurements;
mod ml;
mod model;
mod noise;
mod partial;
mod plan;
mod poses;
mod properties;
mod simulate;
mod statistics;
mod study;
mod validate;
mod validation_csv;
mod zero_offsets;

// The command line as a user runs it.
#[cfg(feature = "cli")]
mod cli;
#[cfg(feature = "cli")]
mod import;
#[cfg(feature = "cli")]
mod noise_cli;
#[cfg(feature = "cli")]
mod point_list;
#[cfg(feature = "cli")]
mod streams;
#[cfg(feature = "cli")]
mod take;

// Inputs read behind a feature.
#[cfg(feature = "rosbag")]
mod rosbag;
#[cfg(feature = "xacro")]
mod xacro;

// The renderer, in process.
#[cfg(feature = "render")]
mod goldens;
#[cfg(feature = "render")]
mod mesh_cache;
#[cfg(feature = "render")]
mod meshes;
#[cfg(feature = "render")]
mod published_meshes;
#[cfg(feature = "render")]
mod render;
#[cfg(feature = "render")]
mod shaders;

// The renderer through the command line.
#[cfg(all(feature = "render", feature = "cli"))]
mod render_check;
#[cfg(all(feature = "render", feature = "cli"))]
mod render_cli;
#[cfg(all(feature = "render", feature = "cli"))]
mod render_limits;

// The HTML report in a browser, and the viewer.
#[cfg(all(feature = "plots", feature = "cli"))]
mod report_html;
#[cfg(all(feature = "viewer", feature = "cli"))]
mod viewer;
#[cfg(feature = "viewer")]
mod viewer_controls;
