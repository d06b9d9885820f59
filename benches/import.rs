//! Importing a long take: a 10-minute 240 Hz C3D take of 20 markers (144,000 frames, 2.9 M
//! points), read into frames and segmented into measurements. Target: under 1 s in release.

use std::hint::black_box;
use std::path::Path;

use axiscal::acquire::{GroupOptions, StillOptions, TakeProtocol, take_measurements};
use axiscal::experiment::montecarlo::Scenario;
use axiscal::experiment::paper;
use axiscal::experiment::take::{TakeRecording, simulate_take};
use axiscal::io::recordings::{Format, Limits, c3d_bytes, parse_recording};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::Vector3;

const FRAMES: usize = 144_000;

/// Twenty markers on a 240 mm bracket with depth.
fn twenty_markers() -> Vec<(String, Vector3<f64>)> {
    (0..20)
        .map(|i| {
            let p = Vector3::new(
                (i % 5) as f64 * 60.0 - 120.0,
                (i / 5) as f64 * 50.0 - 75.0,
                60.0 + ((i * 7) % 5) as f64 * 20.0,
            );
            (format!("M{i}"), p)
        })
        .collect()
}

/// The paper's protocol as a take, each pose held so long that the take lasts 10 minutes.
fn long_take() -> Vec<u8> {
    let scenario = Scenario::paper();
    let protocol = paper::protocol();
    // 4 joints x 7 stops + home: 29 holds and 4 x 120 deg of motion at 10 deg/s (48 s).
    // A little longer, cut to exactly 144,000 frames (in the last hold, at home).
    let still_s = (600.0 - 48.0) / 29.0 + 0.1;
    let take = TakeRecording {
        still_s,
        ..TakeRecording::default()
    };
    let mut recording = simulate_take(
        &scenario.robot,
        &paper::base_to_measurement(),
        &twenty_markers(),
        &protocol,
        &take,
        1,
    );
    assert!(recording.frames() >= FRAMES);
    recording.points.truncate(FRAMES * 20);
    c3d_bytes(&recording)
}

fn import(c: &mut Criterion) {
    let bytes = long_take();
    let path = Path::new("take.c3d");
    let mut group = c.benchmark_group("import");
    group.sample_size(10);
    group.throughput(Throughput::Elements((FRAMES * 20) as u64));
    group.bench_function("read a 10-minute 240 Hz C3D take, 20 markers", |b| {
        b.iter(|| parse_recording(black_box(&bytes), Format::C3d, path, &Limits::default()))
    });
    let recording = parse_recording(&bytes, Format::C3d, path, &Limits::default()).expect("a take");
    let protocol = TakeProtocol {
        joints: Some(paper::JOINTS.to_vec()),
        steps: Some(paper::STEPS),
        step_deg: Some(paper::STEP_DEG),
        home_deg: paper::HOME_DEG.to_vec(),
    };
    group.bench_function("segment it into measurements", |b| {
        b.iter(|| {
            take_measurements(
                black_box(&recording),
                path,
                &StillOptions::default(),
                &GroupOptions::default(),
                &protocol,
                None,
            )
            .expect("the take fits the protocol")
        })
    });
    group.finish();
}

criterion_group!(benches, import);
criterion_main!(benches);
