//! Text from the bundled font: glyphs rasterised once into a coverage atlas, laid out as quads.

use std::collections::HashMap;

use ab_glyph::{Font, FontRef, PxScale, ScaleFont};

/// Pixel height the atlas is rasterised at; text of other sizes scales its quads.
pub const ATLAS_PX: f32 = 32.0;
const ATLAS_WIDTH: u32 = 1024;
/// A fully covered block at the atlas origin, for flat panels and swatches.
const SOLID: u32 = 4;

/// One glyph's place in the atlas and its metrics at `ATLAS_PX`.
#[derive(Debug, Clone, Copy)]
struct Glyph {
    /// Atlas pixel rectangle: x, y, width, height.
    rect: [u32; 4],
    /// Offset of the rectangle from the pen position (baseline), pixels.
    offset: [f32; 2],
    advance: f32,
}

/// The coverage atlas and the glyph table.
pub struct Atlas {
    pub width: u32,
    pub height: u32,
    /// One byte of coverage per texel.
    pub pixels: Vec<u8>,
    glyphs: HashMap<char, Glyph>,
    ascent: f32,
}

/// A textured quad in pixels: top-left, bottom-right, and the atlas uv of each.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quad {
    pub min: [f32; 2],
    pub max: [f32; 2],
    pub uv_min: [f32; 2],
    pub uv_max: [f32; 2],
}

impl Atlas {
    /// Rasterises printable ASCII and the few symbols figures use.
    pub fn new(font_bytes: &'static [u8]) -> Result<Self, ab_glyph::InvalidFont> {
        let font = FontRef::try_from_slice(font_bytes)?;
        let scaled = font.as_scaled(PxScale::from(ATLAS_PX));
        let characters: Vec<char> = (' '..='~').chain(['°', '±', '×', '·', '–']).collect();
        let mut glyphs = HashMap::new();
        let mut placed: Vec<(char, ab_glyph::OutlinedGlyph, [u32; 4])> = Vec::new();
        let (mut x, mut y, mut row) = (SOLID + 2, 0u32, SOLID + 2);
        for &c in &characters {
            let id = font.glyph_id(c);
            let glyph =
                id.with_scale_and_position(PxScale::from(ATLAS_PX), ab_glyph::point(0.0, 0.0));
            let advance = scaled.h_advance(id);
            match font.outline_glyph(glyph) {
                Some(outlined) => {
                    let bounds = outlined.px_bounds();
                    let (w, h) = (
                        bounds.width().ceil() as u32 + 1,
                        bounds.height().ceil() as u32 + 1,
                    );
                    if x + w + 1 > ATLAS_WIDTH {
                        x = 0;
                        y += row + 1;
                        row = 0;
                    }
                    let rect = [x, y, w, h];
                    glyphs.insert(
                        c,
                        Glyph {
                            rect,
                            offset: [bounds.min.x, bounds.min.y],
                            advance,
                        },
                    );
                    placed.push((c, outlined, rect));
                    x += w + 1;
                    row = row.max(h);
                }
                None => {
                    glyphs.insert(
                        c,
                        Glyph {
                            rect: [0, 0, 0, 0],
                            offset: [0.0, 0.0],
                            advance,
                        },
                    );
                }
            }
        }
        let height = (y + row + 1).next_power_of_two();
        let mut pixels = vec![0u8; (ATLAS_WIDTH * height) as usize];
        for py in 0..SOLID {
            for px in 0..SOLID {
                pixels[(py * ATLAS_WIDTH + px) as usize] = 255;
            }
        }
        for (_, outlined, [x0, y0, _, _]) in &placed {
            outlined.draw(|gx, gy, coverage| {
                let index = ((y0 + gy) * ATLAS_WIDTH + x0 + gx) as usize;
                if let Some(p) = pixels.get_mut(index) {
                    *p = (coverage.clamp(0.0, 1.0) * 255.0).round() as u8;
                }
            });
        }
        Ok(Atlas {
            width: ATLAS_WIDTH,
            height,
            pixels,
            glyphs,
            ascent: scaled.ascent(),
        })
    }

    fn uv(&self, x: f32, y: f32) -> [f32; 2] {
        [x / self.width as f32, y / self.height as f32]
    }

    /// A quad of solid coverage over a pixel rectangle.
    pub fn solid(&self, min: [f32; 2], max: [f32; 2]) -> Quad {
        let centre = SOLID as f32 * 0.5;
        Quad {
            min,
            max,
            uv_min: self.uv(centre - 0.5, centre - 0.5),
            uv_max: self.uv(centre + 0.5, centre + 0.5),
        }
    }

    /// Width in pixels of `text` at `size` pixels.
    pub fn measure(&self, text: &str, size: f32) -> f32 {
        let scale = size / ATLAS_PX;
        text.chars()
            .map(|c| {
                self.glyphs
                    .get(&c)
                    .or(self.glyphs.get(&'?'))
                    .map_or(0.0, |g| g.advance)
            })
            .sum::<f32>()
            * scale
    }

    /// Quads for `text` with its top-left corner at `origin`, `size` pixels high.
    pub fn layout(&self, text: &str, origin: [f32; 2], size: f32) -> Vec<Quad> {
        let scale = size / ATLAS_PX;
        let baseline = origin[1] + self.ascent * scale;
        let mut pen = origin[0];
        let mut quads = Vec::new();
        for c in text.chars() {
            let Some(glyph) = self.glyphs.get(&c).or(self.glyphs.get(&'?')) else {
                continue;
            };
            let [x, y, w, h] = glyph.rect;
            if w > 0 {
                let min = [
                    pen + glyph.offset[0] * scale,
                    baseline + glyph.offset[1] * scale,
                ];
                quads.push(Quad {
                    min,
                    max: [min[0] + w as f32 * scale, min[1] + h as f32 * scale],
                    uv_min: self.uv(x as f32, y as f32),
                    uv_max: self.uv((x + w) as f32, (y + h) as f32),
                });
            }
            pen += glyph.advance * scale;
        }
        quads
    }
}

impl crate::figure::overlay::TextMetrics for Atlas {
    fn width(&self, text: &str, size: f32) -> f32 {
        self.measure(text, size)
    }
}
