//! `axiscal solve`: measurements in, the report and the calibrated URDF out.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use axiscal::acquire::{AcquireError, measurements_from_file};
use axiscal::calibration::{
    CalibrationOptions, Method, calibrate, calibrated_urdf, calibration_yaml,
};
use axiscal::present::report_tables::report_text;
use axiscal::robot::dh::DhOptions;
use axiscal::robot::{YamlStyle, load_model, parse_urdf};
use axiscal::solver::noise::pooled_sample_covariance;
use axiscal::solver::{MlOptions, RobustLoss, SolveOptions};
use clap::Args;

use super::args::{XacroArgs, angle_deg, choice, non_negative, sigma_mm};
use super::noise::NoiseModelArgs;
use super::take::{TakeArgs, explained, print_note};
use super::{console, outputs};

#[derive(Args)]
pub struct SolveArgs {
    /// Measurement CSV: columns joint,pose,marker,x,y,z (mm), optional sample,angle_deg,
    /// effective_samples; or a recording (C3D, TRC, Motive, Vicon CSV) or a point list
    /// (--naming, --name-table or --format point-list), imported in memory as `import` would.
    measurements: PathBuf,
    #[command(flatten)]
    take: TakeArgs,
    #[command(flatten)]
    bag: super::bag::BagTopicArgs,
    /// Estimator.
    #[arg(long, value_parser = choice::<Method>(), default_value = "ml")]
    method: Method,
    /// Robust loss for --method ml: down-weights and reports outlying observations.
    #[arg(long, value_enum)]
    robust: Option<Robust>,
    /// Camera noise per coordinate per sample (mm) for the uncertainties; estimated from the
    /// residuals when not given (nor a noise model below).
    #[arg(long, value_name = "MM", value_parser = sigma_mm)]
    sigma: Option<f64>,
    #[command(flatten)]
    noise_model: NoiseModelArgs,
    /// Estimate the noise covariance from the samples' spread, pooled over markers and poses
    /// (needs two or more samples per marker per pose). It sees only the jitter between
    /// samples, not what stays the same within a pose; by default the noise is estimated from
    /// the fit's residuals instead.
    #[arg(long, value_enum, conflicts_with_all = ["sigma", "sigma_xyz", "noise_cov", "camera_at"])]
    noise: Option<NoiseEstimate>,
    /// Nominal robot (URDF, or a xacro template such as robot.urdf.xacro, expanded in
    /// process): print its DH table beside the calibrated one, with differences.
    #[arg(long, value_name = "FILE.urdf")]
    model: Option<PathBuf>,
    #[command(flatten)]
    xacro: XacroArgs,
    /// Home configuration (deg, comma-separated, joint 1 first) at which the axes were measured;
    /// by default each joint's angle_deg in its pose 0, others 0.
    #[arg(long, value_delimiter = ',', value_name = "DEG,...", allow_hyphen_values = true,
          value_parser = angle_deg)]
    home_deg: Vec<f64>,
    /// Write the JSON report here.
    #[arg(short, long, value_name = "REPORT.json")]
    output: Option<PathBuf>,
    /// Write the calibrated robot here: the --model URDF's own text with the origin of every
    /// joint that moved rewritten, and a comment line before it giving the old values (needs
    /// --model).
    #[arg(long, value_name = "OUT.urdf")]
    export_urdf: Option<PathBuf>,
    /// Write the calibrated joint origins as a kinematics YAML for xacro: x, y, z, roll,
    /// pitch, yaw (metres, radians) of every revolute joint, the --export-urdf values (needs
    /// --model).
    #[arg(long, value_name = "FILE.yaml")]
    export_yaml: Option<PathBuf>,
    /// Layout of --export-yaml (`ur`: Universal Robots' kinematics file for ur_description,
    /// with a hash calib_axiscal_... that no controller has).
    #[arg(long, value_parser = choice::<YamlStyle>(), default_value = "joints")]
    yaml_style: YamlStyle,
    /// Overwrite existing output files.
    #[arg(long)]
    force: bool,
    /// Reject a pose whose polar error (largest entry of E = U - I) exceeds this.
    #[arg(long, default_value_t = SolveOptions::default().max_polar_error, value_parser = non_negative)]
    max_polar_error: f64,
    /// Reject a pose turned less than this from the reference (degrees).
    #[arg(long, default_value_t = SolveOptions::default().min_rotation_deg, value_parser = non_negative)]
    min_rotation_deg: f64,
    /// Refuse marker clouds whose condition number exceeds this (near-planar markers).
    #[arg(long, default_value_t = SolveOptions::default().max_condition, value_parser = non_negative)]
    max_condition: f64,
    /// Flag inter-marker distances that change by more than this many noise deviations.
    #[arg(long, default_value_t = SolveOptions::default().rigidity_sigmas, value_parser = non_negative)]
    rigidity_sigmas: f64,
    /// Neighbouring axes within this many degrees of parallel get Hayati's beta instead of b.
    #[arg(long, default_value_t = DhOptions::default().parallel_tol_deg, value_parser = non_negative)]
    parallel_tol_deg: f64,
    /// Neighbouring axes closer than this (mm) count as intersecting.
    #[arg(long, default_value_t = DhOptions::default().intersect_tol_mm, value_parser = non_negative)]
    intersect_tol_mm: f64,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum NoiseEstimate {
    /// The covariance of the samples about their means, pooled over markers and poses.
    FromSamples,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum Robust {
    Huber,
    Cauchy,
}

pub fn run(args: SolveArgs) -> Result<ExitCode> {
    let take = args.take.options();
    outputs::check(
        args.output
            .iter()
            .chain(&args.export_urdf)
            .chain(&args.export_yaml)
            .map(PathBuf::as_path),
        std::iter::once(args.measurements.as_path())
            .chain(args.model.as_deref())
            .chain(take.inputs())
            .chain(args.noise_model.inputs()),
        args.force,
    )?;
    if args.export_urdf.is_some() && args.model.is_none() {
        bail!("--export-urdf needs the nominal model: pass --model FILE.urdf");
    }
    if args.export_yaml.is_some() && args.model.is_none() {
        bail!("--export-yaml needs the nominal model: pass --model FILE.urdf");
    }
    let measurements = match measurements_from_file(&args.measurements, &take, &mut print_note) {
        Ok(acquired) => acquired.measurements,
        Err(AcquireError::Bag { path }) => {
            let (model, xacro) = (args.model.as_deref(), args.xacro.inputs());
            super::bag::measurements(&path, &args.bag, model, &xacro, &take)?
        }
        Err(error) => return Err(explained(error)),
    };
    let xacro = args.xacro.inputs();
    let model = args
        .model
        .as_deref()
        .map(|path| load_model(path, &xacro))
        .transpose()?;
    if let (Some(_), Some(model)) = (&args.export_yaml, &model) {
        args.yaml_style.check(&model.chain)?;
    }
    let noise_model = match args.noise {
        Some(NoiseEstimate::FromSamples) => Some(pooled_sample_covariance(&measurements).with_context(|| {
            format!(
                "--noise from-samples: {} does not give a covariance from the samples' spread; it needs two or more samples \
                 of every marker in every pose (and a spread in every direction)",
                args.measurements.display()
            )
        })?),
        None => args.noise_model.model()?,
    };
    let options = CalibrationOptions {
        solve: SolveOptions {
            max_polar_error: args.max_polar_error,
            min_rotation_deg: args.min_rotation_deg,
            max_condition: args.max_condition,
            rigidity_sigmas: args.rigidity_sigmas,
            sigma_mm: args.sigma,
            noise_model,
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
    console::print_text(&report_text(&report));
    if let Some(path) = &args.output {
        let json = serde_json::to_string_pretty(&report).context("cannot encode the report")?;
        outputs::write(path, json.as_bytes(), args.force)?;
        say!("\nreport written to {}", outputs::named(path));
    }
    if let (Some(path), Some(model)) = (&args.export_urdf, &model) {
        let text = calibrated_urdf(model, &report)?;
        // Read back as any URDF consumer would, before it is written (it may go to a pipe).
        parse_urdf(&text, path).context("the calibrated URDF does not read back")?;
        outputs::write(path, text.as_bytes(), args.force)?;
        say!("calibrated URDF written to {}", outputs::named(path));
    }
    if let (Some(path), Some(model)) = (&args.export_yaml, &model) {
        let report_name = args.output.as_ref().map_or_else(
            || {
                format!(
                    "not written (pass -o); solved from {}",
                    args.measurements.display()
                )
            },
            |p| outputs::named(p).into_owned(),
        );
        let text = calibration_yaml(model, &report, args.yaml_style, &report_name)?;
        outputs::write(path, text.as_bytes(), args.force)?;
        say!("calibration YAML written to {}", outputs::named(path));
    }
    if report.failed_joints.is_empty() {
        Ok(ExitCode::SUCCESS)
    } else {
        let joints: Vec<String> = report
            .failed_joints
            .iter()
            .map(|f| f.joint.to_string())
            .collect();
        tell!(
            "warning: joint(s) {} could not be calibrated (see above); the report holds the others",
            joints.join(", ")
        );
        if report
            .failed_joints
            .iter()
            .any(|f| !f.rejected_poses.is_empty())
        {
            tell!(
                "  hint: the limits named there are --max-polar-error, --min-rotation-deg and --max-condition"
            );
        }
        Ok(ExitCode::from(super::PARTIAL))
    }
}
