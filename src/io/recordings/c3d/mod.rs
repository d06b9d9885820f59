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
mod frames;
mod header;
mod parameters;

use frames::{decode_points, frame_layout, frame_span};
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

#[cfg(test)]
mod tests;
