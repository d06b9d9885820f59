//! The window's event loop: the scene, its upload, the camera and the inputs, redrawn only
//! when something changes (an input, a resize, or one of the files on disk). [`events`]
//! turns winit's events into the viewer's inputs.

mod events;

use std::collections::{HashSet, VecDeque};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use glam::Vec3;
use winit::event_loop::{ActiveEventLoop, OwnedDisplayHandle};
use winit::keyboard::ModifiersState;
use winit::window::Window;

use super::controls::{Button, Effect, HELP, Input, ViewState};
use super::script::Step;
use super::{Shown, ViewOptions, ViewerError};
use crate::figure::framing::{View, frame_camera};
use crate::figure::overlay::PanelLine;
use crate::figure::scene::{Camera, Scene};
use crate::figure::sources::{Sources, Stamp, stamp};
use crate::figure::style::{ALERT, TEXT_INK};
use crate::io::output::{refuse_overwrite, write_atomic};
use crate::render::window::{Presented, WindowSurface};
use crate::render::{DrawData, Image, Renderer};

/// How often the files are looked at for changes.
const POLL_INTERVAL: Duration = Duration::from_millis(500);

/// The window with its surface and renderer (dropped in this order).
struct Gpu {
    surface: WindowSurface,
    renderer: Renderer,
    window: Arc<Window>,
}

pub(super) struct App {
    options: ViewOptions,
    sources: Sources,
    display: OwnedDisplayHandle,
    gpu: Option<Gpu>,
    state: ViewState,
    /// The whole scene, and what of it is shown, uploaded.
    full: Scene,
    shown: Scene,
    draw: Option<DrawData>,
    printed_warnings: HashSet<String>,
    watched: Vec<(PathBuf, Stamp)>,
    next_poll: Instant,
    /// A reload that failed: shown until the files are right again.
    reload_error: Option<String>,
    /// An error that ends the viewer.
    failure: Option<ViewerError>,
    cursor: Option<(f64, f64)>,
    held: Option<Button>,
    modifiers: ModifiersState,
    steps: VecDeque<Step>,
    waiting: u32,
    frames_drawn: u32,
    frame_ends: Vec<Instant>,
    title: String,
}

impl App {
    pub(super) fn new(options: ViewOptions, sources: Sources, display: OwnedDisplayHandle) -> Self {
        let home_deg = sources.home_deg();
        let q_deg = options
            .q_deg
            .as_ref()
            .map_or_else(|| home_deg.clone(), |q| sources.per_joint(q));
        let state = ViewState {
            camera: Camera {
                eye: Vec3::ONE,
                target: Vec3::ZERO,
                fov_y_deg: options.fov,
            },
            size: options.size,
            layers: options.layers.clone(),
            pose: options.pose,
            poses: 0,
            exaggerate: options.exaggerate,
            // Every joint of the model can be turned, measured or not.
            q_deg,
            home_deg,
            joint: 0,
            help: false,
        };
        let steps = options.script.clone().unwrap_or_default().into();
        let mut app = App {
            watched: sources
                .watched()
                .into_iter()
                .map(|p| {
                    let s = stamp(&p);
                    (p, s)
                })
                .collect(),
            options,
            sources,
            display,
            gpu: None,
            state,
            full: Scene::default(),
            shown: Scene::default(),
            draw: None,
            printed_warnings: HashSet::new(),
            next_poll: Instant::now() + POLL_INTERVAL,
            reload_error: None,
            failure: None,
            cursor: None,
            held: None,
            modifiers: ModifiersState::default(),
            steps,
            waiting: 0,
            frames_drawn: 0,
            frame_ends: Vec::new(),
            title: String::new(),
        };
        app.rebuild();
        app.state.camera = match app.options.camera {
            Some(camera) => camera,
            None => app.framed(app.options.view),
        };
        app
    }

    /// Whether frames follow each other without input (tests, timing).
    fn automated(&self) -> bool {
        self.options.frames.is_some() || self.options.script.is_some()
    }

    fn framed(&self, view: View) -> Camera {
        let (w, h) = self.state.size;
        frame_camera(
            &self.shown,
            view,
            &self.state.layers,
            self.state.camera.fov_y_deg,
            w as f32 / h.max(1) as f32,
        )
    }

    /// Builds the scene again from the sources (new joint angles, exaggeration or files).
    fn rebuild(&mut self) {
        let (scene, warnings) = self.sources.scene(&self.state.q_deg, self.state.exaggerate);
        for warning in warnings {
            if self.printed_warnings.insert(warning.to_string()) {
                eprintln!("warning: {warning}");
            }
        }
        self.full = scene;
        self.state.poses = self.full.poses();
        if self.state.pose.is_some_and(|p| p >= self.state.poses) {
            self.state.pose = None;
        }
        self.refilter();
    }

    /// Filters the scene to the shown layers and pose, and uploads it.
    fn refilter(&mut self) {
        let mut shown = self.full.filtered(&self.state.layers);
        if let Some(pose) = self.state.pose {
            shown = shown.only_pose(pose);
        }
        self.shown = shown;
        self.draw = self.gpu.as_ref().map(|g| g.renderer.prepare(&self.shown));
        self.update_title();
    }

    /// Sets the title bar to the report and the state, when that changed (not on every drag).
    fn update_title(&mut self) {
        if let Some(gpu) = &self.gpu {
            let name = self
                .sources
                .report_path
                .as_ref()
                .and_then(|p| p.file_name())
                .map_or(self.sources.model.urdf.name.clone(), |n| {
                    n.to_string_lossy().into_owned()
                });
            let status = self.state.status();
            let title = if status.is_empty() {
                format!("axiscal view: {name}")
            } else {
                format!("axiscal view: {name} ({status})")
            };
            if title != self.title {
                gpu.window.set_title(&title);
                self.title = title;
            }
        }
    }

    fn request_redraw(&self) {
        if let Some(gpu) = &self.gpu {
            gpu.window.request_redraw();
        }
    }

    fn handle(&mut self, input: Input, event_loop: &ActiveEventLoop) {
        let effect = self.state.apply(input);
        self.follow(effect, event_loop);
    }

    fn follow(&mut self, effect: Effect, event_loop: &ActiveEventLoop) {
        match effect {
            Effect::None => return,
            Effect::Redraw => self.update_title(),
            Effect::Refilter => self.refilter(),
            Effect::Rebuild => self.rebuild(),
            Effect::Frame(view) => {
                self.options.view = view;
                self.state.camera = self.framed(view);
            }
            Effect::Screenshot => {
                if let Err(e) = self.numbered_screenshot() {
                    eprintln!("error: {e}");
                }
                return;
            }
            Effect::Quit => {
                event_loop.exit();
                return;
            }
        }
        self.request_redraw();
    }

    /// The screenshot key: the PNG `axiscal render` writes for this camera and window size,
    /// under the next free number in the screenshot folder.
    fn numbered_screenshot(&self) -> Result<(), ViewerError> {
        let Some(gpu) = &self.gpu else {
            return Ok(());
        };
        let (w, h) = gpu.surface.size();
        let image = gpu.renderer.render(&self.shown, &self.state.camera, w, h)?;
        let dir = &self.options.screenshot_dir;
        let path = (1..)
            .map(|n| dir.join(format!("axiscal-view-{n:03}.png")))
            .find(|p| !p.exists())
            .expect("some number is free");
        write_atomic(&path, &image.to_png()?, false)?;
        self.announce(&path, (w, h));
        Ok(())
    }

    fn announce(&self, path: &Path, size: (u32, u32)) {
        println!("screenshot written to {}", path.display());
        let shown = Shown {
            layers: &self.state.layers,
            pose: self.state.pose,
            exaggerate: self.state.exaggerate,
            q_deg: &self.state.q_deg,
            camera: &self.state.camera,
            size,
            output: path,
        };
        println!("the same figure: {}", (self.options.render_command)(&shown));
    }

    /// The panel: the help when asked for, and a failed reload until it is fixed.
    fn panel(&self) -> Vec<PanelLine> {
        let mut lines = Vec::new();
        if self.state.help {
            lines.extend(HELP.iter().map(|text| PanelLine {
                text: text.to_string(),
                colour: TEXT_INK,
            }));
            let status = self.state.status();
            if !status.is_empty() {
                lines.push(PanelLine {
                    text: status,
                    colour: TEXT_INK,
                });
            }
        }
        if let Some(error) = &self.reload_error {
            lines.push(PanelLine {
                text: "reload failed (the last good files are shown):".into(),
                colour: ALERT,
            });
            for text in wrap(error, 80).into_iter().take(6) {
                lines.push(PanelLine {
                    text,
                    colour: ALERT,
                });
            }
        }
        lines
    }

    /// Looks at the files; reloads everything when one changed.
    fn poll_files(&mut self) {
        let now = Instant::now();
        if now < self.next_poll {
            return;
        }
        self.next_poll = now + POLL_INTERVAL;
        let mut changed = self.reload_error.is_some();
        for (path, seen) in &mut self.watched {
            let current = stamp(path);
            if current != *seen {
                *seen = current;
                changed = true;
            }
        }
        if !changed {
            return;
        }
        match Sources::load(&self.options.paths) {
            Ok(sources) => {
                let was_failing = self.reload_error.take().is_some();
                let files = sources.watched();
                self.sources = sources;
                // Newly named files (a report naming other measurements) are watched too.
                for file in files {
                    if !self.watched.iter().any(|(p, _)| *p == file) {
                        let s = stamp(&file);
                        self.watched.push((file, s));
                    }
                }
                // A changed model may have other joints: keep the angles of those it still has.
                self.state.home_deg = self.sources.home_deg();
                self.state.q_deg = self.sources.per_joint(&self.state.q_deg);
                self.state.joint = self
                    .state
                    .joint
                    .min(self.state.q_deg.len().saturating_sub(1));
                self.rebuild();
                println!(
                    "reloaded{}",
                    if was_failing {
                        " (the files are right again)"
                    } else {
                        ""
                    }
                );
            }
            Err(e) => {
                let text = e.to_string();
                if self.reload_error.as_ref() != Some(&text) {
                    eprintln!("reload failed, showing the last good files: {text}");
                    self.reload_error = Some(text);
                } else {
                    return;
                }
            }
        }
        self.request_redraw();
    }

    /// Plays the script's next step; returns a path when this frame is to be captured.
    fn play_step(&mut self, event_loop: &ActiveEventLoop) -> Option<PathBuf> {
        if self.waiting > 0 {
            self.waiting -= 1;
            return None;
        }
        match self.steps.pop_front()? {
            Step::Input(input) => {
                self.handle(input, event_loop);
                None
            }
            Step::Wait(frames) => {
                self.waiting = frames;
                None
            }
            Step::Screenshot(path) => Some(path),
        }
    }

    fn redraw(&mut self, event_loop: &ActiveEventLoop) -> Result<(), ViewerError> {
        let mut capture = None;
        if self.options.script.is_some() {
            capture = self.play_step(event_loop);
        }
        let last_frame = self.options.frames == Some(self.frames_drawn + 1);
        if last_frame {
            capture = self.options.screenshot.clone();
        }
        let panel = self.panel();
        let Some(gpu) = &mut self.gpu else {
            return Ok(());
        };
        let Some(draw) = &self.draw else {
            return Ok(());
        };
        if let Some(path) = &capture {
            refuse_overwrite([path.as_path()], self.options.force)?;
        }
        let presented = gpu.surface.present(
            &gpu.renderer,
            draw,
            &self.shown,
            &self.state.camera,
            &panel,
            capture.is_some(),
        )?;
        let Presented::Shown(image) = presented else {
            // Nothing reached the window: a script's screenshot waits for the next frame.
            if let (Some(path), false) = (capture, last_frame) {
                self.steps.push_front(Step::Screenshot(path));
            }
            if self.automated() {
                self.request_redraw();
            }
            return Ok(());
        };
        self.frames_drawn += 1;
        self.frame_ends.push(Instant::now());
        if let Some(path) = capture {
            let size = gpu.surface.size();
            let image: Image = match image {
                Some(image) => image,
                None => {
                    eprintln!(
                        "warning: this window's surface cannot be read back; the screenshot is drawn offscreen"
                    );
                    gpu.renderer
                        .render(&self.shown, &self.state.camera, size.0, size.1)?
                }
            };
            write_atomic(&path, &image.to_png()?, self.options.force)?;
            self.announce(&path, size);
        }
        let script_done =
            self.options.script.is_some() && self.steps.is_empty() && self.waiting == 0;
        if last_frame || script_done {
            event_loop.exit();
        } else if self.automated() {
            self.request_redraw();
        }
        Ok(())
    }

    fn fail(&mut self, error: ViewerError, event_loop: &ActiveEventLoop) {
        self.failure.get_or_insert(error);
        event_loop.exit();
    }

    /// After the loop: the error that ended it, or the frame rate of an automated run.
    pub(super) fn finish(self) -> Result<(), ViewerError> {
        if let Some(error) = self.failure {
            return Err(error);
        }
        if !self.automated() {
            // Frames come on demand here: their count shows what drew, a rate would not.
            println!("drew {} frames", self.frames_drawn);
        } else if self.frame_ends.len() >= 2 {
            // From the end of the first frame: device start and first-use costs are not frames.
            let mut gaps: Vec<f64> = self
                .frame_ends
                .windows(2)
                .map(|w| (w[1] - w[0]).as_secs_f64() * 1e3)
                .collect();
            let total: f64 = gaps.iter().sum();
            gaps.sort_by(f64::total_cmp);
            let (w, h) = self.state.size;
            println!(
                "drew {} frames at {w} x {h}: {:.1} frames per second after the first (median frame {:.1} ms, \
                 slowest {:.1} ms)",
                self.frames_drawn,
                gaps.len() as f64 / total * 1e3,
                gaps[gaps.len() / 2],
                gaps[gaps.len() - 1],
            );
        }
        Ok(())
    }

    fn open_window(&mut self, event_loop: &ActiveEventLoop) -> Result<(), ViewerError> {
        let (width, height) = self.options.size;
        let window = Arc::new(
            event_loop
                .create_window(
                    Window::default_attributes()
                        .with_title("axiscal view")
                        .with_inner_size(winit::dpi::PhysicalSize::new(width, height)),
                )
                .map_err(|e| ViewerError::Window {
                    message: format!("cannot open a window: {e}"),
                })?,
        );
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_with_display_handle_from_env(
                Box::new(self.display.clone()),
            ));
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| ViewerError::Window {
                message: format!("cannot draw into the window (no Vulkan surface for it): {e}"),
            })?;
        let renderer = Renderer::for_surface(&instance, &surface)?;
        let size = window.inner_size();
        let surface = WindowSurface::new(&renderer, surface, size.width, size.height)?;
        self.state.size = surface.size();
        println!(
            "{} x {} window on {}, {:?} presentation; press H for the keys",
            self.state.size.0,
            self.state.size.1,
            renderer.adapter(),
            surface.present_mode()
        );
        self.gpu = Some(Gpu {
            surface,
            renderer,
            window,
        });
        self.refilter();
        self.request_redraw();
        Ok(())
    }
}

/// `text` broken into lines of at most about `width` characters, at spaces.
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    for paragraph in text.lines() {
        let mut line = String::new();
        for word in paragraph.split_whitespace() {
            if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
                lines.push(std::mem::take(&mut line));
            }
            if !line.is_empty() {
                line.push(' ');
            }
            line.push_str(word);
        }
        lines.push(line);
    }
    lines
}
