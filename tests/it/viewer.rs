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

mod refusals;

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

mod window;
mod x11;
