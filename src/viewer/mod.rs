//! `axiscal view`: a window on the same renderer as `axiscal render`. The scene is built from
//! the report, measurements and model exactly as a figure is, uploaded once, and drawn again
//! only when something changes. [`controls`] is what the keys and mouse do, without a window;
//! [`script`] reads scripted input into the same inputs; [`app`] is the window itself, and
//! `panels` its egui side panel.

mod app;
pub mod controls;
mod panels;
pub mod script;

use std::path::{Path, PathBuf};

use winit::event_loop::EventLoop;

use crate::figure::FigureError;
use crate::figure::framing::View;
use crate::figure::scene::{Camera, Layer};
use crate::figure::sources::{SourcePaths, Sources};
use crate::io::OutputError;
use crate::render::RenderError;
use script::Step;

/// Why the viewer could not run, or stopped.
#[derive(Debug, thiserror::Error)]
pub enum ViewerError {
    #[error(
        "no display to open a window on: neither DISPLAY (X11) nor WAYLAND_DISPLAY (Wayland) is set\n  \
         hint: run it in a desktop session or over `ssh -X`, or under a virtual X server with \
         `xvfb-run -a axiscal view ...`; `axiscal render` draws the same figure to a PNG without a display"
    )]
    NoDisplay,
    #[error(
        "cannot open the display ({message}; DISPLAY={display:?}, WAYLAND_DISPLAY={wayland:?})\n  hint: check that the \
         display server runs and that you may connect to it; `axiscal render` needs no display"
    )]
    Display {
        message: String,
        display: String,
        wayland: String,
    },
    #[error("{message}")]
    Window { message: String },
    #[error(transparent)]
    Figure(#[from] FigureError),
    #[error(transparent)]
    Render(#[from] RenderError),
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// What the window shows at a moment, for the command that draws the same figure offscreen.
pub struct Shown<'a> {
    pub layers: &'a [Layer],
    pub pose: Option<usize>,
    pub exaggerate: f64,
    pub q_deg: &'a [f64],
    pub camera: &'a Camera,
    pub size: (u32, u32),
    /// Where the screenshot was written.
    pub output: &'a Path,
}

/// What the viewer is asked for.
pub struct ViewOptions {
    pub paths: SourcePaths,
    pub layers: Vec<Layer>,
    pub pose: Option<usize>,
    pub view: View,
    /// A camera given outright, instead of the preset's framing.
    pub camera: Option<Camera>,
    pub fov: f32,
    pub exaggerate: f64,
    /// Joint angles to start at; by default the report's home.
    pub q_deg: Option<Vec<f64>>,
    pub size: (u32, u32),
    /// Draw this many frames, then exit.
    pub frames: Option<u32>,
    /// With `frames`: the last frame, as the window showed it, goes here.
    pub screenshot: Option<PathBuf>,
    /// Scripted input, played one step a frame; the viewer exits after the last.
    pub script: Option<Vec<Step>>,
    /// Start with the side panel shown (P toggles it).
    pub panels: bool,
    pub screenshot_dir: PathBuf,
    /// Replace existing files named by `screenshot` or the script.
    pub force: bool,
    /// The command line that draws what the window shows offscreen, printed beside every
    /// screenshot (the command line knows its own flags; the viewer does not).
    pub render_command: Box<dyn Fn(&Shown) -> String>,
}

/// Fails clearly where no window can be opened.
fn check_display() -> Result<(), ViewerError> {
    let set = |name| std::env::var_os(name).is_some_and(|v| !v.is_empty());
    if !(set("WAYLAND_DISPLAY") || set("WAYLAND_SOCKET") || set("DISPLAY")) {
        return Err(ViewerError::NoDisplay);
    }
    Ok(())
}

/// Opens the window and runs until it is closed (or the frames or script are done).
pub fn run(options: ViewOptions) -> Result<(), ViewerError> {
    // Every input (the files, the joint angles, the pose) is checked before the display: a
    // wrong one is said as such, with or without a display to open.
    let sources = Sources::load(&options.paths)?;
    if let Some(q) = &options.q_deg {
        sources.joint_angles(q)?;
    }
    let mut app = app::App::new(options, sources)?;
    check_display()?;
    let event_loop = EventLoop::new().map_err(|e| ViewerError::Display {
        message: e.to_string(),
        display: std::env::var("DISPLAY").unwrap_or_default(),
        wayland: std::env::var("WAYLAND_DISPLAY").unwrap_or_default(),
    })?;
    event_loop
        .run_app(&mut app)
        .map_err(|e| ViewerError::Window {
            message: format!("the window's event loop failed: {e}"),
        })?;
    app.finish()
}
