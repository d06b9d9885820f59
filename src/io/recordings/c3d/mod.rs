//! Reader of C3D motion-capture files ("The C3D File Format User Guide", c3d.org): the
//! labelled 3D points of every frame, in millimetres. Analog data, events and everything
//! else the file holds are skipped.
//!
//! Depends on `std` and `thiserror` only, and never panics: every offset, count and size
//! read from the file is checked against the file's length and against [`Limits`] before
//! anything is allocated or indexed. The parameter walk only moves forward, so it ends on
//! any input.
//!
//! Where files differ from one another or from the guide, the reader decides as follows.
//! - **Processor** (byte 4 of the parameter section: 84 Intel, 85 DEC, 86 SGI/MIPS): the byte
//!   order of every word, the header's included, and the float format (IEEE, or VAX F on
//!   DEC: the 16-bit halves swapped and the value a quarter of the IEEE reading).
//! - **Storage**: POINT:SCALE (the header's scale where the parameter is missing) > 0 means
//!   16-bit integer coordinates times the scale; < 0 means 32-bit float coordinates, used as
//!   stored (the scale is not applied). Analog samples, skipped, are stored the same way.
//! - **Invalid points** are NaN in all three coordinates. A point is invalid where its fourth
//!   word (residual and camera mask) is negative as a signed 16-bit word. In float storage
//!   that word is a float which the guide says to convert to a signed 16-bit integer: a
//!   negative value is invalid, and so is 32768 to 65535, the word with its sign bit set
//!   (Capture0002.c3d marks its gaps with 65535.0 and zero coordinates; ezc3d and the `c3d`
//!   Python package read those as valid points at the origin). Larger values are no 16-bit
//!   word at all and are taken as valid, as ezc3d does. A point with non-finite coordinates
//!   is invalid. An all-zero point with a non-negative residual is valid, as in ezc3d.
//! - **Frames**, in this order where present: TRIAL:ACTUAL_START_FIELD and
//!   TRIAL:ACTUAL_END_FIELD (two 16-bit words each, low word first: the first and the last
//!   frame number); POINT:FRAMES stored as a float (the frame count); POINT:LONG_FRAMES (the
//!   frame count); the header's first and last frame numbers. A header last frame of 65535,
//!   the ceiling of its 16-bit word, with none of those parameters, means as many frames as
//!   the data section holds, less whole frames of zero bytes in its last block (the padding
//!   of a block-structured file). The first frame number is the TRIAL start, else the header's.
//! - **Frame layout**: the header and the parameters both give the number of points
//!   (POINT:USED, header word 2) and the analog values per frame (ANALOG:USED times the
//!   header's samples per frame, the header's word 3, ANALOG:USED times ANALOG:RATE /
//!   POINT:RATE rounded down and up). Where they disagree the reader takes the first
//!   combination, parameters first, whose data section ends in the file's last 512-byte
//!   block; else the first combination if the file holds its data (more may follow them);
//!   else the file is truncated. evart.c3d needs this: its parameters say 1000 Hz analog at
//!   60 Hz (16.67 samples a frame) where the header, and the file's length, say 17 (ezc3d
//!   takes 16 and reads its frames after the first out of the analog data).
//! - **Labels**: POINT:LABELS, then LABELS2, LABELS3 ... (files of more than 255 points),
//!   the first POINT:USED of them, trimmed of trailing spaces and NULs. A missing or empty
//!   label becomes `point_N`, N counting points from 1. A repeated label is made unique with
//!   a warning, the second `M1` read as `M1 (2)`: files do repeat labels (c3d.org's
//!   `standing.C3D` names ten of its 38 points twice, two marker sets of one subject), and
//!   the points stay apart in everything that is made of them.
//! - **Units**: POINT:UNITS "mm", "cm" or "m" (any case, or spelled out) is converted to
//!   mm; a file without POINT:UNITS (basketball.c3d) is taken to be in mm.
//! - **Rate**: POINT:RATE, else the header's rate. **Data start**: the header's word 9, else
//!   POINT:DATA_START.

use std::collections::{HashMap, HashSet};

use super::{Limits, Recording, default_start_time_s};

/// How [`Recording::format`] ends for a file without POINT:UNITS.
mod header;
mod parameters;

pub(super) use header::check_start;
use header::{Header, Processor, array_at, padded_text, read_header};
use parameters::{Kind, Parameters};

const NO_UNITS: &str = "no POINT:UNITS (read as mm)";

/// Bytes in one block, the unit in which a C3D file addresses its sections.
const BLOCK_BYTES: usize = 512;

/// The header's check byte (byte 2 of every C3D file).
const C3D_KEY: u8 = 0x50;

/// Why a file could not be read: what was wrong, where, and what to do.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum C3dError {
    /// The bytes at `offset` break the format.
    #[error("byte {offset}: {problem}; {hint}")]
    Malformed {
        offset: u64,
        problem: String,
        hint: &'static str,
    },
    /// A parameter the reader needs has a value it cannot use.
    #[error("byte {offset}, parameter {group}:{name}: {problem}; {hint}")]
    Parameter {
        offset: u64,
        group: String,
        name: String,
        problem: String,
        hint: &'static str,
    },
    /// The file ends before what it describes.
    #[error(
        "byte {offset}: {what} would end at byte {needed}, but the file ends at byte {file_len}; \
         the file is truncated (an interrupted copy or export?) or its counts are wrong"
    )]
    Truncated {
        offset: u64,
        what: String,
        needed: u64,
        file_len: u64,
    },
    /// The file asks for more than [`Limits`] allows.
    #[error(
        "the file holds {requested} {what}, more than the limit of {limit} (Limits::{field}); \
         if the file is genuine, read it with a larger limit"
    )]
    OverLimit {
        what: &'static str,
        requested: u64,
        limit: u64,
        field: &'static str,
    },
}

impl C3dError {
    fn malformed(offset: usize, problem: impl Into<String>, hint: &'static str) -> Self {
        Self::Malformed {
            offset: offset as u64,
            problem: problem.into(),
            hint,
        }
    }

    fn truncated(offset: usize, what: impl Into<String>, needed: u128, file_len: usize) -> Self {
        Self::Truncated {
            offset: offset as u64,
            what: what.into(),
            needed: u64::try_from(needed).unwrap_or(u64::MAX),
            file_len: file_len as u64,
        }
    }
}

/// Reads a C3D file from bytes. `limits` bounds what the file may ask us to allocate.
pub fn read_c3d(bytes: &[u8], limits: &Limits) -> Result<Recording, C3dError> {
    let (processor, header) = read_header(bytes)?;
    let parameters = Parameters::parse(bytes, &header, processor);
    let storage = point_storage(&header, &parameters)?;
    let rate_hz = point_rate(&header, &parameters)?;
    let (units_in_file, mm_per_unit) = point_units(&parameters)?;
    let span = frame_span(&header, &parameters)?;
    if let Some(frames) = span.frames {
        check_limit("frames", frames, limits.max_frames, "max_frames")?;
    }
    let layout = frame_layout(bytes, &header, &parameters, storage, rate_hz, &span)?;
    check_limit(
        "frames",
        layout.frames as u64,
        limits.max_frames,
        "max_frames",
    )?;
    check_limit(
        "points per frame",
        layout.points as u64,
        limits.max_points as u64,
        "max_points",
    )?;
    let total_points = (layout.frames as u64).saturating_mul(layout.points as u64);
    check_limit(
        "points",
        total_points,
        limits.max_total_points,
        "max_total_points",
    )?;
    let mut labels = point_labels(&parameters, layout.points)?;
    let warnings = unique_labels(&mut labels).into_iter().collect();
    let points = decode_points(bytes, &layout, processor, mm_per_unit);
    let units = match units_in_file {
        Some(units) => format!("units {units}"),
        None => NO_UNITS.to_owned(),
    };
    Ok(Recording {
        format: format!(
            "C3D, {}, {}, {units}",
            processor.description(),
            storage.description()
        ),
        rate_hz,
        first_frame: span.first_frame,
        start_time_s: default_start_time_s(span.first_frame, rate_hz),
        labels,
        points,
        warnings,
    })
}

fn check_limit(
    what: &'static str,
    requested: u64,
    limit: u64,
    field: &'static str,
) -> Result<(), C3dError> {
    if requested > limit {
        return Err(C3dError::OverLimit {
            what,
            requested,
            limit,
            field,
        });
    }
    Ok(())
}

/// How the coordinates are stored.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Storage {
    /// 16-bit integers times the scale.
    Integer { scale: f64 },
    /// 32-bit floats, as stored.
    Float,
}

impl Storage {
    fn description(self) -> &'static str {
        match self {
            Self::Integer { .. } => "integer storage",
            Self::Float => "floating-point storage",
        }
    }

    /// Bytes of one stored word: a coordinate, a residual or an analog sample.
    fn word_bytes(self) -> usize {
        match self {
            Self::Integer { .. } => 2,
            Self::Float => 4,
        }
    }
}

fn point_storage(header: &Header, parameters: &Parameters) -> Result<Storage, C3dError> {
    let scale = match parameters.get("POINT", "SCALE") {
        Some(parameter) => parameter.first_number()?,
        None => header.scale,
    };
    if scale > 0.0 && scale.is_finite() {
        Ok(Storage::Integer { scale })
    } else if scale < 0.0 {
        Ok(Storage::Float)
    } else {
        Err(C3dError::malformed(
            12,
            format!("the point scale is {scale} (POINT:SCALE, else header word 7)"),
            "its sign says how points are stored (> 0 integers, < 0 floats): the file is damaged",
        ))
    }
}

fn point_rate(header: &Header, parameters: &Parameters) -> Result<f64, C3dError> {
    let from_parameter = match parameters.get("POINT", "RATE") {
        Some(parameter) => Some(parameter.first_number()?),
        None => None,
    };
    from_parameter
        .into_iter()
        .chain([header.rate])
        .find(|rate| rate.is_finite() && *rate > 0.0)
        .ok_or_else(|| {
            C3dError::malformed(
                20,
                format!(
                    "neither POINT:RATE ({}) nor the header (word 11: {}) gives a frame rate",
                    from_parameter.map_or_else(|| "missing".to_owned(), |rate| rate.to_string()),
                    header.rate
                ),
                "a C3D file needs a positive frame rate: the file is damaged",
            )
        })
}

/// POINT:UNITS as written, and the millimetres in one of its units.
fn point_units(parameters: &Parameters) -> Result<(Option<String>, f64), C3dError> {
    let Some(parameter) = parameters.get("POINT", "UNITS") else {
        return Ok((None, 1.0));
    };
    let units = parameter.texts()?.join("").trim().to_owned();
    let mm_per_unit = match units.to_ascii_lowercase().as_str() {
        "" | "mm" | "millimeter" | "millimeters" | "millimetre" | "millimetres" => 1.0,
        "cm" | "centimeter" | "centimeters" | "centimetre" | "centimetres" => 10.0,
        "m" | "meter" | "meters" | "metre" | "metres" => 1000.0,
        _ => {
            return Err(parameter.error(
                format!("the units are {units:?}, not mm, cm or m"),
                "convert the file to a length unit in the capture software",
            ));
        }
    };
    Ok((Some(units), mm_per_unit))
}

/// The first frame's number, and the frame count where the file gives one.
struct FrameSpan {
    first_frame: u64,
    /// `None`: as many as the data section holds.
    frames: Option<u64>,
}

fn frame_span(header: &Header, parameters: &Parameters) -> Result<FrameSpan, C3dError> {
    let header_first = u64::from(header.first_frame);
    if let (Some(start), Some(end)) = (
        parameters.get("TRIAL", "ACTUAL_START_FIELD"),
        parameters.get("TRIAL", "ACTUAL_END_FIELD"),
    ) {
        let (first, last) = (start.long_word()?, end.long_word()?);
        if last < first {
            return Err(end.error(
                format!("the last frame {last} comes before the first, {first} (TRIAL:ACTUAL_START_FIELD)"),
                "the file is damaged",
            ));
        }
        return Ok(FrameSpan {
            first_frame: first,
            frames: Some(last - first + 1),
        });
    }
    let point_frames = parameters.get("POINT", "FRAMES");
    if let Some(frames) = point_frames
        && frames.value()?.kind == Kind::Float
    {
        return Ok(FrameSpan {
            first_frame: header_first,
            frames: Some(frames.first_count()?),
        });
    }
    if let Some(long_frames) = parameters.get("POINT", "LONG_FRAMES") {
        // Two 16-bit words are a 32-bit count; anything else holds the count itself.
        let value = long_frames.numeric_value()?;
        let frames = if value.kind == Kind::Word && value.len() >= 2 {
            long_frames.long_word()?
        } else {
            long_frames.first_count()?
        };
        return Ok(FrameSpan {
            first_frame: header_first,
            frames: Some(frames),
        });
    }
    let frames = if header.last_frame == u16::MAX {
        None
    } else if header.last_frame >= header.first_frame {
        Some(u64::from(header.last_frame - header.first_frame) + 1)
    } else if let Some(frames) = point_frames {
        Some(frames.first_count()?)
    } else {
        return Err(C3dError::malformed(
            8,
            format!(
                "the header's last frame ({}) comes before its first ({}) and there is no POINT:FRAMES",
                header.last_frame, header.first_frame
            ),
            "the file is damaged",
        ));
    };
    Ok(FrameSpan {
        first_frame: header_first,
        frames,
    })
}

/// Where the frames lie and how they are cut.
struct Layout {
    data_start: usize,
    frames: usize,
    points: usize,
    /// Points and analog samples of one frame.
    frame_bytes: usize,
    storage: Storage,
}

fn frame_layout(
    bytes: &[u8],
    header: &Header,
    parameters: &Parameters,
    storage: Storage,
    rate_hz: f64,
    span: &FrameSpan,
) -> Result<Layout, C3dError> {
    let data_block = match (header.data_block, parameters.get("POINT", "DATA_START")) {
        (0, Some(parameter)) => parameter.first_count()?,
        (block, _) => u64::from(block),
    };
    if data_block <= header.parameter_block as u64 {
        return Err(C3dError::malformed(
            16,
            format!(
                "the 3D data start at block {data_block} (header word 9, else POINT:DATA_START), not after the parameters at block {}",
                header.parameter_block
            ),
            "the file is damaged",
        ));
    }
    let data_start = (data_block as u128 - 1) * BLOCK_BYTES as u128;
    let file_len = bytes.len();

    // The header's and the parameters' proposals, in order of preference (see the module
    // documentation): the first whose data end in the file's last block wins.
    let mut point_counts = Vec::with_capacity(2);
    if let Some(parameter) = parameters.get("POINT", "USED") {
        point_counts.push(parameter.first_count()?);
    }
    push_new(&mut point_counts, u64::from(header.points));
    let analog_values = analog_values_per_frame(header, parameters, rate_hz);
    let word_bytes = storage.word_bytes() as u128;
    let proposals: Vec<(u64, u128)> = point_counts
        .iter()
        .flat_map(|&points| {
            analog_values.iter().map(move |&analog| {
                (
                    points,
                    (u128::from(points) * 4 + u128::from(analog)).saturating_mul(word_bytes),
                )
            })
        })
        .collect();
    let (points, frame_bytes, frames) = match span.frames {
        Some(frames) => {
            let end = |frame_bytes: u128| {
                data_start.saturating_add(u128::from(frames).saturating_mul(frame_bytes))
            };
            let fits = |&&(_, frame_bytes): &&(u64, u128)| end(frame_bytes) <= file_len as u128;
            let fills = |proposal: &&(u64, u128)| {
                fits(proposal) && file_len as u128 - end(proposal.1) < BLOCK_BYTES as u128
            };
            // A file may carry more after its 3D data, so the preferred layout also stands
            // where no layout fills the file; but not a less preferred one that merely
            // fits: that would read a truncated file as another layout.
            let chosen = proposals
                .iter()
                .find(fills)
                .or_else(|| proposals.first().filter(|p| fits(p)));
            let Some(&(points, frame_bytes)) = chosen else {
                let (points, frame_bytes) = proposals.first().copied().unwrap_or_default();
                return Err(C3dError::truncated(
                    usize::try_from(data_start).unwrap_or(usize::MAX),
                    format!(
                        "the 3D data section ({frames} frames of {points} points, {frame_bytes} bytes a frame)"
                    ),
                    end(frame_bytes),
                    file_len,
                ));
            };
            (points, frame_bytes, frames)
        }
        None => {
            let (points, frame_bytes) = proposals.first().copied().unwrap_or_default();
            (
                points,
                frame_bytes,
                frames_held(bytes, data_start, frame_bytes),
            )
        }
    };
    let too_large = || {
        C3dError::malformed(
            16,
            format!(
                "the 3D data section ({frames} frames of {frame_bytes} bytes) does not fit this machine's address space"
            ),
            "read the file on a 64-bit machine",
        )
    };
    Ok(Layout {
        data_start: usize::try_from(data_start).map_err(|_| too_large())?,
        frames: usize::try_from(frames).map_err(|_| too_large())?,
        points: usize::try_from(points).map_err(|_| too_large())?,
        frame_bytes: usize::try_from(frame_bytes).map_err(|_| too_large())?,
        storage,
    })
}

/// The whole frames that the data section holds, for a header that only says "65535 or
/// more". The file's last block is padded with zero bytes: whole frames of zeros in it are
/// that padding, not data.
fn frames_held(bytes: &[u8], data_start: u128, frame_bytes: u128) -> u64 {
    let (Ok(data_start), Ok(frame_bytes)) =
        (usize::try_from(data_start), usize::try_from(frame_bytes))
    else {
        return 0;
    };
    let Some(mut frames) = bytes
        .len()
        .saturating_sub(data_start)
        .checked_div(frame_bytes)
    else {
        return 0;
    };
    while frames > 0 {
        let start = data_start + (frames - 1) * frame_bytes;
        let padding = bytes.len() - start < BLOCK_BYTES
            && bytes
                .get(start..start + frame_bytes)
                .is_some_and(|frame| frame.iter().all(|&byte| byte == 0));
        if !padding {
            break;
        }
        frames -= 1;
    }
    frames as u64
}

fn push_new(values: &mut Vec<u64>, value: u64) {
    if !values.contains(&value) {
        values.push(value);
    }
}

/// The analog values per frame that the header and the parameters propose, preferred
/// first. A malformed analog parameter proposes nothing: analog data are only skipped.
fn analog_values_per_frame(header: &Header, parameters: &Parameters, rate_hz: f64) -> Vec<u64> {
    let channels = parameters
        .get("ANALOG", "USED")
        .and_then(|p| p.first_count().ok());
    let analog_rate = parameters
        .get("ANALOG", "RATE")
        .and_then(|p| p.first_number().ok());
    let mut proposals = Vec::with_capacity(4);
    if let Some(channels) = channels {
        push_new(
            &mut proposals,
            channels * u64::from(header.analog_samples_per_frame),
        );
    }
    push_new(&mut proposals, u64::from(header.analog_values_per_frame));
    if let (Some(channels), Some(analog_rate)) = (channels, analog_rate) {
        let samples = analog_rate / rate_hz;
        if samples.is_finite() && (0.0..=f64::from(u16::MAX)).contains(&samples) {
            push_new(&mut proposals, channels * samples.floor() as u64);
            push_new(&mut proposals, channels * samples.ceil() as u64);
        }
    }
    proposals
}

fn point_labels(parameters: &Parameters, points: usize) -> Result<Vec<String>, C3dError> {
    let mut labels: Vec<String> = Vec::with_capacity(points);
    // One parameter holds at most 255 labels; LABELS2, LABELS3 ... hold the rest.
    for part in 1.. {
        if labels.len() >= points {
            break;
        }
        let name = if part == 1 {
            "LABELS".to_owned()
        } else {
            format!("LABELS{part}")
        };
        let Some(parameter) = parameters.get("POINT", &name) else {
            break;
        };
        let wanted = points - labels.len();
        labels.extend(parameter.texts()?.into_iter().take(wanted));
    }
    labels.resize(points, String::new());
    for (index, label) in labels.iter_mut().enumerate() {
        if label.is_empty() {
            *label = format!("point_{}", index + 1);
        }
    }
    Ok(labels)
}

/// Makes repeated labels unique, as every point needs its own name downstream (a frames
/// file, a take's markers): the second `M1` becomes `M1 (2)`, the third `M1 (3)`, skipping
/// names the file already uses. Returns the warning that says which labels were renamed.
fn unique_labels(labels: &mut [String]) -> Option<String> {
    let mut taken: HashSet<String> = labels.iter().cloned().collect();
    let mut seen: HashMap<String, usize> = HashMap::with_capacity(labels.len());
    let mut renamed = Vec::new();
    for label in labels.iter_mut() {
        let count = seen.entry(label.clone()).or_insert(0);
        *count += 1;
        if *count == 1 {
            continue;
        }
        let mut number = *count;
        let unique = loop {
            let candidate = format!("{label} ({number})");
            if !taken.contains(&candidate) {
                break candidate;
            }
            number += 1;
        };
        taken.insert(unique.clone());
        renamed.push(format!("'{unique}'"));
        *label = unique;
    }
    if renamed.is_empty() {
        return None;
    }
    let shown = if renamed.len() > 5 {
        format!("{}, ...", renamed[..5].join(", "))
    } else {
        renamed.join(", ")
    };
    Some(format!(
        "POINT:LABELS names {} point(s) like an earlier one: they are read as {shown}",
        renamed.len()
    ))
}

/// Every frame's points, frame-major, in mm. The layout has been checked to lie in `bytes`.
fn decode_points(
    bytes: &[u8],
    layout: &Layout,
    processor: Processor,
    mm_per_unit: f64,
) -> Vec<[f64; 3]> {
    // At most a point per 8 bytes of file: the layout fits in the file.
    let mut points = Vec::with_capacity(layout.frames.saturating_mul(layout.points));
    // Without points a frame may be empty, and `chunks_exact` needs a non-empty chunk.
    if layout.points == 0 {
        return points;
    }
    let data = bytes
        .get(layout.data_start..)
        .unwrap_or_default()
        .chunks_exact(layout.frame_bytes)
        .take(layout.frames);
    let point_bytes = layout.points * 4 * layout.storage.word_bytes();
    let frames = data.filter_map(|frame| frame.get(..point_bytes));
    const INVALID: [f64; 3] = [f64::NAN; 3];
    match layout.storage {
        Storage::Integer { scale } => {
            let mm = scale * mm_per_unit;
            let coordinate = |word| f64::from(processor.word(word) as i16) * mm;
            for frame in frames {
                let words = frame.as_chunks::<2>().0.as_chunks::<4>().0;
                points.extend(words.iter().map(|&[x, y, z, residual]| {
                    if (processor.word(residual) as i16) < 0 {
                        INVALID
                    } else {
                        [coordinate(x), coordinate(y), coordinate(z)]
                    }
                }));
            }
        }
        Storage::Float => {
            let coordinate = |word| processor.float(word) * mm_per_unit;
            for frame in frames {
                let words = frame.as_chunks::<4>().0.as_chunks::<4>().0;
                points.extend(words.iter().map(|&[x, y, z, residual]| {
                    let xyz = [coordinate(x), coordinate(y), coordinate(z)];
                    if float_residual_is_invalid(processor.float(residual))
                        || !xyz.iter().all(|c| c.is_finite())
                    {
                        INVALID
                    } else {
                        xyz
                    }
                }));
            }
        }
    }
    points
}

/// Float storage's fourth word, which the guide says to convert to a signed 16-bit
/// integer: invalid where negative, or where its integer part is 32768 to 65535 (a 16-bit
/// word with the sign bit set, written unsigned). See the module documentation.
fn float_residual_is_invalid(residual: f64) -> bool {
    !residual.is_finite() || residual < 0.0 || (32768.0..=65535.0).contains(&residual.trunc())
}

#[cfg(test)]
mod tests;
