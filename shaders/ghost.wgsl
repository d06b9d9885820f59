// The ghost: translucent, lit triangles (the calibrated robot over the nominal one), drawn
// after everything opaque in two pipelines of this one shader: first into depth only, then
// colour blended where the fragment is that nearest depth (see render/pipelines.rs). The
// instance layout is mesh.wgsl's; here alpha is the opacity. Linear colours, sRGB target.

struct Frame {
    view_proj: mat4x4<f32>,
    // xyz: unit direction towards the key light; w unused.
    light: vec4<f32>,
    // xyz: the camera position.
    eye: vec4<f32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;

// How far (m) the ghost is pushed away from the camera: a ghost link the calibration did not
// move lies on its nominal link, and must lose that tie everywhere instead of speckling it.
const TIE_OFFSET_M: f32 = 0.001;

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
    // rgb linear, a: opacity.
    @location(9) colour: vec4<f32>,
};

struct Varyings {
    // Invariant: the depth pass and the colour pass must compute the very same depth.
    @builtin(position) @invariant clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) colour: vec4<f32>,
};

@vertex
fn vs_main(v: Vertex, i: Instance) -> Varyings {
    let model = mat4x4<f32>(i.model_0, i.model_1, i.model_2, i.model_3);
    let normal_matrix = mat3x3<f32>(i.normal_0, i.normal_1, i.normal_2);
    let world = (model * vec4<f32>(v.position, 1.0)).xyz;
    let away = world - frame.eye.xyz;
    let length_away = length(away);
    let pushed = select(world, world + away / length_away * TIE_OFFSET_M, length_away > 1e-6);
    var out: Varyings;
    out.clip = frame.view_proj * vec4<f32>(pushed, 1.0);
    out.world = world;
    out.normal = normal_matrix * v.normal;
    out.colour = i.colour;
    return out;
}

@fragment
fn fs_main(in: Varyings) -> @location(0) vec4<f32> {
    let length_n = length(in.normal);
    let n = select(vec3<f32>(0.0, 0.0, 1.0), in.normal / length_n, length_n > 1e-8);
    let to_eye = normalize(frame.eye.xyz - in.world);
    let facing = select(-n, n, dot(n, to_eye) >= 0.0);
    let key = max(dot(facing, frame.light.xyz), 0.0);
    let shade = 0.45 + 0.55 * key;
    // Edge-on surfaces (the outline) a little more opaque, so that the ghost's shape reads
    // where it only tints what is behind it.
    let edge = pow(1.0 - max(dot(facing, to_eye), 0.0), 2.0);
    let alpha = in.colour.a + (1.0 - in.colour.a) * 0.5 * edge;
    return vec4<f32>(in.colour.rgb * shade, alpha);
}
