//! axiscal: calibrates the joint axes of robot arms from 3D marker measurements.
//!
//! Data flow one way: [`measurements`] -> [`solver`] -> [`dh`] -> [`report`]. The numeric core
//! (`measurements`, `solver`, `dh`, `kinematics`) uses nalgebra in f64 and knows nothing of
//! files' presentation or of rendering.

pub mod calibrate;
pub mod demo;
pub mod dh;
pub mod error;
pub mod export;
pub mod figure;
pub mod frame_fit;
pub mod kinematics;
pub mod markers;
pub mod measurements;
pub mod meshes;
pub mod model;
pub mod montecarlo;
pub mod output;
pub mod plan;
pub mod plot;
pub mod render;
pub mod report;
pub mod scene;
pub mod simulate;
pub mod solver;
pub mod sources;
pub mod study;
pub mod viewer;
