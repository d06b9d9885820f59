//! Property tests: noise-free data give the truth to ~1e-9, whatever the axis, cloud and angles.

use axiscal::geometry::Line;
use axiscal::io::measurements::{JointMeasurements, MarkerObservation, Pose};
use axiscal::robot::Chain;
use axiscal::robot::dh::{DhLink, DhOptions, DhRow, DhTable, dh_from_axes};
use axiscal::solver::RotationEstimator;
use axiscal::solver::SolveOptions;
use axiscal::solver::checks::{centroid, cloud_singular_values, condition_number};
use axiscal::solver::per_pose::solve_joint_per_pose;
use nalgebra::{Isometry3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};
use proptest::prelude::*;

fn unit_vector() -> impl Strategy<Value = Vector3<f64>> {
    (-1.0..1.0f64, 0.0..std::f64::consts::TAU).prop_map(|(z, t)| {
        let r = (1.0 - z * z).sqrt();
        Vector3::new(r * t.cos(), r * t.sin(), z)
    })
}

fn vector(scale: f64) -> impl Strategy<Value = Vector3<f64>> {
    (-scale..scale, -scale..scale, -scale..scale).prop_map(|(x, y, z)| Vector3::new(x, y, z))
}

/// Signed angle in degrees with magnitude in [3, 175].
fn step_angle() -> impl Strategy<Value = f64> {
    (3.0..175.0f64, any::<bool>()).prop_map(|(a, negative)| if negative { -a } else { a })
}

fn observation(position: Vector3<f64>) -> Option<MarkerObservation> {
    Some(MarkerObservation {
        position,
        samples: 1,
        effective_samples: 1.0,
        spread_mm: 0.0,
        sample_covariance_mm2: nalgebra::Matrix3::zeros(),
        covariance_dof: 0.0,
    })
}

/// The poses of one joint turning about `axis` by `angles_deg` from the reference markers.
fn joint_data(axis: &Line, markers: &[Vector3<f64>], angles_deg: &[f64]) -> JointMeasurements {
    let pose = |number: u32, angle: f64| {
        let r =
            Rotation3::from_axis_angle(&Unit::new_normalize(axis.direction), angle.to_radians());
        Pose {
            pose: number,
            commanded_deg: Some(angle),
            markers: markers
                .iter()
                .map(|p| observation(r * (p - axis.point) + axis.point))
                .collect(),
            missing_samples: 0,
            first_line: 0,
        }
    };
    let mut poses = vec![pose(0, 0.0)];
    poses.extend(
        angles_deg
            .iter()
            .enumerate()
            .map(|(k, &a)| pose(k as u32 + 1, a)),
    );
    JointMeasurements { joint: 1, poses }
}

fn well_conditioned(markers: &[Vector3<f64>]) -> bool {
    let c = centroid(markers);
    let centred: Vec<Vector3<f64>> = markers.iter().map(|p| p - c).collect();
    condition_number(&cloud_singular_values(&centred)) < 15.0
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn noise_free_poses_give_the_true_axis(
        direction in unit_vector(),
        on_axis in vector(1000.0),
        cloud_centre in vector(300.0),
        markers in prop::collection::vec(vector(120.0), 4..13),
        angles in prop::collection::vec(step_angle(), 1..9),
    ) {
        let markers: Vec<Vector3<f64>> = markers.iter().map(|m| m + cloud_centre + on_axis).collect();
        prop_assume!(well_conditioned(&markers));
        let axis = Line::new(on_axis, direction);
        let names: Vec<String> = (0..markers.len()).map(|i| format!("M{i}")).collect();
        let data = joint_data(&axis, &markers, &angles);
        let estimate = solve_joint_per_pose(&data, &names, RotationEstimator::LeastSquaresPolar, &SolveOptions::default(), &Vector3::zeros())
            .expect("noise-free data solve");
        prop_assert!(estimate.rejected.is_empty(), "{:?}", estimate.rejected);
        let direction_error = (estimate.direction - axis.direction).norm();
        prop_assert!(direction_error < 1e-9, "direction error {direction_error:e}");
        let truth = axis.nearest_point(&Vector3::zeros());
        let point_error = (estimate.point - truth).norm();
        prop_assert!(point_error < 1e-9, "point error {point_error:e} mm");
        for (fit, angle) in estimate.poses.iter().zip(&angles) {
            prop_assert!((fit.angle_deg - angle).abs() < 1e-9, "angle {} vs {angle}", fit.angle_deg);
            prop_assert!(fit.polar_error.is_some_and(|e| e < 1e-9));
            prop_assert!(fit.rms_residual_mm < 1e-9);
        }
    }

    #[test]
    fn dh_extraction_recovers_a_random_robot(
        links in prop::collection::vec(
            (5.0..500.0f64, -500.0..500.0f64, step_angle(), -180.0..180.0f64),
            3..8,
        ),
        q in prop::collection::vec(-180.0..180.0f64, 8),
        base_axis in unit_vector(),
        base_angle in -3.0..3.0f64,
        base_shift in vector(2000.0),
    ) {
        let table = DhTable {
            links: links
                .iter()
                .map(|&(a_mm, b_mm, alpha_deg, theta_offset_deg)| DhLink { a_mm, b_mm, alpha_deg, theta_offset_deg })
                .collect(),
        };
        let base = Isometry3::from_parts(
            Translation3::from(base_shift),
            UnitQuaternion::from_axis_angle(&Unit::new_normalize(base_axis), base_angle),
        );
        let axes: Vec<(u32, Line)> = Chain::from_dh(&table)
            .axes(&q)
            .into_iter()
            .map(|(j, l)| (j, l.transformed(&base)))
            .collect();
        let rows = dh_from_axes(&axes, None, None, &[], &DhOptions::default());
        let n = table.links.len();
        // Rows 1..n-1 have a next axis; the last joint has none.
        prop_assert_eq!(rows.len(), n - 1);
        for (row, link) in rows.iter().zip(&table.links) {
            let a = row.a_mm.expect("a defined");
            let alpha = row.alpha_deg.expect("alpha defined");
            prop_assert!((a - link.a_mm).abs() < 1e-9, "joint {}: a {a} vs {}", row.joint, link.a_mm);
            prop_assert!((alpha - link.alpha_deg).abs() < 1e-9, "joint {}: alpha {alpha} vs {}", row.joint, link.alpha_deg);
            prop_assert!(row.beta_deg.is_none());
            if row.joint == 1 {
                prop_assert!(row.b_mm.is_none(), "b_1 needs axis 0");
            } else {
                let b = row.b_mm.expect("b defined between two measured neighbours");
                prop_assert!((b - link.b_mm).abs() < 1e-9 * (1.0 + link.b_mm.abs()), "joint {}: b {b} vs {}", row.joint, link.b_mm);
            }
        }
    }
}

#[test]
fn intersecting_axes_take_the_sign_of_alpha_from_the_nominal() {
    // a = 0 at joint 2: X is +-(z2 x z3); only the nominal can say which.
    for alpha in [-120.0f64, -60.0, 60.0, 120.0] {
        let table = DhTable {
            links: vec![
                DhLink {
                    a_mm: 100.0,
                    b_mm: 50.0,
                    alpha_deg: 90.0,
                    theta_offset_deg: 0.0,
                },
                DhLink {
                    a_mm: 0.0,
                    b_mm: 300.0,
                    alpha_deg: alpha,
                    theta_offset_deg: 20.0,
                },
                DhLink {
                    a_mm: 0.0,
                    b_mm: 0.0,
                    alpha_deg: 0.0,
                    theta_offset_deg: 0.0,
                },
            ],
        };
        let axes = Chain::from_dh(&table).axes(&[10.0, -30.0, 0.0]);
        let nominal = vec![DhRow {
            joint: 2,
            a_mm: Some(0.0),
            b_mm: None,
            alpha_deg: Some(alpha.signum() * 90.0),
            beta_deg: None,
            theta_deg: None,
            a_signed_mm: Some(0.0),
            notes: Vec::new(),
        }];
        let rows = dh_from_axes(&axes, Some(&nominal), None, &[], &DhOptions::default());
        let row = &rows[1];
        assert!(
            (row.alpha_deg.expect("alpha") - alpha).abs() < 1e-9,
            "{row:?}"
        );
        assert!(row.a_mm.expect("a") < 1e-9);
        assert!((row.b_mm.expect("b") - 300.0).abs() < 1e-9);
        assert!(row.notes[0].contains("nominal"), "{:?}", row.notes);
        // Without a nominal, alpha is taken in (0, 180).
        let rows = dh_from_axes(&axes, None, None, &[], &DhOptions::default());
        assert!((rows[1].alpha_deg.expect("alpha") - alpha.abs()).abs() < 1e-9);
    }
}

#[test]
fn parallel_neighbours_have_no_b_but_hayati_beta() {
    // Axes 2 and 3 parallel 670 mm apart, as on the AID 810; then a Hayati tilt.
    for (alpha_deg, beta_deg) in [(0.0f64, 0.0f64), (0.2, 0.0), (0.0, 0.3), (-0.4, 0.25)] {
        let z1 = Line::new(Vector3::new(0.0, 0.0, 0.0), Vector3::z());
        let o2 = Vector3::new(0.0, 0.0, 785.0);
        let z2_dir = -Vector3::y();
        let z2 = Line::new(o2, z2_dir);
        // Frame 2: X2 = +x, Z2 = -y, Y2 = Z2 x X2 = +z. Axis 3 from Tx(670) Rx(alpha) Ry(beta).
        let (x2, y2) = (Vector3::x(), z2_dir.cross(&Vector3::x()));
        let (alpha, beta) = (alpha_deg.to_radians(), beta_deg.to_radians());
        let local = Vector3::new(
            beta.sin(),
            -alpha.sin() * beta.cos(),
            alpha.cos() * beta.cos(),
        );
        let z3_dir = x2 * local.x + y2 * local.y + z2_dir * local.z;
        let z3 = Line::new(o2 + x2 * 670.0 + z3_dir * 40.0, z3_dir);
        let rows = dh_from_axes(
            &[(1, z1), (2, z2), (3, z3)],
            None,
            None,
            &[],
            &DhOptions::default(),
        );
        let row = &rows[1];
        assert_eq!(row.joint, 2);
        assert!(row.b_mm.is_none(), "b undefined for parallel neighbours");
        assert!((row.a_mm.expect("a") - 670.0).abs() < 1e-9, "{row:?}");
        assert!(
            (row.alpha_deg.expect("alpha") - alpha_deg).abs() < 1e-9,
            "{row:?}"
        );
        assert!(
            (row.beta_deg.expect("beta") - beta_deg).abs() < 1e-9,
            "{row:?}"
        );
        assert!(row.notes.iter().any(|n| n.contains("Hayati")));
    }
}

#[test]
fn noise_free_simulation_recovers_the_papers_table_2() {
    use axiscal::experiment::montecarlo::Scenario;
    use axiscal::experiment::simulate::{Noise, simulate, to_csv};
    let scenario = Scenario {
        noise: Noise {
            sigma_mm: 0.0,
            samples: 1,
        },
        ..Scenario::paper()
    };
    let rows = simulate(
        &scenario.robot,
        &scenario.base_to_measurement,
        &scenario.markers,
        &scenario.protocol,
        &scenario.noise,
        &scenario.disturbances,
        7,
    );
    let names: Vec<String> = scenario.markers.iter().map(|(n, _)| n.clone()).collect();
    let csv = to_csv(&rows, &names, "noise-free", None);
    let data = axiscal::io::measurements::parse_measurements(
        csv.as_bytes(),
        std::path::Path::new("sim.csv"),
    )
    .expect("simulated data parse");
    let report = axiscal::calibration::calibrate(
        &data,
        axiscal::calibration::Method::Paper,
        None,
        &Default::default(),
    )
    .expect("noise-free data solve");
    let row = |j: u32| {
        report
            .dh
            .iter()
            .find(|r| r.joint == j)
            .expect("row present")
    };
    let close = |got: Option<f64>, want: f64| (got.expect("defined") - want).abs() < 1e-9;
    assert!(close(row(3).alpha_deg, 89.6));
    assert!(
        row(3).b_mm.is_none(),
        "b3 needs axis 2, which was not measured"
    );
    assert!(close(row(4).a_mm, 5.9) && close(row(4).b_mm, 962.1) && close(row(4).alpha_deg, 93.7));
    assert!(close(row(5).a_mm, 9.3) && close(row(5).b_mm, 97.3) && close(row(5).alpha_deg, 93.2));
    let truth = scenario.true_axes();
    for axis in &report.axes {
        let (_, line) = truth
            .iter()
            .find(|(j, _)| *j == axis.joint)
            .expect("true axis");
        let d = Vector3::from(axis.direction);
        assert!((d - line.direction).norm() < 1e-9, "joint {}", axis.joint);
        let p = Vector3::from(axis.point);
        assert!((p - line.nearest_point(&Vector3::zeros())).norm() < 1e-9);
    }
}

#[test]
fn without_commanded_angles_the_first_pose_orients_the_axis() {
    let axis = Line::new(
        Vector3::new(100.0, -50.0, 300.0),
        Vector3::new(0.2, 0.9, -0.3),
    );
    let markers: Vec<Vector3<f64>> = [
        [0.0, 0.0, 0.0],
        [150.0, 0.0, 0.0],
        [0.0, 120.0, 0.0],
        [0.0, 0.0, 90.0],
        [60.0, 60.0, 60.0],
    ]
    .iter()
    .map(|p| Vector3::from(*p) + Vector3::new(200.0, 0.0, 0.0))
    .collect();
    let names: Vec<String> = (0..5).map(|i| format!("M{i}")).collect();
    for (angles, flipped) in [
        (vec![10.0, -20.0, 35.0], false),
        (vec![-10.0, -20.0, 5.0], true),
    ] {
        let mut data = joint_data(&axis, &markers, &angles);
        for pose in &mut data.poses {
            pose.commanded_deg = None;
        }
        let estimate = solve_joint_per_pose(
            &data,
            &names,
            RotationEstimator::LeastSquaresPolar,
            &SolveOptions::default(),
            &Vector3::zeros(),
        )
        .expect("solves");
        let sign = if flipped { -1.0 } else { 1.0 };
        assert!((estimate.direction - axis.direction * sign).norm() < 1e-9);
        for (fit, angle) in estimate.poses.iter().zip(&angles) {
            assert!(
                (fit.angle_deg - angle * sign).abs() < 1e-9,
                "{} vs {angle}",
                fit.angle_deg
            );
            assert_eq!(fit.commanded_deg, None);
        }
    }
}
