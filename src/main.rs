//! The `axiscal` command line.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::{Args, Parser, Subcommand};

use axiscal::calibrate::{CalibrationOptions, Method, calibrate};
use axiscal::demo::run_demo;
use axiscal::dh::dh_from_axes;
use axiscal::dh::{DhOptions, Line};
use axiscal::export::calibrated_urdf_from_report;
use axiscal::figure::{View, frame_camera};
use axiscal::markers::load_marker_set;
use axiscal::measurements::read_measurements;
use axiscal::model::{load_urdf, load_urdf_or_bundled};
use axiscal::output::{OwnedFolder, refuse_overwrite, write_atomic};
use axiscal::plan::{Experiment, plan, render_plans};
use axiscal::plot::plot_factor;
use axiscal::render::Renderer;
use axiscal::report::render_text;
use axiscal::report::rows_of;
use axiscal::scene::{Camera as ViewCamera, Layer};
use axiscal::simulate::{
    Camera, Disturbances, MountedUrdf, Protocol, Robot, aid810_nominal, aid810_table2,
    paper_base_pose, perturb, simulate, to_csv,
};
use axiscal::solver::{MlOptions, RobustLoss, SolveOptions};
use axiscal::sources::{SourcePaths, Sources, parse_packages};
use axiscal::study::{Factor, findings, levels, run_study, software_test, summarize};
use indicatif::{ProgressBar, ProgressStyle};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};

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
    /// The paper's experiment simulated on its Table 2 robot, solved by every estimator and set
    /// beside the paper's tables; writes the data, reports and calibrated URDF to a folder.
    Demo(DemoArgs),
    /// Calibrate joint axes from a measurement CSV and print the DH table.
    Solve(SolveArgs),
    /// Simulate the paper's wrist experiment on the AID 810 of its Table 2, with a known truth.
    Simulate(SimulateArgs),
    /// Seeded Monte Carlo: axis and DH errors of every estimator as noise, marker count, arc,
    /// samples or bracket change; a CSV of every trial and PNG plots of the summaries.
    Study(StudyArgs),
    /// Draw the robot with its nominal and calibrated axes, the marker cloud and the calibration
    /// cube to a PNG (offscreen, wgpu).
    Render(RenderArgs),
    /// A window on the same figure: orbit, pan and zoom, toggle layers, turn joints, take
    /// screenshots; reloads when the files change. H in the window lists the keys.
    View(ViewArgs),
    /// Before measuring: the Cramer-Rao bound of every axis and DH parameter of an experiment,
    /// for several marker sets side by side.
    Plan(PlanArgs),
}

#[derive(Args)]
struct StudyArgs {
    /// The factors to vary, one at a time, from the paper's experiment.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "noise,markers,arc,samples,bracket"
    )]
    factors: Vec<Factor>,
    /// Trials per level of each factor.
    #[arg(long, default_value_t = 100)]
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

/// What a figure shows and from where: shared by `render` and `view`.
#[derive(Args)]
struct SceneArgs {
    /// A report from `solve --model`, or a folder `axiscal demo` wrote (without one, the robot
    /// alone).
    report: Option<PathBuf>,
    /// Robot model (URDF); the bundled Motoman AID 810 by default.
    #[arg(long, value_name = "FILE.urdf")]
    model: Option<PathBuf>,
    /// The measurements to draw; by default the file the report names.
    #[arg(long, value_name = "MEASUREMENTS.csv")]
    measurements: Option<PathBuf>,
    /// Where a ROS package of the model's meshes is (package://NAME/...); repeatable. The
    /// folders of ROS_PACKAGE_PATH are searched after these.
    #[arg(long, value_name = "NAME=DIR")]
    package_path: Vec<String>,
    /// Layers to draw.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "robot,nominal,calibrated,markers,cube,grid,labels"
    )]
    show: Vec<Layer>,
    /// Only the markers of this measurement pose (0 first) of every joint.
    #[arg(long, value_name = "K")]
    pose: Option<usize>,
    /// Camera preset; framed automatically.
    #[arg(long, value_enum, default_value = "iso")]
    camera: View,
    /// Camera position (m, robot base frame), overriding the preset's.
    #[arg(long, value_delimiter = ',', value_name = "X,Y,Z", requires = "target")]
    eye: Option<Vec<f32>>,
    /// Point looked at (m, robot base frame).
    #[arg(long, value_delimiter = ',', value_name = "X,Y,Z", requires = "eye")]
    target: Option<Vec<f32>>,
    /// Vertical field of view, degrees.
    #[arg(long, default_value_t = 35.0)]
    fov: f32,
    /// Scale each calibrated axis' deviation from its nominal axis by this (the legend says so).
    #[arg(long, default_value_t = 1.0)]
    exaggerate: f64,
    /// Joint angles to draw the robot at (deg, joint 1 first); by default the report's home.
    /// Measured axes move with the joints; markers stay where they were measured.
    #[arg(long, value_delimiter = ',', value_name = "DEG,...")]
    q_deg: Option<Vec<f64>>,
}

impl SceneArgs {
    fn check(&self) -> Result<()> {
        if !(self.exaggerate.is_finite() && self.exaggerate > 0.0) {
            bail!(
                "--exaggerate must be a positive number, not {}",
                self.exaggerate
            );
        }
        if !(self.fov > 1.0 && self.fov < 170.0) {
            bail!("--fov must be between 1 and 170 degrees, not {}", self.fov);
        }
        Ok(())
    }

    fn paths(&self) -> Result<SourcePaths> {
        Ok(SourcePaths {
            report: self.report.clone(),
            model: self.model.clone(),
            measurements: self.measurements.clone(),
            packages: parse_packages(&self.package_path)?,
        })
    }

    /// The camera given by --eye and --target, if they are.
    fn explicit_camera(&self) -> Result<Option<ViewCamera>> {
        let (Some(eye), Some(target)) = (&self.eye, &self.target) else {
            return Ok(None);
        };
        let v = |x: &[f32], name: &str| -> Result<glam::Vec3> {
            <[f32; 3]>::try_from(x)
                .map(glam::Vec3::from)
                .map_err(|_| anyhow::anyhow!("{name} takes three numbers"))
        };
        Ok(Some(ViewCamera {
            eye: v(eye, "--eye")?,
            target: v(target, "--target")?,
            fov_y_deg: self.fov,
        }))
    }
}

#[derive(Args)]
struct RenderArgs {
    #[command(flatten)]
    scene: SceneArgs,
    #[arg(long, default_value_t = 1920)]
    width: u32,
    #[arg(long, default_value_t = 1080)]
    height: u32,
    /// A transparent background.
    #[arg(long)]
    transparent: bool,
    /// Write the PNG here.
    #[arg(short, long, value_name = "FIG.png")]
    output: PathBuf,
    /// Overwrite an existing output file.
    #[arg(long)]
    force: bool,
}

#[derive(Args)]
struct ViewArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Window width, pixels.
    #[arg(long, default_value_t = 1280)]
    width: u32,
    /// Window height, pixels.
    #[arg(long, default_value_t = 720)]
    height: u32,
    /// Draw this many frames, then exit (for tests and timing; prints the frame rate).
    #[arg(long, value_name = "N")]
    frames: Option<u32>,
    /// With --frames: write the last frame, as the window showed it, to this PNG.
    #[arg(long, value_name = "FILE.png", requires = "frames")]
    screenshot: Option<PathBuf>,
    /// Play the key and mouse events of this file, one a frame, then exit.
    #[arg(long, value_name = "EVENTS.txt", conflicts_with = "frames")]
    script: Option<PathBuf>,
    /// Where the screenshot key (S) writes its numbered PNGs.
    #[arg(long, value_name = "DIR", default_value = ".")]
    screenshot_dir: PathBuf,
    /// Overwrite existing screenshot files named by --screenshot or the script.
    #[arg(long)]
    force: bool,
}

#[derive(Args)]
struct DemoArgs {
    /// Output folder.
    #[arg(long, default_value = "captures/demo")]
    out: PathBuf,
    /// Random seed of the simulated camera noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Overwrite files in the folder that the demo did not write.
    #[arg(long)]
    force: bool,
}

/// The joint-by-joint protocol, as `plan` and `simulate` take it.
#[derive(Args)]
struct ProtocolArgs {
    /// Joints to turn, one at a time.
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
}

impl ProtocolArgs {
    fn protocol(&self) -> Protocol {
        Protocol {
            joints: self.joints.clone(),
            home_deg: self.home_deg.clone(),
            steps: self.steps,
            step_deg: self.step_deg,
        }
    }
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
    #[command(flatten)]
    protocol: ProtocolArgs,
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

#[derive(Clone, Copy, clap::ValueEnum)]
enum SimulatedRobot {
    /// The AID 810 whose wrist is the paper's Table 2 (the calibrated values).
    Table2,
    /// The nominal AID 810 of the paper's Table 1.
    Nominal,
    /// The nominal AID 810 with random DH errors (see --dh-seed, --dh-error-mm, --dh-error-deg).
    Random,
}

#[derive(Args)]
struct SimulateArgs {
    /// Write the measurement CSV here.
    #[arg(short, long, value_name = "MEASUREMENTS.csv")]
    output: PathBuf,
    /// Also write the truth as JSON: the true axes (measurement frame) and DH table.
    #[arg(long, value_name = "TRUTH.json")]
    truth: Option<PathBuf>,
    /// The robot, as DH parameters.
    #[arg(long, value_enum, default_value = "table2")]
    robot: SimulatedRobot,
    /// Simulate this URDF robot exactly instead (the markers go on their set's frame link).
    #[arg(long, value_name = "FILE.urdf", conflicts_with = "robot")]
    model: Option<PathBuf>,
    /// Seed of the random DH errors of --robot random.
    #[arg(long, default_value_t = 1)]
    dh_seed: u64,
    /// Standard deviation of the random errors of a and b, mm.
    #[arg(long, default_value_t = 1.0)]
    dh_error_mm: f64,
    /// Standard deviation of the random errors of alpha, degrees.
    #[arg(long, default_value_t = 0.5)]
    dh_error_deg: f64,
    /// Marker set: a bundled name (t-bracket, flat-plate, cube) or a marker-set file.
    #[arg(long, default_value = "t-bracket")]
    markers: String,
    #[command(flatten)]
    protocol: ProtocolArgs,
    /// Position of the robot base in the measurement frame, mm (default: the paper-like set-up
    /// of the README).
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "X,Y,Z",
        requires = "base_rpy_deg"
    )]
    base_xyz: Option<Vec<f64>>,
    /// Orientation of the robot base in the measurement frame: roll, pitch, yaw in degrees.
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "R,P,Y",
        requires = "base_xyz"
    )]
    base_rpy_deg: Option<Vec<f64>>,
    /// Random seed: the same seed gives the same file.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Camera noise per coordinate (mm); the paper's camera: 0.3.
    #[arg(long, default_value_t = 0.3)]
    sigma: f64,
    /// Samples per marker per pose; the paper averaged 50.
    #[arg(long, default_value_t = 50)]
    samples: usize,
    /// Probability that a sample is not seen (written with empty coordinates).
    #[arg(long, default_value_t = 0.0)]
    occlusion: f64,
    /// Probability that a sample is an outlier.
    #[arg(long, default_value_t = 0.0)]
    outliers: f64,
    /// How far an outlier is displaced, mm.
    #[arg(long, default_value_t = 20.0)]
    outlier_mm: f64,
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
        Command::Demo(args) => run_demo_command(args),
        Command::Study(args) => run_study_command(args),
        Command::Render(args) => run_render(args),
        Command::View(args) => run_view(args),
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
            uncertainties: true,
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
    if args.samples == 0 || args.protocol.steps == 0 {
        bail!("--samples and --steps must be at least 1");
    }
    for (name, p) in [
        ("--occlusion", args.occlusion),
        ("--outliers", args.outliers),
    ] {
        if !(0.0..1.0).contains(&p) {
            bail!("{name} is a probability in [0, 1), not {p}");
        }
    }
    refuse_overwrite(
        std::iter::once(&args.output)
            .chain(&args.truth)
            .map(PathBuf::as_path),
        args.force,
    )?;
    let markers = load_marker_set(&args.markers)?;
    let base = match (&args.base_xyz, &args.base_rpy_deg) {
        (Some(xyz), Some(rpy)) => {
            let ([x, y, z], [r, p, yaw]) = (
                <[f64; 3]>::try_from(xyz.as_slice())
                    .map_err(|_| anyhow::anyhow!("--base-xyz takes three numbers"))?,
                <[f64; 3]>::try_from(rpy.as_slice())
                    .map_err(|_| anyhow::anyhow!("--base-rpy-deg takes three numbers"))?,
            );
            Isometry3::from_parts(
                Translation3::new(x, y, z),
                UnitQuaternion::from_euler_angles(r.to_radians(), p.to_radians(), yaw.to_radians()),
            )
        }
        _ => paper_base_pose(),
    };
    let protocol = args.protocol.protocol();
    let camera = Camera {
        sigma_mm: args.sigma,
        samples: args.samples,
    };
    let disturbances = Disturbances {
        occlusion: args.occlusion,
        outlier_rate: args.outliers,
        outlier_mm: args.outlier_mm,
    };
    let model = args.model.as_deref().map(load_urdf).transpose()?;
    let (rows, truth_axes, truth_dh, described) = match &model {
        Some(model) => {
            let robot = MountedUrdf::new(model, &markers.frame)?;
            check_joints(&protocol.joints, robot.joints())?;
            let axes = Robot::axes(&robot, &protocol.home_deg);
            let dh = dh_from_axes(&axes, None, Some(nalgebra::Vector3::zeros()), &[], &DhOptions::default())
                .iter()
                .map(|r| serde_json::json!({"joint": r.joint, "a_mm": r.a_mm, "b_mm": r.b_mm, "alpha_deg": r.alpha_deg, "beta_deg": r.beta_deg}))
                .collect::<Vec<_>>();
            let rows = simulate(
                &robot,
                &base,
                &markers.markers,
                &protocol,
                &camera,
                &disturbances,
                args.seed,
            );
            (rows, axes, dh, model.source.display().to_string())
        }
        None => {
            let (chain, described) = match args.robot {
                SimulatedRobot::Table2 => (
                    aid810_table2(),
                    "the Motoman AID 810 of the paper's Table 2".to_string(),
                ),
                SimulatedRobot::Nominal => (
                    aid810_nominal(),
                    "the nominal Motoman AID 810 (Table 1)".to_string(),
                ),
                SimulatedRobot::Random => (
                    perturb(
                        &aid810_nominal(),
                        args.dh_error_mm,
                        args.dh_error_deg,
                        args.dh_seed,
                    ),
                    format!(
                        "the Motoman AID 810 with random DH errors (seed {}, {} mm, {} deg)",
                        args.dh_seed, args.dh_error_mm, args.dh_error_deg
                    ),
                ),
            };
            if !matches!(markers.frame.as_str(), "tool0" | "flange") {
                bail!(
                    "a DH robot carries its markers on the flange (tool0), not on '{}'; pass --model FILE.urdf to mount them elsewhere",
                    markers.frame
                );
            }
            check_joints(&protocol.joints, chain.links.len())?;
            let axes = Robot::axes(&chain, &protocol.home_deg);
            let dh = chain
                .links
                .iter()
                .enumerate()
                .map(|(i, l)| serde_json::json!({"joint": i + 1, "a_mm": l.a_mm, "b_mm": l.b_mm, "alpha_deg": l.alpha_deg, "theta_offset_deg": l.theta_offset_deg}))
                .collect::<Vec<_>>();
            let rows = simulate(
                &chain,
                &base,
                &markers.markers,
                &protocol,
                &camera,
                &disturbances,
                args.seed,
            );
            (rows, axes, dh, described)
        }
    };
    let names: Vec<String> = markers.markers.iter().map(|(n, _)| n.clone()).collect();
    let comment = format!(
        "Simulated by axiscal {}: the paper's joint-by-joint protocol on {described}.\n\
         {} with {} LEDs, joints {:?} turned {} x {} deg from home {:?} deg, sigma {} mm, {} samples, seed {}.\n\
         Millimetres in the measurement frame (the calibration cube's edges).",
        env!("CARGO_PKG_VERSION"),
        markers.name,
        markers.markers.len(),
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
        let axes: Vec<serde_json::Value> = truth_axes
            .iter()
            .map(|(joint, line)| {
                let direction = base.rotation * line.direction;
                let point = (base * nalgebra::Point3::from(line.point)).coords;
                let nearest =
                    Line::new(point, direction).nearest_point(&nalgebra::Vector3::zeros());
                serde_json::json!({
                    "joint": joint,
                    "direction": [direction.x, direction.y, direction.z],
                    "point": [nearest.x, nearest.y, nearest.z],
                })
            })
            .collect();
        let truth = serde_json::json!({
            "frame": "measurement",
            "robot": described,
            "base_to_measurement": rows_of(&base.to_homogeneous()),
            "home_deg": protocol.home_deg,
            "axes": axes,
            "dh": truth_dh,
        });
        let json = serde_json::to_string_pretty(&truth).context("cannot encode the truth")?;
        write_atomic(path, json.as_bytes(), args.force)?;
        println!("truth written to {}", path.display());
    }
    Ok(())
}

fn check_joints(joints: &[u32], available: usize) -> Result<()> {
    match joints.iter().find(|&&j| j == 0 || j as usize > available) {
        Some(j) => bail!("joint {j} does not exist: the robot has joints 1 to {available}"),
        None => Ok(()),
    }
}

fn run_plan(args: PlanArgs) -> Result<()> {
    if !(args.sigma.is_finite() && args.sigma > 0.0) {
        bail!(
            "--sigma must be a positive number of mm, not {}",
            args.sigma
        );
    }
    let protocol = args.protocol.protocol();
    if !(protocol.step_deg.is_finite() && protocol.step_deg != 0.0)
        || protocol.steps == 0
        || args.samples == 0
    {
        bail!("--steps, --step-deg and --samples must be non-zero");
    }
    refuse_overwrite(args.output.as_deref(), args.force)?;
    let model = load_urdf_or_bundled(args.model.as_deref())?;
    let experiment = Experiment {
        joints: protocol.joints,
        home_deg: protocol.home_deg,
        steps: protocol.steps,
        step_deg: protocol.step_deg,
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

fn run_demo_command(args: DemoArgs) -> Result<()> {
    let model = load_urdf_or_bundled(None)?;
    let output = run_demo(&model, &args.out, args.seed, args.force)?;
    print!("{}", output.text);
    println!();
    for file in &output.files {
        println!("wrote {}", file.display());
    }
    Ok(())
}

fn csv_of<T: serde::Serialize>(rows: &[T]) -> Result<Vec<u8>> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    for row in rows {
        writer.serialize(row).context("cannot write a CSV row")?;
    }
    writer.into_inner().context("cannot finish the CSV")
}

fn run_study_command(args: StudyArgs) -> Result<()> {
    if args.trials == 0 {
        bail!("--trials must be at least 1");
    }
    let mut names: Vec<String> = [
        "trials.csv",
        "summary.csv",
        "software_test.csv",
        "findings.txt",
    ]
    .map(String::from)
    .to_vec();
    names.extend(args.factors.iter().map(|f| format!("{}.png", f.name())));
    let mut out = OwnedFolder::open(&args.out, ".axiscal-study", &names, args.force)?;

    let cancel = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let flag = cancel.clone();
    ctrlc::set_handler(move || flag.store(true, std::sync::atomic::Ordering::Relaxed))
        .context("cannot install the Ctrl-C handler")?;
    let levels: usize = args
        .factors
        .iter()
        .map(|f| levels(*f).map(|l| l.len()))
        .sum::<Result<usize>>()?;
    let bar = ProgressBar::new(levels as u64 * args.trials);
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
        eprintln!("cancelled: nothing was written");
        std::process::exit(130);
    };
    let summary = summarize(&records);
    let software = software_test(5, args.trials.max(100), args.seed);
    let text = findings(&summary, &software);
    out.write("trials.csv", &csv_of(&records)?)?;
    out.write("summary.csv", &csv_of(&summary)?)?;
    out.write("software_test.csv", &csv_of(&software)?)?;
    out.write("findings.txt", text.as_bytes())?;
    for factor in &args.factors {
        let rows: Vec<_> = summary
            .iter()
            .filter(|r| r.factor == factor.name())
            .cloned()
            .collect();
        let title = format!(
            "Axis errors against {}: joints 3-6 of the paper's experiment, {} trials per level",
            factor.description(),
            args.trials
        );
        out.write(
            &format!("{}.png", factor.name()),
            &plot_factor(&rows, &title, factor.description())?,
        )?;
    }
    print!("{text}");
    for file in out.finish()? {
        println!("wrote {}", file.display());
    }
    Ok(())
}

fn run_render(args: RenderArgs) -> Result<()> {
    refuse_overwrite([args.output.as_path()], args.force)?;
    let figure = &args.scene;
    figure.check()?;
    let sources = Sources::load(&figure.paths()?)?;
    let q_deg = figure.q_deg.clone().unwrap_or_else(|| sources.home_deg());
    let (scene, warnings) = sources.scene(&q_deg, figure.exaggerate);
    for warning in &warnings {
        eprintln!("warning: {warning}");
    }
    let mut scene = scene.filtered(&figure.show);
    if let Some(pose) = figure.pose {
        scene = scene.only_pose(pose);
    }
    if args.transparent {
        scene.background.w = 0.0;
    }
    let camera = match figure.explicit_camera()? {
        Some(camera) => camera,
        None => frame_camera(
            &scene,
            figure.camera,
            &figure.show,
            figure.fov,
            args.width as f32 / args.height as f32,
        ),
    };
    let renderer = Renderer::new()?;
    let image = renderer.render(&scene, &camera, args.width, args.height)?;
    write_atomic(&args.output, &image.to_png()?, args.force)?;
    println!(
        "{} x {} figure written to {} ({})",
        args.width,
        args.height,
        args.output.display(),
        renderer.adapter()
    );
    Ok(())
}

fn run_view(args: ViewArgs) -> Result<()> {
    let figure = &args.scene;
    figure.check()?;
    if args.width == 0 || args.height == 0 {
        bail!(
            "the window must be at least 1 x 1 pixels, not {} x {}",
            args.width,
            args.height
        );
    }
    if let Some(path) = &args.screenshot {
        refuse_overwrite([path.as_path()], args.force)?;
    }
    if args.frames == Some(0) {
        bail!("--frames must be at least 1");
    }
    let script = args
        .script
        .as_ref()
        .map(|path| -> Result<_> {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("cannot read the script {}", path.display()))?;
            Ok(axiscal::viewer::script::parse(&text, path)?)
        })
        .transpose()?;
    if !args.screenshot_dir.is_dir() {
        bail!(
            "--screenshot-dir {} is not a folder",
            args.screenshot_dir.display()
        );
    }
    axiscal::viewer::run(axiscal::viewer::ViewOptions {
        paths: figure.paths()?,
        layers: figure.show.clone(),
        pose: figure.pose,
        view: figure.camera,
        camera: figure.explicit_camera()?,
        fov: figure.fov,
        exaggerate: figure.exaggerate,
        q_deg: figure.q_deg.clone(),
        size: (args.width, args.height),
        frames: args.frames,
        screenshot: args.screenshot,
        script,
        screenshot_dir: args.screenshot_dir,
        force: args.force,
    })
}
