//! Vicon Nexus CSV exports: the marker positions of the Trajectories section.
//!
//! ```text
//! Devices
//! 1000
//! ,,Force Plate 1 - Force,,,...
//! Frame,Sub Frame,Fx,Fy,Fz,...
//! ,,N,N,N,...
//! 1,0,0.1,...
//!
//! Trajectories
//! 100
//! ,,Bracket:M1,,,Bracket:M2,,
//! Frame,Sub Frame,X,Y,Z,X,Y,Z
//! ,,mm,mm,mm,mm,mm,mm
//! 1,0,12.5,40.1,880.0,,,
//! ```
//!
//! Where exports differ, the reader decides as follows.
//! - **Sections**: a line with one field, not a number, starts a section. Sections other
//!   than Trajectories (Devices, Model Outputs, Joints, Segments) are skipped. Trajectories
//!   runs to the next blank line, the next section or the end of the file.
//! - **Markers**: a name in the names row spans the columns up to the next name. Its X, Y and
//!   Z are the columns of that span headed X, Y and Z (Nexus may add velocity and
//!   acceleration columns, X' and X''), in the units of the units row (mm, cm, m, in; the
//!   three must agree). Labels are as written, `Subject:Marker`.
//! - **Frames** count up by one, and Sub Frame must be 0 (trajectories have none).
//! - **Missing points**: an empty field, or a row that ends before the marker's columns.
//! - **The older layout** of Vicon Workstation and early Nexus is read too: a few lines of
//!   `Title`, `Date:` ..., then `TRAJECTORIES`, `100,Hz`, a names row from column 2 without
//!   subject prefixes, `Field #,X,Y,Z,...`, and the frames, with no Sub Frame column and no
//!   units row: its coordinates are taken as mm, Vicon's unit. Model outputs that it stores
//!   as trajectories (Plug-in Gait's joint angles, in degrees) are read as points, as written.
//!
//! ```text
//! TRAJECTORIES
//! 100,Hz
//! ,LFHD,,,RFHD,,
//! Field #,X,Y,Z,X,Y,Z
//! 1,12.5,40.1,880.0,13.1,41.0,879.2
//! ```

use std::borrow::Cow;
use std::collections::HashMap;

use super::{
    FrameBuilder, LengthUnit, Limits, Line, Lines, ReadError, Recording, Separator, check_markers,
    coordinate, label, number, shown, whole_number,
};

const COMMA: Separator = Separator::Byte(b',');
const SECTION_HINT: &str = "a Trajectories section is its name, its rate, a row of Subject:Marker names, Frame,Sub Frame,X,Y,Z,..., a row of units, and one row per frame";

/// Reads the Trajectories of a Nexus CSV export from its bytes (UTF-8 or ASCII; a byte
/// order mark is skipped).
pub fn read_vicon(bytes: &[u8], limits: &Limits) -> Result<Recording, ReadError> {
    let mut lines = Lines::new(bytes, limits.max_line_bytes);
    loop {
        let Some(line) = lines.next() else {
            return Err(ReadError::new(
                lines.last_number().max(1),
                None,
                "the file has no Trajectories section",
                "export CSV from Nexus with the Trajectories option on",
            ));
        };
        let fields = line?.fields(COMMA)?;
        if section_name(&fields).is_some_and(|name| name.eq_ignore_ascii_case(b"Trajectories")) {
            break;
        }
    }

    let rate_line = lines.next_required("the Trajectories rate", SECTION_HINT)?;
    let rate_fields = rate_line.fields(COMMA)?;
    let rate_hz = number(&rate_fields[0], &rate_line, 1, "the trajectory rate")?;
    if rate_hz <= 0.0 {
        return Err(rate_line.error_at(
            1,
            format!("the trajectory rate is {rate_hz} Hz"),
            "export again from Nexus: the line after Trajectories is the rate in Hz",
        ));
    }
    let names_line = lines.next_required("the row of marker names", SECTION_HINT)?;
    let axes_line = lines.next_required("the Frame,Sub Frame,X,Y,Z,... row", SECTION_HINT)?;
    let legacy = axes_line
        .fields(COMMA)?
        .first()
        .is_some_and(|field| field.eq_ignore_ascii_case(b"Field #"));
    let units_line = if legacy {
        None
    } else {
        Some(lines.next_required("the row of units", SECTION_HINT)?)
    };
    let markers = Markers::read(&names_line, &axes_line, units_line.as_ref(), limits)?;

    let mut frames = FrameBuilder::new(markers.labels.len(), None, bytes.len(), limits);
    let mut fields = Vec::new();
    for line in lines {
        let line = line?;
        line.split_into(COMMA, &mut fields)?;
        if line.is_blank() || section_name(&fields).is_some() {
            break;
        }
        let frame = whole_number(&fields[0], &line, 1, "the frame number")?;
        if let Some(sub_frame) = fields.get(1).filter(|field| !legacy && !field.is_empty())
            && whole_number(sub_frame, &line, 2, "the sub frame")? != 0
        {
            return Err(line.error_at(
                2,
                format!("sub frame {} in Trajectories", shown(sub_frame)),
                "export trajectories at their own rate: their rows have sub frame 0",
            ));
        }
        let points = frames.start_frame(frame, &line)?;
        for ((point, columns), scale) in
            points.iter_mut().zip(&markers.columns).zip(&markers.scales)
        {
            let mut xyz = [0.0; 3];
            let mut present = true;
            for (value, &column) in xyz.iter_mut().zip(columns) {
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

    let format = if legacy {
        "Vicon CSV (the older TRAJECTORIES layout), no units row: read as mm".to_owned()
    } else {
        format!(
            "Vicon Nexus CSV (Trajectories), units {}",
            markers.units.join(" and ")
        )
    };
    Ok(frames.finish(format, rate_hz, markers.labels, 1))
}

/// The section that a line of these fields starts (a single field that is no number), if it
/// starts one.
fn section_name<'f>(fields: &'f [Cow<'_, [u8]>]) -> Option<&'f [u8]> {
    let first = &fields[0];
    let alone = fields[1..].iter().all(|field| field.is_empty());
    let is_number = std::str::from_utf8(first).is_ok_and(|text| text.parse::<f64>().is_ok());
    (alone && !first.is_empty() && !is_number).then_some(&first[..])
}

/// The markers of the Trajectories header: labels, 0-based X, Y, Z columns, and mm per unit.
struct Markers {
    labels: Vec<String>,
    columns: Vec<[usize; 3]>,
    scales: Vec<f64>,
    /// The units found, each once, for the format's description.
    units: Vec<&'static str>,
}

impl Markers {
    /// `units` is the units row; `None` in the older layout, which has none (mm) and no Sub
    /// Frame column.
    fn read(
        names: &Line,
        axes: &Line,
        units: Option<&Line>,
        limits: &Limits,
    ) -> Result<Self, ReadError> {
        let name_fields = names.fields(COMMA)?;
        let axis_fields = axes.fields(COMMA)?;
        let unit_fields = match units {
            Some(units) => Some((units, units.fields(COMMA)?)),
            None => None,
        };
        if units.is_some() && !axis_fields[0].eq_ignore_ascii_case(b"Frame") {
            return Err(axes.error_at(
                1,
                format!("'{}' where Frame should be", shown(&axis_fields[0])),
                SECTION_HINT,
            ));
        }
        let first_column = if units.is_some() { 2 } else { 1 };
        let starts: Vec<usize> = (first_column..name_fields.len())
            .filter(|&column| !name_fields[column].is_empty())
            .collect();
        check_markers(starts.len(), limits, names, None)?;
        if starts.is_empty() {
            return Err(names.error("the Trajectories section names no markers", SECTION_HINT));
        }

        let mut markers = Self {
            labels: Vec::with_capacity(starts.len()),
            columns: Vec::with_capacity(starts.len()),
            scales: Vec::with_capacity(starts.len()),
            units: Vec::new(),
        };
        let mut first_columns: HashMap<String, usize> = HashMap::with_capacity(starts.len());
        for (index, &start) in starts.iter().enumerate() {
            let end = starts.get(index + 1).copied().unwrap_or(axis_fields.len());
            let name = label(&name_fields[start]);
            let mut columns = [0; 3];
            for (axis, letter) in ["X", "Y", "Z"].into_iter().enumerate() {
                columns[axis] = (start..end)
                    .find(|&column| {
                        axis_fields
                            .get(column)
                            .is_some_and(|field| field.eq_ignore_ascii_case(letter.as_bytes()))
                    })
                    .ok_or_else(|| {
                        axes.error_at(
                            start + 1,
                            format!("marker '{name}' has no {letter} column"),
                            "export the trajectories' X, Y and Z",
                        )
                    })?;
            }
            let mut unit = None;
            if let Some((units, unit_fields)) = &unit_fields {
                for &column in &columns {
                    let text = unit_fields.get(column).map_or(&[][..], |field| &field[..]);
                    let read = std::str::from_utf8(text)
                        .ok()
                        .and_then(|text| text.parse::<LengthUnit>().ok())
                        .ok_or_else(|| {
                            units.error_at(
                                column + 1,
                                format!("'{}' is not a length unit", shown(text)),
                                "the units row gives each coordinate's unit, such as mm",
                            )
                        })?;
                    if unit.is_some_and(|unit| unit != read) {
                        return Err(units.error_at(
                            column + 1,
                            format!("marker '{name}' has coordinates in two units"),
                            "export every coordinate of a marker in one unit",
                        ));
                    }
                    unit = Some(read);
                }
            }
            let unit = unit.unwrap_or_default();
            if let Some(earlier) = first_columns.insert(name.clone(), start + 1) {
                return Err(names.error_at(
                    start + 1,
                    format!("marker '{name}' is named twice, also in column {earlier}"),
                    "give every marker its own name",
                ));
            }
            if !markers.units.contains(&unit.symbol()) {
                markers.units.push(unit.symbol());
            }
            markers.labels.push(name);
            markers.columns.push(columns);
            markers.scales.push(unit.millimetres());
        }
        Ok(markers)
    }
}

#[cfg(test)]
mod tests {
    use super::super::damaged_copies;
    use super::*;

    /// Hand-written after the layout of a real Nexus 2 export (biomdp's test data): a BOM,
    /// CRLF line ends, and a Devices section before the trajectories.
    const EXPORT: &str = "\u{feff}Devices\r\n\
        1000\r\n\
        ,,Plate - Force,,,Plate - Moment,,\r\n\
        Frame,Sub Frame,Fx,Fy,Fz,Mx,My,Mz\r\n\
        ,,N,N,N,N.mm,N.mm,N.mm\r\n\
        1,0,1,2,3,4,5,6\r\n\
        1,1,1,2,3,4,5,6\r\n\
        \r\n\
        Trajectories\r\n\
        100\r\n\
        ,,Arm:M1,,,Arm:M2,,,,,\r\n\
        Frame,Sub Frame,X,Y,Z,X,Y,Z,X',Y',Z'\r\n\
        ,,mm,mm,mm,mm,mm,mm,mm/s,mm/s,mm/s\r\n\
        11,0,1.5,2.5,3.5,4,5,6,0,0,0\r\n\
        12,0,1.6,2.6,3.6,,,,,,\r\n\
        13,0,1.7,2.7,3.7\r\n\
        \r\n\
        Model Outputs\r\n\
        100\r\n";

    fn read(text: &str) -> Result<Recording, ReadError> {
        read_vicon(text.as_bytes(), &Limits::default())
    }

    fn error_at(text: &str) -> (u64, Option<usize>) {
        let error = read(text).expect_err("the export is broken");
        (error.line, error.column)
    }

    #[test]
    fn reads_the_trajectories() {
        let recording = read(EXPORT).unwrap();
        assert_eq!(recording.format, "Vicon Nexus CSV (Trajectories), units mm");
        assert_eq!((recording.rate_hz, recording.first_frame), (100.0, 11));
        assert_eq!(recording.labels, ["Arm:M1", "Arm:M2"]);
        assert_eq!(recording.points.len(), 6);
        assert_eq!(recording.points[0], [1.5, 2.5, 3.5]);
        assert_eq!(recording.points[1], [4.0, 5.0, 6.0]);
        assert!(recording.points[3][0].is_nan(), "empty fields");
        assert_eq!(recording.points[4], [1.7, 2.7, 3.7]);
        assert!(recording.points[5][0].is_nan(), "the row ends early");
    }

    #[test]
    fn converts_units_and_reads_a_file_of_trajectories_alone() {
        let text = "Trajectories\n120\n,,P\nFrame,Sub Frame,X,Y,Z\n,,m,m,m\n1,0,1,2,3\n";
        let recording = read(text).unwrap();
        assert_eq!(recording.format, "Vicon Nexus CSV (Trajectories), units m");
        assert_eq!(recording.points, [[1000.0, 2000.0, 3000.0]]);
        let inches = text.replace(",m,m,m", ",in,in,in");
        assert_eq!(
            read(&inches).unwrap().points,
            [[25.4, 2.0 * 25.4, 3.0 * 25.4]]
        );
    }

    /// After pyCGM's Sample_Static.csv, the older layout: title lines, TRAJECTORIES,
    /// `100,Hz`, names from column 2, `Field #`, no Sub Frame column and no units row.
    #[test]
    fn reads_the_older_trajectories_layout() {
        let text = "Title\nDate:\nTime:\nType:\nDescription:,\"\"\nNotes:,\"\"\n\n\
            TRAJECTORIES\n\
            100,Hz\n\
            ,LFHD,,,RFHD,,\n\
            Field #,X,Y,Z,X,Y,Z\n\
            5,1.5,2.5,3.5,4,5,6\n\
            6,1.6,2.6,3.6,,,\n";
        let recording = read(text).unwrap();
        assert_eq!(
            recording.format,
            "Vicon CSV (the older TRAJECTORIES layout), no units row: read as mm"
        );
        assert_eq!((recording.rate_hz, recording.first_frame), (100.0, 5));
        assert_eq!(recording.labels, ["LFHD", "RFHD"]);
        assert_eq!(recording.points[0], [1.5, 2.5, 3.5]);
        assert_eq!(recording.points[1], [4.0, 5.0, 6.0]);
        assert!(recording.points[3][0].is_nan());
        assert_eq!(error_at(&text.replace("2.6", "x")), (13, Some(3)));
        assert_eq!(error_at(&text.replace("\n6,", "\n8,")), (13, Some(1)));
    }

    #[test]
    fn errors_name_line_and_column() {
        assert_eq!(error_at(&EXPORT.replace("2.6", "x")), (15, Some(4)));
        assert_eq!(
            error_at(&EXPORT.replace("2.6", "x").replace("\r\n", "\n")),
            (15, Some(4))
        );
        assert_eq!(
            error_at(&EXPORT.replace("\r\n13,0", "\r\n14,0")),
            (16, Some(1))
        );
        assert_eq!(
            error_at(&EXPORT.replace("\r\n13,0", "\r\n13,2")),
            (16, Some(2))
        );
        assert_eq!(
            error_at(&EXPORT.replace("\r\n100\r\n,,Arm", "\r\n-1\r\n,,Arm")),
            (10, Some(1))
        );
        assert_eq!(error_at(&EXPORT.replace("Arm:M2", "Arm:M1")), (11, Some(6)));
        assert_eq!(
            error_at(&EXPORT.replace(",X,Y,Z,X',", ",X,Y,Q,X',")),
            (12, Some(6))
        );
        assert_eq!(
            error_at(&EXPORT.replace(",mm,mm,mm,mm/s", ",mm,m,mm,mm/s")),
            (13, Some(7))
        );
        assert_eq!(
            error_at(&EXPORT.replace(",mm,mm,mm,mm/s", ",mm,mm,ft,mm/s")),
            (13, Some(8))
        );
        assert_eq!(
            error_at(&EXPORT.replace("Trajectories", "Joints")),
            (19, None)
        );
        assert_eq!(error_at(EXPORT.split(",,Arm").next().unwrap()), (11, None));
    }

    #[test]
    fn no_damaged_input_panics() {
        for bytes in damaged_copies(EXPORT.as_bytes(), 5000) {
            let _ = read_vicon(&bytes, &Limits::default());
        }
    }

    /// Found by the fuzz harness: a frame numbered u64::MAX, then another frame, overflowed
    /// the number the next frame must have.
    #[test]
    fn no_frame_follows_the_largest_frame_number() {
        let text = EXPORT.replace("11,0,1.5", "18446744073709551615,0,1.5");
        let error = read(&text).expect_err("frame 12 cannot follow");
        assert_eq!((error.line, error.column), (15, Some(1)));
        assert!(
            error
                .problem
                .contains("frame 18446744073709551616 should follow"),
            "{error}"
        );
        let last = text.find("12,0,1.6").expect("the second frame");
        assert!(read(&text[..last]).is_ok(), "one frame so numbered is read");
    }
}
