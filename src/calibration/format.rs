//! The JSON files axiscal writes each name their format and its major version (README,
//! Output formats), so that a reader can tell a report from a validation and a file of today
//! from one that a later axiscal changed.
//!
//! A version is bumped only where a field is renamed, removed or changes its meaning; new
//! fields may appear within a version, and readers ignore fields they do not know. A reader
//! refuses a version newer than its own; a file without `format` and `format_version` (written
//! before they existed) is read as version 1.

use std::path::Path;

use serde::Deserialize;

use crate::io::InputError;

/// One of axiscal's JSON formats: its name and the major version this axiscal writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Format {
    pub name: &'static str,
    pub version: u32,
    /// The command that writes it, for hints.
    pub written_by: &'static str,
}

/// `solve -o`.
pub const REPORT: Format = Format {
    name: "axiscal-report",
    version: 1,
    written_by: "axiscal solve -o REPORT.json",
};
/// `validate -o`.
pub const VALIDATION: Format = Format {
    name: "axiscal-validation",
    version: 1,
    written_by: "axiscal validate -o VALIDATION.json",
};
/// `compare -o`.
pub const COMPARISON: Format = Format {
    name: "axiscal-comparison",
    version: 1,
    written_by: "axiscal compare -o CHANGES.json",
};
/// `plan -o`.
pub const PLAN: Format = Format {
    name: "axiscal-plan",
    version: 1,
    written_by: "axiscal plan -o PLAN.json",
};
/// The `summary.json` of `study --out`.
pub const STUDY_SUMMARY: Format = Format {
    name: "axiscal-study-summary",
    version: 1,
    written_by: "axiscal study --out DIR",
};

/// Every format, for telling one from another in errors.
pub const ALL: [Format; 5] = [REPORT, VALIDATION, COMPARISON, PLAN, STUDY_SUMMARY];

impl Format {
    /// The name, as serde's `default` for files written before the field existed.
    pub fn name(self) -> String {
        self.name.to_string()
    }

    /// What people call it: "axiscal report" for axiscal-report.
    pub fn what(self) -> String {
        self.name.replace('-', " ")
    }
}

/// The two fields every format starts with, read before the rest: a newer version may have
/// changed what the rest holds.
#[derive(Deserialize)]
struct Header {
    #[serde(default)]
    format: Option<String>,
    #[serde(default)]
    format_version: Option<u64>,
}

/// Checks that `text` is `expected`'s format in a version this axiscal reads: the named
/// format (or none, from before formats were named) and a version from 1 to
/// `expected.version`. Text whose header does not parse is left to the full parse, which
/// says where it is wrong.
pub(crate) fn check_format(text: &str, path: &Path, expected: Format) -> Result<(), InputError> {
    let Ok(header) = serde_json::from_str::<Header>(text) else {
        return Ok(());
    };
    let hint = format!(
        "pass an {} that `{}` wrote",
        expected.what(),
        expected.written_by
    );
    if let Some(name) = header.format.as_deref()
        && name != expected.name
    {
        let written_by = match ALL.iter().find(|f| f.name == name) {
            Some(other) => format!(", which `{}` writes", other.written_by),
            None => String::new(),
        };
        return Err(InputError::new(
            path,
            format!(
                "not an {}: its format is {name}{written_by}",
                expected.what()
            ),
            hint,
        ));
    }
    match header.format_version {
        None => Ok(()),
        Some(version) if (1..=u64::from(expected.version)).contains(&version) => Ok(()),
        Some(0) => Err(InputError::new(
            path,
            format!("format_version 0 of {} does not exist", expected.name),
            hint,
        )),
        Some(version) => Err(InputError::new(
            path,
            format!(
                "{} format_version {version} is newer than this axiscal ({}) reads: it reads versions up to {}",
                expected.name,
                env!("CARGO_PKG_VERSION"),
                expected.version
            ),
            "read it with a later axiscal (the one that wrote it, or newer), or write the file again with this one",
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(text: &str) -> Result<(), InputError> {
        check_format(text, Path::new("r.json"), REPORT)
    }

    #[test]
    fn a_report_of_this_or_an_older_version_is_read() {
        assert!(check(r#"{"format": "axiscal-report", "format_version": 1}"#).is_ok());
        // Before formats were named.
        assert!(check(r#"{"method": "ml"}"#).is_ok());
        // Not JSON: the full parse says where.
        assert!(check("{oops").is_ok());
    }

    #[test]
    fn a_newer_version_or_another_format_is_refused() {
        let e = check(r#"{"format": "axiscal-report", "format_version": 2}"#).unwrap_err();
        assert!(
            e.message.contains("format_version 2 is newer")
                && e.message.contains("up to 1")
                && e.path == Path::new("r.json"),
            "{e}"
        );
        assert!(e.hint.contains("later axiscal"), "{e}");
        let e = check(r#"{"format": "axiscal-validation", "format_version": 1}"#).unwrap_err();
        assert!(
            e.message
                .contains("not an axiscal report: its format is axiscal-validation")
                && e.message.contains("axiscal validate -o"),
            "{e}"
        );
        assert!(e.hint.contains("axiscal solve -o"), "{e}");
        let e = check(r#"{"format": "something-else"}"#).unwrap_err();
        assert!(e.message.ends_with("its format is something-else"), "{e}");
        let e = check(r#"{"format_version": 0}"#).unwrap_err();
        assert!(e.message.contains("format_version 0"), "{e}");
    }
}
