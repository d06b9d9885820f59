//! Where eq. 10a pins the per-pose axis point. `--method paper` is eq. 9-10 as the paper states
//! it, in the measurement frame, checked against a straight transcription on noisy data; and
//! the seeded study behind pinning `kabsch` at its markers (`ml` does not depend on the frame).

use axiscal::experiment::montecarlo::{Scenario, rms};
use axiscal::experiment::simulate::Noise;
use axiscal::geometry::Line;
#[cfg(feature = "cli")]
use axiscal::io::measurements::read_measurements;
use axiscal::io::measurements::{JointMeasurements, Measurements};
use axiscal::robot::dh::{DhOptions, DhRow, dh_from_axes};
use axiscal::solver::per_pose::solve_joint_per_pose;
use axiscal::solver::{
    Method, MlOptions, RotationEstimator, SolveOptions, solve, solve_each, solve_joint_ml,
};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

#[cfg(feature = "cli")]
use crate::common;

/// The paper's experiment on all six joints, 20 samples per pose at 0.3 mm.
fn six_joints() -> Scenario {
    let paper = Scenario::paper();
    Scenario {
        noise: Noise {
            sigma_mm: 0.3,
            samples: 20,
        },
        protocol: axiscal::experiment::simulate::Protocol {
            joints: (1..=6).collect(),
            ..paper.protocol.clone()
        },
        ..paper
    }
}

/// The paper's pipeline for one joint, transcribed from its equations with nalgebra alone:
/// centroids, Q~ = (R^T R)^-1 R^T R' (eq. 1-4), O = U V^T from the SVD of Q~ (the polar
/// factor, eq. 5), e_k = vect(O_k) / |vect(O_k)| signed by the commanded step (eq. 6-7), e the
/// normalised mean (eq. 8), and s0 the least-squares solution of A s0 = b (eq. 9-10, the sign
/// of 10b corrected, the last row e^T s0 = 0) in the frame the data are given in; the line
/// through s0 along e is given by its point nearest the origin.
fn transcribed(joint: &JointMeasurements) -> Line {
    let reference = &joint.poses[0];
    let points = |pose: &axiscal::io::measurements::Pose| -> Vec<Vector3<f64>> {
        pose.markers
            .iter()
            .map(|m| m.as_ref().expect("every marker seen").position)
            .collect()
    };
    let mean = |p: &[Vector3<f64>]| p.iter().sum::<Vector3<f64>>() / p.len() as f64;
    let p0 = points(reference);
    let c = mean(&p0);
    let r = DMatrix::from_fn(p0.len(), 3, |j, i| p0[j][i] - c[i]);
    let mut fits = Vec::new();
    for pose in &joint.poses[1..] {
        let p = points(pose);
        let c_prime = mean(&p);
        let r_prime = DMatrix::from_fn(p.len(), 3, |j, i| p[j][i] - c_prime[i]);
        // R Q^T = R' in the least-squares sense.
        let q_t = (r.transpose() * &r).try_inverse().expect("3D cloud") * r.transpose() * r_prime;
        let q = Matrix3::from_iterator(q_t.iter().copied()).transpose();
        let svd = q.svd(true, true);
        let o = svd.u.expect("u") * svd.v_t.expect("v^T");
        let vect = Vector3::new(
            o[(2, 1)] - o[(1, 2)],
            o[(0, 2)] - o[(2, 0)],
            o[(1, 0)] - o[(0, 1)],
        );
        let step = pose.commanded_deg.expect("commanded") - reference.commanded_deg.expect("home");
        let e_k = vect.normalize() * step.signum();
        fits.push((o, c_prime, e_k));
    }
    let e = fits.iter().map(|f| f.2).sum::<Vector3<f64>>().normalize();
    let n = fits.len();
    let mut a = DMatrix::zeros(3 * n + 1, 3);
    let mut b = DVector::zeros(3 * n + 1);
    for (k, (o, c_prime, _)) in fits.iter().enumerate() {
        a.view_mut((3 * k, 0), (3, 3))
            .copy_from(&(o - Matrix3::identity()));
        let b_k = o * c - c_prime + e * (c_prime - c).dot(&e);
        b.rows_mut(3 * k, 3).copy_from(&b_k);
    }
    a.row_mut(3 * n).copy_from(&e.transpose());
    // The normal equations: A^T A is well conditioned (its eigenvalues lie near 1 and near
    // sum 4 sin^2(phi_k / 2)). nalgebra's SVD solve of this 19 x 3 system, whose two larger
    // singular values nearly coincide, came out 0.6 mm off here (7e-4 mm off the line).
    let s0 = (a.transpose() * &a).try_inverse().expect("solvable") * a.transpose() * b;
    // With noise the last row is not met exactly: the line's point nearest the origin.
    let line = Line::new(Vector3::new(s0[0], s0[1], s0[2]), e);
    Line::new(line.nearest_point(&Vector3::zeros()), e)
}

/// `m` with every marker moved by `offset`.
fn moved(m: &Measurements, offset: Vector3<f64>) -> Measurements {
    let mut m = m.clone();
    for marker in m
        .joints
        .iter_mut()
        .flat_map(|j| j.poses.iter_mut())
        .flat_map(|p| p.markers.iter_mut().flatten())
    {
        marker.position += offset;
    }
    m
}

fn paper_options() -> SolveOptions {
    SolveOptions {
        uncertainties: false,
        ..SolveOptions::default()
    }
}

#[test]
fn paper_is_eq_9_10_in_the_measurement_frame() {
    let scenario = six_joints();
    let paper = Method::Paper.estimator(MlOptions::default());
    for seed in [3, 17] {
        let data = scenario.measure(seed);
        // The same data 3 m further off: the paper's line follows the origin, not the data.
        for offset in [Vector3::zeros(), Vector3::new(3000.0, -2000.0, 1500.0)] {
            let data = moved(&data, offset);
            let axes = solve(&data, paper, &paper_options()).expect("solves");
            assert_eq!(axes.len(), 6);
            for (axis, joint) in axes.iter().zip(&data.joints) {
                assert!(axis.rejected.is_empty(), "{:?}", axis.rejected);
                let want = transcribed(joint);
                let tilt = (axis.direction - want.direction).norm();
                let miss = (axis.point - want.point).norm();
                println!(
                    "seed {seed} offset {offset:?} joint {}: direction {tilt:.1e}, point {miss:.1e} mm",
                    axis.joint
                );
                assert!(
                    tilt < 1e-12,
                    "joint {}: direction off by {tilt:e}",
                    axis.joint
                );
                assert!(
                    miss < 1e-9,
                    "joint {}: point off by {miss:e} mm",
                    axis.joint
                );
            }
        }
        // With noise the pin moves the line: the data moved give another line, moved.
        let offset = Vector3::new(3000.0, -2000.0, 1500.0);
        let near = solve(&data, paper, &paper_options()).expect("solves");
        let far = solve(&moved(&data, offset), paper, &paper_options()).expect("solves");
        for (n, f) in near.iter().zip(&far) {
            let line = Line::new(f.point - offset, f.direction);
            let apart = (n.point - line.nearest_point(&n.point)).norm();
            println!(
                "seed {seed} joint {}: moved line {apart:.2} mm away",
                n.joint
            );
            assert!(apart > 1e-3, "joint {}: {apart:e} mm", n.joint);
        }
    }
}

#[cfg(feature = "cli")]
#[test]
fn solve_method_paper_reports_eq_9_10_in_the_measurement_frame() {
    let dir = tempfile::tempdir().expect("temp dir");
    let csv = dir.path().join("six_joints.csv");
    let report = dir.path().join("report.json");
    let path = |p: &std::path::Path| p.to_str().expect("utf-8 path").to_string();
    common::ok(&[
        "simulate",
        "-o",
        &path(&csv),
        "--seed",
        "7",
        "--joints",
        "1,2,3,4,5,6",
        "--sigma",
        "0.3",
        "--samples",
        "20",
    ]);
    common::ok(&[
        "solve",
        &path(&csv),
        "--method",
        "paper",
        "-o",
        &path(&report),
    ]);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).expect("report")).expect("JSON");
    let vector = |v: &serde_json::Value| {
        let v: Vec<f64> = v
            .as_array()
            .expect("array")
            .iter()
            .map(|x| x.as_f64().expect("number"))
            .collect();
        Vector3::new(v[0], v[1], v[2])
    };
    let data = read_measurements(&csv).expect("the simulated file reads");
    let axes = json["axes"].as_array().expect("axes");
    assert_eq!(axes.len(), 6);
    for (axis, joint) in axes.iter().zip(&data.joints) {
        assert_eq!(axis["joint"].as_u64(), Some(u64::from(joint.joint)));
        assert_eq!(axis["rejected_poses"].as_array().map(Vec::len), Some(0));
        let want = transcribed(joint);
        let tilt = (vector(&axis["direction"]) - want.direction).norm();
        let miss = (vector(&axis["point"]) - want.point).norm();
        println!(
            "joint {}: direction {tilt:.1e}, point {miss:.1e} mm",
            joint.joint
        );
        assert!(
            tilt < 1e-12,
            "joint {}: direction off by {tilt:e}",
            joint.joint
        );
        assert!(
            miss < 1e-9,
            "joint {}: point off by {miss:e} mm",
            joint.joint
        );
    }
}

/// The rounded mean of a joint's markers, which `solve` centres a joint on.
fn data_centre(joint: &JointMeasurements) -> Vector3<f64> {
    let points: Vec<Vector3<f64>> = joint
        .poses
        .iter()
        .flat_map(|p| p.markers.iter().flatten().map(|m| m.position))
        .collect();
    (points.iter().sum::<Vector3<f64>>() / points.len() as f64).map(f64::round)
}

/// Distances (mm) of an estimated line from the true one: at the estimate's point nearest the
/// measurement frame's origin (what the accuracy tables report) and where the true axis passes
/// nearest the markers.
fn position_errors(estimate: &Line, truth: &Line, markers: &Vector3<f64>) -> (f64, f64) {
    let point = estimate.nearest_point(&Vector3::zeros());
    let at_origin = (point - truth.nearest_point(&point)).norm();
    let foot = truth.nearest_point(markers);
    let crossing = estimate.point
        + estimate.direction
            * ((foot - estimate.point).dot(&truth.direction)
                / estimate.direction.dot(&truth.direction));
    (at_origin, (crossing - foot).norm())
}

/// One parameter of a DH row.
type DhField = fn(&DhRow) -> Option<f64>;

/// RMS of the DH parameters' errors over trials, by name ("a4", "b5", ...): `rows[t]` are
/// trial t's rows, `truth` the true ones.
fn dh_rms(rows: &[Vec<DhRow>], truth: &[DhRow]) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    for want in truth {
        let pick: [(&str, DhField); 2] = [("a", |r| r.a_signed_mm), ("b", |r| r.b_mm)];
        for (name, field) in pick {
            let Some(w) = field(want) else { continue };
            let errors: Vec<f64> = rows
                .iter()
                .filter_map(|trial| trial.iter().find(|r| r.joint == want.joint))
                .filter_map(|r| field(r).map(|v| v - w))
                .collect();
            assert_eq!(
                errors.len(),
                rows.len(),
                "{name}{} in every trial",
                want.joint
            );
            out.push((format!("{name}{}", want.joint), rms(errors)));
        }
    }
    out
}

#[test]
fn centred_kabsch_is_better_at_the_markers_and_ml_needs_no_pin() {
    const TRIALS: u64 = 300;
    let scenario = Scenario::paper();
    let truth = scenario.true_axes();
    let true_dh = dh_from_axes(&truth, None, None, &[], &DhOptions::default());
    let options = SolveOptions {
        max_polar_error: 1.0,
        uncertainties: false,
        ..SolveOptions::default()
    };
    // Kabsch pinned at the measurement frame's origin and at the data centre: per joint the
    // position errors at the origin and at the markers, and per trial the DH rows.
    let mut errors = vec![[(Vec::new(), Vec::new()), (Vec::new(), Vec::new())]; truth.len()];
    let mut dh: [Vec<Vec<DhRow>>; 2] = [Vec::new(), Vec::new()];
    let mut ml_apart: f64 = 0.0;
    for seed in 50_000..50_000 + TRIALS {
        let data = scenario.measure(seed);
        let names = &data.marker_names;
        let solved = solve_each(
            &data,
            Method::Kabsch.estimator(MlOptions::default()),
            &options,
        );
        let ml = solve_each(&data, Method::Ml.estimator(MlOptions::default()), &options);
        let mut lines: [Vec<(u32, Line)>; 2] = [Vec::new(), Vec::new()];
        for (j, joint) in data.joints.iter().enumerate() {
            let centre = data_centre(joint);
            let (_, line) = truth
                .iter()
                .find(|(k, _)| *k == joint.joint)
                .expect("true axis");
            for (v, pin) in [Vector3::zeros(), centre].iter().enumerate() {
                let estimate =
                    solve_joint_per_pose(joint, names, RotationEstimator::Kabsch, &options, pin)
                        .expect("kabsch solves");
                let estimate = Line::new(estimate.point, estimate.direction);
                let (at_origin, at_markers) = position_errors(&estimate, line, &centre);
                errors[j][v].0.push(at_origin);
                errors[j][v].1.push(at_markers);
                lines[v].push((joint.joint, estimate));
            }
            // `solve` pins Kabsch at the data centre.
            let from_solve = solved[j].as_ref().expect("solves");
            let centred = lines[1]
                .last()
                .expect("pushed")
                .1
                .nearest_point(&Vector3::zeros());
            assert!((from_solve.point - centred).norm() < 1e-9);
            // The maximum-likelihood line does not depend on the frame it is solved in.
            let ml_measurement =
                solve_joint_ml(joint, names, &options, &MlOptions::default()).expect("ml solves");
            let ml_centred = ml[j].as_ref().expect("ml solves");
            let origin = Vector3::zeros();
            let at = |e: &axiscal::solver::AxisEstimate| {
                Line::new(e.point, e.direction).nearest_point(&origin)
            };
            ml_apart = ml_apart.max((at(&ml_measurement) - at(ml_centred)).norm());
        }
        for (v, lines) in lines.iter().enumerate() {
            dh[v].push(dh_from_axes(
                lines,
                Some(&true_dh),
                None,
                &[],
                &DhOptions::default(),
            ));
        }
    }
    println!("ml: the two frames' lines at most {ml_apart:.1e} mm apart");
    assert!(ml_apart < 1e-4, "ml lines {ml_apart:e} mm apart");
    for (j, [measurement, centred]) in errors.iter().enumerate() {
        let joint = truth[j].0;
        let rms = |v: &Vec<f64>| rms(v.iter().copied());
        println!(
            "joint {joint}: kabsch RMS position error at the origin {:.2} (measurement frame) vs {:.2} mm (centred), at the markers {:.2} vs {:.2} mm",
            rms(&measurement.0),
            rms(&centred.0),
            rms(&measurement.1),
            rms(&centred.1)
        );
        assert!(
            rms(&centred.1) < rms(&measurement.1),
            "joint {joint}: centred kabsch is better where the axis is observed"
        );
    }
    let [measurement, centred] = [dh_rms(&dh[0], &true_dh), dh_rms(&dh[1], &true_dh)];
    for ((name, m), (_, c)) in measurement.iter().zip(&centred) {
        println!("kabsch {name}: RMS error {m:.2} mm (measurement frame) vs {c:.2} mm (centred)");
    }
}
