//! Readers of the recordings that motion-capture systems and laser trackers write, and what
//! they share: the [`Recording`] the frame-based readers return, the [`Limits`] every reader
//! checks before it allocates, the [`ReadError`] of the text readers (line, column, what was
//! wrong, what to do) and [`LengthUnit`].
//!
//! The text readers read and split their files with the one reader of [`crate::io::lines`].

use std::fmt;
use std::str::FromStr;

pub mod c3d;
pub mod detect;
mod file;
pub mod joint_log;
pub mod motive;
pub mod point_list;
pub mod trc;
pub mod vicon;
mod write;

pub use crate::io::lines::ReadError;
pub(crate) use crate::io::lines::{
    Line, Lines, Separator, coordinate, label, number, parse_f64, shown, whole_number,
};
pub use detect::Format;
pub use file::{
    FRAMES_HEADER, TakeBytes, TakeFile, csv_field, frames_csv, parse_recording, read_joint_log,
    read_name_table, read_point_list_file, read_recording, read_take_file,
};
pub use write::{c3d_bytes, trc_text};

/// A recording as read: frames of labelled 3D points, millimetres.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// What was read, in words, e.g. "TRC (PathFileType 4), units m"; a reader adds what the
    /// user should know, such as a header frame count that the file does not hold.
    pub format: String,
    /// Frames per second.
    pub rate_hz: f64,
    /// The number of the first frame.
    pub first_frame: u64,
    /// The time of the first frame, seconds: the file's own time column where it has one
    /// (TRC, Motive), else (first frame - 1) / rate, frame 1 at time 0 as in C3D and Vicon.
    pub start_time_s: f64,
    /// One label per point (marker), in file order.
    pub labels: Vec<String>,
    /// Frame-major: points[frame * labels.len() + marker], mm; NaN in all three where the point is missing.
    pub points: Vec<[f64; 3]>,
    /// What the reader did that the user should know but that does not stop the import, such
    /// as names a TRC header lists beyond its NumMarkers, or repeated C3D labels it made
    /// unique; `import` prints each as a warning.
    pub warnings: Vec<String>,
}

impl Recording {
    /// The number of frames; a recording without points has none.
    pub fn frames(&self) -> usize {
        self.points
            .len()
            .checked_div(self.labels.len())
            .unwrap_or(0)
    }

    /// The time of the frame at `index` (0 for the first), seconds.
    pub fn time_s(&self, index: usize) -> f64 {
        self.start_time_s + index as f64 / self.rate_hz
    }
}

/// The time of the first frame where a file does not give it: frame 1 at time 0.
pub(crate) fn default_start_time_s(first_frame: u64, rate_hz: f64) -> f64 {
    first_frame.saturating_sub(1) as f64 / rate_hz
}

/// Bounds on what a file may make a reader allocate, checked before allocating, so that a
/// corrupt or hostile file fails with a message instead of exhausting memory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Points (markers) in one frame, or joints in a joint log; default 10,000, far above any
    /// marker set.
    pub max_points: usize,
    /// Frames, or rows of a joint log; default 10^8, a day at 1 kHz.
    pub max_frames: u64,
    /// Points in all frames together, or rows of a point list; default 10^8, 2.4 GB as
    /// `[f64; 3]`.
    pub max_total_points: u64,
    /// Bytes in one line of a text file; default [`crate::io::lines::MAX_LINE_BYTES`].
    pub max_line_bytes: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            max_points: 10_000,
            max_frames: 100_000_000,
            max_total_points: 100_000_000,
            max_line_bytes: crate::io::lines::MAX_LINE_BYTES,
        }
    }
}

/// A length unit that files state (or, for point lists, the user states) and its size in mm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LengthUnit {
    #[default]
    Millimetre,
    Centimetre,
    Metre,
    Inch,
}

impl LengthUnit {
    /// Millimetres in one of this unit.
    pub const fn millimetres(self) -> f64 {
        match self {
            Self::Millimetre => 1.0,
            Self::Centimetre => 10.0,
            Self::Metre => 1000.0,
            Self::Inch => 25.4,
        }
    }

    /// The unit's symbol, as messages and `--units` write it.
    pub const fn symbol(self) -> &'static str {
        match self {
            Self::Millimetre => "mm",
            Self::Centimetre => "cm",
            Self::Metre => "m",
            Self::Inch => "in",
        }
    }
}

impl fmt::Display for LengthUnit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.symbol())
    }
}

/// A length unit's name that [`LengthUnit`] does not know.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown length unit '{0}': use mm, cm, m or in")]
pub struct UnknownUnit(pub String);

impl FromStr for LengthUnit {
    type Err = UnknownUnit;

    /// Reads a symbol or a spelled-out name in any case ("mm", "Millimeters", "metre", "in").
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let name = text.trim().to_ascii_lowercase();
        let spelled = |stem: &str| {
            [
                format!("{stem}meter"),
                format!("{stem}meters"),
                format!("{stem}metre"),
                format!("{stem}metres"),
            ]
            .contains(&name)
        };
        match name.as_str() {
            "mm" => Ok(Self::Millimetre),
            "cm" => Ok(Self::Centimetre),
            "m" => Ok(Self::Metre),
            "in" | "inch" | "inches" => Ok(Self::Inch),
            _ if spelled("milli") => Ok(Self::Millimetre),
            _ if spelled("centi") => Ok(Self::Centimetre),
            _ if spelled("") => Ok(Self::Metre),
            _ => Err(UnknownUnit(text.trim().to_owned())),
        }
    }
}

/// Checks a file's count of markers against [`Limits::max_points`] before its labels are
/// kept; `column` is where the count (or the labels) stands.
pub(crate) fn check_markers(
    markers: usize,
    limits: &Limits,
    line: &Line,
    column: Option<usize>,
) -> Result<(), ReadError> {
    if markers > limits.max_points {
        return Err(ReadError::new(
            line.number,
            column,
            format!(
                "the file names {markers} markers, more than the limit of {} (Limits::max_points)",
                limits.max_points
            ),
            "if the file is genuine, read it with a larger limit",
        ));
    }
    Ok(())
}

/// The frames of a frame-based reader as it reads them: checks the limits before each
/// frame is allocated, and that frame numbers count up by one (a [`Recording`] numbers its
/// frames by the first one alone).
pub(crate) struct FrameBuilder {
    markers: usize,
    points: Vec<[f64; 3]>,
    first_frame: Option<u64>,
    start_time_s: Option<f64>,
    frames: u64,
    max_frames: u64,
    max_total_points: u64,
}

impl FrameBuilder {
    /// `expected_frames` (what the header says) reserves memory, but no more than the
    /// `input_bytes` left could hold, so that a header cannot make us allocate what the file
    /// does not contain.
    pub(crate) fn new(
        markers: usize,
        expected_frames: Option<u64>,
        input_bytes: usize,
        limits: &Limits,
    ) -> Self {
        let could_hold = (input_bytes / (markers + 1)) as u64 + 1;
        let frames = expected_frames
            .unwrap_or(0)
            .min(could_hold)
            .min(limits.max_frames)
            .min(limits.max_total_points / markers.max(1) as u64);
        let points = usize::try_from(frames)
            .ok()
            .and_then(|frames| frames.checked_mul(markers))
            .unwrap_or(0);
        Self {
            markers,
            points: Vec::with_capacity(points),
            first_frame: None,
            start_time_s: None,
            frames: 0,
            max_frames: limits.max_frames,
            max_total_points: limits.max_total_points,
        }
    }

    /// Starts the frame numbered `number` (the first field of `line`) with every point
    /// missing, and returns its points to fill in.
    pub(crate) fn start_frame(
        &mut self,
        number: u64,
        line: &Line,
    ) -> Result<&mut [[f64; 3]], ReadError> {
        if let Some(first) = self.first_frame {
            // In u128: after a frame numbered u64::MAX no frame can follow.
            let expected = u128::from(first) + u128::from(self.frames);
            if u128::from(number) != expected {
                return Err(line.error_at(
                    1,
                    format!("frame {number} where frame {expected} should follow"),
                    "export every frame of the take, in order: a frame's number must be one more than the last one's",
                ));
            }
        } else {
            self.first_frame = Some(number);
        }
        if self.frames >= self.max_frames {
            return Err(line.error(
                format!("more than {} frames (Limits::max_frames)", self.max_frames),
                "if the file is genuine, read it with a larger limit",
            ));
        }
        let total = (self.frames + 1).saturating_mul(self.markers as u64);
        if total > self.max_total_points {
            return Err(line.error(
                format!(
                    "more than {} points in all (Limits::max_total_points)",
                    self.max_total_points
                ),
                "if the file is genuine, read it with a larger limit",
            ));
        }
        self.frames += 1;
        let start = self.points.len();
        self.points.resize(start + self.markers, [f64::NAN; 3]);
        Ok(&mut self.points[start..])
    }

    /// What a recording's format says when its header's frame count is not what the file
    /// holds (readers accept that: OpenSim's own sample files do it); empty otherwise.
    pub(crate) fn frame_count_note(&self, said: Option<u64>) -> String {
        match said {
            Some(said) if said != self.frames => {
                format!(
                    "; the header says {said} frames, the file holds {}",
                    self.frames
                )
            }
            _ => String::new(),
        }
    }

    /// Takes the first frame's time from its time field (a later call changes nothing); a
    /// field that is no finite number leaves the default of [`Recording::start_time_s`].
    pub(crate) fn note_start_time(&mut self, field: Option<&[u8]>) {
        if self.start_time_s.is_none() && self.frames == 0 {
            self.start_time_s = field.and_then(parse_f64).filter(|time| time.is_finite());
        }
    }

    /// The recording; `first_frame_if_empty` numbers a recording without frames.
    pub(crate) fn finish(
        self,
        format: String,
        rate_hz: f64,
        labels: Vec<String>,
        first_frame_if_empty: u64,
    ) -> Recording {
        let first_frame = self.first_frame.unwrap_or(first_frame_if_empty);
        Recording {
            format,
            rate_hz,
            first_frame,
            start_time_s: self
                .start_time_s
                .unwrap_or_else(|| default_start_time_s(first_frame, rate_hz)),
            labels,
            points: self.points,
            warnings: Vec::new(),
        }
    }
}

/// Inputs for the readers' never-panic tests: every truncation of `bytes`, then `count`
/// seeded mutations of one to four bytes each, half of them to bytes that the formats give
/// meaning to.
#[cfg(test)]
pub(crate) fn damaged_copies(bytes: &[u8], count: usize) -> impl Iterator<Item = Vec<u8>> + '_ {
    const MEANINGFUL: &[u8] = b"\t\n\r,;\" #.-0123456789eE";
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut random = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let truncations = (0..bytes.len()).map(|end| bytes[..end].to_vec());
    let mutations = (0..count).map(move |_| {
        let mut copy = bytes.to_vec();
        for _ in 0..1 + random() % 4 {
            let Some(at) = (random() as usize).checked_rem(copy.len()) else {
                break;
            };
            let pick = random();
            copy[at] = if pick % 2 == 0 {
                MEANINGFUL[(pick >> 8) as usize % MEANINGFUL.len()]
            } else {
                (pick >> 8) as u8
            };
        }
        copy
    });
    truncations.chain(mutations)
}

#[cfg(test)]
mod tests;
