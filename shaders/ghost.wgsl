// The ghost: translucent, lit triangles (the calibrated robot over the nominal one), drawn
// after everything opaque in two pipelines of this one shader: first into depth only, then
// colour blended where the fragment is that nearest depth (see render/pipelines.rs). The
// frame uniforms, the vertex and instance layouts (mesh.wgsl's; here alpha is the opacity)
// and the shared transforms are lit_prelude.wgsl's, which the renderer puts before this file.

// How far (m) the ghost is pushed away from the camera: a ghost link the calibration did not
// move lies on its nominal link, and must lose that tie everywhere instead of speckling it.
const TIE_OFFSET_M: f32 = 0.001;

struct Varyings {
    // Invariant: the depth pass and the colour pass must compute the very same depth.
    @builtin(position) @invariant clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) colour: vec4<f32>,
};

@vertex
fn vs_main(v: Vertex, i: Instance) -> Varyings {
    let world = world_position(v, i).xyz;
    let away = world - frame.eye.xyz;
    let length_away = length(away);
    let pushed = select(world, world + away / length_away * TIE_OFFSET_M, length_away > 1e-6);
    var out: Varyings;
    out.clip = frame.view_proj * vec4<f32>(pushed, 1.0);
    out.world = world;
    out.normal = world_normal(v, i);
    out.colour = i.colour;
    return out;
}

@fragment
fn fs_main(in: Varyings) -> @location(0) vec4<f32> {
    let to_eye = normalize(frame.eye.xyz - in.world);
    let facing = two_sided_normal(in.normal, to_eye);
    let key = max(dot(facing, frame.light.xyz), 0.0);
    let shade = 0.45 + 0.55 * key;
    // Edge-on surfaces (the outline) a little more opaque, so that the ghost's shape reads
    // where it only tints what is behind it.
    let edge = pow(1.0 - max(dot(facing, to_eye), 0.0), 2.0);
    let alpha = in.colour.a + (1.0 - in.colour.a) * 0.5 * edge;
    return vec4<f32>(in.colour.rgb * shade, alpha);
}
