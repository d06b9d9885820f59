//! The 2D pass: a figure's overlay shapes (labels, legend, scale bar, title, panel, leader
//! lines) as textured quads over the 3D drawing, glyphs from the atlas, solid rectangles and
//! lines from its fully covered corner.

use std::sync::Arc;

use bytemuck::{Pod, Zeroable};

use super::RenderError;
use super::glyphs::{Atlas, Quad};
use super::pipelines::{OVERLAY_SHADER, PerTarget, layout, shader, uniform_entry};
use super::targets::DEPTH_FORMAT;
use crate::figure::overlay::OverlayShape;

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub(super) struct OverlayVertex {
    pixel: [f32; 2],
    uv: [f32; 2],
    colour: [f32; 4],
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

/// A line as a quad `width` wide about the segment, its corners turned with it; solid like
/// a rectangle. A segment of no (or no finite) length draws nothing.
fn push_line(
    out: &mut Vec<OverlayVertex>,
    from: [f32; 2],
    to: [f32; 2],
    width: f32,
    solid: &Quad,
    colour: [f32; 4],
) {
    let d = [to[0] - from[0], to[1] - from[1]];
    let length = (d[0] * d[0] + d[1] * d[1]).sqrt();
    if !(length.is_finite() && length > 0.0) {
        return;
    }
    let n = [-d[1] / length * width * 0.5, d[0] / length * width * 0.5];
    // The middle of the solid block, well inside its full coverage.
    let uv = [
        (solid.uv_min[0] + solid.uv_max[0]) * 0.5,
        (solid.uv_min[1] + solid.uv_max[1]) * 0.5,
    ];
    let v = |p: [f32; 2], side: f32| OverlayVertex {
        pixel: [p[0] + n[0] * side, p[1] + n[1] * side],
        uv,
        colour,
    };
    let (a, b, c, e) = (v(from, 1.0), v(to, 1.0), v(to, -1.0), v(from, -1.0));
    out.extend([a, b, c, a, c, e]);
}

/// Two triangles a rectangle, a line or a glyph, in the order the shapes come.
pub(super) fn vertices(shapes: &[OverlayShape], atlas: &Atlas) -> Vec<OverlayVertex> {
    let mut out = Vec::new();
    for shape in shapes {
        match shape {
            OverlayShape::Rect { min, max, colour } => {
                push_quad(&mut out, &atlas.solid(*min, *max), *colour)
            }
            OverlayShape::Line {
                from,
                to,
                width,
                colour,
            } => push_line(
                &mut out,
                *from,
                *to,
                *width,
                &atlas.solid(*from, *to),
                *colour,
            ),
            OverlayShape::Text {
                text,
                origin,
                size,
                colour,
            } => {
                for q in atlas.layout(text, *origin, *size) {
                    push_quad(&mut out, &q, *colour);
                }
            }
        }
    }
    out
}

/// The overlay's shader and layouts, made once with the renderer, and its pipeline for each
/// colour format and sample count drawn into so far.
pub(super) struct OverlayPass {
    module: wgpu::ShaderModule,
    /// The overlay binds the screen size, the glyph atlas and its sampler.
    pub bind_layout: wgpu::BindGroupLayout,
    layout: wgpu::PipelineLayout,
    built: PerTarget<wgpu::RenderPipeline>,
}

impl OverlayPass {
    pub fn new(device: &wgpu::Device) -> Self {
        let bind_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("overlay"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::VERTEX),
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
        OverlayPass {
            module: shader(device, "overlay.wgsl", OVERLAY_SHADER),
            layout: layout(device, "overlay", &bind_layout),
            bind_layout,
            built: PerTarget::default(),
        }
    }

    /// The pipeline drawing into `format` with `samples` per pixel, built on first use:
    /// alpha blended over the 3D drawing, depth ignored.
    pub fn pipeline(
        &self,
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        samples: u32,
    ) -> Result<Arc<wgpu::RenderPipeline>, RenderError> {
        self.built.get(format, samples, || {
            let attributes =
                wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x2, 2 => Float32x4];
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("overlay"),
                layout: Some(&self.layout),
                vertex: wgpu::VertexState {
                    module: &self.module,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: std::mem::size_of::<OverlayVertex>() as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &attributes,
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
                multisample: wgpu::MultisampleState {
                    count: samples,
                    ..Default::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module: &self.module,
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
            })
        })
    }
}
