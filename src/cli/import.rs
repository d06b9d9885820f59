//! `axiscal import`: a recording (C3D, TRC, Motive or Vicon CSV) in; out, every frame as CSV,
//! or the take's still poses as a measurement file. A laser tracker's point list comes in as
//! a measurement file too, each point placed by its name. What the file is, and how it
//! becomes measurements, is [`axiscal::acquire`]'s.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use axiscal::acquire::{AcquireError, Input, Purpose, read_file};
use axiscal::io::measurements::measurements_csv;
use axiscal::io::recordings::frames_csv;
use clap::Args;

use super::take::{TakeArgs, explained, print_note};
use super::{console, outputs};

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

pub fn run(args: ImportArgs) -> Result<ExitCode> {
    if args.list {
        return list_bag(&args.recording);
    }
    let output = args.output.as_deref().context("--output is needed")?;
    let options = args.take.options();
    outputs::check(
        [output],
        std::iter::once(args.recording.as_path()).chain(options.inputs()),
        args.force,
    )?;
    let file = match read_file(&args.recording, &options, Purpose::Import) {
        Ok(file) => file,
        Err(AcquireError::Bag { path }) => {
            if args.frames {
                bail!(
                    "--frames writes a recording's frames: a ROS 2 bag is imported by its topics"
                );
            }
            return super::bag::import(&path, output, args.force, &args.bag, &options);
        }
        Err(error) => return Err(explained(error)),
    };
    let bytes = match file.input {
        Input::Measurements => bail!(
            "{} is already an axiscal measurement file (joint, pose, marker, x, y, z): solve it as it is",
            args.recording.display()
        ),
        Input::PointList if args.frames => {
            bail!("--frames writes a recording's frames: a point list has none");
        }
        Input::Recording if args.frames => {
            let recording = file
                .recording(&options, &mut print_note)
                .map_err(explained)?;
            if options.protocol.is_some() || options.joint_log.is_some() {
                bail!(
                    "--frames writes the frames as read: --protocol and --joint-log do not apply"
                );
            }
            frames_csv(&recording)
        }
        Input::PointList | Input::Recording => {
            let acquired = file
                .measurements(&options, &mut print_note)
                .map_err(explained)?;
            let comment = match &acquired.recording_format {
                Some(format) => format!(
                    "Imported by axiscal {} from {} ({format}).\nEach row is a still pose's mean; effective_samples is how many independent samples it is worth.",
                    env!("CARGO_PKG_VERSION"),
                    args.recording.display(),
                ),
                None => format!(
                    "Imported by axiscal {} from the point list {}.",
                    env!("CARGO_PKG_VERSION"),
                    args.recording.display()
                ),
            };
            measurements_csv(&acquired.measurements, &comment).into_bytes()
        }
    };
    outputs::write(output, &bytes, args.force)?;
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
