use super::root;
use axiscal::calibration::report::Report;
use axiscal::calibration::{
    CalibrationOptions, Method, calibrate, calibrated_urdf, calibration_yaml,
};
use axiscal::experiment::montecarlo::Scenario;
use axiscal::experiment::paper;
use axiscal::experiment::simulate::{MountedRobot, Noise, Protocol};
use axiscal::io::measurements::read_measurements;
use axiscal::robot::{RobotModel, YamlStyle, calibrated_robot, load_urdf, parse_urdf, ur_hash};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use std::collections::BTreeMap;
use std::path::Path;

const UR5: &str = "tests/data/robots/example-robot-data/robots/ur_description/urdf/ur5_robot.urdf";

/// The bundled AID 810 and its bundled measurements.
fn aid810() -> (RobotModel, Report) {
    let demo = crate::common::demo();
    (demo.model.clone(), demo.report.clone())
}

/// The published UR5 description, and a calibration of joints 2 to 6 of a UR5 whose wrist
/// axes are a little off its nominal ones (simulated, 0.05 mm noise).
fn ur5() -> (RobotModel, Report) {
    ur5_seeded(7)
}

/// [`ur5`] with the noise drawn for `seed`.
fn ur5_seeded(seed: u64) -> (RobotModel, Report) {
    let model = load_urdf(&root(UR5)).expect("the published UR5 loads");
    let mut truth = model.urdf.clone();
    for (name, dxyz, drpy) in [
        ("elbow_joint", [0.001, -0.0005, 0.0], [0.002, 0.0, -0.001]),
        (
            "wrist_1_joint",
            [-0.0008, 0.0, 0.0012],
            [0.0, 0.003, 0.0015],
        ),
        ("wrist_2_joint", [0.0, 0.0009, 0.0], [-0.002, 0.0, 0.001]),
    ] {
        let joint = truth
            .joints
            .iter_mut()
            .find(|j| j.name == name)
            .expect("joint");
        for i in 0..3 {
            joint.origin.xyz.0[i] += dxyz[i];
            joint.origin.rpy.0[i] += drpy[i];
        }
    }
    let truth_text = urdf_rs::write_to_string(&truth).expect("writes");
    let truth = parse_urdf(&truth_text, Path::new("truth.urdf")).expect("parses");
    let home = vec![0.0, -60.0, 80.0, -40.0, 30.0, 10.0];
    let scenario = Scenario {
        robot: MountedRobot::new(truth.chain, "tool0", "a UR5".to_string()).expect("mount"),
        base_to_measurement: Isometry3::from_parts(
            Translation3::new(1500.0, -300.0, 200.0),
            UnitQuaternion::from_euler_angles(0.1, -0.2, 2.0),
        ),
        protocol: Protocol {
            joints: vec![2, 3, 4, 5, 6],
            home_deg: home,
            ..paper::protocol()
        },
        noise: Noise {
            sigma_mm: 0.05,
            samples: 1,
        },
        ..Scenario::paper()
    };
    let data = scenario.measure(seed);
    let report = calibrate(
        &data,
        Method::Ml,
        Some(&model),
        &CalibrationOptions::default(),
    )
    .expect("solves");
    (model, report)
}

/// Every link's pose of two robots agree (mm) at a few configurations.
pub(super) fn same_kinematics(a: &RobotModel, b: &RobotModel, tolerance_mm: f64) {
    assert_eq!(a.chain.joints().len(), b.chain.joints().len());
    for q in [
        vec![0.0; 6],
        vec![10.0, -60.0, 80.0, -40.0, 30.0, 10.0],
        vec![-120.0, 45.0, -30.0, 170.0, -90.0, 60.0],
    ] {
        let (pa, pb) = (a.chain.poses(&q), b.chain.poses(&q));
        for link in &a.urdf.links {
            let (x, y) = (
                pa.get(&link.name).expect("a"),
                pb.get(&link.name).expect("b"),
            );
            // A point 1 m out in every direction moves with the rotation too.
            let worst = [Vector3::x(), Vector3::y(), Vector3::z()]
                .iter()
                .map(|d| {
                    ((x * nalgebra::Point3::from(d * 1000.0))
                        - (y * nalgebra::Point3::from(d * 1000.0)))
                    .norm()
                })
                .fold(
                    (x.translation.vector - y.translation.vector).norm(),
                    f64::max,
                );
            assert!(
                worst < tolerance_mm,
                "link {} at {q:?}: {worst} mm",
                link.name
            );
        }
    }
}

/// Today's export: the calibrated robot written whole by urdf-rs.
fn written_whole(model: &RobotModel, report: &Report) -> RobotModel {
    let nominal = report.nominal.as_ref().expect("nominal");
    let measured: Vec<_> = report
        .axes
        .iter()
        .map(|a| {
            (
                a.joint,
                axiscal::geometry::Line::new(a.point.into(), a.direction.into()),
            )
        })
        .collect();
    let robot = calibrated_robot(
        model,
        &nominal.home_deg,
        &nominal.measurement_from_base_isometry().expect("base fit"),
        &measured,
    )
    .expect("calibrates");
    let text = urdf_rs::write_to_string(&robot).expect("writes");
    parse_urdf(&text, Path::new("whole.urdf")).expect("parses")
}

/// `xyz="..."` and `rpy="..."` values blanked, to compare a line's other bytes.
fn without_origin_values(line: &str) -> String {
    let mut out = line.to_string();
    for attribute in ["xyz=\"", "rpy=\""] {
        if let Some(start) = out.find(attribute) {
            let from = start + attribute.len();
            let end = from + out[from..].find('"').expect("closing quote");
            out.replace_range(from..end, "");
        }
    }
    out
}

/// The export of `model` differs from its text only in origin values of the joints that
/// moved and one added comment line before each of them (and the provenance line).
fn check_lossless(model: &RobotModel, report: &Report) -> usize {
    let out = calibrated_urdf(model, report).expect("exports");
    let input: Vec<&str> = model.text.lines().collect();
    let kept: Vec<&str> = out
        .lines()
        .filter(|l| {
            let l = l.trim_start();
            !(l.starts_with("<!-- axiscal: joint '") || l.starts_with("<!-- Calibrated by axiscal"))
        })
        .collect();
    let added = out.lines().count() - kept.len();
    assert_eq!(kept.len(), input.len(), "only comment lines are added");
    let mut changed = 0;
    for (was, now) in input.iter().zip(&kept) {
        if was != now {
            assert!(was.trim_start().starts_with("<origin"), "{was} -> {now}");
            assert_eq!(without_origin_values(was), without_origin_values(now));
            changed += 1;
        }
    }
    // One comment per changed joint, plus the provenance line.
    assert_eq!(added, changed + 1, "{out}");
    assert_eq!(out.ends_with('\n'), model.text.ends_with('\n'));
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("calibrated.urdf");
    std::fs::write(&path, &out).expect("write");
    let back = load_urdf(&path).expect("urdf-rs reads the edited text");
    same_kinematics(&back, &written_whole(model, report), 1e-9);
    changed
}

#[test]
fn the_bundled_model_changes_only_in_its_moved_origins() {
    let (model, report) = aid810();
    // Joints 3 to 6 measured: their origins and none other (joint 6's successors are fixed).
    let changed = check_lossless(&model, &report);
    assert_eq!(changed, 4);
    // Joints 4 and 6 not measured: their origins move so that they stay where they were.
    let mut data = read_measurements(&root("tests/data/aid810_wrist.csv")).expect("reads");
    data.joints.retain(|j| j.joint == 3 || j.joint == 5);
    let report = calibrate(
        &data,
        Method::Ml,
        Some(&model),
        &CalibrationOptions::default(),
    )
    .expect("solves");
    let changed = check_lossless(&model, &report);
    assert_eq!(changed, 4);
    let out = calibrated_urdf(&model, &report).expect("exports");
    assert!(out.contains("axiscal: joint 'joint_4' re-expressed to stay in place"));
    assert!(out.contains("axiscal: joint 'joint_5' calibrated"));
}

#[test]
fn a_published_description_keeps_its_gazebo_transmissions_and_comments() {
    let (model, report) = ur5();
    let out = calibrated_urdf(&model, &report).expect("exports");
    for tag in ["<gazebo", "<transmission", "<!--"] {
        assert!(
            out.matches(tag).count() >= model.text.matches(tag).count(),
            "{tag}"
        );
    }
    assert_eq!(out.matches("<gazebo").count(), 8);
    assert_eq!(out.matches("<transmission").count(), 6);
    // Joints 2 to 6, and the fixed tool flange after joint 6 stays as written: the chain
    // folds it into no later joint.
    let changed = check_lossless(&model, &report);
    assert_eq!(changed, 5);
}

/// The model with every joint origin the YAML gives, by joint name.
fn apply(model: &RobotModel, origins: &BTreeMap<String, BTreeMap<String, f64>>) -> RobotModel {
    let mut robot = model.urdf.clone();
    for (name, values) in origins {
        let joint = robot
            .joints
            .iter_mut()
            .find(|j| &j.name == name)
            .expect("a joint of the model");
        let v = |k: &str| *values.get(k).expect(k);
        joint.origin.xyz = urdf_rs::Vec3([v("x"), v("y"), v("z")]);
        joint.origin.rpy = urdf_rs::Vec3([v("roll"), v("pitch"), v("yaw")]);
    }
    let text = urdf_rs::write_to_string(&robot).expect("writes");
    parse_urdf(&text, Path::new("from_yaml.urdf")).expect("parses")
}

fn exported(model: &RobotModel, report: &Report) -> RobotModel {
    let text = calibrated_urdf(model, report).expect("exports");
    parse_urdf(&text, Path::new("calibrated.urdf")).expect("parses")
}

#[test]
fn the_calibration_yaml_rebuilds_the_exported_kinematics() {
    for (model, report) in [aid810(), ur5()] {
        let yaml =
            calibration_yaml(&model, &report, YamlStyle::Joints, "report.json").expect("writes");
        assert!(yaml.starts_with("# Calibrated by axiscal"), "{yaml}");
        assert!(yaml.contains("# Report: report.json"));
        let origins: BTreeMap<String, BTreeMap<String, f64>> =
            serde_norway::from_str(&yaml).expect("YAML");
        let names = crate::common::joint_names(&model);
        assert_eq!(
            origins
                .keys()
                .map(String::as_str)
                .collect::<std::collections::BTreeSet<_>>(),
            names.iter().copied().collect()
        );
        same_kinematics(&apply(&model, &origins), &exported(&model, &report), 1e-9);
        // And the values are the exported URDF's, to the last bit.
        let back = exported(&model, &report);
        for joint in &back.urdf.joints {
            if let Some(v) = origins.get(&joint.name) {
                assert_eq!([v["x"], v["y"], v["z"]], *joint.origin.xyz);
                assert_eq!([v["roll"], v["pitch"], v["yaw"]], *joint.origin.rpy);
            }
        }
    }
}

#[test]
fn the_ur_layout_names_the_six_joints_and_a_hash_of_its_own() {
    let (model, report) = ur5();
    let yaml = calibration_yaml(&model, &report, YamlStyle::Ur, "report.json").expect("writes");
    let doc: BTreeMap<String, BTreeMap<String, serde_norway::Value>> =
        serde_norway::from_str(&yaml).expect("YAML");
    let kinematics = &doc["kinematics"];
    let keys = [
        "shoulder",
        "upper_arm",
        "forearm",
        "wrist_1",
        "wrist_2",
        "wrist_3",
    ];
    assert_eq!(kinematics.len(), 7, "six joints and the hash");
    // A digest of the values as written, marked as axiscal's: never a controller's hash.
    let values: Vec<&str> = yaml
        .lines()
        .filter_map(|l| l.trim_start().split_once(": "))
        .filter(|(k, _)| ["x", "y", "z", "roll", "pitch", "yaw"].contains(k))
        .map(|(_, v)| v)
        .collect();
    assert_eq!(values.len(), 36);
    let hash = kinematics["hash"].as_str().expect("a string");
    assert_eq!(hash, ur_hash(values.iter().copied()));
    assert!(
        hash.starts_with("calib_axiscal_") && hash.len() == 30,
        "{hash}"
    );
    let by_name: BTreeMap<String, BTreeMap<String, f64>> = keys
        .iter()
        .zip(model.chain.joints())
        .map(|(k, j)| {
            let values = serde_norway::from_value(kinematics[*k].clone()).expect("numbers");
            (j.name.clone(), values)
        })
        .collect();
    same_kinematics(&apply(&model, &by_name), &exported(&model, &report), 1e-9);
    // Other values, another hash.
    let (other_model, other) = ur5_seeded(8);
    let again =
        calibration_yaml(&other_model, &other, YamlStyle::Ur, "report.json").expect("writes");
    let other_hash = again
        .lines()
        .find_map(|l| l.trim_start().strip_prefix("hash: "))
        .expect("a hash");
    assert_ne!(other_hash, hash);
}
