//! The renderer uploads a user mesh once: a scene rebuilt at other joint angles, or filtered
//! to other layers (what the viewer's keys do), draws the GPU copy already there; a mesh no
//! scene or library holds any longer leaves the cache.

use axiscal::figure::scene::Layer;
use axiscal::figure::sources::{SourcePaths, Sources};
use axiscal::render::Renderer;

const TETRAHEDRON: &str = "solid t
facet normal 0 0 -1
 outer loop
  vertex 0 0 0
  vertex 0 0.1 0
  vertex 0.1 0 0
 endloop
endfacet
facet normal 0 -1 0
 outer loop
  vertex 0 0 0
  vertex 0.1 0 0
  vertex 0 0 0.1
 endloop
endfacet
facet normal -1 0 0
 outer loop
  vertex 0 0 0
  vertex 0 0 0.1
  vertex 0 0.1 0
 endloop
endfacet
facet normal 1 1 1
 outer loop
  vertex 0.1 0 0
  vertex 0 0.1 0
  vertex 0 0 0.1
 endloop
endfacet
endsolid t
";

/// A two-joint robot whose three links share one mesh file and have one of their own.
fn robot(dir: &std::path::Path) -> std::path::PathBuf {
    std::fs::write(dir.join("shared.stl"), TETRAHEDRON).expect("stl");
    std::fs::write(dir.join("own.stl"), TETRAHEDRON.replace("0.1", "0.2")).expect("stl");
    let visual =
        |file: &str| format!(r#"<visual><geometry><mesh filename="{file}"/></geometry></visual>"#);
    let joint = |name: &str, parent: &str, child: &str| {
        format!(
            r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>
               <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>"#
        )
    };
    let urdf = format!(
        r#"<robot name="shared_meshes">
             <link name="base">{}</link><link name="upper">{}</link><link name="lower">{}{}</link>
             {}{}
           </robot>"#,
        visual("shared.stl"),
        visual("shared.stl"),
        visual("shared.stl"),
        visual("own.stl"),
        joint("j1", "base", "upper"),
        joint("j2", "upper", "lower"),
    );
    let path = dir.join("robot.urdf");
    std::fs::write(&path, urdf).expect("urdf");
    path
}

#[test]
fn layer_toggles_and_joint_turns_upload_no_mesh_again() {
    let dir = tempfile::tempdir().expect("temp dir");
    let paths = SourcePaths {
        model: Some(robot(dir.path())),
        ..SourcePaths::default()
    };
    let sources = Sources::load(&paths).expect("loads");
    // A device of its own: the shared one uploads the other tests' meshes meanwhile, and this
    // test counts uploads.
    let renderer = Renderer::new().expect("a Vulkan adapter (install mesa-vulkan-drivers)");
    let before = renderer.mesh_uploads();
    let uploads = || renderer.mesh_uploads() - before;

    let (scene, warnings) = sources.scene(&[0.0, 0.0], 1.0);
    assert!(warnings.is_empty(), "{warnings:?}");
    let _all = renderer.prepare(&scene.filtered(&Layer::ALL));
    assert_eq!(uploads(), 2, "two distinct mesh files, four visuals");

    // The viewer's layer keys: hide the robot, show it again.
    let _hidden = renderer.prepare(&scene.filtered(&[Layer::Nominal, Layer::Grid]));
    let _shown = renderer.prepare(&scene.filtered(&Layer::ALL));
    assert_eq!(uploads(), 2, "a layer toggle uploads nothing");

    // The viewer's joint keys rebuild the scene at other angles.
    let (turned, _) = sources.scene(&[30.0, -45.0], 1.0);
    let _turned = renderer.prepare(&turned);
    assert_eq!(
        uploads(),
        2,
        "a rebuilt scene draws the meshes already uploaded"
    );

    // Reloaded files are new meshes; the old ones leave the cache once nothing holds them.
    drop((scene, turned, sources));
    let reloaded = Sources::load(&paths).expect("loads again");
    let (scene, _) = reloaded.scene(&[0.0, 0.0], 1.0);
    let _again = renderer.prepare(&scene);
    assert_eq!(uploads(), 4, "a reload uploads its meshes");
}
