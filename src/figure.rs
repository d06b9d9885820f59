//! Builds the scene of a calibration figure from its inputs: the robot (URDF at a joint
//! configuration), the nominal and calibrated axes of a report, the marker cloud of its
//! measurements and the calibration cube. Everything lands in the robot base frame, metres.
//! Data flow one way: report -> scene; the renderer only draws the result.

use glam::{Mat4, Quat, Vec3};
use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};

use crate::dh::{Line, feet_of_common_perpendicular};
use crate::measurements::Measurements;
use crate::meshes::MeshLibrary;
use crate::model::{RobotModel, pose_to_isometry};
use crate::report::Report;
use crate::scene::{Camera, Geometry, Label, Layer, LegendEntry, Primitive, Scene, Shading, along};

/// The figure's colours (linear RGB), the same in every figure and legend.
pub const NOMINAL: Vec3 = Vec3::new(0.3, 0.04, 0.55);
pub const CALIBRATED: Vec3 = Vec3::new(0.95, 0.28, 0.02);
const PERPENDICULAR: Vec3 = Vec3::new(0.08, 0.08, 0.09);
const GRID: Vec3 = Vec3::new(0.55, 0.57, 0.6);
const LINK_DEFAULT: Vec3 = Vec3::new(0.55, 0.55, 0.58);
const LABEL_INK: Vec3 = Vec3::new(0.01, 0.01, 0.02);

const AXIS_LENGTH_M: f32 = 0.7;
const NOMINAL_RADIUS_M: f32 = 0.011;
const CALIBRATED_RADIUS_M: f32 = 0.007;
const MARKER_RADIUS_M: f32 = 0.007;

/// What a figure is made of.
pub struct FigureInputs<'a> {
    pub model: &'a RobotModel,
    pub report: Option<&'a Report>,
    pub measurements: Option<&'a Measurements>,
    /// The calibration cube's URDF (its link frame is the measurement frame).
    pub cube: Option<&'a urdf_rs::Robot>,
    /// Where the robot's mesh files are; without it meshes are placeholders.
    pub meshes: Option<&'a MeshLibrary>,
    /// Joint angles, degrees, joint 1 first.
    pub q_deg: Vec<f64>,
    /// Each calibrated axis' deviation from its nominal one is scaled by this.
    pub exaggerate: f64,
}

fn mm_to_m(v: &Vector3<f64>) -> Vec3 {
    Vec3::new(v.x as f32, v.y as f32, v.z as f32) * 1e-3
}

fn to_mat4(pose: &Isometry3<f64>) -> Mat4 {
    let t = mm_to_m(&pose.translation.vector);
    let q = pose.rotation;
    Mat4::from_rotation_translation(
        Quat::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32),
        t,
    )
}

fn srgb_to_linear(c: f64) -> f32 {
    let c = c.clamp(0.0, 1.0) as f32;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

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
) -> Vec<String> {
    let mut warnings = Vec::new();
    for link in &robot.links {
        let Some(pose) = link_pose(&link.name) else {
            continue;
        };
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
                        .ok_or_else(|| "no mesh folder was given".to_string())
                        .and_then(|library| library.mesh(filename));
                    match loaded {
                        Ok(mesh) => add(Geometry::Mesh(mesh), Mat4::from_scale(scale)),
                        Err(why) => {
                            warnings.push(format!(
                                "link '{}': mesh '{filename}' not drawn ({why}); a 50 mm placeholder box stands in",
                                link.name
                            ));
                            add(P(Primitive::Cube), Mat4::from_scale(Vec3::splat(0.05)));
                        }
                    }
                }
            }
        }
    }
    warnings
}

/// An axis as a shaft centred on `centre` along `direction` with an arrowhead at its positive end.
fn add_axis(
    scene: &mut Scene,
    centre: Vec3,
    direction: Vec3,
    length: f32,
    radius: f32,
    colour: Vec3,
    layer: Layer,
) {
    let d = direction.normalize_or_zero();
    let (from, to) = (centre - d * length * 0.5, centre + d * length * 0.5);
    scene.add(
        Geometry::Primitive(Primitive::Cylinder),
        along(from, to, radius, true),
        colour,
        Shading::Flat,
        layer,
    );
    let head = radius * 3.0;
    scene.add(
        Geometry::Primitive(Primitive::Cone),
        Mat4::from_scale_rotation_translation(
            Vec3::new(head, head, head * 3.5),
            Quat::from_rotation_arc(Vec3::Z, d),
            to,
        ),
        colour,
        Shading::Flat,
        layer,
    );
}

fn report_to_base(report: &Report) -> Option<Isometry3<f64>> {
    Some(
        report
            .nominal
            .as_ref()?
            .base_to_measurement_isometry()?
            .inverse(),
    )
}

/// The measured axes (base frame, at the joint angles `home_deg` they were measured at) where
/// they are at `q_deg`: each joint turns everything after it about its own axis, calibrated
/// where measured and nominal elsewhere (the product of exponentials over the home axes).
pub fn moved_axes(
    model: &RobotModel,
    home_deg: &[f64],
    q_deg: &[f64],
    measured: &[(u32, Line)],
) -> Vec<(u32, Line)> {
    let angle = |angles: &[f64], joint: u32| angles.get(joint as usize - 1).copied().unwrap_or(0.0);
    let nominal_home = model.axes(home_deg);
    let mut motion = Isometry3::<f64>::identity();
    let mut moved: Vec<Option<Line>> = vec![None; measured.len()];
    for (joint, nominal) in &nominal_home {
        let home_line = match measured.iter().position(|(j, _)| j == joint) {
            Some(i) => {
                moved[i] = Some(Line::new(
                    (motion * Point3::from(measured[i].1.point)).coords,
                    motion.rotation * measured[i].1.direction,
                ));
                measured[i].1
            }
            None => *nominal,
        };
        let turn = (angle(q_deg, *joint) - angle(home_deg, *joint)).to_radians();
        if turn != 0.0 {
            let about = nalgebra::Translation3::from(home_line.point);
            let rotation = UnitQuaternion::from_scaled_axis(home_line.direction * turn);
            motion *= about * rotation * about.inverse();
        }
    }
    // Axes of joints the model does not have stay where they were measured.
    measured
        .iter()
        .zip(moved)
        .map(|((joint, line), moved)| (*joint, moved.unwrap_or(*line)))
        .collect()
}

/// The calibrated axis moved `k` times as far from the nominal one as it really is.
fn exaggerated(nominal: &Line, calibrated: &Line, anchor: &Vector3<f64>, k: f64) -> Line {
    let rotation = UnitQuaternion::rotation_between(&nominal.direction, &calibrated.direction)
        .unwrap_or_else(UnitQuaternion::identity);
    let direction =
        UnitQuaternion::from_scaled_axis(rotation.scaled_axis() * k) * nominal.direction;
    let from = nominal.nearest_point(anchor);
    let to = calibrated.nearest_point(anchor);
    Line::new(from + (to - from) * k, direction)
}

/// The colour of pose k of n: a blue-to-yellow ramp.
pub fn pose_colour(k: usize, n: usize) -> Vec3 {
    let t = if n > 1 {
        k as f32 / (n - 1) as f32
    } else {
        0.0
    };
    Vec3::new(0.05, 0.05, 0.55).lerp(Vec3::new(0.9, 0.75, 0.02), t)
}

/// The whole figure; warnings say what could not be drawn.
pub fn build(inputs: &FigureInputs) -> (Scene, Vec<String>) {
    let mut scene = Scene::new();
    let model = inputs.model;
    let q = &inputs.q_deg;
    let mut warnings = add_visuals(
        &mut scene,
        &model.urdf,
        &|name| model.link_pose(name, q),
        inputs.meshes,
        Layer::Robot,
    );

    // The ground grid: 4 x 4 m in 0.25 m squares around the base, each line a flat strip on
    // the floor. (Thin cylinders across the whole image cost lavapipe half of a frame's time:
    // hundreds of sliver triangles, each touching every screen tile along its length.)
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

    let nominal_axes = model.axes(q);
    let joint_origin = |joint: u32| {
        nominal_axes
            .iter()
            .find(|(j, _)| *j == joint)
            .map(|(_, line)| line.point)
    };
    for (joint, line) in &nominal_axes {
        let centre = mm_to_m(&line.point);
        let direction = mm_to_m(&line.direction) * 1e3;
        add_axis(
            &mut scene,
            centre,
            direction,
            AXIS_LENGTH_M,
            NOMINAL_RADIUS_M,
            NOMINAL,
            Layer::Nominal,
        );
        scene.labels.push(Label {
            anchor: centre + direction * (AXIS_LENGTH_M * 0.5 + 0.06),
            text: format!("J{joint}"),
            colour: LABEL_INK,
            layer: Layer::Nominal,
        });
    }
    scene.legend.push(LegendEntry {
        colour: NOMINAL,
        text: format!("nominal axes ({})", model.urdf.name),
        layer: Layer::Nominal,
    });

    let to_base = inputs.report.and_then(report_to_base);
    if let (Some(report), None) = (inputs.report, to_base) {
        warnings.push(format!(
            "the report of {} has no base_to_measurement (solve it with --model): its axes and markers are not drawn",
            report.measurements
        ));
    }
    if let (Some(report), Some(to_base)) = (inputs.report, to_base) {
        let measured_home: Vec<(u32, Line)> = report
            .axes
            .iter()
            .map(|axis| {
                let line = Line::new(
                    (to_base * Point3::from(Vector3::from(axis.point))).coords,
                    to_base.rotation * Vector3::from(axis.direction),
                );
                (axis.joint, line)
            })
            .collect();
        let measured_now = moved_axes(model, report.home_deg(), q, &measured_home);
        let mut calibrated_lines = Vec::new();
        for (axis, (_, measured)) in report.axes.iter().zip(measured_now) {
            let line = match (
                nominal_axes.iter().find(|(j, _)| *j == axis.joint),
                joint_origin(axis.joint),
            ) {
                (Some((_, nominal)), Some(origin)) => {
                    exaggerated(nominal, &measured, &origin, inputs.exaggerate)
                }
                _ => measured,
            };
            let centre = match joint_origin(axis.joint) {
                Some(origin) => line.nearest_point(&origin),
                None => line.point,
            };
            add_axis(
                &mut scene,
                mm_to_m(&centre),
                mm_to_m(&line.direction) * 1e3,
                AXIS_LENGTH_M * 1.2,
                CALIBRATED_RADIUS_M,
                CALIBRATED,
                Layer::Calibrated,
            );
            calibrated_lines.push((axis.joint, line, centre));
        }
        // The wrist close-up: around where the last three calibrated axes pass their joints.
        let last: Vec<Vec3> = calibrated_lines
            .iter()
            .rev()
            .take(3)
            .map(|(_, _, centre)| mm_to_m(centre))
            .collect();
        if let Some(first) = last.first() {
            let (lo, hi) = last
                .iter()
                .fold((*first, *first), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
            scene.wrist = Some((lo - Vec3::splat(0.25), hi + Vec3::splat(0.25)));
        }
        // Common perpendiculars between calibrated neighbours.
        for pair in calibrated_lines.windows(2) {
            let ((j, a, _), (k, b, _)) = (&pair[0], &pair[1]);
            if *k == j + 1
                && a.direction.cross(&b.direction).norm() > 1e-3
                && let (fa, fb) = feet_of_common_perpendicular(a, b)
                && (fa - fb).norm() > 0.5
            {
                scene.add(
                    Geometry::Primitive(Primitive::Rod),
                    along(mm_to_m(&fa), mm_to_m(&fb), 0.003, true),
                    PERPENDICULAR,
                    Shading::Flat,
                    Layer::Calibrated,
                );
            }
        }
        let exaggeration = if (inputs.exaggerate - 1.0).abs() > 1e-9 {
            format!(", deviations x{}", inputs.exaggerate)
        } else {
            String::new()
        };
        scene.legend.push(LegendEntry {
            colour: CALIBRATED,
            text: format!("calibrated axes ({}){exaggeration}", report.method),
            layer: Layer::Calibrated,
        });
        if let Some(m) = inputs.measurements {
            add_markers(&mut scene, m, &to_base);
        }
        if let Some(cube) = inputs.cube {
            let frame = to_base;
            warnings.extend(add_visuals(
                &mut scene,
                cube,
                &|_| Some(frame),
                None,
                Layer::Cube,
            ));
            let corner = mm_to_m(&frame.translation.vector);
            for (axis, colour) in [
                (Vector3::x(), Vec3::new(0.8, 0.02, 0.02)),
                (Vector3::y(), Vec3::new(0.02, 0.6, 0.02)),
                (Vector3::z(), Vec3::new(0.02, 0.1, 0.85)),
            ] {
                let d = mm_to_m(&(frame.rotation * axis)) * 1e3;
                add_axis(
                    &mut scene,
                    corner + d * 0.15,
                    d,
                    0.3,
                    0.013,
                    colour,
                    Layer::Cube,
                );
            }
        }
    }
    (scene, warnings)
}

/// Every marker of every pose as a small sphere coloured by pose, the arcs they trace, and the
/// bracket of each reference pose (bars from the markers' centroid).
fn add_markers(scene: &mut Scene, measurements: &Measurements, to_base: &Isometry3<f64>) {
    let place = |p: &Vector3<f64>| mm_to_m(&(to_base * Point3::from(*p)).coords);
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
                    Vec3::splat(0.3),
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
                    Vec3::splat(0.08),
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

/// Camera presets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum View {
    Iso,
    Front,
    Side,
    Top,
    /// Frames the calibrated wrist axes.
    Wrist,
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

/// The bundled calibration cube.
pub fn bundled_cube() -> Option<urdf_rs::Robot> {
    urdf_rs::read_from_string(include_str!("../models/calibration_cube.urdf")).ok()
}
