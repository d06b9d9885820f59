// The X-ray: the parts of the see-through items (the joint axes) that opaque items hide,
// blended over what hides them in their flat colour, so that an axis inside a link still
// reads, fainter, as inside it (render/pipelines.rs draws only where something opaque is
// nearer). The frame uniforms, the vertex and instance layouts (mesh.wgsl's; alpha unused
// here) and the shared transforms are lit_prelude.wgsl's, which the renderer puts before this.

// How much of the axis colour covers the link over it: enough for the axis's hue to read on
// a grey link, little enough that the link stays in front.
const XRAY_OPACITY: f32 = 0.4;

struct Varyings {
    @builtin(position) clip: vec4<f32>,
    @location(0) colour: vec4<f32>,
};

@vertex
fn vs_main(v: Vertex, i: Instance) -> Varyings {
    var out: Varyings;
    out.clip = frame.view_proj * world_position(v, i);
    out.colour = i.colour;
    return out;
}

@fragment
fn fs_main(in: Varyings) -> @location(0) vec4<f32> {
    return vec4<f32>(in.colour.rgb, XRAY_OPACITY);
}
