//! Real X11 input typed and dragged by xdotool: keys, clicks, drags, and the panels beside
//! the figure.

use super::*;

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
