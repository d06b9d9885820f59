//! `axiscal render`: a figure to a PNG, offscreen; and the figure options `view` shares.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use axiscal::figure::framing::{View, frame_camera};
use axiscal::figure::scene::{Camera, Layer};
use axiscal::figure::sources::{SourcePaths, Sources};
use axiscal::io::output::write_atomic;
use axiscal::render::Renderer;
use axiscal::render::difference::{difference, read_rgb};
use clap::Args;

use super::args::{XacroArgs, angle_deg, choice, exaggeration, field_of_view, finite, triple_f32};
use super::{outputs, print_warning};

/// What a figure shows and from where: shared by `render` and `view`.
#[derive(Args)]
pub struct SceneArgs {
    /// A report from `solve --model`, or a folder `axiscal demo` wrote (without one, the robot
    /// alone).
    pub report: Option<PathBuf>,
    /// Robot model (URDF, or a xacro template); the bundled Motoman AID 810 by default.
    #[arg(long, value_name = "FILE.urdf")]
    pub model: Option<PathBuf>,
    #[command(flatten)]
    pub xacro: XacroArgs,
    /// The measurements to draw; by default the file the report names.
    #[arg(long, value_name = "MEASUREMENTS.csv")]
    pub measurements: Option<PathBuf>,
    /// A validation from `validate -o` for the errors layer (a demo folder's validation.json by
    /// default).
    #[arg(long, value_name = "VALIDATION.json")]
    pub validation: Option<PathBuf>,
    /// Layers to draw.
    #[arg(
        long,
        value_parser = choice::<Layer>(),
        value_delimiter = ',',
        default_value = "robot,nominal,calibrated,markers,cube,grid,labels,errors"
    )]
    pub show: Vec<Layer>,
    /// Only the markers of this measurement pose (0 first) of every joint.
    #[arg(long, value_name = "K")]
    pub pose: Option<usize>,
    /// Camera preset; framed automatically.
    #[arg(long, value_parser = choice::<View>(), default_value = "iso")]
    pub camera: View,
    /// Camera position (m, robot base frame), overriding the preset's.
    #[arg(long, value_name = "X,Y,Z", requires = "target", allow_hyphen_values = true,
          value_parser = triple_f32)]
    pub eye: Option<[f32; 3]>,
    /// Point looked at (m, robot base frame).
    #[arg(long, value_name = "X,Y,Z", requires = "eye", allow_hyphen_values = true,
          value_parser = triple_f32)]
    pub target: Option<[f32; 3]>,
    /// Vertical field of view, degrees.
    #[arg(long, default_value_t = 35.0, value_parser = field_of_view)]
    pub fov: f32,
    /// Scale each calibrated axis' deviation from its nominal axis by this, 1 to 10000 (the
    /// legend says so).
    #[arg(long, default_value_t = 1.0, value_parser = exaggeration)]
    pub exaggerate: f64,
    /// Joint angles to draw the robot at (deg, joint 1 first), one per joint of the model; by
    /// default the report's home.
    /// Measured axes move with the joints; markers stay where they were measured.
    #[arg(long, value_delimiter = ',', value_name = "DEG,...", allow_hyphen_values = true,
          value_parser = angle_deg)]
    pub q_deg: Option<Vec<f64>>,
}

impl SceneArgs {
    /// The files given by name (a report's folder is read by `Sources`).
    pub fn inputs(&self) -> impl Iterator<Item = &std::path::Path> + Clone {
        self.report
            .iter()
            .chain(&self.model)
            .chain(&self.measurements)
            .chain(&self.validation)
            .map(PathBuf::as_path)
    }

    pub fn paths(&self) -> SourcePaths {
        SourcePaths {
            report: self.report.clone(),
            model: self.model.clone(),
            measurements: self.measurements.clone(),
            xacro: self.xacro.inputs(),
            validation: self.validation.clone(),
        }
    }

    /// The camera given by --eye and --target, if they are; refused if nothing can be seen
    /// from it.
    pub fn explicit_camera(&self) -> Result<Option<Camera>> {
        let (Some(eye), Some(target)) = (self.eye, self.target) else {
            return Ok(None);
        };
        let camera = Camera {
            eye: glam::Vec3::from(eye),
            target: glam::Vec3::from(target),
            fov_y_deg: self.fov,
        };
        camera.check()?;
        Ok(Some(camera))
    }
}

#[derive(Args)]
pub struct RenderArgs {
    #[command(flatten)]
    scene: SceneArgs,
    #[arg(long, default_value_t = 1920)]
    width: u32,
    #[arg(long, default_value_t = 1080)]
    height: u32,
    /// A transparent background.
    #[arg(long)]
    transparent: bool,
    /// Write the PNG here.
    #[arg(short, long, value_name = "FIG.png")]
    output: PathBuf,
    /// Then compare the figure with this golden image; exit 3 when it changed (see
    /// --max-flip). A missing golden is an error (--update writes it).
    #[arg(long, value_name = "GOLDEN.png")]
    check: Option<PathBuf>,
    #[command(flatten)]
    comparison: CheckArgs,
    /// Write the figure as the --check golden instead of comparing with it.
    #[arg(long, requires = "check")]
    update: bool,
    /// Overwrite existing output files (the figure, the diff).
    #[arg(long)]
    force: bool,
}

/// How two images are compared: shared by `render --check` and `diff-image`.
#[derive(Args)]
pub struct CheckArgs {
    /// The largest FLIP error (0 identical, 1 most different) allowed at --flip-percentile.
    #[arg(long, default_value_t = 0.01, value_parser = flip_error)]
    pub max_flip: f64,
    /// The percentile of the pixels' FLIP errors that decides: a small change moves a high
    /// percentile, not the mean.
    #[arg(long, default_value_t = 99.9, value_parser = percentile)]
    pub flip_percentile: f64,
    /// Write FLIP's error map here (black: the same; yellow: most different).
    #[arg(long, value_name = "DIFF.png")]
    pub diff: Option<PathBuf>,
}

fn flip_error(text: &str) -> Result<f64, String> {
    match finite(text)? {
        v if (0.0..=1.0).contains(&v) => Ok(v),
        v => Err(format!("a FLIP error is within 0 and 1, not {v}")),
    }
}

fn percentile(text: &str) -> Result<f64, String> {
    match finite(text)? {
        v if v > 0.0 && v <= 100.0 => Ok(v),
        v => Err(format!("a percentile is above 0 and at most 100, not {v}")),
    }
}

impl CheckArgs {
    /// Compares `test` with `reference`, prints the result, writes the diff when asked, and
    /// says whether the images count as the same.
    pub fn check(
        &self,
        reference: &image::RgbImage,
        test: &image::RgbImage,
        force: bool,
    ) -> Result<bool> {
        let d = difference(reference, test, self.flip_percentile)?;
        say!("{}", d.summary());
        if let Some(path) = &self.diff {
            outputs::write(path, &d.diff_png()?, force)?;
            say!("FLIP error map written to {}", outputs::named(path));
        }
        let same = d.at_percentile <= self.max_flip;
        say!(
            "{}: the {}th percentile {:.4} is {} --max-flip {}",
            if same { "same" } else { "CHANGED" },
            self.flip_percentile,
            d.at_percentile,
            if same { "within" } else { "above" },
            self.max_flip
        );
        Ok(same)
    }
}

#[derive(Args)]
pub struct DiffImageArgs {
    /// The reference image (PNG).
    reference: PathBuf,
    /// The image to check against it, of the same size.
    test: PathBuf,
    #[command(flatten)]
    comparison: CheckArgs,
    /// Overwrite an existing diff image.
    #[arg(long)]
    force: bool,
}

/// `axiscal diff-image`: exit 3 when the images differ beyond --max-flip.
pub fn diff_image(args: DiffImageArgs) -> Result<ExitCode> {
    outputs::check(
        args.comparison.diff.as_deref(),
        [args.reference.as_path(), args.test.as_path()],
        args.force,
    )?;
    let reference = read_rgb(&args.reference)?;
    let test = read_rgb(&args.test)?;
    if reference.dimensions() != test.dimensions() {
        bail!(
            "{} is {} x {} pixels but {} is {} x {}: images are compared at one size; draw the test image at the reference's size",
            args.reference.display(),
            reference.width(),
            reference.height(),
            args.test.display(),
            test.width(),
            test.height()
        );
    }
    Ok(if args.comparison.check(&reference, &test, args.force)? {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(super::REGRESSION)
    })
}

pub fn run(args: RenderArgs) -> Result<ExitCode> {
    outputs::check(
        std::iter::once(args.output.as_path()).chain(args.comparison.diff.as_deref()),
        args.scene.inputs().chain(args.check.as_deref()),
        args.force,
    )?;
    if args.comparison.diff.is_some() && (args.check.is_none() || args.update) {
        bail!(
            "--diff writes the difference from a golden: pass --check GOLDEN.png, without --update"
        );
    }
    if let Some(golden) = &args.check
        && !args.update
        && !golden.is_file()
    {
        bail!(
            "the golden {} does not exist: a missing golden is never created silently; write it with --update and look at it",
            golden.display()
        );
    }
    // The golden is read, and its size checked, before anything is drawn.
    let golden_image = match &args.check {
        Some(golden) if !args.update => {
            let image = read_rgb(golden)?;
            if image.dimensions() != (args.width, args.height) {
                bail!(
                    "the golden {} is {} x {} pixels, but the figure is drawn at {} x {}: pass --width {} --height {} to compare with it, or rewrite it at this size with --update (and look at it)",
                    golden.display(),
                    image.width(),
                    image.height(),
                    args.width,
                    args.height,
                    image.width(),
                    image.height()
                );
            }
            Some(image)
        }
        _ => None,
    };
    let figure = &args.scene;
    let explicit_camera = figure.explicit_camera()?;
    let sources = Sources::load(&figure.paths())?;
    let q_deg = match &figure.q_deg {
        Some(q) => sources.joint_angles(q)?,
        None => sources.home_deg(),
    };
    let (scene, warnings) = sources.scene(&q_deg, figure.exaggerate);
    for warning in warnings
        .iter()
        .filter(|w| w.layer().is_none_or(|l| figure.show.contains(&l)))
    {
        print_warning(warning);
    }
    let mut scene = match figure.pose {
        Some(pose) => scene.only_existing_pose(pose)?,
        None => scene,
    }
    .filtered(&figure.show);
    if args.transparent {
        scene.background.w = 0.0;
    }
    let camera = explicit_camera.unwrap_or_else(|| {
        frame_camera(
            &scene,
            figure.camera,
            &figure.show,
            figure.fov,
            args.width as f32 / args.height as f32,
        )
    });
    // A framed camera too: an empty PNG and exit 0 is worse than a clear refusal.
    camera.check()?;
    let renderer = Renderer::new()?;
    let image = renderer.render(&scene, &camera, args.width, args.height)?;
    let png = image.to_png()?;
    outputs::write(&args.output, &png, args.force)?;
    say!(
        "{} x {} figure written to {} ({})",
        args.width,
        args.height,
        outputs::named(&args.output),
        renderer.adapter()
    );
    let reference = match (&args.check, golden_image) {
        (Some(golden), None) => {
            // --update, asked for by name: the golden is replaced.
            write_atomic(golden, &png, true)?;
            say!(
                "golden {} written: look at it before committing it",
                golden.display()
            );
            return Ok(ExitCode::SUCCESS);
        }
        (Some(_), Some(reference)) => reference,
        (None, _) => return Ok(ExitCode::SUCCESS),
    };
    let rendered = image::RgbaImage::from_raw(image.width, image.height, image.rgba)
        .map(|rgba| image::DynamicImage::ImageRgba8(rgba).to_rgb8())
        .context("the rendered image has the wrong size")?;
    Ok(
        if args.comparison.check(&reference, &rendered, args.force)? {
            ExitCode::SUCCESS
        } else {
            ExitCode::from(super::REGRESSION)
        },
    )
}
