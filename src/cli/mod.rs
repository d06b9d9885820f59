//! The `axiscal` command line: argument structs and their checks, one module per command.
//! The library knows nothing of it; this is the only place flags are named.

#[macro_use]
mod console;
mod args;
mod bag;
mod compare;
mod demo;
mod import;
mod noise;
mod outputs;
mod plan;
#[cfg(feature = "render")]
mod render;
mod report;
mod simulate;
mod solve;
mod study;
mod take;
mod validate;
#[cfg(feature = "viewer")]
mod view;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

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

/// Every command takes negative numbers as values, so that a bad one is told what range it
/// has instead of being taken for a flag.
#[derive(Subcommand)]
enum Command {
    /// The paper's experiment simulated on its Table 2 robot, solved by every estimator and set
    /// beside the paper's tables; writes the data, reports and calibrated URDF to a folder.
    #[command(allow_negative_numbers = true)]
    Demo(demo::DemoArgs),
    /// Calibrate joint axes from a measurement CSV and print the DH table.
    #[command(allow_negative_numbers = true)]
    Solve(solve::SolveArgs),
    /// A recording (C3D, TRC, Motive or Vicon CSV) in: its frames as CSV, or its still poses
    /// as a measurement file.
    #[command(allow_negative_numbers = true)]
    Import(import::ImportArgs),
    /// Simulate the paper's wrist experiment on the AID 810 of its Table 2, with a known truth.
    #[command(allow_negative_numbers = true)]
    Simulate(simulate::SimulateArgs),
    /// Seeded Monte Carlo: axis and DH errors of every estimator as noise, marker count, arc,
    /// samples or bracket change; a CSV of every trial and PNG plots of the summaries.
    #[command(allow_negative_numbers = true)]
    Study(study::StudyArgs),
    /// Draw the robot with its nominal and calibrated axes, the marker cloud and the calibration
    /// cube to a PNG (offscreen, wgpu).
    #[cfg(feature = "render")]
    #[command(allow_negative_numbers = true)]
    Render(render::RenderArgs),
    /// Compare two images by FLIP, as `render --check` does; exits 3 when they differ
    /// beyond --max-flip.
    #[cfg(feature = "render")]
    #[command(allow_negative_numbers = true)]
    DiffImage(render::DiffImageArgs),
    /// A window on the same figure: orbit, pan and zoom, toggle layers, turn joints, take
    /// screenshots; reloads when the files change. H in the window lists the keys.
    #[cfg(feature = "viewer")]
    #[command(allow_negative_numbers = true)]
    View(view::ViewArgs),
    /// Does the calibration make the robot more accurate? Predicts markers measured at general
    /// configurations by the calibrated and the nominal model and compares their errors.
    #[command(allow_negative_numbers = true)]
    Validate(validate::ValidateArgs),
    /// Has the robot changed? Two reports compared joint by joint against both covariances;
    /// exits 3 when a joint changed beyond its uncertainty.
    #[command(allow_negative_numbers = true)]
    Compare(compare::CompareArgs),
    /// One self-contained HTML page of a calibration: the DH table with sigmas, every joint's
    /// poses and rejections, the base fit, and a validation, a study and figures where given.
    #[command(allow_negative_numbers = true)]
    Report(report::ReportArgs),
    /// Before measuring: the Cramer-Rao bound of every axis and DH parameter of an experiment,
    /// for several marker sets side by side.
    #[command(allow_negative_numbers = true)]
    Plan(plan::PlanArgs),
}

/// Exit codes: bad input (usage errors included) is 1; a partial result (a joint could not
/// be solved, the others are written) 2; a regression found (`compare`, `render --check`,
/// `diff-image`) 3; an environment that cannot run the command (no Vulkan adapter, no
/// display) 4; an interrupted run 130.
const BAD_INPUT: u8 = 1;
pub const PARTIAL: u8 = 2;
pub const REGRESSION: u8 = 3;
const ENVIRONMENT: u8 = 4;
pub const INTERRUPTED: u8 = 130;

/// Parses the command line and runs the command.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // --help and --version print and succeed; every other parse error is bad input.
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(BAD_INPUT)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    // The viewer prints as it runs, from its window's threads: it stops quietly, as before,
    // when the reader of its output goes away. Every other command prints through
    // [`console`], which lets a run write all its files after a closed pipe.
    #[cfg(feature = "viewer")]
    if matches!(cli.command, Command::View(_)) {
        // SAFETY: restoring a signal's default disposition; clap started no thread, and none
        // of the viewer's exists yet.
        unsafe {
            libc::signal(libc::SIGPIPE, libc::SIG_DFL);
        }
    }
    let result = match cli.command {
        Command::Solve(args) => solve::run(args),
        Command::Simulate(args) => simulate::run(args),
        Command::Import(args) => import::run(args),
        Command::Plan(args) => plan::run(args),
        Command::Compare(args) => compare::run(args),
        Command::Demo(args) => demo::run(args),
        Command::Study(args) => study::run(args),
        Command::Validate(args) => validate::run(args),
        Command::Report(args) => report::run(args),
        #[cfg(feature = "render")]
        Command::Render(args) => render::run(args),
        #[cfg(feature = "render")]
        Command::DiffImage(args) => render::diff_image(args),
        #[cfg(feature = "viewer")]
        Command::View(args) => view::run(args),
    };
    match result {
        Ok(code) => code,
        Err(error) => {
            tell!("error: {error:#}");
            if let Some(hint) = flag_hint(&error) {
                tell!("  hint: {hint}");
            }
            ExitCode::from(if is_environment(&error) {
                ENVIRONMENT
            } else {
                BAD_INPUT
            })
        }
    }
}

/// Whether `error` says this machine cannot run the command (no GPU adapter or device, no
/// display), rather than that the input is bad.
fn is_environment(error: &anyhow::Error) -> bool {
    #[cfg(feature = "render")]
    {
        use axiscal::render::RenderError;
        let render = |e: &RenderError| {
            matches!(
                e,
                RenderError::NoAdapter { .. } | RenderError::NoDevice { .. }
            )
        };
        if error
            .chain()
            .any(|e| e.downcast_ref::<RenderError>().is_some_and(render))
        {
            return true;
        }
        #[cfg(feature = "viewer")]
        {
            use axiscal::viewer::ViewerError;
            if error.chain().any(|e| {
                e.downcast_ref::<ViewerError>().is_some_and(|v| match v {
                    ViewerError::NoDisplay | ViewerError::Display { .. } => true,
                    ViewerError::Render(r) => render(r),
                    _ => false,
                })
            }) {
                return true;
            }
        }
    }
    let _ = error;
    false
}

/// Which flag to try, for the library's errors that have one.
fn flag_hint(error: &anyhow::Error) -> Option<String> {
    use axiscal::calibration::CalibrationError;
    use axiscal::io::OutputError;
    use axiscal::solver::{JointProblem, SolveError};
    let solve = error.downcast_ref::<SolveError>().or_else(|| {
        match error.downcast_ref::<CalibrationError>() {
            Some(CalibrationError::Solve(e)) => Some(e),
            _ => None,
        }
    });
    if let Some(e) = solve {
        return match e.problem {
            JointProblem::FlatCloud { .. } | JointProblem::LineCloud { .. } => {
                Some("--max-condition sets the max_condition limit".to_string())
            }
            JointProblem::Underdetermined => Some("--method kabsch solves per pose".to_string()),
            JointProblem::NoUsablePose { .. } => Some(
                "the limits named above are --max-polar-error, --min-rotation-deg and --max-condition"
                    .to_string(),
            ),
            _ => None,
        };
    }
    #[cfg(feature = "render")]
    if let Some(hint) = figure_hint(error) {
        return Some(hint);
    }
    if let Some(e) = error.downcast_ref::<axiscal::io::InputError>()
        && axiscal::robot::is_xacro(&e.path)
    {
        return Some(
            "a xacro --model takes its args with --xacro-arg NAME:=VALUE and its packages with --package-path NAME=DIR"
                .to_string(),
        );
    }
    if error.downcast_ref::<axiscal::robot::JointCount>().is_some() {
        return Some(
            "--home-deg takes one angle per joint of the model, in degrees, in that order"
                .to_string(),
        );
    }
    match error.downcast_ref::<OutputError>() {
        Some(OutputError::Exists { .. }) => Some("pass --force to overwrite it".to_string()),
        Some(OutputError::NotOurs { .. }) => {
            Some("pass --force to overwrite it, or --out to write elsewhere".to_string())
        }
        Some(OutputError::ManifestName { .. }) => Some(
            "a manifest axiscal wrote lists only files of its folder: pass --force to replace it, or --out to write elsewhere"
                .to_string(),
        ),
        _ => match error.downcast_ref::<CalibrationError>() {
            Some(CalibrationError::NoNominalModel) => {
                Some("pass the nominal model with --model FILE.urdf".to_string())
            }
            Some(CalibrationError::HomeCount(_) | CalibrationError::HomeTooShort { .. }) => Some(
                "--home-deg takes one angle per joint of the model, in degrees, in that order"
                    .to_string(),
            ),
            Some(CalibrationError::JointsNotInModel { .. }) => Some(
                "number the measured joints as the model's revolute joints from the base, or pass the model of the robot that was measured"
                    .to_string(),
            ),
            _ => None,
        },
    }
}

/// Which flag to try, for a figure's errors (from `render`, or through the viewer's).
#[cfg(feature = "render")]
fn figure_hint(error: &anyhow::Error) -> Option<String> {
    use axiscal::figure::FigureError;
    #[cfg(feature = "viewer")]
    let figure = error.downcast_ref::<FigureError>().or_else(|| match error
        .downcast_ref::<axiscal::viewer::ViewerError>(
    ) {
        Some(axiscal::viewer::ViewerError::Figure(e)) => Some(e),
        _ => None,
    });
    #[cfg(not(feature = "viewer"))]
    let figure = error.downcast_ref::<FigureError>();
    match figure? {
        FigureError::JointCount(_) => {
            Some("--q-deg takes one angle per joint, in degrees, in that order".to_string())
        }
        FigureError::CameraAtTarget { .. } => {
            Some("--eye and --target must be different points".to_string())
        }
        FigureError::CameraNotFinite { .. } => Some(
            "give --eye and --target as finite points (metres) within a few kilometres".to_string(),
        ),
        _ => None,
    }
}

/// A figure warning as printed, with the flag that fixes it where there is one.
#[cfg(feature = "render")]
pub fn print_warning(warning: &axiscal::figure::Warning) {
    use axiscal::figure::Warning;
    use axiscal::figure::meshes::MeshError;
    tell!("warning: {warning}");
    match warning {
        Warning::MeshNotDrawn {
            reason: MeshError::UnknownPackage { package },
            ..
        } => tell!("  hint: pass --package-path {package}=DIR"),
        Warning::NoBaseFit { .. } => tell!("  hint: solve it with --model FILE.urdf"),
        _ => {}
    }
}
