//! The 2D pass: a figure's overlay shapes (labels, legend, scale bar, title, panel, leader
//! lines) as textured quads over the 3D drawing, glyphs from the atlas, solid rectangles and
//! lines from its fully covered corner.

use bytemuck::{Pod, Zeroable};

use super::text::{Atlas, Quad};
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
