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
        base_to_measurement: Isometry3::from_parts(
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
        &scenario.base_to_measurement,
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
