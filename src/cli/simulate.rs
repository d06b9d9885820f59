//! `axiscal simulate`: the protocol on a DH or URDF robot, measured by a noisy camera, with
//! the truth beside it.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use axiscal::experiment::paper;
use axiscal::experiment::simulate::{
    Disturbances, MountedRobot, Noise, Protocol, model_truth, perturb, simulate_camera,
    table_truth, to_csv, truth,
};
use axiscal::experiment::take::simulate::{TakeRecording, simulate_take, take_joint_log};
use axiscal::experiment::validation_poses::{ValidationPlan, simulate_validation, validation_csv};
use axiscal::io::markers::load_marker_set;
use axiscal::io::recordings::{Limits, c3d_bytes, trc_text};
use axiscal::io::lines::is_standard_stream;
use axiscal::limits;
use axiscal::robot::{Chain, XacroInputs, aid810, load_model, load_model_or_bundled};
use clap::Args;
use nalgebra::{Isometry3, Translation3, UnitQuaternion};

use super::args::{
    ProtocolArgs, XacroArgs, angles_deg, count, gain_error, length_mm, noise_mm, point_mm,
    positive, probability, spread_deg,
};
use super::noise::NoiseModelArgs;
use super::outputs;

/// Refuses a file of more than [`limits::MAX_SIMULATED_ROWS`] rows before simulating any.
fn check_rows(what: &str, rows: u64) -> Result<()> {
    if rows > limits::MAX_SIMULATED_ROWS {
        anyhow::bail!(
            "the {what} file would have {rows} rows, more than the limit of {}: use fewer samples, steps, configurations or repeats",
            limits::MAX_SIMULATED_ROWS
        );
    }
    Ok(())
}

/// Refuses a take that `import` would refuse as too long (more frames, or points in all
/// frames, than its reader's [`Limits`]), before recording any of it: the frames of the
/// still holds and of the moves between them, as the take's schedule counts them.
fn check_take_size(args: &SimulateArgs, protocol: &Protocol, markers: u64) -> Result<()> {
    let still = (args.still_s * args.rate_hz).round().max(1.0);
    let moving = (protocol.step_deg.abs() / args.speed_deg_s * args.rate_hz).ceil();
    let joints = protocol.joints.len() as f64;
    let steps = protocol.steps as f64;
    // Home, then per joint each step's move and hold, the move back home and its hold.
    let frames = still * (1.0 + joints * (steps + 1.0)) + joints * 2.0 * steps * moving;
    let limits = Limits::default();
    if frames > limits.max_frames as f64 || frames * markers as f64 > limits.max_total_points as f64
    {
        anyhow::bail!(
            "the take would have {frames:.0} frames of {markers} markers, more than a take may have ({} frames, {} points in all): use a shorter --still-s, a lower --rate-hz or a faster --speed-deg-s",
            limits.max_frames,
            limits.max_total_points
        );
    }
    Ok(())
}

/// Decimals per coordinate, 0 to [`limits::MAX_DECIMALS`].
fn decimals(text: &str) -> Result<usize, String> {
    match text.trim().parse::<usize>() {
        Ok(n) if n <= limits::MAX_DECIMALS => Ok(n),
        Ok(n) => Err(format!("it must be 0 to {}, not {n}", limits::MAX_DECIMALS)),
        Err(_) => Err(format!("'{text}' is not a whole number")),
    }
}

fn correlation(text: &str) -> Result<f64, String> {
    let value = probability(text)?;
    if value > 0.99 {
        return Err(format!("{value} is above 0.99"));
    }
    Ok(value)
}

/// The recording format a take is written in, from the output's extension.
enum TakeFormat {
    C3d,
    Trc,
}

fn take_format(path: &std::path::Path) -> Result<TakeFormat> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("c3d") => Ok(TakeFormat::C3d),
        Some("trc") => Ok(TakeFormat::Trc),
        _ => anyhow::bail!(
            "{}: a take is written as C3D or TRC; name the output TAKE.c3d or TAKE.trc",
            path.display()
        ),
    }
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
pub struct SimulateArgs {
    /// Write the measurement CSV here (with --take: a recording, TAKE.c3d or TAKE.trc).
    #[arg(short, long, value_name = "MEASUREMENTS.csv")]
    output: PathBuf,
    /// Write a continuous take as a motion-capture system records it instead: still at home,
    /// each joint's sweep and its return home, smooth motion between poses, noise correlated
    /// from frame to frame, a few dropouts. The output's extension (.c3d, .trc) picks the format.
    #[arg(long)]
    take: bool,
    /// Frames per second of the take.
    #[arg(long, default_value_t = TakeRecording::default().rate_hz, value_parser = positive, requires = "take")]
    rate_hz: f64,
    /// How long the take holds each pose, seconds (a long hold makes a long take).
    #[arg(long, default_value_t = TakeRecording::default().still_s, value_parser = positive, requires = "take")]
    still_s: f64,
    /// Joint speed between the take's poses, degrees per second.
    #[arg(long, default_value_t = TakeRecording::default().speed_deg_s, value_parser = positive, requires = "take")]
    speed_deg_s: f64,
    /// The take's noise correlation from one frame to the next (AR(1), 0 to 0.99).
    #[arg(long, default_value_t = TakeRecording::default().correlation, value_parser = correlation, requires = "take")]
    correlation: f64,
    /// Also write the robot controller's joint log of the take (time_s,q1_deg,... at 1/4 of
    /// the frame rate), which `import --joint-log` reads.
    #[arg(long, value_name = "LOG.csv", requires = "take")]
    joint_log: Option<PathBuf>,
    /// Probability per marker and frame that a dropout (up to 0.1 s) starts in the take.
    #[arg(long, default_value_t = TakeRecording::default().dropout_rate, value_parser = probability, requires = "take")]
    dropouts: f64,
    /// Also write the truth as JSON: the true axes (measurement frame) and DH table.
    #[arg(long, value_name = "TRUTH.json")]
    truth: Option<PathBuf>,
    /// The robot, as DH parameters.
    #[arg(long, value_enum, default_value = "table2")]
    robot: SimulatedRobot,
    /// Simulate this URDF robot (or xacro template) exactly instead (the markers go on their
    /// set's frame link).
    #[arg(long, value_name = "FILE.urdf", conflicts_with = "robot")]
    model: Option<PathBuf>,
    #[command(flatten)]
    xacro: XacroArgs,
    /// Seed of the random DH errors of --robot random.
    #[arg(long, default_value_t = 1)]
    dh_seed: u64,
    /// Standard deviation of the random errors of a and b, mm.
    #[arg(long, default_value_t = 1.0, value_parser = noise_mm)]
    dh_error_mm: f64,
    /// Standard deviation of the random errors of alpha, degrees.
    #[arg(long, default_value_t = 0.5, value_parser = spread_deg)]
    dh_error_deg: f64,
    /// Marker set: a bundled name (t-bracket, flat-plate, cube) or a marker-set file.
    #[arg(long, default_value = paper::BRACKET)]
    markers: String,
    #[command(flatten)]
    protocol: ProtocolArgs,
    /// Position of the robot base in the measurement frame, mm (default: the paper-like set-up
    /// of the README).
    #[arg(long, value_name = "X,Y,Z", requires = "base_rpy_deg", allow_hyphen_values = true,
          value_parser = point_mm)]
    base_xyz: Option<[f64; 3]>,
    /// Orientation of the robot base in the measurement frame: roll, pitch, yaw in degrees.
    #[arg(long, value_name = "R,P,Y", requires = "base_xyz", allow_hyphen_values = true,
          value_parser = angles_deg)]
    base_rpy_deg: Option<[f64; 3]>,
    /// Random seed: the same seed gives the same file.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Camera noise per coordinate (mm); the paper's camera: 0.3.
    #[arg(long, default_value_t = paper::SIGMA_MM, value_parser = noise_mm)]
    sigma: f64,
    /// A camera whose noise is not isotropic, in place of --sigma (not for --take).
    #[command(flatten)]
    noise_model: NoiseModelArgs,
    /// Samples per marker per pose; the paper averaged 50.
    #[arg(long, default_value_t = paper::SAMPLES, value_parser = count::<{ limits::MAX_SAMPLES }>)]
    samples: usize,
    /// Probability that a sample is not seen (written with empty coordinates).
    #[arg(long, default_value_t = 0.0, value_parser = probability)]
    occlusion: f64,
    /// Probability that a sample is an outlier.
    #[arg(long, default_value_t = 0.0, value_parser = probability)]
    outliers: f64,
    /// How far an outlier is displaced, mm.
    #[arg(long, default_value_t = 20.0, value_parser = length_mm)]
    outlier_mm: f64,
    /// Every turned joint turns this fraction more than commanded (0.003: 0.3%), an encoder's
    /// scale error; the file keeps the commanded angles.
    #[arg(long, default_value_t = 0.0, value_parser = gain_error)]
    gain_error: f64,
    /// Also write this many random configurations (the --joints within the model's limits,
    /// the others at home) as a validation file for `validate`: same robot, base, bracket and
    /// noise.
    #[arg(long, value_name = "N", conflicts_with = "take", value_parser = count::<{ limits::MAX_POSES }>)]
    validation: Option<usize>,
    /// Where the validation file goes (default: NAME_validation.csv beside -o).
    #[arg(long, value_name = "FILE.csv", requires = "validation")]
    validation_output: Option<PathBuf>,
    /// Measure each validation configuration this many times (ISO 9283 repeatability).
    #[arg(long, default_value_t = 1, value_parser = count::<{ limits::MAX_POSES }>, requires = "validation")]
    validation_repeats: usize,
    /// Decimals written per coordinate.
    #[arg(long, default_value_t = 4, value_parser = decimals)]
    decimals: usize,
    /// Overwrite existing output files.
    #[arg(long)]
    force: bool,
}

/// The validation file's path: given, or NAME_validation.csv beside the measurements.
fn validation_path(args: &SimulateArgs) -> Result<Option<PathBuf>> {
    if args.validation.is_none() {
        return Ok(None);
    }
    if args.validation_output.is_none() && is_standard_stream(&args.output) {
        anyhow::bail!(
            "--validation writes its file beside the measurements, which go to standard output (-o -): name it with --validation-output"
        );
    }
    Ok(Some(args.validation_output.clone().unwrap_or_else(|| {
        let stem = args
            .output
            .file_stem()
            .unwrap_or_default()
            .to_string_lossy();
        args.output.with_file_name(format!("{stem}_validation.csv"))
    })))
}

pub fn run(args: SimulateArgs) -> Result<ExitCode> {
    let validation_output = validation_path(&args)?;
    // A marker set is a bundled name or a file.
    let marker_file = Some(std::path::Path::new(&args.markers)).filter(|p| p.is_file());
    outputs::check(
        std::iter::once(&args.output)
            .chain(&args.truth)
            .chain(&args.joint_log)
            .chain(&validation_output)
            .map(PathBuf::as_path),
        args.model
            .as_deref()
            .into_iter()
            .chain(marker_file)
            .chain(args.noise_model.inputs()),
        args.force,
    )?;
    let markers = load_marker_set(&args.markers)?;
    let measurement_from_base = match (args.base_xyz, args.base_rpy_deg) {
        (Some([x, y, z]), Some([r, p, yaw])) => Isometry3::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_euler_angles(r.to_radians(), p.to_radians(), yaw.to_radians()),
        ),
        _ => paper::measurement_from_base(),
    };
    let (robot, truth_dh, limits_deg, protocol) = match &args.model {
        Some(path) => {
            let model = load_model(path, &args.xacro.inputs())?;
            let protocol = args.protocol.protocol(&model.chain)?;
            let dh = model_truth(&model, &protocol.home_deg);
            let described = model.source.display().to_string();
            let limits = model.limits_deg();
            (
                MountedRobot::new(model.chain, &markers.frame, described)?,
                dh,
                limits,
                protocol,
            )
        }
        None => {
            let (table, described) = match args.robot {
                SimulatedRobot::Table2 => (
                    aid810::table2(),
                    "the Motoman AID 810 of the paper's Table 2".to_string(),
                ),
                SimulatedRobot::Nominal => (
                    aid810::nominal(),
                    "the nominal Motoman AID 810 (Table 1)".to_string(),
                ),
                SimulatedRobot::Random => (
                    perturb(
                        &aid810::nominal(),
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
            let dh = table_truth(&table);
            // The DH robots are AID 810s: the bundled model's limits are theirs.
            let limits = load_model_or_bundled(None, &XacroInputs::default())?.limits_deg();
            let chain = Chain::from_dh(&table);
            let protocol = args.protocol.protocol(&chain)?;
            (
                MountedRobot::new(chain, &markers.frame, described)?,
                dh,
                limits,
                protocol,
            )
        }
    };
    let available = robot.chain.len();
    if let Some(j) = protocol
        .joints
        .iter()
        .find(|&&j| j == 0 || j as usize > available)
    {
        anyhow::bail!("joint {j} does not exist: the robot has joints 1 to {available}");
    }
    let camera = args.noise_model.model()?;
    let markers_count = markers.markers.len() as u64;
    let poses = protocol.joints.len() as u64 * (protocol.steps as u64 + 1);
    if args.take {
        check_take_size(&args, &protocol, markers_count)?;
    } else {
        let samples = args.samples as u64 * markers_count;
        check_rows("measurement", poses.saturating_mul(samples))?;
        if let Some(count) = args.validation {
            let configurations = count as u64 * args.validation_repeats as u64;
            if configurations > limits::MAX_POSES as u64 {
                anyhow::bail!(
                    "--validation {count} x --validation-repeats {} is {configurations} poses, more than a validation file may have ({})",
                    args.validation_repeats,
                    limits::MAX_POSES
                );
            }
            check_rows("validation", configurations.saturating_mul(samples))?;
        }
    }
    if args.take {
        if camera.is_some() {
            anyhow::bail!(
                "a take's noise is isotropic (--sigma); --sigma-xyz, --noise-cov and --camera-at make measurement files"
            );
        }
        let format = take_format(&args.output)?;
        let take = TakeRecording {
            rate_hz: args.rate_hz,
            still_s: args.still_s,
            speed_deg_s: args.speed_deg_s,
            sigma_mm: args.sigma,
            correlation: args.correlation,
            dropout_rate: args.dropouts,
            dropout_frames: (args.rate_hz / 10.0).ceil() as usize,
        };
        let recording = simulate_take(
            &robot,
            &measurement_from_base,
            &markers.markers,
            &protocol,
            &take,
            args.seed,
        );
        let bytes = match format {
            TakeFormat::C3d => c3d_bytes(&recording),
            TakeFormat::Trc => {
                let name = args
                    .output
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned());
                trc_text(&recording, &name.unwrap_or_default()).into_bytes()
            }
        };
        outputs::write(&args.output, &bytes, args.force)?;
        say!(
            "a take of {} frames ({:.1} s at {} Hz) of {} markers written to {}",
            recording.frames(),
            recording.frames() as f64 / args.rate_hz,
            args.rate_hz,
            recording.labels.len(),
            args.output.display()
        );
        if let Some(path) = &args.joint_log {
            let log = take_joint_log(&robot, &protocol, &take, 4);
            outputs::write(path, log.as_bytes(), args.force)?;
            say!("joint log written to {}", outputs::named(path));
        }
        if let Some(path) = &args.truth {
            let truth = truth(&robot, &measurement_from_base, &protocol.home_deg, truth_dh);
            let json = serde_json::to_string_pretty(&truth).context("cannot encode the truth")?;
            outputs::write(path, json.as_bytes(), args.force)?;
            say!("truth written to {}", outputs::named(path));
        }
        return Ok(ExitCode::SUCCESS);
    }
    let noise = Noise {
        sigma_mm: args.sigma,
        samples: args.samples,
    };
    let disturbances = Disturbances {
        occlusion: args.occlusion,
        outlier_rate: args.outliers,
        outlier_mm: args.outlier_mm,
        gain_error: args.gain_error,
    };
    let rows = simulate_camera(
        &robot,
        &measurement_from_base,
        &markers.markers,
        &protocol,
        &noise,
        camera.as_ref(),
        &disturbances,
        args.seed,
    );
    let noise_words = match &camera {
        Some(model) => format!(
            "{} noise of {:.4} mm RMS (principal sigmas)",
            model.kind(),
            model.rms_sigma_mm()
        ),
        None => format!("sigma {} mm", args.sigma),
    };
    let names: Vec<String> = markers.markers.iter().map(|(n, _)| n.clone()).collect();
    let comment = format!(
        "Simulated by axiscal {}: the paper's joint-by-joint protocol on {}.\n\
         {} with {} LEDs, joints {:?} turned {} x {} deg from home {:?} deg, {}, {} samples, seed {}.\n\
         Millimetres in the measurement frame (the calibration cube's edges).",
        env!("CARGO_PKG_VERSION"),
        robot.described,
        markers.name,
        markers.markers.len(),
        protocol.joints,
        protocol.steps,
        protocol.step_deg,
        protocol.home_deg,
        noise_words,
        args.samples,
        args.seed
    );
    let csv = to_csv(&rows, &names, &comment, Some(args.decimals));
    outputs::write(&args.output, csv.as_bytes(), args.force)?;
    say!(
        "{} rows written to {}",
        rows.len(),
        outputs::named(&args.output)
    );
    if let (Some(count), Some(path)) = (args.validation, &validation_output) {
        let plan = ValidationPlan {
            joints: protocol.joints.clone(),
            home_deg: protocol.home_deg.clone(),
            limits_deg,
            count,
            repeats: args.validation_repeats,
            gain_error: args.gain_error,
        };
        let rows = simulate_validation(
            &robot,
            &measurement_from_base,
            &markers.markers,
            &plan,
            &noise,
            camera.as_ref(),
            args.seed,
        );
        let comment = format!(
            "Validation poses simulated by axiscal {} for {}: {count} random configurations of joints {:?} within the model's limits\n\
             (the others at home {:?} deg), each measured {} time(s), same robot, base, {} and noise ({noise_words}, {} samples, seed {}).",
            env!("CARGO_PKG_VERSION"),
            args.output.display(),
            protocol.joints,
            protocol.home_deg,
            args.validation_repeats,
            markers.name,
            args.samples,
            args.seed
        );
        let csv = validation_csv(&rows, &names, &comment, args.decimals);
        outputs::write(path, csv.as_bytes(), args.force)?;
        say!(
            "{} validation rows written to {}",
            rows.len(),
            outputs::named(path)
        );
    }
    if let Some(path) = &args.truth {
        let truth = truth(&robot, &measurement_from_base, &protocol.home_deg, truth_dh);
        let json = serde_json::to_string_pretty(&truth).context("cannot encode the truth")?;
        outputs::write(path, json.as_bytes(), args.force)?;
        say!("truth written to {}", outputs::named(path));
    }
    Ok(ExitCode::SUCCESS)
}
