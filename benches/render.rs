//! The renderer on this machine's driver (lavapipe on the project's machines): one full-HD
//! frame of the demo scene with 4x MSAA, rendered and read back, and one of the viewer's
//! default window size.

use std::hint::black_box;

use axiscal::figure::framing::{View, frame_camera};
use axiscal::figure::scene::Layer;
use axiscal::render::Renderer;
use criterion::{Criterion, criterion_group, criterion_main};

#[path = "../tests/it/common/mod.rs"]
mod common;

fn demo_frame(c: &mut Criterion) {
    let mut scene = common::demo().scene(1.0);
    scene.title = Some("Motoman AID 810: nominal and calibrated joint axes".to_string());
    let camera = frame_camera(&scene, View::Iso, &Layer::ALL, 35.0, 16.0 / 9.0);
    let renderer = Renderer::new().expect("a Vulkan adapter");
    let mut group = c.benchmark_group("render");
    group.sample_size(20);
    group.bench_function("demo_scene_1920x1080_msaa4_readback", |b| {
        b.iter(|| {
            renderer
                .render(black_box(&scene), &camera, 1920, 1080)
                .expect("renders")
        })
    });
    group.bench_function("demo_scene_1280x720_msaa4_readback", |b| {
        b.iter(|| {
            renderer
                .render(black_box(&scene), &camera, 1280, 720)
                .expect("renders")
        })
    });
    group.bench_function("demo_scene_1920x1080_msaa4_readback_png", |b| {
        b.iter(|| {
            renderer
                .render(black_box(&scene), &camera, 1920, 1080)
                .expect("renders")
                .to_png()
                .expect("png")
        })
    });
    group.finish();
    println!(
        "adapter: {}; {} items in the scene",
        renderer.adapter(),
        scene.items.len()
    );
}

criterion_group!(benches, demo_frame);
criterion_main!(benches);
