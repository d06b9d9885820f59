//! Every shader the renderer loads parses and validates with naga, exactly as wgpu is given it
//! (mesh.wgsl, xray.wgsl and ghost.wgsl with lit_prelude.wgsl before them), and every WGSL file in
//! shaders/ is part of one of them.

use crate::common;

use axiscal::render::{GHOST_SHADER, MESH_SHADER, OVERLAY_SHADER, XRAY_SHADER};

#[test]
fn every_shader_validates() {
    let loaded = [
        ("mesh.wgsl", MESH_SHADER),
        ("ghost.wgsl", GHOST_SHADER),
        ("xray.wgsl", XRAY_SHADER),
        ("overlay.wgsl", OVERLAY_SHADER),
    ];
    for (name, source) in loaded {
        let module = naga::front::wgsl::parse_str(source)
            .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
        for entry_point in ["vs_main", "fs_main"] {
            assert!(
                module.entry_points.iter().any(|e| e.name == entry_point),
                "{name}: no {entry_point}"
            );
        }
    }

    let folder = common::repo("shaders");
    let mut files = 0;
    for entry in std::fs::read_dir(&folder).expect("shaders/ exists") {
        let path = entry.expect("entry").path();
        if path.extension().and_then(|e| e.to_str()) != Some("wgsl") {
            continue;
        }
        let text = std::fs::read_to_string(&path).expect("readable");
        assert!(
            loaded.iter().any(|(_, source)| source.contains(&text)),
            "{}: loaded by no pipeline, so not validated",
            path.display()
        );
        files += 1;
    }
    assert_eq!(
        files, 5,
        "mesh.wgsl, xray.wgsl, ghost.wgsl, overlay.wgsl and lit_prelude.wgsl"
    );
}
