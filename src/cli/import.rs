//! `axiscal import`: a recording (C3D, TRC, Motive or Vicon CSV) in; out, every frame as CSV,
//! or the take's still poses as a measurement file. `solve` takes a recording through
//! [`TakeArgs`] too.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use axiscal::experiment::take::{
    GroupOptions, StillOptions, TakeMeasurements, TakeProtocol, measurements_csv, summary,
    take_measurements,
};
use axiscal::io::output::{refuse_overwrite, write_atomic};
use axiscal::io::recordings::detect::UnknownFormat;
use axiscal::io::recordings::{
    Format, Limits, Recording, frames_csv, read_joint_log, read_recording,
};
use clap::Args;

use super::args::positive;

/// How a take becomes measurements: shared by `import` and `solve`.
#[derive(Args)]
pub struct TakeArgs {
    /// Read the recording in this format instead of the one its content shows: c3d, trc,
    /// motive or vicon.
    #[arg(long, value_name = "NAME", value_parser = format)]
    pub format: Option<Format>,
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
    /// The recording: C3D, TRC, OptiTrack Motive CSV or Vicon Nexus CSV, told from its content.
    recording: PathBuf,
    /// Write every frame as read: frame,time_s,marker,x,y,z (mm), a missing point with empty
    /// x,y,z. Without it, the take's still poses as a measurement CSV.
    #[arg(long)]
    frames: bool,
    /// Write here.
    #[arg(short, long, value_name = "FILE.csv")]
    output: PathBuf,
    #[command(flatten)]
    take: TakeArgs,
    /// Overwrite the output file.
    #[arg(long)]
    force: bool,
}

fn format(text: &str) -> Result<Format, String> {
    text.parse()
        .map_err(|error: UnknownFormat| error.to_string())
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
    let number = |key: &str, value: &str| {
        value
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("{key}: '{value}' is not a number"))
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
                    .map(|v| v.parse::<u32>().ok().filter(|&j| j >= 1))
                    .collect::<Option<Vec<u32>>>()
                    .ok_or_else(|| format!("joints: {values:?} are not joint numbers 1, 2, ..."))?;
                protocol.joints = Some(joints);
            }
            "steps" => {
                let steps = single()?;
                protocol.steps = Some(
                    steps
                        .parse()
                        .ok()
                        .filter(|&n: &usize| n >= 1)
                        .ok_or_else(|| format!("steps: '{steps}' is not a count of 1 or more"))?,
                );
            }
            "step-deg" => protocol.step_deg = Some(number("step-deg", single()?)?),
            "home-deg" => {
                protocol.home_deg = values
                    .iter()
                    .map(|v| number("home-deg", v))
                    .collect::<Result<_, _>>()?;
            }
            _ => {
                return Err(format!(
                    "unknown key '{key}': use joints, steps, step-deg and home-deg"
                ));
            }
        }
    }
    if protocol.step_deg.is_some() && protocol.joints.is_none() {
        return Err("step-deg needs joints=...: which joint each sweep turns".into());
    }
    Ok(protocol)
}

/// Reads the recording at `path` as `take` says.
pub fn read(path: &Path, take: &TakeArgs) -> Result<Recording> {
    let (_, recording) = read_recording(path, take.format, &Limits::default())?;
    println!(
        "{}: {}, {} frames of {} markers at {} Hz",
        path.display(),
        recording.format,
        recording.frames(),
        recording.labels.len(),
        recording.rate_hz
    );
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
    print!("{}", summary(recording, &measured));
    Ok(measured)
}

pub fn run(args: ImportArgs) -> Result<ExitCode> {
    refuse_overwrite([args.output.as_path()], args.force)?;
    let recording = read(&args.recording, &args.take)?;
    if args.frames {
        if args.take.protocol.is_some() || args.take.joint_log.is_some() {
            bail!("--frames writes the frames as read: --protocol and --joint-log do not apply");
        }
        write_atomic(&args.output, &frames_csv(&recording), args.force)?;
    } else {
        let measured = measure(&args.recording, &recording, &args.take)?;
        let comment = format!(
            "Imported by axiscal {} from {} ({}).\nEach row is a still pose's mean; effective_samples is how many independent samples it is worth.",
            env!("CARGO_PKG_VERSION"),
            args.recording.display(),
            recording.format
        );
        write_atomic(
            &args.output,
            measurements_csv(&measured, &comment).as_bytes(),
            args.force,
        )?;
    }
    println!("wrote {}", args.output.display());
    Ok(ExitCode::SUCCESS)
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
        assert!(protocol("step-deg=10").is_err());
        assert!(protocol("joints=0").is_err());
        assert!(protocol("speed=1").is_err());
    }
}
