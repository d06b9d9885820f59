//! URDF mesh visuals: STL, OBJ and COLLADA files found through relative, file:// and
//! package:// names, drawn where they are; missing and broken files are warnings.

use crate::common;

use axiscal::figure::Warning;
use axiscal::figure::framing::{View, frame_camera};
use axiscal::figure::meshes::MeshError;
use axiscal::figure::meshes::MeshLibrary;
use axiscal::figure::scene::{Geometry, Layer};
use axiscal::robot::{PackageFinder, load_urdf};
use common::{mesh_figure, renderer};
use glam::Vec3;

/// A binary STL of the axis-aligned box [lo, hi], 12 triangles.
fn stl_box(lo: [f32; 3], hi: [f32; 3]) -> Vec<u8> {
    let corner = |i: usize| {
        [
            if i & 1 == 0 { lo[0] } else { hi[0] },
            if i & 2 == 0 { lo[1] } else { hi[1] },
            if i & 4 == 0 { lo[2] } else { hi[2] },
        ]
    };
    let faces = [
        [0, 2, 1],
        [1, 2, 3],
        [4, 5, 6],
        [5, 7, 6],
        [0, 1, 4],
        [1, 5, 4],
        [2, 6, 3],
        [3, 6, 7],
        [0, 4, 2],
        [2, 4, 6],
        [1, 3, 5],
        [3, 7, 5],
    ];
    let mut out = vec![0u8; 80];
    out.extend((faces.len() as u32).to_le_bytes());
    for face in faces {
        out.extend([0f32; 3].iter().flat_map(|v| v.to_le_bytes()));
        for i in face {
            out.extend(corner(i).iter().flat_map(|v| v.to_le_bytes()));
        }
        out.extend([0u8; 2]);
    }
    out
}

const OBJ: &str = "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

const DAE: &str = r##"<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <library_geometries>
    <geometry id="tri" name="tri">
      <mesh>
        <source id="tri-positions">
          <float_array id="tri-positions-array" count="9">0 0 0 0.1 0 0 0 0.1 0</float_array>
          <technique_common>
            <accessor source="#tri-positions-array" count="3" stride="3">
              <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
            </accessor>
          </technique_common>
        </source>
        <vertices id="tri-vertices"><input semantic="POSITION" source="#tri-positions"/></vertices>
        <triangles count="1"><input semantic="VERTEX" source="#tri-vertices" offset="0"/><p>0 1 2</p></triangles>
      </mesh>
    </geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="Scene"><node id="n"><instance_geometry url="#tri"/></node></visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#Scene"/></scene>
</COLLADA>
"##;

fn visual(name: &str, filename: &str, xyz: &str) -> String {
    format!(
        r#"<link name="{name}"><visual><origin xyz="{xyz}" rpy="0 0 0"/><geometry><mesh filename="{filename}"/></geometry>
           <material name="m_{name}"><color rgba="0.9 0.1 0.1 1"/></material></visual></link>"#
    )
}

#[test]
fn meshes_load_from_every_kind_of_name_and_broken_ones_are_warnings() {
    let dir = tempfile::tempdir().expect("temp dir");
    let robot_dir = dir.path().join("robot");
    let package = dir.path().join("ros/tool_pkg");
    std::fs::create_dir_all(robot_dir.join("meshes")).expect("dir");
    std::fs::create_dir_all(package.join("meshes")).expect("dir");
    std::fs::write(
        package.join("meshes/part.stl"),
        stl_box([-0.1, -0.1, -0.1], [0.1, 0.1, 0.1]),
    )
    .expect("stl");
    std::fs::write(robot_dir.join("meshes/tetra.obj"), OBJ).expect("obj");
    let dae = dir.path().join("triangle.dae");
    std::fs::write(&dae, DAE).expect("dae");
    std::fs::write(
        robot_dir.join("meshes/broken.stl"),
        b"solid broken\nfacet normal\n",
    )
    .expect("broken");
    let links = [
        visual("base", "package://tool_pkg/meshes/part.stl", "0 0 0.5"),
        visual("a", "meshes/tetra.obj", "0.5 0 0"),
        visual("b", &format!("file://{}", dae.display()), "0 0.5 0"),
        visual("c", "meshes/missing.stl", "0 0 0"),
        visual("d", "meshes/broken.stl", "0 0 0"),
        visual("e", "package://nowhere/x.stl", "0 0 0"),
    ];
    let joints: String = ["a", "b", "c", "d", "e"]
        .iter()
        .enumerate()
        .map(|(i, child)| {
            format!(
                r#"<joint name="j{i}" type="revolute"><parent link="base"/><child link="{child}"/><axis xyz="0 0 1"/>
                   <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#
            )
        })
        .collect();
    let urdf = robot_dir.join("robot.urdf");
    std::fs::write(
        &urdf,
        format!("<robot name=\"meshy\">{}{joints}</robot>", links.join("")),
    )
    .expect("urdf");
    let model = load_urdf(&urdf).expect("loads");
    let ros_path = dir.path().join("ros");
    let library = MeshLibrary::new(
        &urdf,
        PackageFinder::default().with_ros_package_path(Some(ros_path.to_str().expect("utf-8"))),
    );
    assert_eq!(
        library
            .resolve("package://tool_pkg/meshes/part.stl")
            .expect("resolves"),
        package.join("meshes/part.stl")
    );
    assert_eq!(
        library.resolve("meshes/tetra.obj").expect("resolves"),
        robot_dir.join("meshes/tetra.obj")
    );
    // Without ROS a package may be a folder beside the URDF (pybullet's data ship this way).
    let beside = MeshLibrary::new(&urdf, PackageFinder::default());
    assert_eq!(
        beside
            .resolve("package://meshes/tetra.obj")
            .expect("resolves"),
        robot_dir.join("meshes/tetra.obj")
    );
    let explicit = MeshLibrary::new(
        &urdf,
        PackageFinder::new(&[("tool_pkg".into(), package.clone())]),
    );
    assert_eq!(
        explicit
            .resolve("package://tool_pkg/meshes/part.stl")
            .expect("resolves"),
        package.join("meshes/part.stl")
    );

    let (scene, warnings) = mesh_figure(&model, &library, &[]);
    let meshes: Vec<usize> = scene
        .items
        .iter()
        .filter_map(|i| match &i.geometry {
            Geometry::Mesh(m) => Some(m.indices.len() / 3),
            _ => None,
        })
        .collect();
    assert_eq!(
        meshes,
        vec![12, 4, 1],
        "STL box, OBJ tetrahedron, COLLADA triangle"
    );
    assert_eq!(warnings.len(), 3, "{warnings:#?}");
    let text: Vec<String> = warnings.iter().map(Warning::to_string).collect();
    assert!(text[0].contains("missing.stl") && text[0].contains("does not exist"));
    assert!(text[1].contains("broken.stl"));
    assert!(
        matches!(&warnings[2], Warning::MeshNotDrawn { reason: MeshError::UnknownPackage { package }, .. } if package == "nowhere"),
        "{:?}",
        warnings[2]
    );

    // The STL box is drawn where it is.
    let renderer = renderer();
    let scene = scene.filtered(&[Layer::Robot]);
    let camera = frame_camera(&scene, View::Iso, &Layer::ALL, 35.0, 4.0 / 3.0);
    let image = renderer.render(&scene, &camera, 400, 300).expect("renders");
    let radius = axiscal::render::scene_radius(&scene, &camera);
    let (x, y) = camera
        .project(Vec3::new(0.0, 0.0, 0.5), 400, 300, radius)
        .expect("in view");
    let p = image.pixel(x as u32, y as u32);
    assert!(
        p[0] > 100 && p[1] < 60 && p[2] < 60,
        "red STL box at ({x}, {y}): {p:?}"
    );
}

#[test]
fn a_description_with_hundreds_of_mesh_files_loads_and_draws() {
    // 300 links, each with its own STL, in a package folder: as large as published arms and
    // hands get (a chain of 6 revolute joints, the rest fixed: a chain is at most
    // limits::MAX_JOINTS long). Every mesh must load (no placeholder) and the frame must
    // come back.
    let dir = tempfile::tempdir().expect("temp dir");
    let package = dir.path().join("big_robot");
    std::fs::create_dir_all(package.join("meshes")).expect("dir");
    std::fs::create_dir_all(package.join("urdf")).expect("dir");
    let mut links = String::new();
    let mut joints = String::new();
    for i in 0..300 {
        std::fs::write(
            package.join(format!("meshes/link_{i}.stl")),
            stl_box([-0.01, -0.01, 0.0], [0.01, 0.01, 0.02]),
        )
        .expect("stl");
        links.push_str(&visual(
            &format!("l{i}"),
            &format!("package://big_robot/meshes/link_{i}.stl"),
            "0 0 0",
        ));
        if i > 0 {
            joints.push_str(&format!(
                r#"<joint name="j{i}" type="{}"><parent link="l{}"/><child link="l{i}"/><origin xyz="0 0 0.02" rpy="0 0.01 0"/>
                   <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#,
                if i <= 6 { "revolute" } else { "fixed" },
                i - 1
            ));
        }
    }
    let urdf = package.join("urdf/big.urdf");
    std::fs::write(
        &urdf,
        format!("<robot name=\"big\">{links}{joints}</robot>"),
    )
    .expect("urdf");
    let started = std::time::Instant::now();
    let model = load_urdf(&urdf).expect("loads");
    assert_eq!(model.chain.len(), 6);
    let library = MeshLibrary::new(&urdf, PackageFinder::default());
    let (scene, warnings) = mesh_figure(&model, &library, &[]);
    assert!(
        warnings.is_empty(),
        "{} warnings, first {:?}",
        warnings.len(),
        warnings.first()
    );
    let meshes = scene
        .items
        .iter()
        .filter(|i| matches!(i.geometry, Geometry::Mesh(_)))
        .count();
    assert_eq!(meshes, 300);
    let renderer = renderer();
    let scene = scene.filtered(&[Layer::Robot]);
    let camera = frame_camera(&scene, View::Side, &Layer::ALL, 35.0, 4.0 / 3.0);
    let image = renderer.render(&scene, &camera, 320, 240).expect("renders");
    assert!(
        image
            .rgba
            .chunks(4)
            .filter(|p| p[0] > 150 && p[1] < 80)
            .count()
            > 100,
        "the links are drawn"
    );
    println!("300 mesh files loaded and drawn in {:?}", started.elapsed());
}

#[test]
fn a_mesh_scaled_beyond_reason_is_a_warning_and_the_robot_is_still_framed() {
    // A slip of the URDF's author (scale="1e30 1e30 1e30"): before, the camera framed the
    // 1e30 m box, the robot shrank to nothing and the figure came out empty, with exit 0.
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(
        dir.path().join("box.stl"),
        stl_box([-0.1, -0.1, -0.1], [0.1, 0.1, 0.1]),
    )
    .expect("stl");
    let huge = r#"<link name="huge"><visual><origin xyz="0.5 0 0" rpy="0 0 0"/><geometry><mesh filename="box.stl" scale="1e30 1e30 1e30"/></geometry></visual></link>"#;
    let urdf = dir.path().join("robot.urdf");
    std::fs::write(
        &urdf,
        format!(
            r#"<robot name="slip">{}{huge}<joint name="j" type="revolute"><parent link="base"/><child link="huge"/>
               <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#,
            visual("base", "box.stl", "0 0 0")
        ),
    )
    .expect("urdf");
    let model = load_urdf(&urdf).expect("loads");
    let library = MeshLibrary::new(&urdf, PackageFinder::default());
    let (scene, warnings) = mesh_figure(&model, &library, &[0.0]);
    assert!(
        matches!(warnings.as_slice(), [Warning::VisualOutlier { link, .. }] if link == "huge"),
        "{warnings:#?}"
    );
    assert!(warnings[0].to_string().contains("framed without it"));
    let scene = scene.filtered(&[Layer::Robot]);
    let camera = frame_camera(&scene, View::Iso, &Layer::ALL, 35.0, 4.0 / 3.0);
    assert!(
        camera.eye.distance(camera.target) < 5.0,
        "framed by the robot: {camera:?}"
    );
    let image = renderer()
        .render(&scene, &camera, 400, 300)
        .expect("renders");
    let radius = axiscal::render::scene_radius(&scene, &camera);
    let (x, y) = camera
        .project(Vec3::ZERO, 400, 300, radius)
        .expect("in view");
    let p = image.pixel(x as u32, y as u32);
    assert!(
        p[0] > 100 && p[1] < 60 && p[2] < 60,
        "the red base at ({x}, {y}): {p:?}"
    );
}

#[test]
fn a_mesh_name_that_is_a_folder_says_so() {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::create_dir_all(dir.path().join("meshes/arm.stl")).expect("dir");
    let urdf = dir.path().join("robot.urdf");
    let library = MeshLibrary::new(&urdf, PackageFinder::default());
    let error = library.mesh("meshes/arm.stl").expect_err("a folder");
    assert!(matches!(error, MeshError::IsAFolder { .. }), "{error:?}");
    assert!(
        error.to_string().ends_with("is a folder, not a mesh file"),
        "{error}"
    );
}

#[test]
fn ros2_install_prefixes_are_searched_after_ros_package_path() {
    let dir = tempfile::tempdir().expect("temp dir");
    let install = dir.path().join("install");
    let ros1 = dir.path().join("ros1");
    for root in [
        install.join("share/arm_description"),
        ros1.join("arm_description"),
    ] {
        std::fs::create_dir_all(root.join("meshes")).expect("dir");
    }
    std::fs::create_dir_all(install.join("share/gripper")).expect("dir");
    let urdf = dir.path().join("robot.urdf");
    let ament = format!("/nonexistent:{}", install.display());
    let library = MeshLibrary::new(
        &urdf,
        PackageFinder::default()
            .with_ros_package_path(Some(ros1.to_str().expect("utf-8")))
            .with_ament_prefix_path(Some(&ament)),
    );
    assert_eq!(
        library
            .resolve("package://arm_description/meshes/a.stl")
            .expect("resolves"),
        ros1.join("arm_description/meshes/a.stl"),
        "ROS_PACKAGE_PATH first"
    );
    assert_eq!(
        library
            .resolve("package:///gripper/g.dae")
            .expect("resolves"),
        install.join("share/gripper/g.dae"),
        "then PREFIX/share/NAME, also with three slashes"
    );
    assert!(matches!(
        library.resolve("package://elsewhere/x.stl"),
        Err(MeshError::UnknownPackage { package }) if package == "elsewhere"
    ));
}

#[test]
fn a_file_part_without_triangles_is_a_warning() {
    // A COLLADA file of two parts, the second only lines: it draws nothing, and the figure
    // says so (mesh-loader keeps the part, without faces).
    let dir = tempfile::tempdir().expect("temp dir");
    let lines = DAE
        .replace("\"tri", "\"edge")
        .replace("#tri", "#edge")
        .replace(
            r##"<triangles count="1"><input semantic="VERTEX" source="#edge-vertices" offset="0"/><p>0 1 2</p></triangles>"##,
            r##"<lines count="1"><input semantic="VERTEX" source="#edge-vertices" offset="0"/><p>0 1</p></lines>"##,
        );
    let geometry = |text: &str| {
        let start = text.find("<geometry ").expect("geometry");
        let end = text.find("</geometry>").expect("geometry") + "</geometry>".len();
        text[start..end].to_string()
    };
    let two = DAE
        .replace(
            "</geometry>\n",
            &format!("</geometry>\n{}\n", geometry(&lines)),
        )
        .replace(
            r##"<instance_geometry url="#tri"/>"##,
            r##"<instance_geometry url="#tri"/><instance_geometry url="#edge"/>"##,
        );
    std::fs::write(dir.path().join("two.dae"), two).expect("dae");
    std::fs::write(dir.path().join("empty.stl"), [0u8; 84]).expect("stl");
    let urdf = dir.path().join("robot.urdf");
    std::fs::write(
        &urdf,
        format!(
            r#"<robot name="r">{}<link name="tip"/><joint name="j" type="revolute"><parent link="base"/><child link="tip"/>
               <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#,
            visual("base", "two.dae", "0 0 0")
        ),
    )
    .expect("urdf");
    let library = MeshLibrary::new(&urdf, PackageFinder::default());
    let loaded = library.mesh("two.dae").expect("loads");
    assert_eq!((loaded.parts, loaded.empty_parts), (2, 1));
    assert_eq!(loaded.mesh.indices.len(), 3);
    let model = load_urdf(&urdf).expect("loads");
    let (_, warnings) = mesh_figure(&model, &library, &[0.0]);
    assert!(
        matches!(
            warnings.as_slice(),
            [Warning::MeshPartsEmpty {
                empty: 1,
                parts: 2,
                ..
            }]
        ),
        "{warnings:#?}"
    );
    assert!(
        warnings[0]
            .to_string()
            .contains("1 of its 2 parts have no triangles")
    );
    // A file with no triangles at all is not drawn: a placeholder and a warning.
    let empty = library.mesh("empty.stl").expect_err("no triangles");
    assert!(matches!(empty, MeshError::NoTriangles { .. }), "{empty:?}");
}
