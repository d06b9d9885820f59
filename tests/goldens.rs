//! Golden images: the demo's figures and the robot alone, rendered and compared with the
//! committed images in captures/golden/ by FLIP (a perceptual difference, 0 = identical).
//!
//! A missing golden fails. To regenerate them all, run
//!     AXISCAL_REGENERATE_GOLDENS=1 cargo test --test goldens
//! and look at every image before committing it. On a mismatch the actual image and FLIP's
//! error map are written beside the golden as NAME.actual.png and NAME.diff.png.

use std::path::PathBuf;

mod common;

use axiscal::figure::framing::{View, frame_camera};
use axiscal::figure::scene::Layer;
use axiscal::figure::{FigureInputs, build};
use axiscal::render::Image;
use axiscal::robot::load_urdf;
use common::{demo, renderer, repo};

const WIDTH: u32 = 800;
const HEIGHT: u32 = 450;

fn rgb(image: &Image) -> Vec<u8> {
    image
        .rgba
        .chunks(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect()
}

/// Compares `image` with captures/golden/NAME.png; `threshold` is the largest mean FLIP error.
fn check(name: &str, image: &Image, threshold: f32) {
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
            "{} is missing; regenerate with AXISCAL_REGENERATE_GOLDENS=1 cargo test --test goldens and look at it",
            golden.display()
        );
    };
    let reference = reference.to_rgb8();
    assert_eq!(
        reference.dimensions(),
        (image.width, image.height),
        "{name}: size"
    );
    let error_map = nv_flip::flip(
        nv_flip::FlipImageRgb8::with_data(image.width, image.height, reference.as_raw()),
        nv_flip::FlipImageRgb8::with_data(image.width, image.height, &rgb(image)),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    );
    let mean = nv_flip::FlipPool::from_image(&error_map).mean();
    if mean > threshold {
        std::fs::write(
            folder.join(format!("{name}.actual.png")),
            image.to_png().expect("png"),
        )
        .expect("write");
        let diff = error_map.apply_color_lut(&nv_flip::magma_lut());
        let diff =
            image::RgbImage::from_raw(image.width, image.height, diff.to_vec()).expect("size");
        diff.save(folder.join(format!("{name}.diff.png")))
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
    let error_map = nv_flip::flip(
        nv_flip::FlipImageRgb8::with_data(WIDTH, HEIGHT, reference.to_rgb8().as_raw()),
        nv_flip::FlipImageRgb8::with_data(WIDTH, HEIGHT, &rgb(&image)),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    );
    assert!(nv_flip::FlipPool::from_image(&error_map).mean() > 0.05);
}
