//! The renderer on lavapipe: real frames, checked by content.

use crate::common;

use axiscal::figure::scene::{
    Camera, Geometry, Layer, LegendEntry, Primitive, Scene, Shading, along,
};
use axiscal::render::Image;
use common::{renderer, repo};
use glam::{Mat4, Vec3};

fn srgb(linear: f32) -> u8 {
    let c = if linear <= 0.0031308 {
        linear * 12.92
    } else {
        1.055 * linear.powf(1.0 / 2.4) - 0.055
    };
    (c * 255.0).round() as u8
}

fn close(pixel: [u8; 4], want: [u8; 3], tolerance: u8) -> bool {
    (0..3).all(|i| pixel[i].abs_diff(want[i]) <= tolerance)
}

fn test_scene() -> (Scene, Camera) {
    let mut scene = Scene::new();
    let red = Vec3::new(0.8, 0.05, 0.05);
    scene.add(
        Geometry::Primitive(Primitive::Sphere),
        Mat4::from_scale_rotation_translation(
            Vec3::splat(0.1),
            glam::Quat::IDENTITY,
            Vec3::new(0.0, 0.0, 0.3),
        ),
        red,
        Shading::Flat,
        Layer::Markers,
    );
    scene.add(
        Geometry::Primitive(Primitive::Cylinder),
        along(
            Vec3::new(-0.5, 0.0, 0.0),
            Vec3::new(0.5, 0.0, 0.0),
            0.02,
            true,
        ),
        Vec3::new(0.05, 0.2, 0.8),
        Shading::Flat,
        Layer::Nominal,
    );
    scene.add(
        Geometry::Primitive(Primitive::Cube),
        Mat4::from_scale_rotation_translation(
            Vec3::new(2.0, 2.0, 0.02),
            glam::Quat::IDENTITY,
            Vec3::new(0.0, 0.0, -0.2),
        ),
        Vec3::splat(0.5),
        Shading::Lit,
        Layer::Grid,
    );
    scene.legend.push(LegendEntry {
        colour: red,
        text: "markers".into(),
        layer: Layer::Markers,
    });
    let camera = Camera {
        eye: Vec3::new(1.5, -2.0, 1.2),
        target: Vec3::new(0.0, 0.0, 0.1),
        fov_y_deg: 40.0,
    };
    (scene, camera)
}

fn render(scene: &Scene, camera: &Camera, w: u32, h: u32) -> Image {
    renderer().render(scene, camera, w, h).expect("renders")
}

#[test]
fn projected_points_show_their_items_colour() {
    let (scene, camera) = test_scene();
    let (w, h) = (640, 480);
    let image = render(&scene, &camera, w, h);
    let radius = axiscal::render::scene_radius(&scene, &camera);
    let (x, y) = camera
        .project(Vec3::new(0.0, 0.0, 0.3), w, h, radius)
        .expect("in front");
    let red = [srgb(0.8), srgb(0.05), srgb(0.05)];
    assert!(
        close(image.pixel(x as u32, y as u32), red, 2),
        "{:?} vs {red:?}",
        image.pixel(x as u32, y as u32)
    );
    let (x, y) = camera
        .project(Vec3::new(0.4, 0.0, 0.0), w, h, radius)
        .expect("in front");
    let blue = [srgb(0.05), srgb(0.2), srgb(0.8)];
    assert!(
        close(image.pixel(x as u32, y as u32), blue, 2),
        "{:?}",
        image.pixel(x as u32, y as u32)
    );
}

mod figures;

/// Primitives are drawn with back faces culled, so every triangle must face outward: its
/// winding (counter-clockwise seen from outside) agrees with its vertex normals and points
/// away from the shape's centre.
#[test]
fn every_primitive_triangle_is_wound_outward() {
    for primitive in Primitive::ALL {
        let mesh = axiscal::render::shapes::primitive_mesh(primitive);
        let (lo, hi) = primitive.extent();
        let centre = (lo + hi) * 0.5;
        let mut checked = 0;
        for t in mesh.indices.chunks_exact(3) {
            let p = |i: u32| Vec3::from(mesh.positions[i as usize]);
            let n = |i: u32| Vec3::from(mesh.normals[i as usize]);
            let (a, b, c) = (p(t[0]), p(t[1]), p(t[2]));
            let face = (b - a).cross(c - a);
            if face.length() < 1e-7 {
                continue; // a sphere's pole: nothing to rasterise
            }
            let centroid = (a + b + c) / 3.0;
            assert!(
                face.dot(n(t[0]) + n(t[1]) + n(t[2])) > 0.0,
                "{primitive:?}: a triangle winds against its normals"
            );
            assert!(
                face.dot(centroid - centre) > 0.0,
                "{primitive:?}: a triangle faces inward"
            );
            checked += 1;
        }
        assert!(checked >= 12, "{primitive:?}: {checked} triangles");
    }
}

/// `--pose K` and the viewer's pose keys: only pose K's markers (and its bracket) stay, with
/// every arc and everything off the markers layer.
#[test]
fn one_pose_keeps_its_markers_and_everything_else() {
    use axiscal::figure::sources::{SourcePaths, Sources};
    let model = axiscal::robot::load_urdf(&repo("models/motoman_aid810.urdf")).expect("model");
    let measurements =
        axiscal::io::measurements::read_measurements(&common::bundled_csv()).expect("data");
    let report = axiscal::calibration::calibrate(
        &measurements,
        axiscal::calibration::Method::Kabsch,
        Some(&model),
        &Default::default(),
    )
    .expect("solves");
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("report.json");
    std::fs::write(&path, serde_json::to_string(&report).expect("json")).expect("write");
    let sources = Sources::load(&SourcePaths {
        report: Some(dir.path().to_path_buf()),
        measurements: Some(common::bundled_csv()),
        ..Default::default()
    })
    .expect("loads a folder with a report.json");
    let (scene, _) = sources.scene(&sources.home_deg(), 1.0);
    let spheres = |s: &Scene| {
        s.items
            .iter()
            .filter(|i| i.geometry == Geometry::Primitive(Primitive::SmallSphere))
            .count()
    };
    // 4 joints x 7 poses x 5 markers; 6 steps per joint.
    assert_eq!(scene.poses(), 7);
    assert_eq!(spheres(&scene), 4 * 7 * 5);
    let one = scene.only_pose(3);
    assert_eq!(spheres(&one), 4 * 5);
    assert!(one.items.iter().all(|i| i.pose.is_none_or(|p| p == 3)));
    let untagged = |s: &Scene| s.items.iter().filter(|i| i.pose.is_none()).count();
    assert_eq!(untagged(&one), untagged(&scene));
    // The bracket belongs to the reference pose.
    let brackets = |s: &Scene| {
        s.items
            .iter()
            .filter(|i| i.pose == Some(0) && i.geometry == Geometry::Primitive(Primitive::Rod))
            .count()
    };
    assert_eq!(brackets(&scene.only_pose(0)), 4 * 5);
    assert_eq!(brackets(&one), 0);
}

/// Relative luminance (WCAG) of an sRGB pixel.
fn luminance(p: [u8; 4]) -> f32 {
    let lin = |c: u8| {
        let c = c as f32 / 255.0;
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    };
    0.2126 * lin(p[0]) + 0.7152 * lin(p[1]) + 0.0722 * lin(p[2])
}

/// Labels and the title are legible over anything and never cover each other or what the
/// scene keeps clear.
mod legibility;

/// A label pushed away from its anchor is tied to it by a leader line; one beside its anchor
/// is not.
mod leaders;

/// The ghost of the calibrated robot: translucent where it is, absent where it is not, and
/// one layer deep wherever it overlaps itself.
mod ghost;

/// The joint axes are [`Shading::SeenThrough`]: where a link hides one, it is still drawn,
/// blended over the link; where nothing hides it, it is drawn as a flat axis always was.
mod seen_through;
