//! How a take becomes measurements, as `import` and `solve` take it: the flags of
//! [`TakeArgs`] to [`TakeOptions`], the acquisition's notes printed, and its errors told in
//! the flags' terms.

use std::path::PathBuf;

use anyhow::anyhow;
use axiscal::acquire::{AcquireError, GroupOptions, Note, StillOptions, TakeOptions, TakeProtocol};
use axiscal::io::recordings::detect::UnknownFormat;
use axiscal::io::recordings::point_list::{NamingRule, PatternError};
use axiscal::io::recordings::{Format, LengthUnit};
use axiscal::limits;
use clap::Args;

use super::args::{angle_deg, count, positive, step_deg};
use super::console;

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
    pub naming: Option<NamingRule>,
    /// A table that places each point of a point list by its name: name,joint,pose,marker.
    #[arg(long, value_name = "TABLE.csv")]
    pub name_table: Option<PathBuf>,
    /// The unit of a point list's coordinates (mm, cm, m, in): lists rarely say [default: mm].
    /// Recordings state their own.
    #[arg(long, value_name = "UNIT", value_parser = unit)]
    pub units: Option<LengthUnit>,
    /// What the take holds: joints=3,4,5,6 (the joints in the order they were turned),
    /// steps=6 and step-deg=10 (the commanded angles of each sweep), home-deg=0,0,0,0,30,0.
    #[arg(long, value_name = "joints=J,...[,steps=N,step-deg=D,home-deg=D,...]", value_parser = protocol,
          allow_hyphen_values = true)]
    pub protocol: Option<TakeProtocol>,
    /// The robot controller's joint log (time_s,q1_deg,...), on the recording's clock: each
    /// pose's commanded angles, and which joint each sweep turns.
    #[arg(long, value_name = "LOG.csv")]
    pub joint_log: Option<PathBuf>,
    /// A still pose lasts at least this long, seconds.
    #[arg(long, default_value_t = StillOptions::default().min_still_s, value_parser = positive)]
    pub min_still_s: f64,
    /// A still pose's markers stay within this many noise sigmas of their median.
    #[arg(long, default_value_t = StillOptions::default().k_sigma, value_parser = positive)]
    pub k_sigma: f64,
    /// A new joint starts where the rotation axis turns by more than this, degrees.
    #[arg(long, default_value_t = GroupOptions::default().axis_tol_deg, value_parser = positive)]
    pub axis_tol_deg: f64,
    /// ... or moves by more than this near the markers, mm.
    #[arg(long, default_value_t = GroupOptions::default().axis_tol_mm, value_parser = positive)]
    pub axis_tol_mm: f64,
}

impl TakeArgs {
    /// The options these flags give.
    pub fn options(&self) -> TakeOptions {
        TakeOptions {
            format: self.format,
            naming: self.naming.clone(),
            name_table: self.name_table.clone(),
            units: self.units,
            protocol: self.protocol.clone(),
            joint_log: self.joint_log.clone(),
            still: StillOptions {
                k_sigma: self.k_sigma,
                min_still_s: self.min_still_s,
            },
            grouping: GroupOptions {
                axis_tol_deg: self.axis_tol_deg,
                axis_tol_mm: self.axis_tol_mm,
            },
        }
    }
}

/// Prints what the acquisition notes: lines and the take's summary to standard output (see
/// [`console`]), warnings to standard error.
pub fn print_note(note: Note) {
    match note {
        Note::Read(line) => say!("{line}"),
        Note::Warning(warning) => tell!("warning: {warning}"),
        Note::Summary(text) => console::print_text(&text),
    }
}

/// The acquisition's error, told with the flags that set what it refused.
pub fn explained(error: AcquireError) -> anyhow::Error {
    match error {
        AcquireError::Input(error) => error.into(),
        AcquireError::Bag { path } => anyhow!(
            "{} is a ROS 2 bag: `import BAG --list` shows its topics",
            path.display()
        ),
        AcquireError::JointLogForPointList => anyhow!(
            "--joint-log is for recordings: a point list's names give each pose (and --protocol step-deg=D its angles)"
        ),
        AcquireError::StepWithoutJoints => anyhow!(
            "--protocol step-deg needs joints=... for a recording: which joint each sweep turns"
        ),
        AcquireError::ListOptionsForRecording => anyhow!(
            "--naming, --name-table and --units are for point lists; this file is read as a recording (--format point-list reads it as a list)"
        ),
        AcquireError::TakeOptionsForMeasurementFile => anyhow!(
            "--protocol, --joint-log, --naming, --name-table and --units are for recordings and point lists; a measurement file gives its poses and angles itself (its angle_deg column)"
        ),
        AcquireError::Take { path, source } => anyhow::Error::from(source).context(format!(
            "{}: the take does not fit (--protocol, --min-still-s, --k-sigma and --axis-tol-deg set what is expected)",
            path.display()
        )),
        AcquireError::PointList { path, source } => anyhow::Error::from(source).context(format!(
            "{}: the point list does not fit (--naming or --name-table place the points; --protocol steps=N checks the sweeps)",
            path.display()
        )),
        AcquireError::NeitherMeasurementsNorRecording { source } => anyhow::Error::from(source)
            .context(
                "neither a measurement file nor a recording (a laser tracker's point list is read with --naming RULE, --name-table FILE or --format point-list)",
            ),
    }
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
