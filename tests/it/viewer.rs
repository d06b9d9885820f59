//! `axiscal view` in a real window: on an X server (Xvfb) and on a Wayland compositor
//! (weston's headless backend), each started by the test. The window's own frames are read
//! back from its swapchain and compared with `axiscal render` for the same camera and size.

use crate::common;

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::mpsc;
use std::time::Duration;

use axiscal::figure::pick::pick;
use axiscal::figure::scene::{Camera, Layer};
use axiscal::figure::sources::{SourcePaths, Sources};
use common::text;

/// The largest mean FLIP error allowed between a window's frame and `render`'s PNG. They are
/// the same draw into a different surface format, so they agree to rounding.
const SAME_PICTURE_FLIP: f32 = 0.005;

/// A display server for one test, stopped when dropped.
struct Display {
    server: Child,
    env: Vec<(&'static str, String)>,
    _runtime: Option<tempfile::TempDir>,
}

impl Display {
    /// Xvfb on a display number it picks itself.
    fn x11() -> Display {
        let mut server = Command::new("Xvfb")
            .args([
                "-displayfd",
                "1",
                "-screen",
                "0",
                "1920x1080x24",
                "-nolisten",
                "tcp",
            ])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("Xvfb runs (install it with `bash .ci/setup`, Debian's package xvfb)");
        let mut line = String::new();
        BufReader::new(server.stdout.take().expect("piped"))
            .read_line(&mut line)
            .expect("Xvfb names its display");
        let number: u32 = line.trim().parse().expect("a display number");
        Display {
            server,
            env: vec![("DISPLAY", format!(":{number}"))],
            _runtime: None,
        }
    }

    /// weston with its headless backend, in a runtime folder of its own.
    fn wayland() -> Display {
        let runtime = tempfile::tempdir().expect("temp dir");
        let mut permissions = std::fs::metadata(runtime.path())
            .expect("exists")
            .permissions();
        std::os::unix::fs::PermissionsExt::set_mode(&mut permissions, 0o700);
        std::fs::set_permissions(runtime.path(), permissions).expect("chmod");
        let server = Command::new("weston")
            .args([
                "--backend=headless-backend.so",
                "--socket=axiscal-test",
                "--width=1920",
                "--height=1080",
                "--idle-time=0",
            ])
            .env("XDG_RUNTIME_DIR", runtime.path())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("weston runs (install it with `bash .ci/setup`, Debian's package weston)");
        let socket = runtime.path().join("axiscal-test");
        for _ in 0..200 {
            if socket.exists() {
                break;
            }
            std::thread::sleep(Duration::from_millis(25));
        }
        assert!(socket.exists(), "weston did not open its socket");
        Display {
            server,
            env: vec![
                ("WAYLAND_DISPLAY", "axiscal-test".to_string()),
                ("XDG_RUNTIME_DIR", runtime.path().display().to_string()),
            ],
            _runtime: Some(runtime),
        }
    }

    /// `axiscal` with this display and no other.
    fn axiscal(&self) -> Command {
        self.command_on(env!("CARGO_BIN_EXE_axiscal"))
    }

    /// Any program with this display and no other.
    fn command_on(&self, program: &str) -> Command {
        let mut command = without_display(program);
        for (name, value) in &self.env {
            command.env(name, value);
        }
        command
    }
}

/// `program`, run in the repository root, with no display of any kind in its environment.
fn without_display(program: &str) -> Command {
    let mut command = Command::new(program);
    command
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("WAYLAND_SOCKET");
    command
}

impl Drop for Display {
    fn drop(&mut self) {
        let _ = self.server.kill();
        let _ = self.server.wait();
    }
}

/// `axiscal view` run as a user runs it, on an X server, worked with xdotool (real X11 input
/// through the XTEST extension, as a keyboard and mouse would give it).
struct Interactive<'a> {
    display: &'a Display,
    viewer: Child,
    stdout: BufReader<std::process::ChildStdout>,
    /// The viewer's window, by xdotool's id.
    window: String,
}

impl<'a> Interactive<'a> {
    /// Starts `axiscal view` with `args` and waits until its window is there, with the focus.
    fn start<S: AsRef<std::ffi::OsStr>>(display: &'a Display, args: &[S]) -> Self {
        let mut viewer = display
            .axiscal()
            .arg("view")
            .args(args)
            .stdout(Stdio::piped())
            .spawn()
            .expect("runs");
        let mut stdout = BufReader::new(viewer.stdout.take().expect("piped"));
        let mut line = String::new();
        while !line.contains("window on") {
            line.clear();
            assert!(
                stdout.read_line(&mut line).expect("reads") > 0,
                "the viewer ended before opening its window"
            );
        }
        let mut session = Interactive {
            display,
            viewer,
            stdout,
            window: String::new(),
        };
        let window = session.xdotool(&["search", "--sync", "--name", "axiscal view"]);
        session.window = window.lines().next().expect("the window").to_string();
        session.xdotool(&["windowfocus", "--sync", &session.window]);
        session
    }

    fn xdotool(&self, args: &[&str]) -> String {
        xdotool(self.display, args)
    }

    /// Moves the pointer to pixel (`x`, `y`) of the window.
    fn move_to(&self, (x, y): (i32, i32)) {
        let window = self.window.clone();
        self.xdotool(&[
            "mousemove",
            "--window",
            &window,
            &x.to_string(),
            &y.to_string(),
        ]);
    }

    /// Drags with the left button from pixel `from` of the window by `dx` pixels to the right.
    fn drag(&self, from: (i32, i32), dx: i32) {
        self.move_to(from);
        std::thread::sleep(Duration::from_millis(150));
        self.xdotool(&["mousedown", "1"]);
        self.xdotool(&["mousemove_relative", "--", &dx.to_string(), "0"]);
        self.xdotool(&["mouseup", "1"]);
        std::thread::sleep(Duration::from_millis(150));
    }

    /// Presses q, waits for the viewer to end, and returns what it printed since its window
    /// opened.
    fn quit(mut self) -> String {
        self.xdotool(&["key", "q"]);
        let status = self.viewer.wait().expect("exits");
        let mut rest = String::new();
        std::io::Read::read_to_string(&mut self.stdout, &mut rest).expect("reads");
        assert!(status.success(), "{rest}");
        rest
    }
}

/// Runs xdotool on `display`; returns what it printed.
fn xdotool(display: &Display, args: &[&str]) -> String {
    let out = display
        .command_on("xdotool")
        .args(args)
        .output()
        .expect("xdotool runs (install it with `bash .ci/setup`, Debian's package xdotool)");
    assert!(
        out.status.success(),
        "xdotool {args:?}: {}",
        text(&out.stderr)
    );
    text(&out.stdout)
}

/// How many frames an interactive viewer drew, from its last line.
fn frames_drawn(stdout: &str) -> u32 {
    stdout
        .lines()
        .find_map(|l| {
            l.strip_prefix("drew ")?
                .strip_suffix(" frames")?
                .parse()
                .ok()
        })
        .unwrap_or_else(|| panic!("no frame count in {stdout}"))
}

/// The degrees the camera of `words` turned about the vertical through its target from the
/// camera of `start`.
fn turned_deg(start: &[String], words: &[String]) -> f32 {
    let target = vec3(words, "--target");
    let (a, b) = (vec3(start, "--eye") - target, vec3(words, "--eye") - target);
    (b.y.atan2(b.x) - a.y.atan2(a.x)).to_degrees()
}

/// A report of the bundled measurements, solved against the bundled model.
fn report(dir: &Path) -> PathBuf {
    let report = dir.join("report.json");
    let out = Command::new(env!("CARGO_BIN_EXE_axiscal"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["solve", "tests/data/aid810_wrist.csv", "--model"])
        .arg("models/motoman_aid810.urdf")
        .arg("-o")
        .arg(&report)
        .output()
        .expect("solve runs");
    assert!(out.status.success(), "{}", text(&out.stderr));
    report
}

fn succeeded(out: &Output) -> String {
    assert!(
        out.status.success(),
        "exit {:?}\nstdout: {}\nstderr: {}",
        out.status.code(),
        text(&out.stdout),
        text(&out.stderr)
    );
    text(&out.stdout)
}

/// The arguments of the `axiscal render` line the viewer printed (after "axiscal render"),
/// with the output redirected to `output`.
fn render_arguments(stdout: &str, output: &Path) -> Vec<String> {
    let line = stdout
        .lines()
        .find_map(|l| l.strip_prefix("the same figure: axiscal render "))
        .unwrap_or_else(|| panic!("no render command in: {stdout}"));
    let mut words: Vec<String> = line.split_whitespace().map(str::to_string).collect();
    let o = words.iter().position(|w| w == "-o").expect("an -o");
    words[o + 1] = output.display().to_string();
    words
}

fn argument<'a>(words: &'a [String], flag: &str) -> &'a str {
    let i = words
        .iter()
        .position(|w| w == flag)
        .unwrap_or_else(|| panic!("no {flag}"));
    &words[i + 1]
}

fn vec3(words: &[String], flag: &str) -> glam::Vec3 {
    let v: Vec<f32> = argument(words, flag)
        .split(',')
        .map(|x| x.parse().expect("a number"))
        .collect();
    glam::Vec3::new(v[0], v[1], v[2])
}

fn rgb(image: &image::RgbaImage) -> Vec<u8> {
    image.pixels().flat_map(|p| [p[0], p[1], p[2]]).collect()
}

/// Mean FLIP error between two PNGs of one size.
fn flip(a: &Path, b: &Path) -> f32 {
    let a = image::open(a).expect("a PNG").to_rgba8();
    let b = image::open(b).expect("a PNG").to_rgba8();
    assert_eq!(a.dimensions(), b.dimensions());
    let (w, h) = a.dimensions();
    let error = nv_flip::flip(
        nv_flip::FlipImageRgb8::with_data(w, h, &rgb(&a)),
        nv_flip::FlipImageRgb8::with_data(w, h, &rgb(&b)),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    );
    nv_flip::FlipPool::from_image(&error).mean()
}

/// How many pixels are close to `colour` (sRGB), within `tolerance` a channel.
fn pixels_near(path: &Path, colour: [u8; 3], tolerance: u8) -> usize {
    image::open(path)
        .expect("a PNG")
        .to_rgb8()
        .pixels()
        .filter(|p| (0..3).all(|c| p[c].abs_diff(colour[c]) <= tolerance))
        .count()
}

/// Draws `frames` frames of `report` at `size` on `display`, the panels hidden (the figure has
/// the whole window), the last written to `png`; returns what the viewer printed.
fn window_frame(
    display: &Display,
    report: &Path,
    frames: u32,
    (width, height): (u32, u32),
    png: &Path,
) -> String {
    let out = display
        .axiscal()
        .arg("view")
        .arg(report)
        .args(["--frames", &frames.to_string(), "--no-panels"])
        .args([
            "--width",
            &width.to_string(),
            "--height",
            &height.to_string(),
        ])
        .arg("--screenshot")
        .arg(png)
        .output()
        .expect("the viewer runs");
    succeeded(&out)
}

/// Runs the `axiscal render` command the viewer printed, into `png`, and returns the mean
/// FLIP error between `shown` (what the viewer wrote) and it.
fn flip_against_render(stdout: &str, shown: &Path, png: &Path) -> f32 {
    let out = Command::new(env!("CARGO_BIN_EXE_axiscal"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .arg("render")
        .args(render_arguments(stdout, png))
        .output()
        .expect("render runs");
    succeeded(&out);
    flip(shown, png)
}

/// The camera of a printed render command.
fn camera(words: &[String]) -> Camera {
    Camera {
        eye: vec3(words, "--eye"),
        target: vec3(words, "--target"),
        fov_y_deg: argument(words, "--fov").parse().expect("a number"),
    }
}

/// A pixel left of `max_x` on a calibrated axis of `report`, seen by `camera` at `size`, and
/// its joint: a point most of the way to an axis' tip, away from where the wrist's axes cross.
fn axis_pixel(report: &Path, camera: &Camera, size: (u32, u32), max_x: f32) -> ((f32, f32), u32) {
    let sources = Sources::load(&SourcePaths {
        report: Some(report.to_path_buf()),
        ..Default::default()
    })
    .expect("the report loads");
    let (scene, _) = sources.scene(&sources.home_deg(), 1.0);
    let scene = scene.filtered(&Layer::ALL);
    for axis in scene.joint_axes.iter().rev() {
        if axis.layer != Layer::Calibrated {
            continue;
        }
        for share in [0.85, 0.75, 0.65] {
            let point = axis.from + (axis.to - axis.from) * share;
            let Some((x, y)) = camera.project(point, size.0, size.1, 10.0) else {
                continue;
            };
            let inside = x > 10.0 && x < max_x && y > 10.0 && y < size.1 as f32 - 10.0;
            // The library's own pick agrees: no other axis passes there.
            if inside && pick(&scene, camera, size, (x, y)) == Some(axis.joint) {
                return ((x.round(), y.round()), axis.joint);
            }
        }
    }
    panic!("no calibrated axis is in view alone");
}

/// The nominal axes' purple as the renderer writes it (linear 0.3, 0.04, 0.55, flat).
const NOMINAL_SRGB: [u8; 3] = [149, 56, 196];
/// The calibrated axes' orange (linear 0.95, 0.28, 0.02) and the figure's text ink (linear
/// 0.02, 0.02, 0.03), sRGB.
const CALIBRATED_SRGB: [u8; 3] = [249, 144, 39];
const TEXT_INK_SRGB: [u8; 3] = [39, 39, 48];

fn window_matches_render(display: Display) {
    let dir = tempfile::tempdir().expect("temp dir");
    let report = report(dir.path());
    let frame = dir.path().join("window.png");
    let stdout = window_frame(&display, &report, 3, (640, 360), &frame);
    assert!(stdout.contains("640 x 360 window on"), "{stdout}");
    assert!(stdout.contains("drew 3 frames at 640 x 360"), "{stdout}");
    let png = image::open(&frame).expect("the window's frame").to_rgba8();
    assert_eq!(png.dimensions(), (640, 360));
    assert!(
        pixels_near(&frame, NOMINAL_SRGB, 6) > 50,
        "nominal axes drawn"
    );

    let error = flip_against_render(&stdout, &frame, &dir.path().join("render.png"));
    assert!(
        error <= SAME_PICTURE_FLIP,
        "the window's frame and render's PNG differ: mean FLIP {error}"
    );
    // Nothing is overwritten without --force.
    let again = display
        .axiscal()
        .arg("view")
        .arg(&report)
        .args(["--frames", "1", "--screenshot"])
        .arg(&frame)
        .output()
        .expect("runs");
    assert_eq!(again.status.code(), Some(1));
    assert!(
        text(&again.stderr).contains("--force"),
        "{}",
        text(&again.stderr)
    );
}

#[test]
fn an_x11_window_shows_what_render_writes() {
    window_matches_render(Display::x11());
}

#[test]
fn a_wayland_window_shows_what_render_writes() {
    window_matches_render(Display::wayland());
}

#[test]
fn scripted_input_orbits_toggles_a_layer_and_screenshots() {
    let display = Display::x11();
    let dir = tempfile::tempdir().expect("temp dir");
    let report = report(dir.path());
    // First the starting view, for the camera it starts from.
    let start = dir.path().join("start.png");
    let start_args = render_arguments(
        &window_frame(&display, &report, 1, (800, 450), &start),
        &start,
    );
    let script = dir.path().join("orbit.txt");
    std::fs::write(
        &script,
        "# three key presses and a drag: 30 degrees about z\n\
         key right\nkey right\nkey right\n\
         drag left -50 0\n\
         key n          # hide the nominal axes\n\
         wait 1\n\
         screenshot orbited.png\n\
         key s          # the screenshot key: render's PNG, numbered\n",
    )
    .expect("write");
    let out = display
        .axiscal()
        .arg("view")
        .arg(&report)
        .args(["--width", "800", "--height", "450", "--script"])
        .arg(&script)
        .arg("--screenshot-dir")
        .arg(dir.path())
        .output()
        .expect("runs");
    let stdout = succeeded(&out);
    let numbered = dir.path().join("axiscal-view-001.png");
    assert!(stdout.contains(&format!("screenshot written to {}", numbered.display())));
    let orbited = dir.path().join("orbited.png");
    let words = render_arguments(&stdout, &orbited);
    // The camera turned 30 degrees about the vertical through the target, no further.
    let target = vec3(&words, "--target");
    assert!((target - vec3(&start_args, "--target")).length() < 1e-5);
    let (a, b) = (
        vec3(&start_args, "--eye") - target,
        vec3(&words, "--eye") - target,
    );
    let turn = (b.y.atan2(b.x) - a.y.atan2(a.x)).to_degrees();
    assert!((turn - 30.0).abs() < 0.01, "turned {turn} degrees");
    assert!((a.length() - b.length()).abs() < 1e-4 && (a.z - b.z).abs() < 1e-4);
    assert!(!argument(&words, "--show").contains("nominal"));
    // The nominal purple is gone from the window, there before.
    assert!(pixels_near(&start, NOMINAL_SRGB, 6) > 50);
    assert_eq!(pixels_near(&orbited, NOMINAL_SRGB, 6), 0);
    let rendered = dir.path().join("render.png");
    let error = flip_against_render(&stdout, &orbited, &rendered);
    assert!(error <= SAME_PICTURE_FLIP, "mean FLIP {error}");
    let error = flip(&numbered, &rendered);
    assert!(error <= SAME_PICTURE_FLIP, "mean FLIP {error}");
    // A bad script is refused before any window opens, with its line.
    std::fs::write(&script, "key right\ndrag left ten 0\n").expect("write");
    let out = display
        .axiscal()
        .arg("view")
        .arg("--script")
        .arg(&script)
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(1));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("orbit.txt:2:") && stderr.contains("'ten' is not a number"),
        "{stderr}"
    );
}

/// Clicking an axis selects its joint; the panels are drawn over the scene in the window but
/// stay out of a screenshot unless it asks for them.
#[test]
fn a_scripted_click_picks_a_joint_and_the_panels_stay_out_of_screenshots() {
    let display = Display::x11();
    let dir = tempfile::tempdir().expect("temp dir");
    let report = report(dir.path());
    // The figure as the window first shows it, the side panel beside it: its camera and size.
    let start = dir.path().join("start.png");
    let stdout = scripted(&display, &report, (800, 450), "screenshot start.png\n");
    let words = render_arguments(&stdout, &start);
    let size = figure_size(&words);
    assert!(size.0 < 800 && size.1 == 450, "{size:?}");
    let ((x, y), joint) = axis_pixel(&report, &camera(&words), size, size.0 as f32);
    let script = dir.path().join("pick.txt");
    std::fs::write(
        &script,
        format!(
            "click {x} {y}\nclick 3 3      # the background\nscreenshot scene.png\n\
             screenshot panels.png panels\n"
        ),
    )
    .expect("write");
    let out = display
        .axiscal()
        .arg("view")
        .arg(&report)
        .args(["--width", "800", "--height", "450", "--script"])
        .arg(&script)
        .output()
        .expect("runs");
    let stdout = succeeded(&out);
    assert!(
        stdout.contains(&format!("picked J{joint} at ({x}, {y})")),
        "{stdout}"
    );
    assert!(stdout.contains("picked nothing at (3, 3)"), "{stdout}");
    let scene = dir.path().join("scene.png");
    let error = flip_against_render(&stdout, &scene, &dir.path().join("render.png"));
    assert!(error <= SAME_PICTURE_FLIP, "mean FLIP {error}");
    // With the panels: the same picture on the left, the side panel right of it.
    let a = image::open(&scene).expect("a PNG").to_rgb8();
    let b = image::open(dir.path().join("panels.png"))
        .expect("a PNG")
        .to_rgb8();
    assert_eq!(a.dimensions(), size);
    assert_eq!(b.dimensions(), (800, 450));
    assert_eq!(differing(&a, &b), 0, "the panel is right of the figure");
}

/// Plays `script` (written to the report's folder, where its screenshots go) in the viewer at
/// `size`, the panels shown; returns what it printed.
fn scripted(display: &Display, report: &Path, (width, height): (u32, u32), script: &str) -> String {
    let dir = report.parent().expect("a folder");
    let path = dir.join("script.txt");
    std::fs::write(&path, script).expect("write");
    let out = display
        .axiscal()
        .arg("view")
        .arg(report)
        .args([
            "--width",
            &width.to_string(),
            "--height",
            &height.to_string(),
        ])
        .arg("--script")
        .arg(&path)
        .output()
        .expect("runs");
    succeeded(&out)
}

/// The image size of a printed render command: the figure's part of the window.
fn figure_size(words: &[String]) -> (u32, u32) {
    let number = |flag| argument(words, flag).parse().expect("a size");
    (number("--width"), number("--height"))
}

/// How many pixels of `figure` (the top left of `window`) the window shows otherwise.
fn differing(figure: &image::RgbImage, window: &image::RgbImage) -> usize {
    figure
        .enumerate_pixels()
        .filter(|(x, y, p)| window.get_pixel(*x, *y) != *p)
        .count()
}

/// The orbit benchmark (BENCHMARKS.md): the demo's full figure at 1280 x 720, turned once
/// around in 300 scripted frames, with the panels (as the viewer opens) and without, one after
/// the other. Prints both median frame rates; each at least 60 on lavapipe. Run it alone, in
/// release: `cargo test --release --test it -- --ignored orbit`.
#[test]
#[ignore = "a benchmark: run alone, in release, on an otherwise idle machine"]
fn orbit_benchmark_300_frames_at_1280x720() {
    let display = Display::x11();
    let dir = tempfile::tempdir().expect("temp dir");
    let demo = dir.path().join("demo");
    let out = Command::new(env!("CARGO_BIN_EXE_axiscal"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["demo", "--out"])
        .arg(&demo)
        .output()
        .expect("demo runs");
    succeeded(&out);
    let mut rates = Vec::new();
    for (mode, flags) in [
        ("with the panels", &[][..]),
        ("without", &["--no-panels"][..]),
    ] {
        let out = display
            .axiscal()
            .arg("view")
            .arg(&demo)
            .args(flags)
            .args(["--script", "benches/orbit_300.txt"])
            .output()
            .expect("the viewer runs");
        let stdout = succeeded(&out);
        println!("{mode}:\n{stdout}");
        let fps: f64 = stdout
            .lines()
            .find_map(|l| {
                let (_, rest) = l.split_once("ms, ")?;
                rest.split_once(" frames per second;")?.0.parse().ok()
            })
            .unwrap_or_else(|| panic!("no median frame rate in {stdout}"));
        assert!(stdout.contains("1280 x 720"), "{stdout}");
        assert!(
            stdout.contains("300 frames at 1x MSAA while the camera moved"),
            "{stdout}"
        );
        rates.push((mode, fps));
    }
    for (mode, fps) in rates {
        assert!(
            fps >= 60.0,
            "median {fps} frames per second while orbiting {mode}"
        );
    }
}

#[test]
fn the_viewer_reloads_when_the_report_changes_and_survives_a_broken_one() {
    let display = Display::x11();
    let dir = tempfile::tempdir().expect("temp dir");
    let report = report(dir.path());
    let good = std::fs::read_to_string(&report).expect("read");
    let mut viewer = display
        .axiscal()
        .arg("view")
        .arg(&report)
        .args(["--frames", "1000000", "--width", "320", "--height", "180"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("runs");
    let lines = |stream: Box<dyn std::io::Read + Send>, sender: mpsc::Sender<String>| {
        std::thread::spawn(move || {
            for line in BufReader::new(stream).lines().map_while(Result::ok) {
                if sender.send(line).is_err() {
                    break;
                }
            }
        })
    };
    let (sender, received) = mpsc::channel();
    lines(
        Box::new(viewer.stdout.take().expect("piped")),
        sender.clone(),
    );
    lines(Box::new(viewer.stderr.take().expect("piped")), sender);
    let wait_for = |wanted: &str| {
        loop {
            match received.recv_timeout(Duration::from_secs(30)) {
                Ok(line) if line.contains(wanted) => return,
                Ok(_) => {}
                Err(_) => panic!("the viewer never said '{wanted}'"),
            }
        }
    };
    wait_for("window on");
    // Another method's report, written in place the way an editor would.
    std::fs::write(
        &report,
        good.replace("\"method\": \"ml\"", "\"method\": \"kabsch\""),
    )
    .expect("write");
    wait_for("reloaded");
    std::fs::write(&report, "{ not json").expect("write");
    wait_for("reload failed");
    std::fs::write(&report, &good).expect("write");
    wait_for("the files are right again");
    assert!(
        viewer.try_wait().expect("status").is_none(),
        "still running"
    );
    let _ = viewer.kill();
    let _ = viewer.wait();
}

#[test]
fn without_a_display_the_viewer_says_what_to_do() {
    let out = without_display(env!("CARGO_BIN_EXE_axiscal"))
        .args(["view", "--frames", "1"])
        .output()
        .expect("runs");
    // Exit 4: this machine cannot run it, which is not bad input.
    assert_eq!(out.status.code(), Some(4));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("no display")
            && stderr.contains("xvfb-run")
            && stderr.contains("axiscal render"),
        "{stderr}"
    );
    // A display that is named but not there.
    let out = without_display(env!("CARGO_BIN_EXE_axiscal"))
        .args(["view", "--frames", "1"])
        .env("DISPLAY", ":4242")
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(4), "{}", text(&out.stderr));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("cannot open the display") && stderr.contains(":4242"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// Real X11 input (xdotool through the XTEST extension, as a keyboard and mouse would give it):
/// the keys reach the controls, and an idle window draws nothing.
#[test]
fn x11_keys_and_drags_reach_the_viewer_and_idle_draws_nothing() {
    let display = Display::x11();
    let dir = tempfile::tempdir().expect("temp dir");
    let report = report(dir.path());
    let first = dir.path().join("start.png");
    let start = render_arguments(
        &window_frame(&display, &report, 1, (640, 360), &first),
        &first,
    );
    let viewer = Interactive::start(
        &display,
        &[
            report.as_os_str(),
            // The side panel would cover much of so small a window.
            "--no-panels".as_ref(),
            "--width".as_ref(),
            "640".as_ref(),
            "--height".as_ref(),
            "360".as_ref(),
            "--screenshot-dir".as_ref(),
            dir.path().as_os_str(),
        ],
    );
    // A second of nothing: no frame may be drawn for it.
    std::thread::sleep(Duration::from_secs(1));
    viewer.xdotool(&["key", "--delay", "150", "Right", "Right", "n"]);
    // A 40-pixel drag to the right with the left button: 12 degrees back.
    viewer.drag((320, 180), 40);
    // The window made larger: the surface follows, and so does the screenshot key's size.
    let window = viewer.window.clone();
    viewer.xdotool(&["windowsize", "--sync", &window, "800", "450"]);
    std::thread::sleep(Duration::from_millis(300));
    viewer.xdotool(&["key", "--delay", "150", "s"]);
    let rest = viewer.quit();
    let words = render_arguments(&rest, &dir.path().join("x.png"));
    assert!(!argument(&words, "--show").contains("nominal"), "{rest}");
    let turn = turned_deg(&start, &words);
    assert!((turn + 2.0).abs() < 0.01, "turned {turn} degrees: {rest}");
    let screenshot = image::open(dir.path().join("axiscal-view-001.png")).expect("a PNG");
    assert_eq!((screenshot.width(), screenshot.height()), (800, 450));
    assert_eq!(argument(&words, "--width"), "800");
    // The first frame or two, then one for each of Right, Right, n, the drag and the resize,
    // and a still frame at 4x MSAA 150 ms after a move (Right, Right and the drag: each may
    // be overtaken by the next key 150 ms later); moving the mouse without a button over the
    // figure, s and q draw nothing.
    let frames = frames_drawn(&rest);
    assert!((7..=12).contains(&frames), "drew {frames} frames");
}

/// A real mouse click (xdotool) on an axis selects its joint, shown in the title bar; a click
/// on the side panel is the panel's, and picks nothing. Each click follows its move at once,
/// before the viewer has drawn a frame for it: the click on the axis, just off the panel,
/// is the figure's all the same.
#[test]
fn x11_clicks_pick_axes_and_the_panel_keeps_its_own() {
    let display = Display::x11();
    let dir = tempfile::tempdir().expect("temp dir");
    let report = report(dir.path());
    // The figure's camera and size beside the side panel, as the window starts.
    let first = dir.path().join("start.png");
    let stdout = scripted(&display, &report, (1280, 720), "screenshot start.png\n");
    let words = render_arguments(&stdout, &first);
    let size = figure_size(&words);
    let ((x, y), joint) = axis_pixel(&report, &camera(&words), size, size.0 as f32);
    let viewer = Interactive::start(&display, &[&report]);
    std::thread::sleep(Duration::from_millis(500));
    let window = viewer.window.clone();
    // On the panel, then on the axis.
    for (px, py) in [(1260, 400), (x as i32, y as i32)] {
        viewer.xdotool(&[
            "mousemove",
            "--window",
            &window,
            &px.to_string(),
            &py.to_string(),
            "click",
            "1",
        ]);
        std::thread::sleep(Duration::from_millis(400));
    }
    let title = viewer.xdotool(&["getwindowname", &window]);
    assert!(title.contains(&format!("(J{joint} ")), "title: {title}");
    let rest = viewer.quit();
    let picks: Vec<&str> = rest.lines().filter(|l| l.starts_with("picked")).collect();
    assert_eq!(picks.len(), 1, "only the click on the axis picks: {rest}");
    assert!(
        picks[0].starts_with(&format!("picked J{joint} at")),
        "{rest}"
    );
}

/// With the side panel shown, moving the mouse over the figure draws nothing; a drag over the
/// figure orbits, and a drag over the panel is the panel's and does not.
#[test]
fn x11_drags_orbit_over_the_figure_and_not_over_the_panel() {
    let display = Display::x11();
    let dir = tempfile::tempdir().expect("temp dir");
    let report = report(dir.path());
    let first = dir.path().join("start.png");
    let start = render_arguments(
        &window_frame(&display, &report, 1, (1280, 720), &first),
        &first,
    );
    let args = [
        report.as_os_str(),
        "--screenshot-dir".as_ref(),
        dir.path().as_os_str(),
    ];
    // The mouse moved about the figure, no button held, once the window has settled: no
    // frame for it (`Panels::covers` took the whole window for the panel's, and drew one a
    // move; and egui, run again after any input, drew one for each move made while a frame
    // was drawn). Counted against a run without the moves, from the same start.
    let frames = |moves: u32| {
        let viewer = Interactive::start(&display, &args);
        std::thread::sleep(Duration::from_millis(1000));
        viewer.move_to((300, 300));
        std::thread::sleep(Duration::from_millis(1000));
        for _ in 0..moves {
            viewer.xdotool(&["mousemove_relative", "--", "7", "3"]);
            std::thread::sleep(Duration::from_millis(100));
        }
        std::thread::sleep(Duration::from_millis(300));
        frames_drawn(&viewer.quit())
    };
    // The bug drew at least one frame a move (about 16 for these 10); a loaded machine draws
    // a few more or fewer at start-up (its 4x frame, a late resize), so up to 5 are allowed.
    let (still, moved) = (frames(0), frames(10));
    assert!(
        moved <= still + 5,
        "drew {moved} frames with 10 moves over the figure, {still} without"
    );

    // 40 pixels to the right over the figure (12 degrees back), then 200 to the left from the
    // panel's heading.
    let viewer = Interactive::start(&display, &args);
    std::thread::sleep(Duration::from_millis(500));
    viewer.drag((300, 400), 40);
    viewer.drag((1150, 12), -200);
    viewer.xdotool(&["key", "s"]);
    let rest = viewer.quit();
    let words = render_arguments(&rest, &dir.path().join("x.png"));
    let turn = turned_deg(&start, &words);
    assert!((turn + 12.0).abs() < 0.01, "turned {turn} degrees: {rest}");
}

/// At 1280 x 720 the side panel keeps to at most 35% of the window, however wide its tables
/// (they scroll sideways), and to at least its narrowest; the figure has the rest, framed and
/// laid out for it: its scale bar (bottom right) and legend (top left) are whole left of the
/// panel, and a point of an axis shows where the figure's camera projects it.
#[test]
fn the_figure_keeps_left_of_the_side_panel() {
    let display = Display::x11();
    let dir = tempfile::tempdir().expect("temp dir");
    let report = report(dir.path());
    let stdout = scripted(
        &display,
        &report,
        (1280, 720),
        "screenshot scene.png\nscreenshot panels.png panels\n",
    );
    let words = render_arguments(&stdout, &dir.path().join("scene.png"));
    let size = figure_size(&words);
    let a = image::open(dir.path().join("scene.png"))
        .expect("a PNG")
        .to_rgb8();
    let b = image::open(dir.path().join("panels.png"))
        .expect("a PNG")
        .to_rgb8();
    assert_eq!(
        a.dimensions(),
        size,
        "the scene's screenshot is the figure's part"
    );
    assert_eq!(b.dimensions(), (1280, 720));
    let width = 1280 - size.0;
    assert!(
        (240..=449).contains(&width),
        "the side panel is {width} pixels wide"
    );
    assert_eq!(differing(&a, &b), 0, "nothing is drawn over the figure");
    // What render draws for that camera and size is what the window shows left of the panel.
    let error = flip_against_render(
        &stdout,
        &dir.path().join("scene.png"),
        &dir.path().join("render.png"),
    );
    assert!(error <= SAME_PICTURE_FLIP, "mean FLIP {error}");
    let near = |p: &image::Rgb<u8>, colour: [u8; 3], tolerance: u8| {
        (0..3).all(|c| p[c].abs_diff(colour[c]) <= tolerance)
    };
    // The scale bar: ink 30 * 720 / 1080 = 20 pixels from the figure's bottom right corner.
    let ink: Vec<(u32, u32)> = (690..=710)
        .flat_map(|y| (0..size.0).map(move |x| (x, y)))
        .filter(|&(x, y)| near(b.get_pixel(x, y), TEXT_INK_SRGB, 6))
        .collect();
    let right = ink.iter().map(|p| p.0).max().expect("a scale bar");
    let left = ink.iter().map(|p| p.0).min().expect("a scale bar");
    assert!(
        ink.len() > 100 && (size.0 - 24..=size.0 - 18).contains(&right) && left > size.0 / 2,
        "the scale bar's ink is at x = {left}..={right} ({} pixels), the panel from {}",
        ink.len(),
        size.0
    );
    // The legend's swatches, top left.
    let legend = |colour| {
        (0..300)
            .flat_map(|x| (0..80).map(move |y| (x, y)))
            .filter(|&(x, y)| near(b.get_pixel(x, y), colour, 6))
            .count()
    };
    assert!(legend(NOMINAL_SRGB) > 30, "the nominal swatch");
    assert!(legend(CALIBRATED_SRGB) > 30, "the calibrated swatch");
    // A point near a calibrated axis' tip, projected by the library for the figure's size, is
    // on that joint's axes in the window (the calibrated one, or the nominal one drawn
    // thicker over it), within two pixels.
    let ((x, y), joint) = axis_pixel(&report, &camera(&words), size, size.0 as f32);
    let around: Vec<[u8; 3]> = (x as u32 - 2..=x as u32 + 2)
        .flat_map(|x| (y as u32 - 2..=y as u32 + 2).map(move |y| (x, y)))
        .map(|(x, y)| b.get_pixel(x, y).0)
        .collect();
    let on_axis = |colour| {
        around
            .iter()
            .filter(|p| near(&image::Rgb(**p), colour, 12))
            .count()
    };
    assert!(
        on_axis(CALIBRATED_SRGB) + on_axis(NOMINAL_SRGB) >= 3,
        "J{joint}'s axes are not at ({x}, {y}) in the window: {around:?}"
    );
}

/// How often the panels were laid out, as the viewer printed it.
fn panel_passes(stdout: &str) -> u32 {
    stdout
        .lines()
        .find_map(|l| {
            l.strip_prefix("the panels were laid out ")?
                .split_once(" times")?
                .0
                .parse()
                .ok()
        })
        .unwrap_or_else(|| panic!("no count of the panels' passes in {stdout}"))
}

/// An orbit reuses the panels' last drawing: 40 orbit frames lay the panels out no more often
/// than a script without them, and the side panel after them is the same to the pixel as
/// before (while the figure turned). The side panel copied into the frame is the same as the
/// side panel drawn into it (with the help open over the figure, the panels are drawn into
/// every frame, not copied in).
#[test]
fn an_orbit_keeps_the_panels_drawn_without_laying_them_out() {
    let display = Display::x11();
    let dir = tempfile::tempdir().expect("temp dir");
    let report = report(dir.path());
    let size = (1280, 720);
    // egui asks for a few passes as it starts (its layout settling): both scripts wait them out.
    let still = scripted(
        &display,
        &report,
        size,
        "wait 10\nscreenshot still.png panels\n",
    );
    let orbit = "drag left 4 0\n".repeat(40);
    let orbited = scripted(
        &display,
        &report,
        size,
        &format!("wait 10\nscreenshot before.png panels\n{orbit}screenshot after.png panels\n"),
    );
    // Under load one more pass was seen once (4 against 3; not explained: the file watch's
    // polls or egui's settling may ask for it). The fault this guards against lays the panels
    // out on every one of the 40 orbit frames.
    assert!(
        panel_passes(&orbited) <= panel_passes(&still) + 2,
        "{still}\n{orbited}"
    );
    // The panels show when the files were loaded, to the second: compared within one run.
    let help = scripted(
        &display,
        &report,
        size,
        "wait 10\nscreenshot plain.png panels\nkey h\nwait 30\nscreenshot help.png panels\n",
    );
    assert!(panel_passes(&help) > panel_passes(&still), "{help}");
    let figure = figure_size(&render_arguments(&orbited, &dir.path().join("x.png")));
    assert!(figure.0 < 1000, "{figure:?}");
    let open = |name: &str| image::open(dir.path().join(name)).expect("a PNG").to_rgb8();
    let (before, after) = (open("before.png"), open("after.png"));
    let (plain, help) = (open("plain.png"), open("help.png"));
    let columns = |image: &image::RgbImage, xs: std::ops::Range<u32>| -> Vec<image::Rgb<u8>> {
        xs.flat_map(|x| (0..size.1).map(move |y| (x, y)))
            .map(|(x, y)| *image.get_pixel(x, y))
            .collect()
    };
    let panel = columns(&before, figure.0..size.0);
    let colours: std::collections::HashSet<[u8; 3]> = panel.iter().map(|p| p.0).collect();
    assert!(
        colours.len() > 20,
        "the side panel has {} colours",
        colours.len()
    );
    assert!(
        panel == columns(&after, figure.0..size.0),
        "the side panel changed in the orbit"
    );
    assert!(
        columns(&plain, figure.0..size.0) == columns(&help, figure.0..size.0),
        "the side panel copied in differs from the one drawn in the frame"
    );
    assert!(
        columns(&plain, 0..figure.0) != columns(&help, 0..figure.0),
        "no help over the figure"
    );
    assert!(
        columns(&before, 0..figure.0) != columns(&after, 0..figure.0),
        "the figure did not turn"
    );
}

/// Bad input is said as such before any display is looked for: without one, a pose the
/// measurements do not have is still the pose's error (exit 1), not "no display".
#[test]
fn view_checks_the_pose_before_the_display() {
    let dir = tempfile::tempdir().expect("temp dir");
    let report = report(dir.path());
    let out = without_display(env!("CARGO_BIN_EXE_axiscal"))
        .arg("view")
        .arg(&report)
        .args(["--pose", "999"])
        .output()
        .expect("runs");
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("pose 999 is not in the figure: its measurements have poses 0 to "),
        "{stderr}"
    );
    assert!(!stderr.contains("no display"), "{stderr}");
}

/// The ghost's warning (its calibrated model cannot be built: an axis the report has
/// reversed) is printed where the ghost is shown, and once: not for a figure without it.
#[test]
fn the_ghost_warns_only_where_it_is_shown() {
    let display = Display::x11();
    let dir = tempfile::tempdir().expect("temp dir");
    let report = report(dir.path());
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).expect("read")).expect("JSON");
    let direction = &mut json["axes"][0]["direction"];
    for c in direction.as_array_mut().expect("a direction") {
        *c = serde_json::json!(-c.as_f64().expect("a number"));
    }
    std::fs::write(&report, json.to_string()).expect("write");
    let warning = "the ghost of the calibrated robot is not drawn";
    let view = |args: &[&str]| {
        let out = display
            .axiscal()
            .arg("view")
            .arg(&report)
            .args(args)
            .output()
            .expect("runs");
        succeeded(&out);
        text(&out.stderr).matches(warning).count()
    };
    assert_eq!(view(&["--frames", "2"]), 0, "hidden by default");
    assert_eq!(view(&["--frames", "2", "--show", "robot,ghost"]), 1);
    // Shown, hidden, shown again by its key: said once, when first shown.
    let script = dir.path().join("ghost.txt");
    std::fs::write(&script, "wait 1\nkey o\nkey o\nkey o\nwait 1\n").expect("write");
    let script = script.display().to_string();
    assert_eq!(view(&["--script", &script]), 1);
    // render alike.
    let render = |show: &str| {
        let out = Command::new(env!("CARGO_BIN_EXE_axiscal"))
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .arg("render")
            .arg(&report)
            .args([
                "--width", "64", "--height", "48", "--force", "--show", show, "-o",
            ])
            .arg(dir.path().join("render.png"))
            .output()
            .expect("render runs");
        succeeded(&out);
        text(&out.stderr).matches(warning).count()
    };
    assert_eq!(render("robot,nominal"), 0);
    assert_eq!(render("robot,ghost"), 1);
}

/// `view --pose` past the measurements' poses is refused, with the poses there are, as
/// `render --pose` is.
#[test]
fn view_refuses_a_pose_the_measurements_do_not_have() {
    let display = Display::x11();
    let dir = tempfile::tempdir().expect("temp dir");
    let report = report(dir.path());
    let out = display
        .axiscal()
        .arg("view")
        .arg(&report)
        .args(["--pose", "999", "--frames", "1"])
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("pose 999 is not in the figure: its measurements have poses 0 to "),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!text(&out.stdout).contains("window on"), "no window opened");
}
