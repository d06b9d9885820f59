//! A text file's bytes as numbered lines, and a line as fields: the one splitter every
//! line-by-line reader uses, with the error that names the line and field at fault.

use std::borrow::Cow;
use std::path::Path;

use crate::io::InputError;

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
/// given ([`MAX_LINE_BYTES`](super::MAX_LINE_BYTES) by default, `Limits::max_line_bytes` for
/// recordings) ends the file with an error.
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

/// The error for line `number`, longer than `max_line_bytes`: `length` where it is known (a
/// reader that stops reading there does not know it).
pub(super) fn line_too_long(
    number: u64,
    length: Option<usize>,
    max_line_bytes: usize,
) -> ReadError {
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
