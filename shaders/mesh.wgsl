// Lit, opaque triangles: robot links, axes, markers, the cube, the grid. One instance a draw
// item: its model matrix, the inverse-transpose for normals, and a linear RGBA colour. The
// target is sRGB, so colours are written linear and encoded by the hardware.

struct Frame {
    view_proj: mat4x4<f32>,
    // xyz: unit direction towards the key light; w unused.
    light: vec4<f32>,
    // xyz: the camera position, for a little rim light.
    eye: vec4<f32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;

struct Vertex {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

struct Instance {
    @location(2) model_0: vec4<f32>,
    @location(3) model_1: vec4<f32>,
    @location(4) model_2: vec4<f32>,
    @location(5) model_3: vec4<f32>,
    @location(6) normal_0: vec3<f32>,
    @location(7) normal_1: vec3<f32>,
    @location(8) normal_2: vec3<f32>,
    // rgb linear, a: 1 lit, 0 unlit (flat colour).
    @location(9) colour: vec4<f32>,
};

struct Varyings {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) colour: vec4<f32>,
};

@vertex
fn vs_main(v: Vertex, i: Instance) -> Varyings {
    let model = mat4x4<f32>(i.model_0, i.model_1, i.model_2, i.model_3);
    let normal_matrix = mat3x3<f32>(i.normal_0, i.normal_1, i.normal_2);
    let world = model * vec4<f32>(v.position, 1.0);
    var out: Varyings;
    out.clip = frame.view_proj * world;
    out.world = world.xyz;
    out.normal = normal_matrix * v.normal;
    out.colour = i.colour;
    return out;
}

@fragment
fn fs_main(in: Varyings) -> @location(0) vec4<f32> {
    if in.colour.a < 0.5 {
        return vec4<f32>(in.colour.rgb, 1.0);
    }
    // A degenerate normal (a mesh without usable normals) must not turn the pixel NaN-black.
    let length_n = length(in.normal);
    let n = select(vec3<f32>(0.0, 0.0, 1.0), in.normal / length_n, length_n > 1e-8);
    let to_eye = normalize(frame.eye.xyz - in.world);
    // Two-sided: thin geometry seen from behind still shades.
    let facing = select(-n, n, dot(n, to_eye) >= 0.0);
    let key = max(dot(facing, frame.light.xyz), 0.0);
    // A sky-ground hemisphere fill so that shadowed sides keep their shape.
    let hemisphere = 0.5 + 0.5 * facing.z;
    let fill = mix(0.18, 0.38, hemisphere);
    let rim = pow(1.0 - max(dot(facing, to_eye), 0.0), 3.0) * 0.15;
    let shade = fill + 0.62 * key + rim;
    return vec4<f32>(in.colour.rgb * shade, 1.0);
}
