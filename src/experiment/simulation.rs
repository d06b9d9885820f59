//! `simulate` as a spec and one run: the robot chosen, the protocol put on it, the sizes
//! checked before anything is drawn, then the measurement file (with its validation file) or
//! the continuous take (with its joint log), and the truth beside them, as bytes to write.

use std::path::{Path, PathBuf};

use nalgebra::Isometry3;

use super::ExperimentError;
use super::simulate::{
    Disturbances, MountedRobot, Noise, Protocol, Scenario, Truth, TruthDh, model_truth, perturb,
    table_truth, to_csv, truth,
};
use super::take::{TakeRecording, simulate_take, take_joint_log};
use super::validation_poses::{ValidationPlan, ValidationRow, simulate_validation, validation_csv};
use crate::io::markers::MarkerSet;
use crate::io::recordings::{Limits, c3d_bytes, trc_text};
use crate::limits;
use crate::robot::{Chain, JointCount, RobotModel, XacroInputs, aid810, load_model_or_bundled};
use crate::solver::NoiseModel;

/// The robot a simulation runs on.
#[derive(Debug, Clone)]
pub enum SimulatedRobot {
    /// The AID 810 whose wrist is the paper's Table 2 (the calibrated values).
    Table2,
    /// The nominal AID 810 of the paper's Table 1.
    Nominal,
    /// The nominal AID 810 with random DH errors: a and b of `error_mm`, alpha of
    /// `error_deg`, drawn with `seed`.
    Random {
        seed: u64,
        error_mm: f64,
        error_deg: f64,
    },
    /// A URDF robot, exactly (the markers go on their set's frame link).
    Model(Box<RobotModel>),
}

/// The protocol as asked for: the home angles where given (one per joint of the robot), else
/// the paper's home, padded with 0 for a robot with more joints.
#[derive(Debug, Clone, PartialEq)]
pub struct ProtocolSpec {
    pub joints: Vec<u32>,
    pub home_deg: Option<Vec<f64>>,
    pub steps: usize,
    pub step_deg: f64,
}

impl ProtocolSpec {
    /// The protocol on `chain`: home angles given must be one per joint of it.
    pub fn on(&self, chain: &Chain) -> Result<Protocol, JointCount> {
        let home_deg = match &self.home_deg {
            Some(given) => {
                chain.check_angles(given)?;
                given.clone()
            }
            None => (0..chain.len().max(super::paper::HOME_DEG.len()))
                .map(|i| super::paper::HOME_DEG.get(i).copied().unwrap_or(0.0))
                .collect(),
        };
        Ok(Protocol {
            joints: self.joints.clone(),
            home_deg,
            steps: self.steps,
            step_deg: self.step_deg,
        })
    }
}

/// The format a take is written in, told by the output's extension (.c3d, .trc).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum TakeFormat {
    C3d,
    Trc,
}

/// What is written: a measurement file (with a validation file of `validation` random
/// configurations, each measured `validation_repeats` times), or a continuous take.
#[derive(Debug, Clone, PartialEq)]
pub enum SimulatedData {
    Measurements {
        validation: Option<usize>,
        validation_repeats: usize,
    },
    /// A take, in the format the output's extension says (.c3d, .trc).
    Take {
        recording: TakeRecording,
        /// Also the robot controller's joint log.
        joint_log: bool,
    },
}

/// A simulation as asked for.
#[derive(Debug, Clone)]
pub struct SimulationSpec {
    pub robot: SimulatedRobot,
    pub markers: MarkerSet,
    pub protocol: ProtocolSpec,
    /// The robot base in the measurement frame, mm.
    pub base_to_measurement: Isometry3<f64>,
    pub noise: Noise,
    /// A camera whose noise is not isotropic, in place of `noise.sigma_mm` (not for a take).
    pub camera: Option<NoiseModel>,
    pub disturbances: Disturbances,
    pub seed: u64,
    /// Decimals written per coordinate.
    pub decimals: usize,
    /// Where the data file goes: its extension picks a take's format, and its name is
    /// written into a TRC take and into the validation file's comment.
    pub output: PathBuf,
    pub data: SimulatedData,
}

/// What a simulation made, each file's bytes, and what is said of it.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationOutputs {
    /// The measurement CSV, or the take as C3D or TRC.
    pub data: Vec<u8>,
    pub described: Described,
    /// The validation file, and its rows.
    pub validation: Option<(Vec<u8>, usize)>,
    /// The take's joint log.
    pub joint_log: Option<Vec<u8>>,
    pub truth: Truth,
}

/// What the data file holds, for the line that says it was written.
#[derive(Debug, Clone, PartialEq)]
pub enum Described {
    Rows(usize),
    Take {
        frames: usize,
        rate_hz: f64,
        markers: usize,
    },
}

impl Scenario {
    /// Simulates validation data for this scenario: `plan`'s configurations measured by its
    /// camera, as [`simulate_validation`] does.
    pub fn simulate_validation(&self, plan: &ValidationPlan, seed: u64) -> Vec<ValidationRow> {
        simulate_validation(
            &self.robot,
            &self.base_to_measurement,
            &self.markers,
            plan,
            &self.noise,
            self.camera.as_ref(),
            seed,
        )
    }
}

/// The robot of a simulation, its true DH rows and its joint limits (degrees), and the
/// protocol on it.
struct PlacedProtocol {
    robot: MountedRobot,
    truth_dh: Vec<TruthDh>,
    limits_deg: Vec<(f64, f64)>,
    protocol: Protocol,
}

/// The robot of `spec` and the protocol on it.
fn robot(spec: &SimulationSpec) -> Result<PlacedProtocol, ExperimentError> {
    let frame = &spec.markers.frame;
    let (table, described) = match &spec.robot {
        SimulatedRobot::Model(model) => {
            let protocol = spec.protocol.on(&model.chain)?;
            let dh = model_truth(model, &protocol.home_deg);
            let described = model.source.display().to_string();
            return Ok(PlacedProtocol {
                robot: MountedRobot::new(model.chain.clone(), frame, described)?,
                truth_dh: dh,
                limits_deg: model.limits_deg(),
                protocol,
            });
        }
        SimulatedRobot::Table2 => (
            aid810::table2(),
            "the Motoman AID 810 of the paper's Table 2".to_string(),
        ),
        SimulatedRobot::Nominal => (
            aid810::nominal(),
            "the nominal Motoman AID 810 (Table 1)".to_string(),
        ),
        SimulatedRobot::Random {
            seed,
            error_mm,
            error_deg,
        } => (
            perturb(&aid810::nominal(), *error_mm, *error_deg, *seed),
            format!(
                "the Motoman AID 810 with random DH errors (seed {seed}, {error_mm} mm, {error_deg} deg)"
            ),
        ),
    };
    let dh = table_truth(&table);
    // The DH robots are AID 810s: the bundled model's limits are theirs.
    let limits = load_model_or_bundled(None, &XacroInputs::default())?.limits_deg();
    let chain = Chain::from_dh(&table);
    let protocol = spec.protocol.on(&chain)?;
    Ok(PlacedProtocol {
        robot: MountedRobot::new(chain, frame, described)?,
        truth_dh: dh,
        limits_deg: limits,
        protocol,
    })
}

/// Refuses a file of more than [`limits::MAX_SIMULATED_ROWS`] rows before simulating any.
fn check_rows(what: &'static str, rows: u64) -> Result<(), ExperimentError> {
    if rows > limits::MAX_SIMULATED_ROWS {
        return Err(ExperimentError::TooManyRows { what, rows });
    }
    Ok(())
}

/// Refuses a take that `import` would refuse as too long (more frames, or points in all
/// frames, than its reader's [`Limits`]), before recording any of it: the frames of the
/// still holds and of the moves between them, as the take's schedule counts them.
fn check_take_size(
    take: &TakeRecording,
    protocol: &Protocol,
    markers: u64,
) -> Result<(), ExperimentError> {
    let still = (take.still_s * take.rate_hz).round().max(1.0);
    let moving = (protocol.step_deg.abs() / take.speed_deg_s * take.rate_hz).ceil();
    let joints = protocol.joints.len() as f64;
    let steps = protocol.steps as f64;
    // Home, then per joint each step's move and hold, the move back home and its hold.
    let frames = still * (1.0 + joints * (steps + 1.0)) + joints * 2.0 * steps * moving;
    let limits = Limits::default();
    if frames > limits.max_frames as f64 || frames * markers as f64 > limits.max_total_points as f64
    {
        return Err(ExperimentError::TakeTooLong { frames, markers });
    }
    Ok(())
}

/// Runs the simulation `spec` asks for.
pub fn run(spec: &SimulationSpec) -> Result<SimulationOutputs, ExperimentError> {
    let PlacedProtocol {
        robot,
        truth_dh,
        limits_deg,
        protocol,
    } = robot(spec)?;
    let available = robot.chain.len();
    if let Some(&joint) = protocol
        .joints
        .iter()
        .find(|&&j| j == 0 || j as usize > available)
    {
        return Err(ExperimentError::JointOutOfRange { joint, available });
    }
    let markers = &spec.markers;
    let markers_count = markers.markers.len() as u64;
    let poses = protocol.joints.len() as u64 * (protocol.steps as u64 + 1);
    match &spec.data {
        SimulatedData::Take { recording, .. } => {
            check_take_size(recording, &protocol, markers_count)?
        }
        SimulatedData::Measurements {
            validation,
            validation_repeats,
        } => {
            let samples = spec.noise.samples as u64 * markers_count;
            check_rows("measurement", poses.saturating_mul(samples))?;
            if let Some(count) = *validation {
                let configurations = count as u64 * *validation_repeats as u64;
                if configurations > limits::MAX_POSES as u64 {
                    return Err(ExperimentError::TooManyValidationPoses {
                        count,
                        repeats: *validation_repeats,
                    });
                }
                check_rows("validation", configurations.saturating_mul(samples))?;
            }
        }
    }
    let truth = truth(
        &robot,
        &spec.base_to_measurement,
        &protocol.home_deg,
        truth_dh,
    );
    let scenario = Scenario {
        robot,
        base_to_measurement: spec.base_to_measurement,
        markers: markers.markers.clone(),
        protocol,
        noise: spec.noise,
        camera: spec.camera,
        disturbances: spec.disturbances,
    };
    match &spec.data {
        SimulatedData::Take {
            recording,
            joint_log,
        } => {
            if spec.camera.is_some() {
                return Err(ExperimentError::AnisotropicTake);
            }
            let format = take_format(&spec.output)?;
            Ok(take(&scenario, spec, recording, format, *joint_log, truth))
        }
        SimulatedData::Measurements {
            validation,
            validation_repeats,
        } => Ok(measurements(
            &scenario,
            spec,
            *validation,
            *validation_repeats,
            limits_deg,
            truth,
        )),
    }
}

/// The continuous take of `scenario`, and its joint log where asked for.
fn take(
    scenario: &Scenario,
    spec: &SimulationSpec,
    take: &TakeRecording,
    format: TakeFormat,
    joint_log: bool,
    truth: Truth,
) -> SimulationOutputs {
    let recording = simulate_take(
        &scenario.robot,
        &scenario.base_to_measurement,
        &scenario.markers,
        &scenario.protocol,
        take,
        spec.seed,
    );
    let data = match format {
        TakeFormat::C3d => c3d_bytes(&recording),
        TakeFormat::Trc => {
            let name = spec
                .output
                .file_name()
                .map(|n| n.to_string_lossy().into_owned());
            trc_text(&recording, &name.unwrap_or_default()).into_bytes()
        }
    };
    SimulationOutputs {
        data,
        described: Described::Take {
            frames: recording.frames(),
            rate_hz: take.rate_hz,
            markers: recording.labels.len(),
        },
        validation: None,
        joint_log: joint_log
            .then(|| take_joint_log(&scenario.robot, &scenario.protocol, take, 4).into_bytes()),
        truth,
    }
}

/// The measurement file of `scenario`, and its validation file of `validation` random
/// configurations within `limits_deg` where asked for.
fn measurements(
    scenario: &Scenario,
    spec: &SimulationSpec,
    validation: Option<usize>,
    repeats: usize,
    limits_deg: Vec<(f64, f64)>,
    truth: Truth,
) -> SimulationOutputs {
    let rows = scenario.simulate(spec.seed);
    let (protocol, markers) = (&scenario.protocol, &spec.markers);
    let noise_words = match &spec.camera {
        Some(model) => format!(
            "{} noise of {:.4} mm RMS (principal sigmas)",
            model.kind(),
            model.rms_sigma_mm()
        ),
        None => format!("sigma {} mm", spec.noise.sigma_mm),
    };
    let names: Vec<String> = markers.markers.iter().map(|(n, _)| n.clone()).collect();
    let comment = format!(
        "Simulated by axiscal {}: the paper's joint-by-joint protocol on {}.\n\
         {} with {} LEDs, joints {:?} turned {} x {} deg from home {:?} deg, {}, {} samples, seed {}.\n\
         Millimetres in the measurement frame (the calibration cube's edges).",
        env!("CARGO_PKG_VERSION"),
        scenario.robot.described,
        markers.name,
        markers.markers.len(),
        protocol.joints,
        protocol.steps,
        protocol.step_deg,
        protocol.home_deg,
        noise_words,
        spec.noise.samples,
        spec.seed
    );
    let data = to_csv(&rows, &names, &comment, Some(spec.decimals)).into_bytes();
    let validation = validation.map(|count| {
        let plan = ValidationPlan {
            joints: protocol.joints.clone(),
            home_deg: protocol.home_deg.clone(),
            limits_deg,
            count,
            repeats,
            gain_error: spec.disturbances.gain_error,
        };
        let rows = scenario.simulate_validation(&plan, spec.seed);
        let comment = format!(
            "Validation poses simulated by axiscal {} for {}: {count} random configurations of joints {:?} within the model's limits\n\
             (the others at home {:?} deg), each measured {} time(s), same robot, base, {} and noise ({noise_words}, {} samples, seed {}).",
            env!("CARGO_PKG_VERSION"),
            spec.output.display(),
            protocol.joints,
            protocol.home_deg,
            repeats,
            markers.name,
            spec.noise.samples,
            spec.seed
        );
        (
            validation_csv(&rows, &names, &comment, spec.decimals).into_bytes(),
            rows.len(),
        )
    });
    SimulationOutputs {
        data,
        described: Described::Rows(rows.len()),
        validation,
        joint_log: None,
        truth,
    }
}

/// The format of a take written to `path`, by its extension.
fn take_format(path: &Path) -> Result<TakeFormat, ExperimentError> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("c3d") => Ok(TakeFormat::C3d),
        Some("trc") => Ok(TakeFormat::Trc),
        _ => Err(ExperimentError::TakeExtension {
            path: path.to_path_buf(),
        }),
    }
}
