//! Laser-tracker point lists: one named point a line with its x, y and z, as tracker
//! software (SpatialAnalyzer, PolyWorks, Leica's) exports them, and the placing of each name
//! at the joint, pose and marker of axiscal's measurements: by a [`NamingRule`] such as
//! `J{joint}_P{pose}_{marker}`, or by a [`NameTable`] of `name,joint,pose,marker`.
//!
//! Where exports differ, the reader decides as follows.
//! - **Comments and blank lines** are skipped; a comment line starts with `#` or `//`.
//! - **Separator**: the first of tab, semicolon, comma and spaces that splits the first data
//!   line into a name and three numbers. Where it is not a comma, a decimal comma (`1,5`) is
//!   read too.
//! - **Header**: the first line is a header where it holds no three numbers in a row. Its X,
//!   Y and Z columns are those named x, y and z in any case, with or without a unit (`X [mm]`,
//!   `x(m)`, `X_mm`); its name column the one named name, point, point name, point id, id,
//!   label or target, else the column before X. A header that names no X, Y and Z is a title
//!   and is skipped. A unit in the header must agree with the unit the list is read in.
//! - **No header**: X, Y and Z are the first three numbers in a row after the first field,
//!   the name the field before them (so `Group,Point,X,Y,Z` reads), in every row as in the
//!   first. Names with spaces in a space-separated list must be quoted.
//! - **Units**: lists rarely say, so the caller gives them (mm by default).
//! - **Names** are unique; a name that the naming does not place is listed in
//!   [`PointList::unplaced`] (tracker lists hold other points too: nests, references), and
//!   two names placed at one joint, pose and marker are an error.

use std::borrow::Cow;
use std::collections::HashMap;

use super::{LengthUnit, Limits, Line, Lines, ReadError, Separator, label, shown};
use crate::limits::MAX_COORDINATE_MM;
pub use naming::{NameTable, Naming, NamingRule, PatternError};

mod naming;

/// Where a point belongs in axiscal's measurements.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Placement {
    pub joint: u32,
    pub pose: u32,
    pub marker: String,
}

/// One placed point of a list.
#[derive(Debug, Clone, PartialEq)]
pub struct PointRow {
    pub joint: u32,
    pub pose: u32,
    pub marker: String,
    /// The point's name in the list.
    pub name: String,
    pub position_mm: [f64; 3],
    /// The line of the list it was read from (1-based).
    pub line: u64,
}

/// A point that the naming did not place, for the caller to warn about.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnplacedPoint {
    pub name: String,
    pub line: u64,
}

/// A point list as read: its placed points in file order, and those the naming left out.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PointList {
    pub rows: Vec<PointRow>,
    pub unplaced: Vec<UnplacedPoint>,
}

fn is_comment(line: &Line) -> bool {
    let text = line.text.trim_ascii_start();
    text.starts_with(b"#") || text.starts_with(b"//")
}

fn utf8(field: &[u8], line: &Line, column: usize) -> Result<String, ReadError> {
    std::str::from_utf8(field).map(str::to_owned).map_err(|_| {
        line.error_at(
            column,
            format!("the name '{}' is not UTF-8 text", shown(field)),
            "save the file as UTF-8",
        )
    })
}

/// A finite number, with a decimal comma read too where commas do not separate fields.
fn decimal(field: &[u8], separator: Separator) -> Option<f64> {
    let text = std::str::from_utf8(field).ok()?;
    let value = match text.parse::<f64>() {
        Ok(value) => value,
        Err(_) if separator != Separator::Byte(b',') && text.matches(',').count() == 1 => {
            text.replace(',', ".").parse().ok()?
        }
        Err(_) => return None,
    };
    value.is_finite().then_some(value)
}

/// Which fields hold a point's name and its X, Y, Z (0-based).
#[derive(Debug, Clone, Copy)]
struct Layout {
    separator: Separator,
    name: usize,
    xyz: [usize; 3],
}

/// The layout of a data line: X, Y, Z at the first three numbers in a row after the first
/// field, the name before them.
fn data_layout(fields: &[Cow<[u8]>], separator: Separator) -> Option<Layout> {
    let x = (1..fields.len().saturating_sub(2))
        .find(|&x| (x..x + 3).all(|column| decimal(&fields[column], separator).is_some()))?;
    Some(Layout {
        separator,
        name: x - 1,
        xyz: [x, x + 1, x + 2],
    })
}

/// The separator and layout of a data line, trying tab, semicolon, comma and spaces in turn.
fn detect_layout(line: &Line) -> Result<Option<Layout>, ReadError> {
    for separator in [b'\t', b';', b','] {
        if line.text.contains(&separator) {
            let separator = Separator::Byte(separator);
            if let Some(layout) = data_layout(&line.fields(separator)?, separator) {
                return Ok(Some(layout));
            }
        }
    }
    Ok(data_layout(
        &line.fields(Separator::Whitespace)?,
        Separator::Whitespace,
    ))
}

/// A header cell split into its name and the unit it gives, if any: `X [mm]`, `x(m)`,
/// `X_mm`, `X mm`.
fn header_cell(cell: &[u8]) -> (String, Option<LengthUnit>) {
    let text = String::from_utf8_lossy(cell).trim().to_ascii_lowercase();
    if let Some(open) = text.find(['[', '(']) {
        let unit = text[open + 1..].trim_end_matches([']', ')']).parse().ok();
        return (text[..open].trim().to_owned(), unit);
    }
    if let Some((name, unit)) = text.split_once(['_', ' '])
        && let Ok(unit) = unit.parse()
    {
        return (name.trim().to_owned(), Some(unit));
    }
    (text, None)
}

const NAME_HEADERS: [&str; 11] = [
    "name",
    "point",
    "point name",
    "pointname",
    "point_name",
    "point id",
    "pointid",
    "point_id",
    "id",
    "label",
    "target",
];

const LIST_HINT: &str = "a point list has one point per line: a name and its x, y and z, such as J1_P0_A, 512.25, -80.5, 1204.0";

/// Reads a point list, placing its points by `naming`; coordinates are in `unit`.
pub fn read_point_list(
    bytes: &[u8],
    naming: &Naming,
    unit: LengthUnit,
    limits: &Limits,
) -> Result<PointList, ReadError> {
    let mut lines = Lines::new(bytes, limits.max_line_bytes)
        .filter(|line| !matches!(line, Ok(line) if line.is_blank() || is_comment(line)));
    let Some(first) = lines.next().transpose()? else {
        return Ok(PointList::default());
    };
    if let Some(layout) = detect_layout(&first)? {
        return read_points(Some(first), &mut lines, layout, naming, unit, limits);
    }
    if let Some(layout) = header_layout(&first, unit)? {
        return read_points(None, &mut lines, layout, naming, unit, limits);
    }
    // A title line: the layout is the next line's.
    let Some(second) = lines.next().transpose()? else {
        return Err(first.error(
            "this line holds no name followed by three numbers, and no point follows it",
            LIST_HINT,
        ));
    };
    let layout = detect_layout(&second)?.ok_or_else(|| {
        second.error(
            "neither this line nor the title before it holds a name and three numbers",
            LIST_HINT,
        )
    })?;
    read_points(Some(second), &mut lines, layout, naming, unit, limits)
}

/// The layout that a header line gives, where it names X, Y and Z (its separator the first
/// of tab, semicolon, comma and spaces with which it does).
fn header_layout(header: &Line, unit: LengthUnit) -> Result<Option<Layout>, ReadError> {
    let separators = [b'\t', b';', b',']
        .into_iter()
        .filter(|&byte| header.text.contains(&byte))
        .map(Separator::Byte)
        .chain([Separator::Whitespace]);
    for separator in separators {
        let cells: Vec<(String, Option<LengthUnit>)> = header
            .fields(separator)?
            .iter()
            .map(|cell| header_cell(cell))
            .collect();
        let column = |wanted: &str| cells.iter().position(|(name, _)| name == wanted);
        let (Some(x), Some(y), Some(z)) = (column("x"), column("y"), column("z")) else {
            continue;
        };
        for column in [x, y, z] {
            if let Some(stated) = cells[column].1
                && stated != unit
            {
                return Err(header.error_at(
                    column + 1,
                    format!(
                        "the header gives coordinates in {stated}, but the list is read in {unit}"
                    ),
                    format!("read the list in {stated} (--units {stated})"),
                ));
            }
        }
        let name = cells
            .iter()
            .position(|(cell, _)| NAME_HEADERS.contains(&cell.as_str()))
            .or(x.checked_sub(1))
            .ok_or_else(|| {
                header.error_at(
                    x + 1,
                    "no column for the point names: X is the first column",
                    "put each point's name before its x, y and z, or head its column 'name'",
                )
            })?;
        return Ok(Some(Layout {
            separator,
            name,
            xyz: [x, y, z],
        }));
    }
    Ok(None)
}

/// Reads `first` (where there is one) and the lines after it as points laid out by `layout`.
fn read_points<'a>(
    first: Option<Line<'a>>,
    rest: &mut dyn Iterator<Item = Result<Line<'a>, ReadError>>,
    layout: Layout,
    naming: &Naming,
    unit: LengthUnit,
    limits: &Limits,
) -> Result<PointList, ReadError> {
    let scale = unit.millimetres();
    let mut list = PointList::default();
    let mut lines_of: HashMap<String, u64> = HashMap::new();
    let mut names_at: HashMap<Placement, (String, u64)> = HashMap::new();
    let mut fields = Vec::new();
    for line in first.map(Ok).into_iter().chain(rest) {
        let line = line?;
        line.split_into(layout.separator, &mut fields)?;
        let raw_name = fields.get(layout.name).map_or(&[][..], |field| &field[..]);
        if raw_name.is_empty() {
            return Err(line.error_at(layout.name + 1, "the point has no name", LIST_HINT));
        }
        let name = utf8(raw_name, &line, layout.name + 1)?;
        let mut position_mm = [0.0; 3];
        for (value, &column) in position_mm.iter_mut().zip(&layout.xyz) {
            let field = fields.get(column).map_or(&[][..], |field| &field[..]);
            *value = decimal(field, layout.separator).ok_or_else(|| {
                line.error_at(
                    column + 1,
                    format!("coordinate '{}' is not a number", shown(field)),
                    "give every point its x, y and z as decimal numbers, such as 512.25",
                )
            })? * scale;
            if !value.is_finite() || value.abs() > MAX_COORDINATE_MM {
                return Err(line.error_at(
                    column + 1,
                    format!(
                        "{} {unit} is beyond the coordinate range of +-{MAX_COORDINATE_MM:e} mm",
                        shown(field)
                    ),
                    "check the list's unit (--units)",
                ));
            }
        }
        if (lines_of.len() as u64) >= limits.max_total_points {
            return Err(line.error(
                format!(
                    "more than {} points (Limits::max_total_points)",
                    limits.max_total_points
                ),
                "if the list is genuine, read it with a larger limit",
            ));
        }
        if let Some(earlier) = lines_of.insert(name.clone(), line.number) {
            return Err(line.error_at(
                layout.name + 1,
                format!("point '{name}' is also on line {earlier}"),
                "give every point its own name (measure a point again under a new name)",
            ));
        }
        let Some(placement) = naming.place(&name) else {
            list.unplaced.push(UnplacedPoint {
                name,
                line: line.number,
            });
            continue;
        };
        if let Some((other, earlier)) =
            names_at.insert(placement.clone(), (name.clone(), line.number))
        {
            return Err(line.error_at(
                layout.name + 1,
                format!(
                    "'{name}' is placed at joint {} pose {} marker {}, as '{other}' on line {earlier} is",
                    placement.joint, placement.pose, placement.marker
                ),
                "place each marker of each pose once",
            ));
        }
        list.rows.push(PointRow {
            joint: placement.joint,
            pose: placement.pose,
            marker: placement.marker,
            name,
            position_mm,
            line: line.number,
        });
    }
    Ok(list)
}

#[cfg(test)]
mod tests;
