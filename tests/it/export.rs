//! The calibrated URDF reproduces the measured axes and keeps everything else.

use crate::common;

use axiscal::calibration::calibrated_urdf;
use axiscal::calibration::{CalibrationOptions, Method, calibrate};
use axiscal::geometry::{Line, angle_between};
use axiscal::io::measurements::read_measurements;
use axiscal::robot::load_urdf;
use nalgebra::{Matrix4, Point3, Vector3};

use common::repo as root;

#[test]
fn the_exported_model_puts_its_joints_on_the_measured_axes() {
    let common::Demo { model, report, .. } = common::demo();
    let text = calibrated_urdf(&model, &report).expect("exports");
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("calibrated.urdf");
    std::fs::write(&path, &text).expect("write");
    let calibrated = load_urdf(&path).expect("urdf-rs reads the exported file back");

    let nominal = report.nominal.as_ref().expect("nominal section");
    let m = nominal.measurement_from_base.expect("frame fitted");
    let measurement_from_base = Matrix4::from_fn(|i, j| m[i][j]);
    for (joint, line) in calibrated.chain.axes(&nominal.home_deg) {
        let point = measurement_from_base
            .transform_point(&Point3::from(line.point))
            .coords;
        let direction = measurement_from_base.fixed_view::<3, 3>(0, 0) * line.direction;
        match report.axes.iter().find(|a| a.joint == joint) {
            Some(measured) => {
                let measured = Line::new(
                    Vector3::from(measured.point),
                    Vector3::from(measured.direction),
                );
                assert!(
                    angle_between(&direction, &measured.direction) < 1e-9,
                    "joint {joint}"
                );
                assert!(
                    (point - measured.nearest_point(&point)).norm() < 1e-9,
                    "joint {joint}"
                );
            }
            None => {
                // Joints 1 and 2 were not measured: they stay where the nominal model has them.
                let (_, nominal_line) = model.chain.axes(&nominal.home_deg)[joint as usize - 1];
                assert!((line.direction - nominal_line.direction).norm() < 1e-12);
                assert!((line.point - nominal_line.point).norm() < 1e-9);
            }
        }
    }
    // Links, visuals, materials and joint limits are untouched.
    assert_eq!(
        format!("{:?}", calibrated.urdf.links),
        format!("{:?}", model.urdf.links)
    );
    assert_eq!(
        format!("{:?}", calibrated.urdf.materials),
        format!("{:?}", model.urdf.materials)
    );
    for (a, b) in calibrated.urdf.joints.iter().zip(&model.urdf.joints) {
        assert_eq!(a.name, b.name);
        assert_eq!(format!("{:?}", a.axis), format!("{:?}", b.axis));
        if !matches!(b.joint_type, urdf_rs::JointType::Fixed) {
            assert_eq!(format!("{:?}", a.limit), format!("{:?}", b.limit));
        }
    }
    assert!(text.contains("Calibrated by axiscal"));
}

#[test]
fn export_needs_a_model_and_two_axes() {
    let model = load_urdf(&root("models/motoman_aid810.urdf")).expect("loads");
    let data = read_measurements(&root("tests/data/aid810_wrist.csv")).expect("reads");
    let without =
        calibrate(&data, Method::Ml, None, &CalibrationOptions::default()).expect("solves");
    let e = calibrated_urdf(&model, &without).expect_err("no nominal section");
    assert!(e.to_string().contains("nominal model"), "{e}");
    let mut one_axis = data.clone();
    one_axis.joints.truncate(1);
    let report = calibrate(
        &one_axis,
        Method::Ml,
        Some(&model),
        &CalibrationOptions::default(),
    )
    .expect("solves");
    let e = calibrated_urdf(&model, &report).expect_err("one axis cannot place the base");
    assert!(e.to_string().contains("two non-parallel"), "{e}");
}

#[test]
fn the_ur_layout_of_a_seven_joint_arm_is_refused_before_solving_with_what_to_do() {
    // Seven revolute joints in a row, each 0.1 m above the last.
    let mut urdf = String::from("<robot name=\"seven\"><link name=\"l0\"/>");
    for i in 1..=7 {
        urdf.push_str(&format!(
            "<link name=\"l{i}\"/><joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{}\"/>\
             <child link=\"l{i}\"/><origin xyz=\"0 0 0.1\"/><axis xyz=\"{}\"/>\
             <limit lower=\"-3\" upper=\"3\" effort=\"1\" velocity=\"1\"/></joint>",
            i - 1,
            if i % 2 == 0 { "0 1 0" } else { "0 0 1" }
        ));
    }
    urdf.push_str("</robot>");
    let dir = tempfile::tempdir().expect("temp dir");
    let model_path = dir.path().join("seven.urdf");
    std::fs::write(&model_path, &urdf).expect("write");
    let model = load_urdf(&model_path).expect("loads");
    let says_what_to_do = |message: &str| {
        for part in [
            "cannot write the kinematics YAML (--export-yaml)",
            "six joints",
            "7 movable joints",
            "--yaml-style joints",
        ] {
            assert!(message.contains(part), "{part}: {message}");
        }
        assert!(!message.contains("calibrated URDF"), "{message}");
    };
    let e = axiscal::robot::kinematics_yaml(
        &model.urdf,
        &model.chain,
        axiscal::robot::YamlStyle::Ur,
        &[],
    )
    .expect_err("seven joints");
    says_what_to_do(&e.to_string());
    // The command says so before it solves (these measurements are of another robot).
    let yaml = dir.path().join("cal.yaml");
    let out = common::axiscal(&[
        "solve",
        common::bundled_csv().to_str().expect("utf-8"),
        "--model",
        model_path.to_str().expect("utf-8"),
        "--export-yaml",
        yaml.to_str().expect("utf-8"),
        "--yaml-style",
        "ur",
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", common::text(&out.stderr));
    says_what_to_do(&common::text(&out.stderr));
    assert!(common::text(&out.stdout).is_empty(), "no solve was printed");
    assert!(!yaml.exists());
}

mod lossless {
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

    const UR5: &str =
        "tests/data/robots/example-robot-data/robots/ur_description/urdf/ur5_robot.urdf";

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
            measurement_from_base: Isometry3::from_parts(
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
                !(l.starts_with("<!-- axiscal: joint '")
                    || l.starts_with("<!-- Calibrated by axiscal"))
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
            let yaml = calibration_yaml(&model, &report, YamlStyle::Joints, "report.json")
                .expect("writes");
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
}

/// ROS's own xacro (2.1.1, from `target/python-tools`) expands a UR arm in ur_description's
/// layout (`tests/data/ur_xacro`) with the kinematics YAML `solve --yaml-style ur` writes.
#[cfg(feature = "cli")]
mod ros_xacro {
    use super::lossless::same_kinematics;
    use crate::common::{ok, python_tools, repo, text};
    use axiscal::experiment::montecarlo::Scenario;
    use axiscal::experiment::paper;
    use axiscal::experiment::simulate::{MountedRobot, Noise, Protocol, simulate, to_csv};
    use axiscal::robot::{RobotModel, YamlStyle, kinematics_yaml, load_urdf, parse_urdf, ur_hash};
    use nalgebra::{Isometry3, Translation3, UnitQuaternion};
    use std::path::Path;
    use std::process::{Command, Output};

    /// The stand-in `ament_index_python` and the `share/ur_layout_test` package.
    const LAYOUT: &str = "tests/data/ur_xacro";
    const TEMPLATE: &str = "tests/data/ur_xacro/share/ur_layout_test/urdf/ur.urdf.xacro";

    /// `xacro TEMPLATE ur_type:=ur5e name:=ur ARGS...`, as a ROS user runs it.
    fn xacro(args: &[&str]) -> Output {
        let python = python_tools();
        Command::new(&python)
            .arg(python.with_file_name("xacro"))
            .arg(repo(TEMPLATE))
            .args(["ur_type:=ur5e", "name:=ur"])
            .args(args)
            .env("PYTHONPATH", repo(LAYOUT))
            .env("AMENT_PREFIX_PATH", repo(LAYOUT))
            .env("PYTHONDONTWRITEBYTECODE", "1")
            .output()
            .expect("python runs")
    }

    /// The template expanded with `kinematics` (its own nominal file where `None`) into
    /// `out`, read back with axiscal's URDF loader, with the hash the expansion carries.
    fn expand(kinematics: Option<&Path>, out: &Path) -> (RobotModel, String) {
        let mut args = vec![format!("-o{}", out.display())];
        if let Some(path) = kinematics {
            args.push(format!("kinematics_params:={}", path.display()));
        }
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let run = xacro(&args);
        assert!(
            run.status.success(),
            "xacro {args:?}: {}",
            text(&run.stderr)
        );
        let urdf = std::fs::read_to_string(out).expect("xacro wrote it");
        let document = roxmltree::Document::parse(&urdf).expect("XML");
        let hash = document
            .descendants()
            .find(|n| n.has_tag_name("param") && n.attribute("name") == Some("kinematics/hash"))
            .and_then(|n| n.text())
            .expect("the hash reaches the driver's parameter")
            .to_string();
        (load_urdf(out).expect("axiscal reads xacro's URDF"), hash)
    }

    /// The robot with each of `offsets`' joints moved by (dxyz m, drpy rad).
    fn moved(model: &RobotModel, offsets: &[(&str, [f64; 3], [f64; 3])]) -> RobotModel {
        let mut robot = model.urdf.clone();
        for (name, dxyz, drpy) in offsets {
            let joint = robot
                .joints
                .iter_mut()
                .find(|j| j.name == *name)
                .expect("a joint of the arm");
            for i in 0..3 {
                joint.origin.xyz.0[i] += dxyz[i];
                joint.origin.rpy.0[i] += drpy[i];
            }
        }
        let text = urdf_rs::write_to_string(&robot).expect("writes");
        parse_urdf(&text, Path::new("truth.urdf")).expect("parses")
    }

    #[test]
    fn ros_xacro_expands_the_ur_yaml_to_the_calibrated_robot() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = |name: &str| dir.path().join(name);
        let (nominal, nominal_hash) = expand(None, &path("nominal.urdf"));
        assert_eq!(
            crate::common::joint_names(&nominal),
            [
                "shoulder_pan_joint",
                "shoulder_lift_joint",
                "elbow_joint",
                "wrist_1_joint",
                "wrist_2_joint",
                "wrist_3_joint"
            ]
        );

        // axiscal's YAML of the nominal values gives back the model it came from.
        let own =
            kinematics_yaml(&nominal.urdf, &nominal.chain, YamlStyle::Ur, &[]).expect("six joints");
        std::fs::write(path("own.yaml"), &own).expect("write");
        let (back, own_hash) = expand(Some(&path("own.yaml")), &path("own.urdf"));
        same_kinematics(&back, &nominal, 1e-9);
        for (a, b) in back.urdf.joints.iter().zip(&nominal.urdf.joints) {
            assert_eq!(
                (a.origin.xyz.0, a.origin.rpy.0),
                (b.origin.xyz.0, b.origin.rpy.0)
            );
        }
        assert!(own_hash.starts_with("calib_axiscal_"), "{own_hash}");
        assert_ne!(own_hash, nominal_hash);

        // A UR5e whose arm and wrist are a little off the nominal one, measured on all six
        // joints (0.02 mm noise), solved by the binary as a user runs it.
        let truth = moved(
            &nominal,
            &[
                (
                    "shoulder_lift_joint",
                    [0.0004, 0.0, -0.0006],
                    [0.0015, 0.0, 0.0],
                ),
                ("elbow_joint", [0.001, -0.0005, 0.0], [0.002, 0.0, -0.001]),
                (
                    "wrist_1_joint",
                    [-0.0008, 0.0, 0.0012],
                    [0.0, 0.003, 0.0015],
                ),
                ("wrist_2_joint", [0.0, 0.0009, 0.0], [-0.002, 0.0, 0.001]),
            ],
        );
        let scenario = Scenario {
            robot: MountedRobot::new(truth.chain, "tool0", "a UR5e".to_string()).expect("mount"),
            measurement_from_base: Isometry3::from_parts(
                Translation3::new(1200.0, 400.0, -300.0),
                UnitQuaternion::from_euler_angles(-0.1, 0.15, 2.5),
            ),
            protocol: Protocol {
                joints: vec![1, 2, 3, 4, 5, 6],
                home_deg: vec![0.0, -70.0, 90.0, -60.0, 40.0, 15.0],
                ..paper::protocol()
            },
            noise: Noise {
                sigma_mm: 0.02,
                samples: 1,
            },
            ..Scenario::paper()
        };
        let rows = simulate(
            &scenario.robot,
            &scenario.measurement_from_base,
            &scenario.markers,
            &scenario.protocol,
            &scenario.noise,
            &scenario.disturbances,
            3,
        );
        let names: Vec<String> = scenario.markers.iter().map(|(n, _)| n.clone()).collect();
        std::fs::write(path("ur5e.csv"), to_csv(&rows, &names, "a UR5e", None)).expect("write");
        let arg = |name: &str| path(name).to_str().expect("utf-8").to_string();
        ok(&[
            "solve",
            &arg("ur5e.csv"),
            "--model",
            &arg("nominal.urdf"),
            "-o",
            &arg("report.json"),
            "--export-urdf",
            &arg("cal.urdf"),
            "--export-yaml",
            &arg("cal.yaml"),
            "--yaml-style",
            "ur",
        ]);

        // ur_description's xacro takes the file and gives the exported URDF's kinematics.
        let (from_yaml, hash) = expand(Some(&path("cal.yaml")), &path("from_yaml.urdf"));
        let exported = load_urdf(&path("cal.urdf")).expect("the exported URDF");
        same_kinematics(&from_yaml, &exported, 1e-9);
        // Which is not the nominal arm: the test would see a YAML that xacro ignored.
        let tool = |m: &RobotModel| {
            let poses = m.chain.poses(&[0.0; 6]);
            poses.get("tool0").expect("tool0").translation.vector
        };
        let moved_mm = (tool(&from_yaml) - tool(&nominal)).norm();
        assert!(moved_mm > 1.0, "tool0 moved {moved_mm} mm");

        // The hash is axiscal's digest of the values written, never the nominal file's.
        let yaml = std::fs::read_to_string(path("cal.yaml")).expect("written");
        let values = yaml
            .lines()
            .filter_map(|l| l.trim_start().split_once(": "))
            .filter(|(k, _)| ["x", "y", "z", "roll", "pitch", "yaw"].contains(k))
            .map(|(_, v)| v);
        assert_eq!(hash, ur_hash(values));
        assert!(hash != nominal_hash && hash != own_hash, "{hash}");

        // Without its hash the file does not expand, as with ur_description: the template
        // reads the hash as ur_common.xacro does.
        let without: String = yaml
            .lines()
            .filter(|l| !l.trim_start().starts_with("hash:"))
            .map(|l| format!("{l}\n"))
            .collect();
        std::fs::write(path("no_hash.yaml"), without).expect("write");
        let run = xacro(&[
            &format!("-o{}", path("no_hash.urdf").display()),
            &format!("kinematics_params:={}", path("no_hash.yaml").display()),
        ]);
        assert!(!run.status.success());
        assert!(
            text(&run.stderr).contains("The yaml dictionary has no key 'hash'"),
            "{}",
            text(&run.stderr)
        );
    }
}
