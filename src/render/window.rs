//! Drawing into a window: a wgpu surface configured for the window's size, with its own
//! multisampled targets, resolved straight into the surface texture. Frames are the same
//! [`Renderer::draw`] as offscreen images, so a window shows what `axiscal render` writes.

use super::targets::{multisampled_views, read_back, readback_buffer};
use super::{DrawData, FrameTarget, Image, RenderError, Renderer};
use crate::figure::overlay::PanelLine;
use crate::figure::scene::{Camera, Scene};

fn surface_error(message: &str) -> RenderError {
    RenderError::Surface {
        message: message.to_string(),
    }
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
    msaa: wgpu::TextureView,
    depth: wgpu::TextureView,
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
        let mut usage = wgpu::TextureUsages::RENDER_ATTACHMENT;
        if copyable {
            usage |= wgpu::TextureUsages::COPY_SRC;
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
        let (msaa, depth) =
            multisampled_views(renderer.device(), view_format, config.width, config.height);
        Ok(WindowSurface {
            surface,
            config,
            view_format,
            copyable,
            msaa,
            depth,
        })
    }

    /// How frames reach the screen, e.g. "Mailbox".
    pub fn present_mode(&self) -> wgpu::PresentMode {
        self.config.present_mode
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
        (self.msaa, self.depth) = multisampled_views(
            renderer.device(),
            self.view_format,
            self.config.width,
            self.config.height,
        );
    }

    /// Draws and presents one frame. With `capture`, also returns the frame as it was sent to
    /// the window (where the surface can be read back).
    pub fn present(
        &mut self,
        renderer: &Renderer,
        data: &DrawData,
        scene: &Scene,
        camera: &Camera,
        panel: &[PanelLine],
        capture: bool,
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
        let mut encoder = renderer
            .device()
            .create_command_encoder(&Default::default());
        renderer.draw(
            &mut encoder,
            data,
            scene,
            camera,
            panel,
            &FrameTarget {
                format: self.view_format,
                width,
                height,
                msaa: &self.msaa,
                depth: &self.depth,
                resolve: &view,
            },
        )?;
        let image = if capture && self.copyable {
            let readback = readback_buffer(renderer.device(), width, height);
            Some(read_back(
                renderer.device(),
                renderer.queue(),
                encoder,
                &frame.texture,
                &readback,
            )?)
        } else {
            renderer.queue().submit([encoder.finish()]);
            None
        };
        renderer.queue().present(frame);
        Ok(Presented::Shown(image))
    }
}
