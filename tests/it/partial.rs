//! One joint that cannot be solved does not sink the others: the report holds every joint
//! that could be solved and lists the failed ones with every pose's reason.

use axiscal::calibration::{CalibrationOptions, Method, calibrate};
use axiscal::experiment::montecarlo::Scenario;

#[test]
fn a_joint_whose_poses_all_fail_the_polar_test_leaves_the_others() {
    // The paper's method at one sample per pose and 0.3 mm: every pose of a joint can exceed
    // its 1% polar threshold (docs/method.md). Find such a seed, deterministically.
    let scenario = Scenario::paper();
    let options = CalibrationOptions::default();
    let (seed, report) = (1..60)
        .find_map(|seed| {
            let report = calibrate(&scenario.measure(seed), Method::Paper, None, &options)
                .expect("some joint solves");
            (!report.failed_joints.is_empty()).then_some((seed, report))
        })
        .expect("a seed where a joint fails");
    let failed: Vec<u32> = report.failed_joints.iter().map(|f| f.joint).collect();
    let solved: Vec<u32> = report.axes.iter().map(|a| a.joint).collect();
    assert!(!solved.is_empty(), "seed {seed}: the others are reported");
    let mut all: Vec<u32> = failed.iter().chain(&solved).copied().collect();
    all.sort_unstable();
    assert_eq!(
        all,
        [3, 4, 5, 6],
        "seed {seed}: every joint is solved or listed"
    );
    for f in &report.failed_joints {
        assert!(f.reason.contains("no pose could be used"), "{}", f.reason);
        assert_eq!(f.rejected_poses.len(), 6, "every pose has its reason");
        assert!(
            f.rejected_poses
                .iter()
                .all(|r| r.reason.contains("max_polar_error"))
        );
        // A DH row needs both of its axes: none names the failed joint's pair.
        for row in &report.dh {
            assert!(
                row.joint != f.joint && row.joint + 1 != f.joint || row.alpha_deg.is_none(),
                "seed {seed}: row {} uses failed joint {}",
                row.joint,
                f.joint
            );
        }
    }
    // The same data with the limit relaxed solve every joint.
    let relaxed = CalibrationOptions {
        solve: axiscal::solver::SolveOptions {
            max_polar_error: 1.0,
            ..options.solve
        },
        ..options.clone()
    };
    let full = calibrate(&scenario.measure(seed), Method::Paper, None, &relaxed).expect("solves");
    assert!(full.failed_joints.is_empty());
    assert_eq!(full.axes.len(), 4);
}

#[test]
fn no_joint_solved_is_an_error() {
    let scenario = Scenario::paper();
    let options = CalibrationOptions {
        solve: axiscal::solver::SolveOptions {
            max_polar_error: 0.0,
            ..Default::default()
        },
        ..Default::default()
    };
    let e = calibrate(&scenario.measure(1), Method::Paper, None, &options)
        .expect_err("nothing passes a zero threshold");
    assert!(e.to_string().contains("no pose could be used"), "{e}");
}
