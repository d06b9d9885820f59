//! The one reader of input files: every text input read line by line (the measurement and
//! validation CSVs, point lists and name tables, TRC, Motive and Vicon CSVs, joint logs) is
//! read by [`read_lines_file`], every text read whole (URDF, xacro, JSON) by [`read_text`],
//! a recording by [`read_shaped`]; all bound a file's size before reading and refuse an
//! endless input as soon as it breaks its shape. Lines are split by [`Lines`], which bounds a
//! line's length and numbers lines as a text editor shows them (1-based, counting CRLF and LF
//! line ends, blank lines and comment lines alike). Each input is opened once, so that a pipe
//! works (a FIFO, `/dev/stdin`, `<(...)`, and `-` for standard input): a reader that tells a
//! format from the content tells it from the bytes read here.
//!
//! Lines and fields are split here rather than by the csv crate: csv 1.4 gives a record the
//! position where it began looking for it, so after a CRLF line end, a blank line or a
//! comment line its line number is that of an earlier line, and an error must name the line
//! a text editor shows.

mod split;

use std::io::Read;
use std::path::Path;

use crate::io::InputError;
pub use crate::limits::{MAX_FILE_BYTES, MAX_LINE_BYTES};
pub use split::ReadError;
use split::line_too_long;
pub(crate) use split::{
    Line, Lines, Separator, coordinate, label, number, parse_f64, shown, whole_number,
};

/// What a file must look like as it is read, beyond its size, so that an endless input
/// (`/dev/zero`, a pipe that never closes) is refused as soon as it shows it is none of
/// what was asked for, long before [`MAX_FILE_BYTES`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(crate) enum Shape {
    /// Any bytes (C3D).
    #[default]
    Binary,
    /// Text that a parser reads whole (URDF, JSON, scripts): no NUL byte, which no text
    /// format holds.
    Text,
    /// Text read line by line: no line longer than this many bytes (without its line end).
    Lines(usize),
}

/// How many bytes of a file's start a reader sees before it must say what [`Shape`] the
/// file has to have (the whole file when it is shorter).
pub(crate) const HEAD_BYTES: usize = 64 * 1024;

/// The bytes of the text file at `path`, read line by line, `what` naming it in errors
/// ("measurement file"), as [`read_shaped`] reads it: refused as soon as one line is longer
/// than `max_line_bytes`, so that memory stays within about that much for a file that has
/// no line end (`/dev/zero`).
pub fn read_lines_file(
    path: &Path,
    what: &str,
    max_line_bytes: usize,
) -> Result<Vec<u8>, InputError> {
    read_shaped(path, what, MAX_FILE_BYTES, |_| {
        Ok(Shape::Lines(max_line_bytes))
    })
}

/// The bytes of the input file at `path`, `what` naming it in errors: refused without
/// reading when it is a folder or a regular file above `limit` ([`MAX_FILE_BYTES`]), and
/// after reading one byte more than that from anything else. What it reads is checked against
/// the [`Shape`] that `shape` gives for its first [`HEAD_BYTES`] (so that a reader that tells
/// formats by their content can choose, or refuse a file whose start is none of them),
/// chunk by chunk, so that a file that breaks its shape is refused with no more of it in
/// memory than a chunk and a line.
pub(crate) fn read_shaped(
    path: &Path,
    what: &str,
    limit: u64,
    shape: impl FnOnce(&[u8]) -> Result<Shape, InputError>,
) -> Result<Vec<u8>, InputError> {
    let cannot = |error: std::io::Error| {
        InputError::new(
            path,
            format!("cannot read the {what}: {error}"),
            "check the path",
        )
    };
    let too_large = |size: String| {
        InputError::new(
            path,
            format!(
                "the {what} is {size}, more than the limit of {limit} bytes (limits::MAX_FILE_BYTES)"
            ),
            "check that the path names the right file; split a genuine file this large into several",
        )
    };
    let file = open_input(path).map_err(cannot)?;
    let metadata = file.metadata().map_err(cannot)?;
    if metadata.is_dir() {
        return Err(InputError::new(
            path,
            format!("this is a folder, not a {what}"),
            "name the file itself",
        ));
    }
    if metadata.is_file() && metadata.len() > limit {
        return Err(too_large(format!("{} bytes", metadata.len())));
    }
    // A regular file's size is known: room for it and one more chunk (the read that finds
    // its end) reads it with no reallocation.
    let mut bytes = Vec::with_capacity(if metadata.is_file() {
        metadata.len() as usize + CHUNK_BYTES
    } else {
        0
    });
    let mut reader = file.take(limit.saturating_add(1));
    let mut shape = Some(shape);
    let mut checker = ShapeCheck::default();
    loop {
        let start = bytes.len();
        bytes.resize(start + CHUNK_BYTES, 0);
        let read = match reader.read(&mut bytes[start..]) {
            Ok(read) => read,
            Err(error) if error.kind() == std::io::ErrorKind::Interrupted => {
                bytes.truncate(start);
                continue;
            }
            Err(error) => return Err(cannot(error)),
        };
        bytes.truncate(start + read);
        let ended = read == 0;
        if (ended || bytes.len() >= HEAD_BYTES)
            && let Some(decide) = shape.take()
        {
            checker.shape = decide(&bytes)?;
        }
        if shape.is_none() {
            checker.check(&bytes).map_err(|error| match error {
                ShapeError::Nul { byte } => InputError::new(
                    path,
                    format!("the {what} holds a NUL byte, which no text file does"),
                    "check that the path names the right file; a text file saved as UTF-16 must be saved as UTF-8",
                )
                .at_byte(byte as u64),
                ShapeError::Line(error) => error.in_file(path),
            })?;
        }
        if ended {
            break;
        }
    }
    if bytes.len() as u64 > limit {
        return Err(too_large(
            "longer than that (it is not a regular file, and did not end)".to_string(),
        ));
    }
    Ok(bytes)
}

/// Bytes read at a time.
const CHUNK_BYTES: usize = 64 * 1024;

/// Whether `path` names the standard stream, as `-` does by the command-line convention
/// (standard input for an input, standard output for an output).
pub fn is_standard_stream(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// Whether standard input was read already: it can be read only once.
static STANDARD_INPUT_TAKEN: std::sync::atomic::AtomicBool =
    std::sync::atomic::AtomicBool::new(false);

/// The input at `path` opened for reading, once: `-` is standard input (for one input of a
/// run only: a second would read nothing).
fn open_input(path: &Path) -> std::io::Result<std::fs::File> {
    if !is_standard_stream(path) {
        return std::fs::File::open(path);
    }
    if STANDARD_INPUT_TAKEN.swap(true, std::sync::atomic::Ordering::Relaxed) {
        return Err(std::io::Error::other(
            "standard input (-) was read already, for another input of this run; at most one input can be -",
        ));
    }
    use std::os::fd::AsFd;
    // A file of its own on the same stream, so that its size is known when it is a regular
    // file (`< file`) and it is read as any other input.
    Ok(std::fs::File::from(
        std::io::stdin().as_fd().try_clone_to_owned()?,
    ))
}

/// How far [`read_shaped`] has checked a file's bytes against its shape.
#[derive(Debug, Default)]
struct ShapeCheck {
    shape: Shape,
    /// Bytes checked so far.
    checked: usize,
    /// Where the line being read starts.
    line_start: usize,
}

/// A file that breaks its [`Shape`].
enum ShapeError {
    Nul { byte: usize },
    Line(ReadError),
}

impl ShapeCheck {
    /// Checks the bytes past those checked before.
    fn check(&mut self, bytes: &[u8]) -> Result<(), ShapeError> {
        let new = &bytes[self.checked..];
        match self.shape {
            Shape::Binary => {}
            Shape::Text => {
                if let Some(at) = new.iter().position(|&b| b == 0) {
                    return Err(ShapeError::Nul {
                        byte: self.checked + at,
                    });
                }
            }
            Shape::Lines(max_line_bytes) => {
                if let Some(at) = new.iter().rposition(|&b| b == b'\n') {
                    self.line_start = self.checked + at + 1;
                }
                // One byte more for a CR before the line end; a line this long that ends in
                // the bytes read is left to [`Lines`], which gives its length.
                if bytes.len() - self.line_start > max_line_bytes + 1 {
                    let number = 1 + bytes[..self.line_start]
                        .iter()
                        .filter(|&&b| b == b'\n')
                        .count() as u64;
                    return Err(ShapeError::Line(line_too_long(
                        number,
                        None,
                        max_line_bytes,
                    )));
                }
            }
        }
        self.checked = bytes.len();
        Ok(())
    }
}

/// The text of the input file at `path`, read as [`read_shaped`] reads it, with no NUL byte:
/// UTF-8, or an error naming the first byte that is not. For the files read whole by a
/// parser (URDF, JSON).
pub fn read_text(path: &Path, what: &str) -> Result<String, InputError> {
    String::from_utf8(read_shaped(path, what, MAX_FILE_BYTES, |_| {
        Ok(Shape::Text)
    })?)
    .map_err(|error| {
        InputError::new(
            path,
            format!("the {what} is not UTF-8 text"),
            "save the file as UTF-8",
        )
        .at_byte(error.utf8_error().valid_up_to() as u64)
    })
}

#[cfg(test)]
mod tests;
