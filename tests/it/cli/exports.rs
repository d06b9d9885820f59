//! `solve` writing a calibrated URDF and the calibration YAML, and reading a xacro model.

use super::*;

#[test]
fn solve_exports_a_calibrated_urdf_that_reads_back() {
    let dir = tempfile::tempdir().expect("temp dir");
    let urdf = dir.path().join("calibrated.urdf");
    let out = axiscal(&[
        "solve",
        bundled().to_str().expect("utf-8"),
        "--model",
        "models/motoman_aid810.urdf",
        "--export-urdf",
        urdf.to_str().expect("utf-8"),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let written = std::fs::read_to_string(&urdf).expect("written");
    assert!(written.contains("<robot name=\"motoman_aid810\">"));
    let out = axiscal(&[
        "solve",
        bundled().to_str().expect("utf-8"),
        "--export-urdf",
        "x.urdf",
    ]);
    assert!(!out.status.success());
    assert!(text(&out.stderr).contains("--model"));
}

#[test]
fn solve_exports_the_calibration_yaml() {
    let dir = tempfile::tempdir().expect("temp dir");
    let yaml = dir.path().join("kinematics.yaml");
    let report = dir.path().join("report.json");
    let out = axiscal(&[
        "solve",
        bundled().to_str().expect("utf-8"),
        "--model",
        "models/motoman_aid810.urdf",
        "-o",
        report.to_str().expect("utf-8"),
        "--export-yaml",
        yaml.to_str().expect("utf-8"),
        "--yaml-style",
        "ur",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let written = std::fs::read_to_string(&yaml).expect("written");
    assert!(
        written.contains("\nkinematics:\n  # joint_1\n  shoulder:\n"),
        "{written}"
    );
    assert!(
        written.contains(&format!("# Report: {}", report.display())),
        "{written}"
    );
    // Not over an existing file without --force, and not without a model.
    let again = axiscal(&[
        "solve",
        bundled().to_str().expect("utf-8"),
        "--model",
        "models/motoman_aid810.urdf",
        "--export-yaml",
        yaml.to_str().expect("utf-8"),
    ]);
    assert!(!again.status.success());
    assert!(text(&again.stderr).contains("already exists"));
    let out = axiscal(&[
        "solve",
        bundled().to_str().expect("utf-8"),
        "--export-yaml",
        "x.yaml",
    ]);
    assert!(!out.status.success());
    assert!(text(&out.stderr).contains("--model"));
}

#[cfg(feature = "xacro")]
#[test]
fn solve_takes_a_xacro_model_with_its_args() {
    let dir = tempfile::tempdir().expect("temp dir");
    // A xacro template with an arg: the AID 810 with its upper arm set by `upper`.
    let urdf = std::fs::read_to_string("models/motoman_aid810.urdf").expect("model");
    let template = urdf
        .replacen(
            "<robot name=\"motoman_aid810\">",
            "<robot name=\"motoman_aid810\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n  <xacro:arg name=\"upper\" default=\"0.5\"/>",
            1,
        )
        .replacen("xyz=\"0.0 0.67 0.0\"", "xyz=\"0.0 $(arg upper) 0.0\"", 1);
    assert_ne!(template, urdf);
    let xacro = dir.path().join("aid810.urdf.xacro");
    std::fs::write(&xacro, template).expect("write");
    let calibrated = dir.path().join("calibrated.urdf");
    let out = axiscal(&[
        "solve",
        bundled().to_str().expect("utf-8"),
        "--model",
        xacro.to_str().expect("utf-8"),
        "--xacro-arg",
        "upper:=0.67",
        "--export-urdf",
        calibrated.to_str().expect("utf-8"),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    // With the real upper arm the nominal table is the bundled model's.
    assert!(stdout.contains("nominal from"), "{stdout}");
    assert!(
        std::fs::read_to_string(&calibrated)
            .expect("written")
            .contains("axiscal: joint 'joint_3' calibrated")
    );
    let out = axiscal(&[
        "solve",
        bundled().to_str().expect("utf-8"),
        "--model",
        xacro.to_str().expect("utf-8"),
        "--xacro-arg",
        "upper=0.67",
    ]);
    assert!(!out.status.success());
    assert!(
        text(&out.stderr).contains("name:=value"),
        "{}",
        text(&out.stderr)
    );
    let lost = dir.path().join("lost.urdf.xacro");
    std::fs::write(
        &lost,
        r#"<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro"><xacro:include filename="$(find nowhere_pkg)/arm.xacro"/></robot>"#,
    )
    .expect("write");
    let out = axiscal(&[
        "solve",
        bundled().to_str().expect("utf-8"),
        "--model",
        lost.to_str().expect("utf-8"),
    ]);
    assert!(!out.status.success());
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("nowhere_pkg") && stderr.contains("--package-path NAME=DIR"),
        "{stderr}"
    );
    assert!(stderr.contains("> robot.urdf"), "{stderr}");
}
