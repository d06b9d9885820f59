//! The 2D pass: a figure's overlay shapes (labels, legend, scale bar, title, panel) as
//! textured quads over the 3D drawing, glyphs from the atlas, solid rectangles from its
//! fully covered corner.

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

/// Two triangles a rectangle, two a glyph, in the order the shapes come.
pub(super) fn vertices(shapes: &[OverlayShape], atlas: &Atlas) -> Vec<OverlayVertex> {
    let mut out = Vec::new();
    for shape in shapes {
        match shape {
            OverlayShape::Rect { min, max, colour } => {
                push_quad(&mut out, &atlas.solid(*min, *max), *colour)
            }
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
