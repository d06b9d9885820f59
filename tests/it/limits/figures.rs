//! Figures: an image beyond the memory budget, a mesh nested 30000 deep.

use super::*;

#[test]
fn render_refuses_an_image_beyond_the_memory_budget_and_non_finite_angles() {
    let dir = tempfile::tempdir().expect("temp dir");
    let figure = dir.path().join("fig.png");
    let out = axiscal(&[
        "render",
        "--width",
        "16384",
        "--height",
        "16384",
        "-o",
        path_str(&figure),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    if out.status.code() == Some(4) {
        eprintln!("no Vulkan adapter here: the image-size check was not run");
    } else {
        assert_eq!(out.status.code(), Some(1), "{stderr}");
        assert!(
            stderr.contains(&format!("limit of {} pixels", limits::MAX_IMAGE_PIXELS))
                || stderr.contains("pixels a side"),
            "{stderr}"
        );
    }
    assert!(!figure.exists());
    refused(
        &[
            "render",
            "--q-deg",
            "nan,0,0,0,0,0",
            "-o",
            path_str(&figure),
        ],
        &["not a finite number"],
    );
}

#[test]
fn a_collada_mesh_nested_30000_deep_is_a_warning_not_a_stack_overflow() {
    // In UTF-8 and in both UTF-16s (which mesh-loader decodes by their byte-order mark: the
    // depth check once read only UTF-8, and a UTF-16 file overflowed the stack).
    let text = format!(
        "<?xml version=\"1.0\"?>\n<COLLADA version=\"1.4.1\">\n<library_visual_scenes><visual_scene id=\"s\">{}{}</visual_scene></library_visual_scenes>\n</COLLADA>\n",
        "<node>".repeat(30_000),
        "</node>".repeat(30_000)
    );
    let utf16 = |bom: [u8; 2], unit: fn(u16) -> [u8; 2]| {
        let mut bytes = bom.to_vec();
        bytes.extend(text.encode_utf16().flat_map(unit));
        bytes
    };
    let encodings = [
        ("UTF-8", text.clone().into_bytes()),
        ("UTF-16LE", utf16([0xFF, 0xFE], u16::to_le_bytes)),
        ("UTF-16BE", utf16([0xFE, 0xFF], u16::to_be_bytes)),
    ];
    for (encoding, bytes) in encodings {
        let dir = tempfile::tempdir().expect("temp dir");
        std::fs::write(dir.path().join("deep.dae"), bytes).expect("write");
        let model = dir.path().join("arm.urdf");
        std::fs::write(
            &model,
            r#"<robot name="arm">
  <link name="base"/>
  <link name="tip"><visual><geometry><mesh filename="deep.dae"/></geometry></visual></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="tip"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"#,
        )
        .expect("write");
        let figure = dir.path().join("fig.png");
        let out = axiscal(&[
            "render",
            "--model",
            path_str(&model),
            "--width",
            "64",
            "--height",
            "48",
            "-o",
            path_str(&figure),
        ]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        if out.status.code() == Some(4) {
            eprintln!("no Vulkan adapter here: {stderr}");
            return;
        }
        assert_eq!(out.status.code(), Some(0), "{encoding}: {stderr}");
        assert!(
            stderr.contains("deep.dae")
                && stderr.contains("line 3: <node> is nested more than 256"),
            "{encoding}: {stderr}"
        );
        assert!(figure.is_file(), "{encoding}");
    }
}
