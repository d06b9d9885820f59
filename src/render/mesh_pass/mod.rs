//! The 3D pass: every item of a scene as an instance of a unit primitive or of a user mesh,
//! lit by the frame's light; the opaque items first, then the see-through ones (the axes),
//! then the translucent ones (the ghost). A scene's buffers are built once ([`DrawData`]) and drawn from
//! any camera; user meshes are uploaded once and kept while any scene still holds them, so a
//! rebuilt or filtered scene draws the copies already on the GPU.

use std::collections::{BTreeMap, HashMap};
use std::sync::{Arc, Mutex};

use bytemuck::{Pod, Zeroable};
use glam::{Mat3, Mat4};
use wgpu::util::DeviceExt;

use crate::figure::scene::{Geometry, Item, Primitive, Scene, Shading, TriangleMesh};
use crate::figure::style::GHOST_OPACITY;
pub(super) use pipelines::{MeshPass, MeshPipelines};

mod pipelines;

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub(super) struct MeshVertex {
    position: [f32; 3],
    normal: [f32; 3],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub(super) struct InstanceData {
    model: [[f32; 4]; 4],
    normal: [[f32; 3]; 3],
    colour: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub(super) struct FrameUniform {
    pub view_proj: [[f32; 4]; 4],
    pub light: [f32; 4],
    pub eye: [f32; 4],
}

pub(super) struct GpuMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    count: u32,
}

pub(super) fn upload_mesh(device: &wgpu::Device, mesh: &TriangleMesh) -> GpuMesh {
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

/// The GPU copies of the user's meshes, by the mesh they copy. Each entry holds its mesh, so
/// the address it is keyed by cannot be reused while it is there; an entry goes once nothing
/// but the cache holds its mesh (its scenes and mesh library are gone).
#[derive(Default)]
pub(super) struct MeshCache {
    entries: HashMap<usize, (Arc<TriangleMesh>, Arc<GpuMesh>)>,
    uploads: usize,
}

impl MeshCache {
    fn get(&mut self, device: &wgpu::Device, mesh: &Arc<TriangleMesh>) -> Arc<GpuMesh> {
        let uploads = &mut self.uploads;
        self.entries
            .entry(Arc::as_ptr(mesh) as usize)
            .or_insert_with(|| {
                *uploads += 1;
                (mesh.clone(), Arc::new(upload_mesh(device, mesh)))
            })
            .1
            .clone()
    }

    fn evict_unused(&mut self) {
        self.entries
            .retain(|_, (mesh, _)| Arc::strong_count(mesh) > 1);
    }

    /// Meshes uploaded since the renderer was made.
    pub fn uploads(&self) -> usize {
        self.uploads
    }
}

/// The GPU buffers of one scene's items, built once by [`super::Renderer::prepare`] and drawn
/// from any camera: a window redraws them on every mouse move without uploading anything.
pub struct DrawData {
    opaque: Batch,
    /// The [`Shading::SeenThrough`] items (the axes), drawn after the opaque ones: first their
    /// hidden parts over what hides them, then as opaque as the others.
    seen_through: Batch,
    /// The [`Shading::Translucent`] items (the ghost), drawn after the opaque ones.
    translucent: Batch,
}

/// Items drawn by one pair of pipelines.
#[derive(Default)]
struct Batch {
    /// Instances grouped by primitive, in a fixed order so that the same scene always draws
    /// the same way (ties in depth go to the first drawn).
    instances: Vec<(Primitive, wgpu::Buffer, u32)>,
    /// User meshes, each with its instance.
    meshes: Vec<(Arc<GpuMesh>, wgpu::Buffer)>,
}

fn instance(item: &Item) -> InstanceData {
    let linear = Mat3::from_mat4(item.transform);
    // A singular transform (a zero-sized visual) has no normals: the zero matrix makes the
    // shader fall back to a fixed one instead of dividing by zero.
    let determinant = linear.determinant();
    let normal = if determinant.is_finite() && determinant != 0.0 {
        linear.inverse().transpose()
    } else {
        Mat3::ZERO
    };
    // mesh.wgsl reads alpha as lit (1) or flat (0), ghost.wgsl as the opacity; xray.wgsl
    // ignores it.
    let alpha = match item.shading {
        Shading::Lit => 1.0,
        Shading::Flat | Shading::SeenThrough => 0.0,
        Shading::Translucent => GHOST_OPACITY,
    };
    InstanceData {
        model: item.transform.to_cols_array_2d(),
        normal: normal.to_cols_array_2d(),
        colour: item.colour.extend(alpha).to_array(),
    }
}

/// Uploads `items`; meshes come from (and go into) `cache`.
fn batch<'a>(
    device: &wgpu::Device,
    cache: &mut MeshCache,
    items: impl Iterator<Item = &'a Item>,
) -> Batch {
    let mut grouped: BTreeMap<Primitive, Vec<InstanceData>> = BTreeMap::new();
    let mut meshes = Vec::new();
    for item in items {
        let data = instance(item);
        match &item.geometry {
            Geometry::Primitive(p) => grouped.entry(*p).or_default().push(data),
            Geometry::Mesh(mesh) => {
                let gpu = cache.get(device, mesh);
                let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("mesh instance"),
                    contents: bytemuck::bytes_of(&data),
                    usage: wgpu::BufferUsages::VERTEX,
                });
                meshes.push((gpu, buffer));
            }
        }
    }
    let instances = grouped
        .iter()
        .map(|(p, data)| {
            let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("instances"),
                contents: bytemuck::cast_slice(data),
                usage: wgpu::BufferUsages::VERTEX,
            });
            (*p, buffer, data.len() as u32)
        })
        .collect();
    Batch { instances, meshes }
}

/// Uploads the items of `scene`; meshes come from (and go into) `cache`.
pub(super) fn prepare(device: &wgpu::Device, cache: &Mutex<MeshCache>, scene: &Scene) -> DrawData {
    // A poisoned cache only lost an upload count: keep drawing.
    let mut cache = cache
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    let mut shaded = |shading: &[Shading]| {
        batch(
            device,
            &mut cache,
            scene.items.iter().filter(|i| shading.contains(&i.shading)),
        )
    };
    let data = DrawData {
        opaque: shaded(&[Shading::Lit, Shading::Flat]),
        seen_through: shaded(&[Shading::SeenThrough]),
        translucent: shaded(&[Shading::Translucent]),
    };
    cache.evict_unused();
    data
}

fn draw_batch(
    pass: &mut wgpu::RenderPass,
    batch: &Batch,
    primitives: &HashMap<Primitive, GpuMesh>,
    primitive_pipeline: &wgpu::RenderPipeline,
    mesh_pipeline: &wgpu::RenderPipeline,
) {
    pass.set_pipeline(primitive_pipeline);
    for (primitive, buffer, count) in &batch.instances {
        let mesh = &primitives[primitive];
        pass.set_vertex_buffer(0, mesh.vertices.slice(..));
        pass.set_vertex_buffer(1, buffer.slice(..));
        pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..mesh.count, 0, 0..*count);
    }
    pass.set_pipeline(mesh_pipeline);
    for (mesh, instance) in &batch.meshes {
        pass.set_vertex_buffer(0, mesh.vertices.slice(..));
        pass.set_vertex_buffer(1, instance.slice(..));
        pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..mesh.count, 0, 0..1);
    }
}

/// Draws `data` into `pass`: the opaque primitives (back faces culled), the opaque user
/// meshes (two-sided), the see-through items twice, where those hide them and then as opaque
/// items, then the translucent items twice, into depth and then their colour.
pub(super) fn record(
    pass: &mut wgpu::RenderPass,
    data: &DrawData,
    primitives: &HashMap<Primitive, GpuMesh>,
    pipelines: &MeshPipelines,
    frame: &wgpu::BindGroup,
) {
    pass.set_bind_group(0, frame, &[]);
    draw_batch(
        pass,
        &data.opaque,
        primitives,
        &pipelines.primitive,
        &pipelines.mesh,
    );
    // Before the see-through items' own depth: one hides none of its own parts, nor another
    // (a calibrated axis on its nominal one), only what the opaque items hide is X-rayed, and
    // their second, opaque draw covers the X-ray wherever they are seen.
    draw_batch(
        pass,
        &data.seen_through,
        primitives,
        &pipelines.xray,
        &pipelines.xray,
    );
    draw_batch(
        pass,
        &data.seen_through,
        primitives,
        &pipelines.primitive,
        &pipelines.mesh,
    );
    if data.translucent.instances.is_empty() && data.translucent.meshes.is_empty() {
        return;
    }
    for pipeline in [&pipelines.ghost_depth, &pipelines.ghost_colour] {
        draw_batch(pass, &data.translucent, primitives, pipeline, pipeline);
    }
}

/// The view-projection matrix and light of a frame, as the shader takes them.
pub(super) fn frame_uniform(view_proj: Mat4, light: glam::Vec3, eye: glam::Vec3) -> FrameUniform {
    FrameUniform {
        view_proj: view_proj.to_cols_array_2d(),
        light: light.normalize().extend(0.0).to_array(),
        eye: eye.extend(1.0).to_array(),
    }
}
