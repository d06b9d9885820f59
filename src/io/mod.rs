//! Measurements in, files out: the measurement CSV, marker sets, recordings of
//! motion-capture systems and laser trackers, ROS 2 bags, and atomic output. Every
//! reader reports a bad input as an [`InputError`] naming the file, the line and what to do.

mod error;
pub mod lines;
pub mod markers;
pub mod measurements;
pub mod output;
pub mod poses;
pub mod recordings;
#[cfg(feature = "rosbag")]
pub mod rosbag;
pub mod xml;

pub use error::{InputError, OutputError};
