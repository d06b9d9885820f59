//! The `axiscal` command line.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::{Args, Parser, Subcommand};

use axiscal::calibrate::{CalibrationOptions, Method, calibrate};
use axiscal::dh::{DhOptions, Line};
use axiscal::export::calibrated_urdf_from_report;
use axiscal::markers::load_marker_set;
use axiscal::measurements::read_measurements;
use axiscal::model::{AID810_URDF, load_urdf, parse_urdf};
use axiscal::output::{refuse_overwrite, write_atomic};
use axiscal::plan::{Experiment, plan, render_plans};
use axiscal::report::render_text;
use axiscal::simulate::{
    Camera, Protocol, aid810_table2, paper_base_pose, simulate, t_bracket, to_csv,
};
use axiscal::solver::{MlOptions, RobustLoss, SolveOptions};

#[derive(Parser)]
#[command(
    name = "axiscal",
    version,
    about = "Calibrates the joint axes of robot arms from 3D marker measurements"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Calibrate joint axes from a measurement CSV and print the DH table.
    Solve(SolveArgs),
    /// Simulate the paper's wrist experiment on the AID 810 of its Table 2, with a known truth.
    Simulate(SimulateArgs),
    /// Before measuring: the Cramer-Rao bound of every axis and DH parameter of an experiment,
    /// for several marker sets side by side.
    Plan(PlanArgs),
}

#[derive(Args)]
struct PlanArgs {
    /// Robot model (URDF); the bundled Motoman AID 810 by default.
    #[arg(long, value_name = "FILE.urdf")]
    model: Option<PathBuf>,
    /// Marker sets to compare: bundled names (t-bracket, flat-plate, cube) or marker-set files.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "t-bracket,flat-plate,cube"
    )]
    markers: Vec<String>,
    /// Joints to calibrate, one at a time.
    #[arg(long, value_delimiter = ',', default_value = "3,4,5,6")]
    joints: Vec<u32>,
    /// Home configuration (deg, joint 1 first).
    #[arg(long, value_delimiter = ',', default_value = "0,0,0,0,30,0")]
    home_deg: Vec<f64>,
    /// Steps per joint.
    #[arg(long, default_value_t = 6)]
    steps: usize,
    /// Size of each step, degrees.
    #[arg(long, default_value_t = 10.0)]
    step_deg: f64,
    /// Camera noise per coordinate per sample, mm.
    #[arg(long, default_value_t = 0.3)]
    sigma: f64,
    /// Samples averaged per marker per pose.
    #[arg(long, default_value_t = 1)]
    samples: usize,
    /// Also write the bounds as JSON.
    #[arg(short, long, value_name = "PLAN.json")]
    output: Option<PathBuf>,
    /// Overwrite an existing output file.
    #[arg(long)]
    force: bool,
}

#[derive(Args)]
struct SolveArgs {
    /// Measurement CSV: columns joint,pose,marker,x,y,z (mm), optional sample,angle_deg.
    measurements: PathBuf,
    /// Estimator.
    #[arg(long, value_enum, default_value = "ml")]
    method: Method,
    /// Robust loss for --method ml: down-weights and reports outlying observations.
    #[arg(long, value_enum)]
    robust: Option<Robust>,
    /// Camera noise per coordinate per sample (mm) for the uncertainties; estimated from the
    /// residuals when not given.
    #[arg(long, value_name = "MM")]
    sigma: Option<f64>,
    /// Nominal robot (URDF): print its DH table beside the calibrated one, with differences.
    #[arg(long, value_name = "FILE.urdf")]
    model: Option<PathBuf>,
    /// Home configuration (deg, comma-separated, joint 1 first) at which the axes were measured;
    /// by default each joint's angle_deg in its pose 0, others 0.
    #[arg(long, value_delimiter = ',', value_name = "DEG,...")]
    home_deg: Vec<f64>,
    /// Write the JSON report here.
    #[arg(short, long, value_name = "REPORT.json")]
    output: Option<PathBuf>,
    /// Write the calibrated robot here: the --model URDF with every calibrated joint on its
    /// measured axis (needs --model).
    #[arg(long, value_name = "OUT.urdf")]
    export_urdf: Option<PathBuf>,
    /// Overwrite existing output files.
    #[arg(long)]
    force: bool,
    /// Reject a pose whose polar error (largest entry of E = U - I) exceeds this.
    #[arg(long, default_value_t = SolveOptions::default().max_polar_error)]
    max_polar_error: f64,
    /// Reject a pose turned less than this from the reference (degrees).
    #[arg(long, default_value_t = SolveOptions::default().min_rotation_deg)]
    min_rotation_deg: f64,
    /// Refuse marker clouds whose condition number exceeds this (near-planar markers).
    #[arg(long, default_value_t = SolveOptions::default().max_condition)]
    max_condition: f64,
    /// Flag inter-marker distances that change by more than this many noise deviations.
    #[arg(long, default_value_t = SolveOptions::default().rigidity_sigmas)]
    rigidity_sigmas: f64,
    /// Neighbouring axes within this many degrees of parallel get Hayati's beta instead of b.
    #[arg(long, default_value_t = DhOptions::default().parallel_tol_deg)]
    parallel_tol_deg: f64,
    /// Neighbouring axes closer than this (mm) count as intersecting.
    #[arg(long, default_value_t = DhOptions::default().intersect_tol_mm)]
    intersect_tol_mm: f64,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum Robust {
    Huber,
    Cauchy,
}

#[derive(Args)]
struct SimulateArgs {
    /// Write the measurement CSV here.
    #[arg(short, long, value_name = "MEASUREMENTS.csv")]
    output: PathBuf,
    /// Also write the true axes (measurement frame) as JSON.
    #[arg(long, value_name = "TRUTH.json")]
    truth: Option<PathBuf>,
    /// Random seed: the same seed gives the same file.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Camera noise per coordinate (mm); the paper's camera: 0.3.
    #[arg(long, default_value_t = 0.3)]
    sigma: f64,
    /// Samples per marker per pose; the paper averaged 50.
    #[arg(long, default_value_t = 50)]
    samples: usize,
    /// Decimals written per coordinate.
    #[arg(long, default_value_t = 4)]
    decimals: usize,
    /// Overwrite existing output files.
    #[arg(long)]
    force: bool,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Solve(args) => run_solve(args),
        Command::Simulate(args) => run_simulate(args),
        Command::Plan(args) => run_plan(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error:#}");
            ExitCode::FAILURE
        }
    }
}

fn run_solve(args: SolveArgs) -> Result<()> {
    for (name, value) in [
        ("--max-polar-error", args.max_polar_error),
        ("--min-rotation-deg", args.min_rotation_deg),
        ("--max-condition", args.max_condition),
        ("--rigidity-sigmas", args.rigidity_sigmas),
        ("--parallel-tol-deg", args.parallel_tol_deg),
        ("--intersect-tol-mm", args.intersect_tol_mm),
    ] {
        if !(value.is_finite() && value >= 0.0) {
            bail!("{name} must be a non-negative number, not {value}");
        }
    }
    if let Some(sigma) = args.sigma
        && !(sigma.is_finite() && sigma > 0.0)
    {
        bail!("--sigma must be a positive number of mm, not {sigma}");
    }
    refuse_overwrite(
        args.output
            .iter()
            .chain(&args.export_urdf)
            .map(PathBuf::as_path),
        args.force,
    )?;
    if args.export_urdf.is_some() && args.model.is_none() {
        bail!("--export-urdf needs the nominal model: pass --model FILE.urdf");
    }
    let measurements = read_measurements(&args.measurements)?;
    let model = args.model.as_deref().map(load_urdf).transpose()?;
    let options = CalibrationOptions {
        solve: SolveOptions {
            max_polar_error: args.max_polar_error,
            min_rotation_deg: args.min_rotation_deg,
            max_condition: args.max_condition,
            rigidity_sigmas: args.rigidity_sigmas,
            sigma_mm: args.sigma,
        },
        dh: DhOptions {
            parallel_tol_deg: args.parallel_tol_deg,
            intersect_tol_mm: args.intersect_tol_mm,
        },
        ml: MlOptions {
            robust: args.robust.map(|r| match r {
                Robust::Huber => RobustLoss::Huber,
                Robust::Cauchy => RobustLoss::Cauchy,
            }),
        },
        home_deg: args.home_deg,
    };
    let report = calibrate(&measurements, args.method, model.as_ref(), &options)?;
    print!("{}", render_text(&report));
    if let Some(path) = &args.output {
        let json = serde_json::to_string_pretty(&report).context("cannot encode the report")?;
        write_atomic(path, json.as_bytes(), args.force)?;
        println!("\nreport written to {}", path.display());
    }
    if let (Some(path), Some(model)) = (&args.export_urdf, &model) {
        let text = calibrated_urdf_from_report(model, &report)?;
        write_atomic(path, text.as_bytes(), args.force)?;
        // Read it back as any URDF consumer would.
        load_urdf(path).context("the calibrated URDF does not read back")?;
        println!("calibrated URDF written to {}", path.display());
    }
    Ok(())
}

fn run_simulate(args: SimulateArgs) -> Result<()> {
    if !(args.sigma.is_finite() && args.sigma >= 0.0) {
        bail!(
            "--sigma must be a non-negative number of mm, not {}",
            args.sigma
        );
    }
    if args.samples == 0 {
        bail!("--samples must be at least 1");
    }
    refuse_overwrite(
        std::iter::once(&args.output)
            .chain(&args.truth)
            .map(PathBuf::as_path),
        args.force,
    )?;
    let robot = aid810_table2();
    let base = paper_base_pose();
    let markers = t_bracket();
    let protocol = Protocol::paper_wrist();
    let camera = Camera {
        sigma_mm: args.sigma,
        samples: args.samples,
    };
    let rows = simulate(&robot, &base, &markers, &protocol, &camera, args.seed);
    let names: Vec<String> = markers.iter().map(|(n, _)| n.clone()).collect();
    let comment = format!(
        "Simulated by axiscal {}: the paper's wrist experiment on the Motoman AID 810 of its Table 2.\n\
         T-bracket with 5 LEDs, joints {:?} turned {} x {} deg from home {:?} deg, sigma {} mm, {} samples, seed {}.\n\
         Millimetres in the measurement frame (the calibration cube's edges).",
        env!("CARGO_PKG_VERSION"),
        protocol.joints,
        protocol.steps,
        protocol.step_deg,
        protocol.home_deg,
        args.sigma,
        args.samples,
        args.seed
    );
    let csv = to_csv(&rows, &names, &comment, Some(args.decimals));
    write_atomic(&args.output, csv.as_bytes(), args.force)?;
    println!("{} rows written to {}", rows.len(), args.output.display());
    if let Some(path) = &args.truth {
        let axes: Vec<serde_json::Value> = robot
            .axes(&base, &protocol.home_deg)
            .iter()
            .map(|(joint, Line { point, direction })| {
                let nearest =
                    Line::new(*point, *direction).nearest_point(&nalgebra::Vector3::zeros());
                serde_json::json!({
                    "joint": joint,
                    "direction": [direction.x, direction.y, direction.z],
                    "point": [nearest.x, nearest.y, nearest.z],
                })
            })
            .collect();
        let dh: Vec<serde_json::Value> = robot
            .links
            .iter()
            .enumerate()
            .map(|(i, l)| {
                serde_json::json!({"joint": i + 1, "a_mm": l.a_mm, "b_mm": l.b_mm, "alpha_deg": l.alpha_deg, "theta_offset_deg": l.theta_offset_deg})
            })
            .collect();
        let truth = serde_json::json!({"frame": "measurement", "home_deg": protocol.home_deg, "axes": axes, "dh": dh});
        let json = serde_json::to_string_pretty(&truth).context("cannot encode the truth")?;
        write_atomic(path, json.as_bytes(), args.force)?;
        println!("truth written to {}", path.display());
    }
    Ok(())
}

fn run_plan(args: PlanArgs) -> Result<()> {
    if !(args.sigma.is_finite() && args.sigma > 0.0) {
        bail!(
            "--sigma must be a positive number of mm, not {}",
            args.sigma
        );
    }
    if !(args.step_deg.is_finite() && args.step_deg != 0.0) || args.steps == 0 || args.samples == 0
    {
        bail!("--steps, --step-deg and --samples must be non-zero");
    }
    refuse_overwrite(args.output.as_deref(), args.force)?;
    let model = match &args.model {
        Some(path) => load_urdf(path)?,
        None => parse_urdf(
            AID810_URDF,
            std::path::Path::new("models/motoman_aid810.urdf"),
        )?,
    };
    let experiment = Experiment {
        joints: args.joints,
        home_deg: args.home_deg,
        steps: args.steps,
        step_deg: args.step_deg,
        sigma_mm: args.sigma,
        samples: args.samples,
    };
    let plans = args
        .markers
        .iter()
        .map(|name| plan(&model, &load_marker_set(name)?, &experiment))
        .collect::<Result<Vec<_>>>()?;
    print!("{}", render_plans(&plans, &experiment));
    if let Some(path) = &args.output {
        let json = serde_json::to_string_pretty(&plans).context("cannot encode the plan")?;
        write_atomic(path, json.as_bytes(), args.force)?;
        println!("\nplan written to {}", path.display());
    }
    Ok(())
}
