//! The window against `render`: the same picture on X11 and Wayland, scripted input and
//! screenshots, picks, the orbit benchmark and the reload of a changed report.

use super::*;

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
