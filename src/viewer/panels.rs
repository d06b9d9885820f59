//! The viewer's panels, in egui: the calibration's numbers (the DH table nominal against
//! calibrated with sigmas, each joint's residuals and rejected poses, the selected joint's
//! axis), the layers, the exaggeration and every joint's angle as controls, and the files'
//! reload state. egui 0.38 is the release on wgpu 30 and winit 0.30, so the panels are drawn
//! by egui-wgpu on the renderer's own device, into the window's frame after the scene
//! ([`Overlay`]); captures of the scene leave them out. [`show`] is the panels' content;
//! [`Panels`] runs egui and paints it.

use std::ops::Range;
use std::time::SystemTime;

use egui::{Color32, RichText, Ui};
use winit::window::Window;

use super::controls::{FileState, HELP, ViewState};
use crate::Choice;
use crate::calibration::report::{DhReport, Report};
use crate::figure::EXAGGERATION;
use crate::figure::scene::Layer;
use crate::figure::sources::Sources;
use crate::figure::style::ALERT;
use crate::render::Renderer;
use crate::render::window::Overlay;

/// How wide the side panel starts, in points.
const PANEL_WIDTH: f32 = 360.0;
/// The narrowest the side panel is dragged to, in points: its sliders stay usable.
const PANEL_MIN_WIDTH: f32 = 240.0;
/// The widest the side panel gets, as a share of the window: the figure keeps the rest (at
/// 1280 x 720, at least 832 pixels), and tables wider than the panel scroll sideways.
const PANEL_MAX_SHARE: f32 = 0.35;

/// Everything the panels show and change.
pub struct PanelView<'a> {
    pub state: &'a mut ViewState,
    pub sources: &'a Sources,
    pub files: &'a FileState,
}

/// A linear RGB style colour as egui's (sRGB) colour.
fn colour(linear: glam::Vec3) -> Color32 {
    egui::Rgba::from_rgb(linear.x, linear.y, linear.z).into()
}

/// The time of day (UTC) of `time`, hh:mm:ss.
fn clock(time: SystemTime) -> String {
    let seconds = time
        .duration_since(SystemTime::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs())
        % 86_400;
    format!(
        "{:02}:{:02}:{:02} UTC",
        seconds / 3600,
        seconds / 60 % 60,
        seconds % 60
    )
}

/// `value` with `decimals`, "-" where there is none.
fn number(value: Option<f64>, decimals: usize) -> String {
    value.map_or_else(|| "-".to_string(), |v| format!("{v:.decimals$}"))
}

/// `value` +- `sigma`, as the report gives them.
fn with_sigma(value: Option<f64>, sigma: Option<f64>, decimals: usize) -> String {
    match (value, sigma) {
        (Some(v), Some(s)) => format!("{v:.decimals$} ±{s:.decimals$}"),
        (v, _) => number(v, decimals),
    }
}

/// The panels' content: the side panel when shown, the help window when asked for, and a
/// failed reload even with the panels hidden. Returns where the side panel is.
pub fn show(ui: &mut Ui, view: &mut PanelView) -> Option<egui::Rect> {
    let ctx = ui.ctx().clone();
    if view.state.help {
        egui::Window::new("Keys")
            .collapsible(false)
            .resizable(false)
            .default_pos([16.0, 16.0])
            .show(&ctx, |ui| {
                for line in HELP {
                    ui.label(*line);
                }
            });
    }
    if !view.state.panels {
        if let Some(error) = &view.files.error {
            egui::Window::new("Reload failed")
                .collapsible(false)
                .anchor(egui::Align2::RIGHT_TOP, [-16.0, 16.0])
                .show(&ctx, |ui| reload_error(ui, error));
        }
        return None;
    }
    let widest = (ctx.content_rect().width() * PANEL_MAX_SHARE).max(PANEL_MIN_WIDTH);
    let panel = egui::Panel::right("axiscal panels")
        .resizable(true)
        .default_size(PANEL_WIDTH)
        .size_range(PANEL_MIN_WIDTH..=widest)
        .show(ui, |ui| {
            egui::ScrollArea::both().show(ui, |ui| side_panel(ui, view));
        });
    Some(panel.response.rect)
}

fn reload_error(ui: &mut Ui, error: &str) {
    ui.colored_label(
        colour(ALERT),
        "reload failed (the last good files are shown):",
    );
    ui.colored_label(colour(ALERT), error);
}

fn side_panel(ui: &mut Ui, view: &mut PanelView) {
    let sources = view.sources;
    let report = sources.report.as_ref();
    ui.heading(match (&sources.report_path, report) {
        (Some(path), Some(report)) => format!(
            "{} ({})",
            path.file_name().map_or_else(
                || path.display().to_string(),
                |n| n.to_string_lossy().into_owned()
            ),
            report.method
        ),
        _ => format!("{} (no report)", sources.model.urdf.name),
    });
    egui::CollapsingHeader::new("Files")
        .default_open(true)
        .show(ui, |ui| files(ui, sources, view.files));
    egui::CollapsingHeader::new("View")
        .default_open(true)
        .show(ui, |ui| layers_and_exaggeration(ui, view.state));
    egui::CollapsingHeader::new("Joints")
        .default_open(true)
        .show(ui, |ui| joints(ui, view.state, sources));
    if let Some(report) = report {
        let joint = view.state.joint as u32 + 1;
        egui::CollapsingHeader::new(format!("Selected joint J{joint}"))
            .default_open(true)
            .show(ui, |ui| selected_joint(ui, report, joint));
        egui::CollapsingHeader::new("DH table: nominal and calibrated (±1 sigma)")
            .default_open(true)
            .show(ui, |ui| dh_table(ui, report, joint));
        egui::CollapsingHeader::new("Residuals per joint")
            .default_open(true)
            .show(ui, |ui| residuals(ui, report, view.state));
    }
}

fn files(ui: &mut Ui, sources: &Sources, files: &FileState) {
    let mut row = |what: &str, path: Option<&std::path::Path>| {
        ui.label(format!(
            "{what}: {}",
            path.map_or_else(|| "-".to_string(), |p| p.display().to_string())
        ));
    };
    row("report", sources.report_path.as_deref());
    row("measurements", sources.measurements_path.as_deref());
    row("validation", sources.validation_path.as_deref());
    if sources.model.source.is_file() {
        row("model", Some(&sources.model.source));
    } else {
        ui.label(format!("model: {} (bundled)", sources.model.urdf.name));
    }
    ui.label(format!(
        "loaded at {}{}; watched twice a second",
        clock(files.loaded_at),
        match files.reloads {
            0 => String::new(),
            1 => ", reloaded once".to_string(),
            n => format!(", reloaded {n} times"),
        }
    ));
    if let Some(error) = &files.error {
        reload_error(ui, error);
    }
}

fn layers_and_exaggeration(ui: &mut Ui, state: &mut ViewState) {
    egui::Grid::new("layers").num_columns(2).show(ui, |ui| {
        for (i, layer) in Layer::ALL.into_iter().enumerate() {
            let mut shown = state.layers.contains(&layer);
            if ui
                .checkbox(&mut shown, layer.name())
                .on_hover_text(layer.description())
                .changed()
            {
                if shown {
                    state.layers.push(layer);
                } else {
                    state.layers.retain(|l| *l != layer);
                }
            }
            if i % 2 == 1 {
                ui.end_row();
            }
        }
    });
    ui.horizontal(|ui| {
        ui.label("deviations x");
        ui.add(
            egui::Slider::new(
                &mut state.exaggerate,
                *EXAGGERATION.start()..=*EXAGGERATION.end(),
            )
            .logarithmic(true),
        );
    });
    ui.label(match state.pose {
        Some(p) => format!("markers of pose {p} only (. and , step)"),
        None => "markers of all poses (. and , step through them)".to_string(),
    });
}

fn joints(ui: &mut Ui, state: &mut ViewState, sources: &Sources) {
    let names = sources.model.chain.joints();
    egui::Grid::new("joints").num_columns(2).show(ui, |ui| {
        for (i, q) in state.q_deg.iter_mut().enumerate() {
            let name = names.get(i).map_or("", |j| j.name.as_str());
            if ui
                .selectable_label(state.joint == i, format!("J{}", i + 1))
                .on_hover_text(name)
                .clicked()
            {
                state.joint = i;
            }
            ui.add(egui::Slider::new(q, -180.0..=180.0).suffix(" deg"));
            ui.end_row();
        }
    });
    if ui
        .add_enabled(
            state.q_deg != state.home_deg,
            egui::Button::new("back to the measured pose"),
        )
        .clicked()
    {
        state.q_deg = state.home_deg.clone();
    }
}

fn selected_joint(ui: &mut Ui, report: &Report, joint: u32) {
    if let Some(failed) = report.failed_joints.iter().find(|f| f.joint == joint) {
        ui.colored_label(colour(ALERT), format!("not calibrated: {}", failed.reason));
        ui.label(failed.hint.as_str());
        rejected(ui, &failed.rejected_poses);
        return;
    }
    let Some(axis) = report.axes.iter().find(|a| a.joint == joint) else {
        ui.label("not measured");
        return;
    };
    let [dx, dy, dz] = axis.direction;
    let [px, py, pz] = axis.point;
    ui.label(format!(
        "direction ({dx:.5}, {dy:.5}, {dz:.5}){}",
        axis.direction_std_deg
            .map_or_else(String::new, |s| format!(" ±{s:.4} deg"))
    ));
    ui.label(format!(
        "point ({px:.2}, {py:.2}, {pz:.2}) mm{}",
        axis.point_std_mm
            .map_or_else(String::new, |s| format!(" ±{s:.3} mm"))
    ));
    ui.label(format!(
        "noise sigma {} mm{}; {} outliers",
        number(axis.sigma_mm, 3),
        if axis.sigma_estimated == Some(true) {
            " (estimated)"
        } else {
            ""
        },
        axis.outliers.len()
    ));
    egui::Grid::new("poses").striped(true).show(ui, |ui| {
        for title in ["pose", "angle deg", "polar error", "RMS mm", "markers"] {
            ui.strong(title);
        }
        ui.end_row();
        for pose in &axis.poses {
            ui.label(pose.pose.to_string());
            ui.label(format!("{:.3}", pose.angle_deg));
            ui.label(number(pose.polar_error, 5));
            ui.label(format!("{:.3}", pose.rms_residual_mm));
            ui.label(pose.markers.to_string());
            ui.end_row();
        }
    });
    rejected(ui, &axis.rejected_poses);
}

fn rejected(ui: &mut Ui, poses: &[crate::calibration::report::RejectedReport]) {
    if poses.is_empty() {
        ui.label("no pose rejected");
    }
    for pose in poses {
        ui.colored_label(
            colour(ALERT),
            format!("pose {} rejected: {}", pose.pose, pose.reason),
        );
    }
}

fn dh_table(ui: &mut Ui, report: &Report, selected: u32) {
    let nominal = report.nominal.as_ref().map_or(&[][..], |n| &n.dh[..]);
    egui::Grid::new("dh").striped(true).show(ui, |ui| {
        for title in ["", "a mm", "b mm", "alpha deg", "theta deg"] {
            ui.strong(title);
        }
        ui.end_row();
        let row = |ui: &mut Ui, label: RichText, dh: &DhReport, sigmas: bool| {
            ui.label(label);
            let s = |sigma: Option<f64>| sigma.filter(|_| sigmas);
            ui.label(with_sigma(dh.a_mm, s(dh.a_std_mm), 2));
            ui.label(with_sigma(dh.b_mm, s(dh.b_std_mm), 2));
            ui.label(with_sigma(dh.alpha_deg, s(dh.alpha_std_deg), 3));
            ui.label(with_sigma(dh.theta_deg, s(dh.theta_std_deg), 3));
            ui.end_row();
        };
        for dh in &report.dh {
            let name = RichText::new(format!("J{}", dh.joint));
            let name = if dh.joint == selected {
                name.strong()
            } else {
                name
            };
            if let Some(n) = nominal.iter().find(|n| n.joint == dh.joint) {
                row(ui, name.clone().weak(), n, false);
                row(ui, RichText::new("  calibrated"), dh, true);
            } else {
                row(ui, name, dh, true);
            }
        }
    });
    if nominal.is_empty() {
        ui.label("no nominal table: the report was solved without --model");
    }
}

fn residuals(ui: &mut Ui, report: &Report, state: &mut ViewState) {
    egui::Grid::new("residuals").striped(true).show(ui, |ui| {
        for title in ["joint", "poses", "rejected", "worst RMS mm", "outliers"] {
            ui.strong(title);
        }
        ui.end_row();
        for axis in &report.axes {
            let index = (axis.joint as usize).checked_sub(1);
            if ui
                .selectable_label(index == Some(state.joint), format!("J{}", axis.joint))
                .clicked()
            {
                state.select(axis.joint);
            }
            ui.label(axis.poses.len().to_string());
            ui.label(axis.rejected_poses.len().to_string());
            let worst = axis
                .poses
                .iter()
                .map(|p| p.rms_residual_mm)
                .fold(0.0, f64::max);
            ui.label(format!("{worst:.3}"));
            ui.label(axis.outliers.len().to_string());
            ui.end_row();
        }
        for failed in &report.failed_joints {
            ui.label(format!("J{}", failed.joint));
            ui.colored_label(colour(ALERT), "failed");
            ui.label(failed.rejected_poses.len().to_string());
            ui.end_row();
        }
    });
}

/// The panels' last pass, tessellated: drawn into every frame until a pass changes it.
struct Drawing {
    primitives: Vec<egui::ClippedPrimitive>,
    /// Texture changes not yet applied: those of every pass since the drawing was last
    /// uploaded (a pass whose drawing was never painted, the panels hidden, still counts).
    textures: egui::TexturesDelta,
    pixels_per_point: f32,
    /// Whether its textures and buffers are on the GPU.
    uploaded: bool,
    /// The primitives clipped to some columns of the window, and those columns.
    clipped: Option<(Range<u32>, Vec<egui::ClippedPrimitive>)>,
}

impl Drop for Drawing {
    /// A drawing is dropped uploaded (its texture changes applied) or with the window; egui
    /// asserts, in debug builds, that no texture change is dropped unseen.
    fn drop(&mut self) {
        self.textures.clear();
    }
}

/// egui's context, its window input, and its painter on the renderer's device.
pub struct Panels {
    ctx: egui::Context,
    input: egui_winit::State,
    painter: egui_wgpu::Renderer,
    drawing: Option<Drawing>,
    /// Counts the drawings: a pass that tessellates to the same primitives keeps the number,
    /// so that the window goes on copying in the drawing it kept (see [`Overlay::version`]).
    version: u64,
    /// The leftmost window column the drawing can touch, in pixels.
    left_edge: Option<u32>,
    /// Where the side panel was in the last pass, in points (None while hidden).
    side_panel: Option<egui::Rect>,
    /// The last pass asked for another at once (an animation, a layout settling).
    again: bool,
    /// The screen of the last pass, in points.
    screen: Option<egui::Rect>,
    /// How many drawings were uploaded: at most one a pass.
    uploads: u32,
}

/// The leftmost window column, in pixels, that `primitives` can touch: the left of their
/// vertices or cleared rectangles, within their clip rectangles (None when there is nothing
/// to draw; a paint callback may draw anywhere).
fn left_edge(primitives: &[egui::ClippedPrimitive], pixels_per_point: f32) -> Option<u32> {
    primitives
        .iter()
        .filter_map(|clipped| {
            let left = match &clipped.primitive {
                egui::epaint::Primitive::Mesh(mesh) if mesh.indices.is_empty() => return None,
                egui::epaint::Primitive::Mesh(mesh) => mesh
                    .vertices
                    .iter()
                    .map(|v| v.pos.x)
                    .fold(f32::INFINITY, f32::min),
                egui::epaint::Primitive::Clear(rect) => rect.min.x,
                egui::epaint::Primitive::Callback(_) => f32::NEG_INFINITY,
            };
            Some(left.max(clipped.clip_rect.min.x))
        })
        .reduce(f32::min)
        .map(|left| (left * pixels_per_point).floor().max(0.0) as u32)
}

/// `primitives` clipped to the window's `columns` (pixels), in the same order and with the
/// same meshes where they reach into them, so that they draw from the buffers uploaded for
/// `primitives`; a mesh that does not reach into them is left empty, and a primitive drawn
/// nowhere is clipped to nothing (the painter skips it). egui-wgpu rounds clip rectangles to
/// pixels, so this draws exactly the pixels in `columns` of what `primitives` draw.
fn clipped_to_columns(
    primitives: &[egui::ClippedPrimitive],
    columns: &Range<u32>,
    pixels_per_point: f32,
) -> Vec<egui::ClippedPrimitive> {
    let band = egui::Rect::from_x_y_ranges(
        columns.start as f32 / pixels_per_point..=columns.end as f32 / pixels_per_point,
        egui::Rangef::EVERYTHING,
    );
    primitives
        .iter()
        .map(|clipped| {
            let clip_rect = clipped.clip_rect.intersect(band);
            let pixels = |x: f32| (x * pixels_per_point).round();
            let reaches = pixels(clip_rect.min.x) < pixels(clip_rect.max.x)
                && left_edge(std::slice::from_ref(clipped), pixels_per_point)
                    .is_some_and(|left| left < columns.end);
            let primitive = match &clipped.primitive {
                egui::epaint::Primitive::Mesh(_) if !reaches => {
                    egui::epaint::Primitive::Mesh(egui::Mesh::default())
                }
                primitive => primitive.clone(),
            };
            egui::ClippedPrimitive {
                clip_rect: if reaches {
                    clip_rect
                } else {
                    egui::Rect::NOTHING
                },
                primitive,
            }
        })
        .collect()
}

/// Whether two tessellations draw the same.
fn same_primitives(a: &[egui::ClippedPrimitive], b: &[egui::ClippedPrimitive]) -> bool {
    a.len() == b.len()
        && a.iter().zip(b).all(|(a, b)| {
            a.clip_rect == b.clip_rect
                && match (&a.primitive, &b.primitive) {
                    (egui::epaint::Primitive::Mesh(a), egui::epaint::Primitive::Mesh(b)) => a == b,
                    (egui::epaint::Primitive::Clear(a), egui::epaint::Primitive::Clear(b)) => {
                        a == b
                    }
                    _ => false,
                }
        })
}

impl Panels {
    /// Panels for `window`, painted by `renderer` into frames of `format`.
    pub fn new(window: &Window, renderer: &Renderer, format: wgpu::TextureFormat) -> Self {
        let ctx = egui::Context::default();
        // The bundled DejaVu Sans, the figures' font, for all text (egui's own fonts are a
        // feature left out).
        let mut fonts = egui::FontDefinitions::empty();
        fonts.font_data.insert(
            "DejaVu Sans".into(),
            std::sync::Arc::new(egui::FontData::from_static(crate::assets::FONT)),
        );
        for family in [egui::FontFamily::Proportional, egui::FontFamily::Monospace] {
            fonts
                .families
                .insert(family, vec!["DejaVu Sans".to_string()]);
        }
        ctx.set_fonts(fonts);
        ctx.set_theme(egui::Theme::Light);
        let input = egui_winit::State::new(
            ctx.clone(),
            egui::ViewportId::ROOT,
            window,
            Some(window.scale_factor() as f32),
            None,
            Some(renderer.max_side() as usize),
        );
        let painter = egui_wgpu::Renderer::new(
            renderer.device(),
            format,
            egui_wgpu::RendererOptions {
                msaa_samples: 1,
                depth_stencil_format: None,
                dithering: false,
                predictable_texture_filtering: false,
            },
        );
        Panels {
            ctx,
            input,
            painter,
            drawing: None,
            version: 0,
            left_edge: None,
            side_panel: None,
            again: false,
            screen: None,
            uploads: 0,
        }
    }

    /// Passes a window event to egui: whether egui took it (the pointer is over a panel, a
    /// slider is being dragged), and whether the panels must be drawn again for it.
    pub fn on_event(&mut self, window: &Window, event: &winit::event::WindowEvent) -> (bool, bool) {
        let response = self.input.on_window_event(window, event);
        (response.consumed, response.repaint)
    }

    /// Whether pixel (`x`, `y`) of the window is over a panel, as last drawn: a window (the
    /// help, a failed reload) or the side panel with the grab of its resizable edge. The side
    /// panel is painted on egui's background layer, which `layer_id_at` finds everywhere, so
    /// it is known by its rectangle.
    pub fn covers(&self, window: &Window, (x, y): (f64, f64)) -> bool {
        let scale = window.scale_factor();
        self.covers_point(egui::pos2((x / scale) as f32, (y / scale) as f32))
    }

    /// Where the side panel begins, in window pixels, as last drawn (None while hidden): the
    /// figure is framed for and drawn in what lies left of it.
    pub fn side_panel_left(&self, window: &Window) -> Option<u32> {
        let scale = window.scale_factor() as f32;
        self.side_panel
            .map(|panel| (panel.min.x * scale).floor().max(0.0) as u32)
    }

    /// How many drawings of the panels were uploaded to the GPU.
    pub fn uploads(&self) -> u32 {
        self.uploads
    }

    /// [`Panels::covers`], for a point in egui's points.
    fn covers_point(&self, at: egui::Pos2) -> bool {
        let grab = self.ctx.global_style().interaction.resize_grab_radius_side;
        self.ctx
            .layer_id_at(at)
            .is_some_and(|layer| layer.order != egui::Order::Background)
            || self
                .side_panel
                .is_some_and(|panel| panel.expand(grab).contains(at))
    }

    /// egui's input since the last pass, and whether any of it is for the panels (then a pass
    /// is due even where the state did not change).
    ///
    /// A move from the figure to the figure changes nothing in the panels, but egui asks to
    /// be run again after any input: such moves are left out (unless egui holds the pointer,
    /// for a slider dragged out over the figure), or moving the mouse over the figure, or
    /// orbiting with it, would lay the panels out for every frame. A press tells egui where
    /// it is itself.
    pub fn take_input(&mut self, window: &Window) -> (egui::RawInput, bool) {
        let mut input = self.input.take_egui_input(window);
        let held = self.ctx.egui_is_using_pointer()
            || input
                .events
                .iter()
                .any(|e| matches!(e, egui::Event::PointerButton { .. }));
        let mut last = self.ctx.input(|i| i.pointer.latest_pos());
        input.events.retain(|event| {
            let egui::Event::PointerMoved(at) = event else {
                return true;
            };
            let from_figure = last.is_some_and(|p| !self.covers_point(p));
            last = Some(*at);
            held || !from_figure || self.covers_point(*at)
        });
        let theirs = self.again
            || !input.events.is_empty()
            || !input.dropped_files.is_empty()
            || input.screen_rect != self.screen;
        (input, theirs)
    }

    /// Runs one egui pass over `view` with `input` (from [`Panels::take_input`]), to be
    /// painted into the next frames; returns whether egui asks to be run again at once.
    pub fn run(&mut self, window: &Window, input: egui::RawInput, view: &mut PanelView) -> bool {
        self.screen = input.screen_rect;
        let output = self
            .ctx
            .run_ui(input, |ui| self.side_panel = show(ui, view));
        self.input
            .handle_platform_output(window, output.platform_output);
        let primitives = self.ctx.tessellate(output.shapes, output.pixels_per_point);
        let mut drawing = self.drawing.take();
        let unchanged = drawing.as_ref().is_some_and(|d| {
            d.pixels_per_point == output.pixels_per_point
                && output.textures_delta.is_empty()
                && same_primitives(&d.primitives, &primitives)
        });
        if !unchanged {
            // Texture changes of a drawing never uploaded still count.
            let mut textures = drawing
                .as_mut()
                .map(|d| std::mem::take(&mut d.textures))
                .unwrap_or_default();
            textures.append(output.textures_delta);
            self.left_edge = left_edge(&primitives, output.pixels_per_point);
            drawing = Some(Drawing {
                primitives,
                textures,
                pixels_per_point: output.pixels_per_point,
                uploaded: false,
                clipped: None,
            });
            self.version += 1;
        }
        self.drawing = drawing;
        self.again = output
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .is_some_and(|v| v.repaint_delay.is_zero());
        self.again
    }
}

impl Overlay for Panels {
    fn version(&self) -> u64 {
        self.version
    }

    fn left_edge(&self) -> Option<u32> {
        self.left_edge
    }

    fn record(
        &mut self,
        renderer: &Renderer,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        (width, height): (u32, u32),
        columns: Range<u32>,
    ) {
        let Some(drawing) = &mut self.drawing else {
            return;
        };
        let whole = columns.start <= self.left_edge.unwrap_or(0) && columns.end >= width;
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [width, height],
            pixels_per_point: drawing.pixels_per_point,
        };
        let (device, queue) = (renderer.device(), renderer.queue());
        if !drawing.uploaded {
            for (id, deltas) in &drawing.textures.set {
                for delta in deltas {
                    self.painter.update_texture(device, queue, *id, delta);
                }
            }
            // Only paint callbacks record command buffers of their own; the panels have none.
            let callbacks =
                self.painter
                    .update_buffers(device, queue, encoder, &drawing.primitives, &screen);
            if !callbacks.is_empty() {
                queue.submit(callbacks);
            }
            drawing.uploaded = true;
            self.uploads += 1;
        }
        let mut render_pass = encoder
            .begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("panels"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: target,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            })
            .forget_lifetime();
        let primitives = if whole {
            &drawing.primitives
        } else {
            if drawing.clipped.as_ref().is_none_or(|(c, _)| *c != columns) {
                let clipped =
                    clipped_to_columns(&drawing.primitives, &columns, drawing.pixels_per_point);
                drawing.clipped = Some((columns, clipped));
            }
            &drawing.clipped.as_ref().expect("made above").1
        };
        self.painter.render(&mut render_pass, primitives, &screen);
        drop(render_pass);
        // Freed once drawn: the drawing's own primitives do not use them.
        for id in std::mem::take(&mut drawing.textures.free) {
            self.painter.free_texture(&id);
        }
        drawing.textures.set.clear();
    }
}
