//! `axiscal plan`: the Cramer-Rao bounds of an experiment before anything is measured.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use axiscal::experiment::paper;
use axiscal::experiment::plan::{Experiment, PlanFile, plan};
use axiscal::io::markers::load_marker_set;
use axiscal::present::plan_table::plan_table;
use axiscal::robot::load_model_or_bundled;
use axiscal::solver::NoiseModel;
use clap::Args;

use super::args::{ProtocolArgs, XacroArgs, count, sigma_mm};
use super::noise::NoiseModelArgs;
use super::{console, outputs};
use axiscal::limits;

#[derive(Args)]
pub struct PlanArgs {
    /// Robot model (URDF, or a xacro template); the bundled Motoman AID 810 by default.
    #[arg(long, value_name = "FILE.urdf")]
    model: Option<PathBuf>,
    #[command(flatten)]
    xacro: XacroArgs,
    /// Marker sets to compare: bundled names (t-bracket, flat-plate, cube) or marker-set files.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "t-bracket,flat-plate,cube"
    )]
    markers: Vec<String>,
    #[command(flatten)]
    protocol: ProtocolArgs,
    /// Camera noise per coordinate per sample, mm.
    #[arg(long, default_value_t = paper::SIGMA_MM, value_parser = sigma_mm)]
    sigma: f64,
    #[command(flatten)]
    noise_model: NoiseModelArgs,
    /// Samples averaged per marker per pose.
    #[arg(long, default_value_t = 1, value_parser = count::<{ limits::MAX_SAMPLES }>)]
    samples: usize,
    /// Also write the bounds as JSON.
    #[arg(short, long, value_name = "PLAN.json")]
    output: Option<PathBuf>,
    /// Overwrite an existing output file.
    #[arg(long)]
    force: bool,
}

pub fn run(args: PlanArgs) -> Result<ExitCode> {
    // A marker set is a bundled name or a file.
    let marker_files: Vec<&std::path::Path> = args
        .markers
        .iter()
        .map(std::path::Path::new)
        .filter(|p| p.is_file())
        .collect();
    outputs::check(
        args.output.as_deref(),
        args.model
            .as_deref()
            .into_iter()
            .chain(marker_files)
            .chain(args.noise_model.inputs()),
        args.force,
    )?;
    let model = load_model_or_bundled(args.model.as_deref(), &args.xacro.inputs())?;
    let protocol = args.protocol.protocol(&model.chain)?;
    let experiment = Experiment {
        joints: protocol.joints,
        home_deg: protocol.home_deg,
        steps: protocol.steps,
        step_deg: protocol.step_deg,
        noise: args.noise_model.model()?.unwrap_or(NoiseModel::Isotropic {
            sigma_mm: args.sigma,
        }),
        samples: args.samples,
    };
    let plans = args
        .markers
        .iter()
        .map(|name| Ok(plan(&model, &load_marker_set(name)?, &experiment)?))
        .collect::<Result<Vec<_>>>()?;
    console::print_text(&plan_table(&plans, &experiment));
    if let Some(path) = &args.output {
        let file = PlanFile::new(&model, &experiment, plans);
        let json = serde_json::to_string_pretty(&file).context("cannot encode the plan")?;
        outputs::write(path, json.as_bytes(), args.force)?;
        say!("\nplan written to {}", outputs::named(path));
    }
    Ok(ExitCode::SUCCESS)
}
