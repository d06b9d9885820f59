//! `axiscal render` as a user types it: negative numbers as values, slips refused with what
//! to give instead, and no `error:` line when nothing is wrong.

use crate::common;

use common::{axiscal, text};
use std::path::Path;
use std::process::{Command, Output};

/// `axiscal render` of the bundled robot at 160 x 120 into `png`, with `args`.
fn render(png: &Path, args: &[&str]) -> Output {
    let png = png.to_str().expect("utf-8");
    let mut all = vec!["render", "--width", "160", "--height", "120", "-o", png];
    all.extend(args);
    axiscal(&all)
}

#[test]
fn negative_numbers_are_values() {
    let dir = tempfile::tempdir().expect("temp dir");
    let png = dir.path().join("a.png");
    let out = render(
        &png,
        &[
            "--eye",
            "-2,1,1",
            "--target",
            "0,0,1",
            "--q-deg",
            "-30,0,0,0,0,0",
        ],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(png.is_file());
}

#[test]
fn joint_angles_for_another_robot_are_refused_with_the_models_joints() {
    let dir = tempfile::tempdir().expect("temp dir");
    let png = dir.path().join("a.png");
    let out = render(&png, &["--q-deg", "0,0,0,0,0,0,0,0,0"]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("9 joint angles for a model with 6 joints")
            && stderr.contains("joint_1, joint_2, joint_3, joint_4, joint_5, joint_6")
            && stderr.contains("--q-deg"),
        "{stderr}"
    );
    assert!(!png.exists());
}

#[test]
fn cameras_that_see_nothing_and_huge_exaggerations_are_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let png = dir.path().join("a.png");
    let cases: [(&[&str], &str); 5] = [
        (
            &["--eye", "1,1,1", "--target", "1,1,1"],
            "the camera's eye is at its target (1, 1, 1)",
        ),
        (
            &["--eye", "3e38,3e38,3e38", "--target", "-3e38,-3e38,-3e38"],
            "the camera is not finite",
        ),
        (
            &["--eye", "nan,0,0", "--target", "0,0,0"],
            "not a finite number",
        ),
        (&["--exaggerate", "1e12"], "within 1 to 10000"),
        (&["--exaggerate", "0.5"], "within 1 to 10000"),
    ];
    for (args, says) in cases {
        let out = render(&png, args);
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(stderr.contains(says), "{args:?}: {stderr}");
        assert!(!png.exists(), "{args:?} wrote a figure");
    }
    let out = render(&png, &["--exaggerate", "10000"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
}

#[test]
fn a_render_where_nothing_is_wrong_prints_no_error_line() {
    let dir = tempfile::tempdir().expect("temp dir");
    let png = dir.path().join("a.png");
    let out = Command::new(env!("CARGO_BIN_EXE_axiscal"))
        .args(["render", "--width", "64", "--height", "48", "-o"])
        .arg(&png)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("NODEVICE_SELECT")
        .env_remove("MESA_VK_DEVICE_SELECT")
        .output()
        .expect("runs");
    let stderr = text(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        !stderr.lines().any(|l| l.trim_start().starts_with("error")),
        "{stderr}"
    );
    // Before, this printed `error: XDG_RUNTIME_DIR is invalid or not set in the environment.`
    // twice (Mesa's device-select layer, through libwayland), as the library's own tests,
    // which create their Vulkan instances without the binary's start-up, still do.
}

#[test]
fn no_vulkan_driver_is_exit_4_not_bad_input() {
    let dir = tempfile::tempdir().expect("temp dir");
    let png = dir.path().join("a.png");
    let missing = dir.path().join("no_such_icd.json");
    let out = Command::new(env!("CARGO_BIN_EXE_axiscal"))
        .args(["render", "--width", "64", "--height", "48", "-o"])
        .arg(&png)
        .env("VK_ICD_FILENAMES", &missing)
        .env("VK_DRIVER_FILES", &missing)
        .output()
        .expect("runs");
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(4), "{stderr}");
    assert!(stderr.contains("mesa-vulkan-drivers"), "{stderr}");
    assert!(!png.exists());
}

/// `--show ...,ghost` draws the calibrated robot over the nominal one: the figure changes
/// where the ghost tints it, and nearly everywhere it changes towards the ghost's orange
/// (the rest is the legend's new line).
#[test]
fn show_ghost_tints_the_figure_where_the_calibrated_robot_is() {
    let dir = tempfile::tempdir().expect("temp dir");
    let report = dir.path().join("report.json");
    let out = axiscal(&[
        "solve",
        "tests/data/aid810_wrist.csv",
        "--model",
        "models/motoman_aid810.urdf",
        "-o",
        report.to_str().expect("utf-8"),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let figure = |name: &str, show: &str| {
        let png = dir.path().join(name);
        let mut args = vec!["render", report.to_str().expect("utf-8")];
        args.extend([
            "--camera",
            "wrist",
            "--exaggerate",
            "10",
            "--show",
            show,
            "--width",
            "320",
            "--height",
            "180",
            "-o",
        ]);
        args.push(png.to_str().expect("utf-8"));
        let out = axiscal(&args);
        assert!(out.status.success(), "{}", text(&out.stderr));
        image::open(&png).expect("a PNG").to_rgb8()
    };
    let without = figure("robot.png", "robot");
    let with = figure("ghost.png", "robot,ghost");
    let changed: Vec<_> = without
        .pixels()
        .zip(with.pixels())
        .filter(|(a, b)| a != b)
        .map(|(a, b)| (a.0, b.0))
        .collect();
    assert!(changed.len() > 300, "{} pixels changed", changed.len());
    let warmth = |p: [u8; 3]| p[0] as i32 - p[2] as i32;
    let warmer = changed
        .iter()
        .filter(|(a, b)| warmth(*b) > warmth(*a))
        .count();
    assert!(
        warmer * 10 > changed.len() * 8,
        "{warmer} of {} changed pixels turned towards orange",
        changed.len()
    );
}
