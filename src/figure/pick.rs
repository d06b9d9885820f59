//! Which joint's axis is under a pixel, for the viewer's click: the ray through the pixel
//! against every shown axis as a capsule (its shaft and arrowhead, with a few pixels' grace,
//! since an axis is a few pixels thick). On the CPU, from the scene's own record of its axes:
//! no GPU readback, and testable without one. What lies in front of an axis (a link of the
//! robot) does not hide it from the pick.

use glam::Vec3;

use super::scene::{Camera, Scene};

/// How many pixels beside an axis a click still picks it.
pub const PICK_TOLERANCE_PX: f32 = 6.0;

impl Camera {
    /// The ray from the eye through pixel (`x`, `y`) (x right, y down, as
    /// [`Camera::project`] gives them) of a `width` x `height` image: origin and unit direction.
    pub fn ray(&self, x: f32, y: f32, width: u32, height: u32) -> (Vec3, Vec3) {
        let forward = (self.target - self.eye).normalize_or_zero();
        let right = self.right();
        let up = right.cross(forward);
        let tan = (self.fov_y_deg.to_radians() * 0.5).tan();
        let aspect = width as f32 / height.max(1) as f32;
        let ndc_x = 2.0 * x / width.max(1) as f32 - 1.0;
        let ndc_y = 1.0 - 2.0 * y / height.max(1) as f32;
        let direction = forward + right * (ndc_x * tan * aspect) + up * (ndc_y * tan);
        (self.eye, direction.normalize_or_zero())
    }
}

/// The closest points of the ray (`origin`, unit `direction`, ahead of the origin only) and the
/// segment `a`-`b`: (distance along the ray, the point on the segment).
fn closest(origin: Vec3, direction: Vec3, a: Vec3, b: Vec3) -> (f32, Vec3) {
    let ab = b - a;
    let w = origin - a;
    let (aa, ad, dw, abw) = (ab.dot(ab), ab.dot(direction), direction.dot(w), ab.dot(w));
    let denominator = aa - ad * ad;
    // Parallel (or a point): any point of the segment will do; take its start.
    let mut u = if denominator > 1e-12 * aa.max(1e-12) {
        ((abw - ad * dw) / denominator).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mut t = (ad * u - dw).max(0.0);
    // With the ray's parameter clamped, the segment's nearest point moves with it.
    if aa > 0.0 {
        u = ((origin + direction * t - a).dot(ab) / aa).clamp(0.0, 1.0);
        t = (a + ab * u - origin).dot(direction).max(0.0);
    }
    (t, a + ab * u)
}

/// The joint whose shown axis is under pixel (`x`, `y`) of a `width` x `height` view of
/// `scene` through `camera`, within [`PICK_TOLERANCE_PX`] of its surface; where several are,
/// the one the pixel is closest to, then the nearest. `None` over empty space.
pub fn pick(
    scene: &Scene,
    camera: &Camera,
    (width, height): (u32, u32),
    (x, y): (f32, f32),
) -> Option<u32> {
    let (origin, direction) = camera.ray(x, y, width, height);
    let forward = (camera.target - camera.eye).normalize_or_zero();
    let tan = (camera.fov_y_deg.to_radians() * 0.5).tan();
    scene
        .joint_axes
        .iter()
        .filter_map(|axis| {
            let (t, on_axis) = closest(origin, direction, axis.from, axis.to);
            let depth = (on_axis - origin).dot(forward);
            if depth <= 0.0 {
                return None;
            }
            let metres_per_pixel = 2.0 * depth * tan / height.max(1) as f32;
            let miss = (on_axis.distance(origin + direction * t) - axis.radius).max(0.0);
            let pixels = miss / metres_per_pixel;
            (pixels <= PICK_TOLERANCE_PX).then_some((pixels, depth, axis.joint))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)))
        .map(|(_, _, joint)| joint)
}
