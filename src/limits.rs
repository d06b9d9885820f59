//! Every documented limit on what an input may ask for, in one place: the checks where a file
//! or a flag enters use these constants, their messages give the limit, and the README's
//! Limits table lists each one (`tests/hardening_bounds.rs` checks that it does).
//!
//! A limit is far above any real calibration and far below what would exhaust memory, run
//! for days or lose the digits the maths needs; past it the input is refused with exit code 1
//! before anything is allocated.

/// Joints are numbered 1 to this from the base: no arm has more, and joint-indexed tables stay
/// small.
pub const MAX_JOINTS: usize = 64;
/// Angles (commanded, home, steps, base orientation) beyond ten turns are not degrees.
pub const MAX_ANGLE_DEG: f64 = 3600.0;
/// Poses in one measurement file, all joints together (the paper measured 28).
pub const MAX_POSES: usize = 10_000;
/// Distinct marker names in one measurement file (a bracket has 3 to 20).
pub const MAX_MARKERS: usize = 1_000;
/// Poses times markers in one measurement file: every pose holds a slot for every marker, so
/// this bounds that table (about 130 MB at this size).
pub const MAX_POSE_MARKERS: usize = 1_000_000;
/// Coordinates, positions and lengths, mm, in files and flags: a millimetre grid 2000 km
/// across still keeps 1e-7 mm of resolution in f64, and squared distances stay finite.
pub const MAX_COORDINATE_MM: f64 = 1e9;
/// Camera noise (a sigma), mm: beyond a metre the markers are not measured at all.
pub const MAX_NOISE_MM: f64 = 1_000.0;
/// Samples per marker per pose (`--samples`).
pub const MAX_SAMPLES: usize = 100_000;
/// The independent samples one row's mean may be worth (`effective_samples`): as many as the
/// frames a recording may hold (a day at 1 kHz), which is what a still pose of a take can
/// reach (its frames seen over the noise's correlation time, at least 1). The solver weighs
/// every observation by it (its information is the per-sample one times it) and pools
/// `--noise from-samples` over it less one: bounded, a file's weights stay within 16 orders
/// of magnitude of each other and their sums finite.
pub const MAX_EFFECTIVE_SAMPLES: f64 = 1e8;
/// Steps per joint of a protocol (`--steps`).
pub const MAX_STEPS: usize = 1_000;
/// Rows a simulated measurement or validation file may have (joints x poses x markers x
/// samples, or configurations x repeats x markers x samples): about 600 MB of text.
pub const MAX_SIMULATED_ROWS: u64 = 10_000_000;
/// Trials per level of a study (`--trials`): 100 take under a second, this about 15 minutes.
pub const MAX_TRIALS: u64 = 100_000;
/// Decimals written per coordinate (`--decimals`): f64 holds 15 to 17 significant digits.
pub const MAX_DECIMALS: usize = 12;
/// Nesting of XML elements in a URDF, xacro or COLLADA file: real ones nest under 20, and the
/// parsers recurse per level (the stack would overflow near 10,000).
pub const MAX_XML_DEPTH: usize = 256;
/// Pixels of a rendered image: its GPU targets (4x multisampled colour and depth, the resolved
/// image and its readback) take 40 bytes a pixel, 1.6 GB at this size (8K UHD fits). The
/// adapter's largest texture side bounds each side too.
pub const MAX_IMAGE_PIXELS: u64 = 40_000_000;
/// Iterations of a Gauss-Newton or SVD loop before it is reported as not converging.
pub const MAX_ITERATIONS: usize = 200;
/// Levenberg-Marquardt iterations of one maximum-likelihood fit (`--method ml`) with fixed
/// weights: fits of real data converge in 5 to 20, so one still moving at this bound is
/// reported as not converging instead of answering with its last iterate.
pub const MAX_ML_ITERATIONS: usize = 200;
/// Reweighting rounds of a robust maximum-likelihood fit (`--robust`). Reweighting converges
/// linearly: a 20 mm outlier among 0.03 mm residuals shrinks the weights' change by 0.75 a
/// round, and settles (below 1e-6) in 30 to 60 rounds; this bound allows a rate of 0.93.
pub const MAX_ROBUST_ROUNDS: usize = 200;
/// Rounds of the whole-chain fit (`--method chain`) that estimate the noise covariance from
/// the residuals and refit under it: the estimate settles (below 1e-6) in 3 to 6.
pub const MAX_NOISE_ROUNDS: usize = 20;
/// Gauss-Newton iterations of the base fit (`base_to_measurement`, and `compare --align`'s
/// frame fit): from their closed-form starts they converge in 2 to 5.
pub const MAX_FRAME_FIT_ITERATIONS: usize = 50;
/// Newton iterations of Higham's polar decomposition (`--method paper`): every 3 x 3 matrix of
/// condition below 1e16 converges in about 10.
pub const MAX_POLAR_ITERATIONS: usize = 100;
/// The largest input file a reader takes in, bytes: 1 GiB. A regular file's size is checked
/// before anything is read; a device or pipe (`/dev/zero`, `<(...)`) is read up to one byte
/// past the limit and refused there, so no input can make a reader run out of memory or
/// read forever. A 10-minute 240 Hz take of 20 markers is 50 MB as C3D, 150 MB as TRC.
pub const MAX_FILE_BYTES: u64 = 1 << 30;

/// The longest line a text reader takes, bytes: 1 MiB, 30 times what a TRC line of 10,000
/// markers needs. A longer line ends the file with an error at its line number.
pub const MAX_LINE_BYTES: usize = 1 << 20;
