//! `axiscal compare`: has the robot changed between two calibrations? Exit 3 when a joint did.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use axiscal::calibration::compare::{CompareOptions, compare};
use axiscal::calibration::report::read_report;
use clap::Args;

use super::args::probability;
use super::{console, outputs};

#[derive(Args)]
pub struct CompareArgs {
    /// The earlier report (`solve -o`).
    old: PathBuf,
    /// The later report.
    new: PathBuf,
    /// False-alarm rate for the whole robot: a robot that did not change is flagged in at most
    /// this fraction of comparisons (Bonferroni over the joints).
    #[arg(long, default_value_t = CompareOptions::default().alpha, value_parser = alpha)]
    alpha: f64,
    /// Fit the new report's measurement frame onto the old one by the axes that did not change
    /// (for a camera set up anew); without it such reports are refused.
    #[arg(long)]
    align: bool,
    /// Also write the comparison as JSON.
    #[arg(short, long, value_name = "CHANGES.json")]
    output: Option<PathBuf>,
    /// Overwrite an existing output file.
    #[arg(long)]
    force: bool,
}

fn alpha(text: &str) -> Result<f64, String> {
    match probability(text)? {
        0.0 => Err("it must be above 0".to_string()),
        v => Ok(v),
    }
}

pub fn run(args: CompareArgs) -> Result<ExitCode> {
    outputs::check(
        args.output.as_deref(),
        [args.old.as_path(), args.new.as_path()],
        args.force,
    )?;
    let old = read_report(&args.old)?;
    let new = read_report(&args.new)?;
    let options = CompareOptions {
        alpha: args.alpha,
        align: args.align,
    };
    let comparison = compare(&old, &new, &options)?;
    say!("{} -> {}", args.old.display(), args.new.display());
    console::print_text(&comparison.text());
    if let Some(path) = &args.output {
        let json =
            serde_json::to_string_pretty(&comparison).context("cannot encode the comparison")?;
        outputs::write(path, json.as_bytes(), args.force)?;
        say!("comparison written to {}", outputs::named(path));
    }
    Ok(if comparison.changed.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(super::REGRESSION)
    })
}
