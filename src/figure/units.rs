//! The scene's units: the numeric core's millimetres (nalgebra, f64) as metres (glam, f32).

use glam::{Mat4, Quat, Vec3};
use nalgebra::{Isometry3, Vector3};

/// Millimetres (f64) to metres (f32), the scene's unit.
pub(super) fn mm_to_m(v: &Vector3<f64>) -> Vec3 {
    Vec3::new(v.x as f32, v.y as f32, v.z as f32) * 1e-3
}

/// A rigid transform in millimetres as a scene transform in metres.
pub(super) fn to_mat4(pose: &Isometry3<f64>) -> Mat4 {
    let t = mm_to_m(&pose.translation.vector);
    let q = pose.rotation;
    Mat4::from_rotation_translation(
        Quat::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32),
        t,
    )
}
