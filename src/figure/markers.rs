//! The marker layer: every measured marker of every pose as a small sphere coloured by pose,
//! the arcs the markers trace, and the bracket of each reference pose.

use glam::{Mat4, Quat, Vec3};
use nalgebra::{Isometry3, Point3, Vector3};

use super::scene::{Geometry, Layer, LegendEntry, Primitive, Scene, Shading, along};
use super::style::{ARC, BRACKET, MARKER_RADIUS_M, pose_colour};
use super::units::mm_to_m;
use crate::io::measurements::Measurements;

/// The markers of `measurements` (measurement frame) placed in the robot base frame.
pub fn add_markers(
    scene: &mut Scene,
    measurements: &Measurements,
    measurement_to_base: &Isometry3<f64>,
) {
    let place = |p: &Vector3<f64>| mm_to_m(&(measurement_to_base * Point3::from(*p)).coords);
    for joint in &measurements.joints {
        let n = joint.poses.len();
        for (k, pose) in joint.poses.iter().enumerate() {
            for obs in pose.markers.iter().flatten() {
                scene.add(
                    Geometry::Primitive(Primitive::SmallSphere),
                    Mat4::from_scale_rotation_translation(
                        Vec3::splat(MARKER_RADIUS_M),
                        Quat::IDENTITY,
                        place(&obs.position),
                    ),
                    pose_colour(k, n),
                    Shading::Lit,
                    Layer::Markers,
                );
                scene.tag_last_with_pose(k);
            }
        }
        for marker in 0..measurements.marker_names.len() {
            let track: Vec<Vec3> = joint
                .poses
                .iter()
                .filter_map(|p| p.markers[marker].as_ref().map(|o| place(&o.position)))
                .collect();
            for w in track.windows(2) {
                scene.add(
                    Geometry::Primitive(Primitive::Rod),
                    along(w[0], w[1], 0.0015, true),
                    ARC,
                    Shading::Flat,
                    Layer::Markers,
                );
            }
        }
        let reference: Vec<Vec3> = joint.poses[0]
            .markers
            .iter()
            .flatten()
            .map(|o| place(&o.position))
            .collect();
        if !reference.is_empty() {
            let centroid = reference.iter().copied().sum::<Vec3>() / reference.len() as f32;
            for p in &reference {
                scene.add(
                    Geometry::Primitive(Primitive::Rod),
                    along(centroid, *p, 0.003, true),
                    BRACKET,
                    Shading::Lit,
                    Layer::Markers,
                );
                scene.tag_last_with_pose(0);
            }
        }
    }
    scene.legend.push(LegendEntry {
        colour: pose_colour(0, 2),
        text: "markers, pose 0 (blue) to last (yellow)".to_string(),
        layer: Layer::Markers,
    });
}
