//! Recordings written as instruments write them, so that a simulated take goes through the
//! same readers as a real one: C3D (Intel, float storage) and TRC (PathFileType 4).
//!
//! The C3D file follows the guide ("The C3D File Format User Guide", c3d.org): a header block,
//! the parameter section from block 2 and the frames after it, each point four floats (x, y,
//! z and the residual word, -1 for an invalid point at the origin). A take of more than 32,767
//! frames, which the 16-bit words of the header and of POINT:FRAMES may not count, also carries
//! TRIAL:ACTUAL_START_FIELD and ACTUAL_END_FIELD (the first and last frame, two 16-bit words
//! each, low word first) and POINT:LONG_FRAMES (the count, a float), as Vicon writes them;
//! POINT:FRAMES stays an integer, at most 65535, so that ezc3d, which takes nothing else, and
//! the `c3d` package both read the whole take (`tests/take.rs` checks both).

use std::fmt::Write as _;

use super::Recording;

const BLOCK_BYTES: usize = 512;
/// The guide's processor byte for Intel (little-endian, IEEE floats).
const INTEL: u8 = 84;
/// POINT:LABELS holds at most this many labels; LABELS2, LABELS3, ... hold the rest.
const LABELS_PER_PARAMETER: usize = 255;
/// The largest frame count a 16-bit signed POINT:FRAMES holds.
const MAX_INTEGER_FRAMES: usize = 32_767;

/// A parameter's value as it is stored.
enum Value {
    Integers(Vec<i16>),
    Float(f32),
    /// Fixed-width text, one string per column.
    Texts {
        width: usize,
        texts: Vec<String>,
    },
}

impl Value {
    fn text(text: &str) -> Self {
        Self::Texts {
            width: text.len(),
            texts: vec![text.to_owned()],
        }
    }

    /// Type byte, dimensions, data.
    fn encode(&self, out: &mut Vec<u8>) {
        match self {
            Self::Integers(values) => {
                out.push(2);
                if values.len() == 1 {
                    out.push(0);
                } else {
                    out.extend([1, values.len() as u8]);
                }
                values.iter().for_each(|v| out.extend(v.to_le_bytes()));
            }
            Self::Float(value) => {
                out.extend([4, 0]);
                out.extend(value.to_le_bytes());
            }
            Self::Texts { width, texts } => {
                out.push(0xff);
                if texts.len() == 1 {
                    out.extend([1, *width as u8]);
                } else {
                    out.extend([2, *width as u8, texts.len() as u8]);
                }
                for text in texts {
                    let mut bytes: Vec<u8> = text.bytes().take(*width).collect();
                    bytes.resize(*width, b' ');
                    out.extend(bytes);
                }
            }
        }
    }
}

/// One group's or parameter's record; `next` is false for the section's last record.
fn record(out: &mut Vec<u8>, id: i8, name: &str, value: Option<&Value>, next: bool) {
    let name = name.as_bytes();
    out.push(name.len() as u8);
    out.push(id as u8);
    out.extend(name);
    let mut body = Vec::new();
    if let Some(value) = value {
        value.encode(&mut body);
    }
    body.push(0); // no description
    let to_next = if next { (body.len() + 2) as i16 } else { 0 };
    out.extend(to_next.to_le_bytes());
    out.extend(body);
}

/// Labels as stored: at most 32 characters each, trimmed of what C3D cannot hold (bytes past
/// ASCII become `?`).
fn stored_label(label: &str) -> String {
    label
        .chars()
        .map(|c| {
            if c.is_ascii() && !c.is_ascii_control() {
                c
            } else {
                '?'
            }
        })
        .take(32)
        .collect()
}

/// The recording as a C3D file. Points are stored as they are (mm, float32); a missing
/// point is written invalid. Labels of more than 32 characters are cut, and a file holds at
/// most 32,767 markers (POINT:USED is a 16-bit signed word): callers check that first.
pub fn c3d_bytes(recording: &Recording) -> Vec<u8> {
    let markers = recording.labels.len();
    let frames = recording.frames();
    let first = recording.first_frame.max(1);
    let last = first + frames.max(1) as u64 - 1;
    let long = last > u64::from(u16::MAX) || frames > MAX_INTEGER_FRAMES;
    let labels: Vec<String> = recording.labels.iter().map(|l| stored_label(l)).collect();
    let width = labels.iter().map(String::len).max().unwrap_or(1).max(1);

    // The data block is known only after the parameters are laid out; its own record has a
    // fixed size, so lay them out once with a placeholder and patch it.
    let data_block_at_placeholder = |data_block: u16| {
        let mut point: Vec<(String, Value)> = vec![
            ("USED".into(), Value::Integers(vec![markers as i16])),
            ("SCALE".into(), Value::Float(-1.0)),
            ("RATE".into(), Value::Float(recording.rate_hz as f32)),
            (
                "DATA_START".into(),
                Value::Integers(vec![data_block as i16]),
            ),
            ("UNITS".into(), Value::text("mm")),
        ];
        // An integer, as ezc3d requires ("FRAMES parameter is not an INT"): the count, or
        // for a long take the 16-bit word's ceiling, with the count in LONG_FRAMES and TRIAL.
        let frames_word = frames.min(usize::from(u16::MAX)) as u16 as i16;
        point.push(("FRAMES".into(), Value::Integers(vec![frames_word])));
        if long {
            point.push(("LONG_FRAMES".into(), Value::Float(frames as f32)));
        }
        for (chunk, part) in labels.chunks(LABELS_PER_PARAMETER).enumerate() {
            let name = if chunk == 0 {
                "LABELS".to_owned()
            } else {
                format!("LABELS{}", chunk + 1)
            };
            point.push((
                name,
                Value::Texts {
                    width,
                    texts: part.to_vec(),
                },
            ));
        }
        let split = |value: u64| vec![(value & 0xffff) as u16 as i16, (value >> 16) as u16 as i16];
        let trial: Vec<(String, Value)> = if long {
            vec![
                ("ACTUAL_START_FIELD".into(), Value::Integers(split(first))),
                ("ACTUAL_END_FIELD".into(), Value::Integers(split(last))),
            ]
        } else {
            Vec::new()
        };
        let mut section = vec![1, 0x50, 0, INTEL];
        record(&mut section, -1, "POINT", None, true);
        if long {
            record(&mut section, -2, "TRIAL", None, true);
        }
        let count = point.len() + trial.len();
        for (index, (name, value)) in point
            .iter()
            .map(|p| (1i8, p))
            .chain(trial.iter().map(|p| (2i8, p)))
            .enumerate()
        {
            record(
                &mut section,
                name,
                &value.0,
                Some(&value.1),
                index + 1 < count,
            );
        }
        section
    };
    let provisional = data_block_at_placeholder(0);
    let parameter_blocks = provisional.len().div_ceil(BLOCK_BYTES);
    let data_block = (2 + parameter_blocks) as u16;
    let mut section = data_block_at_placeholder(data_block);
    section[2] = parameter_blocks as u8;
    section.resize(parameter_blocks * BLOCK_BYTES, 0);

    let mut header = vec![0u8; BLOCK_BYTES];
    let mut word = |index: usize, value: u16| {
        header[2 * (index - 1)..2 * index].copy_from_slice(&value.to_le_bytes());
    };
    word(1, 0x5002);
    word(2, markers as u16);
    word(3, 0);
    word(4, first.min(u64::from(u16::MAX)) as u16);
    word(5, last.min(u64::from(u16::MAX)) as u16);
    word(6, 10);
    word(9, data_block);
    word(10, 0);
    header[12..16].copy_from_slice(&(-1.0f32).to_le_bytes());
    header[20..24].copy_from_slice(&(recording.rate_hz as f32).to_le_bytes());

    let mut out = header;
    out.extend(section);
    out.reserve(recording.points.len() * 16 + BLOCK_BYTES);
    for point in &recording.points {
        let stored = if point.iter().all(|c| c.is_finite()) {
            [point[0] as f32, point[1] as f32, point[2] as f32, 0.0]
        } else {
            [0.0, 0.0, 0.0, -1.0]
        };
        stored.iter().for_each(|c| out.extend(c.to_le_bytes()));
    }
    out.resize(out.len().div_ceil(BLOCK_BYTES) * BLOCK_BYTES, 0);
    out
}

/// The recording as a TRC file (tab-separated, mm), `name` the file name its first line
/// gives. A missing point has empty fields.
pub fn trc_text(recording: &Recording, name: &str) -> String {
    let markers = recording.labels.len();
    let frames = recording.frames();
    let mut out = String::with_capacity(recording.points.len() * 36 + 256);
    let rate = recording.rate_hz;
    let _ = writeln!(out, "PathFileType\t4\t(X/Y/Z)\t{name}");
    let _ = writeln!(
        out,
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames"
    );
    let _ = writeln!(
        out,
        "{rate}\t{rate}\t{frames}\t{markers}\tmm\t{rate}\t{}\t{frames}",
        recording.first_frame
    );
    out.push_str("Frame#\tTime");
    for label in &recording.labels {
        let _ = write!(out, "\t{}\t\t", label.replace(['\t', '\n', '\r'], " "));
    }
    out.push_str("\n\t");
    for marker in 1..=markers {
        let _ = write!(out, "\tX{marker}\tY{marker}\tZ{marker}");
    }
    out.push_str("\n\n");
    if markers == 0 {
        return out;
    }
    for (index, frame) in recording.points.chunks_exact(markers).enumerate() {
        let _ = write!(
            out,
            "{}\t{}",
            recording.first_frame + index as u64,
            recording.time_s(index)
        );
        for point in frame {
            if point.iter().all(|c| c.is_finite()) {
                let _ = write!(out, "\t{}\t{}\t{}", point[0], point[1], point[2]);
            } else {
                out.push_str("\t\t\t");
            }
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::c3d::read_c3d;
    use super::super::trc::read_trc;
    use super::super::{Limits, Recording};
    use super::*;

    fn recording(frames: usize, markers: usize) -> Recording {
        let points = (0..frames * markers)
            .map(|i| {
                if i % 11 == 3 {
                    [f64::NAN; 3]
                } else {
                    let t = i as f64;
                    [t * 0.25, -1000.0 + t, 0.5 * t].map(|c| f64::from(c as f32))
                }
            })
            .collect();
        Recording {
            format: "test".into(),
            rate_hz: 240.0,
            first_frame: 1,
            start_time_s: 0.0,
            labels: (0..markers).map(|m| format!("M{m}")).collect(),
            points,
            warnings: Vec::new(),
        }
    }

    fn assert_same_points(a: &Recording, b: &Recording) {
        assert_eq!(a.labels, b.labels);
        assert_eq!(
            (a.rate_hz, a.first_frame, a.frames()),
            (b.rate_hz, b.first_frame, b.frames())
        );
        for (p, q) in a.points.iter().zip(&b.points) {
            assert_eq!(p.map(f64::to_bits), q.map(f64::to_bits), "{p:?} vs {q:?}");
        }
    }

    #[test]
    fn c3d_and_trc_read_back_as_written() {
        let written = recording(50, 3);
        let c3d = read_c3d(&c3d_bytes(&written), &Limits::default()).unwrap();
        assert_same_points(&written, &c3d);
        assert!(c3d.format.ends_with("units mm"), "{}", c3d.format);
        let trc = read_trc(trc_text(&written, "t.trc").as_bytes(), &Limits::default()).unwrap();
        assert_same_points(&written, &trc);
        assert_eq!(trc.start_time_s, 0.0);
    }

    #[test]
    fn a_take_longer_than_65535_frames_round_trips_through_c3d() {
        let written = recording(70_000, 2);
        let read = read_c3d(&c3d_bytes(&written), &Limits::default()).unwrap();
        assert_same_points(&written, &read);
    }

    #[test]
    fn more_than_255_markers_take_labels2() {
        let written = recording(3, 300);
        let read = read_c3d(&c3d_bytes(&written), &Limits::default()).unwrap();
        assert_same_points(&written, &read);
    }
}
