//! `axiscal import`: a recording (C3D, TRC, Motive or Vicon CSV) in; out, every frame as CSV,
//! or the take's still poses as a measurement file. A laser tracker's point list comes in as
//! a measurement file too, each point placed by its name. `solve` takes both through
//! [`TakeArgs`].

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use axiscal::experiment::take::{
    GroupOptions, StillOptions, TakeMeasurements, TakeProtocol, point_list_measurements, summary,
    take_measurements,
};
use axiscal::io::measurements::{Measurements, measurements_csv};
use axiscal::io::recordings::detect::{UnknownFormat, detect};
use axiscal::io::recordings::point_list::{Naming, NamingRule, PatternError, read_point_list};
use axiscal::io::recordings::{
    Format, LengthUnit, Limits, Recording, frames_csv, parse_recording, read_joint_log,
    read_name_table, read_take_file,
};
use clap::Args;

use super::args::{angle_deg, count, positive, step_deg};
use super::{console, outputs};
use axiscal::limits;

/// How a take becomes measurements: shared by `import` and `solve`.
#[derive(Args)]
pub struct TakeArgs {
    /// Read the file in this format instead of the one its content shows: c3d, trc, motive,
    /// vicon or point-list.
    #[arg(long, value_name = "NAME", value_parser = format)]
    pub format: Option<Format>,
    /// How a point list's names place each point at its joint, pose and marker: a rule with
    /// {joint}, {pose} and {marker} [default: J{joint}_P{pose}_{marker}].
    #[arg(long, value_name = "RULE", value_parser = naming_rule, conflicts_with = "name_table")]
    naming: Option<NamingRule>,
    /// A table that places each point of a point list by its name: name,joint,pose,marker.
    #[arg(long, value_name = "TABLE.csv")]
    name_table: Option<PathBuf>,
    /// The unit of a point list's coordinates (mm, cm, m, in): lists rarely say [default: mm].
    /// Recordings state their own.
    #[arg(long, value_name = "UNIT", value_parser = unit)]
    units: Option<LengthUnit>,
    /// What the take holds: joints=3,4,5,6 (the joints in the order they were turned),
    /// steps=6 and step-deg=10 (the commanded angles of each sweep), home-deg=0,0,0,0,30,0.
    #[arg(long, value_name = "joints=J,...[,steps=N,step-deg=D,home-deg=D,...]", value_parser = protocol,
          allow_hyphen_values = true)]
    protocol: Option<TakeProtocol>,
    /// The robot controller's joint log (time_s,q1_deg,...), on the recording's clock: each
    /// pose's commanded angles, and which joint each sweep turns.
    #[arg(long, value_name = "LOG.csv")]
    joint_log: Option<PathBuf>,
    /// A still pose lasts at least this long, seconds.
    #[arg(long, default_value_t = StillOptions::default().min_still_s, value_parser = positive)]
    min_still_s: f64,
    /// A still pose's markers stay within this many noise sigmas of their median.
    #[arg(long, default_value_t = StillOptions::default().k_sigma, value_parser = positive)]
    k_sigma: f64,
    /// A new joint starts where the rotation axis turns by more than this, degrees.
    #[arg(long, default_value_t = GroupOptions::default().axis_tol_deg, value_parser = positive)]
    axis_tol_deg: f64,
    /// ... or moves by more than this near the markers, mm.
    #[arg(long, default_value_t = GroupOptions::default().axis_tol_mm, value_parser = positive)]
    axis_tol_mm: f64,
}

#[derive(Args)]
pub struct ImportArgs {
    /// The recording (C3D, TRC, OptiTrack Motive CSV or Vicon Nexus CSV) or a laser tracker's
    /// point list, told from its content.
    recording: PathBuf,
    /// Write every frame as read: frame,time_s,marker,x,y,z (mm), a missing point with empty
    /// x,y,z. Without it, the take's still poses as a measurement CSV.
    #[arg(long)]
    frames: bool,
    /// Write here.
    #[arg(short, long, value_name = "FILE.csv", required_unless_present = "list")]
    output: Option<PathBuf>,
    /// Print a ROS 2 bag's topics, types, message counts, rates and time span, as
    /// `ros2 bag info` does, and write nothing.
    #[arg(long, conflicts_with_all = ["output", "frames"])]
    list: bool,
    #[command(flatten)]
    take: TakeArgs,
    #[command(flatten)]
    bag: super::bag::BagImportArgs,
    /// Overwrite the output file.
    #[arg(long)]
    force: bool,
}

fn format(text: &str) -> Result<Format, String> {
    text.parse()
        .map_err(|error: UnknownFormat| error.to_string())
}

fn naming_rule(text: &str) -> Result<NamingRule, String> {
    text.parse()
        .map_err(|error: PatternError| error.to_string())
}

fn unit(text: &str) -> Result<LengthUnit, String> {
    text.parse()
        .map_err(|error: axiscal::io::recordings::UnknownUnit| error.to_string())
}

/// What a file given to `import` or `solve` is read as.
pub enum Input {
    Recording,
    PointList,
    Measurements,
    /// A ROS 2 bag (a folder or a file), read by the bag reader, not as bytes.
    #[cfg_attr(not(feature = "rosbag"), allow(dead_code))]
    Bag,
}

/// A file given to `import` or `solve`, read once (a pipe or `-` cannot be read twice):
/// its bytes, and what they are.
pub struct TakeFile {
    pub bytes: Vec<u8>,
    pub input: Input,
}

impl TakeArgs {
    /// Reads the file at `path` (`what` names it in errors) and tells what it is: as --format
    /// says, else as its bytes show. Text that matches no format is a point list where a
    /// naming or unit is given; otherwise it is read as `unknown` (`import` takes it for a
    /// point list, `solve` for a broken measurement file), whose reader says what is wrong.
    pub fn read_file(&self, path: &Path, what: &str, unknown: Input) -> Result<TakeFile> {
        #[cfg(feature = "rosbag")]
        if self.format.is_none() && axiscal::io::rosbag::detect_bag(path) {
            let (bytes, input) = (Vec::new(), Input::Bag);
            return Ok(TakeFile { bytes, input });
        }
        let bytes = read_take_file(path, what, self.format, &Limits::default())?;
        let wants_list = self.naming.is_some() || self.name_table.is_some() || self.units.is_some();
        let input = match self.format.unwrap_or_else(|| detect(&bytes)) {
            Format::Measurements => Input::Measurements,
            Format::PointList if wants_list || self.format.is_some() => Input::PointList,
            Format::PointList => unknown,
            _ => Input::Recording,
        };
        Ok(TakeFile { bytes, input })
    }

    /// The still-pose, grouping and protocol options, for a take read elsewhere (a bag).
    #[cfg_attr(not(feature = "rosbag"), allow(dead_code))]
    pub fn options(&self) -> (StillOptions, GroupOptions, TakeProtocol) {
        let still = StillOptions {
            k_sigma: self.k_sigma,
            min_still_s: self.min_still_s,
        };
        let grouping = GroupOptions {
            axis_tol_deg: self.axis_tol_deg,
            axis_tol_mm: self.axis_tol_mm,
        };
        (still, grouping, self.protocol.clone().unwrap_or_default())
    }

    /// The files besides the take that these options read.
    pub fn inputs(&self) -> impl Iterator<Item = &Path> + Clone {
        self.name_table
            .iter()
            .chain(&self.joint_log)
            .map(PathBuf::as_path)
    }

    /// Refuses the options that do not apply to `input`: those of point lists for a
    /// recording, a joint log for a point list, and every take option for a measurement file.
    pub fn check_for(&self, input: &Input) -> Result<()> {
        let list_options =
            self.naming.is_some() || self.name_table.is_some() || self.units.is_some();
        match input {
            Input::PointList => {
                if self.joint_log.is_some() {
                    bail!(
                        "--joint-log is for recordings: a point list's names give each pose (and --protocol step-deg=D its angles)"
                    );
                }
            }
            Input::Recording => {
                let protocol = self.protocol.as_ref();
                if protocol.is_some_and(|p| p.step_deg.is_some() && p.joints.is_none())
                    && self.joint_log.is_none()
                {
                    bail!(
                        "--protocol step-deg needs joints=... for a recording: which joint each sweep turns"
                    );
                }
                if list_options {
                    bail!(
                        "--naming, --name-table and --units are for point lists; this file is read as a recording (--format point-list reads it as a list)"
                    );
                }
            }
            Input::Bag => {
                if list_options || self.joint_log.is_some() {
                    bail!(
                        "--joint-log, --naming, --name-table and --units are not for ROS 2 bags: the bag's joint states give the angles"
                    );
                }
            }
            Input::Measurements => {
                if list_options || self.protocol.is_some() || self.joint_log.is_some() {
                    bail!(
                        "--protocol, --joint-log, --naming, --name-table and --units are for recordings and point lists; a measurement file gives its poses and angles itself (its angle_deg column)"
                    );
                }
            }
        }
        Ok(())
    }
}

/// Places the points of the point list read from `path` as `take` says; the points the
/// naming left out are listed as a warning.
pub fn read_points(path: &Path, bytes: &[u8], take: &TakeArgs) -> Result<Measurements> {
    take.check_for(&Input::PointList)?;
    let limits = Limits::default();
    let naming = match &take.name_table {
        Some(table) => Naming::Table(read_name_table(table, &limits)?),
        None => Naming::Rule(match &take.naming {
            Some(rule) => rule.clone(),
            None => DEFAULT_NAMING.parse()?,
        }),
    };
    let unit = take.units.unwrap_or_default();
    let list =
        read_point_list(bytes, &naming, unit, &limits).map_err(|error| error.in_file(path))?;
    let protocol = take.protocol.clone().unwrap_or_default();
    let measurements = point_list_measurements(&list, &protocol, path).with_context(|| {
        format!(
            "{}: the point list does not fit (--naming or --name-table place the points; --protocol steps=N checks the sweeps)",
            path.display()
        )
    })?;
    let poses: usize = measurements.joints.iter().map(|j| j.poses.len()).sum();
    let joints: Vec<String> = measurements
        .joints
        .iter()
        .map(|j| format!("{} ({} poses)", j.joint, j.poses.len()))
        .collect();
    say!(
        "{}: laser-tracker point list in {unit}, {} points placed: {poses} poses of {} markers, joints {}",
        path.display(),
        list.rows.len(),
        measurements.marker_names.len(),
        joints.join(", ")
    );
    if !list.unplaced.is_empty() {
        const SHOWN: usize = 5;
        let names: Vec<String> = list
            .unplaced
            .iter()
            .take(SHOWN)
            .map(|p| format!("'{}' (line {})", p.name, p.line))
            .collect();
        let more = list.unplaced.len().saturating_sub(SHOWN);
        tell!(
            "warning: {} point(s) the naming does not place were left out: {}{}",
            list.unplaced.len(),
            names.join(", "),
            if more > 0 {
                format!(" and {more} more")
            } else {
                String::new()
            }
        );
    }
    Ok(measurements)
}

/// The naming rule of a point list where none is given.
const DEFAULT_NAMING: &str = "J{joint}_P{pose}_{marker}";

/// `joints=3,4,5,6,steps=6,step-deg=10,home-deg=0,0,0,0,30,0`: a field without `=` adds to
/// the list of the key before it.
fn protocol(text: &str) -> Result<TakeProtocol, String> {
    let mut keys: Vec<(String, Vec<String>)> = Vec::new();
    for field in text.split(',').map(str::trim) {
        match field.split_once('=') {
            Some((key, value)) => keys.push((key.trim().to_owned(), vec![value.trim().to_owned()])),
            None => match keys.last_mut() {
                Some((_, values)) => values.push(field.to_owned()),
                None => return Err(format!("'{field}' has no key: write joints=3,4,5,6")),
            },
        }
    }
    let mut protocol = TakeProtocol::default();
    let angle = |key: &str, value: &str, parse: fn(&str) -> Result<f64, String>| {
        parse(value).map_err(|e| format!("{key}: {e}"))
    };
    for (key, values) in keys {
        let single = || match values.as_slice() {
            [value] => Ok(value.as_str()),
            _ => Err(format!("{key} takes one value")),
        };
        match key.as_str() {
            "joints" => {
                let joints = values
                    .iter()
                    .map(|v| {
                        v.parse::<u32>()
                            .ok()
                            .filter(|&j| j >= 1 && j as usize <= limits::MAX_JOINTS)
                    })
                    .collect::<Option<Vec<u32>>>()
                    .ok_or_else(|| {
                        format!(
                            "joints: {values:?} are not joint numbers 1 to {}",
                            limits::MAX_JOINTS
                        )
                    })?;
                protocol.joints = Some(joints);
            }
            "steps" => {
                protocol.steps = Some(
                    count::<{ limits::MAX_STEPS }>(single()?).map_err(|e| format!("steps: {e}"))?,
                );
            }
            "step-deg" => protocol.step_deg = Some(angle("step-deg", single()?, step_deg)?),
            "home-deg" => {
                protocol.home_deg = values
                    .iter()
                    .map(|v| angle("home-deg", v, angle_deg))
                    .collect::<Result<_, _>>()?;
            }
            _ => {
                return Err(format!(
                    "unknown key '{key}': use joints, steps, step-deg and home-deg"
                ));
            }
        }
    }
    Ok(protocol)
}

/// The recording read from `path` as `take` says.
pub fn read(path: &Path, bytes: &[u8], take: &TakeArgs) -> Result<Recording> {
    take.check_for(&Input::Recording)?;
    let format = take.format.unwrap_or_else(|| detect(bytes));
    let recording = parse_recording(bytes, format, path, &Limits::default())?;
    say!(
        "{}: {}, {} frames of {} markers at {} Hz",
        path.display(),
        recording.format,
        recording.frames(),
        recording.labels.len(),
        recording.rate_hz
    );
    for warning in &recording.warnings {
        tell!("warning: {}: {warning}", path.display());
    }
    Ok(recording)
}

/// The take at `path` as measurements, its summary printed.
pub fn measure(path: &Path, recording: &Recording, take: &TakeArgs) -> Result<TakeMeasurements> {
    let log = match &take.joint_log {
        Some(log) => Some(read_joint_log(log, &Limits::default())?),
        None => None,
    };
    let still = StillOptions {
        k_sigma: take.k_sigma,
        min_still_s: take.min_still_s,
    };
    let grouping = GroupOptions {
        axis_tol_deg: take.axis_tol_deg,
        axis_tol_mm: take.axis_tol_mm,
    };
    let protocol = take.protocol.clone().unwrap_or_default();
    let measured = take_measurements(recording, path, &still, &grouping, &protocol, log.as_ref())
        .with_context(|| {
            format!(
                "{}: the take does not fit (--protocol, --min-still-s, --k-sigma and --axis-tol-deg set what is expected)",
                path.display()
            )
        })?;
    console::print_text(&summary(recording, &measured));
    Ok(measured)
}

pub fn run(args: ImportArgs) -> Result<ExitCode> {
    if args.list {
        return list_bag(&args.recording);
    }
    let output = args.output.as_deref().context("--output is needed")?;
    outputs::check(
        [output],
        std::iter::once(args.recording.as_path()).chain(args.take.inputs()),
        args.force,
    )?;
    let file = args
        .take
        .read_file(&args.recording, "recording", Input::PointList)?;
    match file.input {
        Input::Measurements => bail!(
            "{} is already an axiscal measurement file (joint, pose, marker, x, y, z): solve it as it is",
            args.recording.display()
        ),
        Input::PointList => {
            if args.frames {
                bail!("--frames writes a recording's frames: a point list has none");
            }
            let measurements = read_points(&args.recording, &file.bytes, &args.take)?;
            let comment = format!(
                "Imported by axiscal {} from the point list {}.",
                env!("CARGO_PKG_VERSION"),
                args.recording.display()
            );
            outputs::write(
                output,
                measurements_csv(&measurements, &comment).as_bytes(),
                args.force,
            )?;
            say!("wrote {}", outputs::named(output));
            return Ok(ExitCode::SUCCESS);
        }
        Input::Bag => {
            if args.frames {
                bail!(
                    "--frames writes a recording's frames: a ROS 2 bag is imported by its topics"
                );
            }
            args.take.check_for(&Input::Bag)?;
            return super::bag::import(&args.recording, output, args.force, &args.bag, &args.take);
        }
        Input::Recording => {}
    }
    let recording = read(&args.recording, &file.bytes, &args.take)?;
    if args.frames {
        if args.take.protocol.is_some() || args.take.joint_log.is_some() {
            bail!("--frames writes the frames as read: --protocol and --joint-log do not apply");
        }
        outputs::write(output, &frames_csv(&recording), args.force)?;
    } else {
        let measured = measure(&args.recording, &recording, &args.take)?;
        let comment = format!(
            "Imported by axiscal {} from {} ({}).\nEach row is a still pose's mean; effective_samples is how many independent samples it is worth.",
            env!("CARGO_PKG_VERSION"),
            args.recording.display(),
            recording.format
        );
        outputs::write(
            output,
            measurements_csv(&measured.measurements, &comment).as_bytes(),
            args.force,
        )?;
    }
    say!("wrote {}", outputs::named(output));
    Ok(ExitCode::SUCCESS)
}

/// `import BAG --list`: the bag's summary, as `ros2 bag info` prints it.
#[cfg(feature = "rosbag")]
fn list_bag(path: &Path) -> Result<ExitCode> {
    use axiscal::io::rosbag::{Bag, detect_bag};
    if !detect_bag(path) {
        bail!(
            "{}: --list shows a ROS 2 bag (a folder with metadata.yaml, an MCAP or a SQLite3 .db3 file): this is none",
            path.display()
        );
    }
    console::print_text(&Bag::open(path)?.summary()?.to_string());
    Ok(ExitCode::SUCCESS)
}

#[cfg(not(feature = "rosbag"))]
fn list_bag(path: &Path) -> Result<ExitCode> {
    bail!(
        "{}: this axiscal was built without ROS 2 bags (cargo feature rosbag)",
        path.display()
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_protocol_reads_keys_and_their_lists() {
        let p = protocol("joints=3,4,5,6,steps=6,step-deg=10,home-deg=0,0,0,0,30,0").unwrap();
        assert_eq!(p.joints, Some(vec![3, 4, 5, 6]));
        assert_eq!((p.steps, p.step_deg), (Some(6), Some(10.0)));
        assert_eq!(p.home_deg, [0.0, 0.0, 0.0, 0.0, 30.0, 0.0]);
        assert!(protocol("3,4").is_err());
        assert!(protocol("joints=3,steps=2,3").is_err());
        // A point list's names give the joints; a recording's refusal is in tests/import.rs.
        assert_eq!(protocol("step-deg=10").unwrap().step_deg, Some(10.0));
        assert!(protocol("joints=0").is_err());
        assert!(protocol("speed=1").is_err());
    }
}
