// Lit, opaque triangles: robot links, axes, markers, the cube, the grid. The frame uniforms,
// the vertex and instance layouts and the shared transforms are lit_prelude.wgsl's, which the
// renderer puts before this file.

struct Varyings {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) colour: vec4<f32>,
};

@vertex
fn vs_main(v: Vertex, i: Instance) -> Varyings {
    let world = world_position(v, i);
    var out: Varyings;
    out.clip = frame.view_proj * world;
    out.world = world.xyz;
    out.normal = world_normal(v, i);
    out.colour = i.colour;
    return out;
}

@fragment
fn fs_main(in: Varyings) -> @location(0) vec4<f32> {
    if in.colour.a < 0.5 {
        return vec4<f32>(in.colour.rgb, 1.0);
    }
    let to_eye = normalize(frame.eye.xyz - in.world);
    let facing = two_sided_normal(in.normal, to_eye);
    let key = max(dot(facing, frame.light.xyz), 0.0);
    // A sky-ground hemisphere fill so that shadowed sides keep their shape.
    let hemisphere = 0.5 + 0.5 * facing.z;
    let fill = mix(0.18, 0.38, hemisphere);
    let rim = pow(1.0 - max(dot(facing, to_eye), 0.0), 3.0) * 0.15;
    let shade = fill + 0.62 * key + rim;
    return vec4<f32>(in.colour.rgb * shade, 1.0);
}
