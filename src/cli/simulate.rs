//! `axiscal simulate`: the protocol on a DH or URDF robot, measured by a noisy camera, with
//! the truth beside it.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use axiscal::experiment::simulate::{Disturbances, Noise};
use axiscal::experiment::simulation::{
    self, Described, SimulatedData, SimulatedRobot, SimulationSpec,
};
use axiscal::experiment::take::TakeRecording;
use axiscal::experiment::{ExperimentError, paper};
use axiscal::io::lines::is_standard_stream;
use axiscal::io::markers::load_marker_set;
use axiscal::limits;
use axiscal::robot::load_model;
use clap::Args;
use nalgebra::{Isometry3, Translation3, UnitQuaternion};

use super::args::{
    ProtocolArgs, XacroArgs, angles_deg, count, gain_error, length_mm, noise_mm, point_mm,
    positive, probability, spread_deg,
};
use super::noise::NoiseModelArgs;
use super::outputs;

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

#[derive(Clone, Copy, clap::ValueEnum)]
enum RobotArg {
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
    robot: RobotArg,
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
    let base_to_measurement = match (args.base_xyz, args.base_rpy_deg) {
        (Some([x, y, z]), Some([r, p, yaw])) => Isometry3::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_euler_angles(r.to_radians(), p.to_radians(), yaw.to_radians()),
        ),
        _ => paper::base_to_measurement(),
    };
    let robot = match &args.model {
        Some(path) => SimulatedRobot::Model(Box::new(load_model(path, &args.xacro.inputs())?)),
        None => match args.robot {
            RobotArg::Table2 => SimulatedRobot::Table2,
            RobotArg::Nominal => SimulatedRobot::Nominal,
            RobotArg::Random => SimulatedRobot::Random {
                seed: args.dh_seed,
                error_mm: args.dh_error_mm,
                error_deg: args.dh_error_deg,
            },
        },
    };
    let data = if args.take {
        SimulatedData::Take {
            recording: TakeRecording {
                rate_hz: args.rate_hz,
                still_s: args.still_s,
                speed_deg_s: args.speed_deg_s,
                sigma_mm: args.sigma,
                correlation: args.correlation,
                dropout_rate: args.dropouts,
                dropout_frames: (args.rate_hz / 10.0).ceil() as usize,
            },
            joint_log: args.joint_log.is_some(),
        }
    } else {
        SimulatedData::Measurements {
            validation: args.validation,
            validation_repeats: args.validation_repeats,
        }
    };
    let spec = SimulationSpec {
        robot,
        markers,
        protocol: args.protocol.spec(),
        base_to_measurement,
        noise: Noise {
            sigma_mm: args.sigma,
            samples: args.samples,
        },
        camera: args.noise_model.model()?,
        disturbances: Disturbances {
            occlusion: args.occlusion,
            outlier_rate: args.outliers,
            outlier_mm: args.outlier_mm,
            gain_error: args.gain_error,
        },
        seed: args.seed,
        decimals: args.decimals,
        output: args.output.clone(),
        data,
    };
    let made = simulation::run(&spec).map_err(explained)?;
    outputs::write(&args.output, &made.data, args.force)?;
    match made.described {
        Described::Take {
            frames,
            rate_hz,
            markers,
        } => say!(
            "a take of {frames} frames ({:.1} s at {rate_hz} Hz) of {markers} markers written to {}",
            frames as f64 / rate_hz,
            args.output.display()
        ),
        Described::Rows(rows) => say!("{rows} rows written to {}", outputs::named(&args.output)),
    }
    if let (Some(log), Some(path)) = (&made.joint_log, &args.joint_log) {
        outputs::write(path, log, args.force)?;
        say!("joint log written to {}", outputs::named(path));
    }
    if let (Some((csv, rows)), Some(path)) = (&made.validation, &validation_output) {
        outputs::write(path, csv, args.force)?;
        say!("{rows} validation rows written to {}", outputs::named(path));
    }
    if let Some(path) = &args.truth {
        let json = serde_json::to_string_pretty(&made.truth).context("cannot encode the truth")?;
        outputs::write(path, json.as_bytes(), args.force)?;
        say!("truth written to {}", outputs::named(path));
    }
    Ok(ExitCode::SUCCESS)
}

/// The simulation's error, told with the flags that set what it refused; the errors that
/// have a hint of their own (home angles, input files) as themselves.
fn explained(error: ExperimentError) -> anyhow::Error {
    match error {
        ExperimentError::Input(error) => error.into(),
        ExperimentError::JointCount(error) => error.into(),
        ExperimentError::TooManyValidationPoses { count, repeats } => anyhow::anyhow!(
            "--validation {count} x --validation-repeats {repeats} is {} poses, more than a validation file may have ({})",
            count as u64 * repeats as u64,
            limits::MAX_POSES
        ),
        error @ ExperimentError::TakeTooLong { .. } => anyhow::anyhow!(
            "{error}: use a shorter --still-s, a lower --rate-hz or a faster --speed-deg-s"
        ),
        ExperimentError::AnisotropicTake => anyhow::anyhow!(
            "a take's noise is isotropic (--sigma); --sigma-xyz, --noise-cov and --camera-at make measurement files"
        ),
        error => error.into(),
    }
}
