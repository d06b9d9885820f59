//! xacro templates in: a published template expands to its published expansion, and args,
//! conditionals and `$(find)` work as xacro's own do.

use std::path::{Path, PathBuf};

use axiscal::robot::{PackageFinder, RobotModel, XacroInputs, load_model, load_urdf, parse_urdf};

fn root(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

const PR2: &str = "tests/data/xacro/test/robots/pr2/pr2.urdf.xacro";
const PR2_GOLDEN: &str = "tests/data/xacro/test/robots/pr2/pr2_1.11.4.xml";

/// Same links and joints, and every link in the same place at a few configurations: to
/// `mm` and `rad`.
fn same_robot(a: &RobotModel, b: &RobotModel, mm: f64, rad: f64) {
    let names = |m: &RobotModel| {
        let mut links: Vec<String> = m.urdf.links.iter().map(|l| l.name.clone()).collect();
        let mut joints: Vec<String> = m.urdf.joints.iter().map(|j| j.name.clone()).collect();
        links.sort();
        joints.sort();
        (links, joints)
    };
    assert_eq!(names(a), names(b));
    let chain = |m: &RobotModel| -> Vec<String> {
        m.chain.joints().iter().map(|j| j.name.clone()).collect()
    };
    assert_eq!(chain(a), chain(b));
    for q in [
        vec![0.0; 8],
        vec![10.0, -20.0, 30.0, -40.0, 50.0, -60.0, 70.0, 15.0],
    ] {
        let (pa, pb) = (a.chain.poses(&q), b.chain.poses(&q));
        for link in &a.urdf.links {
            let (x, y) = (
                pa.get(&link.name).expect("a"),
                pb.get(&link.name).expect("b"),
            );
            assert!(
                (x.translation.vector - y.translation.vector).norm() < mm
                    && x.rotation.angle_to(&y.rotation) < rad,
                "link {}: {} mm, {} rad",
                link.name,
                (x.translation.vector - y.translation.vector).norm(),
                x.rotation.angle_to(&y.rotation)
            );
        }
    }
    for (ja, jb) in a.urdf.joints.iter().map(|j| {
        (
            j,
            b.urdf
                .joints
                .iter()
                .find(|k| k.name == j.name)
                .expect("joint"),
        )
    }) {
        assert_eq!(
            format!("{:?}", ja.joint_type),
            format!("{:?}", jb.joint_type),
            "{}",
            ja.name
        );
        assert_eq!(*ja.axis.xyz, *jb.axis.xyz, "{}", ja.name);
    }
}

#[test]
fn the_published_pr2_template_expands_to_its_published_expansion() {
    let golden = load_urdf(&root(PR2_GOLDEN)).expect("the golden expansion is a URDF");
    // $(find xacro) through the package folder given ...
    let given = XacroInputs {
        args: Vec::new(),
        packages: PackageFinder::new(&[("xacro".to_string(), root("tests/data/xacro"))]),
        tip: None,
    };
    let expanded = load_model(&root(PR2), &given).expect("expands");
    // The golden file is xacro 1.11.4's output, which wrote Python 2's str() of each float:
    // 12 significant digits (pi/2 as 1.57079632679), so it is only that close.
    let (mm, rad) = (1e-6, 1e-10);
    same_robot(&expanded, &golden, mm, rad);
    assert_eq!(expanded.source, root(PR2));
    assert!(expanded.text.contains("<robot"));
    // ... and through the folder of that name holding the template.
    let found = load_urdf(&root(PR2)).expect("expands without being told where xacro is");
    same_robot(&found, &golden, mm, rad);
    assert!(
        golden.urdf.joints.len() > 80,
        "{}",
        golden.urdf.joints.len()
    );
}

const TEMPLATE: &str = r#"<?xml version="1.0"?>
<robot name="arm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="upper" default="0.4"/>
  <xacro:arg name="with_tool" default="false"/>
  <xacro:property name="base_h" value="0.1"/>
  <xacro:macro name="revolute" params="name parent child z">
    <joint name="${name}" type="revolute">
      <parent link="${parent}"/><child link="${child}"/>
      <origin xyz="0 0 ${z}" rpy="0 ${pi/2} 0"/>
      <axis xyz="0 0 1"/>
      <limit effort="1" lower="-3" upper="3" velocity="1"/>
    </joint>
  </xacro:macro>
  <link name="base"/><link name="l1"/><link name="l2"/>
  <xacro:revolute name="j1" parent="base" child="l1" z="${base_h}"/>
  <xacro:revolute name="j2" parent="l1" child="l2" z="$(arg upper)"/>
  <xacro:if value="$(arg with_tool)">
    <link name="tool"/>
    <joint name="tool_joint" type="fixed"><parent link="l2"/><child link="tool"/></joint>
  </xacro:if>
  <xacro:unless value="$(arg with_tool)">
    <link name="no_tool"/>
    <joint name="no_tool_joint" type="fixed"><parent link="l2"/><child link="no_tool"/></joint>
  </xacro:unless>
  <xacro:include filename="$(find extras)/extra.xacro"/>
</robot>
"#;

#[test]
fn args_conditionals_macros_and_find_expand() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("arm.urdf.xacro");
    std::fs::write(&path, TEMPLATE).expect("write");
    let extras = dir.path().join("somewhere/extras");
    std::fs::create_dir_all(&extras).expect("dir");
    std::fs::write(
        extras.join("extra.xacro"),
        r#"<robot xmlns:xacro="http://www.ros.org/wiki/xacro"><link name="extra"/><joint name="extra_joint" type="fixed"><parent link="base"/><child link="extra"/></joint></robot>"#,
    )
    .expect("write");
    let packages = PackageFinder::new(&[("extras".to_string(), extras.clone())]);
    let defaults = load_model(
        &path,
        &XacroInputs {
            args: Vec::new(),
            packages: packages.clone(),
            tip: None,
        },
    )
    .expect("expands");
    let expected = r#"<robot name="arm">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="no_tool"/><link name="extra"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 1.5707963267948966 0"/><axis xyz="0 0 1"/>
    <limit effort="1" lower="-3" upper="3" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.4" rpy="0 1.5707963267948966 0"/><axis xyz="0 0 1"/>
    <limit effort="1" lower="-3" upper="3" velocity="1"/></joint>
  <joint name="no_tool_joint" type="fixed"><parent link="l2"/><child link="no_tool"/></joint>
  <joint name="extra_joint" type="fixed"><parent link="base"/><child link="extra"/></joint>
</robot>"#;
    let expected_model = parse_urdf(expected, Path::new("expected.urdf")).expect("parses");
    same_robot(&defaults, &expected_model, 1e-9, 1e-12);
    let given = load_model(
        &path,
        &XacroInputs {
            args: vec![
                ("upper".to_string(), "0.55".to_string()),
                ("with_tool".to_string(), "true".to_string()),
            ],
            packages,
            tip: None,
        },
    )
    .expect("expands");
    let expected = expected
        .replace("0 0 0.4", "0 0 0.55")
        .replace("no_tool", "tool");
    let expected_model = parse_urdf(&expected, Path::new("expected.urdf")).expect("parses");
    same_robot(&given, &expected_model, 1e-9, 1e-12);
    // A package nobody can find is a clear error that says how else to expand it.
    let e = load_model(&path, &XacroInputs::default()).expect_err("extras is nowhere");
    let text = e.to_string();
    assert!(text.contains("extras"), "{text}");
    assert!(
        text.contains("xacro ") && text.contains("> robot.urdf"),
        "{text}"
    );
}

/// Every command that reads a model takes --xacro-arg and --package-path, and finds
/// `$(find)` packages on AMENT_PREFIX_PATH as meshes are found.
#[cfg(feature = "cli")]
#[test]
fn plan_and_simulate_expand_a_template_with_args_and_packages() {
    use std::process::Command;
    let dir = tempfile::tempdir().expect("temp dir");
    let template = dir.path().join("arm.urdf.xacro");
    std::fs::write(&template, TEMPLATE).expect("write");
    let prefix = dir.path().join("install");
    let extras = prefix.join("share/extras");
    std::fs::create_dir_all(&extras).expect("dir");
    std::fs::write(
        extras.join("extra.xacro"),
        r#"<robot xmlns:xacro="http://www.ros.org/wiki/xacro"><link name="extra"/><joint name="extra_joint" type="fixed"><parent link="base"/><child link="extra"/></joint></robot>"#,
    )
    .expect("write");
    let markers = dir.path().join("markers.json");
    std::fs::write(
        &markers,
        r#"{"name": "tool", "frame": "l2", "markers": [
            {"name": "A", "position_mm": [100, 0, 50]}, {"name": "B", "position_mm": [-100, 0, 50]},
            {"name": "C", "position_mm": [0, 80, 50]}, {"name": "D", "position_mm": [0, -60, 120]}]}"#,
    )
    .expect("write");
    let run = |command: &str, extra: &[&str], ament: Option<&Path>| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_axiscal"));
        c.args([command, "--model", template.to_str().expect("utf-8")])
            .args(extra)
            .env_remove("ROS_PACKAGE_PATH")
            .env_remove("AMENT_PREFIX_PATH");
        if let Some(prefix) = ament {
            c.env("AMENT_PREFIX_PATH", prefix);
        }
        c.output().expect("runs")
    };
    let plan_args = [
        "--markers",
        markers.to_str().expect("utf-8"),
        "--joints",
        "1,2",
        "--home-deg",
        "0,0",
    ];
    // $(find extras) is nowhere without a package path ...
    let out = run("plan", &plan_args, None);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("package 'extras' not found"), "{stderr}");
    // ... is found on AMENT_PREFIX_PATH, or where --package-path says.
    let by_ament = run("plan", &plan_args, Some(&prefix));
    assert!(
        by_ament.status.success(),
        "{}",
        String::from_utf8_lossy(&by_ament.stderr)
    );
    let given = format!("extras={}", extras.display());
    let mut with_arg = plan_args.to_vec();
    with_arg.extend(["--package-path", &given, "--xacro-arg", "upper:=0.9"]);
    let longer = run("plan", &with_arg, None);
    assert!(
        longer.status.success(),
        "{}",
        String::from_utf8_lossy(&longer.stderr)
    );
    // The arg took effect: a longer upper arm moves the markers along joint 1's axis, away
    // from the point the bound is given at (the axis' point nearest the origin).
    let point_std = |out: &std::process::Output| -> f64 {
        let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
        let line = stdout
            .lines()
            .find(|l| l.trim_start().starts_with("joint      1"))
            .unwrap_or_else(|| panic!("no joint 1 row: {stdout}"))
            .to_owned();
        line.split('|')
            .nth(1)
            .and_then(|cell| cell.split_whitespace().nth(1))
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("no point std in '{line}'"))
    };
    assert!(
        point_std(&longer) > 1.5 * point_std(&by_ament),
        "{} vs {}",
        point_std(&longer),
        point_std(&by_ament)
    );
    // simulate takes the same.
    let csv = dir.path().join("m.csv");
    let mut simulate_args = vec![
        "--markers",
        markers.to_str().expect("utf-8"),
        "--joints",
        "1,2",
        "--home-deg",
        "0,0",
        "-o",
        csv.to_str().expect("utf-8"),
    ];
    simulate_args.extend(["--package-path", &given, "--xacro-arg", "upper:=0.9"]);
    let simulated = run("simulate", &simulate_args, None);
    assert!(
        simulated.status.success(),
        "{}",
        String::from_utf8_lossy(&simulated.stderr)
    );
    assert!(csv.is_file());
}
