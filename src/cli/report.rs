//! `axiscal report`: one self-contained HTML page of a calibration, with its validation, a
//! study and figures where given.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use axiscal::calibration::accuracy::read_validation_json;
use axiscal::calibration::report::read_report;
use axiscal::present::html::{HtmlInputs, Image, ValidationSection, report_html};
use axiscal::present::study::read_study_folder;
use clap::Args;

use super::outputs;

#[derive(Args)]
pub struct ReportArgs {
    /// The calibration report (`solve -o`).
    report: PathBuf,
    /// A validation of it (`validate -o`): both models' errors, per pose and overall, and
    /// their histogram.
    #[arg(long, value_name = "VALIDATION.json")]
    validation: Option<PathBuf>,
    /// A study's folder (`study --out`): its findings and plots.
    #[arg(long, value_name = "DIR")]
    study: Option<PathBuf>,
    /// A figure to embed (PNG or SVG, from `render` or `demo`); repeat it for several, shown
    /// in this order.
    #[arg(long, value_name = "FIG.png")]
    figure: Vec<PathBuf>,
    /// The HTML page to write.
    #[arg(short, long, value_name = "REPORT.html")]
    output: PathBuf,
    /// Overwrite the output file.
    #[arg(long)]
    force: bool,
}

pub fn run(args: ReportArgs) -> Result<ExitCode> {
    outputs::check(
        [args.output.as_path()],
        std::iter::once(args.report.as_path())
            .chain(args.validation.as_deref())
            .chain(args.figure.iter().map(PathBuf::as_path)),
        args.force,
    )?;
    let report = read_report(&args.report)?;
    let validation = args
        .validation
        .as_deref()
        .map(read_validation_json)
        .transpose()?;
    let study = args.study.as_deref().map(read_study_folder).transpose()?;
    let figures = args
        .figure
        .iter()
        .map(|p| Image::from_file(p))
        .collect::<Result<Vec<_>, _>>()?;
    let validation_name = args
        .validation
        .as_ref()
        .map(|p| p.display().to_string())
        .unwrap_or_default();
    let validation = match &validation {
        Some(v) => Some(ValidationSection {
            validation: v,
            name: &validation_name,
            histogram: histogram(v)?,
        }),
        None => None,
    };
    let html = report_html(&HtmlInputs {
        report: &report,
        report_name: &args.report.display().to_string(),
        validation,
        study,
        figures,
    });
    outputs::write(&args.output, html.as_bytes(), args.force)?;
    say!("report written to {}", outputs::named(&args.output));
    Ok(ExitCode::SUCCESS)
}

/// The validation's error histogram, drawn as SVG where the plots are built in.
#[cfg(feature = "plots")]
pub fn histogram(v: &axiscal::calibration::accuracy::Validation) -> Result<Option<Image>> {
    let (_, svg) = axiscal::present::plots::error_histograms(v)?;
    Ok(Some(Image::validation_histogram(svg)))
}

#[cfg(not(feature = "plots"))]
pub fn histogram(_: &axiscal::calibration::accuracy::Validation) -> Result<Option<Image>> {
    Ok(None)
}
