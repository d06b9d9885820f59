//! How a point's name places it at a joint, pose and marker: a [`NamingRule`] such as
//! `J{joint}_P{pose}_{marker}`, or a [`NameTable`] of `name,joint,pose,marker` rows.

use std::str::FromStr;

use super::*;

/// How point names map to joint, pose and marker.
#[derive(Debug, Clone, PartialEq)]
pub enum Naming {
    Rule(NamingRule),
    Table(NameTable),
}

impl Naming {
    /// Where the point called `name` belongs; `None` where the naming does not place it.
    pub fn place(&self, name: &str) -> Option<Placement> {
        match self {
            Self::Rule(rule) => rule.place(name),
            Self::Table(table) => table.place(name).cloned(),
        }
    }
}

/// A naming rule such as `J{joint}_P{pose}_{marker}`: literal text (matched in any ASCII case)
/// and the three placeholders, each once, with text between them. `{joint}` and `{pose}`
/// match digits, `{marker}` any non-empty text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NamingRule {
    parts: Vec<Part>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Placeholder {
    Joint,
    Pose,
    Marker,
}

#[derive(Debug, Clone, PartialEq, Eq)]
enum Part {
    Literal(String),
    Placeholder(Placeholder),
}

/// Why a naming rule cannot be used.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("naming rule '{pattern}': {problem}; write it as, e.g., J{{joint}}_P{{pose}}_{{marker}}")]
pub struct PatternError {
    pub pattern: String,
    pub problem: String,
}

impl FromStr for NamingRule {
    type Err = PatternError;

    fn from_str(pattern: &str) -> Result<Self, Self::Err> {
        let error = |problem: String| PatternError {
            pattern: pattern.to_owned(),
            problem,
        };
        let mut parts = Vec::new();
        let mut rest = pattern;
        while !rest.is_empty() {
            match rest.find('{') {
                Some(0) => {
                    let close = rest
                        .find('}')
                        .ok_or_else(|| error("a '{' is not closed".to_owned()))?;
                    let placeholder = match &rest[1..close] {
                        "joint" => Placeholder::Joint,
                        "pose" => Placeholder::Pose,
                        "marker" => Placeholder::Marker,
                        other => {
                            return Err(error(format!(
                                "unknown placeholder {{{other}}}: the placeholders are {{joint}}, {{pose}} and {{marker}}"
                            )));
                        }
                    };
                    if parts.contains(&Part::Placeholder(placeholder)) {
                        return Err(error(format!("{} appears twice", &rest[..=close])));
                    }
                    if matches!(parts.last(), Some(Part::Placeholder(_))) {
                        return Err(error(format!(
                            "nothing separates {} from the placeholder before it",
                            &rest[..=close]
                        )));
                    }
                    parts.push(Part::Placeholder(placeholder));
                    rest = &rest[close + 1..];
                }
                found => {
                    let end = found.unwrap_or(rest.len());
                    if rest[..end].contains('}') {
                        return Err(error("a '}' has no '{' before it".to_owned()));
                    }
                    parts.push(Part::Literal(rest[..end].to_owned()));
                    rest = &rest[end..];
                }
            }
        }
        for (placeholder, text) in [
            (Placeholder::Joint, "{joint}"),
            (Placeholder::Pose, "{pose}"),
            (Placeholder::Marker, "{marker}"),
        ] {
            if !parts.contains(&Part::Placeholder(placeholder)) {
                return Err(error(format!("it has no {text}")));
            }
        }
        Ok(Self { parts })
    }
}

impl NamingRule {
    /// Where the point called `name` belongs; `None` where the name does not fit the rule.
    pub fn place(&self, name: &str) -> Option<Placement> {
        let mut values = [""; 3];
        if !fit(&self.parts, name, &mut values) {
            return None;
        }
        Some(Placement {
            joint: values[0].parse().ok()?,
            pose: values[1].parse().ok()?,
            marker: values[2].to_owned(),
        })
    }
}

/// Whether `name` fits `parts`, with the placeholders' text in `values` (joint, pose, marker).
/// A placeholder ends where the literal after it next occurs, later occurrences tried in
/// turn; parts alternate, so the search is short.
fn fit<'n>(parts: &[Part], name: &'n str, values: &mut [&'n str; 3]) -> bool {
    let Some((part, rest)) = parts.split_first() else {
        return name.is_empty();
    };
    match part {
        Part::Literal(literal) => {
            name.get(..literal.len())
                .is_some_and(|head| head.eq_ignore_ascii_case(literal))
                && fit(rest, &name[literal.len()..], values)
        }
        Part::Placeholder(placeholder) => {
            let slot = *placeholder as usize;
            let digits_only = *placeholder != Placeholder::Marker;
            let ends: Box<dyn Iterator<Item = usize>> = match rest.first() {
                Some(Part::Literal(next)) => Box::new((1..name.len()).filter(|&end| {
                    name.get(end..end + next.len())
                        .is_some_and(|text| text.eq_ignore_ascii_case(next))
                })),
                _ => Box::new(std::iter::once(name.len()).filter(|&end| end > 0)),
            };
            for end in ends {
                let value = &name[..end];
                if digits_only && !value.bytes().all(|byte| byte.is_ascii_digit()) {
                    return false;
                }
                values[slot] = value;
                if fit(rest, &name[end..], values) {
                    return true;
                }
            }
            false
        }
    }
}

/// A side table of `name,joint,pose,marker` rows that places each point by its name.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct NameTable {
    places: HashMap<String, Placement>,
}

const TABLE_HINT: &str = "a name table has one row per point, name,joint,pose,marker, such as J3_P2_A,3,2,A, after an optional header line";

impl NameTable {
    /// Reads a table of `name,joint,pose,marker` rows (comma, semicolon or tab separated),
    /// with or without a header naming those columns in any order (the name column headed as
    /// a point list's may be: point, label, id, ...).
    pub fn read(bytes: &[u8], limits: &Limits) -> Result<Self, ReadError> {
        let mut lines = Lines::new(bytes, limits.max_line_bytes)
            .filter(|line| !matches!(line, Ok(line) if line.is_blank() || is_comment(line)));
        let mut table = Self::default();
        let Some(first) = lines.next() else {
            return Ok(table);
        };
        let first = first?;
        let separator = [b'\t', b';', b',']
            .into_iter()
            .find(|&byte| first.text.contains(&byte))
            .map_or(Separator::Byte(b','), Separator::Byte);
        let fields = first.fields(separator)?;
        let is_header = fields.get(1).is_none_or(|joint| {
            !std::str::from_utf8(joint).is_ok_and(|text| text.parse::<u32>().is_ok())
        });
        let columns = if is_header {
            let mut columns = [0; 4];
            for (slot, wanted) in ["name", "joint", "pose", "marker"].into_iter().enumerate() {
                // The name column may be headed as a point list heads it (point, label, ...).
                let is_wanted = |field: &[u8]| {
                    let field = String::from_utf8_lossy(field.trim_ascii()).to_ascii_lowercase();
                    field == wanted || (slot == 0 && NAME_HEADERS.contains(&field.as_str()))
                };
                columns[slot] = fields
                    .iter()
                    .position(|field| is_wanted(field))
                    .ok_or_else(|| {
                        first.error(format!("the header has no {wanted} column"), TABLE_HINT)
                    })?;
            }
            columns
        } else {
            [0, 1, 2, 3]
        };

        let mut lines_of: HashMap<String, u64> = HashMap::new();
        let mut names_at: HashMap<Placement, (String, u64)> = HashMap::new();
        let rows = std::iter::once(Ok(first))
            .filter(|_| !is_header)
            .chain(lines);
        for line in rows {
            let line = line?;
            let fields = line.fields(separator)?;
            let field = |slot: usize| -> Result<&[u8], ReadError> {
                match fields.get(columns[slot]) {
                    Some(field) if !field.is_empty() => Ok(field),
                    _ => Err(line.error_at(
                        columns[slot] + 1,
                        format!("no {}", ["name", "joint", "pose", "marker"][slot]),
                        TABLE_HINT,
                    )),
                }
            };
            let name = utf8(field(0)?, &line, columns[0] + 1)?;
            let index = |slot: usize| -> Result<u32, ReadError> {
                let text = field(slot)?;
                std::str::from_utf8(text)
                    .ok()
                    .and_then(|text| text.parse().ok())
                    .ok_or_else(|| {
                        let what = ["name", "joint", "pose", "marker"][slot];
                        line.error_at(
                            columns[slot] + 1,
                            format!("{what} '{}' is not a whole number", shown(text)),
                            format!("write the {what} as a number such as 0, 1 or 2"),
                        )
                    })
            };
            let placement = Placement {
                joint: index(1)?,
                pose: index(2)?,
                marker: label(field(3)?),
            };
            if (table.places.len() as u64) >= limits.max_total_points {
                return Err(line.error(
                    format!(
                        "more than {} names (Limits::max_total_points)",
                        limits.max_total_points
                    ),
                    "if the table is genuine, read it with a larger limit",
                ));
            }
            if let Some(earlier) = lines_of.insert(name.clone(), line.number) {
                return Err(line.error_at(
                    columns[0] + 1,
                    format!("'{name}' is also placed on line {earlier}"),
                    "give each name one row",
                ));
            }
            if let Some((other, earlier)) =
                names_at.insert(placement.clone(), (name.clone(), line.number))
            {
                return Err(line.error(
                    format!(
                        "joint {} pose {} marker {} is also given to '{other}' on line {earlier}",
                        placement.joint, placement.pose, placement.marker
                    ),
                    "place each marker of each pose once",
                ));
            }
            table.places.insert(name, placement);
        }
        Ok(table)
    }

    /// Where the point called `name` belongs; `None` where the table does not name it.
    pub fn place(&self, name: &str) -> Option<&Placement> {
        self.places.get(name)
    }
}
