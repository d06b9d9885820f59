//! egui run in the window: its input, its passes, and its drawing painted by egui-wgpu on
//! the renderer's device into the window's frame after the scene ([`Overlay`]).

use std::ops::Range;

use winit::window::Window;

use super::content::{PanelView, show};
use crate::render::Renderer;
use crate::render::window::Overlay;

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
