use super::*;
use crate::common::demo;
use axiscal::figure::framing::{View, frame_camera};
use axiscal::figure::style::{CALIBRATED, NOMINAL};

fn figure(exaggerate: f64) -> Scene {
    demo().scene(exaggerate)
}

const ALL: [Layer; 9] = Layer::ALL;

fn linear_to_srgb(c: Vec3) -> [u8; 3] {
    [srgb(c.x), srgb(c.y), srgb(c.z)]
}

fn count(image: &Image, colour: [u8; 3]) -> usize {
    (0..image.height)
        .flat_map(|y| (0..image.width).map(move |x| (x, y)))
        .filter(|&(x, y)| close(image.pixel(x, y), colour, 3))
        .count()
}

#[test]
fn nominal_axes_land_where_the_camera_projects_them() {
    let scene = figure(1.0).filtered(&[Layer::Nominal]);
    let camera = frame_camera(&scene, View::Iso, &ALL, 35.0, 4.0 / 3.0);
    let (w, h) = (800, 600);
    let image = render(&scene, &camera, w, h);
    let radius = axiscal::render::scene_radius(&scene, &camera);
    let f = demo();
    for (joint, line) in f.model.chain.axes(f.report.home_deg()) {
        // A point on the shaft, 150 mm out from the joint origin.
        let p = (line.point + line.direction * 150.0) * 1e-3;
        let (x, y) = camera
            .project(Vec3::new(p.x as f32, p.y as f32, p.z as f32), w, h, radius)
            .expect("in view");
        let pixel = image.pixel(x.round() as u32, y.round() as u32);
        assert!(
            close(pixel, linear_to_srgb(NOMINAL), 3),
            "joint {joint}: {pixel:?} at ({x}, {y})"
        );
    }
}

#[test]
fn markers_and_cube_corner_are_drawn_where_they_are() {
    let f = demo();
    let scene = figure(1.0).filtered(&[Layer::Markers, Layer::Cube]);
    let camera = frame_camera(&scene, View::Iso, &ALL, 35.0, 4.0 / 3.0);
    let (w, h) = (800, 600);
    let image = render(&scene, &camera, w, h);
    let radius = axiscal::render::scene_radius(&scene, &camera);
    let background = linear_to_srgb(scene.background.truncate());
    let m = f
        .report
        .nominal
        .as_ref()
        .expect("nominal")
        .base_to_measurement
        .expect("frame");
    let base_to_measurement =
        glam::Mat4::from_cols_array_2d(&m.map(|row| row.map(|v| v as f32))).transpose();
    let measurement_to_base = base_to_measurement.inverse();
    // The cube corner at the measurement origin, and a marker of joint 4's reference pose.
    let marker = f.measurements.joints[1].poses[0].markers[0]
        .as_ref()
        .expect("seen")
        .position;
    for point_mm in [
        Vec3::ZERO,
        Vec3::new(marker.x as f32, marker.y as f32, marker.z as f32),
    ] {
        let p = measurement_to_base.transform_point3(point_mm) * 1e-3;
        let (x, y) = camera.project(p, w, h, radius).expect("in view");
        let pixel = image.pixel(x.round() as u32, y.round() as u32);
        assert!(
            !close(pixel, background, 6),
            "nothing drawn at {p} -> ({x}, {y}): {pixel:?}"
        );
    }
}

/// The demo's ml calibration validated at a few simulated configurations of its robot,
/// the markers of one pose kept.
fn validation() -> axiscal::calibration::accuracy::Validation {
    use axiscal::experiment::montecarlo::Scenario;
    use axiscal::experiment::paper;
    use axiscal::experiment::validation_poses::{
        ValidationPlan, simulate_validation, validation_csv,
    };
    let f = demo();
    let scenario = Scenario::paper();
    let plan = ValidationPlan {
        joints: scenario.protocol.joints.clone(),
        home_deg: scenario.protocol.home_deg.clone(),
        limits_deg: f.model.limits_deg(),
        count: 3,
        repeats: 1,
        gain_error: 0.0,
    };
    let noise = paper::noise(paper::SAMPLES);
    let rows = simulate_validation(
        &scenario.robot,
        &scenario.base_to_measurement,
        &scenario.markers,
        &plan,
        &noise,
        None,
        1,
    );
    let names: Vec<String> = scenario.markers.iter().map(|(n, _)| n.clone()).collect();
    let csv = validation_csv(&rows, &names, "", 4);
    let data =
        axiscal::io::measurements::parse_validation(csv.as_bytes(), std::path::Path::new("v.csv"))
            .expect("reads");
    let mut v = axiscal::calibration::accuracy::validate(&f.report, &f.model, &data, "r")
        .expect("validates");
    v.markers.retain(|m| m.pose == 1);
    v
}

#[test]
fn validation_errors_are_drawn_from_each_marker_to_its_exaggerated_predictions() {
    let f = demo();
    let v = validation();
    let m = f
        .report
        .nominal
        .as_ref()
        .and_then(|n| n.measurement_from_base_isometry())
        .expect("a base fit");
    let measurement_to_base = m.inverse();
    let scene_at = |exaggerate: f64| {
        let mut scene = Scene::new();
        axiscal::figure::misses::add_misses(&mut scene, &v, &measurement_to_base, exaggerate);
        scene
    };
    let exaggerated = scene_at(10.0);
    let camera = frame_camera(&exaggerated, View::Iso, &ALL, 35.0, 4.0 / 3.0);
    let (w, h) = (800, 600);
    let radius = axiscal::render::scene_radius(&exaggerated, &camera);
    let project = |p_mm: nalgebra::Vector3<f64>| {
        let p = (measurement_to_base * nalgebra::Point3::from(p_mm)).coords * 1e-3;
        let (x, y) = camera
            .project(Vec3::new(p.x as f32, p.y as f32, p.z as f32), w, h, radius)
            .expect("in view");
        (x.round() as u32, y.round() as u32)
    };
    let image = render(&exaggerated, &camera, w, h);
    let true_size = render(&scene_at(1.0), &camera, w, h);
    let background = linear_to_srgb(exaggerated.background.truncate());
    let (mut on_rod, mut gone) = (0, 0);
    for marker in &v.markers {
        let measured = nalgebra::Vector3::from(marker.measured);
        let (x, y) = project(measured);
        assert!(
            !close(image.pixel(x, y), background, 6),
            "{}: no marker at ({x}, {y})",
            marker.marker
        );
        // 60% of the way to the nominal prediction drawn 10 times as far: on its rod at
        // 10 x, empty at true size.
        let miss = nalgebra::Vector3::from(marker.nominal) - measured;
        let (x, y) = project(measured + miss * 6.0);
        on_rod += usize::from(close(image.pixel(x, y), linear_to_srgb(NOMINAL), 3));
        gone += usize::from(close(true_size.pixel(x, y), background, 3));
    }
    // A rod may pass behind another marker's sphere; most are seen.
    let n = v.markers.len();
    assert!(
        on_rod + 1 >= n && gone + 1 >= n,
        "{on_rod} and {gone} of {n}"
    );
}

#[test]
fn hiding_a_layer_removes_its_colour() {
    let full = figure(10.0);
    let camera = frame_camera(&full, View::Wrist, &ALL, 35.0, 16.0 / 9.0);
    let shown = render(&full, &camera, 640, 360);
    let without = [
        Layer::Robot,
        Layer::Nominal,
        Layer::Markers,
        Layer::Cube,
        Layer::Grid,
    ];
    let hidden = render(&full.filtered(&without), &camera, 640, 360);
    let orange = linear_to_srgb(CALIBRATED);
    let (with, without) = (count(&shown, orange), count(&hidden, orange));
    assert!(with > 200, "calibrated axes visible: {with}");
    // What is left of the colour is shading elsewhere that happens to match: a few pixels.
    assert!(without * 20 < with, "{without} of {with} pixels remain");
    assert_eq!((shown.width, shown.height), (640, 360));
    // No pixel is left unwritten black.
    assert_eq!(count(&shown, [0, 0, 0]), 0);
}

#[test]
fn the_same_inputs_give_the_same_image_and_transparency_works() {
    let mut scene = figure(1.0);
    let camera = frame_camera(&scene, View::Front, &ALL, 35.0, 4.0 / 3.0);
    let a = render(&scene, &camera, 320, 240);
    let b = render(&scene, &camera, 320, 240);
    let differing = a.rgba.iter().zip(&b.rgba).filter(|(x, y)| x != y).count();
    assert_eq!(differing, 0, "two renders differ in {differing} bytes");
    scene.background.w = 0.0;
    let clear = render(&scene.filtered(&[Layer::Robot]), &camera, 320, 240);
    assert_eq!(clear.pixel(0, 0)[3], 0, "transparent corner");
    assert!(
        clear.rgba.chunks(4).any(|p| p[3] == 255),
        "the robot is opaque"
    );
}
