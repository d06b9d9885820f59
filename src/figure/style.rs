//! How figures look: the colours (linear RGB) and sizes every figure and legend share.

use glam::Vec3;

pub const NOMINAL: Vec3 = Vec3::new(0.3, 0.04, 0.55);
pub const CALIBRATED: Vec3 = Vec3::new(0.95, 0.28, 0.02);
/// The ghost of the calibrated robot: the calibrated axes' orange, so that the legend needs
/// no new hue, and how much of it covers what is behind (its nearest surface only).
pub const GHOST: Vec3 = CALIBRATED;
pub const GHOST_OPACITY: f32 = 0.45;
pub const PERPENDICULAR: Vec3 = Vec3::new(0.08, 0.08, 0.09);
pub const GRID: Vec3 = Vec3::new(0.55, 0.57, 0.6);
/// Links whose URDF gives no colour.
pub const LINK_DEFAULT: Vec3 = Vec3::new(0.55, 0.55, 0.58);
/// Joint labels. (Two inks for now, as the goldens were drawn; a figure redesign may unify
/// them.)
pub const LABEL_INK: Vec3 = Vec3::new(0.01, 0.01, 0.02);
/// The legend, title, scale bar and panel text.
pub const TEXT_INK: Vec3 = Vec3::new(0.02, 0.02, 0.03);
/// Panel lines that report a problem.
pub const ALERT: Vec3 = Vec3::new(0.75, 0.02, 0.02);
/// Marker arcs and the bracket.
pub const ARC: Vec3 = Vec3::new(0.3, 0.3, 0.3);
pub const BRACKET: Vec3 = Vec3::new(0.08, 0.08, 0.08);
/// Validation markers where they were measured (their misses take the models' colours).
pub const VALIDATION_MARKER: Vec3 = Vec3::new(0.02, 0.45, 0.2);
/// The measurement frame's x, y and z axes at the cube corner.
pub const FRAME_AXES: [Vec3; 3] = [
    Vec3::new(0.8, 0.02, 0.02),
    Vec3::new(0.02, 0.6, 0.02),
    Vec3::new(0.02, 0.1, 0.85),
];

pub const AXIS_LENGTH_M: f32 = 0.7;
pub const NOMINAL_RADIUS_M: f32 = 0.011;
pub const CALIBRATED_RADIUS_M: f32 = 0.007;
/// The rods from a validation marker to its predictions.
pub const ERROR_RADIUS_M: f32 = 0.002;
pub const MARKER_RADIUS_M: f32 = 0.007;
/// A joint axis' arrowhead's radius and length, in shaft radii.
pub const HEAD_RADIUS: f32 = 3.0;
pub const HEAD_LENGTH: f32 = HEAD_RADIUS * 3.5;

/// Text sizes in pixels at a 1080-pixel-high image; other sizes scale with the height.
pub const LABEL_PX: f32 = 26.0;
pub const LEGEND_PX: f32 = 24.0;
pub const TITLE_PX: f32 = 30.0;

/// The colour of pose k of n: a blue-to-yellow ramp.
pub fn pose_colour(k: usize, n: usize) -> Vec3 {
    let t = if n > 1 {
        k as f32 / (n - 1) as f32
    } else {
        0.0
    };
    Vec3::new(0.05, 0.05, 0.55).lerp(Vec3::new(0.9, 0.75, 0.02), t)
}

/// An sRGB channel (a URDF material's colour) in linear light.
pub fn srgb_to_linear(c: f64) -> f32 {
    let c = c.clamp(0.0, 1.0) as f32;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}
