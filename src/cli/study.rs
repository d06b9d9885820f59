//! `axiscal study`: seeded Monte Carlo of every estimator as one factor of the paper's
//! experiment changes, with a progress bar and Ctrl-C.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result};
use axiscal::experiment::study::{Factor, file_names, levels, run_study};
use axiscal::io::output::OwnedFolder;
use axiscal::present::study::results;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use super::args::choice;
use super::{INTERRUPTED, console, outputs};

#[derive(Args)]
pub struct StudyArgs {
    /// The factors to vary, one at a time, from the paper's experiment.
    #[arg(
        long,
        value_parser = choice::<Factor>(),
        value_delimiter = ',',
        default_value = "noise,markers,arc,samples,bracket"
    )]
    factors: Vec<Factor>,
    /// Trials per level of each factor.
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..=axiscal::limits::MAX_TRIALS))]
    trials: u64,
    /// Seed of the first trial.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output folder.
    #[arg(long, default_value = "captures/study")]
    out: PathBuf,
    /// Overwrite files in the folder that axiscal did not write.
    #[arg(long)]
    force: bool,
}

pub fn run(args: StudyArgs) -> Result<ExitCode> {
    outputs::refuse_stream(&args.out, "--out", "a folder")?;
    let mut out = OwnedFolder::open(
        &args.out,
        ".axiscal-study",
        &file_names(&args.factors),
        args.force,
    )?;
    let cancel = Arc::new(AtomicBool::new(false));
    let flag = cancel.clone();
    ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed))
        .context("cannot install the Ctrl-C handler")?;
    let mut level_count = 0;
    for factor in &args.factors {
        level_count += levels(*factor)?.len();
    }
    let bar = ProgressBar::new(level_count as u64 * args.trials);
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} trials, {eta} left")
            .context("progress style")?
            .progress_chars("=> "),
    );
    bar.set_message("study");
    let records = run_study(
        &args.factors,
        args.trials,
        args.seed,
        &|| bar.inc(1),
        &cancel,
    )?;
    bar.finish_and_clear();
    let Some(records) = records else {
        tell!("cancelled: nothing was written");
        return Ok(ExitCode::from(INTERRUPTED));
    };
    let study = results(&args.factors, args.trials, args.seed, &records)?;
    for (name, bytes) in &study.files {
        out.write(name, bytes)?;
    }
    // The manifest before anything is printed: a run whose printing is cut short (a closed
    // pipe) still owns its folder the next time.
    let files = out.finish()?;
    console::print_text(&study.findings);
    for file in files {
        say!("wrote {}", file.display());
    }
    Ok(ExitCode::SUCCESS)
}
