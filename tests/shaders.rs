//! Every WGSL file in shaders/ parses and validates with naga, as wgpu will see it.

mod common;

#[test]
fn every_shader_validates() {
    let folder = common::repo("shaders");
    let mut checked = 0;
    for entry in std::fs::read_dir(&folder).expect("shaders/ exists") {
        let path = entry.expect("entry").path();
        if path.extension().and_then(|e| e.to_str()) != Some("wgsl") {
            continue;
        }
        let source = std::fs::read_to_string(&path).expect("readable");
        let module = naga::front::wgsl::parse_str(&source)
            .unwrap_or_else(|e| panic!("{}: {}", path.display(), e.emit_to_string(&source)));
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{}: {}", path.display(), e.emit_to_string(&source)));
        for entry_point in ["vs_main", "fs_main"] {
            assert!(
                module.entry_points.iter().any(|e| e.name == entry_point),
                "{}: no {entry_point}",
                path.display()
            );
        }
        checked += 1;
    }
    assert_eq!(checked, 3, "mesh.wgsl, ghost.wgsl and overlay.wgsl");
}
