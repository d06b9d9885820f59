//! What the viewer says without a display or with a bad pose, and the ghost's warning.

use super::*;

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
