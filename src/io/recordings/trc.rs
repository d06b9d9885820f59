//! TRC marker files: Motion Analysis' track-row-column text format, as Cortex, EVaRT,
//! OpenSim and converters such as Pose2Sim write it.
//!
//! ```text
//! PathFileType  4           (X/Y/Z)    walk.trc
//! DataRate      CameraRate  NumFrames  NumMarkers  Units  OrigDataRate  OrigDataStartFrame  OrigNumFrames
//! 60            60          100        2           mm     60            1                   100
//! Frame#        Time        LASI                   RASI
//!                           X1     Y1    Z1        X2     Y2     Z2
//! 1             0.000       12.5   3.0   880.1     250.2         881.0
//! ```
//!
//! Fields are separated by tabs, or by runs of spaces where the first line has no tab. Where
//! files differ, the reader decides as follows.
//! - **Header**: each value stands under its key (any order, any case). DataRate is the rate,
//!   CameraRate where DataRate is missing; Units is mm, cm, m or in (any spelling
//!   [`LengthUnit`] reads); NumMarkers is the number of markers.
//! - **Names**: the non-empty fields after `Frame#` and `Time`, in order (writers differ in
//!   how many tabs follow a name), all different. There must be NumMarkers of them, but for
//!   one case: Cortex lists names past NumMarkers (its virtual markers, without coordinates)
//!   where its X/Y/Z row numbers NumMarkers markers. Then NumMarkers and the X/Y/Z row are
//!   followed, and the names after them are left out with a warning.
//! - **Coordinate row** (`X1 Y1 Z1 ...`): the first line after the names where it does not
//!   start with a frame number. Blank lines are skipped anywhere.
//! - **Missing points**: a point is missing where any of its three fields is empty, NaN or
//!   past the end of the row.
//! - **NumFrames** is not enforced: Pose2Sim's `Standing_for_Scaling.trc` says 50 and holds 25,
//!   and OpenSim reads it. A difference is stated in [`Recording::format`].

use std::collections::HashMap;

use super::{
    FrameBuilder, LengthUnit, Limits, Line, Lines, ReadError, Recording, Separator, check_markers,
    coordinate, label, number, shown, whole_number,
};

const HEADER_HINT: &str = "a TRC file starts with the lines PathFileType ...; the keys DataRate CameraRate NumFrames NumMarkers Units ...; their values; Frame# Time and the marker names";

/// Reads a TRC file from its bytes (UTF-8 or ASCII; a byte order mark is skipped).
pub fn read_trc(bytes: &[u8], limits: &Limits) -> Result<Recording, ReadError> {
    let mut lines = Lines::new(bytes, limits.max_line_bytes);
    let first = lines.next_required("the PathFileType line", HEADER_HINT)?;
    if !first.text.starts_with(b"PathFileType") {
        return Err(first.error_at(
            1,
            "this is not a TRC file: its first line does not start with PathFileType",
            HEADER_HINT,
        ));
    }
    let separator = if first.text.contains(&b'\t') {
        Separator::Byte(b'\t')
    } else {
        Separator::Whitespace
    };
    let path_fields = first.fields(separator)?;
    if let Some(layout) = path_fields.get(2)
        && !layout.eq_ignore_ascii_case(b"(X/Y/Z)")
    {
        return Err(first.error_at(
            3,
            format!("the points are laid out as {}, not (X/Y/Z)", shown(layout)),
            "export the markers as X/Y/Z positions",
        ));
    }
    let path_type = path_fields
        .get(1)
        .map(|field| label(field))
        .unwrap_or_default();

    let keys = lines.next_required("the line of header keys (DataRate ...)", HEADER_HINT)?;
    let values = lines.next_required("the line of header values", HEADER_HINT)?;
    let header = Header::read(&keys, &values, separator, limits)?;

    let names_line =
        lines.next_required("the line of marker names (Frame# Time ...)", HEADER_HINT)?;
    let names = marker_names(&names_line, separator, limits)?;
    // The X/Y/Z row where the file has one; else the first frame, read with the others.
    let mut first_frame_line = None;
    let mut numbered = None;
    for line in lines.by_ref() {
        let line = line?;
        if line.is_blank() {
            continue;
        }
        let fields = line.fields(separator)?;
        if std::str::from_utf8(&fields[0]).is_ok_and(|text| text.parse::<u64>().is_ok()) {
            first_frame_line = Some(line);
        } else {
            numbered = Some(fields.iter().filter(|field| is_x_heading(field)).count());
        }
        break;
    }
    let mut warnings = Vec::new();
    let labels = kept_names(names, &names_line, header.markers, numbered, &mut warnings)?;
    let markers = labels.len();

    let scale = header.unit.millimetres();
    let mut frames = FrameBuilder::new(markers, header.frames, bytes.len(), limits);
    let mut fields = Vec::new();
    for line in first_frame_line.map(Ok).into_iter().chain(lines) {
        let line = line?;
        if line.is_blank() {
            continue;
        }
        line.split_into(separator, &mut fields)?;
        let frame = whole_number(&fields[0], &line, 1, "the frame number")?;
        if let Some(extra) = fields
            .iter()
            .enumerate()
            .skip(2 + 3 * markers)
            .find(|(_, field)| !field.is_empty())
        {
            return Err(line.error_at(
                extra.0 + 1,
                format!(
                    "a value past the {markers} markers' coordinates: '{}'",
                    shown(extra.1)
                ),
                "give each row Frame#, Time and X Y Z for each marker named on line 4, no more",
            ));
        }
        frames.note_start_time(fields.get(1).map(|field| &field[..]));
        let points = frames.start_frame(frame, &line)?;
        for (marker, point) in points.iter_mut().enumerate() {
            let mut xyz = [0.0; 3];
            let mut present = true;
            for (axis, value) in xyz.iter_mut().enumerate() {
                let column = 2 + 3 * marker + axis;
                match fields.get(column) {
                    Some(field) => match coordinate(field, &line, column + 1)? {
                        Some(read) => *value = read * scale,
                        None => present = false,
                    },
                    None => present = false,
                }
            }
            if present {
                *point = xyz;
            }
        }
    }

    let mut format = format!("TRC (PathFileType {path_type}), units {}", header.unit);
    format += &frames.frame_count_note(header.frames);
    let mut recording = frames.finish(format, header.rate_hz, labels, 1);
    recording.warnings = warnings;
    Ok(recording)
}

/// Whether a field of the X/Y/Z row heads a marker's X: `X` and its number.
fn is_x_heading(field: &[u8]) -> bool {
    matches!(field, [b'X' | b'x', digits @ ..] if !digits.is_empty() && digits.iter().all(u8::is_ascii_digit))
}

/// What the reader needs of lines 2 and 3.
struct Header {
    rate_hz: f64,
    /// NumMarkers.
    markers: usize,
    frames: Option<u64>,
    unit: LengthUnit,
}

impl Header {
    fn read(
        keys: &Line,
        values: &Line,
        separator: Separator,
        limits: &Limits,
    ) -> Result<Self, ReadError> {
        let key_fields = keys.fields(separator)?;
        let value_fields = values.fields(separator)?;
        // The value under `key`, with its 1-based column; None where the key is missing.
        let find = |key: &str| -> Result<Option<(&[u8], usize)>, ReadError> {
            let Some(index) = key_fields
                .iter()
                .position(|field| field.eq_ignore_ascii_case(key.as_bytes()))
            else {
                return Ok(None);
            };
            match value_fields.get(index) {
                Some(value) if !value.is_empty() => Ok(Some((value, index + 1))),
                _ => Err(values.error_at(
                    index + 1,
                    format!("no value under {key}"),
                    format!(
                        "write the value of {key} on line {}, under its key",
                        values.number
                    ),
                )),
            }
        };
        let required = |key: &str| {
            find(key)?
                .ok_or_else(|| keys.error(format!("the header has no {key} key"), HEADER_HINT))
        };

        let (rate_field, rate_column) = match find("DataRate")? {
            Some(rate) => rate,
            None => required("CameraRate")?,
        };
        let rate_hz = number(rate_field, values, rate_column, "the data rate")?;
        if rate_hz <= 0.0 {
            return Err(values.error_at(
                rate_column,
                format!("the data rate is {rate_hz} Hz"),
                "write the rate at which frames were recorded, in Hz, such as 100",
            ));
        }

        let (markers_field, markers_column) = required("NumMarkers")?;
        let markers = whole_number(markers_field, values, markers_column, "NumMarkers")?;
        let markers = usize::try_from(markers).unwrap_or(usize::MAX);
        check_markers(markers, limits, values, Some(markers_column))?;

        let frames = match find("NumFrames")? {
            Some((field, column)) => {
                let frames = whole_number(field, values, column, "NumFrames")?;
                if frames > limits.max_frames {
                    return Err(values.error_at(
                        column,
                        format!(
                            "NumFrames is {frames}, more than the limit of {} (Limits::max_frames)",
                            limits.max_frames
                        ),
                        "if the file is genuine, read it with a larger limit",
                    ));
                }
                Some(frames)
            }
            None => None,
        };

        let (unit_field, unit_column) = required("Units")?;
        let unit = std::str::from_utf8(unit_field)
            .ok()
            .and_then(|text| text.parse::<LengthUnit>().ok())
            .ok_or_else(|| {
                values.error_at(
                    unit_column,
                    format!("unknown length unit '{}'", shown(unit_field)),
                    "write Units as mm, cm, m or in",
                )
            })?;

        Ok(Self {
            rate_hz,
            markers,
            frames,
            unit,
        })
    }
}

/// The marker names of line 4 with their 1-based columns, in order.
fn marker_names(
    line: &Line,
    separator: Separator,
    limits: &Limits,
) -> Result<Vec<(String, usize)>, ReadError> {
    let fields = line.fields(separator)?;
    for (index, expected) in ["Frame#", "Time"].into_iter().enumerate() {
        let found = fields.get(index).map_or(&[][..], |field| &field[..]);
        if !found.eq_ignore_ascii_case(expected.as_bytes()) {
            return Err(line.error_at(
                index + 1,
                format!("'{}' where {expected} should be", shown(found)),
                HEADER_HINT,
            ));
        }
    }
    let named = || {
        fields
            .iter()
            .enumerate()
            .skip(2)
            .filter(|(_, field)| !field.is_empty())
    };
    check_markers(named().count(), limits, line, None)?;
    Ok(named()
        .map(|(index, field)| (label(field), index + 1))
        .collect())
}

/// The names of the NumMarkers (`markers`) markers, checked for repeats. More names than
/// that are accepted where the X/Y/Z row numbers `markers` markers too (`numbered`, the X
/// headings it has): the rest are named in a warning and left out.
fn kept_names(
    mut names: Vec<(String, usize)>,
    line: &Line,
    markers: usize,
    numbered: Option<usize>,
    warnings: &mut Vec<String>,
) -> Result<Vec<String>, ReadError> {
    let count = names.len();
    if count > markers && numbered == Some(markers) && markers > 0 {
        let extra: Vec<&str> = names[markers..]
            .iter()
            .map(|(name, _)| name.as_str())
            .collect();
        let shown_extra = if extra.len() > 3 {
            format!("{}, ...", extra[..3].join(", "))
        } else {
            extra.join(", ")
        };
        warnings.push(format!(
            "line {} names {count} markers where NumMarkers and the X/Y/Z row say {markers}: \
             the {} names after the first {markers} ({shown_extra}) have no coordinates and are left out",
            line.number,
            extra.len()
        ));
        names.truncate(markers);
    } else if count != markers {
        let row = match numbered {
            Some(numbered) => format!(" and the X/Y/Z row numbers {numbered}"),
            None => String::new(),
        };
        return Err(line.error(
            format!("NumMarkers says {markers} markers but this line names {count}{row}"),
            "name each marker once on this line, and make NumMarkers their number",
        ));
    }
    if count == 0 {
        return Err(line.error("the file names no markers", "export at least one marker"));
    }
    let mut columns: HashMap<&str, usize> = HashMap::with_capacity(names.len());
    for (name, column) in &names {
        if let Some(earlier) = columns.insert(name, *column) {
            return Err(line.error_at(
                *column,
                format!("marker '{name}' is named twice, also in column {earlier}"),
                "give every marker its own name",
            ));
        }
    }
    Ok(names.into_iter().map(|(name, _)| name).collect())
}

#[cfg(test)]
mod tests {
    use super::super::damaged_copies;
    use super::*;

    const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/recordings/");

    fn read(text: &str) -> Result<Recording, ReadError> {
        read_trc(text.as_bytes(), &Limits::default())
    }

    fn error_at(text: &str) -> (u64, Option<usize>) {
        let error = read(text).expect_err("the file is broken");
        (error.line, error.column)
    }

    const SMALL: &str = "PathFileType\t4\t(X/Y/Z)\tsmall.trc\n\
        DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n\
        100.00\t100.00\t3\t2\tmm\t100.00\t1\t3\n\
        Frame#\tTime\tA\t\t\tB\t\t\n\
        \t\tX1\tY1\tZ1\tX2\tY2\tZ2\n\
        \n\
        1\t0.00\t1.0\t2.0\t3.0\t4.0\t5.0\t6.0\n\
        2\t0.01\t1.5\t\t3.5\t4.5\t5.5\t6.5\n\
        3\t0.02\t1.0\t2.0\t3.0\n";

    #[test]
    fn reads_a_tab_separated_file() {
        let recording = read(SMALL).unwrap();
        assert_eq!(recording.format, "TRC (PathFileType 4), units mm");
        assert_eq!(recording.rate_hz, 100.0);
        assert_eq!(recording.first_frame, 1);
        assert_eq!(recording.labels, ["A", "B"]);
        assert_eq!(recording.points.len(), 6);
        assert_eq!(recording.points[0], [1.0, 2.0, 3.0]);
        assert_eq!(recording.points[1], [4.0, 5.0, 6.0]);
        assert!(recording.points[2].iter().all(|v| v.is_nan()), "empty Y");
        assert_eq!(recording.points[3], [4.5, 5.5, 6.5]);
        assert_eq!(recording.points[4], [1.0, 2.0, 3.0]);
        assert!(recording.points[5].iter().all(|v| v.is_nan()), "cut short");
    }

    #[test]
    fn reads_crlf_spaces_and_other_key_orders() {
        let text = "PathFileType 3 (X/Y/Z) x.trc\r\n\
            NumMarkers Units NumFrames CameraRate\r\n\
            1 m 2 50\r\n\
            Frame# Time P\r\n\
            1 0.0 0.001 0.002 0.003\r\n\
            2 0.02 NaN 1 1\r\n";
        let recording = read(text).unwrap();
        assert_eq!(recording.rate_hz, 50.0);
        assert_eq!(recording.format, "TRC (PathFileType 3), units m");
        assert_eq!(recording.points[0], [1.0, 2.0, 3.0]);
        assert!(recording.points[1][0].is_nan());
    }

    #[test]
    fn converts_every_unit() {
        for (unit, mm) in [("mm", 1.0), ("cm", 10.0), ("m", 1000.0), ("in", 25.4)] {
            let text = SMALL.replace("\tmm\t", &format!("\t{unit}\t"));
            let recording = read(&text).unwrap();
            assert_eq!(recording.points[0], [mm, 2.0 * mm, 3.0 * mm], "{unit}");
        }
    }

    /// After Cortex 8's walk.trc: more names than NumMarkers, an X/Y/Z row that numbers
    /// NumMarkers markers, and empty fields under the extra names.
    #[test]
    fn follows_num_markers_and_the_coordinate_row_past_extra_names() {
        let text = SMALL
            .replace("\tB\t\t\n", "\tB\t\t\tV_1\t\t\tV_2\t\t\tV_1\t\t\n")
            .replace("4.0\t5.0\t6.0\n", "4.0\t5.0\t6.0\t\t\t\t\t\n");
        let recording = read(&text).unwrap();
        assert_eq!(recording.labels, ["A", "B"]);
        assert_eq!(recording.points[1], [4.0, 5.0, 6.0]);
        assert_eq!(
            recording.warnings,
            [
                "line 4 names 5 markers where NumMarkers and the X/Y/Z row say 2: the 3 names after the first 2 (V_1, V_2, V_1) have no coordinates and are left out"
            ]
        );
        assert!(read(SMALL).unwrap().warnings.is_empty());
        // An X/Y/Z row that numbers the extra names too leaves NumMarkers alone: refused.
        let numbered = text.replace("Z2\n", "Z2\tX3\tY3\tZ3\n");
        let error = read(&numbered).unwrap_err();
        assert_eq!((error.line, error.column), (4, None));
        assert!(
            error.problem.contains(
                "NumMarkers says 2 markers but this line names 5 and the X/Y/Z row numbers 3"
            ),
            "{error}"
        );
        // A value under an extra name is refused where it stands.
        let valued = text.replace("6.0\t\t\t\t\t\n", "6.0\t7\t\t\t\t\n");
        assert_eq!(error_at(&valued), (7, Some(9)));
    }

    #[test]
    fn states_a_frame_count_that_differs() {
        let text = SMALL.replace("100.00\t3\t2", "100.00\t5\t2");
        assert_eq!(
            read(&text).unwrap().format,
            "TRC (PathFileType 4), units mm; the header says 5 frames, the file holds 3"
        );
    }

    #[test]
    fn errors_name_line_and_column() {
        let bad_number = SMALL.replace("4.5\t5.5", "4.5\tfive");
        assert_eq!(error_at(&bad_number), (8, Some(7)));
        let crlf = bad_number.replace('\n', "\r\n");
        assert_eq!(error_at(&crlf), (8, Some(7)));
        assert_eq!(
            error_at(&SMALL.replace("\tmm\t", "\tfurlong\t")),
            (3, Some(5))
        );
        assert_eq!(
            error_at(&SMALL.replace("100.00\t100.00", "-1\t100.00")),
            (3, Some(1))
        );
        assert_eq!(error_at(&SMALL.replace("\t2\tmm", "\t3\tmm")), (4, None));
        assert_eq!(error_at(&SMALL.replace("\tB\t", "\tA\t")), (4, Some(6)));
        assert_eq!(error_at(&SMALL.replace("Frame#", "Frame")), (4, Some(1)));
        assert_eq!(error_at(&SMALL.replace("\n3\t", "\n4\t")), (9, Some(1)));
        assert_eq!(
            error_at(&SMALL.replace("3.0\n", "3.0\t\t\t\t7\n")),
            (9, Some(9))
        );
        assert_eq!(
            error_at(&SMALL.replace("(X/Y/Z)", "(X/Y/Z/R)")),
            (1, Some(3))
        );
        assert_eq!(error_at("Path\n"), (1, Some(1)));
        assert_eq!(error_at("PathFileType\t4\n\n"), (3, None));
        let no_units = SMALL.replace("\tUnits\t", "\tUnit\t");
        assert_eq!(error_at(&no_units), (2, None));
        let no_value = "PathFileType\t4\nDataRate\tNumMarkers\tUnits\n100\t1\n";
        assert_eq!(error_at(no_value), (3, Some(3)));
    }

    #[test]
    fn limits_are_checked_before_allocating() {
        let few = Limits {
            max_points: 1,
            ..Limits::default()
        };
        let error = read_trc(SMALL.as_bytes(), &few).unwrap_err();
        assert_eq!((error.line, error.column), (3, Some(4)));
        let text = SMALL.replace("100.00\t3\t2", "100.00\t99999999999\t2");
        assert_eq!(error_at(&text), (3, Some(3)));
    }

    /// A real file: the reference CSV was written by the trc-data-reader package
    /// (tests/data/recordings/README.md).
    fn matches_reference(trc: &str, reference: &str) {
        let bytes = std::fs::read(format!("{DATA}{trc}")).expect("vendored sample");
        let recording = read_trc(&bytes, &Limits::default()).expect("reads");
        let reference = std::fs::read_to_string(format!("{DATA}{reference}")).expect("reference");
        let markers = recording.labels.len();
        let mut rows = 0;
        for (index, row) in reference.lines().skip(1).enumerate() {
            let fields: Vec<&str> = row.split(',').collect();
            let frame: u64 = fields[0].parse().unwrap();
            let marker = &recording.labels[index % markers];
            assert_eq!(fields[2], marker, "row {index}");
            let point = recording.points
                [(frame - recording.first_frame) as usize * markers + index % markers];
            for axis in 0..3 {
                let expected: f64 = fields[3 + axis].parse().unwrap();
                assert!(
                    (point[axis] - expected).abs() <= 1e-6
                        || (point[axis].is_nan() && expected.is_nan()),
                    "frame {frame} {marker}: {point:?} against {row}"
                );
            }
            rows += 1;
        }
        assert_eq!(rows, recording.points.len());
    }

    #[test]
    fn reads_pose2sim_files_as_trc_data_reader_does() {
        matches_reference(
            "pose2sim_Balancing_for_IK.trc",
            "pose2sim_Balancing_for_IK.reference.csv",
        );
        matches_reference(
            "pose2sim_Standing_for_Scaling.trc",
            "pose2sim_Standing_for_Scaling.reference.csv",
        );
        let bytes =
            std::fs::read(format!("{DATA}pose2sim_Standing_for_Scaling.trc")).expect("vendored");
        let recording = read_trc(&bytes, &Limits::default()).unwrap();
        assert_eq!(
            recording.format,
            "TRC (PathFileType 4), units m; the header says 50 frames, the file holds 25"
        );
        assert_eq!((recording.rate_hz, recording.labels.len()), (60.0, 21));
    }

    #[test]
    fn no_damaged_input_panics() {
        for bytes in damaged_copies(SMALL.as_bytes(), 5000) {
            let _ = read_trc(&bytes, &Limits::default());
        }
    }
}
