//! Inputs that used to be accepted silently or answered wrongly: joint sweeps past half a
//! turn, and the estimators' orientation of the axis by the commanded angles.

use crate::common;

use axiscal::experiment::montecarlo::{Scenario, axis_errors};
use axiscal::experiment::paper;
use axiscal::experiment::simulate::{Noise, Protocol};
use axiscal::solver::{AxisEstimate, Estimator, MlOptions, RotationEstimator, SolveOptions, solve};
#[cfg(feature = "cli")]
use common::axiscal;
use common::markers;

/// A laser tracker's three reflectors on the flange, mm.
const TRACKER_BRACKET: [[f64; 3]; 3] =
    [[80.0, 0.0, 40.0], [-40.0, 70.0, 45.0], [-40.0, -70.0, 50.0]];

/// The wrist joint 6 of the paper's robot swept from `home_deg` in `steps` steps of `step_deg`.
fn wrist_sweep(
    home_deg: f64,
    steps: usize,
    step_deg: f64,
    bracket: &[[f64; 3]],
    sigma_mm: f64,
) -> Scenario {
    let mut home = paper::HOME_DEG.to_vec();
    home[5] = home_deg;
    Scenario {
        markers: if bracket.is_empty() {
            paper::bracket()
        } else {
            markers(bracket)
        },
        protocol: Protocol {
            joints: vec![6],
            home_deg: home,
            steps,
            step_deg,
        },
        noise: Noise {
            sigma_mm,
            samples: 50,
        },
        ..Scenario::paper()
    }
}

fn estimators() -> [(&'static str, Estimator); 2] {
    [
        ("ml", Estimator::MaximumLikelihood(MlOptions::default())),
        ("kabsch", Estimator::PerPose(RotationEstimator::Kabsch)),
    ]
}

fn solved(scenario: &Scenario, estimator: Estimator, seed: u64) -> AxisEstimate {
    let mut axes = solve(&scenario.measure(seed), estimator, &SolveOptions::default())
        .expect("the sweep solves");
    assert_eq!(axes.len(), 1);
    axes.remove(0)
}

/// The two sweeps of 144 deg steps (relative to the reference: 0, 144, ..., 720) and one of
/// 100 deg steps, each with the T-bracket and with three reflectors.
fn sweeps(sigma_mm: f64) -> Vec<(String, Scenario)> {
    let mut all = Vec::new();
    for (bracket, name) in [
        (&[][..], "T-bracket"),
        (&TRACKER_BRACKET[..], "3 reflectors"),
    ] {
        for (home, steps, step) in [(0.0, 5, 144.0), (-360.0, 5, 144.0), (0.0, 3, 100.0)] {
            all.push((
                format!("{name}, from {home} deg in {steps} steps of {step} deg"),
                wrist_sweep(home, steps, step, bracket, sigma_mm),
            ));
        }
    }
    all
}

#[test]
fn noise_free_sweeps_past_half_a_turn_give_the_true_axis_with_its_sign() {
    for (name, scenario) in sweeps(0.0) {
        let truth = scenario.true_axes();
        for (method, estimator) in estimators() {
            let axis = solved(&scenario, estimator, 1);
            let error = axis_errors(std::slice::from_ref(&axis), &truth)[0];
            assert!(
                error.direction_deg < 1e-7 && error.point_mm < 1e-6,
                "{method}, {name}: direction off by {:e} deg, point by {:e} mm",
                error.direction_deg,
                error.point_mm
            );
            assert!(
                axis.direction.dot(&truth[0].1.direction) > 0.0,
                "{method}, {name}: reversed"
            );
            for pose in &axis.poses {
                let commanded = pose.commanded_deg.expect("the simulator writes angles");
                assert!(
                    (pose.angle_deg - commanded).abs() < 1e-6,
                    "{method}, {name}: pose {} measured {} deg for {commanded} commanded",
                    pose.pose,
                    pose.angle_deg
                );
            }
            if scenario.protocol.step_deg == 144.0 {
                // Pose 5 is 720 deg from the reference.
                let whole = axis
                    .rejected
                    .iter()
                    .find(|r| r.pose == 5)
                    .expect("pose 5 is refused");
                assert!(
                    whole.reason.contains(
                        "carries no axis information (a whole number of turns from the reference)"
                    ),
                    "{method}, {name}: {}",
                    whole.reason
                );
                assert_eq!(axis.poses.len(), 4, "{method}, {name}");
            }
        }
    }
}

#[test]
fn noisy_sweeps_past_half_a_turn_stay_within_their_sigma() {
    for (name, scenario) in sweeps(0.3) {
        let truth = scenario.true_axes();
        for (method, estimator) in estimators() {
            for seed in 1..=3 {
                let axis = solved(&scenario, estimator, seed);
                let error = axis_errors(std::slice::from_ref(&axis), &truth)[0];
                let direction_std = error.direction_std_deg.expect("a sigma");
                let point_std = error.point_std_mm.expect("a sigma");
                assert!(
                    axis.direction.dot(&truth[0].1.direction) > 0.0,
                    "{method}, {name}: reversed"
                );
                // The direction error has two components (chi with 2 dof): 4 sigma is
                // exceeded in 3 of 10,000 trials.
                assert!(
                    error.direction_deg < 4.0 * direction_std,
                    "{method}, {name}, seed {seed}: direction off by {} deg, sigma {direction_std}",
                    error.direction_deg
                );
                assert!(
                    error.point_mm < 4.0 * point_std,
                    "{method}, {name}, seed {seed}: point off by {} mm, sigma {point_std}",
                    error.point_mm
                );
                assert!(
                    direction_std < 1.0,
                    "{method}, {name}: sigma {direction_std} deg"
                );
            }
        }
    }
}

#[test]
fn the_paper_method_refuses_three_reflectors_clearly() {
    let scenario = wrist_sweep(0.0, 6, 10.0, &TRACKER_BRACKET, 0.0);
    let error = solve(
        &scenario.measure(1),
        Estimator::PerPose(RotationEstimator::LeastSquaresPolar),
        &SolveOptions::default(),
    )
    .expect_err("three markers are too few for least squares");
    let text = error.to_string();
    assert!(
        text.contains("only 3 marker(s)") && text.contains("at least 4 markers not in one plane"),
        "{text}"
    );
    assert!(
        text.contains("kabsch"),
        "the hint names the methods that take 3: {text}"
    );
}

#[cfg(feature = "cli")]
fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[cfg(feature = "cli")]
const MODEL: &str = "models/motoman_aid810.urdf";
#[cfg(feature = "cli")]
const JOINT_NAMES: &str = "joint_1, joint_2, joint_3, joint_4, joint_5, joint_6";

#[cfg(feature = "cli")]
#[test]
fn a_home_configuration_of_the_wrong_length_is_refused_with_the_models_joints() {
    let csv = common::bundled_csv();
    let csv = csv.to_str().expect("utf-8");
    for home in ["0,0", "0,0,0,0,30,0,0,0,0,0"] {
        let given = home.split(',').count();
        for command in [
            vec!["solve", csv, "--model", MODEL, "--home-deg", home],
            vec!["plan", "--model", MODEL, "--home-deg", home],
            vec!["simulate", "-o", "unused.csv", "--home-deg", home],
        ] {
            let out = axiscal(&command);
            let text = stderr(&out);
            assert_eq!(out.status.code(), Some(1), "{command:?}: {text}");
            assert!(
                text.contains(&format!("{given} joint angles for a model with 6 joints"))
                    && text.contains(JOINT_NAMES)
                    && text.contains("--home-deg"),
                "{command:?}: {text}"
            );
        }
    }
    assert!(
        !std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("unused.csv")
            .exists()
    );
    // Without a model, one angle per joint up to the last measured one (6).
    let out = axiscal(&["solve", csv, "--home-deg", "0,0,0,0"]);
    let text = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(
        text.contains("4 joint angles, but joint 6 was measured"),
        "{text}"
    );
}

#[cfg(feature = "cli")]
#[test]
fn measured_joints_the_model_lacks_are_refused_by_name() {
    let dir = tempfile::tempdir().expect("temp dir");
    let bundled = std::fs::read_to_string(common::bundled_csv()).expect("bundled data");
    let renumbered: String = bundled
        .lines()
        .map(|line| match line.strip_prefix("6,") {
            Some(rest) => format!("7,{rest}\n"),
            None => format!("{line}\n"),
        })
        .collect();
    let csv = dir.path().join("seven.csv");
    std::fs::write(&csv, renumbered).expect("written");
    let out = axiscal(&["solve", csv.to_str().expect("utf-8"), "--model", MODEL]);
    let text = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(
        text.contains("joint(s) 7 that models/motoman_aid810.urdf does not have")
            && text.contains("1 joint_1, 2 joint_2, 3 joint_3, 4 joint_4, 5 joint_5, 6 joint_6"),
        "{text}"
    );
    // Without a model nothing is compared, and joint 7 is solved.
    let out = axiscal(&["solve", csv.to_str().expect("utf-8")]);
    assert!(out.status.success(), "{}", stderr(&out));
}

#[test]
fn a_urdf_joint_whose_parent_link_is_missing_is_named_with_the_link() {
    let urdf = r#"<robot name="r">
      <link name="base"/><link name="l1"/><link name="l2"/>
      <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
        <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
      <joint name="j2" type="revolute"><parent link="l_missing"/><child link="l2"/><axis xyz="0 0 1"/>
        <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
    </robot>"#;
    let error = axiscal::robot::parse_urdf(urdf, std::path::Path::new("r.urdf"))
        .expect_err("a joint hangs from nothing");
    let text = error.to_string();
    assert!(
        text.contains("joint 'j2'") && text.contains("'l_missing'"),
        "{text}"
    );
}

#[cfg(feature = "cli")]
#[test]
fn one_path_for_the_report_and_the_urdf_is_refused_even_with_force() {
    let dir = tempfile::tempdir().expect("temp dir");
    let both = dir.path().join("both.out");
    let both = both.to_str().expect("utf-8");
    let csv = common::bundled_csv();
    let out = axiscal(&[
        "solve",
        csv.to_str().expect("utf-8"),
        "--model",
        MODEL,
        "-o",
        both,
        "--export-urdf",
        both,
        "--force",
    ]);
    let text = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(
        text.contains("is named for two outputs of this run"),
        "{text}"
    );
    assert!(!std::path::Path::new(both).exists(), "nothing is written");
}

fn measurement_error(bytes: &[u8]) -> axiscal::io::InputError {
    axiscal::io::measurements::parse_measurements(bytes, std::path::Path::new("m.csv"))
        .expect_err("the input is bad")
}

#[test]
fn line_numbers_are_those_an_editor_shows() {
    // A bad field on line 5 after CRLF line ends, a comment and a blank line.
    let crlf = b"# a comment\r\njoint,pose,marker,x,y,z\r\n\r\n1,0,A,0,0,0\r\n1,0,B,1,0,zz\r\n";
    let error = measurement_error(crlf);
    assert_eq!(
        (error.line, error.column.as_deref()),
        (Some(5), Some("z")),
        "{error}"
    );
    let lf = b"joint,pose,marker,x,y,z\n# a comment\n1,0,A,0,0,0\n1,0,B,1,0,zz\n";
    assert_eq!(measurement_error(lf).line, Some(4));
    // A tab-separated file: its header is on line 4.
    let tabs = b"# exported\n# by hand\n\njoint\tpose\tmarker\tx\ty\tz\n1\t0\tA\t0\t0\t0\n";
    let error = measurement_error(tabs);
    assert_eq!(error.line, Some(4), "{error}");
    // The validation file follows the same rules.
    let validation = b"# v\r\n\r\npose,marker,x,y,z,q1_deg\r\n0,A,1,2,zz,0\r\n";
    let error =
        axiscal::io::measurements::parse_validation(validation, std::path::Path::new("v.csv"))
            .expect_err("bad");
    assert_eq!(error.line, Some(4), "{error}");
}

#[test]
fn a_line_longer_than_the_limit_is_refused_at_its_number() {
    let mut bytes = b"joint,pose,marker,x,y,z\n1,0,A,0,0,0\n1,0,".to_vec();
    bytes.extend(std::iter::repeat_n(
        b'x',
        axiscal::io::lines::MAX_LINE_BYTES + 1,
    ));
    bytes.extend(b",0,0,0\n");
    let error = measurement_error(&bytes);
    assert_eq!(error.line, Some(3), "{error}");
    assert!(error.message.contains("MAX_LINE_BYTES"), "{error}");
}

#[cfg(feature = "cli")]
#[test]
fn solve_refuses_a_file_larger_than_the_limit_before_reading_it() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("huge.csv");
    // Sparse: no disk is used, and nothing is read.
    std::fs::File::create(&path)
        .and_then(|f| f.set_len(axiscal::io::lines::MAX_FILE_BYTES + 1))
        .expect("sized");
    let started = std::time::Instant::now();
    let out = axiscal(&["solve", path.to_str().expect("utf-8")]);
    let text = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(
        text.contains("more than the limit of 1073741824 bytes"),
        "{text}"
    );
    assert!(started.elapsed().as_secs() < 10, "refused without reading");
}
