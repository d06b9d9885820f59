//! Closed-form checks of the paper's per-pose steps.

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::*;
use crate::solver::checks::centroid;
use crate::solver::test_support::{random_centred_cloud, random_rotation, random_vector};

#[test]
fn noise_free_poses_give_the_exact_rotation() {
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    let reference = random_centred_cloud(&mut rng, 6, 100.0);
    let rotation = random_rotation(&mut rng).into_inner();
    let moved: Vec<Vector3<f64>> = reference.iter().map(|r| rotation * r).collect();
    let qr = ThinQr::new(&reference).expect("six rows");
    let q = least_squares_map(&qr, &moved).expect("full rank");
    assert!((q - rotation).abs().max() < 1e-13);
    let fit = fit_rotation(&qr, &reference, &moved).expect("a rotation");
    assert!((fit.rotation - rotation).abs().max() < 1e-13);
    assert!(fit.polar_error.is_some_and(|e| e < 1e-13));
    assert!(fit.rms_residual < 1e-12);
}

#[test]
fn least_squares_map_is_affine_and_polar_removes_the_stretch() {
    // Q~ is the best linear map, not a rotation: a stretched cloud gives the stretch back in E.
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let reference = random_centred_cloud(&mut rng, 8, 80.0);
    let rotation = random_rotation(&mut rng).into_inner();
    let stretch = Matrix3::from_diagonal(&Vector3::new(1.005, 1.0, 1.0));
    let moved: Vec<Vector3<f64>> = reference.iter().map(|r| rotation * stretch * r).collect();
    let qr = ThinQr::new(&reference).expect("rows");
    let fit = fit_rotation(&qr, &reference, &moved).expect("a rotation");
    assert!((fit.rotation - rotation).abs().max() < 1e-12);
    assert!((fit.polar_error.expect("paper fit") - 0.005).abs() < 1e-12);
}

#[test]
fn a_mirrored_cloud_is_a_reflection_not_a_rotation() {
    let mut rng = ChaCha8Rng::seed_from_u64(18);
    let reference = random_centred_cloud(&mut rng, 6, 100.0);
    let moved: Vec<Vector3<f64>> = reference
        .iter()
        .map(|r| Vector3::new(r.x, r.y, -r.z))
        .collect();
    let qr = ThinQr::new(&reference).expect("rows");
    assert!(matches!(
        fit_rotation(&qr, &reference, &moved),
        Err(RotationFailure::Reflection { .. })
    ));
}

/// A screw motion about a known axis: x' = O (x - s0) + s0 + d e.
fn screw(
    points: &[Vector3<f64>],
    s0: &Vector3<f64>,
    e: &Vector3<f64>,
    angle: f64,
    shift: f64,
) -> (Matrix3<f64>, Vec<Vector3<f64>>) {
    let o = Rotation3::from_axis_angle(&Unit::new_normalize(*e), angle).into_inner();
    let moved = points
        .iter()
        .map(|p| o * (p - s0) + s0 + e * shift)
        .collect();
    (o, moved)
}

#[test]
fn corrected_eq_10b_recovers_the_axis_point_under_axial_shift() {
    let mut rng = ChaCha8Rng::seed_from_u64(19);
    let e = Vector3::new(0.3, -0.4, 0.8).normalize();
    let on_axis = Vector3::new(400.0, -120.0, 900.0);
    // The point of the axis nearest the origin.
    let s0 = on_axis - e * on_axis.dot(&e);
    let points: Vec<Vector3<f64>> = (0..5)
        .map(|_| on_axis + random_vector(&mut rng, 150.0))
        .collect();
    let c = centroid(&points);
    let mut rotations = Vec::new();
    let mut corrected = Vec::new();
    let mut printed = Vec::new();
    for k in 1..=6 {
        let shift = 2.5 * k as f64; // mm of axial play
        let (o, moved) = screw(&points, &s0, &e, (10.0 * k as f64).to_radians(), shift);
        let c_prime = centroid(&moved);
        rotations.push(o);
        corrected.push(axis_point_rhs(&o, &c, &c_prime, &e));
        // eq. 10b as printed: [(c - c')^T e] e, the opposite sign.
        printed.push(o * c - c_prime + e * (c - c_prime).dot(&e));
        // Corrected: (O - I) s0 = b_k holds exactly.
        let residual = (o - Matrix3::identity()) * s0 - corrected.last().expect("pushed");
        assert!(residual.norm() < 1e-10, "pose {k}: residual {residual}");
        // Printed: inconsistent by 2|d|.
        let residual = (o - Matrix3::identity()) * s0 - printed.last().expect("pushed");
        assert!((residual.norm() - 2.0 * shift).abs() < 1e-9);
    }
    let point = axis_point(&rotations, &corrected, &e, &Vector3::zeros()).expect("solvable");
    assert!((point - s0).norm() < 1e-9, "corrected: {point} vs {s0}");
    // The stacked system's residual: zero with the corrected sign, 2 |d_k| per pose as printed
    // (the error lies along e, outside the range of O - I, so it corrupts the residual, which is
    // what a user reads to judge the fit, while the exact-axis point survives).
    let residual = |rhs: &[Vector3<f64>], s: &Vector3<f64>| -> f64 {
        rotations
            .iter()
            .zip(rhs)
            .map(|(o, b)| ((o - Matrix3::identity()) * s - b).norm_squared())
            .sum::<f64>()
            .sqrt()
    };
    assert!(residual(&corrected, &point) < 1e-9);
    let expected: f64 = (1..=6)
        .map(|k| (5.0 * k as f64).powi(2))
        .sum::<f64>()
        .sqrt();
    let wrong = axis_point(&rotations, &printed, &e, &Vector3::zeros()).expect("solvable");
    assert!((residual(&printed, &wrong) - expected).abs() < 1e-9);
}

#[test]
fn mean_direction_is_the_normalised_mean() {
    let d = [Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 1.0, 0.0)];
    let e = mean_direction(&d).expect("non-zero");
    assert!((e - Vector3::new(1.0, 1.0, 0.0).normalize()).norm() < 1e-15);
    assert!(mean_direction(&[Vector3::x(), -Vector3::x()]).is_none());
}
