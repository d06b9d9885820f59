use super::*;
use axiscal::figure::framing::{View, frame_camera};
use axiscal::figure::ghost::{add_ghost, ghost_link_poses, ghost_model};
use axiscal::figure::style::GHOST_OPACITY;
use axiscal::robot::pose_to_isometry;

const EXAGGERATE: f64 = 40.0;

fn linear(c: u8) -> f32 {
    let c = c as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The demo robot with its ghost at `EXAGGERATE`, the flange's centre on the ghost.
fn scene_and_flange() -> (Scene, Vec3) {
    let f = crate::common::demo();
    let home = f.report.home_deg().to_vec();
    let mut scene = f.scene(EXAGGERATE);
    let warnings = add_ghost(&mut scene, &f.model, &f.report, None, &home, EXAGGERATE);
    assert!(warnings.is_empty(), "{warnings:?}");
    let ghost = ghost_model(&f.model, &f.report).expect("a ghost");
    let link = ghost
        .urdf
        .links
        .iter()
        .find(|l| l.name == "link_6")
        .expect("link_6");
    let flange = pose_to_isometry(&link.visual[0].origin);
    let at =
        ghost_link_poses(&f.model, &ghost, &home, EXAGGERATE)("link_6").expect("posed") * flange;
    let nominal = f.model.chain.poses(&home).get("link_6").expect("posed") * flange;
    let moved = (at.translation.vector - nominal.translation.vector).norm();
    assert!(moved > 150.0, "the flange moved {moved} mm");
    let p = at.translation.vector * 1e-3;
    (scene, Vec3::new(p.x as f32, p.y as f32, p.z as f32))
}

/// At the measured configuration the ghost's calibrated joints sit on the drawn calibrated
/// axes, exaggerated alike: the exaggerated joint-6 link frame's origin is on the line
/// the calibrated layer draws for joint 6.
#[test]
fn the_ghost_is_exaggerated_like_the_calibrated_axes() {
    let f = crate::common::demo();
    let home = f.report.home_deg().to_vec();
    let ghost = ghost_model(&f.model, &f.report).expect("a ghost");
    let k = 10.0;
    let scene = f.scene(k);
    // The calibrated layer's shafts: cylinders, one a calibrated joint, in order.
    let shafts: Vec<(Vec3, Vec3)> = scene
        .items
        .iter()
        .filter(|i| {
            i.layer == Layer::Calibrated && i.geometry == Geometry::Primitive(Primitive::Cylinder)
        })
        .map(|i| {
            (
                i.transform.w_axis.truncate(),
                i.transform.z_axis.truncate().normalize(),
            )
        })
        .collect();
    assert_eq!(shafts.len(), f.report.axes.len());
    let poses = ghost_link_poses(&f.model, &ghost, &home, k);
    let joints = f.model.chain.joints();
    for (axis, (centre, direction)) in f.report.axes.iter().zip(&shafts) {
        let joint = &joints[axis.joint as usize - 1];
        let child = &f
            .model
            .urdf
            .joints
            .iter()
            .find(|j| j.name == joint.name)
            .expect("joint")
            .child
            .link;
        let frame = poses(child).expect("posed");
        let origin = frame.translation.vector * 1e-3;
        let origin = Vec3::new(origin.x as f32, origin.y as f32, origin.z as f32);
        let off_line = (origin - centre).cross(*direction).length();
        assert!(
            off_line < 1e-4,
            "joint {}: {off_line} m off its drawn axis",
            axis.joint
        );
        let turned = frame.rotation * *joint.axis;
        let along = Vec3::new(turned.x as f32, turned.y as f32, turned.z as f32);
        assert!(
            along.dot(*direction) > 1.0 - 1e-6,
            "joint {}: {along} vs {direction}",
            axis.joint
        );
    }
}

#[test]
fn a_displaced_ghost_link_is_a_blend_of_the_ghost_and_the_background() {
    let (full, flange) = scene_and_flange();
    let with = full.filtered(&[Layer::Robot, Layer::Ghost]);
    let without = full.filtered(&[Layer::Robot]);
    let camera = frame_camera(&without, View::Iso, &[Layer::Robot], 35.0, 4.0 / 3.0);
    let (w, h) = (640, 480);
    let radius = axiscal::render::scene_radius(&with, &camera);
    assert_eq!(radius, axiscal::render::scene_radius(&without, &camera));
    let (x, y) = camera.project(flange, w, h, radius).expect("in front");
    assert!(
        x > 0.0 && x < w as f32 && y > 0.0 && y < h as f32,
        "in view: {x}, {y}"
    );
    let (x, y) = (x as u32, y as u32);
    let background = linear_to_srgb(without.background.truncate());
    let plain = render(&without, &camera, w, h).pixel(x, y);
    assert!(close(plain, background, 2), "without the ghost: {plain:?}");
    // The same pixel over two backgrounds: what changes with the background is its share.
    let mut pixels = Vec::new();
    for grey in [0.0f32, 1.0] {
        let mut scene = with.clone();
        scene.background = glam::Vec4::new(grey, grey, grey, 1.0);
        pixels.push(render(&scene, &camera, w, h).pixel(x, y));
    }
    let (on_black, on_white) = (pixels[0], pixels[1]);
    let coverage: Vec<f32> = (0..3)
        .map(|c| 1.0 - (linear(on_white[c]) - linear(on_black[c])))
        .collect();
    for a in &coverage {
        assert!(
            (GHOST_OPACITY - 0.05..0.8).contains(a),
            "opacity {coverage:?}: {on_black:?} on black, {on_white:?} on white"
        );
    }
    // Over the figure's own background it is neither the background nor the bare ghost.
    let tinted = render(&with, &camera, w, h).pixel(x, y);
    assert!(!close(tinted, background, 20), "{tinted:?}");
    assert!(tinted[0] > tinted[2] + 25, "orange: {tinted:?}");
}

fn linear_to_srgb(c: Vec3) -> [u8; 3] {
    [srgb(c.x), srgb(c.y), srgb(c.z)]
}

/// A translucent slab at `x` (m), 1 m tall, facing a camera on the x axis.
fn slab(scene: &mut Scene, x: f32, half_width: f32) {
    scene.add(
        Geometry::Primitive(Primitive::Cube),
        Mat4::from_scale_rotation_translation(
            Vec3::new(0.1, half_width * 2.0, 1.0),
            glam::Quat::IDENTITY,
            Vec3::new(x, 0.0, 0.0),
        ),
        Vec3::new(0.9, 0.3, 0.05),
        Shading::Translucent,
        Layer::Ghost,
    );
}

#[test]
fn where_the_ghost_overlaps_itself_only_its_nearest_surface_is_blended() {
    let camera = Camera {
        eye: Vec3::new(4.0, 0.0, 0.0),
        target: Vec3::ZERO,
        fov_y_deg: 30.0,
    };
    let mut one = Scene::new();
    one.scale_bar = false;
    slab(&mut one, 0.5, 0.2);
    // A wider slab behind it, drawn after and before it.
    let mut behind = one.clone();
    slab(&mut behind, -0.5, 0.6);
    let mut before = Scene::new();
    before.scale_bar = false;
    slab(&mut before, -0.5, 0.6);
    slab(&mut before, 0.5, 0.2);
    // Two faces in one plane (a cap in a box's face): both reach the nearest depth.
    let mut coplanar = one.clone();
    slab(&mut coplanar, 0.5, 0.3);
    let (w, h) = (320, 240);
    let (x, y) = (w / 2, h / 2);
    let single = render(&one, &camera, w, h).pixel(x, y);
    let background = linear_to_srgb(one.background.truncate());
    assert!(
        !close(single, background, 10),
        "the slab is drawn: {single:?}"
    );
    let same_plane = render(&coplanar, &camera, w, h).pixel(x, y);
    assert!(
        close(same_plane, [single[0], single[1], single[2]], 1),
        "{same_plane:?} where one layer gives {single:?}"
    );
    for scene in [&behind, &before] {
        let both = render(scene, &camera, w, h);
        assert!(
            close(both.pixel(x, y), [single[0], single[1], single[2]], 1),
            "{:?} where one layer gives {single:?}",
            both.pixel(x, y)
        );
        // Beside the front slab the back one is seen, blended.
        let side = both.pixel(x + 45, y);
        assert!(
            !close(side, background, 10) && side[0] > side[2],
            "{side:?}"
        );
    }
    // And an opaque item in front of the ghost hides it.
    let mut covered = behind.clone();
    covered.add(
        Geometry::Primitive(Primitive::Cube),
        Mat4::from_scale_rotation_translation(
            Vec3::new(0.05, 0.1, 0.1),
            glam::Quat::IDENTITY,
            Vec3::new(1.5, 0.0, 0.0),
        ),
        Vec3::new(0.05, 0.2, 0.8),
        Shading::Flat,
        Layer::Robot,
    );
    let blue = render(&covered, &camera, w, h).pixel(x, y);
    assert!(
        close(blue, [srgb(0.05), srgb(0.2), srgb(0.8)], 2),
        "{blue:?}"
    );
}
