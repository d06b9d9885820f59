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

mod figures {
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
            .measurement_from_base
            .expect("frame");
        let measurement_from_base =
            glam::Mat4::from_cols_array_2d(&m.map(|row| row.map(|v| v as f32))).transpose();
        let base_from_measurement = measurement_from_base.inverse();
        // The cube corner at the measurement origin, and a marker of joint 4's reference pose.
        let marker = f.measurements.joints[1].poses[0].markers[0]
            .as_ref()
            .expect("seen")
            .position;
        for point_mm in [
            Vec3::ZERO,
            Vec3::new(marker.x as f32, marker.y as f32, marker.z as f32),
        ] {
            let p = base_from_measurement.transform_point3(point_mm) * 1e-3;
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
            &scenario.measurement_from_base,
            &scenario.markers,
            &plan,
            &noise,
            None,
            1,
        );
        let names: Vec<String> = scenario.markers.iter().map(|(n, _)| n.clone()).collect();
        let csv = validation_csv(&rows, &names, "", 4);
        let data = axiscal::io::measurements::parse_validation(
            csv.as_bytes(),
            std::path::Path::new("v.csv"),
        )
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
        let base_from_measurement = m.inverse();
        let scene_at = |exaggerate: f64| {
            let mut scene = Scene::new();
            axiscal::figure::misses::add_misses(&mut scene, &v, &base_from_measurement, exaggerate);
            scene
        };
        let exaggerated = scene_at(10.0);
        let camera = frame_camera(&exaggerated, View::Iso, &ALL, 35.0, 4.0 / 3.0);
        let (w, h) = (800, 600);
        let radius = axiscal::render::scene_radius(&exaggerated, &camera);
        let project = |p_mm: nalgebra::Vector3<f64>| {
            let p = (base_from_measurement * nalgebra::Point3::from(p_mm)).coords * 1e-3;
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
}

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
mod legibility {
    use super::*;
    use axiscal::figure::overlay::{FigureLayout, PANEL, Rect, figure_layout};
    use axiscal::figure::scene::{KeepClear, Label};
    use axiscal::render::glyphs::Atlas;

    fn atlas() -> Atlas {
        Atlas::new(axiscal::assets::FONT).expect("the bundled font")
    }

    fn layout(scene: &Scene, camera: &Camera, w: u32, h: u32) -> FigureLayout {
        let radius = axiscal::render::scene_radius(scene, camera);
        figure_layout(scene, camera, w, h, radius, &atlas())
    }

    /// A black wall filling the view, a label anchored in the middle of it and a title.
    fn dark_scene() -> (Scene, Camera) {
        let mut scene = Scene::new();
        scene.add(
            Geometry::Primitive(Primitive::Cube),
            Mat4::from_scale(Vec3::new(0.02, 10.0, 10.0)),
            Vec3::ZERO,
            Shading::Flat,
            Layer::Robot,
        );
        scene.labels.push(Label {
            anchor: Vec3::new(0.0, 0.0, 0.0),
            text: "J5".into(),
            colour: axiscal::figure::style::LABEL_INK,
            layer: Layer::Nominal,
        });
        scene.title = Some("A title over the dark base".into());
        let camera = Camera {
            eye: Vec3::new(2.0, 0.0, 0.0),
            target: Vec3::ZERO,
            fov_y_deg: 40.0,
        };
        (scene, camera)
    }

    /// The pixels of the panel's left margin (between its rim and its text) and the darkest
    /// pixel of its text.
    fn margin_and_ink(image: &Image, panel: &Rect, text_left: f32) -> (Vec<[u8; 4]>, [u8; 4]) {
        let (y0, y1) = (panel.min[1].ceil() as u32 + 3, panel.max[1] as u32 - 3);
        // Just inside the rim: a glyph's hook (J's) may reach left of the text's origin.
        let x = (panel.min[0] + 2.0).ceil() as u32;
        assert!((x as f32) < text_left - 2.0);
        let margin = (y0..y1).map(|y| image.pixel(x, y)).collect();
        let ink = (y0..y1)
            .flat_map(|y| (text_left as u32..panel.max[0] as u32 - 3).map(move |x| (x, y)))
            .map(|(x, y)| image.pixel(x, y))
            .min_by(|a, b| luminance(*a).total_cmp(&luminance(*b)))
            .expect("a text area");
        (margin, ink)
    }

    #[test]
    fn labels_and_the_title_sit_on_a_backing_panel_over_a_dark_region() {
        let (scene, camera) = dark_scene();
        let (w, h) = (1920, 1080);
        let image = render(&scene, &camera, w, h);
        let placed = layout(&scene, &camera, w, h);
        let [label] = placed.labels.as_slice() else {
            panic!("one label: {:?}", placed.labels);
        };
        // The wall really is dark beside the panel.
        let beside = image.pixel(label.panel.max[0] as u32 + 30, label.panel.max[1] as u32);
        assert!(luminance(beside) < 0.01, "{beside:?}");
        // The panel over black: its own white at its opacity, in linear light.
        let backing = srgb(PANEL[3]);
        let (margin, ink) = margin_and_ink(&image, &label.panel, label.origin[0]);
        for p in &margin {
            assert!(
                close(*p, [backing; 3], 3),
                "{p:?} is not the panel's {backing}"
            );
        }
        let contrast = (luminance(margin[0]) + 0.05) / (luminance(ink) + 0.05);
        assert!(
            contrast > 10.0,
            "label contrast {contrast}: {ink:?} on {:?}",
            margin[0]
        );

        // The title: its panel's rows at the bottom centre, and the panel's extent on them.
        let x = w / 2;
        let bright = |x: u32, y: u32| luminance(image.pixel(x, y)) > 0.5;
        let rows: Vec<u32> = (h / 2..h).filter(|&y| bright(x, y)).collect();
        assert!(
            rows.len() > 20,
            "a title panel at the bottom: {} rows",
            rows.len()
        );
        let top = rows[0] + 2;
        let x0 = (0..x)
            .rev()
            .find(|&x| !bright(x, top))
            .expect("the panel's left edge");
        let x1 = (x..w)
            .find(|&x| !bright(x, top))
            .expect("the panel's right edge");
        assert!(x1 - x0 > 200, "the panel spans the title: {x0}..{x1}");
        let darkest = (top..*rows.last().expect("rows"))
            .flat_map(|y| (x0 + 8..x1 - 8).map(move |x| (x, y)))
            .map(|(x, y)| image.pixel(x, y))
            .min_by(|a, b| luminance(*a).total_cmp(&luminance(*b)))
            .expect("pixels");
        let contrast = (luminance(image.pixel(x0 + 4, top)) + 0.05) / (luminance(darkest) + 0.05);
        assert!(contrast > 10.0, "title contrast {contrast}");
    }

    fn assert_clear(placed: &FigureLayout, what: &str) {
        for (i, a) in placed.labels.iter().enumerate() {
            for b in &placed.labels[i + 1..] {
                assert_eq!(
                    a.panel.overlap(&b.panel),
                    0.0,
                    "{what}: {} and {} overlap",
                    a.text,
                    b.text
                );
            }
            for (centre, radius) in &placed.keep_clear {
                assert!(
                    !a.panel.touches_disc(*centre, *radius),
                    "{what}: {} covers a keep-clear point at {centre:?}",
                    a.text
                );
            }
        }
    }

    #[test]
    fn labels_crowded_at_one_point_next_to_a_corner_target_are_spread_apart() {
        let (mut scene, camera) = dark_scene();
        scene.labels = (1..=6)
            .map(|j| Label {
                anchor: Vec3::new(0.0, 0.0, 0.0),
                text: format!("J{j}"),
                colour: axiscal::figure::style::LABEL_INK,
                layer: Layer::Nominal,
            })
            .collect();
        // A survey target just up and right of the anchor, where the first label would go.
        scene.keep_clear.push(KeepClear {
            centre: Vec3::new(0.0, -0.05, 0.05),
            radius: 0.015,
            layer: Layer::Cube,
        });
        let placed = layout(&scene, &camera, 800, 450);
        assert_eq!(placed.labels.len(), 6);
        assert_eq!(placed.keep_clear.len(), 1);
        assert_clear(&placed, "crowded");
        // The title's panel too.
        let title = placed
            .shapes
            .iter()
            .find_map(|s| match s {
                axiscal::figure::overlay::OverlayShape::Rect { min, max, .. } if min[1] > 300.0 => {
                    Some(Rect {
                        min: *min,
                        max: *max,
                    })
                }
                _ => None,
            })
            .expect("the title's panel");
        for label in &placed.labels {
            assert_eq!(
                label.panel.overlap(&title),
                0.0,
                "{} on the title",
                label.text
            );
        }
    }

    #[test]
    fn the_demo_figures_labels_are_clear_of_each_other_and_the_cube_corners() {
        use axiscal::figure::framing::{View, frame_camera};
        let f = crate::common::demo();
        let figures = axiscal::figure::demo::figures(&f.model, &f.report, &f.measurements);
        // The marker figure shows only the calibrated axes, and names them.
        let markers = figures
            .iter()
            .find(|f| f.name == "markers.png")
            .expect("the markers figure");
        let names: Vec<&str> = markers
            .scene
            .labels
            .iter()
            .map(|l| l.text.as_str())
            .collect();
        let wanted: Vec<String> = f
            .report
            .axes
            .iter()
            .map(|a| format!("J{}", a.joint))
            .collect();
        assert_eq!(names, wanted);
        assert!(
            markers
                .scene
                .labels
                .iter()
                .all(|l| l.layer == Layer::Calibrated)
        );
        let mut corners = 0;
        for figure in &figures {
            let (w, h) = axiscal::figure::demo::SIZE;
            let placed = layout(&figure.scene, &figure.camera, w, h);
            corners += placed.keep_clear.len();
            assert_clear(&placed, figure.name);
        }
        assert!(
            corners >= 8,
            "the cube's corner targets are kept clear: {corners}"
        );
        // The wrist from other cameras too.
        let scene = f.scene(10.0);
        for view in [View::Iso, View::Front, View::Side, View::Top] {
            let camera = frame_camera(&scene, view, &Layer::ALL, 35.0, 16.0 / 9.0);
            assert_clear(&layout(&scene, &camera, 1280, 720), &format!("{view:?}"));
        }
    }
}

/// A label pushed away from its anchor is tied to it by a leader line; one beside its anchor
/// is not.
mod leaders {
    use super::*;
    use axiscal::figure::overlay::{
        FigureLayout, LEADER, OverlayShape, PlacedLabel, figure_layout,
    };
    use axiscal::figure::scene::{KeepClear, Label};
    use axiscal::render::glyphs::Atlas;

    const W: u32 = 1920;
    const H: u32 = 1080;

    /// One label anchored at the origin on the light background, seen head on; with
    /// `blocked`, a keep-clear disc about the anchor that every candidate next to it touches
    /// and those a panel further out do not.
    fn scene(blocked: bool) -> (Scene, Camera) {
        let mut scene = Scene::new();
        scene.labels.push(Label {
            anchor: Vec3::ZERO,
            text: "J4".into(),
            colour: axiscal::figure::style::LABEL_INK,
            layer: Layer::Nominal,
        });
        if blocked {
            // About 18 pixels at this camera (742 per metre at the target), plus the
            // layout's own 4-pixel margin: beyond the nearest candidates' 8-pixel gap,
            // short of the next ring (two gaps and a panel out).
            scene.keep_clear.push(KeepClear {
                centre: Vec3::ZERO,
                radius: 0.025,
                layer: Layer::Cube,
            });
        }
        let camera = Camera {
            eye: Vec3::new(2.0, 0.0, 0.0),
            target: Vec3::ZERO,
            fov_y_deg: 40.0,
        };
        (scene, camera)
    }

    fn placed(scene: &Scene, camera: &Camera) -> (FigureLayout, PlacedLabel, [f32; 2]) {
        let radius = axiscal::render::scene_radius(scene, camera);
        let atlas = Atlas::new(axiscal::assets::FONT).expect("the bundled font");
        let layout = figure_layout(scene, camera, W, H, radius, &atlas);
        let (x, y) = camera
            .project(Vec3::ZERO, W, H, radius)
            .expect("the anchor is in view");
        let [label] = layout.labels.as_slice() else {
            panic!("one label: {:?}", layout.labels);
        };
        let label = label.clone();
        (layout, label, [x, y])
    }

    fn lerp(a: [f32; 2], b: [f32; 2], t: f32) -> [f32; 2] {
        [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t]
    }

    /// The pixel nearest `p` and its eight neighbours (a thin line's centre falls between
    /// pixel centres).
    fn around(image: &Image, p: [f32; 2]) -> Vec<[u8; 4]> {
        let (x, y) = (p[0].floor() as i64, p[1].floor() as i64);
        (-1..=1)
            .flat_map(|dy| (-1..=1).map(move |dx| (x + dx, y + dy)))
            .map(|(x, y)| image.pixel(x as u32, y as u32))
            .collect()
    }

    #[test]
    fn a_label_pushed_from_its_anchor_has_a_leader_line_to_its_panel() {
        let (scene, camera) = scene(true);
        let (layout, label, anchor) = placed(&scene, &camera);
        let gap = 8.0 * H as f32 / 1080.0;
        assert!(
            label.panel.distance(anchor) > 2.0 * gap,
            "the keep-clear disc pushed the label away: {:?} from {anchor:?}",
            label.panel
        );
        let (from, to) = label.leader.expect("a leader line");
        assert_eq!(from, anchor);
        // It ends on the panel's edge, and every other point of it is outside the panel.
        assert!(
            label.panel.distance(to) < 1e-3,
            "{to:?} on {:?}",
            label.panel
        );
        for i in 0..100 {
            let p = lerp(from, to, i as f32 / 100.0);
            assert!(label.panel.distance(p) > 0.0, "{p:?} inside the panel");
        }
        assert!(
            layout
                .shapes
                .iter()
                .any(|s| matches!(s, OverlayShape::Line { .. })),
            "the layout draws it"
        );

        let image = render(&scene, &camera, W, H);
        let line = [srgb(LEADER[0]), srgb(LEADER[1]), srgb(LEADER[2])];
        let length = ((to[0] - from[0]).powi(2) + (to[1] - from[1]).powi(2)).sqrt();
        assert!(length > 15.0, "a leader {length} pixels long");
        // Every pixel along it, short of the panel's rim, is the line's dark grey.
        let steps = length as usize;
        for i in 0..steps - 2 {
            let p = lerp(from, to, i as f32 / length);
            let darkest = around(&image, p)
                .into_iter()
                .min_by(|a, b| luminance(*a).total_cmp(&luminance(*b)))
                .expect("pixels");
            assert!(
                close(darkest, line, 12),
                "{darkest:?} at {p:?} is not the leader's {line:?}"
            );
        }
        // It stops at the panel: carried on inside, the panel's margin stays the panel's
        // white (over the light background).
        let inside = lerp(
            to,
            [
                (label.panel.min[0] + label.panel.max[0]) * 0.5,
                (label.panel.min[1] + label.panel.max[1]) * 0.5,
            ],
            0.15,
        );
        let p = image.pixel(inside[0] as u32, inside[1] as u32);
        assert!(luminance(p) > 0.8, "{p:?} inside the panel at {inside:?}");
        // And the background beside the line is untouched.
        let b = scene.background;
        let background = [srgb(b.x), srgb(b.y), srgb(b.z)];
        let mid = lerp(from, to, 0.5);
        let beside = image.pixel(mid[0] as u32 + 6, mid[1] as u32 + 6);
        assert!(close(beside, background, 3), "{beside:?} beside the line");
    }

    #[test]
    fn a_label_beside_its_anchor_has_no_leader_line() {
        let (scene, camera) = scene(false);
        let (layout, label, anchor) = placed(&scene, &camera);
        assert!(label.leader.is_none(), "{:?}", label.leader);
        assert!(
            !layout
                .shapes
                .iter()
                .any(|s| matches!(s, OverlayShape::Line { .. })),
            "no line in the layout"
        );
        let image = render(&scene, &camera, W, H);
        let b = scene.background;
        let background = [srgb(b.x), srgb(b.y), srgb(b.z)];
        // Between the anchor and the panel's nearest point, only background.
        let to = label.panel.edge_towards(anchor);
        let length = ((to[0] - anchor[0]).powi(2) + (to[1] - anchor[1]).powi(2)).sqrt();
        assert!(length > 4.0, "the panel is {length} pixels from its anchor");
        for i in 1..(length as usize).saturating_sub(2) {
            let p = lerp(anchor, to, i as f32 / length);
            for pixel in around(&image, p) {
                assert!(close(pixel, background, 3), "{pixel:?} at {p:?}");
            }
        }
    }
}

/// The ghost of the calibrated robot: translucent where it is, absent where it is not, and
/// one layer deep wherever it overlaps itself.
mod ghost {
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
        let at = ghost_link_poses(&f.model, &ghost, &home, EXAGGERATE)("link_6").expect("posed")
            * flange;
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
                i.layer == Layer::Calibrated
                    && i.geometry == Geometry::Primitive(Primitive::Cylinder)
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
}

/// The joint axes are [`Shading::SeenThrough`]: where a link hides one, it is still drawn,
/// blended over the link; where nothing hides it, it is drawn as a flat axis always was.
mod seen_through {
    use super::*;

    const BOX: Vec3 = Vec3::new(0.5, 0.5, 0.5);
    const AXIS: Vec3 = Vec3::new(0.95, 0.28, 0.02);

    /// Looking down the x axis at the origin.
    fn camera() -> Camera {
        Camera {
            eye: Vec3::new(4.0, 0.0, 0.0),
            target: Vec3::ZERO,
            fov_y_deg: 30.0,
        }
    }

    /// An opaque, flat box of half-size 0.3 m at the origin, and an axis along y from `from`
    /// to `to` (0.02 m radius).
    fn scene(from: Vec3, to: Vec3, shading: Shading) -> Scene {
        let mut scene = Scene::new();
        scene.scale_bar = false;
        scene.add(
            Geometry::Primitive(Primitive::Cube),
            Mat4::from_scale(Vec3::splat(0.6)),
            BOX,
            Shading::Flat,
            Layer::Robot,
        );
        scene.add(
            Geometry::Primitive(Primitive::Cylinder),
            along(from, to, 0.02, true),
            AXIS,
            shading,
            Layer::Calibrated,
        );
        scene
    }

    fn rgb(c: Vec3) -> [u8; 3] {
        [srgb(c.x), srgb(c.y), srgb(c.z)]
    }

    #[test]
    fn an_axis_inside_a_box_is_seen_through_it_and_the_rest_of_the_box_is_unchanged() {
        let (from, to) = (Vec3::new(0.0, -0.2, 0.0), Vec3::new(0.0, 0.2, 0.0));
        let hidden = scene(from, to, Shading::SeenThrough);
        let (w, h) = (320, 240);
        let image = render(&hidden, &camera(), w, h);
        let radius = axiscal::render::scene_radius(&hidden, &camera());
        let (x, y) = camera()
            .project((from + to) * 0.5, w, h, radius)
            .expect("in front");
        let mid = image.pixel(x as u32, y as u32);
        let (boxed, axis) = (rgb(BOX), rgb(AXIS));
        assert!(!close(mid, boxed, 10), "the axis shows: {mid:?}");
        assert!(!close(mid, axis, 10), "the box is in front: {mid:?}");
        for c in 0..3 {
            let (lo, hi) = (boxed[c].min(axis[c]), boxed[c].max(axis[c]));
            assert!(
                (lo..=hi).contains(&mid[c]),
                "channel {c} of {mid:?} blends {boxed:?} and {axis:?}"
            );
        }
        // Beside the axis, inside the box's outline, the box alone.
        let (x, y) = camera()
            .project(Vec3::new(0.0, 0.0, 0.2), w, h, radius)
            .expect("in front");
        let beside = image.pixel(x as u32, y as u32);
        assert!(close(beside, boxed, 1), "{beside:?} vs {boxed:?}");
        // The same axis drawn flat is hidden: the X-ray is what shows it.
        let flat = render(&scene(from, to, Shading::Flat), &camera(), w, h);
        let (x, y) = camera()
            .project((from + to) * 0.5, w, h, radius)
            .expect("in front");
        assert!(close(flat.pixel(x as u32, y as u32), boxed, 1));
    }

    #[test]
    fn an_axis_nothing_hides_is_drawn_as_a_flat_one_was() {
        let (w, h) = (320, 240);
        // In front of the box, and sticking out of it on both sides (its middle hidden).
        let cases = [
            (Vec3::new(0.5, -0.4, 0.0), Vec3::new(0.5, 0.4, 0.0)),
            (Vec3::new(0.0, -0.8, 0.1), Vec3::new(0.0, 0.8, 0.1)),
        ];
        for (from, to) in cases {
            let seen = render(&scene(from, to, Shading::SeenThrough), &camera(), w, h);
            let flat = render(&scene(from, to, Shading::Flat), &camera(), w, h);
            let differing: Vec<(u32, u32)> = (0..h)
                .flat_map(|y| (0..w).map(move |x| (x, y)))
                .filter(|&(x, y)| seen.pixel(x, y) != flat.pixel(x, y))
                .collect();
            let radius = axiscal::render::scene_radius(&scene(from, to, Shading::Flat), &camera());
            let project = |p: Vec3| camera().project(p, w, h, radius).expect("in front");
            // Only pixels inside the box's outline (and its edge pixels, part box) may differ:
            // where the axis is hidden.
            let (left, _) = project(Vec3::new(0.3, -0.3, 0.0));
            let (right, _) = project(Vec3::new(0.3, 0.3, 0.0));
            let outline = left.min(right) - 1.0..=left.max(right) + 1.0;
            assert!(
                differing
                    .iter()
                    .all(|&(x, _)| outline.contains(&(x as f32))),
                "{} pixels differ, some outside the box, e.g. {:?}",
                differing.len(),
                differing.first()
            );
            let fully_visible = from.x > 0.3;
            assert_eq!(differing.is_empty(), fully_visible, "{from} to {to}");
            // Where the axis sticks out, it is the flat axis colour.
            let (x, y) = project(Vec3::new(from.x, -0.6, from.z));
            let out = seen.pixel(x as u32, y as u32);
            if !fully_visible {
                assert!(close(out, rgb(AXIS), 1), "{out:?}");
            }
        }
    }

    #[test]
    fn axes_do_not_x_ray_each_other() {
        // A thin axis inside a thick one, in front of the box: nothing but the axes hides it.
        let (w, h) = (320, 240);
        let both = |shading: Shading| {
            let mut s = scene(Vec3::new(0.5, -0.4, 0.0), Vec3::new(0.5, 0.4, 0.0), shading);
            s.add(
                Geometry::Primitive(Primitive::Cylinder),
                along(
                    Vec3::new(0.5, -0.45, 0.0),
                    Vec3::new(0.5, 0.45, 0.0),
                    0.01,
                    true,
                ),
                Vec3::new(0.3, 0.04, 0.55),
                shading,
                Layer::Nominal,
            );
            render(&s, &camera(), w, h)
        };
        assert_eq!(
            both(Shading::SeenThrough).rgba,
            both(Shading::Flat).rgba,
            "an axis hidden only by an axis is not X-rayed"
        );
    }
}
