//! `validate` on simulated data with a known truth: the nominal model's error is what the
//! truth implies (computed here from the simulated robot, independently of the library's
//! prediction), and the calibrated model's error is what its covariances promise.

use crate::common;

use std::path::Path;

use axiscal::calibration::accuracy::{Validation, validate};
use axiscal::calibration::{CalibrationOptions, Method, calibrate, calibrated_urdf};
use axiscal::experiment::paper;
use axiscal::experiment::simulate::{
    Disturbances, MountedRobot, Noise, Protocol, measurements_from_rows, perturb, simulate,
};
use axiscal::experiment::validation_poses::{ValidationPlan, simulate_validation, validation_csv};
use axiscal::io::measurements::parse_validation;
use axiscal::robot::{Chain, RobotModel, XacroInputs, aid810, load_model_or_bundled, parse_urdf};
#[cfg(feature = "cli")]
use common::axiscal;
use nalgebra::{Point3, Vector3};

/// One simulated calibration and validation of `robot` against the bundled nominal model.
struct Run {
    validation: Validation,
    /// The nominal model's RMS error computed from the truth.
    nominal_rms_from_truth: f64,
}

fn run(robot: &MountedRobot, protocol: &Protocol, samples: usize, seed: u64) -> Run {
    let model = load_model_or_bundled(None, &XacroInputs::default()).expect("the bundled model");
    let base_to_measurement = paper::base_to_measurement();
    let markers = paper::bracket();
    let noise = Noise {
        sigma_mm: paper::SIGMA_MM,
        samples,
    };
    let rows = simulate(
        robot,
        &base_to_measurement,
        &markers,
        protocol,
        &noise,
        &Disturbances::default(),
        seed,
    );
    let measurements = measurements_from_rows(&rows, &markers);
    let report = calibrate(
        &measurements,
        Method::Ml,
        Some(&model),
        &CalibrationOptions::default(),
    )
    .expect("solves");
    let plan = ValidationPlan {
        joints: protocol.joints.clone(),
        home_deg: protocol.home_deg.clone(),
        limits_deg: model.limits_deg(),
        count: 30,
        repeats: 1,
        gain_error: 0.0,
    };
    let validation_rows = simulate_validation(
        robot,
        &base_to_measurement,
        &markers,
        &plan,
        &noise,
        None,
        seed,
    );
    let names: Vec<String> = markers.iter().map(|(n, _)| n.clone()).collect();
    let csv = validation_csv(&validation_rows, &names, "test", 6);
    let data = parse_validation(csv.as_bytes(), Path::new("validation.csv")).expect("reads");
    let validation = validate(&report, &model, &data, "report.json").expect("validates");

    // The nominal prediction from the truth: the bundled URDF's flange placed by the fitted
    // base, carrying each marker where the true robot has it at home.
    let fitted = report
        .nominal
        .as_ref()
        .and_then(|n| n.measurement_from_base_isometry())
        .expect("a base fit");
    let flange = |q: &[f64]| fitted * model.chain.link_pose("tool0", q).expect("tool0");
    let true_position = |q: &[f64], local: &Vector3<f64>| {
        (base_to_measurement
            * robot.chain.link_pose(&robot.mount, q).expect("mount")
            * Point3::from(*local))
        .coords
    };
    let mut sum = 0.0;
    for m in &validation.markers {
        let q = &data.poses[m.pose as usize].q_deg;
        let local = &markers
            .iter()
            .find(|(n, _)| *n == m.marker)
            .expect("a marker")
            .1;
        let at_home = true_position(&protocol.home_deg, local);
        let nominal = flange(q) * (flange(&protocol.home_deg).inverse() * Point3::from(at_home));
        sum += (nominal.coords - Vector3::from(m.measured)).norm_squared();
    }
    Run {
        nominal_rms_from_truth: (sum / validation.markers.len() as f64).sqrt(),
        validation,
    }
}

/// Checks one robot over `seeds` (the paper's 50 samples a pose): the nominal RMS against the
/// truth's, and the calibrated RMS against its expectation pooled over the seeds (within
/// 1.5 x either way). One seed's ratio is one draw of the axes' errors, so it varies more:
/// it is held to 2.5 x.
fn check(name: &str, robot: &MountedRobot, protocol: &Protocol, seeds: std::ops::Range<u64>) {
    let (mut observed, mut expected) = (0.0, 0.0);
    let n = seeds.clone().count() as f64;
    for seed in seeds {
        let Run {
            validation: v,
            nominal_rms_from_truth,
        } = run(robot, protocol, paper::SAMPLES, seed);
        let o = &v.overall;
        let relative = (o.nominal.rms_mm - nominal_rms_from_truth).abs() / nominal_rms_from_truth;
        assert!(
            relative < 0.01,
            "{name} seed {seed}: nominal RMS {} mm, the truth implies {nominal_rms_from_truth} mm",
            o.nominal.rms_mm
        );
        let promised = o.expected_rms_mm.expect("ml gives covariances");
        let ratio = o.calibrated.rms_mm / promised;
        println!(
            "{name} seed {seed}: nominal {:.3} mm (truth {nominal_rms_from_truth:.3}), calibrated {:.4} mm, expected {promised:.4} mm, ratio {ratio:.2}",
            o.nominal.rms_mm, o.calibrated.rms_mm
        );
        assert!(
            ratio < 2.5,
            "{name} seed {seed}: calibrated RMS {} mm against {promised} mm promised",
            o.calibrated.rms_mm
        );
        assert!(o.improvement > 5.0, "{name} seed {seed}: {o:?}");
        assert!(v.poses.iter().all(|p| p.nominal_joints.is_empty()));
        observed += o.calibrated.rms_mm.powi(2);
        expected += promised.powi(2);
    }
    let pooled = (observed / expected).sqrt();
    println!("{name}: pooled ratio {pooled:.3} over {n} seeds");
    assert!(
        (1.0 / 1.5..1.5).contains(&pooled),
        "{name}: pooled calibrated RMS over expected {pooled}"
    );
}

#[test]
fn on_the_table_2_robot_the_errors_are_what_the_truth_and_the_covariances_say() {
    let robot = MountedRobot::new(
        Chain::from_dh(&aid810::table2()),
        "flange",
        "table 2".to_string(),
    )
    .expect("a flange");
    check("table 2", &robot, &paper::protocol(), 1..9);
}

#[test]
fn on_a_random_dh_robot_the_errors_are_what_the_truth_and_the_covariances_say() {
    let table = perturb(&aid810::nominal(), 1.0, 0.5, 7);
    let robot =
        MountedRobot::new(Chain::from_dh(&table), "flange", "random".to_string()).expect("flange");
    check("random DH", &robot, &paper::protocol(), 1..9);
}

/// A URDF robot that is not the nominal one: the bundled model calibrated on a random-DH
/// robot, written out as URDF and simulated exactly, every joint calibrated and moved.
fn urdf_truth() -> RobotModel {
    let model = load_model_or_bundled(None, &XacroInputs::default()).expect("the bundled model");
    let table = perturb(&aid810::nominal(), 1.0, 0.5, 11);
    let robot =
        MountedRobot::new(Chain::from_dh(&table), "flange", "random".to_string()).expect("flange");
    let rows = simulate(
        &robot,
        &paper::base_to_measurement(),
        &paper::bracket(),
        &all_joints(),
        &paper::noise(paper::SAMPLES),
        &Disturbances::default(),
        1,
    );
    let measurements = measurements_from_rows(&rows, &paper::bracket());
    let report = calibrate(
        &measurements,
        Method::Ml,
        Some(&model),
        &CalibrationOptions::default(),
    )
    .expect("solves");
    let text = calibrated_urdf(&model, &report).expect("a calibrated URDF");
    parse_urdf(&text, Path::new("truth.urdf")).expect("reads back")
}

fn all_joints() -> Protocol {
    common::protocol(&[1, 2, 3, 4, 5, 6])
}

#[test]
fn on_a_urdf_robot_with_every_joint_calibrated_the_errors_are_what_they_should_be() {
    let truth = urdf_truth();
    let robot = MountedRobot::new(truth.chain, "tool0", "truth.urdf".to_string()).expect("tool0");
    check("URDF", &robot, &all_joints(), 1..9);
}

#[cfg(feature = "cli")]
#[test]
fn simulate_writes_validation_poses_that_validate_reads() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = |name: &str| dir.path().join(name).to_str().expect("utf-8").to_string();
    let measurements = path("m.csv");
    let simulate = |extra: &[&str]| {
        let mut args = vec![
            "simulate",
            "-o",
            &measurements,
            "--validation",
            "4",
            "--samples",
            "5",
        ];
        args.extend_from_slice(extra);
        axiscal(&args)
    };
    let out = simulate(&["--validation-repeats", "2"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The default name is beside the measurements; it is not overwritten without --force.
    let validation = path("m_validation.csv");
    let text = std::fs::read_to_string(&validation).expect("written");
    assert!(text.contains("pose,marker,sample,q1_deg,q2_deg,q3_deg,q4_deg,q5_deg,q6_deg,x,y,z"));
    let again = simulate(&[]);
    assert_eq!(again.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&again.stderr).contains("already exists"));

    let report = path("r.json");
    let solved = axiscal(&[
        "solve",
        &measurements,
        "--model",
        "models/motoman_aid810.urdf",
        "-o",
        &report,
    ]);
    assert!(
        solved.status.success(),
        "{}",
        String::from_utf8_lossy(&solved.stderr)
    );
    let out = axiscal(&[
        "validate",
        &report,
        &validation,
        "-o",
        &path("v.json"),
        "--force",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("improvement") && stdout.contains("ISO 9283"),
        "{stdout}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path("v.json")).expect("written"))
            .expect("json");
    assert_eq!(json["poses"].as_array().expect("poses").len(), 8);
    assert_eq!(json["iso9283"].as_array().expect("iso").len(), 4);
    assert_eq!(json["format"], "axiscal-validation");
    assert_eq!(json["format_version"], 1);
    assert_eq!(json["unknown_markers"], serde_json::json!([]));
    assert!(
        !String::from_utf8_lossy(&out.stderr).contains("warning"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let all_markers = json["overall"]["markers"].as_u64().expect("a count");

    // A marker renamed since the calibration is not silently dropped: the warning names it
    // and says how much of the data went.
    let renamed = path("renamed.csv");
    std::fs::write(&renamed, text.replace(",L1,", ",L1 (new),")).expect("write");
    let out = axiscal(&["validate", &report, &renamed, "-o", &path("v2.json")]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path("v2.json")).expect("written"))
            .expect("json");
    let left_out = json["unknown_markers"][0]["observations"]
        .as_u64()
        .expect("a count");
    assert_eq!(json["unknown_markers"][0]["marker"], "L1 (new)");
    assert_eq!(
        json["overall"]["markers"].as_u64().expect("a count") + left_out,
        all_markers
    );
    assert!(
        stderr.contains(&format!(
            "warning: 1 of the validation file's markers are not in the report's home positions, so {left_out} of its {all_markers} observations were left out: L1 (new) ({left_out} observations)"
        )),
        "{stderr}"
    );

    // A file with the wrong joint count is bad input, named.
    std::fs::write(path("bad.csv"), "pose,marker,x,y,z,q1_deg\n0,L1,1,2,3,0\n").expect("write");
    let bad = axiscal(&["validate", &report, &path("bad.csv")]);
    assert_eq!(bad.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&bad.stderr);
    assert!(
        stderr.contains("1 joint columns but") && stderr.contains("6 joints"),
        "{stderr}"
    );
}

#[test]
fn a_joint_measured_from_elsewhere_and_an_uncalibrated_joint_are_said() {
    use axiscal::experiment::montecarlo::Scenario;
    let scenario = Scenario {
        noise: paper::noise(paper::SAMPLES),
        ..Scenario::paper()
    };
    let model = load_model_or_bundled(None, &XacroInputs::default()).expect("the bundled model");
    let mut measurements = scenario.measure(1);
    // Joint 6 measured after the robot moved 30 mm: its pose 0 is another home.
    let shift = Vector3::new(30.0, 0.0, 0.0);
    for pose in &mut measurements.joints[3].poses {
        for o in pose.markers.iter_mut().flatten() {
            o.position += shift;
        }
    }
    let report = calibrate(
        &measurements,
        Method::Ml,
        Some(&model),
        &CalibrationOptions::default(),
    )
    .expect("solves");
    let home = report.home_markers.as_ref().expect("home markers");
    assert_eq!(home.joints, [3, 4, 5]);
    assert_eq!(home.other_homes.len(), 1);
    assert_eq!(home.other_homes[0].joint, 6);
    let distance = home.other_homes[0].distance_mm.expect("markers in common");
    assert!((distance - 30.0).abs() < 1.0, "{distance}");

    // A pose that turns joint 1, which was not calibrated.
    let text = "pose,marker,q1_deg,q2_deg,q3_deg,q4_deg,q5_deg,q6_deg,x,y,z\n\
                0,L1,10,0,0,0,30,0,0,0,0\n";
    let data = parse_validation(text.as_bytes(), Path::new("v.csv")).expect("reads");
    let v = validate(&report, &model, &data, "report.json").expect("validates");
    assert_eq!(v.poses[0].nominal_joints, [1]);
    let note = v.home_note.as_deref().expect("a note");
    assert!(
        note.contains("joints 3, 4, 5") && note.contains("joints 6"),
        "{note}"
    );
    let table = axiscal::present::validation_table::validation_table(&v, true);
    assert!(table.contains("joints 1 (not calibrated)"), "{table}");
}

#[cfg(feature = "plots")]
#[test]
fn the_error_histograms_are_a_png_and_an_svg() {
    let robot = MountedRobot::new(
        Chain::from_dh(&aid810::table2()),
        "flange",
        "table 2".to_string(),
    )
    .expect("a flange");
    let v = run(&robot, &paper::protocol(), paper::SAMPLES, 1).validation;
    let (png, svg) = axiscal::present::plots::error_histograms(&v).expect("draws");
    let image = image::load_from_memory(&png).expect("a PNG");
    assert_eq!((image.width(), image.height()), (1200, 500));
    let doc = roxmltree::Document::parse(&svg).expect("an SVG");
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    assert!(svg.contains("calibrated model (RMS"), "{svg}");

    // The layout: the legend is drawn last, so everything before its frame is the plot's. No
    // bar (the shaded rects) and no reference line (the polylines of stroke 2 or more) may
    // reach into the frame, and the legend's own swatches lie inside it.
    let (frame_at, frame) = common::legend_frame(&doc);
    let nodes: Vec<_> = doc.descendants().collect();
    let bars: Vec<_> = nodes[..frame_at]
        .iter()
        .filter(|n| n.has_tag_name("rect") && n.attribute("opacity") == Some("0.6"))
        .filter_map(|n| common::svg_box(*n))
        .collect();
    let lines: Vec<_> = nodes[..frame_at]
        .iter()
        .filter(|n| n.has_tag_name("polyline"))
        .filter(|n| {
            n.attribute("stroke-width")
                .and_then(|w| w.parse::<f64>().ok())
                >= Some(2.0)
        })
        .filter_map(|n| common::svg_box(*n))
        .collect();
    assert!(bars.len() > 5, "{} bars", bars.len());
    assert!(
        lines.len() >= 3,
        "the two RMS lines and the expected one's dashes"
    );
    for b in bars.iter().chain(&lines) {
        assert!(!b.overlaps(&frame), "{b:?} under the legend {frame:?}");
    }
    for swatch in nodes[frame_at + 1..]
        .iter()
        .filter_map(|n| common::svg_box(*n))
    {
        assert!(
            frame.holds(&swatch),
            "{swatch:?} outside the legend {frame:?}"
        );
    }
    // The x axis' tick labels (the lowest row of numbers, centred on their ticks) reach past
    // the bars at both ends.
    let numbers: Vec<(f64, f64)> = nodes
        .iter()
        .filter(|n| n.has_tag_name("text"))
        .filter(|n| n.text().is_some_and(|t| t.trim().parse::<f64>().is_ok()))
        .filter_map(|n| {
            Some((
                n.attribute("x")?.parse().ok()?,
                n.attribute("y")?.parse().ok()?,
            ))
        })
        .collect();
    let row = numbers
        .iter()
        .map(|p| p.1)
        .fold(f64::NEG_INFINITY, f64::max);
    let ticks: Vec<f64> = numbers.iter().filter(|p| p.1 == row).map(|p| p.0).collect();
    let (first_tick, last_tick) = (
        ticks.iter().copied().fold(f64::INFINITY, f64::min),
        ticks.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    let (left, right) = (
        bars.iter().map(|b| b.0).fold(f64::INFINITY, f64::min),
        bars.iter().map(|b| b.2).fold(f64::NEG_INFINITY, f64::max),
    );
    assert!(
        first_tick < left && right < last_tick,
        "bars {left}..{right}, ticks {first_tick}..{last_tick}"
    );
}
