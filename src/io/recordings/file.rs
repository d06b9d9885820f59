//! Recordings read from disk and written back as frames: the format told from the content
//! (or given), and every reader's error turned into an [`InputError`] that names the file and
//! the line (text formats) or the byte (C3D) at fault.

use std::io::Write;
use std::path::Path;

use super::c3d::{C3dError, check_start, read_c3d};
use super::detect::{Format, detect, is_bag_folder, is_bag_start};
use super::joint_log::JointLog;
use super::motive::read_motive;
use super::point_list::{NameTable, Naming, PointList, read_point_list};
use super::trc::read_trc;
use super::vicon::read_vicon;
use super::{LengthUnit, Limits, ReadError, Recording};
use crate::io::InputError;
use crate::io::lines::{MAX_FILE_BYTES, Shape, read_lines_file, read_shaped};
use crate::limits::MAX_COORDINATE_MM;

/// The columns of a frames file, one row per point per frame.
pub const FRAMES_HEADER: &str = "frame,time_s,marker,x,y,z";

/// Reads the recording at `path` in `format`, or in the format its content shows.
pub fn read_recording(
    path: &Path,
    format: Option<Format>,
    limits: &Limits,
) -> Result<(Format, Recording), InputError> {
    let file = match read_take_file(path, "recording", format, limits, false)? {
        TakeFile::Read(file) => file,
        TakeFile::Bag => unreachable!("bags are looked for only where asked"),
    };
    let format = format.unwrap_or(file.detected);
    parse_recording(&file.bytes, format, path, limits).map(|recording| (format, recording))
}

/// A file that may be a recording, a point list or a measurement file, as read once.
#[derive(Debug, Clone, PartialEq)]
pub struct TakeBytes {
    pub bytes: Vec<u8>,
    /// The format its content shows, told once from its first bytes by [`detect`] (whatever
    /// format the caller gave to read it in).
    pub detected: Format,
}

/// What [`read_take_file`] found.
#[derive(Debug, Clone, PartialEq)]
pub enum TakeFile {
    /// A ROS 2 bag (where bags were looked for): a rosbag2 folder, or a regular file that
    /// begins as a bag's storage file does; no more of it than its first bytes was read.
    Bag,
    Read(TakeBytes),
}

/// The bytes of a file that may be a recording, a point list or a measurement file (`what`
/// names it in errors), read once, so that a pipe or `-` (standard input) works, and its format
/// told once, by [`detect`] from the first bytes, never by opening it again. A C3D file (as
/// `format` says, or its content) is binary, its start checked before the rest is read (so
/// that `/dev/zero` named as C3D is refused at once, not after MAX_FILE_BYTES); any other is
/// read line by line, so that one with no line end is refused at its first overlong line.
/// With `bags`, a ROS 2 bag is told by the same first bytes (in a regular file: a stream is
/// never a bag) or by its folder, whatever `format` says, and not read further.
pub fn read_take_file(
    path: &Path,
    what: &str,
    format: Option<Format>,
    limits: &Limits,
    bags: bool,
) -> Result<TakeFile, InputError> {
    if bags && is_bag_folder(path) {
        return Ok(TakeFile::Bag);
    }
    let regular = || path.metadata().is_ok_and(|m| m.is_file());
    let mut detected = None;
    let mut bag = false;
    let read = read_shaped(path, what, MAX_FILE_BYTES, |head| {
        if bags && is_bag_start(head) && regular() {
            bag = true;
            // Stops the read; the error is never shown.
            return Err(InputError::new(path, "a ROS 2 bag", "read it as a bag"));
        }
        let found = detect(head);
        detected = Some(found);
        match format.unwrap_or(found) {
            Format::C3d => check_start(head)
                .map(|_| Shape::Binary)
                .map_err(|error| c3d_error(path, error)),
            _ => Ok(Shape::Lines(limits.max_line_bytes)),
        }
    });
    if bag {
        return Ok(TakeFile::Bag);
    }
    let bytes = read?;
    Ok(TakeFile::Read(TakeBytes {
        detected: detected.expect("read_shaped looks at the head of every file it reads"),
        bytes,
    }))
}

/// Parses a recording's bytes in `format`; `path` names it in errors.
pub fn parse_recording(
    bytes: &[u8],
    format: Format,
    path: &Path,
    limits: &Limits,
) -> Result<Recording, InputError> {
    let text = |error: ReadError| error.in_file(path);
    let recording = match format {
        Format::C3d => read_c3d(bytes, limits).map_err(|error| c3d_error(path, error)),
        Format::Trc => read_trc(bytes, limits).map_err(text),
        Format::Motive => read_motive(bytes, limits).map_err(text),
        Format::Vicon => read_vicon(bytes, limits).map_err(text),
        Format::Measurements => Err(InputError::new(
            path,
            "this is already an axiscal measurement file (joint, pose, marker, x, y, z), not a recording of frames",
            "solve it as it is; it needs no import",
        )),
        Format::PointList => Err(InputError::new(
            path,
            "this reads as a point list (or no format axiscal knows), not a recording of frames",
            "a recording is C3D, TRC, Motive CSV or Vicon Nexus CSV; name its format if it was not recognised",
        )),
    }?;
    check_coordinates(&recording, path)?;
    Ok(recording)
}

/// Refuses a recording with a point beyond the coordinate range that every input keeps to
/// ([`MAX_COORDINATE_MM`], the README's Limits), naming the first such point: such a take
/// is misread (a C3D scale or a unit that is wrong), and nothing made of it could be solved.
fn check_coordinates(recording: &Recording, path: &Path) -> Result<(), InputError> {
    let markers = recording.labels.len();
    let Some(index) = recording.points.iter().position(|point| {
        point
            .iter()
            .any(|c| c.is_finite() && c.abs() > MAX_COORDINATE_MM)
    }) else {
        return Ok(());
    };
    let point = recording.points[index];
    let frame = recording.first_frame + (index / markers) as u64;
    Err(InputError::new(
        path,
        format!(
            "frame {frame}, marker '{}': the point ({}, {}, {}) mm is beyond the coordinate range of +-{MAX_COORDINATE_MM:e} mm",
            recording.labels[index % markers],
            point[0],
            point[1],
            point[2]
        ),
        "the file's scale or units are wrong (C3D: POINT:SCALE and POINT:UNITS; text exports: their length unit): export it again",
    ))
}

/// Reads a robot controller's joint log at `path`.
pub fn read_joint_log(path: &Path, limits: &Limits) -> Result<JointLog, InputError> {
    let bytes = read_lines_file(path, "joint log", limits.max_line_bytes)?;
    JointLog::read(&bytes, limits).map_err(|error| error.in_file(path))
}

/// Reads the tracker point list at `path`, placing its points by `naming`, in `unit`.
pub fn read_point_list_file(
    path: &Path,
    naming: &Naming,
    unit: LengthUnit,
    limits: &Limits,
) -> Result<PointList, InputError> {
    let bytes = read_lines_file(path, "point list", limits.max_line_bytes)?;
    read_point_list(&bytes, naming, unit, limits).map_err(|error| error.in_file(path))
}

/// Reads a point list's name table (`name,joint,pose,marker`) at `path`.
pub fn read_name_table(path: &Path, limits: &Limits) -> Result<NameTable, InputError> {
    let bytes = read_lines_file(path, "name table", limits.max_line_bytes)?;
    NameTable::read(&bytes, limits).map_err(|error| error.in_file(path))
}

/// The C3D reader's error at its byte.
fn c3d_error(path: &Path, error: C3dError) -> InputError {
    match error {
        C3dError::Malformed {
            offset,
            problem,
            hint,
        } => InputError::new(path, problem, hint).at_byte(offset),
        C3dError::Parameter {
            offset,
            group,
            name,
            problem,
            hint,
        } => InputError::new(path, format!("parameter {group}:{name}: {problem}"), hint)
            .at_byte(offset),
        C3dError::Truncated {
            offset,
            what,
            needed,
            file_len,
        } => InputError::new(
            path,
            format!("{what} would end at byte {needed}, but the file ends at byte {file_len}"),
            "the file is truncated (an interrupted copy or export?) or its counts are wrong",
        )
        .at_byte(offset),
        C3dError::OverLimit {
            what,
            requested,
            limit,
            field,
        } => InputError::new(
            path,
            format!(
                "the file holds {requested} {what}, more than the limit of {limit} (Limits::{field})"
            ),
            "check that the file is a C3D file; a genuine one this large must be split",
        ),
    }
}

/// Every point of every frame as CSV: [`FRAMES_HEADER`], mm, an invalid point with empty
/// x, y and z. Numbers are written in the shortest form that reads back to the same f64.
pub fn frames_csv(recording: &Recording) -> Vec<u8> {
    let markers = recording.labels.len();
    let mut out = Vec::with_capacity(recording.points.len() * 48 + 64);
    // Writing into a Vec cannot fail.
    let _ = writeln!(out, "{FRAMES_HEADER}");
    if markers == 0 {
        return out;
    }
    for (index, frame) in recording.points.chunks_exact(markers).enumerate() {
        let number = recording.first_frame + index as u64;
        let time = recording.time_s(index);
        for (label, point) in recording.labels.iter().zip(frame) {
            let _ = if point.iter().all(|c| c.is_finite()) {
                writeln!(
                    out,
                    "{number},{time},{},{},{},{}",
                    csv_field(label),
                    point[0],
                    point[1],
                    point[2]
                )
            } else {
                writeln!(out, "{number},{time},{},,,", csv_field(label))
            };
        }
    }
    out
}

/// A label as one CSV field: quoted where it holds a comma, a quote or a line end.
pub fn csv_field(label: &str) -> std::borrow::Cow<'_, str> {
    if label.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", label.replace('"', "\"\"")).into()
    } else {
        label.into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn recording() -> Recording {
        Recording {
            format: "test".into(),
            rate_hz: 4.0,
            first_frame: 3,
            start_time_s: 0.5,
            labels: vec!["A".into(), "b,c".into()],
            points: vec![
                [1.0, 2.5, -3.0],
                [f64::NAN; 3],
                [0.1, 0.0, 1e6],
                [4.0, 5.0, 6.0],
            ],
            warnings: Vec::new(),
        }
    }

    #[test]
    fn frames_are_written_one_row_a_point_with_gaps_empty() {
        let text = String::from_utf8(frames_csv(&recording())).unwrap();
        assert_eq!(
            text,
            "frame,time_s,marker,x,y,z\n\
             3,0.5,A,1,2.5,-3\n\
             3,0.5,\"b,c\",,,\n\
             4,0.75,A,0.1,0,1000000\n\
             4,0.75,\"b,c\",4,5,6\n"
        );
    }

    #[test]
    fn errors_name_the_line_and_field_or_the_byte() {
        let path = Path::new("take.trc");
        let error = parse_recording(b"PathFileType\t4\n", Format::Trc, path, &Limits::default())
            .unwrap_err();
        assert!(error.line.is_some(), "{error}");
        let error =
            parse_recording(b"\x02\x50\0\0", Format::C3d, path, &Limits::default()).unwrap_err();
        assert!(
            error.line.is_none() && error.to_string().starts_with("take.trc"),
            "{error}"
        );
        let error = parse_recording(
            b"joint,pose,marker,x,y,z\n",
            Format::Measurements,
            path,
            &Limits::default(),
        )
        .unwrap_err();
        assert!(error.message.contains("measurement file"), "{error}");
    }

    /// The most memory the process has held so far (Linux's VmHWM), in bytes.
    fn peak_memory_bytes() -> u64 {
        let status = std::fs::read_to_string("/proc/self/status").expect("Linux");
        let line = status
            .lines()
            .find(|l| l.starts_with("VmHWM:"))
            .expect("a VmHWM line");
        let kib: u64 = line
            .trim_start_matches("VmHWM:")
            .trim()
            .trim_end_matches("kB")
            .trim()
            .parse()
            .expect("a number of kB");
        kib * 1024
    }

    #[test]
    fn an_endless_input_named_as_c3d_is_refused_at_its_first_bytes() {
        // Before, the C3D header was first checked after the whole file was read: /dev/zero
        // was held to MAX_FILE_BYTES (1 GiB) and then refused.
        let before = peak_memory_bytes();
        let error = read_recording(
            Path::new("/dev/zero"),
            Some(Format::C3d),
            &Limits::default(),
        )
        .unwrap_err();
        assert!(error.message.contains("check byte is 0x00"), "{error}");
        let grown = peak_memory_bytes().saturating_sub(before);
        assert!(
            grown < 64 << 20,
            "the peak memory grew by {grown} bytes reading /dev/zero"
        );
    }
}
