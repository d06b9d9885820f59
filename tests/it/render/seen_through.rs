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
