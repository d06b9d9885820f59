//! What the passes share to build their pipelines: the WGSL of every pipeline, and the cache
//! a pass keeps its pipelines in, one set for each colour format and sample count drawn into
//! (offscreen images are `Rgba8UnormSrgb` at 4 samples, window surfaces often
//! `Bgra8UnormSrgb`, at 1 sample while the camera moves). Each pass ([`super::mesh_pass`],
//! [`super::overlay_pass`]) makes its shaders and layouts once with the renderer, and its
//! pipelines on first use of a format and sample count.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use super::RenderError;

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

/// A pass's pipelines, `P`, by the colour format and sample count they draw into.
pub(super) struct PerTarget<P> {
    built: Mutex<HashMap<(wgpu::TextureFormat, u32), Arc<P>>>,
}

impl<P> Default for PerTarget<P> {
    fn default() -> Self {
        PerTarget {
            built: Mutex::new(HashMap::new()),
        }
    }
}

impl<P> PerTarget<P> {
    /// The pipelines drawing into `format` with `samples` per pixel, built by `build` on
    /// first use.
    pub fn get(
        &self,
        format: wgpu::TextureFormat,
        samples: u32,
        build: impl FnOnce() -> P,
    ) -> Result<Arc<P>, RenderError> {
        let mut built = self.built.lock().map_err(|_| RenderError::Poisoned)?;
        Ok(built
            .entry((format, samples))
            .or_insert_with(|| Arc::new(build()))
            .clone())
    }
}

/// A shader module of `source` (WGSL).
pub(super) fn shader(
    device: &wgpu::Device,
    label: &str,
    source: &'static str,
) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    })
}

/// A pipeline layout binding `bind` at group 0.
pub(super) fn layout(
    device: &wgpu::Device,
    label: &str,
    bind: &wgpu::BindGroupLayout,
) -> wgpu::PipelineLayout {
    device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &[Some(bind)],
        immediate_size: 0,
    })
}

/// A uniform buffer's binding at `binding`, seen by the shader `visibility`.
pub(super) fn uniform_entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}
