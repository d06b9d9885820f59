//! Golden images: the demo's figures and the robot alone, rendered and compared with the
//! committed images in captures/golden/ by FLIP (a perceptual difference, 0 = identical).
//!
//! A missing golden fails. To regenerate them all, run
//!     AXISCAL_REGENERATE_GOLDENS=1 cargo test --test it goldens
//! and look at every image before committing it. On a mismatch the actual image and FLIP's
//! error map are written beside the golden as NAME.actual.png and NAME.diff.png.

use std::path::PathBuf;

use crate::common;

use axiscal::figure::framing::{View, frame_camera};
use axiscal::figure::scene::Layer;
use axiscal::figure::{FigureInputs, build};
use axiscal::render::Image;
use axiscal::render::difference::difference;
use axiscal::robot::load_urdf;
use common::{demo, renderer, repo};

const WIDTH: u32 = 800;
const HEIGHT: u32 = 450;

fn rgb(image: &Image) -> image::RgbImage {
    let rgb = image
        .rgba
        .chunks(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect();
    image::RgbImage::from_raw(image.width, image.height, rgb).expect("size")
}

/// Compares `image` with captures/golden/NAME.png; `threshold` is the largest mean FLIP error.
fn check(name: &str, image: &Image, threshold: f64) {
    let folder = repo("captures/golden");
    let golden: PathBuf = folder.join(format!("{name}.png"));
    if std::env::var_os("AXISCAL_REGENERATE_GOLDENS").is_some() {
        std::fs::write(&golden, image.to_png().expect("png")).expect("write the golden");
        eprintln!(
            "regenerated {}: look at it before committing",
            golden.display()
        );
        return;
    }
    let Ok(reference) = image::open(&golden) else {
        panic!(
            "{} is missing; regenerate with AXISCAL_REGENERATE_GOLDENS=1 cargo test --test it goldens and look at it",
            golden.display()
        );
    };
    let d = difference(&reference.to_rgb8(), &rgb(image), 99.9).expect("same size");
    let mean = d.mean;
    if mean > threshold {
        std::fs::write(
            folder.join(format!("{name}.actual.png")),
            image.to_png().expect("png"),
        )
        .expect("write");
        std::fs::write(
            folder.join(format!("{name}.diff.png")),
            d.diff_png().expect("png"),
        )
        .expect("write");
        panic!(
            "{name}: mean FLIP error {mean:.4} above {threshold}; actual and diff written beside the golden"
        );
    }
}

#[test]
fn demo_arm() {
    let scene = demo().scene(1.0);
    let camera = frame_camera(
        &scene,
        View::Iso,
        &Layer::ALL,
        35.0,
        WIDTH as f32 / HEIGHT as f32,
    );
    check(
        "arm",
        &renderer()
            .render(&scene, &camera, WIDTH, HEIGHT)
            .expect("renders"),
        0.02,
    );
}

#[test]
fn demo_wrist_exaggerated() {
    let scene = demo().scene(10.0);
    let camera = frame_camera(
        &scene,
        View::Wrist,
        &Layer::ALL,
        35.0,
        WIDTH as f32 / HEIGHT as f32,
    );
    check(
        "wrist",
        &renderer()
            .render(&scene, &camera, WIDTH, HEIGHT)
            .expect("renders"),
        0.02,
    );
}

#[test]
fn robot_alone_from_the_front() {
    let model = load_urdf(&repo("models/motoman_aid810.urdf")).expect("model");
    let (scene, warnings) = build(&FigureInputs {
        model: &model,
        report: None,
        measurements: None,
        cube: None,
        meshes: None,
        q_deg: vec![0.0, 20.0, -30.0, 0.0, 45.0, 0.0],
        exaggerate: 1.0,
    });
    assert!(warnings.is_empty(), "{warnings:?}");
    let camera = frame_camera(
        &scene,
        View::Front,
        &Layer::ALL,
        35.0,
        WIDTH as f32 / HEIGHT as f32,
    );
    check(
        "robot_front",
        &renderer()
            .render(&scene, &camera, WIDTH, HEIGHT)
            .expect("renders"),
        0.02,
    );
}

#[test]
fn a_different_image_fails_the_comparison() {
    // The comparison itself can fail: the wrist against the arm golden is far above threshold.
    let Ok(reference) = image::open(repo("captures/golden/arm.png")) else {
        return assert!(
            std::env::var_os("AXISCAL_REGENERATE_GOLDENS").is_some(),
            "arm golden missing"
        );
    };
    let scene = demo().scene(10.0);
    let camera = frame_camera(
        &scene,
        View::Wrist,
        &Layer::ALL,
        35.0,
        WIDTH as f32 / HEIGHT as f32,
    );
    let image = renderer()
        .render(&scene, &camera, WIDTH, HEIGHT)
        .expect("renders");
    let d = difference(&reference.to_rgb8(), &rgb(&image), 99.9).expect("same size");
    assert!(d.mean > 0.05, "{}", d.summary());
}
