// Screen-space overlay: text and flat panels drawn over the 3D scene, from one R8 atlas of
// glyph coverage (a fully covered texel serves flat panels). Positions come in pixels.

struct Screen {
    // xy: target size in pixels.
    size: vec4<f32>,
};

@group(0) @binding(0) var<uniform> screen: Screen;
@group(0) @binding(1) var atlas: texture_2d<f32>;
@group(0) @binding(2) var atlas_sampler: sampler;

struct Vertex {
    @location(0) pixel: vec2<f32>,
    @location(1) uv: vec2<f32>,
    // Linear RGBA, straight alpha.
    @location(2) colour: vec4<f32>,
};

struct Varyings {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) colour: vec4<f32>,
};

@vertex
fn vs_main(v: Vertex) -> Varyings {
    var out: Varyings;
    let ndc = vec2<f32>(v.pixel.x / screen.size.x * 2.0 - 1.0, 1.0 - v.pixel.y / screen.size.y * 2.0);
    out.clip = vec4<f32>(ndc, 0.0, 1.0);
    out.uv = v.uv;
    out.colour = v.colour;
    return out;
}

@fragment
fn fs_main(in: Varyings) -> @location(0) vec4<f32> {
    let coverage = textureSample(atlas, atlas_sampler, in.uv).r;
    return vec4<f32>(in.colour.rgb, in.colour.a * coverage);
}
