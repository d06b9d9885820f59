//! Closed-form checks of every step of the paper's pipeline.

use axiscal::solver::checks::{
    centred, centroid, cloud_singular_values, condition_number, rigidity_check,
};
use axiscal::solver::lsq::ThinQr;
use axiscal::solver::per_pose::{
    axis_point, axis_point_rhs, fit_rotation, least_squares_map, mean_direction,
};
use axiscal::solver::polar::polar_decomposition;
use axiscal::solver::rotation::{axis_angle, vect};
use nalgebra::{DMatrix, DVector, Matrix3, Rotation3, Unit, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_vector(rng: &mut ChaCha8Rng, scale: f64) -> Vector3<f64> {
    Vector3::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    ) * scale
}

/// `count` random points within `scale` of the origin, centred on their centroid.
fn random_centred_cloud(rng: &mut ChaCha8Rng, count: usize, scale: f64) -> Vec<Vector3<f64>> {
    let points: Vec<Vector3<f64>> = (0..count).map(|_| random_vector(rng, scale)).collect();
    centred(&points).1
}

fn random_matrix(rng: &mut ChaCha8Rng) -> Matrix3<f64> {
    Matrix3::from_fn(|_, _| rng.random_range(-1.0..1.0))
}

fn random_rotation(rng: &mut ChaCha8Rng) -> Rotation3<f64> {
    let axis = Unit::new_normalize(random_vector(rng, 1.0));
    Rotation3::from_axis_angle(&axis, rng.random_range(-3.1..3.1))
}

#[test]
fn householder_least_squares_matches_svd() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for m in [3usize, 4, 5, 12, 40] {
        for _ in 0..20 {
            let rows: Vec<Vector3<f64>> = (0..m).map(|_| random_vector(&mut rng, 100.0)).collect();
            let b: Vec<f64> = (0..m).map(|_| rng.random_range(-50.0..50.0)).collect();
            let qr = ThinQr::new(&rows).expect("m >= 3");
            let mut rhs = b.clone();
            let x = qr.solve_in_place(&mut rhs).expect("full rank");
            let a = DMatrix::from_fn(m, 3, |i, j| rows[i][j]);
            // nalgebra's own Householder QR as the reference.
            let decomposition = a.clone().qr();
            let mut qtb = DVector::from_vec(b.clone());
            decomposition.q_tr_mul(&mut qtb);
            let reference = decomposition
                .r()
                .solve_upper_triangular(&qtb.rows(0, 3).into_owned())
                .expect("full rank");
            // And the defining property: the residual is orthogonal to the columns of A.
            let residual = &a * DVector::from_column_slice(x.as_slice()) - DVector::from_vec(b);
            assert!(
                (a.transpose() * residual).amax() < 1e-9,
                "normal equations violated"
            );
            for i in 0..3 {
                assert!(
                    (x[i] - reference[i]).abs() <= 1e-12 * (1.0 + reference[i].abs()),
                    "m={m}: {x} vs {reference}"
                );
            }
        }
    }
}

#[test]
fn householder_needs_three_rows_and_full_rank() {
    assert!(ThinQr::new(&[Vector3::x(), Vector3::y()]).is_none());
    let rank_two = [Vector3::x(), Vector3::y(), Vector3::x() + Vector3::y()];
    let qr = ThinQr::new(&rank_two).expect("three rows");
    assert!(qr.solve_in_place(&mut [1.0, 2.0, 3.0]).is_none());
}

#[test]
fn higham_polar_factor_agrees_with_svd_to_1e14() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let mut worst: f64 = 0.0;
    let mut most_iterations = 0;
    for trial in 0..500 {
        let mut q = random_matrix(&mut rng);
        if trial % 5 == 0 {
            // Near-orthogonal, like the paper's least-squares estimates.
            q = random_rotation(&mut rng).into_inner() + random_matrix(&mut rng) * 1e-3;
        }
        let polar = polar_decomposition(&q).expect("nonsingular");
        let svd = q.svd(true, true);
        let reference = svd.u.expect("u") * svd.v_t.expect("v_t");
        worst = worst.max((polar.orthogonal - reference).abs().max());
        most_iterations = most_iterations.max(polar.iterations);
        // Q = O U with U symmetric positive definite.
        assert!((polar.orthogonal * polar.symmetric - q).abs().max() < 1e-12);
        assert!(polar.symmetric.symmetric_eigenvalues().min() > 0.0);
        assert!(
            (polar.orthogonal.transpose() * polar.orthogonal - Matrix3::identity())
                .abs()
                .max()
                < 1e-14
        );
    }
    assert!(
        worst < 1e-14,
        "largest deviation from the SVD polar factor: {worst:e}"
    );
    assert!(most_iterations <= 10, "{most_iterations} iterations");
}

#[test]
fn higham_converges_fast_on_ill_conditioned_matrices() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    for exponent in [4, 8, 12, 15] {
        let u = random_rotation(&mut rng).into_inner();
        let v = random_rotation(&mut rng).into_inner();
        let s = Matrix3::from_diagonal(&Vector3::new(1.0, 0.5, 10f64.powi(-exponent)));
        let polar = polar_decomposition(&(u * s * v)).expect("nonsingular");
        assert!(
            polar.iterations <= 12,
            "cond 1e{exponent}: {} iterations",
            polar.iterations
        );
        assert!((polar.orthogonal - u * v).abs().max() < 1e-10);
    }
}

#[test]
fn polar_of_a_rotation_is_itself_with_zero_error() {
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let r = random_rotation(&mut rng).into_inner();
    let polar = polar_decomposition(&r).expect("nonsingular");
    assert!((polar.orthogonal - r).abs().max() < 1e-15);
    assert!(polar.max_error() < 1e-15);
    assert!(polar.is_rotation());
    // A reflection is orthogonal too, but not a rotation.
    let mirror = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0)) * r;
    assert!(
        !polar_decomposition(&mirror)
            .expect("nonsingular")
            .is_rotation()
    );
    assert!(polar_decomposition(&Matrix3::zeros()).is_none());
    assert!(polar_decomposition(&Matrix3::from_element(f64::NAN)).is_none());
}

#[test]
fn polar_error_of_a_scaled_rotation_is_the_scale() {
    // Q = 1.02 R: O = R, U = 1.02 I, E = 0.02 I.
    let r = Rotation3::from_euler_angles(0.3, -0.2, 1.1).into_inner();
    let polar = polar_decomposition(&(r * 1.02)).expect("nonsingular");
    assert!((polar.max_error() - 0.02).abs() < 1e-14);
}

#[test]
fn vect_of_a_rotation_is_axis_times_sine() {
    let axis = Vector3::new(1.0, -2.0, 0.5).normalize();
    let phi = 0.7;
    let r = Rotation3::from_axis_angle(&Unit::new_normalize(axis), phi).into_inner();
    assert!((vect(&r) - axis * phi.sin()).norm() < 1e-15);
    assert!((r.trace() - (1.0 + 2.0 * phi.cos())).abs() < 1e-15);
}

#[test]
fn axis_and_angle_are_accurate_from_tiny_angles_to_180_degrees() {
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    let pi = std::f64::consts::PI;
    for phi in [
        1e-9,
        1e-6,
        1e-3,
        0.1,
        1.0,
        pi / 2.0,
        2.0,
        3.0,
        pi - 1e-4,
        pi - 1e-8,
        pi,
    ] {
        for _ in 0..50 {
            let axis = random_vector(&mut rng, 1.0).normalize();
            let r = Rotation3::from_axis_angle(&Unit::new_normalize(axis), phi).into_inner();
            let got = axis_angle(&r).expect("not the identity");
            assert!(
                (got.angle - phi).abs() <= 4e-16 * phi.max(1.0) * 8.0,
                "phi {phi}: angle {}",
                got.angle
            );
            // At exactly 180 degrees +e and -e are the same rotation.
            let error = if phi == pi {
                (got.axis - axis).norm().min((got.axis + axis).norm())
            } else {
                (got.axis - axis).norm()
            };
            assert!(error < 1e-9, "phi {phi}: axis error {error:e}");
        }
    }
    assert!(axis_angle(&Matrix3::identity()).is_none());
}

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
        Err(axiscal::solver::per_pose::RotationFailure::Reflection { .. })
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
    let point = axis_point(&rotations, &corrected, &e).expect("solvable");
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
    let wrong = axis_point(&rotations, &printed, &e).expect("solvable");
    assert!((residual(&printed, &wrong) - expected).abs() < 1e-9);
}

#[test]
fn mean_direction_is_the_normalised_mean() {
    let d = [Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 1.0, 0.0)];
    let e = mean_direction(&d).expect("non-zero");
    assert!((e - Vector3::new(1.0, 1.0, 0.0).normalize()).norm() < 1e-15);
    assert!(mean_direction(&[Vector3::x(), -Vector3::x()]).is_none());
}

#[test]
fn cloud_condition_separates_a_bent_bracket_from_a_flat_plate() {
    let bent: Vec<Vector3<f64>> = axiscal::experiment::paper::bracket()
        .into_iter()
        .map(|(_, p)| p)
        .collect();
    let s = cloud_singular_values(&centred(&bent).1);
    assert!(s[0] >= s[1] && s[1] >= s[2] && s[2] > 0.0);
    assert!(condition_number(&s) < 10.0, "{s:?}");
    // 12 LEDs on a flat 150 x 150 plate, 0.1 mm out of plane.
    let flat: Vec<Vector3<f64>> = (0..12)
        .map(|i| {
            Vector3::new(
                (i % 4) as f64 * 50.0,
                (i / 4) as f64 * 75.0,
                if i % 2 == 0 { 0.1 } else { -0.1 },
            )
        })
        .collect();
    assert!(condition_number(&cloud_singular_values(&centred(&flat).1)) > 100.0);
    // Singular values of a cube's corners (side 2) centred: each sqrt(8).
    let cube: Vec<Vector3<f64>> = (0..8)
        .map(|i| {
            Vector3::new(
                (i & 1) as f64 * 2.0 - 1.0,
                ((i >> 1) & 1) as f64 * 2.0 - 1.0,
                ((i >> 2) & 1) as f64 * 2.0 - 1.0,
            )
        })
        .collect();
    for v in cloud_singular_values(&cube) {
        assert!((v - 8f64.sqrt()).abs() < 1e-12);
    }
}

#[test]
fn rigidity_check_names_the_swapped_markers() {
    let mut rng = ChaCha8Rng::seed_from_u64(20);
    let markers: Vec<Vector3<f64>> = (0..6).map(|_| random_vector(&mut rng, 100.0)).collect();
    let mut poses: Vec<Vec<Option<Vector3<f64>>>> = (0..7)
        .map(|_| {
            let r = random_rotation(&mut rng);
            let t = random_vector(&mut rng, 500.0);
            markers
                .iter()
                .map(|m| Some(r * m + t + random_vector(&mut rng, 0.05)))
                .collect()
        })
        .collect();
    let clean = rigidity_check(&poses, 8.0);
    assert!(clean.violations.is_empty(), "{clean:?}");
    assert!(clean.noise_mm > 0.0 && clean.noise_mm < 0.2);
    poses[4].swap(1, 3);
    poses[2][5] = None;
    let report = rigidity_check(&poses, 8.0);
    assert_eq!(report.violations.len(), 1, "{report:?}");
    assert_eq!(report.violations[0].pose_index, 4);
    assert_eq!(report.violations[0].markers, vec![1, 3]);
}
