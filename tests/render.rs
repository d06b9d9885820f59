//! The renderer on lavapipe: real frames, checked by content.

use std::sync::OnceLock;

use axiscal::render::{Image, Renderer};
use axiscal::scene::{Camera, Geometry, Layer, LegendEntry, Primitive, Scene, Shading, along};
use glam::{Mat4, Vec3};

/// One device per test process, shared by every test (they may run in parallel).
fn renderer() -> &'static Renderer {
    static RENDERER: OnceLock<Renderer> = OnceLock::new();
    RENDERER
        .get_or_init(|| Renderer::new().expect("a Vulkan adapter (install mesa-vulkan-drivers)"))
}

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
