//! The 2D layer of a figure, laid out in pixels over the 3D drawing: joint labels at their
//! projected anchors (placed clear of each other, of the title and legend and of what the
//! scene keeps clear, with a leader line back to the anchor when pushed away from it), the
//! legend, the scale bar and the title. The
//! renderer draws the shapes; only the text's width is asked of it ([`TextMetrics`]).

use super::scene::{Camera, Scene};
use super::style::{LABEL_PX, LEGEND_PX, TEXT_INK, TITLE_PX};

/// How wide text is, as the renderer's font draws it.
pub trait TextMetrics {
    /// Width in pixels of `text` at `size` pixels high.
    fn width(&self, text: &str, size: f32) -> f32;
}

/// A flat rectangle or a line of text, in pixels (x right, y down), colours linear RGBA.
#[derive(Debug, Clone, PartialEq)]
pub enum OverlayShape {
    Rect {
        min: [f32; 2],
        max: [f32; 2],
        colour: [f32; 4],
    },
    /// A straight line from `from` to `to`, `width` pixels thick (a leader line).
    Line {
        from: [f32; 2],
        to: [f32; 2],
        width: f32,
        colour: [f32; 4],
    },
    /// Text whose top-left corner is at `origin`, `size` pixels high.
    Text {
        text: String,
        origin: [f32; 2],
        size: f32,
        colour: [f32; 4],
    },
}

fn ink() -> [f32; 4] {
    TEXT_INK.extend(1.0).to_array()
}

fn rect(out: &mut Vec<OverlayShape>, min: [f32; 2], max: [f32; 2], colour: [f32; 4]) {
    out.push(OverlayShape::Rect { min, max, colour });
}

fn text(out: &mut Vec<OverlayShape>, text: &str, origin: [f32; 2], size: f32, colour: [f32; 4]) {
    out.push(OverlayShape::Text {
        text: text.to_string(),
        origin,
        size,
        colour,
    });
}

/// A bar of a round length (true at the camera target, where perspective is least misleading)
/// at the bottom right, about a tenth of the image wide.
fn scale_bar(
    out: &mut Vec<OverlayShape>,
    metrics: &dyn TextMetrics,
    camera: &Camera,
    width: u32,
    height: u32,
    radius: f32,
    scale: f32,
) {
    let (Some(a), Some(b)) = (
        camera.project(camera.target, width, height, radius),
        camera.project(camera.target + camera.right(), width, height, radius),
    ) else {
        return;
    };
    let pixels_per_metre = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
    if !(pixels_per_metre.is_finite() && pixels_per_metre > 0.0) {
        return;
    }
    let wanted = width as f32 * 0.1 / pixels_per_metre;
    let Some(&metres) = [0.01f32, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0]
        .iter()
        .min_by(|x, y| ((*x / wanted).ln().abs()).total_cmp(&(*y / wanted).ln().abs()))
    else {
        return;
    };
    let length = metres * pixels_per_metre;
    let (x1, y) = (width as f32 - 30.0 * scale, height as f32 - 30.0 * scale);
    let x0 = x1 - length;
    rect(out, [x0, y - 3.0 * scale], [x1, y + 3.0 * scale], ink());
    for x in [x0, x1 - 3.0 * scale] {
        rect(
            out,
            [x, y - 10.0 * scale],
            [x + 3.0 * scale, y + 3.0 * scale],
            ink(),
        );
    }
    let label = if metres < 1.0 {
        format!("{:.0} mm", metres * 1000.0)
    } else {
        format!("{metres:.0} m")
    };
    let size = LEGEND_PX * scale;
    let w = metrics.width(&label, size);
    text(
        out,
        &label,
        [x0 + (length - w) * 0.5, y - size - 12.0 * scale],
        size,
        ink(),
    );
}

/// A rectangle in pixels (x right, y down).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    pub min: [f32; 2],
    pub max: [f32; 2],
}

impl Rect {
    fn new(min: [f32; 2], size: [f32; 2]) -> Rect {
        Rect {
            min,
            max: [min[0] + size[0], min[1] + size[1]],
        }
    }

    /// The area this and `other` share (0 when they only touch).
    pub fn overlap(&self, other: &Rect) -> f32 {
        let w = self.max[0].min(other.max[0]) - self.min[0].max(other.min[0]);
        let h = self.max[1].min(other.max[1]) - self.min[1].max(other.min[1]);
        w.max(0.0) * h.max(0.0)
    }

    /// Whether the disc of `radius` pixels about `centre` reaches into the rectangle.
    pub fn touches_disc(&self, centre: [f32; 2], radius: f32) -> bool {
        let dx = centre[0] - centre[0].clamp(self.min[0], self.max[0]);
        let dy = centre[1] - centre[1].clamp(self.min[1], self.max[1]);
        dx * dx + dy * dy < radius * radius
    }

    /// How far `point` is from the rectangle (0 inside it).
    pub fn distance(&self, point: [f32; 2]) -> f32 {
        let dx = point[0] - point[0].clamp(self.min[0], self.max[0]);
        let dy = point[1] - point[1].clamp(self.min[1], self.max[1]);
        (dx * dx + dy * dy).sqrt()
    }

    /// Where the segment from `outside` (a point outside the rectangle) to its centre
    /// crosses its edge.
    pub fn edge_towards(&self, outside: [f32; 2]) -> [f32; 2] {
        let centre = [
            (self.min[0] + self.max[0]) * 0.5,
            (self.min[1] + self.max[1]) * 0.5,
        ];
        let half = [
            (self.max[0] - self.min[0]) * 0.5,
            (self.max[1] - self.min[1]) * 0.5,
        ];
        let d = [outside[0] - centre[0], outside[1] - centre[1]];
        // The largest fraction of `d` from the centre that stays inside on both axes.
        let t = (0..2)
            .map(|i| {
                if d[i] == 0.0 {
                    f32::INFINITY
                } else {
                    half[i] / d[i].abs()
                }
            })
            .fold(1.0, f32::min);
        [centre[0] + d[0] * t, centre[1] + d[1] * t]
    }

    /// How much of the rectangle lies outside a `width` x `height` image.
    fn outside(&self, width: f32, height: f32) -> f32 {
        let area = (self.max[0] - self.min[0]) * (self.max[1] - self.min[1]);
        area - self.overlap(&Rect {
            min: [0.0, 0.0],
            max: [width, height],
        })
    }
}

/// A joint label where it was placed: its backing panel, its text's top-left corner, and
/// the leader line from its anchor to the panel's edge when the panel does not sit next to
/// the anchor.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacedLabel {
    pub text: String,
    pub panel: Rect,
    pub origin: [f32; 2],
    pub size: f32,
    /// From the anchor (on screen) to where the line meets the panel.
    pub leader: Option<([f32; 2], [f32; 2])>,
}

/// Leader lines: a neutral dark grey, so that one reads as a pointer whatever the label's
/// ink, over the light background and the coloured axes alike; on a thin halo of the
/// panels' white, for the dark links.
pub const LEADER: [f32; 4] = [0.09, 0.09, 0.1, 1.0];
/// A leader's width at a 1080-pixel-high image (other sizes scale with the height), and the
/// thinnest it gets: below about a pixel a line breaks up into dots.
const LEADER_PX: f32 = 2.0;
const LEADER_MIN_PX: f32 = 1.25;

/// A figure's overlay: the shapes to draw, and where its labels went.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureLayout {
    pub shapes: Vec<OverlayShape>,
    pub labels: Vec<PlacedLabel>,
    /// The keep-clear points of the scene on screen: centre and radius, pixels.
    pub keep_clear: Vec<([f32; 2], f32)>,
}

/// What a label's or the title's backing panel is: nearly opaque white, so that dark ink on it
/// reads the same over a black robot base and over the light background, with a thin grey
/// rim that shows its edge on white.
pub const PANEL: [f32; 4] = [1.0, 1.0, 1.0, 0.92];
const PANEL_RIM: [f32; 4] = [0.25, 0.25, 0.28, 0.45];

/// A backing panel with its rim, `rim` pixels wide, inside `r`.
fn panel(out: &mut Vec<OverlayShape>, r: &Rect, rim: f32) {
    rect(out, r.min, r.max, PANEL_RIM);
    rect(
        out,
        [r.min[0] + rim, r.min[1] + rim],
        [r.max[0] - rim, r.max[1] - rim],
        PANEL,
    );
}

/// Where shapes cover the image: rectangles as they are, text as its line's box.
fn extents(shapes: &[OverlayShape], metrics: &dyn TextMetrics) -> Vec<Rect> {
    shapes
        .iter()
        .map(|shape| match shape {
            OverlayShape::Rect { min, max, .. } => Rect {
                min: *min,
                max: *max,
            },
            OverlayShape::Line { from, to, .. } => Rect {
                min: [from[0].min(to[0]), from[1].min(to[1])],
                max: [from[0].max(to[0]), from[1].max(to[1])],
            },
            OverlayShape::Text {
                text, origin, size, ..
            } => Rect::new(*origin, [metrics.width(text, *size), *size]),
        })
        .collect()
}

/// The panel's top-left corners to try for a label of `size` (panel pixels) at `anchor`, in
/// order of preference: up and right of it (where labels always went), the other diagonals,
/// beside, above and below; then the same one and two panels further out.
fn candidates(anchor: [f32; 2], size: [f32; 2], gap: f32) -> Vec<[f32; 2]> {
    let [x, y] = anchor;
    let [w, h] = size;
    (0..3)
        .flat_map(|ring| {
            let dx = gap + ring as f32 * (w + gap);
            let dy = gap + ring as f32 * (h + gap);
            [
                [x + dx, y - dy - h],
                [x - dx - w, y - dy - h],
                [x + dx, y + dy],
                [x - dx - w, y + dy],
                [x + dx, y - h * 0.5],
                [x - dx - w, y - h * 0.5],
                [x - w * 0.5, y - dy - h],
                [x - w * 0.5, y + dy],
            ]
        })
        .collect()
}

/// The labels, legend, scale bar and title of `scene` seen by `camera` in a `width` x
/// `height` image; `radius` bounds the scene (see [`Camera::view_projection`]).
///
/// The legend, scale bar and title go where they always go; the title on a backing panel,
/// since it may sit over anything. Each label then takes the first of its [`candidates`]
/// that stays inside the image and clear of those, of the labels placed before it and of the
/// scene's keep-clear points (a cube's survey targets); when none is, the one that covers
/// least. Labels sit on backing panels too. A label further from its anchor than the nearest
/// candidates (two gaps) gets a leader line from the anchor to its panel's edge, aimed at the
/// panel's centre so that it stops at the panel and never crosses it. The leaders are drawn
/// first, under every panel, so that one passing behind another label leaves it legible.
pub fn figure_layout(
    scene: &Scene,
    camera: &Camera,
    width: u32,
    height: u32,
    radius: f32,
    metrics: &dyn TextMetrics,
) -> FigureLayout {
    let scale = height as f32 / 1080.0;
    let mut out = Vec::new();
    if !scene.legend.is_empty() {
        let size = LEGEND_PX * scale;
        let line = size * 1.45;
        let swatch = size * 1.6;
        let widest = scene
            .legend
            .iter()
            .map(|e| metrics.width(&e.text, size))
            .fold(0.0, f32::max);
        let (x0, y0) = (18.0 * scale, 18.0 * scale);
        rect(
            &mut out,
            [x0, y0],
            [
                x0 + swatch + widest + 30.0 * scale,
                y0 + line * scene.legend.len() as f32 + 14.0 * scale,
            ],
            [1.0, 1.0, 1.0, 0.85],
        );
        for (i, entry) in scene.legend.iter().enumerate() {
            let y = y0 + 7.0 * scale + line * i as f32;
            rect(
                &mut out,
                [x0 + 10.0 * scale, y + size * 0.35],
                [x0 + 10.0 * scale + swatch, y + size * 0.35 + 6.0 * scale],
                entry.colour.extend(1.0).to_array(),
            );
            text(
                &mut out,
                &entry.text,
                [x0 + swatch + 20.0 * scale, y],
                size,
                ink(),
            );
        }
    }
    if scene.scale_bar {
        scale_bar(&mut out, metrics, camera, width, height, radius, scale);
    }
    if let Some(title) = &scene.title {
        let size = TITLE_PX * scale;
        let w = metrics.width(title, size);
        let origin = [
            (width as f32 - w) * 0.5,
            height as f32 - size - 16.0 * scale,
        ];
        let pad = [12.0 * scale, 6.0 * scale];
        panel(
            &mut out,
            &Rect {
                min: [origin[0] - pad[0], origin[1] - pad[1]],
                max: [origin[0] + w + pad[0], origin[1] + size + pad[1] * 1.5],
            },
            1.5 * scale,
        );
        text(&mut out, title, origin, size, ink());
    }
    let mut taken = extents(&out, metrics);
    let keep_clear: Vec<([f32; 2], f32)> = scene
        .keep_clear
        .iter()
        .filter_map(|k| {
            let centre = camera.project(k.centre, width, height, radius)?;
            let edge =
                camera.project(k.centre + camera.right() * k.radius, width, height, radius)?;
            let r = ((edge.0 - centre.0).powi(2) + (edge.1 - centre.1).powi(2)).sqrt();
            Some(([centre.0, centre.1], r + 4.0 * scale))
        })
        .collect();
    let mut labels = Vec::new();
    let mut leaders = Vec::new();
    let gap = 8.0 * scale;
    for label in &scene.labels {
        let Some((x, y)) = camera.project(label.anchor, width, height, radius) else {
            continue;
        };
        let size = LABEL_PX * scale;
        let pad = [5.0 * scale, 3.0 * scale];
        let box_size = [
            metrics.width(&label.text, size) + 2.0 * pad[0],
            size + 2.5 * pad[1],
        ];
        let cost = |r: &Rect| {
            let covered: f32 = taken.iter().map(|t| t.overlap(r)).sum();
            let targets = keep_clear
                .iter()
                .filter(|(c, radius)| r.touches_disc(*c, *radius))
                .count();
            covered + r.outside(width as f32, height as f32) + targets as f32 * 1e6
        };
        let tried: Vec<(Rect, f32)> = candidates([x, y], box_size, gap)
            .into_iter()
            .map(|min| {
                let r = Rect::new(min, box_size);
                (r, cost(&r))
            })
            .collect();
        let Some((chosen, _)) = tried
            .iter()
            .find(|(_, c)| *c == 0.0)
            .or_else(|| tried.iter().min_by(|a, b| a.1.total_cmp(&b.1)))
        else {
            continue;
        };
        let chosen = *chosen;
        taken.push(chosen);
        let leader =
            (chosen.distance([x, y]) > 2.0 * gap).then(|| ([x, y], chosen.edge_towards([x, y])));
        if let Some((from, to)) = leader {
            let width = (LEADER_PX * scale).max(LEADER_MIN_PX);
            // A halo of the panels' white under the line, so it shows over a dark link too.
            for (width, colour) in [(width + 2.0 * scale.max(0.5), PANEL), (width, LEADER)] {
                leaders.push(OverlayShape::Line {
                    from,
                    to,
                    width,
                    colour,
                });
            }
        }
        labels.push(PlacedLabel {
            text: label.text.clone(),
            panel: chosen,
            origin: [chosen.min[0] + pad[0], chosen.min[1] + pad[1]],
            size,
            leader,
        });
        panel(&mut out, &chosen, 1.5 * scale);
        text(
            &mut out,
            &label.text,
            [chosen.min[0] + pad[0], chosen.min[1] + pad[1]],
            size,
            label.colour.extend(1.0).to_array(),
        );
    }
    leaders.append(&mut out);
    FigureLayout {
        shapes: leaders,
        labels,
        keep_clear,
    }
}
