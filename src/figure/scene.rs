//! What a figure shows, independent of how it is drawn: items in the world (metres, robot base
//! frame, z up), labels anchored at world points, a legend, and the camera. The renderer draws
//! a `Scene`; it never computes one. glam, f32.

use std::sync::Arc;

use glam::{Mat4, Vec3, Vec4};

use super::error::FigureError;
use super::style::{HEAD_LENGTH, LABEL_INK};

/// Unit shapes the renderer keeps meshes of; an item scales and places one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Primitive {
    /// The cube [-0.5, 0.5]^3.
    Cube,
    /// Radius 1, along z from -0.5 to 0.5, capped.
    Cylinder,
    /// Radius 1.
    Sphere,
    /// Radius 1, coarsely tessellated: for spheres a few pixels across (markers), where the
    /// fine one would cost triangles nobody sees.
    SmallSphere,
    /// Base of radius 1 at z = 0, apex at z = 1.
    Cone,
    /// Radius 1, along z from -0.5 to 0.5, six sides, open: for lines a few pixels thick
    /// (marker arcs, brackets, common perpendiculars), where a round cylinder's slivers cost
    /// the rasteriser more than the whole robot.
    Rod,
}

impl Primitive {
    /// The box the unit shape fills (see each shape's definition).
    pub fn extent(self) -> (Vec3, Vec3) {
        match self {
            Primitive::Cube => (Vec3::splat(-0.5), Vec3::splat(0.5)),
            Primitive::Cylinder | Primitive::Rod => {
                (Vec3::new(-1.0, -1.0, -0.5), Vec3::new(1.0, 1.0, 0.5))
            }
            Primitive::Sphere | Primitive::SmallSphere => (Vec3::splat(-1.0), Vec3::splat(1.0)),
            Primitive::Cone => (Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, 1.0, 1.0)),
        }
    }

    pub const ALL: [Primitive; 6] = [
        Primitive::Cube,
        Primitive::Cylinder,
        Primitive::Sphere,
        Primitive::SmallSphere,
        Primitive::Cone,
        Primitive::Rod,
    ];
}

/// A triangle mesh of the user's (a URDF mesh file), with per-vertex normals.
#[derive(Debug, Clone, PartialEq)]
pub struct TriangleMesh {
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    pub indices: Vec<u32>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    Primitive(Primitive),
    Mesh(Arc<TriangleMesh>),
}

/// What an item belongs to, so that it can be shown or hidden.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Layer {
    Robot,
    Nominal,
    Calibrated,
    Markers,
    Cube,
    Grid,
    Labels,
    Errors,
    Ghost,
}

impl Layer {
    /// Every layer. `render` and `view` show all but the ghost unless told (`--show`).
    pub const ALL: [Layer; 9] = [
        Layer::Robot,
        Layer::Nominal,
        Layer::Calibrated,
        Layer::Markers,
        Layer::Cube,
        Layer::Grid,
        Layer::Labels,
        Layer::Errors,
        Layer::Ghost,
    ];
}

impl crate::Choice for Layer {
    const ALL: &'static [Self] = &Layer::ALL;
    fn name(self) -> &'static str {
        match self {
            Layer::Robot => "robot",
            Layer::Nominal => "nominal",
            Layer::Calibrated => "calibrated",
            Layer::Markers => "markers",
            Layer::Cube => "cube",
            Layer::Grid => "grid",
            Layer::Labels => "labels",
            Layer::Errors => "errors",
            Layer::Ghost => "ghost",
        }
    }
    fn description(self) -> &'static str {
        match self {
            Layer::Robot => "the robot's links (URDF visuals)",
            Layer::Nominal => "the nominal joint axes",
            Layer::Calibrated => "the calibrated axes and their common perpendiculars",
            Layer::Markers => "the measured markers, their arcs and the bracket",
            Layer::Cube => "the calibration cube and the measurement frame",
            Layer::Grid => "the floor grid",
            Layer::Labels => "joint labels",
            Layer::Errors => {
                "a validation's markers, with the nominal and calibrated predictions' misses (--validation)"
            }
            Layer::Ghost => {
                "the calibrated robot (the exported URDF), translucent over the nominal one, its deviations scaled by --exaggerate"
            }
        }
    }
}

/// How an item's colour is applied.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shading {
    /// Lit by the scene's lights: shows shape.
    Lit,
    /// The colour as it is: for lines and markers that must match a legend exactly.
    Flat,
    /// [`Shading::Flat`] where seen, and where something opaque hides it still drawn, blended
    /// over what hides it (an X-ray): for the joint axes, which mostly run inside the links
    /// (a forearm's roll axis, the base's column) and which a figure exists to show.
    SeenThrough,
    /// Lit and see-through: drawn after everything opaque, only its surface nearest the
    /// camera, blended at [`super::style::GHOST_OPACITY`] (the ghost of the calibrated robot).
    Translucent,
}

/// One thing drawn in the world.
#[derive(Debug, Clone, PartialEq)]
pub struct Item {
    pub geometry: Geometry,
    pub transform: Mat4,
    /// Linear RGB.
    pub colour: Vec3,
    pub shading: Shading,
    pub layer: Layer,
    /// The measurement pose (0 first) a marker item belongs to, so that one pose can be shown
    /// alone; `None` for everything else.
    pub pose: Option<usize>,
    /// Whether cameras frame it. False for an outlier (a visual scaled by 1e30) that would
    /// otherwise push the camera so far out that nothing else is seen.
    pub framed: bool,
}

impl Item {
    /// The item's bounding box in the world (corners of its transformed unit shape or mesh).
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let corners: Vec<Vec3> = match &self.geometry {
            Geometry::Mesh(mesh) => mesh.positions.iter().map(|p| Vec3::from(*p)).collect(),
            Geometry::Primitive(p) => {
                let (lo, hi) = p.extent();
                (0..8)
                    .map(|i| {
                        Vec3::new(
                            if i & 1 == 0 { lo.x } else { hi.x },
                            if i & 2 == 0 { lo.y } else { hi.y },
                            if i & 4 == 0 { lo.z } else { hi.z },
                        )
                    })
                    .collect()
            }
        };
        corners.into_iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), c| {
                let p = self.transform.transform_point3(c);
                (lo.min(p), hi.max(p))
            },
        )
    }
}

/// Text at a world point (drawn in screen space, offset a little up and right of it), shown
/// when both the labels and the layer of what it names are.
#[derive(Debug, Clone, PartialEq)]
pub struct Label {
    pub anchor: Vec3,
    pub text: String,
    /// Linear RGB.
    pub colour: Vec3,
    /// The layer of what the label names.
    pub layer: Layer,
}

/// One joint axis as drawn: a segment with its radius, on its layer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointAxis {
    /// The joint's number, 1 at the base (J1).
    pub joint: u32,
    pub from: Vec3,
    pub to: Vec3,
    pub radius: f32,
    /// Nominal or calibrated.
    pub layer: Layer,
}

impl JointAxis {
    /// The axis' label, J1..Jn, anchored halfway along its arrowhead (where the layout puts
    /// it beside, or ties it back with a leader line), shown with the axis' layer.
    pub fn label(&self) -> Label {
        let d = (self.to - self.from).normalize_or_zero();
        Label {
            anchor: self.to - d * self.radius * HEAD_LENGTH * 0.5,
            text: format!("J{}", self.joint),
            colour: LABEL_INK,
            layer: self.layer,
        }
    }
}

/// A small thing in the world that labels must not cover (a survey target on a cube corner),
/// kept clear while its layer is shown.
#[derive(Debug, Clone, PartialEq)]
pub struct KeepClear {
    pub centre: Vec3,
    /// Metres.
    pub radius: f32,
    pub layer: Layer,
}

/// A line of the legend: a swatch and its meaning, shown with its layer.
#[derive(Debug, Clone, PartialEq)]
pub struct LegendEntry {
    pub colour: Vec3,
    pub text: String,
    pub layer: Layer,
}

/// A perspective camera looking from `eye` at `target`, z up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    pub eye: Vec3,
    pub target: Vec3,
    pub fov_y_deg: f32,
}

impl Camera {
    /// Refuses a camera nothing can be drawn from: one not finite (its direction and distance
    /// included, which overflow for eyes near f32's limits), or one whose eye is within a
    /// micrometre of its target (no direction to look in). Either gave an empty image.
    pub fn check(&self) -> Result<(), FigureError> {
        let distance = (self.target - self.eye).length();
        let finite = self.eye.is_finite()
            && self.target.is_finite()
            && distance.is_finite()
            && self.fov_y_deg.is_finite()
            && self.fov_y_deg > 0.0
            && self.fov_y_deg < 180.0;
        if !finite {
            return Err(FigureError::CameraNotFinite {
                eye: self.eye.to_array(),
                target: self.target.to_array(),
                fov_y_deg: self.fov_y_deg,
            });
        }
        if distance < 1e-6 {
            return Err(FigureError::CameraAtTarget {
                point: self.target.to_array(),
            });
        }
        Ok(())
    }

    fn up(&self) -> Vec3 {
        let forward = (self.target - self.eye).normalize_or_zero();
        // Looking straight down or up: let +y be up on screen instead of z.
        if forward.cross(Vec3::Z).length() < 1e-4 {
            Vec3::Y
        } else {
            Vec3::Z
        }
    }

    /// Clipping planes that hold everything within `radius` of the target.
    fn planes(&self, radius: f32) -> (f32, f32) {
        let distance = (self.eye - self.target).length();
        let near = (distance - radius * 2.0).max(distance * 1e-3).max(1e-3);
        (near, distance + radius * 4.0 + 1.0)
    }

    /// A unit vector to the right on screen.
    pub fn right(&self) -> Vec3 {
        (self.target - self.eye)
            .cross(self.up())
            .normalize_or_zero()
    }

    /// World to clip space for a target of `width` x `height`; `radius` bounds the scene.
    pub fn view_projection(&self, width: u32, height: u32, radius: f32) -> Mat4 {
        let (near, far) = self.planes(radius);
        let projection = glam::camera::rh::proj::directx::perspective(
            self.fov_y_deg.to_radians(),
            width as f32 / height.max(1) as f32,
            near,
            far,
        );
        projection * glam::camera::rh::view::look_at_mat4(self.eye, self.target, self.up())
    }

    /// The pixel (x right, y down, centre of the top-left pixel at 0.5, 0.5) where a world point
    /// lands, or `None` behind the camera.
    pub fn project(&self, point: Vec3, width: u32, height: u32, radius: f32) -> Option<(f32, f32)> {
        let clip = self.view_projection(width, height, radius) * point.extend(1.0);
        if clip.w <= 0.0 {
            return None;
        }
        let ndc = clip / clip.w;
        Some((
            (ndc.x + 1.0) * 0.5 * width as f32,
            (1.0 - ndc.y) * 0.5 * height as f32,
        ))
    }
}

/// A whole figure.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Scene {
    pub items: Vec<Item>,
    pub labels: Vec<Label>,
    pub legend: Vec<LegendEntry>,
    /// What labels are placed clear of, besides each other, the legend and the title.
    pub keep_clear: Vec<KeepClear>,
    pub title: Option<String>,
    /// Linear RGBA; alpha 0 gives a transparent background.
    pub background: Vec4,
    /// The box a wrist close-up frames (the last calibrated axes), when there is one.
    pub wrist: Option<(Vec3, Vec3)>,
    /// Whether to draw a scale bar (true for length at the camera target).
    pub scale_bar: bool,
    /// The joint axes as drawn (nominal and calibrated), for picking them with the mouse.
    pub joint_axes: Vec<JointAxis>,
}

impl Scene {
    /// A scene with the default light grey background.
    pub fn new() -> Self {
        Scene {
            background: Vec4::new(0.93, 0.94, 0.95, 1.0),
            scale_bar: true,
            ..Default::default()
        }
    }

    pub fn add(
        &mut self,
        geometry: Geometry,
        transform: Mat4,
        colour: Vec3,
        shading: Shading,
        layer: Layer,
    ) {
        self.items.push(Item {
            geometry,
            transform,
            colour,
            shading,
            layer,
            pose: None,
            framed: true,
        });
    }

    /// Marks the item added last as belonging to measurement pose `pose`.
    pub fn tag_last_with_pose(&mut self, pose: usize) {
        if let Some(item) = self.items.last_mut() {
            item.pose = Some(pose);
        }
    }

    /// Only the pose-tagged items of `pose` (untagged items all stay).
    /// [`Scene::only_pose`], refused for a pose the scene does not have: a figure without
    /// markers, drawn as if asked for, would look like a pose where nothing was seen.
    pub fn only_existing_pose(&self, pose: usize) -> Result<Scene, FigureError> {
        self.check_pose(pose)?;
        Ok(self.only_pose(pose))
    }

    /// Refuses a pose the scene does not have, naming those it has (`render --pose` and
    /// `view --pose` alike).
    pub fn check_pose(&self, pose: usize) -> Result<(), FigureError> {
        let poses = self.poses();
        if pose >= poses {
            return Err(FigureError::NoSuchPose { pose, poses });
        }
        Ok(())
    }

    pub fn only_pose(&self, pose: usize) -> Scene {
        self.keeping(
            |i| i.pose.is_none_or(|p| p == pose),
            |_| true,
            self.labels.clone(),
            self.legend.clone(),
        )
    }

    /// The scene with only the items `keep` and joint axes `keep_axis` accept, and these labels
    /// and legend; the rest
    /// as it is (items are not cloned before they are filtered).
    fn keeping(
        &self,
        keep: impl Fn(&Item) -> bool,
        keep_axis: impl Fn(&JointAxis) -> bool,
        labels: Vec<Label>,
        legend: Vec<LegendEntry>,
    ) -> Scene {
        Scene {
            items: self.items.iter().filter(|i| keep(i)).cloned().collect(),
            labels,
            legend,
            keep_clear: self.keep_clear.clone(),
            title: self.title.clone(),
            background: self.background,
            wrist: self.wrist,
            scale_bar: self.scale_bar,
            joint_axes: self
                .joint_axes
                .iter()
                .filter(|a| keep_axis(a))
                .cloned()
                .collect(),
        }
    }

    /// How many measurement poses the items are tagged with.
    pub fn poses(&self) -> usize {
        self.items
            .iter()
            .filter_map(|i| i.pose)
            .max()
            .map_or(0, |p| p + 1)
    }

    /// Only what is on the given layers.
    pub fn filtered(&self, layers: &[Layer]) -> Scene {
        let mut labels: Vec<Label> = Vec::new();
        if layers.contains(&Layer::Labels) {
            labels.extend(
                self.labels
                    .iter()
                    .filter(|l| layers.contains(&l.layer))
                    .cloned(),
            );
            // The nominal axes carry the joints' names; with them hidden, the calibrated
            // axes are named instead, or a figure of calibrated axes alone names nothing.
            if !layers.contains(&Layer::Nominal) && layers.contains(&Layer::Calibrated) {
                labels.extend(
                    self.joint_axes
                        .iter()
                        .filter(|a| a.layer == Layer::Calibrated)
                        .map(JointAxis::label),
                );
            }
        }
        let legend = self
            .legend
            .iter()
            .filter(|e| layers.contains(&e.layer))
            .cloned()
            .collect();
        let mut scene = self.keeping(
            |i| layers.contains(&i.layer),
            |a| layers.contains(&a.layer),
            labels,
            legend,
        );
        scene.keep_clear.retain(|k| layers.contains(&k.layer));
        scene
    }

    /// The bounding box of the framed items on `layers`.
    pub fn bounds(&self, layers: &[Layer]) -> Option<(Vec3, Vec3)> {
        let (lo, hi) = self
            .items
            .iter()
            .filter(|i| i.framed && layers.contains(&i.layer))
            .map(Item::bounds)
            .fold(
                (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
                |(lo, hi), (a, b)| (lo.min(a), hi.max(b)),
            );
        (lo.is_finite() && hi.is_finite()).then_some((lo, hi))
    }
}

/// The transform taking the unit cylinder or cone (along z) onto the segment `from` -> `to`
/// with `radius`.
pub fn along(from: Vec3, to: Vec3, radius: f32, centred: bool) -> Mat4 {
    let axis = to - from;
    let length = axis.length();
    let rotation = glam::Quat::from_rotation_arc(Vec3::Z, axis / length.max(1e-12));
    let origin = if centred { (from + to) * 0.5 } else { from };
    Mat4::from_scale_rotation_translation(Vec3::new(radius, radius, length), rotation, origin)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scene with joint 3's nominal and calibrated axes, the nominal one labelled.
    fn two_axes() -> Scene {
        let axis = |layer, x| JointAxis {
            joint: 3,
            from: Vec3::new(x, 0.0, 0.0),
            to: Vec3::new(x, 0.0, 0.2),
            radius: 0.01,
            layer,
        };
        let nominal = axis(Layer::Nominal, 0.0);
        let mut scene = Scene::new();
        scene.joint_axes = vec![nominal, axis(Layer::Calibrated, 0.05)];
        scene.labels = vec![nominal.label()];
        scene
    }

    #[test]
    fn a_joint_is_named_by_its_calibrated_axis_when_the_nominal_one_is_hidden() {
        let scene = two_axes();
        let named = |layers: &[Layer]| -> Vec<(String, f32)> {
            let shown = scene.filtered(layers);
            shown
                .labels
                .iter()
                .map(|l| (l.text.clone(), l.anchor.x))
                .collect()
        };
        let all = [Layer::Nominal, Layer::Calibrated, Layer::Labels];
        assert_eq!(named(&all), [("J3".to_string(), 0.0)]);
        assert_eq!(
            named(&[Layer::Calibrated, Layer::Labels]),
            [("J3".to_string(), 0.05)]
        );
        assert!(named(&[Layer::Calibrated]).is_empty(), "labels hidden");
        assert!(named(&[Layer::Labels]).is_empty(), "no axis shown");
    }
}
