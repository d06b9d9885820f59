//! Robot models: absurd URDF numbers, deep nesting, long chains, endless inputs.

use super::*;

#[cfg(feature = "cli")]
/// The bundled AID 810 with the first `from` in its joints replaced by `to`.
fn edited_model(dir: &Path, name: &str, from: &str, to: &str) -> PathBuf {
    let text = std::fs::read_to_string(common::repo("models/motoman_aid810.urdf")).expect("urdf");
    let (links, joints) = text.split_at(text.find("<joint").expect("a joint"));
    assert!(
        joints.contains(from),
        "the bundled model's joints have {from}"
    );
    let path = dir.join(name);
    std::fs::write(&path, format!("{links}{}", joints.replacen(from, to, 1))).expect("write");
    path
}

#[cfg(feature = "cli")]
#[test]
fn non_finite_or_absurd_urdf_numbers_are_refused_where_they_are_read() {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = std::fs::read_to_string(common::repo("models/motoman_aid810.urdf")).expect("urdf");
    let axis = text
        .lines()
        .find(|l| l.contains("<axis xyz="))
        .expect("an axis")
        .trim()
        .to_string();
    // A joint's origin: the first origin after the first joint.
    let joints = &text[text.find("<joint").expect("a joint")..];
    let origin = joints
        .lines()
        .find(|l| l.contains("<origin xyz=") && l.contains("rpy"))
        .expect("an origin")
        .trim()
        .to_string();
    let bundled = common::bundled_csv();
    for (name, from, to, expected) in [
        (
            "nan_axis.urdf",
            axis.as_str(),
            r#"<axis xyz="nan 0 1"/>"#,
            "<axis xyz> holding NaN",
        ),
        (
            "nan_origin.urdf",
            origin.as_str(),
            r#"<origin xyz="NaN 0 0" rpy="0 0 0"/>"#,
            "<origin xyz> of NaN m",
        ),
        (
            "far_origin.urdf",
            origin.as_str(),
            r#"<origin xyz="1e306 0 0" rpy="0 0 0"/>"#,
            "beyond +-1e6 m",
        ),
        (
            "turned_origin.urdf",
            origin.as_str(),
            r#"<origin xyz="0 0 0" rpy="0 1e300 0"/>"#,
            "<origin rpy>",
        ),
    ] {
        let model = edited_model(dir.path(), name, from, to);
        refused(
            &["solve", path_str(&bundled), "--model", path_str(&model)],
            &[name, expected],
        );
    }
}

#[cfg(feature = "cli")]
#[test]
fn a_urdf_nested_20000_deep_is_an_error_not_a_stack_overflow() {
    let dir = tempfile::tempdir().expect("temp dir");
    let deep = format!(
        "<robot name=\"deep\">\n<link name=\"a\">{}{}</link>\n</robot>\n",
        "<visual>".repeat(20_000),
        "</visual>".repeat(20_000)
    );
    let path = dir.path().join("deep.urdf");
    std::fs::write(&path, deep).expect("write");
    refused(
        &[
            "solve",
            path_str(&common::bundled_csv()),
            "--model",
            path_str(&path),
        ],
        &[
            "deep.urdf",
            &format!("nested more than {} elements deep", limits::MAX_XML_DEPTH),
        ],
    );
    refused(
        &["plan", "--model", path_str(&path)],
        &[&format!("nested more than {}", limits::MAX_XML_DEPTH)],
    );
}

#[test]
fn a_chain_of_20000_joints_is_followed_to_its_end() {
    // 19,998 fixed joints, then two revolute ones: the chain search recursed per joint and
    // gave up silently at depth 10,000, so the model had "no revolute joint".
    let count = 20_000;
    let mut urdf = String::from("<robot name=\"long\">\n");
    for i in 0..=count {
        urdf.push_str(&format!("<link name=\"l{i}\"/>\n"));
    }
    for i in 0..count {
        let kind = if i >= count - 2 { "revolute" } else { "fixed" };
        urdf.push_str(&format!(
            "<joint name=\"j{i}\" type=\"{kind}\"><parent link=\"l{i}\"/><child link=\"l{}\"/>\
             <origin xyz=\"0 0 0.001\" rpy=\"0 0 0\"/><axis xyz=\"0 0 1\"/>\
             <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n",
            i + 1
        ));
    }
    urdf.push_str("</robot>\n");
    let model = axiscal::robot::parse_urdf(&urdf, Path::new("long.urdf")).expect("a long chain");
    let names = common::joint_names(&model);
    assert_eq!(names, ["j19998", "j19999"]);
}

#[cfg(feature = "xacro")]
#[test]
fn an_included_xacro_file_nested_30000_deep_or_an_endless_include_chain_is_an_error() {
    use axiscal::robot::{XacroInputs, load_model};
    let dir = tempfile::tempdir().expect("temp dir");
    let header =
        "<?xml version=\"1.0\"?>\n<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">";
    let write = |name: &str, body: &str| {
        let path = dir.path().join(name);
        std::fs::write(&path, format!("{header}\n{body}\n</robot>\n")).expect("write");
        path
    };
    // The template is shallow; the file it includes overflowed xmltree's stack (an abort).
    write(
        "deep.xacro",
        &("<a>".repeat(30_000) + &"</a>".repeat(30_000)),
    );
    let main = write(
        "main.urdf.xacro",
        "<xacro:include filename=\"deep.xacro\"/><link name=\"base\"/>",
    );
    let error = load_model(&main, &XacroInputs::default()).expect_err("too deep");
    let message = error.to_string();
    assert!(
        message.contains("deep.xacro")
            && message.contains(&format!(
                "nested more than {} elements deep",
                limits::MAX_XML_DEPTH
            )),
        "{message}"
    );
    // An included file that never ends was read until memory ran out.
    let endless = write(
        "endless.urdf.xacro",
        "<xacro:include filename=\"/dev/zero\"/><link name=\"base\"/>",
    );
    let error = load_model(&endless, &XacroInputs::default()).expect_err("no text");
    assert!(error.to_string().contains("NUL byte"), "{error}");
    // 300 files each including the next: xacro-rs's expansion depth ends the chain.
    for i in 0..300 {
        write(
            &format!("c{i}.xacro"),
            &format!("<xacro:include filename=\"c{}.xacro\"/>", i + 1),
        );
    }
    write("c300.xacro", "<link name=\"tip\"/>");
    let chain = write(
        "chain.urdf.xacro",
        "<xacro:include filename=\"c0.xacro\"/><link name=\"base\"/>",
    );
    let error = load_model(&chain, &XacroInputs::default()).expect_err("too long a chain");
    assert!(error.to_string().contains("recursion limit"), "{error}");
}

#[cfg(feature = "cli")]
#[test]
fn endless_inputs_are_refused_at_once_not_after_a_gigabyte() {
    // A text file with no line end is refused at its first line past MAX_LINE_BYTES (before,
    // /dev/zero was held up to MAX_FILE_BYTES, 1 GiB); a text read whole at its first NUL.
    let start = Instant::now();
    refused(
        &["solve", "/dev/zero"],
        &[
            "/dev/zero:1",
            &format!(
                "more than the limit of {} bytes long",
                limits::MAX_LINE_BYTES
            ),
        ],
    );
    refused(
        &[
            "solve",
            path_str(&common::bundled_csv()),
            "--model",
            "/dev/zero",
        ],
        &["/dev/zero", "NUL byte"],
    );
    refused(
        &["compare", "/dev/zero", "/dev/zero"],
        &["/dev/zero", "NUL byte"],
    );
    assert!(
        start.elapsed() < Duration::from_secs(20),
        "{:?}",
        start.elapsed()
    );
}

#[test]
fn an_effective_sample_count_beyond_the_limit_is_refused_at_its_line() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("weights.csv");
    std::fs::write(
        &path,
        "joint,pose,marker,effective_samples,x,y,z\n3,0,A,1,0,0,0\n3,0,B,1e9,1,0,0\n",
    )
    .expect("write");
    let error = read_measurements(&path).expect_err("1e9 samples");
    assert_eq!(error.line, Some(3), "{error}");
    assert!(
        error.message.contains("limits::MAX_EFFECTIVE_SAMPLES"),
        "{error}"
    );
}
