//! The still poses of a continuous take. A still pose is a run of frames in which every
//! visible marker stays within k sigma of its own median over the run, for at least a minimum
//! time. Sigma is the camera noise, estimated robustly from the take's stillest blocks; a
//! threshold on frame-to-frame motion could not tell slow motion from rest (at 240 Hz a marker
//! 150 mm from an axis turning at 10 deg/s moves 0.1 mm a frame).

use nalgebra::{Matrix3, Vector3};

use crate::io::recordings::Recording;

/// How still poses are told from motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StillOptions {
    /// A frame belongs to a still run while every marker stays within this many sigmas of its
    /// median over the run (per coordinate).
    pub k_sigma: f64,
    /// Shorter runs are motion, seconds.
    pub min_still_s: f64,
}

impl Default for StillOptions {
    fn default() -> Self {
        Self {
            k_sigma: 6.0,
            min_still_s: 0.5,
        }
    }
}

/// The smallest noise the segmentation assumes, mm: a micrometre, below any camera, so that
/// noise-free or coarsely quantised data still segment.
const MIN_SIGMA_MM: f64 = 1e-3;

/// Which quantile of the blocks' noise scales is taken for the noise: the stillest quarter,
/// so that a take that moves most of the time is still read right.
const STILL_QUANTILE: f64 = 0.25;

/// A run's median is recomputed whenever the run doubles in length, from this many frames on:
/// the median follows the run at a cost of log(n) passes over it.
const FIRST_REFRESH_FRAMES: usize = 4;

/// One still period of the take.
#[derive(Debug, Clone, PartialEq)]
pub struct StillPose {
    /// Frame indices (0 for the take's first frame), the end excluded.
    pub frames: std::ops::Range<usize>,
    /// Each marker's mean position over the period, mm; `None` where it was never seen.
    pub positions: Vec<Option<Vector3<f64>>>,
    /// Each marker's frames seen.
    pub seen: Vec<usize>,
    /// Each marker's covariance about its mean over the frames, mm^2 (its trace is the RMS
    /// distance from the mean, squared).
    pub covariance_mm2: Vec<Matrix3<f64>>,
    /// The integrated autocorrelation time of the noise, frames (1 for independent frames): a
    /// mean of n frames is worth n / this independent samples.
    pub correlation_frames: f64,
}

impl StillPose {
    /// The covariance of one frame of marker `marker`, unbiased: correlated frames spread less
    /// about their mean than independent ones, by 1 - 1 / (effective samples).
    pub fn frame_covariance_mm2(&self, marker: usize) -> Matrix3<f64> {
        let effective = self.effective_samples(marker);
        if effective > 1.0 {
            self.covariance_mm2[marker] / (1.0 - 1.0 / effective)
        } else {
            Matrix3::zeros()
        }
    }

    /// How many independent samples the mean of marker `marker` is worth: from 1 to the
    /// frames it was seen in (the correlation time is at least a frame), so at most
    /// `Limits::max_frames`, whose default is [`crate::limits::MAX_EFFECTIVE_SAMPLES`], the
    /// bound a measurement file's `effective_samples` column is read with.
    pub fn effective_samples(&self, marker: usize) -> f64 {
        (self.seen[marker] as f64 / self.correlation_frames).max(1.0)
    }

    pub fn markers_seen(&self) -> usize {
        self.positions.iter().flatten().count()
    }
}

/// Frames that belong to no still pose, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct DroppedFrames {
    pub frames: std::ops::Range<usize>,
    pub reason: String,
}

/// The still poses of a take, in time order, and what was dropped between them.
#[derive(Debug, Clone, PartialEq)]
pub struct Segmentation {
    /// The camera noise per coordinate, mm, as estimated.
    pub sigma_mm: f64,
    pub poses: Vec<StillPose>,
    pub dropped: Vec<DroppedFrames>,
}

/// The marker positions of frame `index`.
fn frame(recording: &Recording, index: usize) -> &[[f64; 3]] {
    let markers = recording.labels.len();
    &recording.points[index * markers..(index + 1) * markers]
}

fn visible(point: &[f64; 3]) -> bool {
    point.iter().all(|c| c.is_finite())
}

fn median(values: &mut [f64]) -> f64 {
    let middle = values.len() / 2;
    let (_, upper, _) = values.select_nth_unstable_by(middle, f64::total_cmp);
    *upper
}

/// The camera noise per coordinate, mm. The take is cut into blocks of `block` frames; in
/// each, every marker's coordinate is fitted with a straight line over time (so that a steady
/// motion is not taken for noise), and the block's scale is the median over markers and
/// coordinates of 1.4826 times the median absolute residual (sigma for Gaussian noise). The
/// noise is the [`STILL_QUANTILE`] of the blocks' scales. `None` for a take without a full
/// block.
pub fn noise_sigma(recording: &Recording, block: usize) -> Option<f64> {
    let markers = recording.labels.len();
    let block = block.max(3);
    let mut scales = Vec::new();
    let mut samples: Vec<(f64, f64)> = Vec::with_capacity(block);
    let mut residuals = Vec::with_capacity(block);
    let mut block_scales = Vec::with_capacity(markers * 3);
    let full_blocks = recording.frames() / block;
    for start in (0..full_blocks).map(|b| b * block) {
        block_scales.clear();
        for marker in 0..markers {
            for axis in 0..3 {
                samples.clear();
                samples.extend((start..start + block).filter_map(|index| {
                    let point = frame(recording, index)[marker];
                    visible(&point).then(|| ((index - start) as f64, point[axis]))
                }));
                if samples.len() * 2 < block {
                    continue;
                }
                let n = samples.len() as f64;
                let (mean_t, mean_v) = samples
                    .iter()
                    .fold((0.0, 0.0), |(t, v), (ti, vi)| (t + ti / n, v + vi / n));
                let (mut stv, mut stt) = (0.0, 0.0);
                for (t, v) in &samples {
                    stv += (t - mean_t) * (v - mean_v);
                    stt += (t - mean_t) * (t - mean_t);
                }
                let slope = if stt > 0.0 { stv / stt } else { 0.0 };
                residuals.clear();
                residuals.extend(
                    samples
                        .iter()
                        .map(|(t, v)| (v - mean_v - slope * (t - mean_t)).abs()),
                );
                block_scales.push(1.4826 * median(&mut residuals));
            }
        }
        if !block_scales.is_empty() {
            scales.push(median(&mut block_scales));
        }
    }
    if scales.is_empty() {
        return None;
    }
    scales.sort_by(f64::total_cmp);
    let at = ((scales.len() - 1) as f64 * STILL_QUANTILE).round() as usize;
    Some(scales[at])
}

/// A run's median is taken from at most this many of its frames, spread evenly over it: for
/// Gaussian noise that median is within 0.08 sigma of the whole run's, at a fixed cost.
const MEDIAN_FRAMES: usize = 256;

/// Each marker's median over `frames` (at most [`MEDIAN_FRAMES`] of them), per coordinate;
/// `None` where it is never seen in those.
fn medians(recording: &Recording, frames: std::ops::Range<usize>) -> Vec<Option<[f64; 3]>> {
    let stride = frames.len().div_ceil(MEDIAN_FRAMES).max(1);
    let frames = frames.step_by(stride);
    let mut values = Vec::with_capacity(MEDIAN_FRAMES);
    (0..recording.labels.len())
        .map(|marker| {
            let mut centre = [0.0; 3];
            for (axis, value) in centre.iter_mut().enumerate() {
                values.clear();
                values.extend(
                    frames
                        .clone()
                        .map(|index| frame(recording, index)[marker])
                        .filter(visible)
                        .map(|point| point[axis]),
                );
                if values.is_empty() {
                    return None;
                }
                *value = median(&mut values);
            }
            Some(centre)
        })
        .collect()
}

/// How one frame compares with a run's reference positions.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Fit {
    /// No marker is visible: the frame says nothing about where the markers are.
    Unseen,
    /// Every visible marker that has a reference is within the threshold of it, and at least
    /// one has.
    Still,
    /// A visible marker is off its reference, or no visible marker has one to be compared
    /// with (it could be anywhere).
    Off,
}

/// How frame `index` compares with `reference` at `threshold`: only a frame in which a
/// marker is seen and found in place is still; one with none visible proves nothing.
fn fit(recording: &Recording, index: usize, reference: &[Option<[f64; 3]>], threshold: f64) -> Fit {
    let (mut seen, mut compared) = (false, false);
    for (point, centre) in frame(recording, index).iter().zip(reference) {
        if !visible(point) {
            continue;
        }
        seen = true;
        if let Some(centre) = centre {
            if (0..3).any(|axis| (point[axis] - centre[axis]).abs() > threshold) {
                return Fit::Off;
            }
            compared = true;
        }
    }
    match (seen, compared) {
        (false, _) => Fit::Unseen,
        (true, true) => Fit::Still,
        (true, false) => Fit::Off,
    }
}

/// The runs of frames that stay within `threshold` of the run's median, in time order; each
/// run's leading and trailing frames that are off its final median (settling, setting off)
/// or show no marker are trimmed from it. Frames that show no marker neither end a run nor
/// start one (a frame lost by the cameras is no motion), but they are no evidence of rest
/// either: [`still_frames`] leaves them out of a run's length.
fn still_runs(recording: &Recording, threshold: f64) -> Vec<std::ops::Range<usize>> {
    let frames = recording.frames();
    let mut runs = Vec::new();
    let mut start = 0;
    while start < frames {
        let mut reference = medians(recording, start..start + 1);
        let mut refresh = start + FIRST_REFRESH_FRAMES;
        let mut end = start + 1;
        while end < frames {
            if end == refresh {
                reference = medians(recording, start..end);
                refresh = start + 2 * (end - start);
            }
            match fit(recording, end, &reference, threshold) {
                Fit::Off => break,
                Fit::Unseen => {}
                Fit::Still => {
                    for (centre, point) in reference.iter_mut().zip(frame(recording, end)) {
                        if centre.is_none() && visible(point) {
                            *centre = Some(*point);
                        }
                    }
                }
            }
            end += 1;
        }
        if end - start > FIRST_REFRESH_FRAMES {
            let reference = medians(recording, start..end);
            let still = |index: usize| fit(recording, index, &reference, threshold) == Fit::Still;
            let mut first = start;
            while first < end && !still(first) {
                first += 1;
            }
            let mut last = end;
            while last > first && !still(last - 1) {
                last -= 1;
            }
            if first < last {
                runs.push(first..last);
            }
        }
        start = end;
    }
    runs
}

/// The frames of `frames` in which at least one marker is seen: a still run is as long as
/// these, however many frames the cameras lost inside it.
fn still_frames(recording: &Recording, frames: &std::ops::Range<usize>) -> usize {
    frames
        .clone()
        .filter(|&index| frame(recording, index).iter().any(visible))
        .count()
}

/// Whether two runs hold one pose: their medians agree within `threshold` for every marker
/// both see, and they share at least one.
fn same_place(
    recording: &Recording,
    a: &std::ops::Range<usize>,
    b: &std::ops::Range<usize>,
    threshold: f64,
) -> bool {
    let (a, b) = (medians(recording, a.clone()), medians(recording, b.clone()));
    let mut shared = 0;
    for (a, b) in a.iter().zip(&b) {
        if let (Some(a), Some(b)) = (a, b) {
            shared += 1;
            if (0..3).any(|axis| (a[axis] - b[axis]).abs() > threshold) {
                return false;
            }
        }
    }
    shared > 0
}

/// The integrated autocorrelation time of the noise over `frames`, pooled over every marker
/// and coordinate: 1 + 2 times the sum of the autocorrelations at lags 1, 2, ... up to the
/// first that is not positive (the initial positive sequence), at least 1. Only the points
/// that `usable` keeps (marker, point) count.
fn correlation_frames(
    recording: &Recording,
    frames: &std::ops::Range<usize>,
    means: &[Option<Vector3<f64>>],
    usable: &dyn Fn(usize, &[f64; 3]) -> bool,
) -> f64 {
    // Each marker coordinate's deviations from its mean, contiguous (NaN where unusable), so
    // that every lag is one pass over flat arrays.
    let series: Vec<Vec<f64>> = means
        .iter()
        .enumerate()
        .filter_map(|(marker, mean)| mean.map(|mean| (marker, mean)))
        .flat_map(|(marker, mean)| {
            (0..3).map(move |axis| {
                frames
                    .clone()
                    .map(|index| {
                        let point = frame(recording, index)[marker];
                        if usable(marker, &point) {
                            point[axis] - mean[axis]
                        } else {
                            f64::NAN
                        }
                    })
                    .collect()
            })
        })
        .collect();
    let lag_sum = |lag: usize| -> f64 {
        series
            .iter()
            .map(|values| {
                values
                    .iter()
                    .zip(&values[lag..])
                    .map(|(a, b)| a * b)
                    .filter(|product| !product.is_nan())
                    .sum::<f64>()
            })
            .sum()
    };
    let variance = lag_sum(0);
    if variance <= 0.0 {
        return 1.0;
    }
    let mut tau = 1.0;
    for lag in 1..frames.len() / 2 {
        let rho = lag_sum(lag) / variance;
        if rho <= 0.0 {
            break;
        }
        tau += 2.0 * rho;
    }
    tau.min(frames.len() as f64).max(1.0)
}

/// The pose of `frames`: each marker's mean over the points within `threshold` of its median
/// (an outlier, or a jolt between two runs merged into one pose, counts for nothing).
fn still_pose(recording: &Recording, frames: std::ops::Range<usize>, threshold: f64) -> StillPose {
    let markers = recording.labels.len();
    let centres = medians(recording, frames.clone());
    let usable = |marker: usize, point: &[f64; 3]| {
        visible(point)
            && centres[marker].is_some_and(|centre| {
                (0..3).all(|axis| (point[axis] - centre[axis]).abs() <= threshold)
            })
    };
    let mut sums = vec![Vector3::zeros(); markers];
    let mut seen = vec![0usize; markers];
    for index in frames.clone() {
        for (marker, point) in frame(recording, index).iter().enumerate() {
            if usable(marker, point) {
                sums[marker] += Vector3::from(*point);
                seen[marker] += 1;
            }
        }
    }
    let positions: Vec<Option<Vector3<f64>>> = sums
        .iter()
        .zip(&seen)
        .map(|(sum, &n)| (n > 0).then(|| sum / n as f64))
        .collect();
    let mut scatter = vec![Matrix3::zeros(); markers];
    for index in frames.clone() {
        for (marker, point) in frame(recording, index).iter().enumerate() {
            if let Some(mean) = positions[marker]
                && usable(marker, point)
            {
                let deviation = Vector3::from(*point) - mean;
                scatter[marker] += deviation * deviation.transpose();
            }
        }
    }
    let covariance_mm2 = scatter
        .iter()
        .zip(&seen)
        .map(|(sum, &n)| {
            if n > 0 {
                sum / n as f64
            } else {
                Matrix3::zeros()
            }
        })
        .collect();
    let correlation_frames = correlation_frames(recording, &frames, &positions, &usable);
    StillPose {
        frames,
        positions,
        seen,
        covariance_mm2,
        correlation_frames,
    }
}

/// Adds `frames` to `dropped` for `reason`, except each stretch of at least `min_frames` in
/// which no marker is seen: those are dropped for that, so that a hold hidden from every
/// camera is told from motion.
fn drop_frames(
    recording: &Recording,
    dropped: &mut Vec<DroppedFrames>,
    frames: std::ops::Range<usize>,
    reason: &str,
    min_frames: usize,
) {
    let seen = |index: usize| frame(recording, index).iter().any(visible);
    let mut push = |frames: std::ops::Range<usize>, reason: &str| {
        if !frames.is_empty() {
            dropped.push(DroppedFrames {
                frames,
                reason: reason.to_owned(),
            });
        }
    };
    let (mut from, mut index) = (frames.start, frames.start);
    while index < frames.end {
        if seen(index) {
            index += 1;
            continue;
        }
        let unseen = index;
        while index < frames.end && !seen(index) {
            index += 1;
        }
        if index - unseen >= min_frames {
            push(from..unseen, reason);
            push(unseen..index, "no marker seen in any of these frames");
            from = index;
        }
    }
    push(from..frames.end, reason);
}

/// The still poses of `recording`, in time order.
pub fn segment(recording: &Recording, options: &StillOptions) -> Segmentation {
    let min_frames = ((options.min_still_s * recording.rate_hz).ceil() as usize).max(2);
    let sigma_mm = noise_sigma(recording, min_frames)
        .unwrap_or(MIN_SIGMA_MM)
        .max(MIN_SIGMA_MM);
    let threshold = options.k_sigma * sigma_mm;
    let mut kept: Vec<std::ops::Range<usize>> = Vec::new();
    let mut dropped = Vec::new();
    let mut covered = 0;
    for run in still_runs(recording, threshold) {
        if still_frames(recording, &run) < min_frames {
            continue;
        }
        match kept.last_mut() {
            Some(last) if same_place(recording, last, &run, threshold) => {
                if run.start > last.end {
                    dropped.push(DroppedFrames {
                        frames: last.end..run.start,
                        reason: "off the still pose around them (a jolt, an outlier or a dropout)"
                            .into(),
                    });
                }
                last.end = run.end;
            }
            _ => {
                let reason = format!(
                    "in motion: no {} s in which every marker stays within {:.3} mm ({} sigma)",
                    options.min_still_s, threshold, options.k_sigma
                );
                drop_frames(
                    recording,
                    &mut dropped,
                    covered..run.start,
                    &reason,
                    min_frames,
                );
                kept.push(run);
            }
        }
        covered = kept.last().map_or(0, |last| last.end);
    }
    drop_frames(
        recording,
        &mut dropped,
        covered..recording.frames(),
        "in motion, or still for less than the minimum at the end of the take",
        min_frames,
    );
    let poses = kept
        .into_iter()
        .map(|frames| still_pose(recording, frames, threshold))
        .collect();
    Segmentation {
        sigma_mm,
        poses,
        dropped,
    }
}

#[cfg(test)]
mod tests;
