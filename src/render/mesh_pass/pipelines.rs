//! The mesh pass's pipelines: the lit mesh and primitive pipelines, the X-ray of the axes
//! (see [`MeshPipelines::xray`]) and the translucent ghost (see
//! [`MeshPipelines::ghost_colour`]), for each colour format and sample count drawn into.

use std::sync::Arc;

use super::{InstanceData, MeshVertex};
use crate::render::RenderError;
use crate::render::pipelines::{
    GHOST_SHADER, MESH_SHADER, PerTarget, XRAY_SHADER, layout, shader, uniform_entry,
};
use crate::render::targets::DEPTH_FORMAT;

/// The pipelines [`super::record`] draws with, into one colour format at one sample count.
pub(in crate::render) struct MeshPipelines {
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
    /// The translucent items' depth, no colour: the first half of
    /// [`MeshPipelines::ghost_colour`].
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
}

/// The mesh pass's shaders and layouts, made once with the renderer, and its pipelines built
/// so far.
pub(in crate::render) struct MeshPass {
    mesh_module: wgpu::ShaderModule,
    ghost_module: wgpu::ShaderModule,
    xray_module: wgpu::ShaderModule,
    /// The pass binds the frame's uniforms.
    pub frame_bind_layout: wgpu::BindGroupLayout,
    layout: wgpu::PipelineLayout,
    built: PerTarget<MeshPipelines>,
}

/// How the 3D pipelines differ: in shader, culling, depth and blending.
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

impl MeshPass {
    pub fn new(device: &wgpu::Device) -> Self {
        let frame_bind_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("frame"),
            entries: &[uniform_entry(0, wgpu::ShaderStages::VERTEX_FRAGMENT)],
        });
        MeshPass {
            mesh_module: shader(device, "mesh.wgsl", MESH_SHADER),
            ghost_module: shader(device, "ghost.wgsl", GHOST_SHADER),
            xray_module: shader(device, "xray.wgsl", XRAY_SHADER),
            layout: layout(device, "mesh", &frame_bind_layout),
            frame_bind_layout,
            built: PerTarget::default(),
        }
    }

    /// The pipelines drawing into `format` with `samples` per pixel, built on first use.
    pub fn pipelines(
        &self,
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        samples: u32,
    ) -> Result<Arc<MeshPipelines>, RenderError> {
        self.built
            .get(format, samples, || self.build(device, format, samples))
    }

    fn build(
        &self,
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        samples: u32,
    ) -> MeshPipelines {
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
        let pipeline = |kind: Kind| self.pipeline(device, format, samples, kind);
        let mesh = pipeline(opaque("mesh", None));
        let primitive = pipeline(opaque("primitive", Some(wgpu::Face::Back)));
        let xray = pipeline(Kind {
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
        let ghost_depth = pipeline(Kind {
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
        let ghost_colour = pipeline(Kind {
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
        MeshPipelines {
            mesh,
            primitive,
            xray,
            ghost_depth,
            ghost_colour,
        }
    }

    /// One 3D pipeline: the unit shapes' or meshes' vertices and the items' instances.
    fn pipeline(
        &self,
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        samples: u32,
        kind: Kind,
    ) -> wgpu::RenderPipeline {
        let instance_attributes = wgpu::vertex_attr_array![
            2 => Float32x4, 3 => Float32x4, 4 => Float32x4, 5 => Float32x4,
            6 => Float32x3, 7 => Float32x3, 8 => Float32x3, 9 => Float32x4
        ];
        let vertex_attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(kind.label),
            layout: Some(&self.layout),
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
            multisample: wgpu::MultisampleState {
                count: samples,
                ..Default::default()
            },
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
    }
}
