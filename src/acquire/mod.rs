//! Acquisition: a file in, measurements and a summary out. The file is read once and its
//! format told once ([`read_file`]); a recording's take is segmented into still poses,
//! grouped into joints and numbered ([`take`]), a laser tracker's point list placed by its
//! names ([`point_list_measurements`]), a measurement file parsed as it is. What the user
//! should see on the way (what was read, warnings, the take's summary) goes to a [`Note`]
//! callback as it happens, so that it comes before an error that a later step finds.
//!
//! It uses `io` and the solver's types; `experiment` and the command line use it.

mod points;
pub mod take;

use std::path::{Path, PathBuf};

pub use points::point_list_measurements;
pub use take::{
    DroppedFrames, GroupOptions, JointSweep, Segmentation, StillOptions, StillPose,
    TakeMeasurements, TakeProtocol, segment, summary, take_measurements,
};

use crate::io::InputError;
use crate::io::measurements::{Measurements, parse_measurements};
use crate::io::recordings::point_list::{Naming, NamingRule, read_point_list};
use crate::io::recordings::{
    Format, LengthUnit, Limits, Recording, TakeBytes, TakeFile as ReadFile, parse_recording,
    read_joint_log, read_name_table, read_take_file,
};

/// A recording (or point list) that does not fit the protocol: which part, what it holds,
/// what was expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{part} of the recording: {problem}; expected {expected}")]
pub struct TakeError {
    pub part: String,
    pub problem: String,
    pub expected: String,
}

/// Why a file could not be turned into measurements.
#[derive(Debug, thiserror::Error)]
pub enum AcquireError {
    /// A file that could not be read, or whose content its reader refused.
    #[error(transparent)]
    Input(#[from] InputError),
    /// A ROS 2 bag: its topics, not its bytes, are read as a take (`io::rosbag::BagTake`).
    #[error("{} is a ROS 2 bag, read by its topics", path.display())]
    Bag { path: PathBuf },
    /// A joint log given for a point list, whose names give every pose.
    #[error("a joint log is for recordings: a point list's names give each pose")]
    JointLogForPointList,
    /// A commanded step without the joints, a recording's protocol: which joint each sweep
    /// turns is not known.
    #[error("a commanded step needs the joints of a recording: which joint each sweep turns")]
    StepWithoutJoints,
    /// A point list's naming, name table or unit given for a recording.
    #[error("a naming, name table or unit is for point lists; this file is read as a recording")]
    ListOptionsForRecording,
    /// A take option given for a measurement file, which gives its poses and angles itself.
    #[error(
        "a protocol, joint log, naming, name table or unit is for recordings and point lists, not for a measurement file"
    )]
    TakeOptionsForMeasurementFile,
    /// The take at `path` does not fit what was expected of it.
    #[error("{}: the take does not fit", path.display())]
    Take {
        path: PathBuf,
        #[source]
        source: TakeError,
    },
    /// The point list at `path` does not fit its naming or the protocol.
    #[error("{}: the point list does not fit", path.display())]
    PointList {
        path: PathBuf,
        #[source]
        source: TakeError,
    },
    /// Text read as a measurement file that is none, and no recording either: perhaps a
    /// point list.
    #[error("neither a measurement file nor a recording")]
    NeitherMeasurementsNorRecording {
        #[source]
        source: InputError,
    },
}

/// How a take becomes measurements: the format, the point list's naming and unit, what the
/// take is expected to hold, and how its still poses are found and grouped.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TakeOptions {
    /// Read the file in this format instead of the one its content shows.
    pub format: Option<Format>,
    /// How a point list's names place each point; `None`: [`DEFAULT_NAMING`] (or the name
    /// table).
    pub naming: Option<NamingRule>,
    /// A table that places each point of a point list by its name.
    pub name_table: Option<PathBuf>,
    /// The unit of a point list's coordinates; `None`: millimetres.
    pub units: Option<LengthUnit>,
    /// What the take holds.
    pub protocol: Option<TakeProtocol>,
    /// The robot controller's joint log, on the recording's clock.
    pub joint_log: Option<PathBuf>,
    pub still: StillOptions,
    pub grouping: GroupOptions,
}

/// The naming rule of a point list where none is given.
pub const DEFAULT_NAMING: &str = "J{joint}_P{pose}_{marker}";

impl TakeOptions {
    /// The files besides the take that these options read.
    pub fn inputs(&self) -> impl Iterator<Item = &Path> + Clone {
        self.name_table
            .iter()
            .chain(&self.joint_log)
            .map(PathBuf::as_path)
    }

    /// Whether a point list's options are given.
    pub fn for_point_list(&self) -> bool {
        self.naming.is_some() || self.name_table.is_some() || self.units.is_some()
    }

    /// Refuses the options that do not apply to `input`: those of point lists for a
    /// recording, a joint log for a point list, and every take option for a measurement file.
    fn check_for(&self, input: Input) -> Result<(), AcquireError> {
        match input {
            Input::PointList if self.joint_log.is_some() => Err(AcquireError::JointLogForPointList),
            Input::Recording
                if self
                    .protocol
                    .as_ref()
                    .is_some_and(|p| p.step_deg.is_some() && p.joints.is_none())
                    && self.joint_log.is_none() =>
            {
                Err(AcquireError::StepWithoutJoints)
            }
            Input::Recording if self.for_point_list() => Err(AcquireError::ListOptionsForRecording),
            Input::Measurements
                if self.for_point_list() || self.protocol.is_some() || self.joint_log.is_some() =>
            {
                Err(AcquireError::TakeOptionsForMeasurementFile)
            }
            _ => Ok(()),
        }
    }
}

/// What a file is read as.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Input {
    Recording,
    PointList,
    Measurements,
}

/// What the file is read for, which decides what text of no known format is taken for and
/// whether a bag is looked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Purpose {
    /// Imported: a recording or a point list (text of no known format is taken for a point
    /// list, whose reader says what is wrong); a bag is told as one.
    Import,
    /// Solved: anything that gives measurements (text of no known format is taken for a
    /// broken measurement file).
    Solve,
}

impl Purpose {
    /// The file's name in errors.
    fn what(self) -> &'static str {
        match self {
            Purpose::Import => "recording",
            Purpose::Solve => "measurement file",
        }
    }
}

/// What the user should see on the way, as it happens.
#[derive(Debug, Clone, PartialEq)]
pub enum Note {
    /// A line saying what was read.
    Read(String),
    /// Something the user should know that does not stop the run.
    Warning(String),
    /// A take's summary table, lines with their line ends.
    Summary(String),
}

/// A file given to be acquired, read once: its bytes, the format its content shows, and what
/// it is read as.
#[derive(Debug, Clone, PartialEq)]
pub struct TakeFile {
    pub path: PathBuf,
    pub bytes: Vec<u8>,
    /// The format its content shows (told once, from its first bytes).
    pub detected: Format,
    pub input: Input,
}

/// Measurements acquired from a file, and what it was.
#[derive(Debug, Clone, PartialEq)]
pub struct Acquired {
    pub measurements: Measurements,
    pub input: Input,
    /// A recording's format in words (as [`Recording::format`]); `None` for other inputs.
    pub recording_format: Option<String>,
}

/// Reads the file at `path` for `purpose` and tells what it is: as `options.format` says,
/// else as its bytes show. Text that matches no format is a point list where a naming, name
/// table or unit is given; otherwise it is read as `purpose` says.
pub fn read_file(
    path: &Path,
    options: &TakeOptions,
    purpose: Purpose,
) -> Result<TakeFile, AcquireError> {
    let bags = cfg!(feature = "rosbag");
    let read = read_take_file(
        path,
        purpose.what(),
        options.format,
        &Limits::default(),
        bags,
    )?;
    let TakeBytes { bytes, detected } = match read {
        ReadFile::Bag => {
            return Err(AcquireError::Bag {
                path: path.to_path_buf(),
            });
        }
        ReadFile::Read(file) => file,
    };
    let input = match options.format.unwrap_or(detected) {
        Format::Measurements => Input::Measurements,
        Format::PointList if options.for_point_list() || options.format.is_some() => {
            Input::PointList
        }
        Format::PointList => match purpose {
            Purpose::Import => Input::PointList,
            Purpose::Solve => Input::Measurements,
        },
        _ => Input::Recording,
    };
    Ok(TakeFile {
        path: path.to_path_buf(),
        bytes,
        detected,
        input,
    })
}

/// The measurements in the file at `path`, whatever it holds: a recording's take, a point
/// list or a measurement file, read as [`read_file`] reads it for [`Purpose::Solve`].
pub fn measurements_from_file(
    path: &Path,
    options: &TakeOptions,
    notes: &mut dyn FnMut(Note),
) -> Result<Acquired, AcquireError> {
    read_file(path, options, Purpose::Solve)?.measurements(options, notes)
}

impl TakeFile {
    /// The file's measurements, as its [`Input`] says.
    pub fn measurements(
        &self,
        options: &TakeOptions,
        notes: &mut dyn FnMut(Note),
    ) -> Result<Acquired, AcquireError> {
        let (measurements, recording_format) = match self.input {
            Input::Recording => {
                let recording = self.recording(options, notes)?;
                let take = self.take(&recording, options, notes)?;
                (take.measurements, Some(recording.format))
            }
            Input::PointList => (self.points(options, notes)?, None),
            Input::Measurements => {
                options.check_for(Input::Measurements)?;
                let measurements =
                    parse_measurements(&self.bytes, &self.path).map_err(|source| {
                        match self.detected {
                            Format::PointList => {
                                AcquireError::NeitherMeasurementsNorRecording { source }
                            }
                            _ => AcquireError::Input(source),
                        }
                    })?;
                (measurements, None)
            }
        };
        Ok(Acquired {
            measurements,
            input: self.input,
            recording_format,
        })
    }

    /// The recording the file holds, read as `options` say; what was read, and the reader's
    /// warnings, are noted.
    pub fn recording(
        &self,
        options: &TakeOptions,
        notes: &mut dyn FnMut(Note),
    ) -> Result<Recording, AcquireError> {
        options.check_for(Input::Recording)?;
        let format = options.format.unwrap_or(self.detected);
        let recording = parse_recording(&self.bytes, format, &self.path, &Limits::default())?;
        notes(Note::Read(format!(
            "{}: {}, {} frames of {} markers at {} Hz",
            self.path.display(),
            recording.format,
            recording.frames(),
            recording.labels.len(),
            recording.rate_hz
        )));
        for warning in &recording.warnings {
            notes(Note::Warning(format!("{}: {warning}", self.path.display())));
        }
        Ok(recording)
    }

    /// The take `recording` (read from this file) as measurements; its summary is noted.
    fn take(
        &self,
        recording: &Recording,
        options: &TakeOptions,
        notes: &mut dyn FnMut(Note),
    ) -> Result<TakeMeasurements, AcquireError> {
        let log = match &options.joint_log {
            Some(log) => Some(read_joint_log(log, &Limits::default())?),
            None => None,
        };
        let protocol = options.protocol.clone().unwrap_or_default();
        let measured = take_measurements(
            recording,
            &self.path,
            &options.still,
            &options.grouping,
            &protocol,
            log.as_ref(),
        )
        .map_err(|source| AcquireError::Take {
            path: self.path.clone(),
            source,
        })?;
        notes(Note::Summary(summary(recording, &measured)));
        Ok(measured)
    }

    /// The points of the point list in this file, placed as `options` say; what was placed
    /// is noted, and the points the naming left out as a warning.
    fn points(
        &self,
        options: &TakeOptions,
        notes: &mut dyn FnMut(Note),
    ) -> Result<Measurements, AcquireError> {
        options.check_for(Input::PointList)?;
        let limits = Limits::default();
        let naming = match &options.name_table {
            Some(table) => Naming::Table(read_name_table(table, &limits)?),
            None => Naming::Rule(match &options.naming {
                Some(rule) => rule.clone(),
                None => DEFAULT_NAMING
                    .parse()
                    .expect("the default naming rule is a valid rule"),
            }),
        };
        let unit = options.units.unwrap_or_default();
        let list = read_point_list(&self.bytes, &naming, unit, &limits)
            .map_err(|error| error.in_file(&self.path))?;
        let protocol = options.protocol.clone().unwrap_or_default();
        let measurements =
            point_list_measurements(&list, &protocol, &self.path).map_err(|source| {
                AcquireError::PointList {
                    path: self.path.clone(),
                    source,
                }
            })?;
        let poses: usize = measurements.joints.iter().map(|j| j.poses.len()).sum();
        let joints: Vec<String> = measurements
            .joints
            .iter()
            .map(|j| format!("{} ({} poses)", j.joint, j.poses.len()))
            .collect();
        notes(Note::Read(format!(
            "{}: laser-tracker point list in {unit}, {} points placed: {poses} poses of {} markers, joints {}",
            self.path.display(),
            list.rows.len(),
            measurements.marker_names.len(),
            joints.join(", ")
        )));
        if !list.unplaced.is_empty() {
            const SHOWN: usize = 5;
            let names: Vec<String> = list
                .unplaced
                .iter()
                .take(SHOWN)
                .map(|p| format!("'{}' (line {})", p.name, p.line))
                .collect();
            let more = list.unplaced.len().saturating_sub(SHOWN);
            notes(Note::Warning(format!(
                "{} point(s) the naming does not place were left out: {}{}",
                list.unplaced.len(),
                names.join(", "),
                if more > 0 {
                    format!(" and {more} more")
                } else {
                    String::new()
                }
            )));
        }
        Ok(measurements)
    }
}

#[cfg(test)]
mod tests;
