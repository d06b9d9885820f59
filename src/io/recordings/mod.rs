//! Readers of the recordings that motion-capture systems and laser trackers write, and what
//! they share: the [`Recording`] the frame-based readers return, the [`Limits`] every reader
//! checks before it allocates, the [`ReadError`] of the text readers (line, column, what was
//! wrong, what to do) and [`LengthUnit`].
//!
//! The text readers split lines themselves rather than through the csv crate: csv 1.4 gives a
//! record the position where it began looking for it, so after a CRLF line end, a blank line
//! or a comment line its line number is that of an earlier line, and an error must name the
//! line a text editor shows.

use std::borrow::Cow;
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

pub use detect::Format;
pub use file::{
    FRAMES_HEADER, csv_field, frames_csv, parse_recording, read_joint_log, read_recording,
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
    /// Bytes in one line of a text file; default 1 MiB, 30 times what 10,000 markers need.
    pub max_line_bytes: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            max_points: 10_000,
            max_frames: 100_000_000,
            max_total_points: 100_000_000,
            max_line_bytes: 1 << 20,
        }
    }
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
/// order mark is skipped, `\r\n` and `\n` end a line, and a line longer than
/// [`Limits::max_line_bytes`] ends the file with an error.
pub(crate) struct Lines<'a> {
    rest: Option<&'a [u8]>,
    number: u64,
    max_line_bytes: usize,
}

impl<'a> Lines<'a> {
    pub(crate) fn new(bytes: &'a [u8], limits: &Limits) -> Self {
        let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
        Self {
            rest: (!bytes.is_empty()).then_some(bytes),
            number: 0,
            max_line_bytes: limits.max_line_bytes,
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
            return Some(Err(ReadError::new(
                self.number,
                None,
                format!(
                    "this line is {} bytes long, more than the limit of {} (Limits::max_line_bytes)",
                    text.len(),
                    self.max_line_bytes
                ),
                "check that the file is the kind of text file it was read as; if it is, read it with a larger limit",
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

fn parse_f64(field: &[u8]) -> Option<f64> {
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
            let expected = first + self.frames;
            if number != expected {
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

    pub(crate) fn frames(&self) -> u64 {
        self.frames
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
mod tests {
    use super::*;

    fn lines(text: &str) -> Vec<(u64, String)> {
        Lines::new(text.as_bytes(), &Limits::default())
            .map(|line| {
                let line = line.expect("within limits");
                (line.number, String::from_utf8_lossy(line.text).into_owned())
            })
            .collect()
    }

    fn fields(text: &str, separator: Separator) -> Result<Vec<String>, ReadError> {
        let line = Line {
            number: 7,
            text: text.as_bytes(),
        };
        Ok(line
            .fields(separator)?
            .iter()
            .map(|field| String::from_utf8_lossy(field).into_owned())
            .collect())
    }

    #[test]
    fn lines_are_numbered_as_an_editor_numbers_them() {
        assert_eq!(
            lines("\u{feff}a\r\n\r\n# c\r\nb\nc"),
            [(1, "a"), (2, ""), (3, "# c"), (4, "b"), (5, "c")].map(|(n, t)| (n, t.to_owned()))
        );
        assert_eq!(lines("a\n"), [(1, "a".to_owned())]);
        assert!(lines("").is_empty());
    }

    #[test]
    fn a_long_line_is_an_error_with_its_number() {
        let limits = Limits {
            max_line_bytes: 3,
            ..Limits::default()
        };
        let mut lines = Lines::new(b"abc\nabcd\nab", &limits);
        assert!(lines.next().is_some_and(|line| line.is_ok()));
        let error = lines.next().and_then(Result::err).expect("too long");
        assert_eq!(error.line, 2);
        assert!(lines.next().is_none());
    }

    #[test]
    fn fields_are_trimmed_and_may_be_quoted() {
        let comma = Separator::Byte(b',');
        assert_eq!(fields(" a , b,,", comma).unwrap(), ["a", "b", "", ""]);
        assert_eq!(
            fields(r#""x, y" ,"say ""hi""",z"#, comma).unwrap(),
            ["x, y", r#"say "hi""#, "z"]
        );
        assert_eq!(
            fields("  a \t b  \"c d\" ", Separator::Whitespace).unwrap(),
            ["a", "b", "c d"]
        );
        assert_eq!(
            fields("a\t\tb\t", Separator::Byte(b'\t')).unwrap(),
            ["a", "", "b", ""]
        );
    }

    #[test]
    fn a_broken_quote_names_its_column() {
        let comma = Separator::Byte(b',');
        let error = fields(r#"a,"b"#, comma).unwrap_err();
        assert_eq!((error.line, error.column), (7, Some(2)));
        let error = fields(r#"a,b,"c"d,e"#, comma).unwrap_err();
        assert_eq!((error.line, error.column), (7, Some(3)));
    }

    #[test]
    fn units_read_symbols_and_names() {
        for (text, unit) in [
            ("mm", LengthUnit::Millimetre),
            ("Millimeters", LengthUnit::Millimetre),
            ("cm", LengthUnit::Centimetre),
            ("centimetres", LengthUnit::Centimetre),
            (" M ", LengthUnit::Metre),
            ("Meters", LengthUnit::Metre),
            ("in", LengthUnit::Inch),
            ("inches", LengthUnit::Inch),
        ] {
            assert_eq!(text.parse::<LengthUnit>(), Ok(unit), "{text}");
        }
        assert_eq!(
            "ft".parse::<LengthUnit>(),
            Err(UnknownUnit("ft".to_owned()))
        );
        assert_eq!(LengthUnit::Inch.millimetres(), 25.4);
    }

    #[test]
    fn an_error_reads_line_column_problem_and_hint() {
        let error = ReadError::new(3, Some(5), "bad", "fix it");
        assert_eq!(error.to_string(), "line 3, column 5: bad\n  hint: fix it");
        let error = ReadError::new(3, None, "bad", "fix it");
        assert_eq!(error.to_string(), "line 3: bad\n  hint: fix it");
    }

    #[test]
    fn frames_must_count_up_by_one() {
        let line = Line {
            number: 9,
            text: b"",
        };
        let mut frames = FrameBuilder::new(2, Some(1_000_000_000), 10, &Limits::default());
        assert!(frames.points.capacity() < 100);
        frames.start_frame(5, &line).unwrap()[1] = [1.0, 2.0, 3.0];
        frames.start_frame(6, &line).unwrap();
        let error = frames.start_frame(8, &line).unwrap_err();
        assert_eq!((error.line, error.column), (9, Some(1)));
        let recording = frames.finish("test".into(), 100.0, vec!["a".into(), "b".into()], 1);
        assert_eq!(recording.first_frame, 5);
        assert_eq!(recording.points.len(), 4);
        assert!(recording.points[0][0].is_nan());
        assert_eq!(recording.points[1], [1.0, 2.0, 3.0]);
    }

    #[test]
    fn frames_stop_at_the_limits() {
        let line = Line {
            number: 1,
            text: b"",
        };
        let limits = Limits {
            max_frames: 2,
            ..Limits::default()
        };
        let mut frames = FrameBuilder::new(1, None, 0, &limits);
        frames.start_frame(1, &line).unwrap();
        frames.start_frame(2, &line).unwrap();
        assert!(frames.start_frame(3, &line).is_err());
        let limits = Limits {
            max_total_points: 5,
            ..Limits::default()
        };
        let mut frames = FrameBuilder::new(3, None, 0, &limits);
        frames.start_frame(1, &line).unwrap();
        assert!(frames.start_frame(2, &line).is_err());
    }
}
