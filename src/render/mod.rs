//! The renderer: one long-lived wgpu device with its pipelines, drawing a [`Scene`] offscreen
//! into an RGBA image (4x MSAA, sRGB). On these machines it runs on Mesa's lavapipe.

pub mod shapes;
pub mod text;
pub mod window;

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use anyhow::{Context, Result, anyhow, bail};
use bytemuck::{Pod, Zeroable};
use glam::{Mat3, Vec3};
use wgpu::util::DeviceExt;

use crate::scene::{Camera, Geometry, Primitive, Scene, Shading, TriangleMesh};
use text::{Atlas, Quad};

/// The WGSL of the two pipelines, validated by naga in the tests.
pub const MESH_SHADER: &str = include_str!("../../shaders/mesh.wgsl");
pub const OVERLAY_SHADER: &str = include_str!("../../shaders/overlay.wgsl");

/// lavapipe offers 1 or 4 samples.
pub const SAMPLES: u32 = 4;
const COLOUR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Text sizes in pixels at a 1080-pixel-high image; other sizes scale with the height.
const LABEL_PX: f32 = 26.0;
const LEGEND_PX: f32 = 24.0;
const TITLE_PX: f32 = 30.0;

/// An RGBA8 image, sRGB, rows top to bottom.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
}

impl Image {
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = ((y * self.width + x) * 4) as usize;
        [
            self.rgba[i],
            self.rgba[i + 1],
            self.rgba[i + 2],
            self.rgba[i + 3],
        ]
    }

    /// The image as PNG bytes.
    pub fn to_png(&self) -> Result<Vec<u8>> {
        let image = image::RgbaImage::from_raw(self.width, self.height, self.rgba.clone())
            .context("the image buffer has the wrong size")?;
        let mut png = std::io::Cursor::new(Vec::new());
        image
            .write_to(&mut png, image::ImageFormat::Png)
            .context("cannot encode the PNG")?;
        Ok(png.into_inner())
    }
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct MeshVertex {
    position: [f32; 3],
    normal: [f32; 3],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct InstanceData {
    model: [[f32; 4]; 4],
    normal: [[f32; 3]; 3],
    colour: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct FrameUniform {
    view_proj: [[f32; 4]; 4],
    light: [f32; 4],
    eye: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct OverlayVertex {
    pixel: [f32; 2],
    uv: [f32; 2],
    colour: [f32; 4],
}

/// The textures and readback buffer of one image size.
struct Targets {
    width: u32,
    height: u32,
    resolved: wgpu::Texture,
    msaa_view: wgpu::TextureView,
    resolved_view: wgpu::TextureView,
    depth_view: wgpu::TextureView,
    readback: wgpu::Buffer,
    /// Bytes per row of the readback, padded to the copy alignment.
    padded_row: u32,
}

impl Targets {
    fn new(device: &wgpu::Device, width: u32, height: u32) -> Self {
        let resolved = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("resolved colour"),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: COLOUR_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let (msaa_view, depth_view) = multisampled_views(device, COLOUR_FORMAT, width, height);
        let padded_row = padded_row(width);
        Targets {
            width,
            height,
            msaa_view,
            resolved_view: resolved.create_view(&Default::default()),
            depth_view,
            resolved,
            readback: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("readback"),
                size: (padded_row * height) as u64,
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            }),
            padded_row,
        }
    }
}

struct GpuMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    count: u32,
}

/// The two pipelines for one colour format: offscreen images are `Rgba8UnormSrgb`, window
/// surfaces are often `Bgra8UnormSrgb`. Built on first use of a format, then kept.
struct Pipelines {
    /// Two-sided, for the user's meshes, whose winding cannot be trusted.
    mesh: wgpu::RenderPipeline,
    /// Back faces culled, for the unit primitives (wound outward, counter-clockwise): half the
    /// triangles never reach the rasteriser, which on lavapipe is most of a frame's time.
    primitive: wgpu::RenderPipeline,
    overlay: wgpu::RenderPipeline,
}

/// The device and everything built once: shaders, pipelines, unit meshes, the glyph atlas.
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    adapter: wgpu::Adapter,
    mesh_module: wgpu::ShaderModule,
    overlay_module: wgpu::ShaderModule,
    mesh_pipeline_layout: wgpu::PipelineLayout,
    overlay_pipeline_layout: wgpu::PipelineLayout,
    frame_layout: wgpu::BindGroupLayout,
    overlay_layout: wgpu::BindGroupLayout,
    atlas_view: wgpu::TextureView,
    sampler: wgpu::Sampler,
    primitives: HashMap<Primitive, GpuMesh>,
    atlas: Atlas,
    pipelines: Mutex<HashMap<wgpu::TextureFormat, Arc<Pipelines>>>,
    targets: Mutex<Option<Targets>>,
}

/// The GPU buffers of one scene's items, built once by [`Renderer::prepare`] and drawn from
/// any camera: a window redraws them on every mouse move without uploading anything again.
pub struct DrawData {
    /// Instances grouped by primitive, in a fixed order so that the same scene always draws
    /// the same way (ties in depth go to the first drawn).
    instances: Vec<(Primitive, wgpu::Buffer, u32)>,
    /// User meshes, one upload per distinct mesh, each with its instance.
    meshes: Vec<(Arc<GpuMesh>, wgpu::Buffer)>,
}

/// Where a frame is drawn: multisampled colour and depth of `width` x `height`, resolved into
/// `resolve` (an offscreen texture or a window's surface texture) of `format`.
pub struct FrameTarget<'a> {
    pub format: wgpu::TextureFormat,
    pub width: u32,
    pub height: u32,
    pub msaa: &'a wgpu::TextureView,
    pub depth: &'a wgpu::TextureView,
    pub resolve: &'a wgpu::TextureView,
}

/// A line of the text panel at the top right (the viewer's help and messages). Offscreen
/// figures have none.
#[derive(Debug, Clone, PartialEq)]
pub struct PanelLine {
    pub text: String,
    /// Linear RGB.
    pub colour: Vec3,
}

fn upload_mesh(device: &wgpu::Device, mesh: &TriangleMesh) -> GpuMesh {
    let vertices: Vec<MeshVertex> = mesh
        .positions
        .iter()
        .zip(&mesh.normals)
        .map(|(p, n)| MeshVertex {
            position: *p,
            normal: *n,
        })
        .collect();
    GpuMesh {
        vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("mesh vertices"),
            contents: bytemuck::cast_slice(&vertices),
            usage: wgpu::BufferUsages::VERTEX,
        }),
        indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("mesh indices"),
            contents: bytemuck::cast_slice(&mesh.indices),
            usage: wgpu::BufferUsages::INDEX,
        }),
        count: mesh.indices.len() as u32,
    }
}

impl Renderer {
    /// Opens the first Vulkan adapter (on these machines: lavapipe) and builds the pipelines.
    pub fn new() -> Result<Self> {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        Self::open(&instance, None)
    }

    /// Opens an adapter of `instance` that can present to `surface` (a window's).
    pub fn for_surface(instance: &wgpu::Instance, surface: &wgpu::Surface) -> Result<Self> {
        Self::open(instance, Some(surface))
    }

    fn open(instance: &wgpu::Instance, surface: Option<&wgpu::Surface>) -> Result<Self> {
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            compatible_surface: surface,
            ..Default::default()
        }))
        .map_err(|e| {
            anyhow!(
                "no GPU adapter ({e}); axiscal renders through Vulkan, on machines without a GPU through Mesa's \
                 lavapipe: install it with `apt-get install mesa-vulkan-drivers libvulkan1`"
            )
        })?;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("axiscal"),
            required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
            ..Default::default()
        }))
        .context("cannot open the GPU device")?;

        let frame_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("frame"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let mesh_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("mesh.wgsl"),
            source: wgpu::ShaderSource::Wgsl(MESH_SHADER.into()),
        });
        let mesh_pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("mesh"),
            bind_group_layouts: &[Some(&frame_layout)],
            immediate_size: 0,
        });

        let atlas =
            Atlas::new(crate::plot::FONT).map_err(|_| anyhow!("the bundled font does not load"))?;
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
        let overlay_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("overlay"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::VERTEX,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let atlas_view = atlas_texture.create_view(&wgpu::TextureViewDescriptor::default());
        let overlay_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("overlay.wgsl"),
            source: wgpu::ShaderSource::Wgsl(OVERLAY_SHADER.into()),
        });
        let overlay_pipeline_layout =
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("overlay"),
                bind_group_layouts: &[Some(&overlay_layout)],
                immediate_size: 0,
            });
        let primitives = Primitive::ALL
            .into_iter()
            .map(|p| (p, upload_mesh(&device, &shapes::primitive_mesh(p))))
            .collect();
        Ok(Renderer {
            adapter,
            device,
            queue,
            mesh_module,
            overlay_module,
            mesh_pipeline_layout,
            overlay_pipeline_layout,
            frame_layout,
            overlay_layout,
            atlas_view,
            sampler,
            primitives,
            atlas,
            pipelines: Mutex::new(HashMap::new()),
            targets: Mutex::new(None),
        })
    }

    /// The pipelines drawing into `format`, built on first use.
    fn pipelines(&self, format: wgpu::TextureFormat) -> Result<Arc<Pipelines>> {
        let mut built = self
            .pipelines
            .lock()
            .map_err(|_| anyhow!("an earlier pipeline build failed midway"))?;
        if let Some(p) = built.get(&format) {
            return Ok(p.clone());
        }
        let multisample = wgpu::MultisampleState {
            count: SAMPLES,
            ..Default::default()
        };
        let instance_attributes = wgpu::vertex_attr_array![
            2 => Float32x4, 3 => Float32x4, 4 => Float32x4, 5 => Float32x4,
            6 => Float32x3, 7 => Float32x3, 8 => Float32x3, 9 => Float32x4
        ];
        let vertex_attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
        let mesh_pipeline = |cull_mode| {
            self.device
                .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                    label: Some("mesh"),
                    layout: Some(&self.mesh_pipeline_layout),
                    vertex: wgpu::VertexState {
                        module: &self.mesh_module,
                        entry_point: Some("vs_main"),
                        compilation_options: Default::default(),
                        buffers: &[
                            Some(wgpu::VertexBufferLayout {
                                array_stride: std::mem::size_of::<MeshVertex>() as u64,
                                step_mode: wgpu::VertexStepMode::Vertex,
                                attributes: &vertex_attributes,
                            }),
                            Some(wgpu::VertexBufferLayout {
                                array_stride: std::mem::size_of::<InstanceData>() as u64,
                                step_mode: wgpu::VertexStepMode::Instance,
                                attributes: &instance_attributes,
                            }),
                        ],
                    },
                    primitive: wgpu::PrimitiveState {
                        cull_mode,
                        ..Default::default()
                    },
                    depth_stencil: Some(wgpu::DepthStencilState {
                        format: DEPTH_FORMAT,
                        depth_write_enabled: Some(true),
                        depth_compare: Some(wgpu::CompareFunction::Less),
                        stencil: wgpu::StencilState::default(),
                        bias: wgpu::DepthBiasState::default(),
                    }),
                    multisample,
                    fragment: Some(wgpu::FragmentState {
                        module: &self.mesh_module,
                        entry_point: Some("fs_main"),
                        compilation_options: Default::default(),
                        targets: &[Some(wgpu::ColorTargetState {
                            format,
                            blend: None,
                            write_mask: wgpu::ColorWrites::ALL,
                        })],
                    }),
                    multiview_mask: None,
                    cache: None,
                })
        };
        let mesh = mesh_pipeline(None);
        let primitive = mesh_pipeline(Some(wgpu::Face::Back));
        let overlay_attributes =
            wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x2, 2 => Float32x4];
        let overlay = self
            .device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("overlay"),
                layout: Some(&self.overlay_pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &self.overlay_module,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: std::mem::size_of::<OverlayVertex>() as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &overlay_attributes,
                    })],
                },
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(false),
                    depth_compare: Some(wgpu::CompareFunction::Always),
                    stencil: wgpu::StencilState::default(),
                    bias: wgpu::DepthBiasState::default(),
                }),
                multisample,
                fragment: Some(wgpu::FragmentState {
                    module: &self.overlay_module,
                    entry_point: Some("fs_main"),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format,
                        blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            });
        let pipelines = Arc::new(Pipelines {
            mesh,
            primitive,
            overlay,
        });
        built.insert(format, pipelines.clone());
        Ok(pipelines)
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

    /// Draws `scene` as seen by `camera` into a `width` x `height` image.
    pub fn render(&self, scene: &Scene, camera: &Camera, width: u32, height: u32) -> Result<Image> {
        let max = self.max_side();
        if width == 0 || height == 0 || width > max || height > max {
            bail!("the image size must be 1 to {max} pixels a side, not {width} x {height}");
        }
        let data = self.prepare(scene);
        // Render targets are kept between frames of one size; the lock also keeps two threads
        // from writing one target at once.
        let mut cached = self
            .targets
            .lock()
            .map_err(|_| anyhow!("an earlier render failed midway"))?;
        if cached
            .as_ref()
            .is_none_or(|t| t.width != width || t.height != height)
        {
            *cached = Some(Targets::new(&self.device, width, height));
        }
        let targets = cached.as_ref().expect("created above");
        let mut encoder = self.device.create_command_encoder(&Default::default());
        self.draw(
            &mut encoder,
            &data,
            scene,
            camera,
            &[],
            &FrameTarget {
                format: COLOUR_FORMAT,
                width,
                height,
                msaa: &targets.msaa_view,
                depth: &targets.depth_view,
                resolve: &targets.resolved_view,
            },
        )?;
        self.read_back(
            encoder,
            &targets.resolved,
            &targets.readback,
            targets.padded_row,
        )
    }

    /// Uploads the items of `scene` once, to be drawn by [`Renderer::draw`] from any camera.
    pub fn prepare(&self, scene: &Scene) -> DrawData {
        let mut grouped: std::collections::BTreeMap<Primitive, Vec<InstanceData>> =
            Default::default();
        let mut uploaded: HashMap<*const TriangleMesh, Arc<GpuMesh>> = HashMap::new();
        let mut meshes = Vec::new();
        for item in &scene.items {
            let normal = Mat3::from_mat4(item.transform).inverse().transpose();
            let data = InstanceData {
                model: item.transform.to_cols_array_2d(),
                normal: normal.to_cols_array_2d(),
                colour: item
                    .colour
                    .extend(if item.shading == Shading::Lit {
                        1.0
                    } else {
                        0.0
                    })
                    .to_array(),
            };
            match &item.geometry {
                Geometry::Primitive(p) => grouped.entry(*p).or_default().push(data),
                Geometry::Mesh(mesh) => {
                    let gpu = uploaded
                        .entry(Arc::as_ptr(mesh))
                        .or_insert_with(|| Arc::new(upload_mesh(&self.device, mesh)))
                        .clone();
                    let instance =
                        self.device
                            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                                label: Some("mesh instance"),
                                contents: bytemuck::bytes_of(&data),
                                usage: wgpu::BufferUsages::VERTEX,
                            });
                    meshes.push((gpu, instance));
                }
            }
        }
        let instances = grouped
            .iter()
            .map(|(p, data)| {
                let buffer = self
                    .device
                    .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("instances"),
                        contents: bytemuck::cast_slice(data),
                        usage: wgpu::BufferUsages::VERTEX,
                    });
                (*p, buffer, data.len() as u32)
            })
            .collect();
        DrawData { instances, meshes }
    }

    /// Records one frame of `data` (prepared from `scene`, whose labels, legend and title are
    /// drawn over it) seen by `camera`, with the text `panel` at the top right, into `target`.
    pub fn draw(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        data: &DrawData,
        scene: &Scene,
        camera: &Camera,
        panel: &[PanelLine],
        target: &FrameTarget,
    ) -> Result<()> {
        let pipelines = self.pipelines(target.format)?;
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
                contents: bytemuck::bytes_of(&FrameUniform {
                    view_proj: view_proj.to_cols_array_2d(),
                    light: light.normalize().extend(0.0).to_array(),
                    eye: camera.eye.extend(1.0).to_array(),
                }),
                usage: wgpu::BufferUsages::UNIFORM,
            });
        let frame_bind_group = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("frame"),
            layout: &self.frame_layout,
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
            layout: &self.overlay_layout,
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
        let mut overlay = overlay_vertices(scene, camera, width, height, radius, &self.atlas);
        push_panel(&mut overlay, &self.atlas, panel, width, height);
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
                view: target.msaa,
                depth_slice: None,
                resolve_target: Some(target.resolve),
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color {
                        r: b.x as f64,
                        g: b.y as f64,
                        b: b.z as f64,
                        a: b.w as f64,
                    }),
                    store: wgpu::StoreOp::Discard,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: target.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&pipelines.primitive);
        pass.set_bind_group(0, &frame_bind_group, &[]);
        for (primitive, buffer, count) in &data.instances {
            let mesh = &self.primitives[primitive];
            pass.set_vertex_buffer(0, mesh.vertices.slice(..));
            pass.set_vertex_buffer(1, buffer.slice(..));
            pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..mesh.count, 0, 0..*count);
        }
        pass.set_pipeline(&pipelines.mesh);
        for (mesh, instance) in &data.meshes {
            pass.set_vertex_buffer(0, mesh.vertices.slice(..));
            pass.set_vertex_buffer(1, instance.slice(..));
            pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..mesh.count, 0, 0..1);
        }
        if let Some(buffer) = &overlay_buffer {
            pass.set_pipeline(&pipelines.overlay);
            pass.set_bind_group(0, &overlay_bind_group, &[]);
            pass.set_vertex_buffer(0, buffer.slice(..));
            pass.draw(0..overlay.len() as u32, 0..1);
        }
        Ok(())
    }

    /// Submits `encoder` with a copy of `texture` (RGBA8 or BGRA8) into `readback` (rows
    /// `padded_row` bytes apart, the copy alignment) and returns the pixels as RGBA.
    pub fn read_back(
        &self,
        mut encoder: wgpu::CommandEncoder,
        texture: &wgpu::Texture,
        readback: &wgpu::Buffer,
        padded_row: u32,
    ) -> Result<Image> {
        let (width, height) = (texture.width(), texture.height());
        let bgra = matches!(
            texture.format(),
            wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
        );
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_row),
                    rows_per_image: Some(height),
                },
            },
            wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
        );
        self.queue.submit([encoder.finish()]);
        let slice = readback.slice(..);
        slice.map_async(wgpu::MapMode::Read, |_| {});
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| anyhow!("the GPU did not finish the frame: {e}"))?;
        let mapped = slice
            .get_mapped_range()
            .map_err(|e| anyhow!("cannot read the frame back: {e}"))?;
        let row = (width * 4) as usize;
        let mut rgba = Vec::with_capacity(row * height as usize);
        for y in 0..height {
            let start = (y * padded_row) as usize;
            rgba.extend_from_slice(&mapped[start..start + row]);
        }
        drop(mapped);
        readback.unmap();
        if bgra {
            for pixel in rgba.chunks_exact_mut(4) {
                pixel.swap(0, 2);
            }
        }
        Ok(Image {
            width,
            height,
            rgba,
        })
    }
}

/// Bytes per row of a readback of `width` RGBA8 pixels, padded to the copy alignment.
pub fn padded_row(width: u32) -> u32 {
    (width * 4).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT
}

/// The multisampled colour and depth textures of a frame.
pub fn multisampled_views(
    device: &wgpu::Device,
    format: wgpu::TextureFormat,
    width: u32,
    height: u32,
) -> (wgpu::TextureView, wgpu::TextureView) {
    let target = |label, format| {
        device
            .create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: SAMPLES,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            })
            .create_view(&Default::default())
    };
    (target("msaa colour", format), target("depth", DEPTH_FORMAT))
}

/// The radius around the camera target that holds the whole scene (for clipping planes).
pub fn scene_radius(scene: &Scene, camera: &Camera) -> f32 {
    scene
        .bounds(&crate::scene::Layer::ALL)
        .map_or(1.0, |(lo, hi)| {
            lo.distance(camera.target)
                .max(hi.distance(camera.target))
                .max((hi - lo).length() * 0.5)
        })
        .max(0.01)
}

fn push_quad(out: &mut Vec<OverlayVertex>, q: &Quad, colour: [f32; 4]) {
    let v = |x: f32, y: f32, u: f32, w: f32| OverlayVertex {
        pixel: [x, y],
        uv: [u, w],
        colour,
    };
    let (a, b) = (q.min, q.max);
    let (ua, ub) = (q.uv_min, q.uv_max);
    out.extend([
        v(a[0], a[1], ua[0], ua[1]),
        v(b[0], a[1], ub[0], ua[1]),
        v(b[0], b[1], ub[0], ub[1]),
        v(a[0], a[1], ua[0], ua[1]),
        v(b[0], b[1], ub[0], ub[1]),
        v(a[0], b[1], ua[0], ub[1]),
    ]);
}

fn push_text(
    out: &mut Vec<OverlayVertex>,
    atlas: &Atlas,
    text: &str,
    origin: [f32; 2],
    size: f32,
    colour: [f32; 4],
) {
    for q in atlas.layout(text, origin, size) {
        push_quad(out, &q, colour);
    }
}

/// A bar of a round length (true at the camera target, where perspective is least misleading)
/// at the bottom right, about a tenth of the image wide.
fn scale_bar(
    out: &mut Vec<OverlayVertex>,
    atlas: &Atlas,
    camera: &Camera,
    width: u32,
    height: u32,
    radius: f32,
    scale: f32,
) {
    let (Some(a), Some(b)) = (
        camera.project(camera.target, width, height, radius),
        camera.project(camera.target + camera.right(), width, height, radius),
    ) else {
        return;
    };
    let pixels_per_metre = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
    if !(pixels_per_metre.is_finite() && pixels_per_metre > 0.0) {
        return;
    }
    let wanted = width as f32 * 0.1 / pixels_per_metre;
    let Some(&metres) = [0.01f32, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0]
        .iter()
        .min_by(|x, y| ((*x / wanted).ln().abs()).total_cmp(&(*y / wanted).ln().abs()))
    else {
        return;
    };
    let length = metres * pixels_per_metre;
    let ink = [0.02, 0.02, 0.03, 1.0];
    let (x1, y) = (width as f32 - 30.0 * scale, height as f32 - 30.0 * scale);
    let x0 = x1 - length;
    push_quad(
        out,
        &atlas.solid([x0, y - 3.0 * scale], [x1, y + 3.0 * scale]),
        ink,
    );
    for x in [x0, x1 - 3.0 * scale] {
        push_quad(
            out,
            &atlas.solid([x, y - 10.0 * scale], [x + 3.0 * scale, y + 3.0 * scale]),
            ink,
        );
    }
    let text = if metres < 1.0 {
        format!("{:.0} mm", metres * 1000.0)
    } else {
        format!("{metres:.0} m")
    };
    let size = LEGEND_PX * scale;
    let w = atlas.measure(&text, size);
    push_text(
        out,
        atlas,
        &text,
        [x0 + (length - w) * 0.5, y - size - 12.0 * scale],
        size,
        ink,
    );
}

/// The overlay: labels at their projected anchors, the legend panel, the title.
fn overlay_vertices(
    scene: &Scene,
    camera: &Camera,
    width: u32,
    height: u32,
    radius: f32,
    atlas: &Atlas,
) -> Vec<OverlayVertex> {
    let scale = height as f32 / 1080.0;
    let mut out = Vec::new();
    let ink = [0.02, 0.02, 0.03, 1.0];
    for label in &scene.labels {
        if let Some((x, y)) = camera.project(label.anchor, width, height, radius) {
            let size = LABEL_PX * scale;
            let w = atlas.measure(&label.text, size);
            let origin = [x + 8.0 * scale, y - size - 6.0 * scale];
            let panel = atlas.solid(
                [origin[0] - 4.0 * scale, origin[1] - 2.0 * scale],
                [origin[0] + w + 4.0 * scale, origin[1] + size + 4.0 * scale],
            );
            push_quad(&mut out, &panel, [1.0, 1.0, 1.0, 0.75]);
            push_text(
                &mut out,
                atlas,
                &label.text,
                origin,
                size,
                label.colour.extend(1.0).to_array(),
            );
        }
    }
    if !scene.legend.is_empty() {
        let size = LEGEND_PX * scale;
        let line = size * 1.45;
        let swatch = size * 1.6;
        let widest = scene
            .legend
            .iter()
            .map(|e| atlas.measure(&e.text, size))
            .fold(0.0, f32::max);
        let (x0, y0) = (18.0 * scale, 18.0 * scale);
        let panel = atlas.solid(
            [x0, y0],
            [
                x0 + swatch + widest + 30.0 * scale,
                y0 + line * scene.legend.len() as f32 + 14.0 * scale,
            ],
        );
        push_quad(&mut out, &panel, [1.0, 1.0, 1.0, 0.85]);
        for (i, entry) in scene.legend.iter().enumerate() {
            let y = y0 + 7.0 * scale + line * i as f32;
            let bar = atlas.solid(
                [x0 + 10.0 * scale, y + size * 0.35],
                [x0 + 10.0 * scale + swatch, y + size * 0.35 + 6.0 * scale],
            );
            push_quad(&mut out, &bar, entry.colour.extend(1.0).to_array());
            push_text(
                &mut out,
                atlas,
                &entry.text,
                [x0 + swatch + 20.0 * scale, y],
                size,
                ink,
            );
        }
    }
    if scene.scale_bar {
        scale_bar(&mut out, atlas, camera, width, height, radius, scale);
    }
    if let Some(title) = &scene.title {
        let size = TITLE_PX * scale;
        let w = atlas.measure(title, size);
        push_text(
            &mut out,
            atlas,
            title,
            [
                (width as f32 - w) * 0.5,
                height as f32 - size - 16.0 * scale,
            ],
            size,
            ink,
        );
    }
    out
}

/// The text panel at the top right: one line each, on a white backing.
fn push_panel(
    out: &mut Vec<OverlayVertex>,
    atlas: &Atlas,
    panel: &[PanelLine],
    width: u32,
    height: u32,
) {
    if panel.is_empty() {
        return;
    }
    // Never below a readable size, even in a small window.
    let scale = (height as f32 / 1080.0).max(0.6);
    let size = LEGEND_PX * scale;
    let line = size * 1.4;
    let widest = panel
        .iter()
        .map(|l| atlas.measure(&l.text, size))
        .fold(0.0, f32::max);
    let pad = 12.0 * scale;
    let x1 = width as f32 - 18.0 * scale;
    let x0 = (x1 - widest - 2.0 * pad).max(0.0);
    let y0 = 18.0 * scale;
    let backing = atlas.solid([x0, y0], [x1, y0 + line * panel.len() as f32 + 2.0 * pad]);
    push_quad(out, &backing, [1.0, 1.0, 1.0, 0.9]);
    for (i, entry) in panel.iter().enumerate() {
        push_text(
            out,
            atlas,
            &entry.text,
            [x0 + pad, y0 + pad + line * i as f32],
            size,
            entry.colour.extend(1.0).to_array(),
        );
    }
}
