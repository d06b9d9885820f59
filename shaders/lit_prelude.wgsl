// Put before mesh.wgsl, xray.wgsl and ghost.wgsl when the renderer loads them
// (render/pipelines.rs), not a pipeline of its own: all three draw the same vertices and instances (render/mesh_pass.rs)
// with the same frame uniforms through one pipeline layout, so those are declared once here,
// with the transforms and the two-sided normal both shade with. Linear colours, sRGB target.

struct Frame {
    view_proj: mat4x4<f32>,
    // xyz: unit direction towards the key light; w unused.
    light: vec4<f32>,
    // xyz: the camera position (the mesh's rim light, the ghost's tie offset).
    eye: vec4<f32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;

struct Vertex {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

// One instance a draw item: its model matrix, the inverse-transpose for normals, a colour.
struct Instance {
    @location(2) model_0: vec4<f32>,
    @location(3) model_1: vec4<f32>,
    @location(4) model_2: vec4<f32>,
    @location(5) model_3: vec4<f32>,
    @location(6) normal_0: vec3<f32>,
    @location(7) normal_1: vec3<f32>,
    @location(8) normal_2: vec3<f32>,
    // rgb linear; a: mesh.wgsl reads 1 lit, 0 unlit (flat colour), ghost.wgsl the opacity.
    @location(9) colour: vec4<f32>,
};

// The vertex in world space, by the instance's model matrix.
fn world_position(v: Vertex, i: Instance) -> vec4<f32> {
    let model = mat4x4<f32>(i.model_0, i.model_1, i.model_2, i.model_3);
    return model * vec4<f32>(v.position, 1.0);
}

// The vertex normal in world space, by the instance's inverse-transpose (not unit length).
fn world_normal(v: Vertex, i: Instance) -> vec3<f32> {
    let normal_matrix = mat3x3<f32>(i.normal_0, i.normal_1, i.normal_2);
    return normal_matrix * v.normal;
}

// The unit normal turned towards the eye: two-sided, so thin geometry seen from behind still
// shades. A degenerate normal (a mesh without usable normals) must not turn the pixel NaN-black.
fn two_sided_normal(normal: vec3<f32>, to_eye: vec3<f32>) -> vec3<f32> {
    let length_n = length(normal);
    let n = select(vec3<f32>(0.0, 0.0, 1.0), normal / length_n, length_n > 1e-8);
    return select(-n, n, dot(n, to_eye) >= 0.0);
}
