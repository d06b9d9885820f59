//! `axiscal view`: the figure in a window.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Result, bail};
use axiscal::Choice;
use axiscal::io::output::{refuse_overwrite, refuse_replacing_inputs};
use axiscal::viewer::{Shown, ViewOptions};
use clap::Args;

use super::render::SceneArgs;

#[derive(Args)]
pub struct ViewArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Window width, pixels.
    #[arg(long, default_value_t = 1280, value_parser = clap::value_parser!(u32).range(1..))]
    width: u32,
    /// Window height, pixels.
    #[arg(long, default_value_t = 720, value_parser = clap::value_parser!(u32).range(1..))]
    height: u32,
    /// Draw this many frames, then exit (for tests and timing; prints the frame rate).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    frames: Option<u32>,
    /// With --frames: write the last frame, as the window showed it, to this PNG.
    #[arg(long, value_name = "FILE.png", requires = "frames")]
    screenshot: Option<PathBuf>,
    /// Play the key and mouse events of this file, one a frame, then exit.
    #[arg(long, value_name = "EVENTS.txt", conflicts_with = "frames")]
    script: Option<PathBuf>,
    /// Start with the side panel hidden (P shows it): for timing the scene alone.
    #[arg(long)]
    no_panels: bool,
    /// Where the screenshot key (S) writes its numbered PNGs.
    #[arg(long, value_name = "DIR", default_value = ".")]
    screenshot_dir: PathBuf,
    /// Overwrite existing screenshot files named by --screenshot or the script.
    #[arg(long)]
    force: bool,
}

pub fn run(args: ViewArgs) -> Result<ExitCode> {
    if let Some(path) = &args.screenshot {
        super::outputs::refuse_stream(path, "--screenshot", "a PNG the window shows")?;
        refuse_overwrite([path.as_path()], args.force)?;
        refuse_replacing_inputs([path.as_path()], args.scene.inputs())?;
    }
    let script = args
        .script
        .as_ref()
        .map(|path| -> Result<_> {
            let text = axiscal::io::lines::read_text(path, "viewer script")?;
            Ok(axiscal::viewer::script::parse(&text, path)?)
        })
        .transpose()?;
    if !args.screenshot_dir.is_dir() {
        bail!(
            "--screenshot-dir {} is not a folder",
            args.screenshot_dir.display()
        );
    }
    let figure = &args.scene;
    let camera = figure.explicit_camera()?;
    let paths = figure.paths();
    let command_paths = paths.clone();
    axiscal::viewer::run(ViewOptions {
        paths,
        layers: figure.show.clone(),
        pose: figure.pose,
        view: figure.camera,
        camera,
        fov: figure.fov,
        exaggerate: figure.exaggerate,
        q_deg: figure.q_deg.clone(),
        size: (args.width, args.height),
        frames: args.frames,
        screenshot: args.screenshot,
        script,
        panels: !args.no_panels,
        screenshot_dir: args.screenshot_dir,
        force: args.force,
        render_command: Box::new(move |shown| render_command(&command_paths, shown)),
    })?;
    Ok(ExitCode::SUCCESS)
}

/// The `axiscal render` command line that draws what the window shows.
fn render_command(paths: &axiscal::figure::sources::SourcePaths, shown: &Shown) -> String {
    let mut args: Vec<String> = vec!["axiscal".into(), "render".into()];
    let path_arg = |p: &Path| p.display().to_string();
    if let Some(report) = &paths.report {
        args.push(path_arg(report));
    }
    if let Some(model) = &paths.model {
        args.extend(["--model".into(), path_arg(model)]);
    }
    if let Some(m) = &paths.measurements {
        args.extend(["--measurements".into(), path_arg(m)]);
    }
    for (name, value) in &paths.xacro.args {
        args.extend(["--xacro-arg".into(), format!("{name}:={value}")]);
    }
    for (name, dir) in paths.xacro.packages.explicit() {
        args.extend(["--package-path".into(), format!("{name}={}", dir.display())]);
    }
    if let Some(tip) = &paths.xacro.tip {
        args.extend(["--tip".into(), tip.clone()]);
    }
    let layers: Vec<&str> = shown.layers.iter().map(|l| l.name()).collect();
    args.extend(["--show".into(), layers.join(",")]);
    if let Some(pose) = shown.pose {
        args.extend(["--pose".into(), pose.to_string()]);
    }
    if shown.exaggerate != 1.0 {
        args.extend(["--exaggerate".into(), shown.exaggerate.to_string()]);
    }
    if !shown.q_deg.is_empty() {
        let q: Vec<String> = shown.q_deg.iter().map(|q| q.to_string()).collect();
        args.extend(["--q-deg".into(), q.join(",")]);
    }
    let v = |v: glam::Vec3| format!("{},{},{}", v.x, v.y, v.z);
    let camera = shown.camera;
    let (width, height) = shown.size;
    args.extend([
        "--eye".into(),
        v(camera.eye),
        "--target".into(),
        v(camera.target),
        "--fov".into(),
        camera.fov_y_deg.to_string(),
        "--width".into(),
        width.to_string(),
        "--height".into(),
        height.to_string(),
        "-o".into(),
        path_arg(shown.output),
    ]);
    args.iter()
        .map(|a| shell_quote(a))
        .collect::<Vec<_>>()
        .join(" ")
}

/// `arg` as one word for a POSIX shell.
fn shell_quote(arg: &str) -> String {
    if !arg.is_empty()
        && arg
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "_./=,:+-".contains(c))
    {
        arg.to_string()
    } else {
        format!("'{}'", arg.replace('\'', r"'\''"))
    }
}
