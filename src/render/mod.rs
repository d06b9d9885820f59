//! The renderer: one long-lived wgpu device owning its pipelines, the unit primitives, the
//! glyph atlas and the GPU copies of the user's meshes, drawing a figure's [`Scene`] into an
//! offscreen image or a window (4x MSAA, sRGB; a window 1x while its camera moves). On these
//! machines it runs on Mesa's lavapipe.
//!
//! A frame is two passes, each in its own module: [`mesh_pass`] (the 3D items, opaque then
//! translucent) and
//! [`overlay_pass`] (the figure's 2D layout, which [`crate::figure::overlay`] designs).
//! [`targets`] holds the offscreen images and their readback, [`window`] a window's surface.

pub mod difference;
pub mod glyphs;
pub mod mesh_pass;
pub mod overlay_pass;
pub mod pipelines;
pub mod shapes;
pub mod targets;
pub mod window;

use std::collections::HashMap;
use std::sync::Mutex;

use glam::Vec3;
use wgpu::util::DeviceExt;

use crate::assets::FONT;
use crate::figure::overlay::{OverlayShape, figure_layout};
use crate::figure::scene::{Camera, Layer, Primitive, Scene};
use crate::limits::MAX_IMAGE_PIXELS;
use glyphs::Atlas;
pub use mesh_pass::DrawData;
use mesh_pass::{GpuMesh, MeshCache, MeshPass, frame_uniform, upload_mesh};
use overlay_pass::OverlayPass;
pub use pipelines::{GHOST_SHADER, MESH_SHADER, OVERLAY_SHADER, XRAY_SHADER};
pub use targets::Image;
use targets::{COLOUR_FORMAT, Targets, read_back};

/// Samples per pixel of every figure and of a window's still frame (lavapipe offers 1 or 4).
pub const SAMPLES: u32 = 4;

/// The environment variable a program sets, before any thread starts and before its first
/// Vulkan instance, so that a run where nothing is wrong prints no `error:` line.
///
/// Mesa's device-select layer (an implicit Vulkan layer, on by default) connects to Wayland
/// whenever the instance enables `VK_KHR_wayland_surface`, which wgpu always does, even
/// offscreen. Without an absolute `XDG_RUNTIME_DIR` libwayland then prints
/// `error: XDG_RUNTIME_DIR is invalid or not set in the environment.` (twice a run on lavapipe)
/// and the connection fails anyway. In exactly that case the layer is skipped with
/// `NODEVICE_SELECT=1`: it could not have reached Wayland, and the adapter is still chosen by
/// wgpu. Nothing is changed when the user set `NODEVICE_SELECT` or chose a device through the
/// layer (`MESA_VK_DEVICE_SELECT`). No Vulkan or wgpu setting skips one implicit layer without
/// the environment, hence a variable; `env` reads the environment (a map in tests).
pub fn quiet_device_select(
    env: impl Fn(&str) -> Option<std::ffi::OsString>,
) -> Option<(&'static str, &'static str)> {
    let wayland_reachable =
        env("XDG_RUNTIME_DIR").is_some_and(|dir| std::path::Path::new(&dir).is_absolute());
    let user_chose = env("NODEVICE_SELECT").is_some() || env("MESA_VK_DEVICE_SELECT").is_some();
    (!wayland_reachable && !user_chose).then_some(("NODEVICE_SELECT", "1"))
}

/// Why a frame could not be drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RenderError {
    #[error(
        "no GPU adapter ({message}); axiscal renders through Vulkan, on machines without a GPU through Mesa's \
         lavapipe: install it with `apt-get install mesa-vulkan-drivers libvulkan1`"
    )]
    NoAdapter { message: String },
    #[error("cannot open the GPU device: {message}")]
    NoDevice { message: String },
    #[error("the image size must be 1 to {max} pixels a side, not {width} x {height}")]
    ImageSize { width: u32, height: u32, max: u32 },
    #[error(
        "an image of {width} x {height} is more than the limit of {max_pixels} pixels ({max_mib} MiB of GPU memory for it): render a smaller one"
    )]
    ImageMemory {
        width: u32,
        height: u32,
        max_pixels: u64,
        max_mib: u64,
    },
    #[error("the GPU could not allocate a {width} x {height} image: {message}")]
    Allocation {
        width: u32,
        height: u32,
        message: String,
    },
    #[error("an earlier frame failed midway on this renderer")]
    Poisoned,
    #[error("{message}")]
    Frame { message: String },
    #[error("the window's surface: {message}")]
    Surface { message: String },
    #[error("cannot encode the PNG: {message}")]
    Encode { message: String },
    #[error("the bundled font does not load")]
    Font,
    /// An image file that cannot be read (missing, too large, not a file).
    #[error(transparent)]
    Input(#[from] crate::io::InputError),
    #[error("{}: cannot read the image: {message}", path.display())]
    Image {
        path: std::path::PathBuf,
        message: String,
    },
    #[error(
        "the images differ in size: {} x {} against {} x {}",
        reference.0, reference.1, test.0, test.1
    )]
    SizeMismatch {
        reference: (u32, u32),
        test: (u32, u32),
    },
}

/// Where a frame is drawn: `width` x `height` of `format`, into `resolve` (an offscreen texture
/// or a window's surface texture): with `msaa`, drawn at [`SAMPLES`] per pixel there and
/// resolved into it; without, drawn straight into it at one sample (a moving window's frames).
/// `depth` has as many samples as the colour drawn into. The figure fills the top-left
/// `width` x `height` of the textures, which may be wider: a window's figure keeps left of its
/// side panel, framed and laid out for that part alone.
pub struct FrameTarget<'a> {
    pub format: wgpu::TextureFormat,
    pub width: u32,
    pub height: u32,
    pub msaa: Option<&'a wgpu::TextureView>,
    pub depth: &'a wgpu::TextureView,
    pub resolve: &'a wgpu::TextureView,
}

/// The device and everything built once: shaders, pipelines, unit meshes, the glyph atlas.
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    adapter: wgpu::Adapter,
    mesh_pass: MeshPass,
    overlay_pass: OverlayPass,
    atlas: Atlas,
    atlas_view: wgpu::TextureView,
    sampler: wgpu::Sampler,
    primitives: HashMap<Primitive, GpuMesh>,
    meshes: Mutex<MeshCache>,
    /// Offscreen targets of the last size drawn; the lock also keeps two threads from
    /// writing one target at once.
    targets: Mutex<Option<Targets>>,
}

impl Renderer {
    /// Opens the first Vulkan adapter (on these machines: lavapipe) and builds the pipelines.
    /// A program applies [`quiet_device_select`] before the first call (the `axiscal` binary
    /// does, first thing in `main`), or Mesa may print a spurious `error:` line.
    pub fn new() -> Result<Self, RenderError> {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        Self::open(&instance, None)
    }

    /// Opens an adapter of `instance` that can present to `surface` (a window's).
    pub fn for_surface(
        instance: &wgpu::Instance,
        surface: &wgpu::Surface,
    ) -> Result<Self, RenderError> {
        Self::open(instance, Some(surface))
    }

    fn open(
        instance: &wgpu::Instance,
        surface: Option<&wgpu::Surface>,
    ) -> Result<Self, RenderError> {
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            compatible_surface: surface,
            ..Default::default()
        }))
        .map_err(|e| RenderError::NoAdapter {
            message: e.to_string(),
        })?;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("axiscal"),
            required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
            ..Default::default()
        }))
        .map_err(|e| RenderError::NoDevice {
            message: e.to_string(),
        })?;
        let mesh_pass = MeshPass::new(&device);
        let overlay_pass = OverlayPass::new(&device);
        let atlas = Atlas::new(FONT).map_err(|_| RenderError::Font)?;
        let atlas_texture = device.create_texture_with_data(
            &queue,
            &wgpu::TextureDescriptor {
                label: Some("glyph atlas"),
                size: wgpu::Extent3d {
                    width: atlas.width,
                    height: atlas.height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::R8Unorm,
                usage: wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::LayerMajor,
            &atlas.pixels,
        );
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("glyphs"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let primitives = Primitive::ALL
            .into_iter()
            .map(|p| (p, upload_mesh(&device, &shapes::primitive_mesh(p))))
            .collect();
        Ok(Renderer {
            atlas_view: atlas_texture.create_view(&wgpu::TextureViewDescriptor::default()),
            adapter,
            device,
            queue,
            mesh_pass,
            overlay_pass,
            atlas,
            sampler,
            primitives,
            meshes: Mutex::new(MeshCache::default()),
            targets: Mutex::new(None),
        })
    }

    /// The adapter in words, e.g. "llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan)".
    pub fn adapter(&self) -> String {
        let info = self.adapter.get_info();
        format!("{} ({:?})", info.name, info.backend)
    }

    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    pub fn queue(&self) -> &wgpu::Queue {
        &self.queue
    }

    /// What `surface` offers on this renderer's adapter.
    pub fn surface_capabilities(&self, surface: &wgpu::Surface) -> wgpu::SurfaceCapabilities {
        surface.get_capabilities(&self.adapter)
    }

    /// The largest image side the device takes.
    pub fn max_side(&self) -> u32 {
        self.device.limits().max_texture_dimension_2d
    }

    /// An image fits: 1 to [`Renderer::max_side`] pixels a side, at most
    /// [`MAX_IMAGE_PIXELS`] pixels, and its readback within the device's largest buffer.
    pub fn check_image_size(&self, width: u32, height: u32) -> Result<(), RenderError> {
        let max = self.max_side();
        if width == 0 || height == 0 || width > max || height > max {
            return Err(RenderError::ImageSize { width, height, max });
        }
        let readback = u64::from(targets::padded_row(width)) * u64::from(height);
        let max_pixels = MAX_IMAGE_PIXELS.min(self.device.limits().max_buffer_size / 4);
        if u64::from(width) * u64::from(height) > max_pixels
            || readback > self.device.limits().max_buffer_size
        {
            return Err(RenderError::ImageMemory {
                width,
                height,
                max_pixels,
                max_mib: (max_pixels * targets::BYTES_PER_PIXEL) >> 20,
            });
        }
        Ok(())
    }

    /// The offscreen targets of a `width` x `height` frame, or the GPU's refusal as an error:
    /// wgpu reports an allocation that fails (out of memory, or beyond a limit) to an error
    /// scope, and without one to a handler that panics.
    fn allocate_targets(&self, width: u32, height: u32) -> Result<Targets, RenderError> {
        let memory = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let validation = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let targets = Targets::new(&self.device, width, height);
        let invalid = pollster::block_on(validation.pop());
        let out_of_memory = pollster::block_on(memory.pop());
        match out_of_memory.or(invalid) {
            None => Ok(targets),
            Some(error) => Err(RenderError::Allocation {
                width,
                height,
                message: error.to_string(),
            }),
        }
    }

    /// How many user meshes have been uploaded to the GPU since the renderer was made (a mesh
    /// shared by rebuilt scenes counts once).
    pub fn mesh_uploads(&self) -> usize {
        self.meshes
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
            .uploads()
    }

    /// Draws `scene` as seen by `camera` into a `width` x `height` image.
    pub fn render(
        &self,
        scene: &Scene,
        camera: &Camera,
        width: u32,
        height: u32,
    ) -> Result<Image, RenderError> {
        self.check_image_size(width, height)?;
        let data = self.prepare(scene);
        let mut cached = self.targets.lock().map_err(|_| RenderError::Poisoned)?;
        if cached
            .as_ref()
            .is_none_or(|t| t.width != width || t.height != height)
        {
            // The old targets go first, so that their memory is free for the new ones.
            *cached = None;
            *cached = Some(self.allocate_targets(width, height)?);
        }
        let targets = cached.as_ref().expect("created above");
        let mut encoder = self.device.create_command_encoder(&Default::default());
        self.draw(
            &mut encoder,
            &data,
            scene,
            camera,
            &FrameTarget {
                format: COLOUR_FORMAT,
                width,
                height,
                msaa: Some(&targets.msaa_view),
                depth: &targets.depth_view,
                resolve: &targets.resolved_view,
            },
        )?;
        read_back(
            &self.device,
            &self.queue,
            encoder,
            &targets.resolved,
            &targets.readback,
        )
    }

    /// Uploads the items of `scene` once, to be drawn by [`Renderer::draw`] from any camera.
    /// Meshes already on the GPU are not uploaded again.
    pub fn prepare(&self, scene: &Scene) -> DrawData {
        mesh_pass::prepare(&self.device, &self.meshes, scene)
    }

    /// Records one frame of `data` (prepared from `scene`, whose labels, legend and title are
    /// drawn over it) seen by `camera` into `target`.
    pub fn draw(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        data: &DrawData,
        scene: &Scene,
        camera: &Camera,
        target: &FrameTarget,
    ) -> Result<(), RenderError> {
        let samples = if target.msaa.is_some() { SAMPLES } else { 1 };
        let mesh_pipelines = self
            .mesh_pass
            .pipelines(&self.device, target.format, samples)?;
        let overlay_pipeline = self
            .overlay_pass
            .pipeline(&self.device, target.format, samples)?;
        let (width, height) = (target.width, target.height);
        let radius = scene_radius(scene, camera);
        let view_proj = camera.view_projection(width, height, radius);
        let light =
            (camera.eye - camera.target).normalize_or_zero() * 0.6 + Vec3::new(0.3, -0.4, 0.8);
        // Uniforms belong to this frame: renders on other threads share the device, not them.
        let frame_buffer = self
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("frame uniform"),
                contents: bytemuck::bytes_of(&frame_uniform(view_proj, light, camera.eye)),
                usage: wgpu::BufferUsages::UNIFORM,
            });
        let frame_bind_group = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("frame"),
            layout: &self.mesh_pass.frame_bind_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: frame_buffer.as_entire_binding(),
            }],
        });
        let screen_buffer = self
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("screen uniform"),
                contents: bytemuck::cast_slice(&[width as f32, height as f32, 0.0, 0.0]),
                usage: wgpu::BufferUsages::UNIFORM,
            });
        let overlay_bind_group = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("overlay"),
            layout: &self.overlay_pass.bind_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: screen_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&self.atlas_view),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(&self.sampler),
                },
            ],
        });
        let shapes: Vec<OverlayShape> =
            figure_layout(scene, camera, width, height, radius, &self.atlas).shapes;
        let overlay = overlay_pass::vertices(&shapes, &self.atlas);
        let overlay_buffer = (!overlay.is_empty()).then(|| {
            self.device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("overlay"),
                    contents: bytemuck::cast_slice(&overlay),
                    usage: wgpu::BufferUsages::VERTEX,
                })
        });

        // The clear colour is linear; the sRGB target encodes it.
        let b = scene.background;
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("scene"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target.msaa.unwrap_or(target.resolve),
                depth_slice: None,
                resolve_target: target.msaa.map(|_| target.resolve),
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color {
                        r: b.x as f64,
                        g: b.y as f64,
                        b: b.z as f64,
                        a: b.w as f64,
                    }),
                    // The samples are resolved; a frame drawn without them is its own result.
                    store: if target.msaa.is_some() {
                        wgpu::StoreOp::Discard
                    } else {
                        wgpu::StoreOp::Store
                    },
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: target.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(0),
                    store: wgpu::StoreOp::Discard,
                }),
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        // The whole of an offscreen image; in a window, the part its panels leave free.
        pass.set_viewport(0.0, 0.0, width as f32, height as f32, 0.0, 1.0);
        mesh_pass::record(
            &mut pass,
            data,
            &self.primitives,
            &mesh_pipelines,
            &frame_bind_group,
        );
        if let Some(buffer) = &overlay_buffer {
            pass.set_pipeline(&overlay_pipeline);
            pass.set_bind_group(0, &overlay_bind_group, &[]);
            pass.set_vertex_buffer(0, buffer.slice(..));
            pass.draw(0..overlay.len() as u32, 0..1);
        }
        Ok(())
    }
}

/// The radius around the camera target that holds the whole scene (for clipping planes).
pub fn scene_radius(scene: &Scene, camera: &Camera) -> f32 {
    scene
        .bounds(&Layer::ALL)
        .map_or(1.0, |(lo, hi)| {
            lo.distance(camera.target)
                .max(hi.distance(camera.target))
                .max((hi - lo).length() * 0.5)
        })
        .max(0.01)
}

#[cfg(test)]
mod tests {
    use super::quiet_device_select;

    fn env<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<std::ffi::OsString> + 'a {
        move |name| vars.iter().find(|(n, _)| *n == name).map(|(_, v)| v.into())
    }

    #[test]
    fn device_select_is_skipped_only_where_it_cannot_reach_wayland_and_nobody_chose() {
        let skip = Some(("NODEVICE_SELECT", "1"));
        assert_eq!(quiet_device_select(env(&[])), skip);
        assert_eq!(quiet_device_select(env(&[("XDG_RUNTIME_DIR", "")])), skip);
        assert_eq!(
            quiet_device_select(env(&[("XDG_RUNTIME_DIR", "run/me")])),
            skip
        );
        assert_eq!(
            quiet_device_select(env(&[("XDG_RUNTIME_DIR", "/run/user/1000")])),
            None
        );
        assert_eq!(quiet_device_select(env(&[("NODEVICE_SELECT", "0")])), None);
        assert_eq!(
            quiet_device_select(env(&[("MESA_VK_DEVICE_SELECT", "10de:2684")])),
            None
        );
    }
}
