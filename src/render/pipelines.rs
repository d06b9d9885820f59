//! The pipelines of every frame, for each colour format and sample count drawn into: the lit
//! mesh pass, the X-ray of the axes (see [`Pipelines::xray`]), the translucent ghost (see
//! [`Pipelines::ghost_colour`]) and the text overlay.
//! Shaders and layouts are made once with the renderer; pipelines on first use of a format and
//! sample count (offscreen images are `Rgba8UnormSrgb` at 4 samples, window surfaces often
//! `Bgra8UnormSrgb`, at 1 sample while the camera moves), then kept.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use super::RenderError;
use super::mesh_pass::{InstanceData, MeshVertex};
use super::overlay_pass::OverlayVertex;
use super::targets::DEPTH_FORMAT;

/// The WGSL of the pipelines, validated by naga in the tests as they are here. The mesh,
/// the X-ray and the ghost draw the same vertices and instances with the same uniforms, so
/// those and their transforms are written once, in `shaders/lit_prelude.wgsl`, put before each.
pub const MESH_SHADER: &str = concat!(
    include_str!("../../shaders/lit_prelude.wgsl"),
    include_str!("../../shaders/mesh.wgsl")
);
pub const GHOST_SHADER: &str = concat!(
    include_str!("../../shaders/lit_prelude.wgsl"),
    include_str!("../../shaders/ghost.wgsl")
);
pub const XRAY_SHADER: &str = concat!(
    include_str!("../../shaders/lit_prelude.wgsl"),
    include_str!("../../shaders/xray.wgsl")
);
pub const OVERLAY_SHADER: &str = include_str!("../../shaders/overlay.wgsl");

/// The pipelines drawing into one colour format at one sample count.
pub(super) struct Pipelines {
    /// Two-sided, for the user's meshes, whose winding cannot be trusted.
    pub mesh: wgpu::RenderPipeline,
    /// Back faces culled, for the unit primitives (wound outward, counter-clockwise): half the
    /// triangles never reach the rasteriser, which on lavapipe is most of a frame's time.
    pub primitive: wgpu::RenderPipeline,
    /// The see-through items (the axes) where the opaque items hide them, drawn after those
    /// and before the see-through items' own opaque draw: depth tested `Greater` (only where
    /// something opaque is nearer), depth not written, blended at xray.wgsl's opacity, back
    /// faces culled so that a hidden shaft is blended once and not through its own far side.
    /// Where nothing hides an axis this draws nothing, so the picture there is what it was.
    /// The alternative, drawing the axes always on top, would lose what the X-ray shows: which
    /// part of an axis lies inside which link.
    pub xray: wgpu::RenderPipeline,
    /// The translucent items' depth, no colour: the first half of [`Pipelines::ghost_colour`].
    pub ghost_depth: wgpu::RenderPipeline,
    /// The translucent items (the ghost of the calibrated robot), drawn after everything
    /// opaque: depth tested, depth not written, alpha blended.
    ///
    /// Only the ghost's surface nearest the camera is blended, once: `ghost_depth` first
    /// writes the ghost's nearest depth (tested against the opaque scene), and this pipeline
    /// then blends only the fragments at exactly that depth (`Equal`; the vertex position is
    /// `@invariant`, so both passes compute the same depth), each sample once (the stencil
    /// counts it: two ghost faces in one plane reach that depth both). A ghost is read as one tinted
    /// skin over the nominal robot, and this draws exactly that, whatever the order of its
    /// triangles. The alternatives were worse here: sorting back to front (per item or per
    /// triangle) must be redone whenever the camera moves, where a prepared scene is drawn
    /// from any camera without an upload (the viewer redraws on every mouse move), and it
    /// still blends a link's far side through its near side and every interpenetrating link
    /// twice, so the ghost's opacity would vary with how many of its own layers a pixel sees;
    /// weighted blended order-independent transparency needs two more multisampled targets and
    /// a composite pass, and blends those layers too, approximately.
    pub ghost_colour: wgpu::RenderPipeline,
    pub overlay: wgpu::RenderPipeline,
}

/// Shader modules, bind group layouts, and the pipelines built so far.
pub(super) struct PipelineCache {
    mesh_module: wgpu::ShaderModule,
    ghost_module: wgpu::ShaderModule,
    xray_module: wgpu::ShaderModule,
    overlay_module: wgpu::ShaderModule,
    /// The mesh pass binds the frame's uniforms.
    pub frame_bind_layout: wgpu::BindGroupLayout,
    /// The overlay binds the screen size, the glyph atlas and its sampler.
    pub overlay_bind_layout: wgpu::BindGroupLayout,
    mesh_layout: wgpu::PipelineLayout,
    overlay_layout: wgpu::PipelineLayout,
    built: Mutex<HashMap<(wgpu::TextureFormat, u32), Arc<Pipelines>>>,
}

impl PipelineCache {
    pub fn new(device: &wgpu::Device) -> Self {
        let frame_bind_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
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
        let overlay_bind_layout =
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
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
        let module = |label, source: &'static str| {
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            })
        };
        let layout = |label, bind: &wgpu::BindGroupLayout| {
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: &[Some(bind)],
                immediate_size: 0,
            })
        };
        PipelineCache {
            mesh_module: module("mesh.wgsl", MESH_SHADER),
            ghost_module: module("ghost.wgsl", GHOST_SHADER),
            xray_module: module("xray.wgsl", XRAY_SHADER),
            overlay_module: module("overlay.wgsl", OVERLAY_SHADER),
            mesh_layout: layout("mesh", &frame_bind_layout),
            overlay_layout: layout("overlay", &overlay_bind_layout),
            frame_bind_layout,
            overlay_bind_layout,
            built: Mutex::new(HashMap::new()),
        }
    }

    /// The pipelines drawing into `format` with `samples` per pixel, built on first use.
    pub fn get(
        &self,
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        samples: u32,
    ) -> Result<Arc<Pipelines>, RenderError> {
        let mut built = self.built.lock().map_err(|_| RenderError::Poisoned)?;
        if let Some(p) = built.get(&(format, samples)) {
            return Ok(p.clone());
        }
        let multisample = wgpu::MultisampleState {
            count: samples,
            ..Default::default()
        };
        let instance_attributes = wgpu::vertex_attr_array![
            2 => Float32x4, 3 => Float32x4, 4 => Float32x4, 5 => Float32x4,
            6 => Float32x3, 7 => Float32x3, 8 => Float32x3, 9 => Float32x4
        ];
        let vertex_attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
        // The 3D pipelines differ in shader, culling, depth and blending.
        struct Kind<'a> {
            label: &'a str,
            module: &'a wgpu::ShaderModule,
            cull_mode: Option<wgpu::Face>,
            depth_write: bool,
            depth_compare: wgpu::CompareFunction,
            blend: Option<wgpu::BlendState>,
            write_mask: wgpu::ColorWrites,
            stencil: wgpu::StencilState,
        }
        let pipeline_3d = |kind: Kind| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(kind.label),
                layout: Some(&self.mesh_layout),
                vertex: wgpu::VertexState {
                    module: kind.module,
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
                    cull_mode: kind.cull_mode,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(kind.depth_write),
                    depth_compare: Some(kind.depth_compare),
                    stencil: kind.stencil,
                    bias: wgpu::DepthBiasState::default(),
                }),
                multisample,
                fragment: Some(wgpu::FragmentState {
                    module: kind.module,
                    entry_point: Some("fs_main"),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format,
                        blend: kind.blend,
                        write_mask: kind.write_mask,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let opaque = |label, cull_mode| Kind {
            label,
            module: &self.mesh_module,
            cull_mode,
            depth_write: true,
            depth_compare: wgpu::CompareFunction::Less,
            blend: None,
            write_mask: wgpu::ColorWrites::ALL,
            stencil: wgpu::StencilState::default(),
        };
        let mesh = pipeline_3d(opaque("mesh", None));
        let primitive = pipeline_3d(opaque("primitive", Some(wgpu::Face::Back)));
        let xray = pipeline_3d(Kind {
            label: "xray",
            module: &self.xray_module,
            cull_mode: Some(wgpu::Face::Back),
            depth_write: false,
            depth_compare: wgpu::CompareFunction::Greater,
            blend: Some(wgpu::BlendState::ALPHA_BLENDING),
            write_mask: wgpu::ColorWrites::ALL,
            stencil: wgpu::StencilState::default(),
        });
        // Two-sided: the nearest surface is wanted whichever way a triangle is wound.
        let ghost_depth = pipeline_3d(Kind {
            label: "ghost depth",
            module: &self.ghost_module,
            cull_mode: None,
            depth_write: true,
            depth_compare: wgpu::CompareFunction::Less,
            blend: None,
            write_mask: wgpu::ColorWrites::empty(),
            stencil: wgpu::StencilState::default(),
        });
        // A sample blends while its stencil is 0 (the pass clears it, the reference is 0) and
        // marks itself blended.
        let once = wgpu::StencilFaceState {
            compare: wgpu::CompareFunction::Equal,
            fail_op: wgpu::StencilOperation::Keep,
            depth_fail_op: wgpu::StencilOperation::Keep,
            pass_op: wgpu::StencilOperation::IncrementClamp,
        };
        let ghost_colour = pipeline_3d(Kind {
            label: "ghost colour",
            module: &self.ghost_module,
            cull_mode: None,
            depth_write: false,
            depth_compare: wgpu::CompareFunction::Equal,
            blend: Some(wgpu::BlendState::ALPHA_BLENDING),
            write_mask: wgpu::ColorWrites::ALL,
            stencil: wgpu::StencilState {
                front: once,
                back: once,
                read_mask: 0xff,
                write_mask: 0xff,
            },
        });
        let overlay_attributes =
            wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x2, 2 => Float32x4];
        let overlay = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("overlay"),
            layout: Some(&self.overlay_layout),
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
            xray,
            ghost_depth,
            ghost_colour,
            overlay,
        });
        built.insert((format, samples), pipelines.clone());
        Ok(pipelines)
    }
}
