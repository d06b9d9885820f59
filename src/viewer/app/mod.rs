//! The window's event loop: the scene, its upload, the camera and the inputs, redrawn only
//! when something changes (an input, a resize, or one of the files on disk). While the camera
//! moves, frames are drawn at one sample per pixel; once it has been still for [`SETTLE`],
//! one more frame is drawn at four, which is `render`'s picture. [`events`] turns winit's
//! events into the viewer's inputs, after the panels have had their say.

mod events;

use std::collections::{HashSet, VecDeque};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant, SystemTime};

use glam::Vec3;
use winit::event_loop::ActiveEventLoop;
use winit::keyboard::ModifiersState;
use winit::window::Window;

use super::controls::{Button, Effect, FileState, Input, PanelPasses, ViewState};
use super::panels::{PanelView, Panels};
use super::script::Step;
use super::{Shown, ViewOptions, ViewerError};
use crate::figure::Warning;
use crate::figure::framing::{View, frame_camera};
use crate::figure::pick::pick;
use crate::figure::scene::{Camera, Scene};
use crate::figure::sources::{Sources, Stamp, stamp};
use crate::io::output::{refuse_overwrite, write_atomic};
use crate::render::window::{Capture, FrameKind, Overlay, Presented, WindowSurface};
use crate::render::{DrawData, Image, Renderer};

/// How often the files are looked at for changes.
const POLL_INTERVAL: Duration = Duration::from_millis(500);

/// How long the camera must have been still before the frame is drawn with 4x MSAA again.
/// While it moves, frames are drawn at 1x: on lavapipe a quarter of the samples to rasterise
/// and no resolve, which is what keeps an orbit smooth.
pub const SETTLE: Duration = Duration::from_millis(150);

/// A mouse press that moves less than this many pixels before its release is a click.
const CLICK_SLOP_PX: f64 = 3.0;

/// The window with its panels, surface and renderer (dropped in this order).
struct Gpu {
    panels: Panels,
    surface: WindowSurface,
    renderer: Renderer,
    window: Arc<Window>,
}

pub(super) struct App {
    options: ViewOptions,
    sources: Sources,
    gpu: Option<Gpu>,
    state: ViewState,
    /// The top-left part of the window the figure is framed for, drawn in and picked from:
    /// the whole window, or what the side panel leaves free.
    figure_size: (u32, u32),
    /// The camera a preset last framed: while the camera is still that, the figure's part of
    /// the window changing (the panel shown, hidden or dragged) frames it again for the new part.
    preset: Option<Camera>,
    /// The whole scene, and what of it is shown, uploaded.
    full: Scene,
    shown: Scene,
    draw: Option<DrawData>,
    /// What the last build of the scene could not draw, and what of it was printed: a
    /// warning about one layer is printed once that layer is shown.
    warnings: Vec<Warning>,
    printed_warnings: HashSet<String>,
    watched: Vec<(PathBuf, Stamp)>,
    next_poll: Instant,
    /// When the files were loaded, how often since, and a reload that failed (shown until the
    /// files are right again).
    files: FileState,
    /// When the panels are laid out again (not for a frame that only moved the camera).
    panel_passes: PanelPasses,
    /// An error that ends the viewer.
    failure: Option<ViewerError>,
    cursor: Option<(f64, f64)>,
    held: Option<Button>,
    /// How far the mouse has moved since the left button went down, in pixels: a click when
    /// it is released within [`CLICK_SLOP_PX`].
    pressed_travel: Option<f64>,
    /// When the camera last moved, until the still frame after it is drawn.
    moved_at: Option<Instant>,
    /// The next frame goes to this file as the window shows it, panels included (shift+S).
    window_capture: Option<PathBuf>,
    modifiers: ModifiersState,
    steps: VecDeque<Step>,
    waiting: u32,
    frames_drawn: u32,
    /// When each frame was done, and whether it was drawn at 4x MSAA (still) or 1x (moving).
    frame_ends: Vec<(Instant, bool)>,
    title: String,
}

impl App {
    /// The viewer's state for `options`, its scene built; a `--pose` the measurements do not
    /// have is refused, as `render` refuses it. Needs no display: every input is checked
    /// before one is opened.
    pub(super) fn new(options: ViewOptions, sources: Sources) -> Result<Self, ViewerError> {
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
            panels: options.panels,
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
            figure_size: options.size,
            preset: None,
            options,
            sources,
            gpu: None,
            state,
            full: Scene::default(),
            shown: Scene::default(),
            draw: None,
            warnings: Vec::new(),
            printed_warnings: HashSet::new(),
            next_poll: Instant::now() + POLL_INTERVAL,
            files: FileState {
                loaded_at: SystemTime::now(),
                reloads: 0,
                error: None,
            },
            panel_passes: PanelPasses::default(),
            failure: None,
            cursor: None,
            held: None,
            pressed_travel: None,
            moved_at: None,
            window_capture: None,
            modifiers: ModifiersState::default(),
            steps,
            waiting: 0,
            frames_drawn: 0,
            frame_ends: Vec::new(),
            title: String::new(),
        };
        app.rebuild();
        if let Some(pose) = app.options.pose {
            app.full.check_pose(pose)?;
        }
        match app.options.camera {
            Some(camera) => app.state.camera = camera,
            None => app.frame(app.options.view),
        }
        Ok(app)
    }

    /// Whether frames follow each other without input (tests, timing).
    fn automated(&self) -> bool {
        self.options.frames.is_some() || self.options.script.is_some()
    }

    /// Points the camera by the preset `view` at what is shown, for the figure's part of the
    /// window.
    fn frame(&mut self, view: View) {
        let (w, h) = self.figure_size;
        let camera = frame_camera(
            &self.shown,
            view,
            &self.state.layers,
            self.state.camera.fov_y_deg,
            w as f32 / h.max(1) as f32,
        );
        self.state.camera = camera;
        self.preset = Some(camera);
    }

    /// Follows the figure's part of the window to what the side panel (as this frame's pass
    /// laid it out) leaves free, or to the whole window without it; a camera still as its
    /// preset framed it is framed again for the new part.
    fn update_figure_size(&mut self) {
        let Some(gpu) = &self.gpu else {
            return;
        };
        let (w, h) = self.state.size;
        let left = self
            .state
            .panels
            .then(|| gpu.panels.side_panel_left(&gpu.window))
            .flatten();
        let figure = (left.map_or(w, |left| left.clamp(1, w)), h);
        if figure == self.figure_size {
            return;
        }
        self.figure_size = figure;
        if self.preset == Some(self.state.camera) {
            self.frame(self.options.view);
        }
    }

    /// Builds the scene again from the sources (new joint angles, exaggeration or files).
    fn rebuild(&mut self) {
        let (scene, warnings) = self.sources.scene(&self.state.q_deg, self.state.exaggerate);
        self.warnings = warnings;
        self.full = scene;
        self.state.poses = self.full.poses();
        if self.state.pose.is_some_and(|p| p >= self.state.poses) {
            self.state.pose = None;
        }
        self.refilter();
    }

    /// Filters the scene to the shown layers and pose, and uploads it. Prints, once each, the
    /// warnings of what is shown.
    fn refilter(&mut self) {
        for warning in &self.warnings {
            let shown = warning
                .layer()
                .is_none_or(|layer| self.state.layers.contains(&layer));
            if shown && self.printed_warnings.insert(warning.to_string()) {
                eprintln!("warning: {warning}");
            }
        }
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
        let camera = self.state.camera;
        let effect = self.state.apply(input);
        self.follow(effect, event_loop);
        if self.state.camera != camera {
            self.moved_at = Some(Instant::now());
        }
    }

    /// Whether the camera moved within the last [`SETTLE`]: frames are drawn at 1x MSAA.
    fn moving(&self) -> bool {
        self.moved_at.is_some_and(|t| t.elapsed() < SETTLE)
    }

    /// When the still frame is due, if the camera has moved since the last one.
    pub(super) fn still_frame_due(&self) -> Option<Instant> {
        self.moved_at.map(|t| t + SETTLE)
    }

    /// Whether egui runs: for the side panel, the help, or a failed reload.
    fn panels_active(&self) -> bool {
        self.state.panels || self.state.help || self.files.error.is_some()
    }

    /// Runs the panels (when shown) over the state, where it or their input changed since
    /// their last pass; what they changed is drawn in this frame, and the next frame runs them
    /// again for it (what a pass drew before a change shows the state before it).
    fn run_panels(&mut self) {
        if !self.panels_active() {
            return;
        }
        let Some(gpu) = &mut self.gpu else {
            return;
        };
        let (input, theirs) = gpu.panels.take_input(&gpu.window);
        if !self.panel_passes.due(&self.state, &self.files, theirs) {
            return;
        }
        let before = self.state.clone();
        let again = gpu.panels.run(
            &gpu.window,
            input,
            &mut PanelView {
                state: &mut self.state,
                sources: &self.sources,
                files: &self.files,
            },
        );
        self.panel_passes.ran(&before, &self.files);
        if again || self.state != before {
            gpu.window.request_redraw();
        }
        if self.state.q_deg != before.q_deg || self.state.exaggerate != before.exaggerate {
            self.rebuild();
        } else if self.state.layers != before.layers {
            self.refilter();
        } else if self.state != before {
            self.update_title();
        }
    }

    fn follow(&mut self, effect: Effect, event_loop: &ActiveEventLoop) {
        match effect {
            Effect::None => return,
            Effect::Redraw => self.update_title(),
            Effect::Refilter => self.refilter(),
            Effect::Rebuild => self.rebuild(),
            Effect::Frame(view) => {
                self.options.view = view;
                self.frame(view);
            }
            Effect::Screenshot => {
                if let Err(e) = self.numbered_screenshot() {
                    eprintln!("error: {e}");
                }
                return;
            }
            Effect::WindowScreenshot => {
                self.window_capture = Some(self.next_numbered_path());
            }
            Effect::Pick { x, y } => {
                match pick(&self.shown, &self.state.camera, self.figure_size, (x, y)) {
                    Some(joint) => {
                        println!("picked J{joint} at ({x}, {y})");
                        self.state.select(joint);
                        self.update_title();
                    }
                    None => {
                        println!("picked nothing at ({x}, {y})");
                        return;
                    }
                }
            }
            Effect::Quit => {
                event_loop.exit();
                return;
            }
        }
        self.request_redraw();
    }

    /// The screenshot key: the PNG `axiscal render` writes for this camera and the figure's
    /// part of the window, under the next free number in the screenshot folder.
    fn numbered_screenshot(&self) -> Result<(), ViewerError> {
        let Some(gpu) = &self.gpu else {
            return Ok(());
        };
        let (w, h) = self.figure_size;
        let image = gpu.renderer.render(&self.shown, &self.state.camera, w, h)?;
        let path = self.next_numbered_path();
        write_atomic(&path, &image.to_png()?, false)?;
        self.announce(&path, (w, h));
        Ok(())
    }

    /// The next free `axiscal-view-NNN.png` in the screenshot folder.
    fn next_numbered_path(&self) -> PathBuf {
        let dir = &self.options.screenshot_dir;
        (1..)
            .map(|n| dir.join(format!("axiscal-view-{n:03}.png")))
            .find(|p| !p.exists())
            .expect("some number is free")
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

    /// Looks at the files; reloads everything when one changed.
    fn poll_files(&mut self) {
        let now = Instant::now();
        if now < self.next_poll {
            return;
        }
        self.next_poll = now + POLL_INTERVAL;
        let mut changed = self.files.error.is_some();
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
                let was_failing = self.files.error.take().is_some();
                self.files.reloads += 1;
                self.files.loaded_at = SystemTime::now();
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
                if self.files.error.as_ref() != Some(&text) {
                    eprintln!("reload failed, showing the last good files: {text}");
                    self.files.error = Some(text);
                } else {
                    return;
                }
            }
        }
        self.request_redraw();
    }

    /// Plays the script's next step; returns a path when this frame is to be captured. A
    /// screenshot waits for the still frame: while the camera moves it stays the next step.
    fn play_step(&mut self, event_loop: &ActiveEventLoop) -> Option<(PathBuf, Capture)> {
        if self.waiting > 0 {
            self.waiting -= 1;
            return None;
        }
        let step = self.steps.pop_front()?;
        let capture = match step {
            Step::Input(input) => {
                self.handle(input, event_loop);
                return None;
            }
            Step::Wait(frames) => {
                self.waiting = frames;
                return None;
            }
            Step::Screenshot(ref path) => (path.clone(), Capture::Scene),
            Step::ScreenshotWithPanels(ref path) => (path.clone(), Capture::Window),
        };
        if self.moving() {
            self.steps.push_front(step);
            return None;
        }
        Some(capture)
    }

    fn redraw(&mut self, event_loop: &ActiveEventLoop) -> Result<(), ViewerError> {
        let mut capture = None;
        if self.options.script.is_some() {
            capture = self.play_step(event_loop);
        }
        let last_frame = self.options.frames == Some(self.frames_drawn + 1);
        if last_frame {
            capture = self.options.screenshot.clone().map(|p| (p, Capture::Scene));
        }
        let numbered = capture.is_none() && self.window_capture.is_some();
        if numbered {
            capture = self.window_capture.take().map(|p| (p, Capture::Window));
        }
        // The panels first: what they change (a slider, a checkbox) is in this very frame.
        self.run_panels();
        self.update_figure_size();
        let multisampled = !self.moving();
        let overlay_on = self.panels_active();
        let Some(gpu) = &mut self.gpu else {
            return Ok(());
        };
        let Some(draw) = &self.draw else {
            return Ok(());
        };
        if let Some((path, _)) = &capture {
            refuse_overwrite([path.as_path()], self.options.force && !numbered)?;
        }
        let overlay: Option<&mut dyn Overlay> = if overlay_on {
            Some(&mut gpu.panels)
        } else {
            None
        };
        let presented = gpu.surface.present(
            &gpu.renderer,
            draw,
            &self.shown,
            &self.state.camera,
            overlay,
            FrameKind {
                multisampled,
                capture: capture.as_ref().map(|(_, kind)| *kind),
                figure: self.figure_size,
            },
        )?;
        let Presented::Shown(image) = presented else {
            // Nothing reached the window: a screenshot waits for the next frame.
            match capture {
                Some((path, _)) if numbered => self.window_capture = Some(path),
                Some((path, kind)) if !last_frame => self.steps.push_front(match kind {
                    Capture::Scene => Step::Screenshot(path),
                    Capture::Window => Step::ScreenshotWithPanels(path),
                }),
                _ => {}
            }
            if self.automated() {
                self.request_redraw();
            }
            return Ok(());
        };
        self.frames_drawn += 1;
        self.frame_ends.push((Instant::now(), multisampled));
        if multisampled {
            self.moved_at = None;
        }
        if let Some((path, _)) = capture {
            let size = self.figure_size;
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
            write_atomic(&path, &image.to_png()?, self.options.force && !numbered)?;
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
        let moving = self.frame_ends.iter().filter(|(_, still)| !still).count();
        if !self.automated() {
            // Frames come on demand here: their count shows what drew, a rate would not.
            println!("drew {} frames", self.frames_drawn);
        } else if self.frame_ends.len() >= 2 {
            // From the end of the first frame: device start and first-use costs are not frames.
            let mut gaps: Vec<f64> = self
                .frame_ends
                .windows(2)
                .map(|w| (w[1].0 - w[0].0).as_secs_f64() * 1e3)
                .collect();
            let total: f64 = gaps.iter().sum();
            gaps.sort_by(f64::total_cmp);
            let (w, h) = self.state.size;
            let median = gaps[gaps.len() / 2];
            println!(
                "drew {} frames at {w} x {h}: {:.1} frames per second after the first (median frame {median:.1} ms, \
                 {:.1} frames per second; slowest {:.1} ms)",
                self.frames_drawn,
                gaps.len() as f64 / total * 1e3,
                1e3 / median,
                gaps[gaps.len() - 1],
            );
        }
        println!(
            "{moving} frames at 1x MSAA while the camera moved, {} still at 4x",
            self.frame_ends.len() - moving
        );
        // Frames that only moved the camera add to neither.
        println!(
            "the panels were laid out {} times and uploaded {} times",
            self.panel_passes.count(),
            self.gpu.as_ref().map_or(0, |gpu| gpu.panels.uploads())
        );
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
        // Mesa's device-select layer is kept quiet for this instance too: the binary applies
        // `render::quiet_device_select` before any thread starts.
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_with_display_handle_from_env(
                Box::new(event_loop.owned_display_handle()),
            ));
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| ViewerError::Window {
                message: format!("cannot draw into the window (no Vulkan surface for it): {e}"),
            })?;
        let renderer = Renderer::for_surface(&instance, &surface)?;
        let size = window.inner_size();
        let surface = WindowSurface::new(&renderer, surface, size.width, size.height)?;
        let panels = Panels::new(&window, &renderer, surface.format());
        self.state.size = surface.size();
        println!(
            "{} x {} window on {}, {:?} presentation; press H for the keys",
            self.state.size.0,
            self.state.size.1,
            renderer.adapter(),
            surface.present_mode()
        );
        self.gpu = Some(Gpu {
            panels,
            surface,
            renderer,
            window,
        });
        self.refilter();
        // One pass of the panels lays them out, so that the figure has its part of the window
        // (and its camera its framing) before the first frame or scripted click.
        self.run_panels();
        self.update_figure_size();
        self.request_redraw();
        Ok(())
    }
}
