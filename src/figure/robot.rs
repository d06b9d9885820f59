//! The robot layer: every URDF visual (boxes, cylinders, spheres, capsules and meshes) where
//! its link is.

use glam::{Mat4, Quat, Vec3};
use nalgebra::Isometry3;

use super::meshes::{MeshError, MeshLibrary};
use super::scene::{Geometry, Layer, Primitive, Scene, Shading};
use super::style::{LINK_DEFAULT, srgb_to_linear};
use super::units::to_mat4;
use super::warning::Warning;
use crate::robot::pose_to_isometry;

/// The colour of a visual: its own material, the robot's named material, or a neutral grey.
fn visual_colour(robot: &urdf_rs::Robot, visual: &urdf_rs::Visual) -> Vec3 {
    let rgba = visual.material.as_ref().and_then(|m| {
        m.color.as_ref().map(|c| c.rgba).or_else(|| {
            robot
                .materials
                .iter()
                .find(|r| r.name == m.name)
                .and_then(|r| r.color.as_ref().map(|c| c.rgba))
        })
    });
    rgba.map_or(LINK_DEFAULT, |c| {
        Vec3::new(
            srgb_to_linear(c[0]),
            srgb_to_linear(c[1]),
            srgb_to_linear(c[2]),
        )
    })
}

/// The visuals of every link of `robot` at `link_pose` (mm), as lit items on `layer`.
/// Returns warnings for what could not be drawn.
pub fn add_visuals(
    scene: &mut Scene,
    robot: &urdf_rs::Robot,
    link_pose: &dyn Fn(&str) -> Option<Isometry3<f64>>,
    meshes: Option<&MeshLibrary>,
    layer: Layer,
) -> Vec<Warning> {
    let mut warnings = Vec::new();
    let reach = links_reach(robot, link_pose);
    for link in &robot.links {
        let Some(pose) = link_pose(&link.name) else {
            continue;
        };
        let first_item = scene.items.len();
        for visual in &link.visual {
            let placed = to_mat4(&(pose * pose_to_isometry(&visual.origin)));
            let colour = visual_colour(robot, visual);
            let mut add = |geometry, local: Mat4| {
                scene.add(geometry, placed * local, colour, Shading::Lit, layer)
            };
            use Geometry::Primitive as P;
            match &visual.geometry {
                urdf_rs::Geometry::Box { size } => add(
                    P(Primitive::Cube),
                    Mat4::from_scale(Vec3::new(size[0] as f32, size[1] as f32, size[2] as f32)),
                ),
                urdf_rs::Geometry::Cylinder { radius, length } => add(
                    P(Primitive::Cylinder),
                    Mat4::from_scale(Vec3::new(*radius as f32, *radius as f32, *length as f32)),
                ),
                urdf_rs::Geometry::Sphere { radius } => add(
                    P(Primitive::Sphere),
                    Mat4::from_scale(Vec3::splat(*radius as f32)),
                ),
                urdf_rs::Geometry::Capsule { radius, length } => {
                    let (r, l) = (*radius as f32, *length as f32);
                    add(P(Primitive::Cylinder), Mat4::from_scale(Vec3::new(r, r, l)));
                    for end in [-0.5, 0.5] {
                        add(
                            P(Primitive::Sphere),
                            Mat4::from_scale_rotation_translation(
                                Vec3::splat(r),
                                Quat::IDENTITY,
                                Vec3::Z * l * end,
                            ),
                        );
                    }
                }
                urdf_rs::Geometry::Mesh { filename, scale } => {
                    let scale = scale.map_or(Vec3::ONE, |s| {
                        Vec3::new(s[0] as f32, s[1] as f32, s[2] as f32)
                    });
                    let loaded = meshes
                        .ok_or(MeshError::NoLibrary)
                        .and_then(|library| library.mesh(filename));
                    match loaded {
                        Ok(loaded) => {
                            if loaded.empty_parts > 0 {
                                warnings.push(Warning::MeshPartsEmpty {
                                    link: link.name.clone(),
                                    filename: filename.clone(),
                                    empty: loaded.empty_parts,
                                    parts: loaded.parts,
                                });
                            }
                            if let Some((claimed, held)) = loaded.stl_count_mismatch {
                                warnings.push(Warning::StlCountMismatch {
                                    link: link.name.clone(),
                                    filename: filename.clone(),
                                    claimed,
                                    held,
                                });
                            }
                            for reason in &loaded.refused_materials {
                                warnings.push(Warning::MeshMaterialNotRead {
                                    link: link.name.clone(),
                                    filename: filename.clone(),
                                    reason: reason.clone(),
                                });
                            }
                            add(Geometry::Mesh(loaded.mesh), Mat4::from_scale(scale))
                        }
                        Err(reason) => {
                            warnings.push(Warning::MeshNotDrawn {
                                link: link.name.clone(),
                                filename: filename.clone(),
                                reason,
                            });
                            add(P(Primitive::Cube), Mat4::from_scale(Vec3::splat(0.05)));
                        }
                    }
                }
            }
        }
        if let Some(warning) = unframe_outliers(scene, first_item, reach, &link.name) {
            warnings.push(warning);
        }
    }
    warnings
}

/// How far from the links' frames a visual may reach before it is taken for a mistake (a
/// mesh scale of 1e30): ten times what the link frames span, and at least 10 m.
fn links_reach(
    robot: &urdf_rs::Robot,
    link_pose: &dyn Fn(&str) -> Option<Isometry3<f64>>,
) -> (Vec3, Vec3) {
    let origins: Vec<Vec3> = robot
        .links
        .iter()
        .filter_map(|l| link_pose(&l.name))
        .map(|pose| to_mat4(&pose).w_axis.truncate())
        .collect();
    let lo = origins.iter().copied().fold(Vec3::INFINITY, Vec3::min);
    let hi = origins.iter().copied().fold(Vec3::NEG_INFINITY, Vec3::max);
    if !(lo.is_finite() && hi.is_finite()) {
        return (
            Vec3::splat(-OUTLIER_MIN_REACH_M),
            Vec3::splat(OUTLIER_MIN_REACH_M),
        );
    }
    let margin = ((hi - lo).length() * 10.0).max(OUTLIER_MIN_REACH_M);
    (lo - Vec3::splat(margin), hi + Vec3::splat(margin))
}

/// The least reach of [`links_reach`], metres.
const OUTLIER_MIN_REACH_M: f32 = 10.0;

/// Keeps the items of one link's visuals (from `first_item` on) out of the camera's framing
/// when they reach beyond `reach`, and says so.
fn unframe_outliers(
    scene: &mut Scene,
    first_item: usize,
    (lo, hi): (Vec3, Vec3),
    link: &str,
) -> Option<Warning> {
    let mut outlier = None;
    for item in scene.items.iter_mut().skip(first_item) {
        let (a, b) = item.bounds();
        let inside = a.is_finite() && b.is_finite() && a.cmpge(lo).all() && b.cmple(hi).all();
        if !inside {
            item.framed = false;
            outlier = Some(outlier.unwrap_or(0.0f32).max((b - a).length()));
        }
    }
    outlier.map(|size| Warning::VisualOutlier {
        link: link.to_string(),
        size_m: size,
        reach_m: (hi - lo).length(),
    })
}
