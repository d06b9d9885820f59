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
