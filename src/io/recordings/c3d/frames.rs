//! Where a C3D file's frames lie (the first frame, the count, the bytes of one with its
//! analog samples) and how their points are decoded.

use super::*;

/// The first frame's number, and the frame count where the file gives one.
pub(super) struct FrameSpan {
    pub(super) first_frame: u64,
    /// `None`: as many as the data section holds.
    pub(super) frames: Option<u64>,
}

pub(super) fn frame_span(header: &Header, parameters: &Parameters) -> Result<FrameSpan, C3dError> {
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
pub(super) struct Layout {
    pub(super) data_start: usize,
    pub(super) frames: usize,
    pub(super) points: usize,
    /// Points and analog samples of one frame.
    pub(super) frame_bytes: usize,
    pub(super) storage: Storage,
}

pub(super) fn frame_layout(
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

/// Every frame's points, frame-major, in mm. The layout has been checked to lie in `bytes`.
pub(super) fn decode_points(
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
pub(super) fn float_residual_is_invalid(residual: f64) -> bool {
    !residual.is_finite() || residual < 0.0 || (32768.0..=65535.0).contains(&residual.trunc())
}
