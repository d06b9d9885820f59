//! Drawing into a window: a wgpu surface configured for the window's size, with its own
//! targets: multisampled ones resolved straight into the surface texture for still frames,
//! and a single-sampled depth for frames drawn while the camera moves (straight into the
//! surface, a quarter of the rasteriser's work on lavapipe). Frames are the same
//! [`Renderer::draw`] as offscreen images, so a still window shows what `axiscal render`
//! writes. Whatever is drawn over the scene afterwards (the viewer's panels) goes into the
//! same frame through [`Overlay`].

use super::targets::{copy_to_readback, frame_views, map_readback, readback_buffer};
use super::{DrawData, FrameTarget, Image, RenderError, Renderer, SAMPLES};
use crate::figure::scene::{Camera, Scene};

fn surface_error(message: &str) -> RenderError {
    RenderError::Surface {
        message: message.to_string(),
    }
}

/// Drawn over the scene into a window's frame, after it (the viewer's panels).
///
/// The window keeps a copy of the last drawing over the scene's background and, in frames
/// where [`Overlay::version`] stayed the same, copies its columns right of the figure into the
/// frame instead of drawing them again: a memory copy, where drawing them is lavapipe
/// rasterising every glyph of the panels. What the drawing has over the figure is drawn.
pub trait Overlay {
    /// Changes whenever what [`Overlay::record`] draws changes.
    fn version(&self) -> u64;

    /// The leftmost column of the frame the drawing can touch, in pixels (None: it draws
    /// nothing).
    fn left_edge(&self) -> Option<u32>;

    /// Records the drawing's pixels in `columns` into `target` (one sample, its contents
    /// kept, of the frame's format) of `size` pixels.
    fn record(
        &mut self,
        renderer: &Renderer,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        size: (u32, u32),
        columns: std::ops::Range<u32>,
    );
}

/// An overlay's last drawing over the background, the frame's size and format.
struct KeptOverlay {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    /// The overlay's version and the background it was drawn over (None: not yet drawn).
    drawn: Option<(u64, [f32; 4])>,
}

/// The frame an overlay goes into.
struct OverlayTarget<'a> {
    texture: &'a wgpu::Texture,
    view: &'a wgpu::TextureView,
    /// The figure's width: left of it the frame shows the scene, right of it the background.
    figure_width: u32,
    /// The scene's background, linear RGBA.
    background: [f32; 4],
}

/// How a frame is drawn and what of it comes back.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameKind {
    /// At [`SAMPLES`] per pixel (the still frame, `render`'s picture) or at one (while the
    /// camera moves).
    pub multisampled: bool,
    /// Read the frame back: the scene alone, or with the overlay too.
    pub capture: Option<Capture>,
    /// The top-left part of the frame the figure is framed for and drawn in, pixels: the
    /// whole frame, or what the viewer's side panel leaves free (so that nothing of the
    /// figure, its scale bar included, is under the panel).
    pub figure: (u32, u32),
}

/// What a read-back frame holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Capture {
    /// The scene as `render` draws it, without the overlay.
    Scene,
    /// The frame as the window shows it, overlay included.
    Window,
}

/// What became of a frame.
pub enum Presented {
    /// On screen; with its pixels when a capture was asked for and the surface can be read.
    Shown(Option<Image>),
    /// Not drawn: the window is hidden or the compositor is busy. Draw again later.
    Skipped,
}

/// A window's surface and the targets of its size.
pub struct WindowSurface {
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    /// The sRGB format pipelines draw in (the surface's own, or its sRGB view).
    view_format: wgpu::TextureFormat,
    /// Whether frames can be copied out of the surface (for screenshots of the window).
    copyable: bool,
    /// The still frame's multisampled colour and depth.
    msaa: wgpu::TextureView,
    depth: wgpu::TextureView,
    /// The moving frames' depth, one sample, made on the first such frame of this size.
    moving_depth: Option<wgpu::TextureView>,
    /// Whether textures can be copied into the frames (for the kept overlay).
    copy_into: bool,
    /// The overlay as last drawn, for this size; copied into frames while it is unchanged.
    kept_overlay: Option<KeptOverlay>,
}

/// The multisampled colour and depth of a still frame.
fn still_views(
    renderer: &Renderer,
    format: wgpu::TextureFormat,
    width: u32,
    height: u32,
) -> (wgpu::TextureView, wgpu::TextureView) {
    let (msaa, depth) = frame_views(renderer.device(), format, width, height, SAMPLES);
    (
        msaa.expect("several samples have a multisampled colour"),
        depth,
    )
}

impl WindowSurface {
    /// Configures `surface` for `width` x `height` on `renderer`'s device.
    pub fn new(
        renderer: &Renderer,
        surface: wgpu::Surface<'static>,
        width: u32,
        height: u32,
    ) -> Result<Self, RenderError> {
        let caps = renderer.surface_capabilities(&surface);
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .ok_or_else(|| surface_error("it offers no colour format"))?;
        let view_format = format.add_srgb_suffix();
        let copyable = caps.usages.contains(wgpu::TextureUsages::COPY_SRC);
        let copy_into = caps.usages.contains(wgpu::TextureUsages::COPY_DST);
        let mut usage = wgpu::TextureUsages::RENDER_ATTACHMENT;
        if copyable {
            usage |= wgpu::TextureUsages::COPY_SRC;
        }
        if copy_into {
            usage |= wgpu::TextureUsages::COPY_DST;
        }
        // Mailbox where offered: no tearing, and a present never waits on the compositor. With
        // Fifo, a Wayland compositor that stops sending frame callbacks (an idle or locked
        // screen, a hidden window) blocks the present, and with it the whole event loop.
        // Frames are drawn on demand, so nothing is lost by not pacing them to the display.
        let present_mode = if caps.present_modes.contains(&wgpu::PresentMode::Mailbox) {
            wgpu::PresentMode::Mailbox
        } else {
            wgpu::PresentMode::Fifo
        };
        let config = wgpu::SurfaceConfiguration {
            usage,
            format,
            color_space: wgpu::SurfaceColorSpace::Auto,
            width: width.max(1),
            height: height.max(1),
            present_mode,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps
                .alpha_modes
                .first()
                .copied()
                .unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: if view_format == format {
                vec![]
            } else {
                vec![view_format]
            },
        };
        surface.configure(renderer.device(), &config);
        let (msaa, depth) = still_views(renderer, view_format, config.width, config.height);
        Ok(WindowSurface {
            surface,
            config,
            view_format,
            copyable,
            msaa,
            depth,
            moving_depth: None,
            copy_into,
            kept_overlay: None,
        })
    }

    /// How frames reach the screen, e.g. "Mailbox".
    pub fn present_mode(&self) -> wgpu::PresentMode {
        self.config.present_mode
    }

    /// The sRGB format frames are drawn in (what an [`Overlay`] draws into).
    pub fn format(&self) -> wgpu::TextureFormat {
        self.view_format
    }

    pub fn size(&self) -> (u32, u32) {
        (self.config.width, self.config.height)
    }

    /// Follows the window to a new size (a minimised window, 0 x 0, keeps the old one).
    pub fn resize(&mut self, renderer: &Renderer, width: u32, height: u32) {
        if width == 0 || height == 0 || (width, height) == self.size() {
            return;
        }
        let max = renderer.max_side();
        self.config.width = width.min(max);
        self.config.height = height.min(max);
        self.surface.configure(renderer.device(), &self.config);
        (self.msaa, self.depth) = still_views(
            renderer,
            self.view_format,
            self.config.width,
            self.config.height,
        );
        self.moving_depth = None;
        self.kept_overlay = None;
    }

    /// Draws and presents one frame of `kind`, with `overlay` over the frame. With a capture,
    /// also returns the frame as it was sent to the window (where the surface can be read
    /// back): the figure's part alone without the overlay, which is `render`'s picture of that
    /// size, or the whole frame with it.
    pub fn present(
        &mut self,
        renderer: &Renderer,
        data: &DrawData,
        scene: &Scene,
        camera: &Camera,
        overlay: Option<&mut dyn Overlay>,
        kind: FrameKind,
    ) -> Result<Presented, RenderError> {
        let frame = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(frame)
            | wgpu::CurrentSurfaceTexture::Suboptimal(frame) => frame,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(renderer.device(), &self.config);
                match self.surface.get_current_texture() {
                    wgpu::CurrentSurfaceTexture::Success(frame)
                    | wgpu::CurrentSurfaceTexture::Suboptimal(frame) => frame,
                    _ => {
                        return Err(surface_error(
                            "it cannot be drawn on after reconfiguring it",
                        ));
                    }
                }
            }
            // Hidden or busy: nothing to show now; the next change redraws.
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => {
                return Ok(Presented::Skipped);
            }
            wgpu::CurrentSurfaceTexture::Validation => {
                return Err(surface_error(
                    "it refused a frame (a wgpu validation error)",
                ));
            }
        };
        let view = frame.texture.create_view(&wgpu::TextureViewDescriptor {
            format: Some(self.view_format),
            ..Default::default()
        });
        let (width, height) = self.size();
        let figure = (
            kind.figure.0.clamp(1, width),
            kind.figure.1.clamp(1, height),
        );
        let (msaa, depth) = if kind.multisampled {
            (Some(&self.msaa), &self.depth)
        } else {
            let depth = self.moving_depth.get_or_insert_with(|| {
                frame_views(renderer.device(), self.view_format, width, height, 1).1
            });
            (None, &*depth)
        };
        let mut encoder = renderer
            .device()
            .create_command_encoder(&Default::default());
        renderer.draw(
            &mut encoder,
            data,
            scene,
            camera,
            &FrameTarget {
                format: self.view_format,
                width: figure.0,
                height: figure.1,
                msaa,
                depth,
                resolve: &view,
            },
        )?;
        let copied = match kind.capture {
            Some(Capture::Scene) => figure,
            _ => (width, height),
        };
        let readback = (kind.capture.is_some() && self.copyable)
            .then(|| readback_buffer(renderer.device(), copied.0, copied.1));
        // The copy is recorded where the capture asks: before the overlay, or after it.
        let copy = |encoder: &mut wgpu::CommandEncoder, when: Capture| {
            if let (Some(buffer), true) = (&readback, kind.capture == Some(when)) {
                copy_to_readback(encoder, &frame.texture, buffer, copied);
            }
        };
        copy(&mut encoder, Capture::Scene);
        if let Some(overlay) = overlay {
            let target = OverlayTarget {
                texture: &frame.texture,
                view: &view,
                figure_width: figure.0,
                background: scene.background.to_array(),
            };
            self.overlay(renderer, &mut encoder, overlay, &target);
        }
        copy(&mut encoder, Capture::Window);
        renderer.queue().submit([encoder.finish()]);
        let image = readback
            .map(|buffer| map_readback(renderer.device(), &frame.texture, &buffer, copied))
            .transpose()?;
        renderer.queue().present(frame);
        Ok(Presented::Shown(image))
    }

    /// Puts `overlay` over the frame: its kept copy, drawn again first where the overlay
    /// changed, is copied into the columns right of the figure (the pixels are the same as
    /// drawing it there, since the scene leaves those columns its background), and what it
    /// has over the figure is drawn into the frame itself (all of it on a surface that takes
    /// no copies).
    fn overlay(
        &mut self,
        renderer: &Renderer,
        encoder: &mut wgpu::CommandEncoder,
        overlay: &mut dyn Overlay,
        target: &OverlayTarget,
    ) {
        let (width, height) = self.size();
        let Some(left) = overlay.left_edge() else {
            return;
        };
        if !self.copy_into {
            overlay.record(renderer, encoder, target.view, (width, height), 0..width);
            return;
        }
        if left < target.figure_width {
            let columns = left..target.figure_width;
            overlay.record(renderer, encoder, target.view, (width, height), columns);
        }
        let left = left.max(target.figure_width);
        if left >= width {
            return;
        }
        let background = target.background;
        let kept = self.kept_overlay.get_or_insert_with(|| {
            let texture = renderer.device().create_texture(&wgpu::TextureDescriptor {
                label: Some("kept overlay"),
                size: wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: self.config.format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[self.view_format],
            });
            let view = texture.create_view(&wgpu::TextureViewDescriptor {
                format: Some(self.view_format),
                ..Default::default()
            });
            KeptOverlay {
                texture,
                view,
                drawn: None,
            }
        });
        let drawn = Some((overlay.version(), background));
        if kept.drawn != drawn {
            // The background as the scene's pass clears it, then the overlay over it.
            let [r, g, b, a] = background.map(f64::from);
            drop(encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("kept overlay background"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &kept.view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            }));
            overlay.record(renderer, encoder, &kept.view, (width, height), 0..width);
            kept.drawn = drawn;
        }
        let origin = wgpu::Origin3d {
            x: left,
            y: 0,
            z: 0,
        };
        encoder.copy_texture_to_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &kept.texture,
                mip_level: 0,
                origin,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyTextureInfo {
                texture: target.texture,
                mip_level: 0,
                origin,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::Extent3d {
                width: width - left,
                height,
                depth_or_array_layers: 1,
            },
        );
    }
}
