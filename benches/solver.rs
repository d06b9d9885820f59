//! Hot paths of the solve job: one pose's rotation, parsing, a whole data set.

use std::hint::black_box;
use std::path::Path;

use axiscal::experiment::montecarlo::{Scenario, run_trials};
use axiscal::experiment::paper;
use axiscal::experiment::simulate::{Disturbances, Noise, Protocol, simulate, to_csv};
use axiscal::io::measurements::{
    Measurements, SampleMean, ValidationData, ValidationPose, parse_measurements,
};
use axiscal::solver::chain::{Nominal, solve_measured};
use axiscal::solver::checks::centred;
use axiscal::solver::lsq::ThinQr;
use axiscal::solver::per_pose::fit_rotation;
use axiscal::solver::{Estimator, MlOptions, NoiseModel, RotationEstimator, SolveOptions, solve};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::{Point3, Rotation3, Unit, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Twelve markers on a 200 mm bracket with depth, in the flange frame.
fn twelve_markers() -> Vec<(String, Vector3<f64>)> {
    (0..12)
        .map(|i| {
            let p = Vector3::new(
                (i % 4) as f64 * 60.0 - 90.0,
                (i / 4) as f64 * 80.0 - 80.0,
                60.0 + ((i * 7) % 5) as f64 * 20.0,
            );
            (format!("M{i}"), p)
        })
        .collect()
}

fn six_joint_csv(samples: usize) -> String {
    let markers = twelve_markers();
    let protocol = Protocol {
        joints: vec![1, 2, 3, 4, 5, 6],
        ..paper::protocol()
    };
    let rows = simulate(
        &Scenario::paper().robot,
        &paper::base_to_measurement(),
        &markers,
        &protocol,
        &Noise {
            sigma_mm: 0.3,
            samples,
        },
        &Disturbances::default(),
        1,
    );
    let names: Vec<String> = markers.iter().map(|(n, _)| n.clone()).collect();
    to_csv(&rows, &names, "benchmark", Some(4))
}

fn one_pose(c: &mut Criterion) {
    let points: Vec<Vector3<f64>> = twelve_markers().into_iter().map(|(_, p)| p).collect();
    let (_, reference) = centred(&points);
    let rotation =
        Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::new(0.2, -0.5, 1.0)), 0.4);
    let moved: Vec<Vector3<f64>> = reference
        .iter()
        .enumerate()
        .map(|(i, r)| rotation * r + Vector3::new(0.1, -0.2, 0.05) * ((i % 3) as f64 - 1.0))
        .collect();
    let qr = ThinQr::new(&reference).expect("12 rows");
    let mut group = c.benchmark_group("one_pose_12_markers");
    group.bench_function("least_squares_polar_axis", |b| {
        b.iter(|| fit_rotation(black_box(&qr), black_box(&reference), black_box(&moved)))
    });
    group.bench_function("with_reference_qr", |b| {
        b.iter(|| {
            let qr = ThinQr::new(black_box(&reference)).expect("12 rows");
            fit_rotation(&qr, &reference, black_box(&moved))
        })
    });
    group.finish();
}

fn parse(c: &mut Criterion) {
    // 6 joints x 7 poses x 12 markers x 200 samples = 100,800 rows; ten copies under other
    // joint numbers (1 to 60, within limits::MAX_JOINTS) make a million-row file.
    let base = six_joint_csv(200);
    let body: Vec<&str> = base
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .collect();
    let mut million = String::from("joint,pose,marker,sample,angle_deg,x,y,z\n");
    for copy in 0..10 {
        for line in &body {
            let (joint, rest) = line.split_once(',').expect("a row");
            let joint: u32 = joint.parse().expect("joint");
            million.push_str(&format!("{},{rest}\n", joint + 6 * copy));
        }
    }
    let rows = body.len() as u64 * 10;
    let mut group = c.benchmark_group("parse");
    group.sample_size(10);
    group.throughput(Throughput::Elements(rows));
    group.bench_function("one_million_rows", |b| {
        b.iter(|| {
            parse_measurements(black_box(million.as_bytes()), Path::new("bench.csv"))
                .expect("valid")
        })
    });
    group.finish();
}

fn whole_dataset(c: &mut Criterion) {
    let csv = six_joint_csv(200);
    let options = SolveOptions::default();
    let paper = Estimator::PerPose(RotationEstimator::LeastSquaresPolar);
    let ml = Estimator::MaximumLikelihood(MlOptions::default());
    let mut group = c.benchmark_group("six_joints_7_poses_12_markers_200_samples");
    group.sample_size(20);
    let m = parse_measurements(csv.as_bytes(), Path::new("bench.csv")).expect("valid");
    group.bench_function("parse", |b| {
        b.iter(|| {
            parse_measurements(black_box(csv.as_bytes()), Path::new("bench.csv")).expect("valid")
        })
    });
    let axes_only = SolveOptions {
        uncertainties: false,
        ..options
    };
    group.bench_function("paper_axes_only", |b| {
        b.iter(|| solve(black_box(&m), paper, &axes_only).expect("solvable"))
    });
    group.bench_function("paper_with_uncertainty", |b| {
        b.iter(|| solve(black_box(&m), paper, &options).expect("solvable"))
    });
    group.bench_function("parse_and_solve_ml", |b| {
        b.iter(|| {
            let m = parse_measurements(black_box(csv.as_bytes()), Path::new("bench.csv"))
                .expect("valid");
            solve(&m, ml, &options).expect("solvable")
        })
    });
    group.finish();
}

fn maximum_likelihood(c: &mut Criterion) {
    let scenario = Scenario {
        markers: twelve_markers(),
        protocol: Protocol {
            joints: vec![1, 2, 3, 4, 5, 6],
            ..paper::protocol()
        },
        ..Scenario::paper()
    };
    let one_joint = Measurements {
        joints: vec![scenario.measure(1).joints[3].clone()],
        ..scenario.measure(1)
    };
    let options = SolveOptions {
        max_polar_error: 1.0,
        ..SolveOptions::default()
    };
    let ml = Estimator::MaximumLikelihood(MlOptions::default());
    assert!(
        run_trials(&scenario, ml, &options, 20, 1)
            .iter()
            .all(Result::is_ok),
        "every trial solves"
    );
    // A camera 2.5 m away, 0.2 mm across and 0.8 mm along each line of sight: every
    // residual whitened by its own covariance.
    let camera = NoiseModel::Camera {
        position_mm: Vector3::new(400.0, 2800.0, 400.0),
        sigma_lateral_mm: 0.2,
        sigma_depth_mm: 0.8,
    };
    let camera_options = SolveOptions {
        noise_model: Some(camera),
        ..options
    };
    let camera_joint = Measurements {
        joints: vec![
            Scenario {
                camera: Some(camera),
                ..scenario.clone()
            }
            .measure(1)
            .joints[3]
                .clone(),
        ],
        ..one_joint.clone()
    };
    let mut group = c.benchmark_group("ml");
    group.bench_function("one_joint_7_poses_12_markers", |b| {
        b.iter(|| solve(black_box(&one_joint), ml, &options).expect("solvable"))
    });
    group.bench_function("one_joint_7_poses_12_markers_camera_noise", |b| {
        b.iter(|| solve(black_box(&camera_joint), ml, &camera_options).expect("solvable"))
    });
    // The same data fitted as if the noise were isotropic, as before noise models.
    group.bench_function(
        "one_joint_7_poses_12_markers_camera_noise_isotropic_fit",
        |b| b.iter(|| solve(black_box(&camera_joint), ml, &options).expect("solvable")),
    );
    group.sample_size(10);
    group.bench_function("monte_carlo_200_trials_6_joints", |b| {
        b.iter(|| run_trials(black_box(&scenario), ml, &options, 200, 1))
    });
    group.finish();
}

/// `count` general configurations of the paper's AID 810 (every joint within +-40 deg of
/// home), its five bracket markers seen in each with 0.3 mm of noise.
fn general_configurations(count: usize) -> ValidationData {
    let scenario = Scenario::paper();
    let mut rng = ChaCha8Rng::seed_from_u64(24);
    let noise = rand_distr::Normal::new(0.0, 0.3).expect("a normal");
    let poses = (0..count)
        .map(|pose| {
            let q_deg: Vec<f64> = paper::HOME_DEG
                .iter()
                .map(|h| h + rng.random_range(-40.0..40.0))
                .collect();
            let mount = scenario.base_to_measurement
                * scenario
                    .robot
                    .chain
                    .link_pose("flange", &q_deg)
                    .expect("a flange");
            let markers = scenario
                .markers
                .iter()
                .map(|(_, local)| {
                    let jitter =
                        Vector3::from_fn(|_, _| rand_distr::Distribution::sample(&noise, &mut rng));
                    let mut mean = SampleMean::default();
                    mean.add(&((mount * Point3::from(*local)).coords + jitter));
                    mean.observation()
                })
                .collect();
            ValidationPose {
                pose: pose as u32,
                q_deg,
                markers,
                first_line: 0,
            }
        })
        .collect();
    ValidationData {
        source: "benchmark".into(),
        marker_names: scenario.markers.iter().map(|(n, _)| n.clone()).collect(),
        joints: 6,
        kinds: vec![axiscal::io::measurements::JointKind::Revolute; 6],
        poses,
    }
}

/// The whole-chain fit of 6 joints and 5 markers from general configurations, started from
/// the nominal model (the start's linear base fit included).
fn whole_chain(c: &mut Criterion) {
    let scenario = Scenario::paper();
    let chain = &scenario.robot.chain;
    let mount = |q: &[f64]| chain.link_pose("flange", q).expect("a flange");
    let nominal = Nominal {
        joints: chain.len(),
        axes: chain.axes(&paper::HOME_DEG),
        mount_pose: &mount,
    };
    let mut group = c.benchmark_group("chain");
    for count in [100, 2000] {
        let general = general_configurations(count);
        let solve = || {
            solve_measured(
                None,
                Some(black_box(&general)),
                Some(&nominal),
                &paper::HOME_DEG,
                MlOptions::default(),
                &SolveOptions::default(),
            )
            .expect("solvable")
        };
        let (_, fit) = solve();
        assert_eq!(fit.joints.len(), 6, "{:?}", fit.failed);
        if count == 2000 {
            group.sample_size(10);
        }
        group.bench_function(format!("{count}_configurations_5_markers_6_joints"), |b| {
            b.iter(solve)
        });
    }
    group.finish();
}

criterion_group!(
    benches,
    one_pose,
    parse,
    whole_dataset,
    maximum_likelihood,
    whole_chain
);
criterion_main!(benches);
