//! Marker sets: the LEDs of a bracket in the frame of the link it is mounted on.
//!
//! JSON, millimetres:
//! `{"name": "...", "description": "...", "frame": "tool0",
//!   "markers": [{"name": "L1", "position_mm": [x, y, z]}, ...]}`

use std::path::Path;

use nalgebra::Vector3;
use serde::Deserialize;

use crate::assets::MARKER_SETS;
use crate::io::InputError;
use crate::limits::{MAX_COORDINATE_MM, MAX_MARKERS};

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct MarkerFile {
    name: String,
    #[serde(default)]
    description: String,
    frame: String,
    markers: Vec<MarkerEntry>,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct MarkerEntry {
    name: String,
    position_mm: [f64; 3],
}

/// A bracket of markers.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerSet {
    pub name: String,
    pub description: String,
    /// The URDF link the bracket is mounted on.
    pub frame: String,
    pub markers: Vec<(String, Vector3<f64>)>,
}

/// Parses a marker set; `path` names it in errors.
pub fn parse_marker_set(text: &str, path: &Path) -> Result<MarkerSet, InputError> {
    let file: MarkerFile = serde_json::from_str(text).map_err(|e| {
        InputError::new(
            path,
            format!("not a marker set: {e}"),
            "a marker set is JSON: {\"name\", \"frame\", \"markers\": [{\"name\", \"position_mm\": [x, y, z]}]}",
        )
        .at_line(e.line() as u64)
    })?;
    if file.markers.len() > MAX_MARKERS {
        return Err(InputError::new(
            path,
            format!(
                "{} markers, more than the limit of {MAX_MARKERS}",
                file.markers.len()
            ),
            "a bracket has a few markers: check the file",
        ));
    }
    let mut seen = std::collections::HashSet::new();
    for m in &file.markers {
        if !m
            .position_mm
            .iter()
            .all(|v| v.is_finite() && v.abs() <= MAX_COORDINATE_MM)
        {
            return Err(InputError::new(
                path,
                format!(
                    "marker '{}' has a position that is not finite or beyond +-{MAX_COORDINATE_MM:e} mm",
                    m.name
                ),
                "give every marker three finite coordinates in mm",
            ));
        }
        if !seen.insert(m.name.as_str()) {
            return Err(InputError::new(
                path,
                format!("marker '{}' appears twice", m.name),
                "give every marker its own name",
            ));
        }
    }
    if file.markers.len() < 3 {
        return Err(InputError::new(
            path,
            format!(
                "only {} marker(s); a rotation needs at least 3",
                file.markers.len()
            ),
            "add markers to the set",
        ));
    }
    Ok(MarkerSet {
        name: file.name,
        description: file.description,
        frame: file.frame,
        markers: file
            .markers
            .into_iter()
            .map(|m| (m.name, Vector3::from(m.position_mm)))
            .collect(),
    })
}

/// A bundled set by name (`t-bracket`, `flat-plate`, `cube`), or a marker-set file.
pub fn load_marker_set(name_or_path: &str) -> Result<MarkerSet, InputError> {
    if let Some((name, text)) = MARKER_SETS.iter().find(|(n, _)| *n == name_or_path) {
        return parse_marker_set(text, Path::new(&format!("models/markers/{name}")));
    }
    let path = Path::new(name_or_path);
    let text = crate::io::lines::read_text(path, "marker set").map_err(|e| InputError {
        hint: format!(
            "{}; or name one of the bundled sets: {}",
            e.hint,
            MARKER_SETS.map(|(n, _)| n).join(", ")
        ),
        ..e
    })?;
    parse_marker_set(&text, path)
}
