//! A study as people read it and keep it: the findings (the paper's claims against what the
//! study measured), its files with one plot per factor, and a study's folder read back for the
//! HTML report.

use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;

use super::PresentError;
use super::html::{Image, ImageContent, StudySection};
use crate::calibration::format::{STUDY_SUMMARY, check_format};
use crate::experiment::study::{
    FINDINGS, Factor, SUMMARY, SUMMARY_JSON, SoftwareTestRow, StudySummary, SummaryRow,
    TrialRecord, plot_names, software_test, summarize,
};
use crate::io::InputError;
use crate::io::lines::{MAX_FILE_BYTES, Shape, read_shaped, read_text};
use crate::io::measurements::serialized_csv;
use crate::solver::Method;

impl Factor {
    /// The title of the plot of this factor's summary.
    pub fn plot_title(self, trials: u64) -> String {
        format!(
            "Axis errors against {}: joints 3-6 of the paper's experiment, {trials} trials per level",
            self.description()
        )
    }
}

/// The study's text findings: the paper's claims against what the study measured.
pub fn findings(summary: &[SummaryRow], software: &[SoftwareTestRow]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "The paper's software test: least squares alone gave the rotation to 1e-3 with up to 10% noise, \
         and the polar step to 1e-8. Measured (largest entry of |Q - R|, RMS over trials):"
    );
    let _ = writeln!(
        out,
        "  {:>14} {:>14} {:>14} {:>8}",
        "noise/radius", "least squares", "after polar", "ratio"
    );
    for row in software {
        let _ = writeln!(
            out,
            "  {:>14} {:>14.3e} {:>14.3e} {:>8.2}",
            row.relative_noise,
            row.least_squares_error,
            row.polar_error,
            row.least_squares_error / row.polar_error.max(f64::MIN_POSITIVE)
        );
    }
    let _ = writeln!(
        out,
        "  The polar step removes only the symmetric part of the error: it helps by a small factor, \
         never by five orders of magnitude.\n"
    );
    let bracket: Vec<&SummaryRow> = summary.iter().filter(|r| r.factor == "bracket").collect();
    if !bracket.is_empty() {
        let _ = writeln!(
            out,
            "The paper's second experiment: the flat 12-LED plate gave bad axes with its method. \
             RMS direction error (deg) by bracket:"
        );
        let _ = writeln!(
            out,
            "  {:>10} {:>11} {:>11} {:>11}",
            "estimator", "t-bracket", "flat-plate", "cube"
        );
        for estimator in Method::ALL.map(Method::name) {
            let cell = |level: &str| {
                bracket
                    .iter()
                    .find(|r| r.estimator == estimator && r.level == level)
                    .map_or(f64::NAN, |r| r.rms_direction_deg)
            };
            let _ = writeln!(
                out,
                "  {estimator:>10} {:>11.3} {:>11.3} {:>11.3}",
                cell("t-bracket"),
                cell("flat-plate"),
                cell("cube")
            );
        }
        for r in bracket.iter().filter(|r| r.failures > 0) {
            let _ = writeln!(
                out,
                "  {} on the {}: {} of {} joint estimates failed (see trials.csv) and are left out above",
                r.estimator, r.level, r.failures, r.estimates
            );
        }
    }
    out
}

/// A study's folder read back for the HTML report: its findings and, where it has them, its
/// plots (each factor's SVG, else its PNG, in the order of [`Factor::ALL`]). A folder without
/// the findings and the summary that every study writes is an error naming what is missing.
pub fn read_study_folder(folder: &Path) -> Result<StudySection, InputError> {
    const HINT: &str = "pass the folder that `axiscal study --out DIR` wrote";
    if !folder.is_dir() {
        return Err(InputError::new(folder, "not a folder", HINT));
    }
    let read = |name: &str| {
        let path = folder.join(name);
        if !path.is_file() {
            return Err(InputError::new(
                &path,
                format!("the study's {name} is missing"),
                HINT,
            ));
        }
        read_text(&path, &format!("study's {name}"))
    };
    let summary = read(SUMMARY)?;
    if !summary.starts_with("factor,level,x,estimator,") {
        return Err(InputError::new(
            &folder.join(SUMMARY),
            "not a study's summary (its header is not factor,level,x,estimator,...)",
            HINT,
        )
        .at_line(1));
    }
    // A summary.json (studies since formats were versioned) of a newer format is refused.
    let json = folder.join(SUMMARY_JSON);
    if json.is_file() {
        check_format(&read(SUMMARY_JSON)?, &json, STUDY_SUMMARY)?;
    }
    let findings = read(FINDINGS)?;
    let mut plots = Vec::new();
    for factor in Factor::ALL {
        let [png, svg] = plot_names(factor);
        for (name, mime) in [(svg, "image/svg+xml"), (png, "image/png")] {
            let path = folder.join(&name);
            if !path.is_file() {
                continue;
            }
            let bytes = read_shaped(&path, "plot", MAX_FILE_BYTES, |_| Ok(Shape::Binary))?;
            plots.push(Image {
                caption: format!("{name}: RMS axis errors against {}", factor.description()),
                content: ImageContent::Encoded { mime, bytes },
            });
            break;
        }
    }
    Ok(StudySection {
        folder: folder.display().to_string(),
        findings,
        plots,
    })
}

/// What a finished study found, as the files of [`file_names`] and the findings' text.
pub struct StudyResults {
    pub files: Vec<(String, Vec<u8>)>,
    pub findings: String,
}

fn csv_of<T: Serialize>(rows: &[T]) -> Result<Vec<u8>, PresentError> {
    Ok(serialized_csv(rows)?)
}

/// Summarises the trials of a study of `factors` and makes its files.
pub fn results(
    factors: &[Factor],
    trials: u64,
    seed: u64,
    records: &[TrialRecord],
) -> Result<StudyResults, PresentError> {
    let summary = summarize(records);
    let software = software_test(5, trials.max(100), seed);
    let text = findings(&summary, &software);
    let mut files = vec![
        ("trials.csv".to_string(), csv_of(records)?),
        (SUMMARY.to_string(), csv_of(&summary)?),
        (
            SUMMARY_JSON.to_string(),
            serde_json::to_vec_pretty(&StudySummary {
                format: STUDY_SUMMARY.name,
                format_version: STUDY_SUMMARY.version,
                axiscal_version: env!("CARGO_PKG_VERSION"),
                factors: factors.iter().map(|f| f.name()).collect(),
                trials,
                seed,
                rows: &summary,
            })?,
        ),
        ("software_test.csv".to_string(), csv_of(&software)?),
        (FINDINGS.to_string(), text.clone().into_bytes()),
    ];
    files.extend(plots(factors, trials, &summary)?);
    Ok(StudyResults {
        files,
        findings: text,
    })
}

/// One plot per factor, PNG and SVG: RMS errors of every estimator against the factor's levels.
#[cfg(feature = "plots")]
fn plots(
    factors: &[Factor],
    trials: u64,
    summary: &[SummaryRow],
) -> Result<Vec<(String, Vec<u8>)>, PresentError> {
    let mut files = Vec::new();
    for factor in factors {
        let rows: Vec<SummaryRow> = summary
            .iter()
            .filter(|r| r.factor == factor.name())
            .cloned()
            .collect();
        let (png, svg) =
            super::plots::plot_factor(&rows, &factor.plot_title(trials), factor.description())?;
        let [png_name, svg_name] = plot_names(*factor);
        files.push((png_name, png));
        files.push((svg_name, svg.into_bytes()));
    }
    Ok(files)
}

/// Without the plots feature a study writes its CSVs and findings only.
#[cfg(not(feature = "plots"))]
fn plots(_: &[Factor], _: u64, _: &[SummaryRow]) -> Result<Vec<(String, Vec<u8>)>, PresentError> {
    Ok(Vec::new())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::study::{FINDINGS, SUMMARY, SUMMARY_JSON};

    #[test]
    fn a_study_folder_of_a_newer_summary_format_is_refused() {
        let dir = tempfile::tempdir().expect("temp dir");
        let folder = dir.path();
        std::fs::write(folder.join(SUMMARY), "factor,level,x,estimator,rms\n").expect("write");
        std::fs::write(folder.join(FINDINGS), "found\n").expect("write");
        // A folder from before summary.json is read as it was.
        assert_eq!(read_study_folder(folder).expect("read").findings, "found\n");
        let json = folder.join(SUMMARY_JSON);
        std::fs::write(
            &json,
            r#"{"format": "axiscal-study-summary", "format_version": 1}"#,
        )
        .expect("write");
        assert!(read_study_folder(folder).is_ok());
        std::fs::write(
            &json,
            r#"{"format": "axiscal-study-summary", "format_version": 2}"#,
        )
        .expect("write");
        let Err(e) = read_study_folder(folder) else {
            panic!("a newer summary.json was read");
        };
        assert_eq!(e.path, json);
        assert!(e.message.contains("format_version 2 is newer"), "{e}");
    }
}
