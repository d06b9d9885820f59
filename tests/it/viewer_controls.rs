//! The viewer's keys and mouse, without a window: each input's effect on the camera and the
//! figure, checked against the geometry it promises; the scripted-input format; and which
//! joint a click picks, for a known camera.

use std::path::Path;

use axiscal::figure::framing::View;
use axiscal::figure::pick::pick;
use axiscal::figure::scene::{Camera, JointAxis, Layer, Scene};
use axiscal::viewer::controls::{Button, Effect, FileState, Input, Key, PanelPasses, ViewState};
use axiscal::viewer::script::{Step, parse};
use glam::Vec3;

fn state() -> ViewState {
    ViewState {
        camera: Camera {
            eye: Vec3::new(3.0, -4.0, 2.5),
            target: Vec3::new(0.4, 0.1, 0.9),
            fov_y_deg: 35.0,
        },
        size: (1280, 720),
        layers: Layer::ALL.to_vec(),
        pose: None,
        poses: 3,
        exaggerate: 1.0,
        q_deg: vec![0.0, 0.0, 0.0, 0.0, 30.0, 0.0],
        home_deg: vec![0.0, 0.0, 0.0, 0.0, 30.0, 0.0],
        joint: 0,
        help: false,
        panels: true,
    }
}

fn key(name: &str) -> Input {
    Input::Key {
        key: Key::from_name(name).expect("a known key"),
        shift: false,
    }
}

fn shifted(name: &str) -> Input {
    Input::Key {
        key: Key::from_name(name).expect("a known key"),
        shift: true,
    }
}

/// Azimuth about z and elevation of the eye seen from the target, degrees.
fn angles(camera: &Camera) -> (f32, f32, f32) {
    let d = camera.eye - camera.target;
    (
        d.y.atan2(d.x).to_degrees(),
        (d.z / d.length()).asin().to_degrees(),
        d.length(),
    )
}

#[test]
fn arrows_and_left_drags_orbit_about_the_target() {
    let mut s = state();
    let (az0, el0, d0) = angles(&s.camera);
    for _ in 0..3 {
        assert_eq!(s.apply(key("right")), Effect::Redraw);
    }
    // Dragging 50 px to the left turns the other way from dragging right: +15 degrees.
    s.apply(Input::Drag {
        button: Button::Left,
        dx: -50.0,
        dy: 0.0,
    });
    let (az, el, d) = angles(&s.camera);
    assert!((az - az0 - 30.0).abs() < 1e-3, "azimuth {az0} -> {az}");
    assert!((el - el0).abs() < 1e-3 && (d - d0).abs() < 1e-4);
    assert_eq!(s.camera.target, state().camera.target);
    s.apply(key("up"));
    let (_, el, _) = angles(&s.camera);
    assert!((el - el0 - 5.0).abs() < 1e-3);
    // Never over the pole, where the azimuth would flip.
    for _ in 0..40 {
        s.apply(key("up"));
    }
    let (_, el, d) = angles(&s.camera);
    assert!((el - 89.0).abs() < 1e-3 && (d - d0).abs() < 1e-4, "{el}");
}

#[test]
fn a_pan_moves_the_target_with_the_cursor() {
    let mut s = state();
    let before = s.camera;
    let (w, h) = s.size;
    s.apply(Input::Drag {
        button: Button::Right,
        dx: 80.0,
        dy: -30.0,
    });
    // The old target, seen by the moved camera, is where the cursor took it.
    let (x, y) = s
        .camera
        .project(before.target, w, h, 5.0)
        .expect("in front");
    assert!(
        (x - (w as f32 / 2.0 + 80.0)).abs() < 0.05,
        "x {x}, wanted {}",
        w as f32 / 2.0 + 80.0
    );
    assert!((y - (h as f32 / 2.0 - 30.0)).abs() < 0.05, "y {y}");
    assert!(((s.camera.eye - s.camera.target) - (before.eye - before.target)).length() < 1e-5);
    // Shift+arrow pans by 5% of the height; middle drags pan like right drags.
    let mut t = state();
    t.apply(shifted("left"));
    let mut u = state();
    u.apply(Input::Drag {
        button: Button::Middle,
        dx: 36.0,
        dy: 0.0,
    });
    assert!((t.camera.target - u.camera.target).length() < 1e-5);
}

#[test]
fn the_wheel_and_plus_minus_zoom_towards_the_target() {
    let mut s = state();
    let (_, _, d0) = angles(&s.camera);
    s.apply(Input::Scroll { lines: 2.0 });
    let (_, _, d) = angles(&s.camera);
    assert!((d - d0 * 0.81).abs() < 1e-4);
    s.apply(key("-"));
    s.apply(key("-"));
    let (_, _, d) = angles(&s.camera);
    assert!((d - d0).abs() < 1e-4);
    assert_eq!(s.camera.target, state().camera.target);
}

#[test]
fn letters_toggle_layers_and_digits_pick_presets() {
    let mut s = state();
    assert_eq!(s.apply(key("n")), Effect::Refilter);
    assert!(!s.layers.contains(&Layer::Nominal));
    assert_eq!(s.apply(key("N")), Effect::Refilter);
    assert!(s.layers.contains(&Layer::Nominal));
    for (name, layer) in [
        ("r", Layer::Robot),
        ("c", Layer::Calibrated),
        ("m", Layer::Markers),
        ("b", Layer::Cube),
        ("g", Layer::Grid),
        ("l", Layer::Labels),
        ("e", Layer::Errors),
        ("o", Layer::Ghost),
    ] {
        s.apply(key(name));
        assert!(!s.layers.contains(&layer), "{name}");
    }
    assert!(s.layers == [Layer::Nominal]);
    for (digit, view) in [
        ("1", View::Iso),
        ("2", View::Front),
        ("3", View::Side),
        ("4", View::Top),
        ("5", View::Wrist),
    ] {
        assert_eq!(s.apply(key(digit)), Effect::Frame(view));
    }
}

#[test]
fn poses_cycle_through_one_at_a_time_and_back_to_all() {
    let mut s = state();
    let mut seen = Vec::new();
    for _ in 0..4 {
        assert_eq!(s.apply(key(".")), Effect::Refilter);
        seen.push(s.pose);
    }
    assert_eq!(seen, [Some(0), Some(1), Some(2), None]);
    s.apply(key(","));
    assert_eq!(s.pose, Some(2));
    let mut none = state();
    none.poses = 0;
    assert_eq!(none.apply(key(".")), Effect::None);
}

#[test]
fn exaggeration_doubles_and_halves_between_one_and_ten_thousand() {
    let mut s = state();
    assert_eq!(s.apply(key("[")), Effect::None);
    for _ in 0..20 {
        s.apply(key("]"));
    }
    assert_eq!(s.exaggerate, 1e4);
    assert_eq!(s.apply(key("]")), Effect::None);
    s.exaggerate = 8.0;
    assert_eq!(s.apply(key("[")), Effect::Rebuild);
    assert_eq!(s.exaggerate, 4.0);
}

#[test]
fn joints_are_selected_and_turned_and_go_home() {
    let mut s = state();
    assert_eq!(s.apply(shifted("j")), Effect::Redraw);
    assert_eq!(s.joint, 5);
    s.apply(key("j"));
    s.apply(key("j"));
    assert_eq!(s.joint, 1);
    assert_eq!(s.apply(key("pageup")), Effect::Rebuild);
    s.apply(shifted("pagedown"));
    assert!((s.q_deg[1] - 4.5).abs() < 1e-12);
    // Angles wrap at +-180.
    s.q_deg[1] = 178.0;
    s.apply(key("pageup"));
    assert!((s.q_deg[1] + 177.0).abs() < 1e-12);
    assert!(s.status().contains("J2 -177.0 deg"), "{}", s.status());
    assert_eq!(s.apply(key("home")), Effect::Rebuild);
    assert_eq!(s.q_deg, s.home_deg);
    assert_eq!(s.apply(key("home")), Effect::None);
}

#[test]
fn a_click_asks_to_pick_and_selecting_a_joint_takes_only_the_models_joints() {
    let mut s = state();
    assert_eq!(
        s.apply(Input::Click { x: 10.0, y: 20.5 }),
        Effect::Pick { x: 10.0, y: 20.5 }
    );
    assert_eq!(s, state(), "a click alone changes nothing");
    assert_eq!(s.select(5), Effect::Redraw);
    assert_eq!(s.joint, 4);
    assert!(s.status().starts_with("J5 "), "{}", s.status());
    // Joints the model does not have (0, or beyond its six) select nothing.
    assert_eq!(s.select(0), Effect::None);
    assert_eq!(s.select(7), Effect::None);
    assert_eq!(s.joint, 4);
}

#[test]
fn p_toggles_the_panels_and_shift_s_screenshots_the_window() {
    let mut s = state();
    assert_eq!(s.apply(key("p")), Effect::Redraw);
    assert!(!s.panels);
    s.apply(key("p"));
    assert!(s.panels);
    assert_eq!(s.apply(shifted("s")), Effect::WindowScreenshot);
}

#[test]
fn help_screenshot_and_quit_keys() {
    let mut s = state();
    assert_eq!(s.apply(key("h")), Effect::Redraw);
    assert!(s.help);
    assert_eq!(s.apply(key("f1")), Effect::Redraw);
    assert!(!s.help);
    assert_eq!(s.apply(key("s")), Effect::Screenshot);
    assert_eq!(s.apply(key("f12")), Effect::Screenshot);
    assert_eq!(s.apply(key("q")), Effect::Quit);
    assert_eq!(s.apply(key("escape")), Effect::Quit);
    assert_eq!(s.apply(key("z")), Effect::None);
}

#[test]
fn scripts_parse_and_bad_lines_say_where() {
    let path = Path::new("/scripts/orbit.txt");
    let steps = parse(
        "# orbit, hide the nominal axes, screenshot\n\
         key right\n\
         key j shift   # previous joint\n\
         drag left -50 12.5\n\
         scroll -1\n\
         wait 2\n\
         \n\
         screenshot shot.png\n\
         click 640 360.5\n\
         screenshot all.png panels\n",
        path,
    )
    .expect("a valid script");
    assert_eq!(
        steps,
        [
            Step::Input(key("right")),
            Step::Input(shifted("j")),
            Step::Input(Input::Drag {
                button: Button::Left,
                dx: -50.0,
                dy: 12.5
            }),
            Step::Input(Input::Scroll { lines: -1.0 }),
            Step::Wait(2),
            Step::Screenshot("/scripts/shot.png".into()),
            Step::Input(Input::Click { x: 640.0, y: 360.5 }),
            Step::ScreenshotWithPanels("/scripts/all.png".into()),
        ]
    );
    for (text, line, says) in [
        ("key right\nkey wat\n", 2, "'wat' is not a key"),
        ("drag left 10\n", 1, "DY"),
        ("drag sideways 1 2\n", 1, "not a mouse button"),
        ("\n\nscroll lots\n", 3, "'lots' is not a number"),
        ("teleport 1 2 3\n", 1, "not a script command"),
        ("key a ctrl\n", 1, "only 'shift'"),
        ("wait 1 2\n", 1, "one word too many"),
        ("screenshot\n", 1, "needs a file"),
        ("screenshot a.png all\n", 1, "only 'panels'"),
        ("click 10\n", 1, "the click's Y"),
    ] {
        let error = parse(text, path).expect_err(text).to_string();
        assert!(
            error.starts_with(&format!("/scripts/orbit.txt:{line}: ")) && error.contains(says),
            "{text:?} gave: {error}"
        );
        assert!(error.contains("hint:"), "{error}");
    }
}

/// The benchmark's orbit (300 left drags) played through the controls, as the window plays
/// it: the panels are laid out once, at the start, and no orbit, pan or zoom frame lays them
/// out again; what they show (a layer, the selected joint, a joint's angle, the window's size,
/// a reload) or input for them does.
#[test]
fn orbit_frames_do_not_lay_the_panels_out_again() {
    let orbit = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/benches/orbit_300.txt"
    ))
    .expect("the benchmark's script");
    let steps = parse(&orbit, Path::new("benches/orbit_300.txt")).expect("a valid script");
    assert_eq!(steps.len(), 300);
    let mut s = state();
    let mut files = FileState {
        loaded_at: std::time::SystemTime::UNIX_EPOCH,
        reloads: 0,
        error: None,
    };
    let mut passes = PanelPasses::default();
    // A frame: a pass where one is due, as the window's redraw runs them.
    let frame = |s: &ViewState, files: &FileState, input: bool, passes: &mut PanelPasses| {
        let due = passes.due(s, files, input);
        if due {
            passes.ran(s, files);
        }
        due
    };
    assert!(
        frame(&s, &files, false, &mut passes),
        "the first frame lays them out"
    );
    let start = s.camera;
    for step in &steps {
        let Step::Input(input) = step else {
            panic!("the orbit is drags only: {step:?}")
        };
        assert_eq!(s.apply(*input), Effect::Redraw);
        assert!(!frame(&s, &files, false, &mut passes));
    }
    assert_ne!(s.camera, start, "the orbit moved the camera");
    for input in [
        Input::Drag {
            button: Button::Right,
            dx: 30.0,
            dy: -12.0,
        },
        Input::Scroll { lines: 2.0 },
        key("left"),
        key("1"),
    ] {
        s.apply(input);
        assert!(!frame(&s, &files, false, &mut passes), "{input:?}");
    }
    assert_eq!(passes.count(), 1);
    // What the panels show, each change one pass, and the next frame none.
    type Change = fn(&mut ViewState, &mut FileState);
    let changes: [(&str, Change); 7] = [
        ("a layer hidden", |s, _| {
            s.apply(key("g"));
        }),
        ("a joint selected", |s, _| {
            s.select(3);
        }),
        ("a joint turned", |s, _| {
            s.apply(key("pageup"));
        }),
        ("the help", |s, _| {
            s.apply(key("h"));
        }),
        ("the window resized", |s, _| s.size = (1000, 600)),
        ("the files reloaded", |_, f| f.reloads += 1),
        ("a reload failed", |_, f| {
            f.error = Some("report.json: line 3".into())
        }),
    ];
    for (n, (what, change)) in changes.into_iter().enumerate() {
        change(&mut s, &mut files);
        assert!(frame(&s, &files, false, &mut passes), "{what}");
        assert!(
            !frame(&s, &files, false, &mut passes),
            "{what}, the frame after"
        );
        assert_eq!(passes.count(), 2 + n as u32);
    }
    // Input for the panels (a pointer over them) is a pass however still the state.
    assert!(frame(&s, &files, true, &mut passes));
    assert_eq!(passes.count(), 9);
}

// Picking: the ray through a pixel against the axes, with a known camera.

fn axis(joint: u32, from: Vec3, to: Vec3) -> JointAxis {
    JointAxis {
        joint,
        from,
        to,
        radius: 0.004,
        layer: Layer::Nominal,
    }
}

fn scene() -> Scene {
    Scene {
        joint_axes: vec![
            axis(1, Vec3::new(0.0, 0.0, 0.0), Vec3::new(0.0, 0.0, 0.4)),
            axis(2, Vec3::new(0.3, -0.2, 0.5), Vec3::new(0.3, 0.2, 0.5)),
            // Parallel to joint 2, half a metre further along x.
            axis(3, Vec3::new(0.8, -0.2, 0.5), Vec3::new(0.8, 0.2, 0.5)),
        ],
        ..Scene::new()
    }
}

const CAMERA: Camera = Camera {
    eye: Vec3::new(-2.0, -0.5, 0.6),
    target: Vec3::new(0.3, 0.0, 0.3),
    fov_y_deg: 35.0,
};
const SIZE: (u32, u32) = (1280, 720);

fn pixel(point: Vec3) -> (f32, f32) {
    CAMERA
        .project(point, SIZE.0, SIZE.1, 3.0)
        .expect("in front")
}

#[test]
fn the_ray_through_a_projected_point_passes_through_it() {
    let point = Vec3::new(0.1, 0.3, 0.7);
    let (x, y) = pixel(point);
    let (origin, direction) = CAMERA.ray(x, y, SIZE.0, SIZE.1);
    let along = (point - origin).dot(direction);
    assert!((origin + direction * along).distance(point) < 1e-5);
}

#[test]
fn a_click_on_an_axis_picks_its_joint_and_empty_space_none() {
    let scene = scene();
    // Points on each axis, projected: each picks its own joint.
    for (joint, point) in [
        (1, Vec3::new(0.0, 0.0, 0.3)),
        (2, Vec3::new(0.3, 0.1, 0.5)),
        (3, Vec3::new(0.8, -0.15, 0.5)),
    ] {
        assert_eq!(pick(&scene, &CAMERA, SIZE, pixel(point)), Some(joint));
    }
    // A few pixels beside an axis still picks it; far beside it nothing.
    let (x, y) = pixel(Vec3::new(0.0, 0.0, 0.2));
    assert_eq!(pick(&scene, &CAMERA, SIZE, (x + 4.0, y)), Some(1));
    assert_eq!(pick(&scene, &CAMERA, SIZE, (x + 40.0, y)), None);
    assert_eq!(pick(&scene, &CAMERA, SIZE, (5.0, 5.0)), None);
    // Beyond an axis' end is empty space too.
    let (x, y) = pixel(Vec3::new(0.0, 0.0, 0.6));
    assert_eq!(pick(&scene, &CAMERA, SIZE, (x, y)), None);
    // Hidden layers cannot be picked.
    let hidden = scene.filtered(&[Layer::Calibrated]);
    assert_eq!(
        pick(&hidden, &CAMERA, SIZE, pixel(Vec3::new(0.0, 0.0, 0.3))),
        None
    );
}

#[test]
fn where_two_axes_overlap_on_screen_the_nearer_wins() {
    // From straight along x, joint 2 hides joint 3.
    let camera = Camera {
        eye: Vec3::new(-2.0, 0.0, 0.5),
        target: Vec3::new(0.5, 0.0, 0.5),
        fov_y_deg: 35.0,
    };
    let (x, y) = camera
        .project(Vec3::new(0.3, 0.1, 0.5), SIZE.0, SIZE.1, 3.0)
        .expect("in front");
    assert_eq!(pick(&scene(), &camera, SIZE, (x, y)), Some(2));
}
