//! The segmentation on takes made to measure: moves at known speeds, AR(1) noise, dropouts.

use super::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// A take of one marker: still at x = 0, a move at `speed` mm/s to x = 10, still there,
/// with AR(1) noise of marginal `sigma` and lag-one correlation `rho`.
fn take(rate: f64, speed: f64, sigma: f64, rho: f64, seed: u64) -> Recording {
    let mut random = ChaCha8Rng::seed_from_u64(seed);
    let still = (2.0 * rate) as usize;
    let moving = (10.0 / speed * rate) as usize;
    let mut noise = [0.0; 3];
    let innovation = sigma * (1.0 - rho * rho).sqrt();
    let mut points = Vec::new();
    for index in 0..2 * still + moving {
        let x = if index < still {
            0.0
        } else if index < still + moving {
            speed * (index - still) as f64 / rate
        } else {
            10.0
        };
        for n in &mut noise {
            *n = rho * *n + innovation * random.sample::<f64, _>(StandardNormal);
        }
        points.push([x + noise[0], 100.0 + noise[1], noise[2]]);
    }
    Recording {
        format: "test".into(),
        rate_hz: rate,
        first_frame: 1,
        start_time_s: 0.0,
        labels: vec!["A".into()],
        points,
        warnings: Vec::new(),
    }
}

#[test]
fn slow_motion_is_not_taken_for_rest() {
    // 1 mm/s at 240 Hz: 0.004 mm a frame, far below the noise of 0.05 mm.
    let recording = take(240.0, 1.0, 0.05, 0.0, 1);
    let segmentation = segment(&recording, &StillOptions::default());
    assert_eq!(segmentation.poses.len(), 2, "{:?}", segmentation.dropped);
    assert!(
        (segmentation.sigma_mm - 0.05).abs() < 0.01,
        "{}",
        segmentation.sigma_mm
    );
    let [first, second] = [0, 1].map(|i| segmentation.poses[i].positions[0].unwrap());
    assert!(
        first.x.abs() < 0.02 && (second.x - 10.0).abs() < 0.02,
        "{first} {second}"
    );
    // Rest ends within a few sigma of the start of the move, 480 frames in.
    let end = segmentation.poses[0].frames.end;
    // Rest ends where the move has gone k sigma (0.3 mm, 0.3 s at 1 mm/s), or before.
    assert!((480..=552).contains(&end), "{end}");
    assert!(!segmentation.dropped.is_empty());
}

#[test]
fn the_effective_sample_count_follows_the_noise_correlation() {
    // AR(1) with rho = 0.8: the mean of n frames is worth n (1 - rho) / (1 + rho) = n / 9.
    let mut taus = Vec::new();
    for seed in 0..10 {
        let recording = take(240.0, 20.0, 0.1, 0.8, seed);
        let segmentation = segment(&recording, &StillOptions::default());
        assert_eq!(segmentation.poses.len(), 2, "seed {seed}");
        taus.extend(
            segmentation
                .poses
                .iter()
                .map(|pose| pose.correlation_frames),
        );
    }
    let mean = taus.iter().sum::<f64>() / taus.len() as f64;
    assert!((mean - 9.0).abs() < 1.5, "{taus:?}");
    let independent = segment(&take(240.0, 20.0, 0.1, 0.0, 3), &StillOptions::default());
    assert!(
        independent
            .poses
            .iter()
            .all(|pose| pose.correlation_frames < 1.3)
    );
}

#[test]
fn an_outlier_frame_does_not_split_a_pose_and_a_gap_is_no_motion() {
    let mut recording = take(240.0, 20.0, 0.1, 0.0, 2);
    recording.points[200] = [50.0, 0.0, 0.0];
    for point in &mut recording.points[300..330] {
        *point = [f64::NAN; 3];
    }
    let segmentation = segment(&recording, &StillOptions::default());
    assert_eq!(segmentation.poses.len(), 2);
    assert_eq!(
        segmentation.poses[0].seen[0],
        segmentation.poses[0].frames.len() - 31
    );
    assert!(segmentation.dropped.iter().any(|d| d.frames.contains(&200)));
}

/// Holds at x = 0, 10 and 20 mm of `hold` frames each, moves of 120 frames between them
/// (linear, 20 mm/s at 240 Hz), independent noise of 0.1 mm.
fn three_holds(hold: usize, seed: u64) -> Recording {
    let mut random = ChaCha8Rng::seed_from_u64(seed);
    let mut points = Vec::new();
    for index in 0..3 * hold + 240 {
        let (leg, at) = (index / (hold + 120), index % (hold + 120));
        let x = 10.0 * leg as f64
            + if at < hold {
                0.0
            } else {
                (at - hold) as f64 / 12.0
            };
        let mut noise = || 0.1 * random.sample::<f64, _>(StandardNormal);
        points.push([x + noise(), 100.0 + noise(), noise()]);
    }
    Recording {
        format: "test".into(),
        rate_hz: 240.0,
        first_frame: 1,
        start_time_s: 0.0,
        labels: vec!["A".into()],
        points,
        warnings: Vec::new(),
    }
}

#[test]
fn frames_without_a_visible_marker_make_and_lengthen_no_still_pose() {
    let mut recording = three_holds(480, 5);
    let reference = segment(&recording, &StillOptions::default());
    assert_eq!(reference.poses.len(), 3);
    // The middle hold, frames 600-1079, seen by no camera: the moving frames before it
    // (the last a few tenths of a mm from the hold) are no still pose, however long the
    // run of empty frames after them.
    for point in &mut recording.points[600..1080] {
        *point = [f64::NAN; 3];
    }
    let segmentation = segment(&recording, &StillOptions::default());
    let xs: Vec<f64> = segmentation
        .poses
        .iter()
        .map(|pose| pose.positions[0].unwrap().x)
        .collect();
    assert_eq!(xs.len(), 2, "{xs:?} {:?}", segmentation.dropped);
    assert!(xs[0].abs() < 0.02 && (xs[1] - 20.0).abs() < 0.02, "{xs:?}");
    assert!(
        segmentation
            .dropped
            .iter()
            .any(|d| d.frames == (600..1080) && d.reason.contains("no marker seen")),
        "{:?}",
        segmentation.dropped
    );
    // The first hold's last 300 frames and the move after it unseen: the pose ends at
    // its last frame with a marker seen, all its frames are seen ones.
    let mut recording = three_holds(480, 5);
    for point in &mut recording.points[180..600] {
        *point = [f64::NAN; 3];
    }
    let segmentation = segment(&recording, &StillOptions::default());
    assert_eq!(segmentation.poses.len(), 3);
    let first = &segmentation.poses[0];
    assert!(first.frames.end <= 180, "{:?}", first.frames);
    assert_eq!(first.seen[0], first.frames.len());
    assert_eq!(first.frames.start, reference.poses[0].frames.start);
    // Only seen frames count: a hold seen in one frame of five, 96 frames (0.4 s), is no
    // pose of 0.5 s, however long the unseen frames between them.
    let mut recording = three_holds(480, 5);
    for (index, point) in recording.points.iter_mut().enumerate() {
        if (600..1080).contains(&index) && index % 5 != 0 {
            *point = [f64::NAN; 3];
        }
    }
    let segmentation = segment(&recording, &StillOptions::default());
    assert_eq!(segmentation.poses.len(), 2, "{:?}", segmentation.dropped);
}

#[test]
fn a_take_without_rest_has_no_still_pose() {
    let mut recording = take(240.0, 20.0, 0.1, 0.0, 4);
    for (index, point) in recording.points.iter_mut().enumerate() {
        point[1] += index as f64 * 0.2;
    }
    let segmentation = segment(&recording, &StillOptions::default());
    assert!(segmentation.poses.is_empty());
    assert_eq!(segmentation.dropped.len(), 1);
}
