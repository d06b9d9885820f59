//! `axiscal validate`: how far the calibrated and the nominal model put the markers at
//! general configurations, against where they were measured.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use axiscal::calibration::accuracy::validate;
use axiscal::calibration::report::{Report, read_report};
use axiscal::io::measurements::read_validation;
use axiscal::io::output::refuse_replacing_inputs;
use axiscal::present::validation_table::validation_table;
use axiscal::robot::{RobotModel, XacroInputs, load_model, load_model_or_bundled};
use clap::Args;

use super::args::XacroArgs;
use super::{console, outputs};

#[derive(Args)]
pub struct ValidateArgs {
    /// The calibration report (`solve -o`, solved with --model).
    report: PathBuf,
    /// Validation CSV: pose,marker,x,y,z (mm) and q1_deg,q2_deg,... (every joint's commanded
    /// angle), optional sample.
    validation: PathBuf,
    /// The nominal robot (URDF, or a xacro template); by default the model the report names.
    #[arg(long, value_name = "FILE.urdf")]
    model: Option<PathBuf>,
    #[command(flatten)]
    xacro: XacroArgs,
    /// Write the validation (every error, per pose and overall, and every prediction) as JSON.
    #[arg(short, long, value_name = "VALIDATION.json")]
    output: Option<PathBuf>,
    /// Write a histogram of both models' errors as this PNG and, beside it, an SVG.
    #[cfg(feature = "plots")]
    #[arg(long, value_name = "ERRORS.png")]
    histogram: Option<PathBuf>,
    /// Overwrite existing output files.
    #[arg(long)]
    force: bool,
}

/// The nominal model: given, or the one the report was solved with.
fn nominal_model(given: Option<&Path>, xacro: &XacroInputs, report: &Report) -> Result<RobotModel> {
    if let Some(path) = given {
        return Ok(load_model(path, xacro)?);
    }
    let Some(nominal) = &report.nominal else {
        bail!("the report was solved without a nominal model; pass --model FILE.urdf");
    };
    // Only a regular file: a pipe the report was solved with (`-`, `/dev/stdin`, `<(...)`) is
    // gone, or is another's now.
    let path = Path::new(&nominal.model);
    if path.is_file() {
        return Ok(load_model(path, xacro)?);
    }
    let bundled = load_model_or_bundled(None, &XacroInputs::default())?;
    if bundled.source == path {
        return Ok(bundled);
    }
    bail!(
        "the report's model {} cannot be found; pass --model FILE.urdf",
        path.display()
    )
}

pub fn run(args: ValidateArgs) -> Result<ExitCode> {
    // The histogram's PNG, then its SVG.
    #[cfg(feature = "plots")]
    if let Some(path) = &args.histogram {
        outputs::refuse_stream(path, "--histogram", "a PNG and an SVG beside it")?;
    }
    #[cfg(feature = "plots")]
    let histogram: Vec<PathBuf> = args
        .histogram
        .iter()
        .flat_map(|p| [p.clone(), p.with_extension("svg")])
        .collect();
    #[cfg(not(feature = "plots"))]
    let histogram: Vec<PathBuf> = Vec::new();
    outputs::check(
        args.output.iter().chain(&histogram).map(PathBuf::as_path),
        [args.report.as_path(), args.validation.as_path()]
            .into_iter()
            .chain(args.model.as_deref()),
        args.force,
    )?;
    let report = read_report(&args.report)?;
    let model = nominal_model(args.model.as_deref(), &args.xacro.inputs(), &report)?;
    // The model the report names is an input too.
    refuse_replacing_inputs(
        args.output.iter().chain(&histogram).map(PathBuf::as_path),
        [model.source.as_path()],
    )?;
    let data = read_validation(&args.validation)?;
    let validation = validate(&report, &model, &data, &args.report.display().to_string())?;
    if let Some(warning) = validation.unknown_markers_warning() {
        tell!("warning: {warning}");
    }
    #[cfg(feature = "plots")]
    let plots = match histogram.is_empty() {
        true => None,
        false => Some(axiscal::present::plots::error_histograms(&validation)?),
    };
    console::print_text(&validation_table(&validation, true));
    if let Some(path) = &args.output {
        let json = serde_json::to_string_pretty(&validation).context("cannot encode it")?;
        outputs::write(path, json.as_bytes(), args.force)?;
        say!("validation written to {}", outputs::named(path));
    }
    #[cfg(feature = "plots")]
    if let (Some((png, svg)), [png_path, svg_path]) = (plots, histogram.as_slice()) {
        outputs::write(png_path, &png, args.force)?;
        outputs::write(svg_path, svg.as_bytes(), args.force)?;
        say!(
            "histogram written to {} and {}",
            png_path.display(),
            svg_path.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}
