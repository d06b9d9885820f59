//! Where the camera looks from: presets that frame what a figure shows.

use glam::Vec3;

use super::scene::{Camera, Layer, Scene};

/// Camera presets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    Iso,
    Front,
    Side,
    Top,
    /// Frames the calibrated wrist axes.
    Wrist,
}

impl crate::Choice for View {
    const ALL: &'static [Self] = &[View::Iso, View::Front, View::Side, View::Top, View::Wrist];
    fn name(self) -> &'static str {
        match self {
            View::Iso => "iso",
            View::Front => "front",
            View::Side => "side",
            View::Top => "top",
            View::Wrist => "wrist",
        }
    }
    fn description(self) -> &'static str {
        match self {
            View::Iso => "from the front right, above",
            View::Front => "from the front",
            View::Side => "from the right",
            View::Top => "from above",
            View::Wrist => "the calibrated wrist axes, close up",
        }
    }
}

/// A camera for `view` that frames what is on `layers` with a field of view of `fov_deg`, for
/// an image `aspect` (width / height) wide.
pub fn frame_camera(
    scene: &Scene,
    view: View,
    layers: &[Layer],
    fov_deg: f32,
    aspect: f32,
) -> Camera {
    // The grid is a backdrop: it is drawn, never framed.
    let shown: Vec<Layer> = layers
        .iter()
        .copied()
        .filter(|l| *l != Layer::Grid)
        .collect();
    let (lo, hi) = match (view, scene.wrist) {
        (View::Wrist, Some(wrist)) => wrist,
        _ => scene
            .bounds(&shown)
            .unwrap_or((Vec3::splat(-1.0), Vec3::splat(1.0))),
    };
    let target = (lo + hi) * 0.5;
    let radius = ((hi - lo).length() * 0.5).max(0.05);
    let direction = match view {
        View::Iso | View::Wrist => Vec3::new(1.0, -1.3, 0.75),
        View::Front => Vec3::new(1.0, 0.0, 0.08),
        View::Side => Vec3::new(0.0, -1.0, 0.08),
        View::Top => Vec3::new(0.0, 0.0, 1.0),
    }
    .normalize();
    // Start from the bounding sphere, then move in until the box's corners fill about 88% of
    // the frame in its tighter direction (the sphere leaves boxes small).
    let mut camera = Camera {
        eye: target + direction * radius / (fov_deg.to_radians() * 0.5).sin(),
        target,
        fov_y_deg: fov_deg,
    };
    let (h, w) = (1000u32, (1000.0 * aspect.max(0.1)) as u32);
    for _ in 0..4 {
        let extent = (0..8)
            .filter_map(|i| {
                let corner = Vec3::new(
                    if i & 1 == 0 { lo.x } else { hi.x },
                    if i & 2 == 0 { lo.y } else { hi.y },
                    if i & 4 == 0 { lo.z } else { hi.z },
                );
                camera.project(corner, w, h, radius * 2.0)
            })
            .map(|(x, y)| {
                ((x / w as f32) * 2.0 - 1.0)
                    .abs()
                    .max(((y / h as f32) * 2.0 - 1.0).abs())
            })
            .fold(0.0f32, f32::max);
        if !(extent.is_finite() && extent > 0.0) {
            break;
        }
        let distance = (camera.eye - target).length() * (extent / 0.88).clamp(0.3, 3.0);
        camera.eye = target + direction * distance.max(radius * 0.5);
    }
    camera
}
