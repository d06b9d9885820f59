use super::*;
use axiscal::figure::overlay::{FigureLayout, LEADER, OverlayShape, PlacedLabel, figure_layout};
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
