//! Triangle meshes of the unit primitives, with outward normals.

use std::f32::consts::TAU;

use crate::figure::scene::{Primitive, TriangleMesh};

const SEGMENTS: u32 = 24;
const RINGS: u32 = 12;

struct Builder {
    mesh: TriangleMesh,
}

impl Builder {
    fn new() -> Self {
        Builder {
            mesh: TriangleMesh {
                positions: Vec::new(),
                normals: Vec::new(),
                indices: Vec::new(),
            },
        }
    }

    fn vertex(&mut self, p: [f32; 3], n: [f32; 3]) -> u32 {
        self.mesh.positions.push(p);
        self.mesh.normals.push(n);
        self.mesh.positions.len() as u32 - 1
    }

    fn triangle(&mut self, a: u32, b: u32, c: u32) {
        self.mesh.indices.extend([a, b, c]);
    }

    /// A flat disc at height z facing `up` (+1) or down (-1).
    fn disc(&mut self, z: f32, radius: f32, up: f32) {
        let centre = self.vertex([0.0, 0.0, z], [0.0, 0.0, up]);
        let first = self.mesh.positions.len() as u32;
        for s in 0..SEGMENTS {
            let t = s as f32 / SEGMENTS as f32 * TAU;
            self.vertex([radius * t.cos(), radius * t.sin(), z], [0.0, 0.0, up]);
        }
        for s in 0..SEGMENTS {
            let (a, b) = (first + s, first + (s + 1) % SEGMENTS);
            if up > 0.0 {
                self.triangle(centre, a, b);
            } else {
                self.triangle(centre, b, a);
            }
        }
    }
}

fn sphere(b: &mut Builder, segments: u32, rings: u32) {
    for r in 0..=rings {
        let phi = r as f32 / rings as f32 * std::f32::consts::PI;
        for s in 0..=segments {
            let t = s as f32 / segments as f32 * TAU;
            let n = [phi.sin() * t.cos(), phi.sin() * t.sin(), phi.cos()];
            b.vertex(n, n);
        }
    }
    let row = segments + 1;
    for r in 0..rings {
        for s in 0..segments {
            let (a, c) = (r * row + s, (r + 1) * row + s);
            b.triangle(a, c, c + 1);
            b.triangle(a, c + 1, a + 1);
        }
    }
}

/// The side of the unit cylinder, `segments` around.
fn tube(b: &mut Builder, segments: u32) {
    let first = b.mesh.positions.len() as u32;
    for s in 0..segments {
        let t = s as f32 / segments as f32 * TAU;
        let (c, sn) = (t.cos(), t.sin());
        b.vertex([c, sn, -0.5], [c, sn, 0.0]);
        b.vertex([c, sn, 0.5], [c, sn, 0.0]);
    }
    for s in 0..segments {
        let (a0, a1) = (first + 2 * s, first + 2 * s + 1);
        let next = (s + 1) % segments;
        let (b0, b1) = (first + 2 * next, first + 2 * next + 1);
        b.triangle(a0, b0, b1);
        b.triangle(a0, b1, a1);
    }
}

/// The mesh of a unit primitive (see [`Primitive`] for their extents).
pub fn primitive_mesh(primitive: Primitive) -> TriangleMesh {
    let mut b = Builder::new();
    match primitive {
        Primitive::Cube => {
            for axis in 0..3 {
                for sign in [-1.0f32, 1.0] {
                    let mut n = [0.0; 3];
                    n[axis] = sign;
                    let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                    let corner = |du: f32, dv: f32| {
                        let mut p = [0.0; 3];
                        p[axis] = 0.5 * sign;
                        p[u] = 0.5 * du;
                        p[v] = 0.5 * dv;
                        p
                    };
                    let quad: Vec<u32> = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                        .iter()
                        .map(|&(du, dv)| b.vertex(corner(du, dv), n))
                        .collect();
                    if sign > 0.0 {
                        b.triangle(quad[0], quad[1], quad[2]);
                        b.triangle(quad[0], quad[2], quad[3]);
                    } else {
                        b.triangle(quad[0], quad[2], quad[1]);
                        b.triangle(quad[0], quad[3], quad[2]);
                    }
                }
            }
        }
        Primitive::Cylinder => {
            tube(&mut b, SEGMENTS);
            b.disc(0.5, 1.0, 1.0);
            b.disc(-0.5, 1.0, -1.0);
        }
        Primitive::Rod => tube(&mut b, 6),
        Primitive::Sphere => sphere(&mut b, SEGMENTS, RINGS),
        Primitive::SmallSphere => sphere(&mut b, 8, 4),
        Primitive::Cone => {
            // Side normals tilt up by 45 degrees (radius 1, height 1).
            let k = std::f32::consts::FRAC_1_SQRT_2;
            for s in 0..SEGMENTS {
                let t0 = s as f32 / SEGMENTS as f32 * TAU;
                let t1 = (s + 1) as f32 / SEGMENTS as f32 * TAU;
                let tm = (t0 + t1) * 0.5;
                let a = b.vertex([t0.cos(), t0.sin(), 0.0], [k * t0.cos(), k * t0.sin(), k]);
                let c = b.vertex([t1.cos(), t1.sin(), 0.0], [k * t1.cos(), k * t1.sin(), k]);
                let apex = b.vertex([0.0, 0.0, 1.0], [k * tm.cos(), k * tm.sin(), k]);
                b.triangle(a, c, apex);
            }
            b.disc(0.0, 1.0, -1.0);
        }
    }
    b.mesh
}
