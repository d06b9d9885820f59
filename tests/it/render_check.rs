//! `render --check` and `diff-image` as a CI job runs them: the demo's figure passes against
//! itself; with one calibrated axis tilted by 1 degree (drawn exaggerated) it fails with exit
//! 3, and the diff image is bright where the axis was and dark elsewhere.

use crate::common;

use std::path::Path;
use std::process::Output;

use axiscal::calibration::report::Report;
use axiscal::figure::scene::{Camera, Geometry, Layer, Primitive};
use axiscal::figure::sources::{SourcePaths, Sources};
use common::axiscal;
use glam::Vec3;
use nalgebra::{Rotation3, Vector3};

const WIDTH: u32 = 960;
const HEIGHT: u32 = 540;
const EYE: [f32; 3] = [2.4, -1.5, 1.7];
const TARGET: [f32; 3] = [1.1, 0.0, 0.9];
const FOV: f32 = 35.0;

/// What the command printed: its stdout, then its stderr.
fn printed(out: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8")
}

/// `render REPORT` with the test's camera, size and exaggeration, then `extra`.
fn render(report: &Path, png: &Path, extra: &[&str]) -> Output {
    let (w, h) = (WIDTH.to_string(), HEIGHT.to_string());
    let v = |p: [f32; 3]| format!("{},{},{}", p[0], p[1], p[2]);
    let (eye, target) = (v(EYE), v(TARGET));
    let mut args = vec![
        "render",
        s(report),
        "--width",
        &w,
        "--height",
        &h,
        "--eye",
        &eye,
        "--target",
        &target,
        "--exaggerate",
        "10",
        "-o",
        s(png),
    ];
    args.extend_from_slice(extra);
    axiscal(&args)
}

/// The report with joint 6's calibrated direction turned by `deg` about a normal to it.
fn tilted(report: &Report, deg: f64) -> Report {
    let mut tilted = report.clone();
    let axis = tilted
        .axes
        .iter_mut()
        .find(|a| a.joint == 6)
        .expect("joint 6");
    let d = Vector3::from(axis.direction);
    let normal = d.cross(&Vector3::z()).normalize();
    let tilt = Rotation3::new(normal * deg.to_radians());
    axis.direction = (tilt * d).into();
    // The covariance's basis turns with the axis: a report's basis is normal to its axis.
    if let Some(basis) = axis.covariance_basis.as_mut() {
        for b in basis.iter_mut() {
            *b = (tilt * Vector3::from(*b)).into();
        }
    }
    tilted
}

/// Points along every item that the tilt moved, where it was drawn and where it is drawn
/// now (world, m).
fn moved_points(before: &Path, after: &Path) -> Vec<Vec3> {
    let scene = |report: &Path| {
        let sources = Sources::load(&SourcePaths {
            report: Some(report.to_path_buf()),
            ..SourcePaths::default()
        })
        .expect("loads");
        sources.scene(&sources.home_deg(), 10.0).0
    };
    let (a, b) = (scene(before), scene(after));
    assert_eq!(a.items.len(), b.items.len());
    let mut points = Vec::new();
    for (x, y) in a.items.iter().zip(&b.items) {
        // The figure is drawn with the default layers: without the ghost, which moves too.
        if x.transform == y.transform || x.layer == Layer::Ghost {
            continue;
        }
        assert_eq!(x.layer, Layer::Calibrated, "only the calibrated axis moves");
        // The unit cylinder spans z -0.5 to 0.5, the cone (an arrowhead) 0 to 1.
        let start = match x.geometry {
            Geometry::Primitive(Primitive::Cylinder) => -0.5,
            _ => 0.0,
        };
        for k in 0..=40 {
            let p = Vec3::new(0.0, 0.0, start + k as f32 / 40.0);
            points.extend([
                x.transform.transform_point3(p),
                y.transform.transform_point3(p),
            ]);
        }
    }
    assert!(!points.is_empty(), "the tilt moves the calibrated axis");
    points
}

#[test]
fn the_figure_passes_against_itself_and_fails_with_a_tilted_axis() {
    let dir = tempfile::tempdir().expect("temp dir");
    let demo = dir.path().join("demo");
    let out = axiscal(&["demo", "--out", s(&demo)]);
    assert!(out.status.success(), "{}", printed(&out));
    let report_path = demo.join("report.json");
    let golden = dir.path().join("golden.png");

    // No golden: an error, and nothing is created.
    let out = render(
        &report_path,
        &dir.path().join("a.png"),
        &["--check", s(&golden)],
    );
    assert_eq!(out.status.code(), Some(1), "{}", printed(&out));
    assert!(printed(&out).contains("--update"), "{}", printed(&out));
    assert!(!golden.exists());
    // Written on request, then the same figure passes.
    let out = render(
        &report_path,
        &dir.path().join("a.png"),
        &["--check", s(&golden), "--update", "--force"],
    );
    assert!(out.status.success(), "{}", printed(&out));
    assert!(golden.is_file());
    let out = render(
        &report_path,
        &dir.path().join("b.png"),
        &["--check", s(&golden)],
    );
    assert_eq!(out.status.code(), Some(0), "{}", printed(&out));
    assert!(
        printed(&out).contains("FLIP mean 0.00000"),
        "{}",
        printed(&out)
    );

    // Joint 6 tilted by 1 degree: exit 3, and a diff.
    let report: Report =
        serde_json::from_str(&std::fs::read_to_string(&report_path).expect("read")).expect("json");
    let tilted_path = demo.join("tilted.json");
    std::fs::write(
        &tilted_path,
        serde_json::to_vec(&tilted(&report, 1.0)).expect("json"),
    )
    .expect("write");
    let diff = dir.path().join("diff.png");
    let out = render(
        &tilted_path,
        &dir.path().join("c.png"),
        &["--check", s(&golden), "--diff", s(&diff)],
    );
    assert_eq!(out.status.code(), Some(3), "{}", printed(&out));
    assert!(printed(&out).contains("CHANGED"), "{}", printed(&out));
    // diff-image says the same of the two files.
    let out = axiscal(&["diff-image", s(&golden), s(&dir.path().join("c.png"))]);
    assert_eq!(out.status.code(), Some(3), "{}", printed(&out));
    let out = axiscal(&["diff-image", s(&golden), s(&dir.path().join("b.png"))]);
    assert_eq!(out.status.code(), Some(0), "{}", printed(&out));

    // The diff is bright where the axis was, dark on the robot's base.
    let diff = image::open(&diff).expect("a PNG").to_rgb8();
    assert_eq!(diff.dimensions(), (WIDTH, HEIGHT));
    let camera = Camera {
        eye: Vec3::from(EYE),
        target: Vec3::from(TARGET),
        fov_y_deg: FOV,
    };
    let pixel = |point: Vec3| {
        camera.project(point, WIDTH, HEIGHT, 5.0).filter(|&(x, y)| {
            (5.0..WIDTH as f32 - 5.0).contains(&x) && (5.0..HEIGHT as f32 - 5.0).contains(&y)
        })
    };
    let brightness = |(x, y): (f32, f32)| -> u32 {
        let (x, y) = (x as i64, y as i64);
        let mut brightest = 0;
        for dy in -3..=3 {
            for dx in -3..=3 {
                let (px, py) = (
                    (x + dx).clamp(0, WIDTH as i64 - 1),
                    (y + dy).clamp(0, HEIGHT as i64 - 1),
                );
                let p = diff.get_pixel(px as u32, py as u32);
                brightest = brightest.max(u32::from(p[0]) + u32::from(p[1]) + u32::from(p[2]));
            }
        }
        brightest
    };
    let drawn: Vec<(f32, f32)> = moved_points(&report_path, &tilted_path)
        .into_iter()
        .filter_map(|p| camera.project(p, WIDTH, HEIGHT, 5.0))
        .collect();
    let (mut bright, mut near) = (0, 0);
    for (x, y, p) in diff.enumerate_pixels() {
        if u32::from(p[0]) + u32::from(p[1]) + u32::from(p[2]) > 300 {
            bright += 1;
            let (x, y) = (x as f32 + 0.5, y as f32 + 0.5);
            near += usize::from(drawn.iter().any(|&(u, v)| (u - x).hypot(v - y) < 25.0));
        }
    }
    assert!(bright > 500, "{bright} bright pixels");
    assert!(
        near as f64 > 0.97 * bright as f64,
        "{near} of {bright} bright pixels near the moved axis"
    );
    let base = pixel(Vec3::new(0.0, 0.0, 0.05)).expect("the base is in the picture");
    assert!(
        brightness(base) < 60,
        "the base changed: {}",
        brightness(base)
    );
}
