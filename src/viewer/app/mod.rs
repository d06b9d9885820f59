//! The window's event loop: the scene, its upload, the camera and the inputs, redrawn only
//! when something changes (an input, a resize, or one of the files on disk). While the camera
//! moves, frames are drawn at one sample per pixel; once it has been still for [`SETTLE`],
//! one more frame is drawn at four, which is `render`'s picture. [`events`] turns winit's
//! events into the viewer's inputs, after the panels have had their say.

mod events;
mod frames;
mod playback;
mod watch;

use std::collections::HashSet;
use std::sync::Arc;
use std::time::{Duration, Instant};

use glam::Vec3;
use winit::event_loop::ActiveEventLoop;
use winit::window::Window;

use super::controls::{Effect, Input, PanelPasses, ViewState};
use super::panels::{PanelView, Panels};
use super::{ViewOptions, ViewerError};
use crate::figure::Warning;
use crate::figure::framing::{View, frame_camera};
use crate::figure::pick::pick;
use crate::figure::scene::{Camera, Scene};
use crate::figure::sources::Sources;
use crate::render::window::WindowSurface;
use crate::render::{DrawData, Renderer};
use events::Pointer;
use frames::FrameStats;
use playback::Playback;
use watch::FileWatch;

/// How long the camera must have been still before the frame is drawn with 4x MSAA again.
/// While it moves, frames are drawn at 1x: on lavapipe a quarter of the samples to rasterise
/// and no resolve, which is what keeps an orbit smooth.
pub const SETTLE: Duration = Duration::from_millis(150);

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
    /// The files shown, looked at for changes.
    watch: FileWatch,
    /// When the panels are laid out again (not for a frame that only moved the camera).
    panel_passes: PanelPasses,
    /// An error that ends the viewer.
    failure: Option<ViewerError>,
    pointer: Pointer,
    /// What the frames drawn since the camera moved were, and how fast they came.
    frames: FrameStats,
    /// Captures to take, and the script's steps still to play.
    playback: Playback,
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
        let playback = Playback {
            steps: options.script.clone().unwrap_or_default().into(),
            ..Playback::default()
        };
        let mut app = App {
            watch: FileWatch::new(&sources),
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
            panel_passes: PanelPasses::default(),
            failure: None,
            pointer: Pointer::default(),
            frames: FrameStats::default(),
            playback,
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
            self.frames.moved_at = Some(Instant::now());
        }
    }

    /// Whether the camera moved within the last [`SETTLE`]: frames are drawn at 1x MSAA.
    fn moving(&self) -> bool {
        self.frames.moved_at.is_some_and(|t| t.elapsed() < SETTLE)
    }

    /// When the still frame is due, if the camera has moved since the last one.
    pub(super) fn still_frame_due(&self) -> Option<Instant> {
        self.frames.moved_at.map(|t| t + SETTLE)
    }

    /// Whether egui runs: for the side panel, the help, or a failed reload.
    fn panels_active(&self) -> bool {
        self.state.panels || self.state.help || self.watch.files.error.is_some()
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
        if !self
            .panel_passes
            .due(&self.state, &self.watch.files, theirs)
        {
            return;
        }
        let before = self.state.clone();
        let again = gpu.panels.run(
            &gpu.window,
            input,
            &mut PanelView {
                state: &mut self.state,
                sources: &self.sources,
                files: &self.watch.files,
            },
        );
        self.panel_passes.ran(&before, &self.watch.files);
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
                self.playback.window_capture = Some(self.next_numbered_path());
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

    fn fail(&mut self, error: ViewerError, event_loop: &ActiveEventLoop) {
        self.failure.get_or_insert(error);
        event_loop.exit();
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
