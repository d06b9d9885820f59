//! OptiTrack Motive CSV exports: the positions of markers, by name.
//!
//! ```text
//! Format Version,1.23,Take Name,bracket,Capture Frame Rate,120.000000,Export Frame Rate,120.000000,...,Length Units,Meters,Coordinate Space,Global
//!
//! ,Type,Rigid Body,Rigid Body,...,Rigid Body Marker,...,Marker,Marker,Marker
//! ,Name,Bracket,Bracket,...,Bracket:Marker1,...,Bracket:Marker1,Bracket:Marker1,Bracket:Marker1
//! ,ID,1,1,...,1,...,2,2,2
//! ,,Rotation,Rotation,...,Position,...,Marker Quality,Position,Position,Position
//! Frame,Time (Seconds),X,Y,...,X,...,,X,Y,Z
//! 0,0.000000,0.01,...
//! ```
//!
//! Where exports differ, the reader decides as follows.
//! - **Header rows** are told apart by the label in their first or second field (`Type`,
//!   `Name`, `ID`; others, such as Motive 3's `Parent`, are skipped). The last row with neither
//!   field filled is the Position/Rotation row, and the header ends at the row that starts
//!   with `Frame` (its time column is `Time (Seconds)`, or `Time` in Motive 1.x). Motive 1.x
//!   (format 1.21) writes no labels at all: there the unlabelled rows before the
//!   Position/Rotation row are Type, Name and ID, in that order.
//! - **Kept** are the columns of Type `Marker` or `Rigid Body Marker` that the
//!   Position/Rotation row calls `Position`, with axis X, Y or Z; one marker is the run of
//!   such columns with one type, name and ID. Rigid-body rotations and positions, Marker
//!   Quality and Mean Marker Error are skipped.
//! - **Labels** come from the Name row. A rigid-body marker (where the rigid body's solve
//!   puts the marker) that has a measured marker's name is labelled `NAME (rigid body)`, so
//!   that labels stay unique.
//! - **Units**: Length Units (Meters, Centimeters, Millimeters, Inches); where the file does
//!   not say, meters, Motive's default, as [`Recording::format`] states.
//! - **Rate**: Export Frame Rate, else Capture Frame Rate.
//! - **Frames** count up by one. Total Exported Frames is not enforced; a difference is
//!   stated in [`Recording::format`].
//! - **Missing points**: an empty field, or a row that ends before the marker's columns.

use std::borrow::Cow;
use std::collections::{HashMap, HashSet};

use super::{
    FrameBuilder, LengthUnit, Limits, Line, Lines, ReadError, Recording, Separator, check_markers,
    coordinate, label, number, shown, whole_number,
};

const COMMA: Separator = Separator::Byte(b',');
const HEADER_HINT: &str = "export the take from Motive as CSV: a line of Format Version and other settings, a blank line, the Type, Name and ID rows, the Position/Rotation row and Frame,Time (Seconds),X,Y,Z,... (Frame,Time,X,Y,Z,... in Motive 1.x)";
/// Header rows a Motive export has at most (Motive 3 has six); more means this is no export.
const MAX_HEADER_ROWS: usize = 12;

/// Reads a Motive CSV export from its bytes (UTF-8 or ASCII; a byte order mark is skipped).
pub fn read_motive(bytes: &[u8], limits: &Limits) -> Result<Recording, ReadError> {
    let mut lines = Lines::new(bytes, limits.max_line_bytes);
    let first = lines.next_required("the Format Version line", HEADER_HINT)?;
    let settings = Settings::read(&first)?;
    let header = Header::read(&mut lines)?;
    let markers = header.markers(limits)?;
    let labels: Vec<String> = markers.iter().map(|marker| marker.label.clone()).collect();

    let scale = settings.unit.millimetres();
    let mut frames = FrameBuilder::new(markers.len(), settings.frames, bytes.len(), limits);
    let mut fields = Vec::new();
    for line in lines {
        let line = line?;
        if line.is_blank() {
            continue;
        }
        line.split_into(COMMA, &mut fields)?;
        let frame = whole_number(&fields[0], &line, 1, "the frame number")?;
        frames.note_start_time(fields.get(1).map(|field| &field[..]));
        let points = frames.start_frame(frame, &line)?;
        for (marker, point) in markers.iter().zip(points.iter_mut()) {
            let mut xyz = [0.0; 3];
            let mut present = true;
            for (value, &column) in xyz.iter_mut().zip(&marker.columns) {
                let read = match fields.get(column) {
                    Some(field) => coordinate(field, &line, column + 1)?,
                    None => None,
                };
                match read {
                    Some(read) => *value = read * scale,
                    None => present = false,
                }
            }
            if present {
                *point = xyz;
            }
        }
    }

    let mut format = format!(
        "Motive CSV (format version {}), units {}",
        settings.version, settings.unit
    );
    if !settings.unit_stated {
        format += " (the file does not say: Motive's default)";
    }
    if let Some(space) = &settings.coordinate_space
        && !space.eq_ignore_ascii_case("global")
    {
        format += &format!(", coordinate space {space}");
    }
    format += &frames.frame_count_note(settings.frames);
    Ok(frames.finish(format, settings.rate_hz, labels, 0))
}

/// What the reader needs of the first line's pairs of setting and value.
struct Settings {
    version: String,
    rate_hz: f64,
    unit: LengthUnit,
    unit_stated: bool,
    coordinate_space: Option<String>,
    frames: Option<u64>,
}

impl Settings {
    fn read(line: &Line) -> Result<Self, ReadError> {
        let fields = line.fields(COMMA)?;
        if !fields[0].eq_ignore_ascii_case(b"Format Version") {
            return Err(line.error_at(
                1,
                "this is not a Motive export: its first line does not start with Format Version",
                HEADER_HINT,
            ));
        }
        // The value of `key` and its 1-based column.
        let find = |key: &str| {
            fields
                .chunks(2)
                .enumerate()
                .find(|(_, pair)| pair[0].eq_ignore_ascii_case(key.as_bytes()))
                .and_then(|(index, pair)| Some((pair.get(1)?.as_ref(), 2 * index + 2)))
        };
        let version = find("Format Version").map_or_else(String::new, |(value, _)| label(value));

        let Some((rate, rate_column)) = find("Export Frame Rate")
            .filter(|(value, _)| !value.is_empty())
            .or_else(|| find("Capture Frame Rate"))
        else {
            return Err(line.error(
                "the first line gives no Export Frame Rate or Capture Frame Rate",
                HEADER_HINT,
            ));
        };
        let rate_hz = number(rate, line, rate_column, "the frame rate")?;
        if rate_hz <= 0.0 {
            return Err(line.error_at(
                rate_column,
                format!("the frame rate is {rate_hz} Hz"),
                "export the take again: its frame rate must be positive",
            ));
        }

        let (unit, unit_stated) = match find("Length Units") {
            Some((value, column)) => {
                let unit = std::str::from_utf8(value)
                    .ok()
                    .and_then(|text| text.parse::<LengthUnit>().ok())
                    .ok_or_else(|| {
                        line.error_at(
                            column,
                            format!("unknown length unit '{}'", shown(value)),
                            "export with Length Units of Meters, Centimeters or Millimeters",
                        )
                    })?;
                (unit, true)
            }
            None => (LengthUnit::Metre, false),
        };

        let frames = match find("Total Exported Frames") {
            Some((value, column)) if !value.is_empty() => {
                Some(whole_number(value, line, column, "Total Exported Frames")?)
            }
            _ => None,
        };

        Ok(Self {
            version,
            rate_hz,
            unit,
            unit_stated,
            coordinate_space: find("Coordinate Space").map(|(value, _)| label(value)),
            frames,
        })
    }
}

/// The header rows, each as its fields.
struct Header<'a> {
    types: Option<(Line<'a>, Vec<Cow<'a, [u8]>>)>,
    names: Option<(Line<'a>, Vec<Cow<'a, [u8]>>)>,
    ids: Vec<Cow<'a, [u8]>>,
    kinds: Option<Vec<Cow<'a, [u8]>>>,
    axes: (Line<'a>, Vec<Cow<'a, [u8]>>),
}

/// A marker as the header rows give it: its (type, name, ID), its first column and its X, Y,
/// Z columns (0-based) as they are found.
struct FoundMarker<'h> {
    key: (&'h [u8], &'h [u8], &'h [u8]),
    first_column: usize,
    columns: [Option<usize>; 3],
}

/// One marker's label and the columns (0-based) of its X, Y and Z.
struct MarkerColumns {
    label: String,
    columns: [usize; 3],
}

impl<'a> Header<'a> {
    fn read(lines: &mut Lines<'a>) -> Result<Self, ReadError> {
        let mut types = None;
        let mut names = None;
        let mut ids = Vec::new();
        let mut unlabelled = Vec::new();
        for _ in 0..MAX_HEADER_ROWS {
            let line =
                lines.next_required("the Frame,Time (Seconds),X,Y,Z,... row", HEADER_HINT)?;
            if line.is_blank() {
                continue;
            }
            let fields = line.fields(COMMA)?;
            if fields[0].eq_ignore_ascii_case(b"Frame") {
                let kinds = unlabelled.pop().map(|(_, fields)| fields);
                if types.is_none() && names.is_none() && unlabelled.len() >= 2 {
                    // Motive 1.x: Type, Name and ID without their labels.
                    let mut rows = unlabelled.into_iter();
                    types = rows.next();
                    names = rows.next();
                    ids = rows.next().map(|(_, fields)| fields).unwrap_or_default();
                }
                return Ok(Self {
                    types,
                    names,
                    ids,
                    kinds,
                    axes: (line, fields),
                });
            }
            let row_label = if fields[0].is_empty() {
                fields.get(1).map_or(&[][..], |field| &field[..])
            } else {
                &fields[0][..]
            };
            match row_label.to_ascii_lowercase().as_slice() {
                b"" => unlabelled.push((line, fields)),
                b"type" => types = Some((line, fields)),
                b"name" => names = Some((line, fields)),
                b"id" => ids = fields,
                _ => {}
            }
        }
        Err(ReadError::new(
            lines.last_number(),
            None,
            format!(
                "no Frame,Time (Seconds),X,Y,Z,... row in the first {MAX_HEADER_ROWS} rows after the settings"
            ),
            HEADER_HINT,
        ))
    }

    /// The markers whose positions the export holds, in column order.
    fn markers(&self, limits: &Limits) -> Result<Vec<MarkerColumns>, ReadError> {
        let (axes_line, axes) = &self.axes;
        let missing_row = |row: &str| {
            axes_line.error(
                format!("the header has no {row} row above this one"),
                HEADER_HINT,
            )
        };
        let (_, types) = self.types.as_ref().ok_or_else(|| missing_row("Type"))?;
        let (names_line, names) = self.names.as_ref().ok_or_else(|| missing_row("Name"))?;
        let kinds = self
            .kinds
            .as_ref()
            .ok_or_else(|| missing_row("Position/Rotation"))?;

        let mut found: Vec<FoundMarker> = Vec::new();
        for (column, axis) in axes.iter().enumerate().skip(2) {
            let kind = cell(types, column);
            let is_marker = kind.eq_ignore_ascii_case(b"Marker")
                || kind.eq_ignore_ascii_case(b"Rigid Body Marker");
            if !is_marker || !cell(kinds, column).eq_ignore_ascii_case(b"Position") {
                continue;
            }
            let Some(axis) = [b"X", b"Y", b"Z"]
                .iter()
                .position(|letter| axis.eq_ignore_ascii_case(*letter))
            else {
                continue;
            };
            let key = (kind, cell(names, column), cell(&self.ids, column));
            match found.last_mut() {
                Some(last) if last.key == key && last.columns[axis].is_none() => {
                    last.columns[axis] = Some(column);
                }
                _ => {
                    let mut columns = [None; 3];
                    columns[axis] = Some(column);
                    found.push(FoundMarker {
                        key,
                        first_column: column,
                        columns,
                    });
                }
            }
        }
        check_markers(found.len(), limits, axes_line, None)?;
        if found.is_empty() {
            return Err(axes_line.error(
                "this export holds no marker positions",
                "export from Motive with Markers (or Rigid Body Markers) ticked",
            ));
        }

        let measured: HashSet<&[u8]> = found
            .iter()
            .filter(|marker| marker.key.0.eq_ignore_ascii_case(b"Marker"))
            .map(|marker| marker.key.1)
            .collect();
        let mut columns_of: HashMap<String, usize> = HashMap::with_capacity(found.len());
        let mut markers = Vec::with_capacity(found.len());
        for FoundMarker {
            key: (kind, name, _),
            first_column,
            columns,
        } in found
        {
            let [Some(x), Some(y), Some(z)] = columns else {
                let lacking =
                    ["X", "Y", "Z"][columns.iter().position(Option::is_none).unwrap_or(0)];
                return Err(axes_line.error_at(
                    first_column + 1,
                    format!("marker '{}' has no {lacking} column", shown(name)),
                    "export the marker's X, Y and Z positions side by side",
                ));
            };
            if name.is_empty() {
                return Err(names_line.error_at(
                    first_column + 1,
                    "a marker's columns have no name in the Name row",
                    "label the marker in Motive before exporting",
                ));
            }
            let mut marker_label = label(name);
            if kind.eq_ignore_ascii_case(b"Rigid Body Marker") && measured.contains(&name) {
                marker_label += " (rigid body)";
            }
            if let Some(earlier) = columns_of.insert(marker_label.clone(), first_column + 1) {
                return Err(names_line.error_at(
                    first_column + 1,
                    format!("marker '{marker_label}' is named twice, also in column {earlier}"),
                    "give every marker its own name in Motive before exporting",
                ));
            }
            markers.push(MarkerColumns {
                label: marker_label,
                columns: [x, y, z],
            });
        }
        Ok(markers)
    }
}

/// The field in `column` of a header row; empty past the row's end.
fn cell<'r>(row: &'r [Cow<'_, [u8]>], column: usize) -> &'r [u8] {
    row.get(column).map_or(&[][..], |field| &field[..])
}

#[cfg(test)]
mod tests {
    use super::super::damaged_copies;
    use super::*;

    /// Hand-written after Motive 2's layout: a rigid body with one marker, that marker as
    /// measured, and an unlabeled marker.
    const EXPORT: &str = "Format Version,1.23,Take Name,bracket,Take Notes,,Capture Frame Rate,240.000000,Export Frame Rate,120.000000,Capture Start Time,2024-01-01 10.00.00.000 AM,Total Frames in Take,3,Total Exported Frames,3,Rotation Type,Quaternion,Length Units,Meters,Coordinate Space,Global\n\
        \n\
        ,Type,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body Marker,Rigid Body Marker,Rigid Body Marker,Rigid Body Marker,Marker,Marker,Marker,Marker,Marker,Marker\n\
        ,Name,Bracket,Bracket,Bracket,Bracket,Bracket,Bracket,Bracket,Bracket,Bracket:M1,Bracket:M1,Bracket:M1,Bracket:M1,Bracket:M1,Bracket:M1,Bracket:M1,Unlabeled 1000,Unlabeled 1000,Unlabeled 1000\n\
        ,ID,1,1,1,1,1,1,1,1,1,1,1,1,2,2,2,3,3,3\n\
        ,,Rotation,Rotation,Rotation,Rotation,Position,Position,Position,Mean Marker Error,Position,Position,Position,Marker Quality,Position,Position,Position,Position,Position,Position\n\
        Frame,Time (Seconds),X,Y,Z,W,X,Y,Z,,X,Y,Z,,X,Y,Z,X,Y,Z\n\
        0,0.000000,0,0,0,1,0.5,0.6,0.7,0.0001,0.1,0.2,0.3,1,0.101,0.201,0.301,1,2,3\n\
        1,0.008333,0,0,0,1,0.5,0.6,0.7,0.0001,0.1,0.2,0.3,1,,,,1,2,3\n\
        2,0.016667,0,0,0,1,0.5,0.6,0.7,0.0001,0.1,0.2,0.3,1,0.102,0.202,0.302\n";

    fn read(text: &str) -> Result<Recording, ReadError> {
        read_motive(text.as_bytes(), &Limits::default())
    }

    fn error_at(text: &str) -> (u64, Option<usize>) {
        let error = read(text).expect_err("the export is broken");
        (error.line, error.column)
    }

    fn close(a: [f64; 3], b: [f64; 3]) -> bool {
        a.iter().zip(&b).all(|(a, b)| (a - b).abs() < 1e-9)
    }

    #[test]
    fn reads_marker_positions_only() {
        let recording = read(EXPORT).unwrap();
        assert_eq!(
            recording.format,
            "Motive CSV (format version 1.23), units m"
        );
        assert_eq!(recording.rate_hz, 120.0);
        assert_eq!(recording.first_frame, 0);
        assert_eq!(
            recording.labels,
            ["Bracket:M1 (rigid body)", "Bracket:M1", "Unlabeled 1000"]
        );
        let points = &recording.points;
        assert_eq!(points.len(), 9);
        assert!(close(points[0], [100.0, 200.0, 300.0]));
        assert!(close(points[1], [101.0, 201.0, 301.0]));
        assert!(close(points[2], [1000.0, 2000.0, 3000.0]));
        assert!(points[4][0].is_nan(), "empty fields");
        assert!(close(points[7], [102.0, 202.0, 302.0]));
        assert!(points[8][2].is_nan(), "the row ends early");
    }

    #[test]
    fn reads_motive_3_rows_crlf_and_other_units() {
        let text = "Format Version,1.25,Take Name,t,Capture Frame Rate,100,Length Units,Millimeters,Coordinate Space,Local\r\n\
            \r\n\
            ,Type,Marker,Marker,Marker\r\n\
            ,Name,A,A,A\r\n\
            ,ID,9FE1,9FE1,9FE1\r\n\
            ,Parent,,,\r\n\
            ,,Position,Position,Position\r\n\
            Frame,Time (Seconds),X,Y,Z\r\n\
            7,0.07,1,2,3\r\n";
        let recording = read(text).unwrap();
        assert_eq!(
            recording.format,
            "Motive CSV (format version 1.25), units mm, coordinate space Local"
        );
        assert_eq!((recording.rate_hz, recording.first_frame), (100.0, 7));
        assert_eq!(recording.points, [[1.0, 2.0, 3.0]]);
        let centimetres = text.replace("Millimeters", "Centimeters");
        assert_eq!(read(&centimetres).unwrap().points, [[10.0, 20.0, 30.0]]);
        let unstated = text.replace(",Length Units,Millimeters", "");
        let recording = read(&unstated).unwrap();
        assert_eq!(recording.points, [[1000.0, 2000.0, 3000.0]]);
        assert!(recording.format.contains("Motive's default"));
    }

    /// After Motive 1.x's layout (format 1.21): the Type, Name and ID rows start with two
    /// empty fields, without their labels, and the time column is `Time`.
    #[test]
    fn reads_motive_1_rows_without_labels() {
        let text = "Format Version,1.21,Take Name,t,Capture Frame Rate,120.000000,Export Frame Rate,120.000000,Total Exported Frames,2,Length Units,Meters\r\n\
            \r\n\
            ,,Rigid Body Marker,Rigid Body Marker,Rigid Body Marker,Rigid Body Marker,Marker,Marker,Marker\r\n\
            ,,Body_1,Body_1,Body_1,Body_1,Unlabeled:108,Unlabeled:108,Unlabeled:108\r\n\
            ,,\"CF51\",\"CF51\",\"CF51\",\"CF51\",\"108\",\"108\",\"108\"\r\n\
            ,,Position,Position,Position,Marker Quality,Position,Position,Position\r\n\
            Frame,Time,X,Y,Z,,X,Y,Z\r\n\
            0,0.000000,0.001,0.002,0.003,1,0.5,0.6,0.7\r\n\
            1,0.008333,0.001,0.002,0.003,1,,,,\r\n";
        let recording = read(text).unwrap();
        assert_eq!(recording.labels, ["Body_1", "Unlabeled:108"]);
        assert_eq!(recording.points.len(), 4);
        assert!(close(recording.points[0], [1.0, 2.0, 3.0]));
        assert!(close(recording.points[1], [500.0, 600.0, 700.0]));
        assert!(recording.points[3][0].is_nan());
        // Labelled rows take precedence: a Type row alone does not make the others unlabelled.
        let labelled_type = text.replacen(",,Rigid Body Marker", ",Type,Rigid Body Marker", 1);
        assert_eq!(error_at(&labelled_type), (7, None), "no Name row");
    }

    #[test]
    fn states_a_frame_count_that_differs() {
        let text = EXPORT.replace("Total Exported Frames,3", "Total Exported Frames,4");
        assert!(
            read(&text)
                .unwrap()
                .format
                .ends_with("; the header says 4 frames, the file holds 3")
        );
    }

    #[test]
    fn errors_name_line_and_column() {
        assert_eq!(error_at(&EXPORT.replace("0.101", "zero")), (8, Some(15)));
        let crlf = EXPORT.replace("0.101", "zero").replace('\n', "\r\n");
        assert_eq!(error_at(&crlf), (8, Some(15)));
        assert_eq!(
            error_at(&EXPORT.replace("\n2,0.0166", "\n5,0.0166")),
            (10, Some(1))
        );
        assert_eq!(
            error_at(&EXPORT.replace("Meters", "Furlongs")),
            (1, Some(20))
        );
        assert_eq!(error_at(&EXPORT.replace("120.000000", "-5")), (1, Some(10)));
        assert_eq!(
            error_at(&EXPORT.replace("Format Version", "Format")),
            (1, Some(1))
        );
        assert_eq!(error_at(&EXPORT.replace(",Name,", ",Label,")), (7, None));
        assert_eq!(
            error_at(&EXPORT.replace("Unlabeled 1000", "Bracket:M1")),
            (4, Some(18))
        );
        assert_eq!(
            error_at(&EXPORT.replace(",X,Y,Z\n", ",X,Y,Q\n")),
            (7, Some(18))
        );
        let no_markers = EXPORT
            .replace("Marker,", "Bone,")
            .replace("Marker\n", "Bone\n");
        assert_eq!(error_at(&no_markers), (7, None));
        assert_eq!(error_at(EXPORT.split("Frame,").next().unwrap()), (7, None));
    }

    #[test]
    fn no_damaged_input_panics() {
        for bytes in damaged_copies(EXPORT.as_bytes(), 5000) {
            let _ = read_motive(&bytes, &Limits::default());
        }
    }
}
