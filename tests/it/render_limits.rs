//! Figure inputs that used to be drawn wrongly without a word: a pose the measurements do
//! not have, mesh names that are folders or of no known type, and STL headers that claim
//! more triangles than the file holds.

use crate::common;

use axiscal::figure::Warning;
use axiscal::figure::meshes::MeshLibrary;
use axiscal::robot::{PackageFinder, parse_urdf};
#[cfg(feature = "cli")]
use common::axiscal;
use common::mesh_figure;

#[cfg(feature = "cli")]
#[test]
fn a_pose_the_measurements_do_not_have_is_refused_with_those_they_have() {
    let dir = tempfile::tempdir().expect("temp dir");
    let report = dir.path().join("report.json");
    let report = report.to_str().expect("utf-8");
    let csv = common::bundled_csv();
    let csv = csv.to_str().expect("utf-8");
    let out = axiscal(&[
        "solve",
        csv,
        "--model",
        "models/motoman_aid810.urdf",
        "-o",
        report,
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let png = dir.path().join("pose.png");
    let out = axiscal(&[
        "render",
        report,
        "--measurements",
        csv,
        "--pose",
        "999",
        "-o",
        png.to_str().expect("utf-8"),
    ]);
    let text = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(
        text.contains("pose 999 is not in the figure: its measurements have poses 0 to 6"),
        "{text}"
    );
    assert!(!png.exists());
}

/// A binary STL of one triangle per entry of `triangles`, its header claiming `claimed`.
fn stl(triangles: usize, claimed: u32) -> Vec<u8> {
    let mut out = vec![0u8; 80];
    out.extend(claimed.to_le_bytes());
    for k in 0..triangles {
        let shift = k as f32 * 0.01;
        out.extend([0f32; 3].iter().flat_map(|v| v.to_le_bytes()));
        for corner in [[0.0, 0.0, shift], [0.1, 0.0, shift], [0.0, 0.1, shift]] {
            out.extend(corner.iter().flat_map(|v: &f32| v.to_le_bytes()));
        }
        out.extend([0u8; 2]);
    }
    out
}

#[test]
fn mesh_names_that_are_folders_or_of_no_known_type_say_so() {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::create_dir(dir.path().join("folder.stl")).expect("folder");
    std::fs::write(dir.path().join("notes.txt"), "not a mesh").expect("written");
    let library = MeshLibrary::new(&dir.path().join("robot.urdf"), PackageFinder::default());
    let error = library
        .mesh("folder.stl")
        .expect_err("a folder")
        .to_string();
    assert!(error.contains("is a folder, not a mesh file"), "{error}");
    let error = library
        .mesh("notes.txt")
        .expect_err("no mesh type")
        .to_string();
    assert!(
        !error.contains("{path") && error.contains("notes.txt"),
        "the message names the file: {error}"
    );
    // A device is not "missing" (as it was called), and is not read (/dev/zero never ends).
    let error = library.mesh("/dev/zero").expect_err("a device").to_string();
    assert!(
        error.contains("/dev/zero") && error.contains("not a regular file"),
        "{error}"
    );
}

#[test]
fn an_stl_header_claiming_more_triangles_than_the_file_holds_is_a_warning() {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("liar.stl"), stl(2, 1_000_000_000)).expect("written");
    std::fs::write(dir.path().join("honest.stl"), stl(2, 2)).expect("written");
    let urdf = r#"<robot name="r">
      <link name="base"><visual><geometry><mesh filename="liar.stl"/></geometry></visual></link>
      <link name="l1"><visual><geometry><mesh filename="honest.stl"/></geometry></visual></link>
      <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
        <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
    </robot>"#;
    let urdf_path = dir.path().join("robot.urdf");
    let model = parse_urdf(urdf, &urdf_path).expect("a model");
    let library = MeshLibrary::new(&urdf_path, PackageFinder::default());
    let (_, warnings) = mesh_figure(&model, &library, &[0.0]);
    let texts: Vec<String> = warnings.iter().map(Warning::to_string).collect();
    assert_eq!(warnings.len(), 1, "{texts:#?}");
    assert!(
        matches!(&warnings[0], Warning::StlCountMismatch { claimed: 1_000_000_000, held: 2, link, .. } if link == "base"),
        "{texts:#?}"
    );
    assert!(texts[0].contains("liar.stl"), "{}", texts[0]);
}
