//! The backdrop and the measurement frame: a floor grid around the robot base, and the
//! calibration cube with the measurement frame's axes at its corner.

use glam::{Mat4, Quat, Vec3};
use nalgebra::{Isometry3, Vector3};

use super::axes::add_axis;
use super::robot::add_visuals;
use super::scene::{Geometry, KeepClear, Layer, Primitive, Scene, Shading};
use super::style::{FRAME_AXES, GRID};
use super::units::mm_to_m;
use super::warning::Warning;

/// The ground grid: 4 x 4 m in 0.25 m squares around the base, each line a flat strip on
/// the floor. (Thin cylinders across the whole image cost lavapipe half of a frame's time:
/// hundreds of sliver triangles, each touching every screen tile along its length.)
pub fn add_grid(scene: &mut Scene) {
    for i in -8..=8 {
        let v = i as f32 * 0.25;
        for (centre, turn) in [
            (
                Vec3::new(v, 0.0, 0.0),
                Quat::from_rotation_z(std::f32::consts::FRAC_PI_2),
            ),
            (Vec3::new(0.0, v, 0.0), Quat::IDENTITY),
        ] {
            scene.add(
                Geometry::Primitive(Primitive::Cube),
                Mat4::from_scale_rotation_translation(Vec3::new(4.0, 0.004, 1e-4), turn, centre),
                GRID,
                Shading::Flat,
                Layer::Grid,
            );
        }
    }
}

/// The calibration cube's visuals at the measurement frame (`measurement_to_base` in the
/// robot base frame), with the frame's x, y and z axes; its corners' survey targets (its
/// spheres) are kept clear of labels.
pub fn add_cube(
    scene: &mut Scene,
    cube: &urdf_rs::Robot,
    measurement_to_base: &Isometry3<f64>,
) -> Vec<Warning> {
    let frame = *measurement_to_base;
    let first = scene.items.len();
    let warnings = add_visuals(scene, cube, &|_| Some(frame), None, Layer::Cube);
    // The survey targets on its corners: labels are placed clear of them.
    let targets: Vec<KeepClear> = scene.items[first..]
        .iter()
        .filter(|i| i.geometry == Geometry::Primitive(Primitive::Sphere))
        .map(|i| {
            let (lo, hi) = i.bounds();
            KeepClear {
                centre: (lo + hi) * 0.5,
                radius: (hi - lo).max_element() * 0.5,
                layer: Layer::Cube,
            }
        })
        .collect();
    scene.keep_clear.extend(targets);
    let corner = mm_to_m(&frame.translation.vector);
    for (axis, colour) in [Vector3::x(), Vector3::y(), Vector3::z()]
        .into_iter()
        .zip(FRAME_AXES)
    {
        let d = mm_to_m(&(frame.rotation * axis)) * 1e3;
        add_axis(scene, corner + d * 0.15, d, 0.3, 0.013, colour, Layer::Cube);
    }
    warnings
}
