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

use std::borrow::Cow;

use std::io::Read;
use std::path::Path;

use crate::io::InputError;
pub use crate::limits::{MAX_FILE_BYTES, MAX_LINE_BYTES};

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

/// The error for line `number`, longer than `max_line_bytes`: `length` where it is known (a
/// reader that stops reading there does not know it).
fn line_too_long(number: u64, length: Option<usize>, max_line_bytes: usize) -> ReadError {
    ReadError::new(
        number,
        None,
        match length {
            Some(length) => format!(
                "this line is {length} bytes long, more than the limit of {max_line_bytes} (limits::MAX_LINE_BYTES)"
            ),
            None => format!(
                "this line is more than the limit of {max_line_bytes} bytes long (limits::MAX_LINE_BYTES); the file was read no further"
            ),
        },
        "check that the file is the kind of text file it was read as; if it is, read it with a larger limit",
    )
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

/// Why a text file could not be read: where (as a text editor numbers lines), what was
/// wrong and what to do about it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "line {line}{}: {problem}\n  hint: {hint}",
    .column.map_or(String::new(), |column| format!(", column {column}"))
)]
pub struct ReadError {
    /// 1-based, counting every line: CRLF line ends, blank lines and comment lines.
    pub line: u64,
    /// 1-based field number within the line, where one field is at fault.
    pub column: Option<usize>,
    /// What was wrong.
    pub problem: String,
    /// What the user can do about it.
    pub hint: String,
}

impl ReadError {
    pub(crate) fn new(
        line: u64,
        column: Option<usize>,
        problem: impl Into<String>,
        hint: impl Into<String>,
    ) -> Self {
        Self {
            line,
            column,
            problem: problem.into(),
            hint: hint.into(),
        }
    }

    /// The error as an [`InputError`] of the file at `path`, at its line and field.
    pub fn in_file(self, path: &Path) -> InputError {
        let located = InputError::new(path, self.problem, self.hint).at_line(self.line);
        match self.column {
            Some(column) => located.in_column(format!("field {column}")),
            None => located,
        }
    }
}

/// One line of a text file, without its line end.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Line<'a> {
    /// 1-based.
    pub(crate) number: u64,
    pub(crate) text: &'a [u8],
}

/// How a text file separates the fields of a line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Separator {
    Byte(u8),
    /// Runs of spaces and tabs.
    Whitespace,
}

impl<'a> Line<'a> {
    pub(crate) fn is_blank(&self) -> bool {
        self.text.trim_ascii().is_empty()
    }

    /// An error about the whole line.
    pub(crate) fn error(&self, problem: impl Into<String>, hint: impl Into<String>) -> ReadError {
        ReadError::new(self.number, None, problem, hint)
    }

    /// An error about the field in 1-based `column`.
    pub(crate) fn error_at(
        &self,
        column: usize,
        problem: impl Into<String>,
        hint: impl Into<String>,
    ) -> ReadError {
        ReadError::new(self.number, Some(column), problem, hint)
    }

    /// The line's fields, trimmed of spaces. A field that begins with a double quote runs to
    /// its closing quote (`""` in it is one quote), as writers quote names that hold the
    /// separator.
    pub(crate) fn fields(&self, separator: Separator) -> Result<Vec<Cow<'a, [u8]>>, ReadError> {
        let mut fields = Vec::new();
        self.split_into(separator, &mut fields)?;
        Ok(fields)
    }

    /// [`Line::fields`] into a vector kept from line to line, which saves an allocation a row.
    pub(crate) fn split_into(
        &self,
        separator: Separator,
        fields: &mut Vec<Cow<'a, [u8]>>,
    ) -> Result<(), ReadError> {
        fields.clear();
        let text = self.text;
        let is_separator = |byte: u8| match separator {
            Separator::Byte(separator) => byte == separator,
            Separator::Whitespace => byte == b' ' || byte == b'\t',
        };
        let mut start = 0;
        loop {
            if separator == Separator::Whitespace {
                while start < text.len() && is_separator(text[start]) {
                    start += 1;
                }
                if start == text.len() {
                    return Ok(());
                }
            }
            let opening = start
                + text[start..]
                    .iter()
                    .take_while(|&&byte| byte == b' ' && !is_separator(byte))
                    .count();
            let (field, end) = if text.get(opening) == Some(&b'"') {
                self.quoted(opening, fields.len() + 1, &is_separator)?
            } else {
                let end = text[start..]
                    .iter()
                    .position(|&byte| is_separator(byte))
                    .map_or(text.len(), |offset| start + offset);
                (Cow::Borrowed(text[start..end].trim_ascii()), end)
            };
            fields.push(field);
            if end >= text.len() {
                return Ok(());
            }
            start = end + 1;
        }
    }

    /// The quoted field whose opening quote is at `opening`, and where it ends (at the
    /// separator after the closing quote, or at the line's end).
    fn quoted(
        &self,
        opening: usize,
        column: usize,
        is_separator: &dyn Fn(u8) -> bool,
    ) -> Result<(Cow<'a, [u8]>, usize), ReadError> {
        let text = self.text;
        let mut value: Option<Vec<u8>> = None;
        let mut position = opening + 1;
        loop {
            let Some(offset) = text[position..].iter().position(|&byte| byte == b'"') else {
                return Err(self.error_at(
                    column,
                    "a quoted field has no closing quote on this line",
                    "close the quote, or remove it; a quote inside a quoted field is written \"\"",
                ));
            };
            let quote = position + offset;
            if text.get(quote + 1) == Some(&b'"') {
                value
                    .get_or_insert_with(Vec::new)
                    .extend_from_slice(&text[position..=quote]);
                position = quote + 2;
                continue;
            }
            let field = match value {
                Some(mut value) => {
                    value.extend_from_slice(&text[position..quote]);
                    Cow::Owned(value)
                }
                None => Cow::Borrowed(&text[opening + 1..quote]),
            };
            let rest = &text[quote + 1..];
            let end = rest
                .iter()
                .position(|&byte| is_separator(byte))
                .map_or(text.len(), |offset| quote + 1 + offset);
            if !text[quote + 1..end].trim_ascii().is_empty() {
                return Err(self.error_at(
                    column,
                    format!(
                        "text after the closing quote: '{}'",
                        shown(&text[quote + 1..end])
                    ),
                    "quote the whole field, or remove the quotes",
                ));
            }
            return Ok((field, end));
        }
    }
}

/// The lines of a text file, numbered from 1 as a text editor numbers them: a UTF-8 byte
/// order mark is skipped, `\r\n` and `\n` end a line, and a line longer than the limit
/// given ([`MAX_LINE_BYTES`] by default, `Limits::max_line_bytes` for recordings) ends the
/// file with an error.
pub(crate) struct Lines<'a> {
    rest: Option<&'a [u8]>,
    number: u64,
    max_line_bytes: usize,
}

impl<'a> Lines<'a> {
    pub(crate) fn new(bytes: &'a [u8], max_line_bytes: usize) -> Self {
        let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
        Self {
            rest: (!bytes.is_empty()).then_some(bytes),
            number: 0,
            max_line_bytes,
        }
    }

    /// The number of the last line read, 0 before the first.
    pub(crate) fn last_number(&self) -> u64 {
        self.number
    }

    /// The next line that is not blank, or `None` at the end of the file.
    pub(crate) fn next_filled(&mut self) -> Option<Result<Line<'a>, ReadError>> {
        self.find(|line| !matches!(line, Ok(line) if line.is_blank()))
    }

    /// The next line that is not blank, which the format requires: `what` it is, and `hint`
    /// (how the file should start) for a file that ends before it.
    pub(crate) fn next_required(&mut self, what: &str, hint: &str) -> Result<Line<'a>, ReadError> {
        self.next_filled().unwrap_or_else(|| {
            Err(ReadError::new(
                self.last_number() + 1,
                None,
                format!("the file ends before {what}"),
                hint,
            ))
        })
    }
}

impl<'a> Iterator for Lines<'a> {
    type Item = Result<Line<'a>, ReadError>;

    fn next(&mut self) -> Option<Self::Item> {
        let rest = self.rest?;
        let (text, rest) = match rest.iter().position(|&byte| byte == b'\n') {
            Some(end) => (
                &rest[..end],
                Some(&rest[end + 1..]).filter(|r| !r.is_empty()),
            ),
            None => (rest, None),
        };
        self.rest = rest;
        self.number += 1;
        let text = text.strip_suffix(b"\r").unwrap_or(text);
        if text.len() > self.max_line_bytes {
            self.rest = None;
            return Some(Err(line_too_long(
                self.number,
                Some(text.len()),
                self.max_line_bytes,
            )));
        }
        Some(Ok(Line {
            number: self.number,
            text,
        }))
    }
}

/// A field as a message quotes it: lossy UTF-8, at most 40 characters.
pub(crate) fn shown(field: &[u8]) -> String {
    let text = String::from_utf8_lossy(field.trim_ascii());
    match text.char_indices().nth(40) {
        Some((cut, _)) => format!("{}...", &text[..cut]),
        None => text.into_owned(),
    }
}

/// A field as a label: lossy UTF-8 (a file in another encoding keeps its ASCII letters).
pub(crate) fn label(field: &[u8]) -> String {
    String::from_utf8_lossy(field.trim_ascii()).into_owned()
}

pub(crate) fn parse_f64(field: &[u8]) -> Option<f64> {
    std::str::from_utf8(field).ok()?.parse().ok()
}

/// A finite number in the field at `column` of `line`; `what` names it in the message.
pub(crate) fn number(
    field: &[u8],
    line: &Line,
    column: usize,
    what: &str,
) -> Result<f64, ReadError> {
    match parse_f64(field) {
        Some(value) if value.is_finite() => Ok(value),
        _ => Err(line.error_at(
            column,
            format!("{what} '{}' is not a finite number", shown(field)),
            format!("write {what} as a decimal number such as 120 or 0.5"),
        )),
    }
}

/// A whole number in the field at `column` of `line`; `what` names it in the message.
pub(crate) fn whole_number(
    field: &[u8],
    line: &Line,
    column: usize,
    what: &str,
) -> Result<u64, ReadError> {
    std::str::from_utf8(field)
        .ok()
        .and_then(|text| text.parse().ok())
        .ok_or_else(|| {
            line.error_at(
                column,
                format!("{what} '{}' is not a whole number", shown(field)),
                format!("write {what} as a whole number such as 0, 1 or 250"),
            )
        })
}

/// A coordinate in the field at `column` of `line`; `None` where the point is missing (the
/// field is empty or NaN).
pub(crate) fn coordinate(
    field: &[u8],
    line: &Line,
    column: usize,
) -> Result<Option<f64>, ReadError> {
    if field.is_empty() {
        return Ok(None);
    }
    match parse_f64(field) {
        Some(value) if value.is_nan() => Ok(None),
        Some(value) if value.is_finite() => Ok(Some(value)),
        _ => Err(line.error_at(
            column,
            format!("coordinate '{}' is not a number", shown(field)),
            "write a decimal number such as 512.25, or leave the field empty where the point is missing",
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_endless_device_is_read_to_one_byte_past_the_limit_and_refused() {
        let error = read_shaped(Path::new("/dev/zero"), "recording", 4096, |_| {
            Ok(Shape::Binary)
        })
        .expect_err("/dev/zero never ends");
        assert!(
            error.message.contains("more than the limit of 4096 bytes")
                && error.message.contains("not a regular file"),
            "{error}"
        );
    }

    #[test]
    fn an_endless_text_is_refused_at_its_first_overlong_line_not_at_the_size_limit() {
        // Before, /dev/zero was read to MAX_FILE_BYTES (1 GiB in memory) and refused there.
        let error = read_lines_file(Path::new("/dev/zero"), "measurement file", 1000)
            .expect_err("no line end");
        assert_eq!(error.line, Some(1), "{error}");
        assert!(
            error
                .message
                .contains("more than the limit of 1000 bytes long")
                && error.message.contains("read no further"),
            "{error}"
        );
        let error = read_text(Path::new("/dev/zero"), "URDF file").expect_err("NUL bytes");
        assert_eq!(error.byte, Some(0), "{error}");
        assert!(error.message.contains("NUL byte"), "{error}");
    }

    #[test]
    fn the_overlong_line_is_named_by_its_number_and_a_line_at_the_limit_passes() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("long.csv");
        // Longer than a chunk, so that the check runs on more than the head.
        let mut text = "a\r\n\nb\n".to_string() + &"x".repeat(100_000) + "\r\n";
        std::fs::write(&path, &text).expect("written");
        let bytes = read_lines_file(&path, "measurement file", 100_000).expect("at the limit");
        assert_eq!(bytes.len(), text.len());
        text.push_str(&"y".repeat(200_001));
        std::fs::write(&path, &text).expect("written");
        let error = read_lines_file(&path, "measurement file", 100_000).expect_err("too long");
        assert_eq!(error.line, Some(5), "{error}");
    }

    #[test]
    fn a_large_regular_file_is_refused_before_it_is_read() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("big.csv");
        let file = std::fs::File::create(&path).expect("created");
        // Sparse: no disk is used.
        file.set_len(MAX_FILE_BYTES + 1).expect("sized");
        let error =
            read_lines_file(&path, "measurement file", MAX_LINE_BYTES).expect_err("too large");
        assert!(
            error.message.contains(&format!(
                "{} bytes, more than the limit",
                MAX_FILE_BYTES + 1
            )),
            "{error}"
        );
        let error =
            read_lines_file(dir.path(), "measurement file", MAX_LINE_BYTES).expect_err("a folder");
        assert!(error.message.contains("folder"), "{error}");
    }

    #[test]
    fn text_that_is_not_utf8_names_its_byte() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("model.urdf");
        std::fs::write(&path, b"<robot>\xff</robot>").expect("written");
        let error = read_text(&path, "URDF file").expect_err("not UTF-8");
        assert_eq!(error.byte, Some(7), "{error}");
    }
}
