//! The 2D layer of a figure, laid out in pixels over the 3D drawing: joint labels at their
//! projected anchors, the legend, the scale bar and the title. The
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

/// The labels, legend, scale bar and title of `scene` seen by `camera` in a `width` x
/// `height` image; `radius` bounds the scene (see [`Camera::view_projection`]).
pub fn figure_overlay(
    scene: &Scene,
    camera: &Camera,
    width: u32,
    height: u32,
    radius: f32,
    metrics: &dyn TextMetrics,
) -> Vec<OverlayShape> {
    let scale = height as f32 / 1080.0;
    let mut out = Vec::new();
    for label in &scene.labels {
        if let Some((x, y)) = camera.project(label.anchor, width, height, radius) {
            let size = LABEL_PX * scale;
            let w = metrics.width(&label.text, size);
            let origin = [x + 8.0 * scale, y - size - 6.0 * scale];
            rect(
                &mut out,
                [origin[0] - 4.0 * scale, origin[1] - 2.0 * scale],
                [origin[0] + w + 4.0 * scale, origin[1] + size + 4.0 * scale],
                [1.0, 1.0, 1.0, 0.75],
            );
            text(
                &mut out,
                &label.text,
                origin,
                size,
                label.colour.extend(1.0).to_array(),
            );
        }
    }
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
        text(
            &mut out,
            title,
            [
                (width as f32 - w) * 0.5,
                height as f32 - size - 16.0 * scale,
            ],
            size,
            ink(),
        );
    }
    out
}
