//! Measurements in, files out: the measurement CSV, marker sets, and atomic output. Every
//! reader reports a bad input as an [`InputError`] naming the file, the line and what to do.

mod error;
pub mod markers;
pub mod measurements;
pub mod output;

pub use error::{InputError, OutputError};
