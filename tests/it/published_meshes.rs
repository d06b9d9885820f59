//! Published robot meshes (tests/data/robots: example-robot-data 6.0.0) drawn where their
//! independent geometry says they are. Each is one case mesh-loader 0.1.13 got wrong
//! silently or failed on (vendor/mesh-loader/PATCHES.md): a three-part COLLADA (UR3), a 3 mm
//! node offset (Panda link 4), a binary STL whose header starts with `solid` (Solo's foot),
//! an empty `<geometry>` taken for a part without triangles (ANYmal B's hip) and a
//! `package:///` name (three slashes, as TALOS writes them).
//!
//! Each case is a one-link URDF fixture beside the meshes, drawn through the figure and the
//! renderer as `axiscal render` draws it, in red, by near-orthographic cameras aimed from the
//! `.geometry.json` (made by pycollada / the STL layout, no mesh-loader code), never from the
//! mesh under test. Two checks per view:
//!
//! - silhouette: the extent of the red pixels equals the projection of the file's independent
//!   bounding box, side by side, to 2 pixels (a few tenths of a millimetre);
//! - parts: every surface point of every part (centres of its largest triangles) is drawn
//!   red, and so are the points only that part can cover (outside the projected boxes of the
//!   other parts), which are counted.
//!
//! The same checks are run on the old output, rebuilt from the parts as 0.1.13 merged and
//! placed them, so that each test also shows its checks would have caught the bug. The
//! rebuild is faithful: the unmerged parts of UR3's file are the same with or without the
//! patches (its node transforms are the identity; patch 3 is STL only), its merge is
//! 0.1.13's code, and 0.1.13 dropped Panda's node transform, a pure y + 3 mm translation,
//! which is the shift given back. Solo's foot did not load at all. Checked once against the
//! real thing (the registry's 0.1.13 with `merge_meshes(true)`, as axiscal loaded meshes
//! before): the same figures, to the probe and to the hundredth of a pixel, and Solo's foot
//! unreadable (a placeholder box drawn instead).

use crate::common;

use std::path::Path;
use std::sync::Arc;

use axiscal::figure::Warning;
use axiscal::figure::meshes::{MeshError, MeshLibrary};
use axiscal::figure::robot::add_visuals;
use axiscal::figure::scene::{Camera, Geometry, Layer, Primitive, Scene, Shading, TriangleMesh};
use axiscal::robot::{PackageFinder, load_urdf};
use common::{mesh_figure, renderer, repo};
use glam::{Mat4, Quat, Vec3};
use nalgebra::Isometry3;

const SIZE: u32 = 800;
/// The probes need less: the wall leaves a pixel red or blue.
const PROBE_SIZE: u32 = 160;
/// Small enough that the views are orthographic to a few hundredths of a pixel's worth of
/// perspective over these parts' depth.
const FOV_DEG: f32 = 0.2;
const MESHES: &str = "tests/data/robots/example-robot-data/robots";

#[derive(serde::Deserialize)]
struct Geometry3d {
    whole: Part,
    parts: Vec<Part>,
    /// COLLADA: every `<geometry>` of the file, with triangles or not.
    geometries: Option<usize>,
}

#[derive(serde::Deserialize)]
struct Part {
    /// COLLADA: the `<geometry>` id.
    geometry: Option<String>,
    /// COLLADA: the triangles of each of its primitives.
    triangle_sets: Option<Vec<usize>>,
    triangles: usize,
    bbox_min: [f32; 3],
    bbox_max: [f32; 3],
    surface_points: Vec<[f32; 3]>,
    spread_points: Vec<[f32; 3]>,
}

fn geometry(mesh: &str) -> Geometry3d {
    let path = repo(&format!("{MESHES}/{mesh}.geometry.json"));
    let text = std::fs::read_to_string(&path).expect("geometry file");
    serde_json::from_str(&text).expect("geometry json")
}

/// The robot layer of a fixture URDF, as `axiscal render` builds it, and its warnings.
fn figure(urdf: &str) -> (Scene, Vec<Warning>) {
    let urdf = repo(&format!("tests/data/robots/{urdf}"));
    let model = load_urdf(&urdf).expect("fixture loads");
    let library = MeshLibrary::new(&urdf, PackageFinder::default());
    let (scene, warnings) = mesh_figure(&model, &library, &[0.0]);
    (scene.filtered(&[Layer::Robot]), warnings)
}

/// The same figure with `mesh` in place of the one drawn (the old output).
fn with_mesh(scene: &Scene, mesh: TriangleMesh) -> Scene {
    let mut other = scene.clone();
    other
        .items
        .retain(|i| !matches!(i.geometry, Geometry::Mesh(_)));
    let item = &scene.items[0];
    other.add(
        Geometry::Mesh(Arc::new(mesh)),
        item.transform,
        item.colour,
        Shading::Lit,
        Layer::Robot,
    );
    other
}

/// A camera looking along `-direction` at the centre of the box, framing it.
fn camera_at(lo: Vec3, hi: Vec3, direction: Vec3) -> Camera {
    let target = (lo + hi) * 0.5;
    let radius = (hi - lo).length() * 0.5;
    let distance = radius / (FOV_DEG.to_radians() * 0.5).tan() * 1.15;
    Camera {
        eye: target + direction.normalize() * distance,
        target,
        fov_y_deg: FOV_DEG,
    }
}

/// The lit red of the fixtures' material, not the light grey background.
fn red(p: [u8; 4]) -> bool {
    p[0] as i32 > p[1] as i32 + 40 && p[0] as i32 > p[2] as i32 + 40
}

fn corners(lo: [f32; 3], hi: [f32; 3]) -> impl Iterator<Item = Vec3> {
    (0..8).map(move |i| {
        Vec3::new(
            if i & 1 == 0 { lo[0] } else { hi[0] },
            if i & 2 == 0 { lo[1] } else { hi[1] },
            if i & 4 == 0 { lo[2] } else { hi[2] },
        )
    })
}

/// What the views of a figure show, against the independent geometry.
#[derive(Debug, Default)]
struct Findings {
    /// Per view along an axis: how far (pixels) the red silhouette's four sides are from the
    /// projected bounding box's, the largest of the four.
    silhouette_off_px: Vec<f32>,
    /// Pixels a millimetre, at the target.
    px_per_mm: f32,
    /// Per part: how many of its surface point probes there were, and how many found the
    /// part there.
    probes: Vec<(usize, usize)>,
}

impl Findings {
    fn good(&self) -> bool {
        self.silhouette_off_px.iter().all(|&d| d <= 2.0)
            && self.probes.iter().all(|(n, found)| n == found)
    }
}

/// Views along the axes: the silhouette of a mesh meets its bounding box on every side.
const AXIS_VIEWS: [Vec3; 6] = [
    Vec3::X,
    Vec3::NEG_X,
    Vec3::Y,
    Vec3::NEG_Y,
    Vec3::Z,
    Vec3::NEG_Z,
];

/// Views from four corners of a cube (a tetrahedron's: every side is seen), askew to these
/// parts' faces (seen edge-on, a face's point may land a pixel off it), for the probes.
const OBLIQUE_VIEWS: [Vec3; 4] = [
    Vec3::new(1.0, 1.1, 0.9),
    Vec3::new(-1.0, -1.1, 0.9),
    Vec3::new(-1.0, 1.1, -0.9),
    Vec3::new(1.0, -1.1, -0.9),
];

/// A flat blue wall `behind` metres beyond `point` as `camera` sees it, square to its view
/// and `size` metres wide: only what lies in front of it shows red.
fn wall_behind(scene: &Scene, camera: &Camera, point: Vec3, behind: f32, size: f32) -> Scene {
    let away = (point - camera.eye).normalize();
    let mut probed = scene.clone();
    probed.add(
        Geometry::Primitive(Primitive::Cube),
        Mat4::from_scale_rotation_translation(
            Vec3::new(size, size, 1e-5),
            Quat::from_rotation_arc(Vec3::Z, away),
            point + away * behind,
        ),
        Vec3::new(0.0, 0.0, 0.8),
        Shading::Flat,
        Layer::Robot,
    );
    probed
}

/// The silhouette checks (views along the axes) and the surface point probes (oblique
/// views): for every surface point of every part (its 8 `surface_points` on its largest
/// triangles and 24 `spread_points` spread over all of it), a wall is put 0.5 mm behind it and the
/// pixel where the point lands must still be red. Only a triangle within 0.5 mm of the
/// point's depth, or something in front of it, can make it so: a part drawn elsewhere, or
/// not at all, leaves the wall's blue where nothing else is in front.
fn look(name: &str, scene: &Scene, geometry: &Geometry3d) -> Findings {
    look_at(name, scene, geometry, true)
}

/// [`look`], with the `spread_points` probed too or not (the `surface_points` always).
fn look_at(name: &str, scene: &Scene, geometry: &Geometry3d, spread: bool) -> Findings {
    let whole = &geometry.whole;
    let (lo, hi) = (Vec3::from(whole.bbox_min), Vec3::from(whole.bbox_max));
    let mut findings = Findings::default();
    for direction in AXIS_VIEWS {
        let camera = camera_at(lo, hi, direction);
        let image = renderer()
            .render(scene, &camera, SIZE, SIZE)
            .expect("renders");
        let radius = axiscal::render::scene_radius(scene, &camera);
        let project = |p: Vec3| camera.project(p, SIZE, SIZE, radius).expect("in front");
        let (bx0, by0, bx1, by1) = corners(whole.bbox_min, whole.bbox_max).map(project).fold(
            (
                f32::INFINITY,
                f32::INFINITY,
                f32::NEG_INFINITY,
                f32::NEG_INFINITY,
            ),
            |(x0, y0, x1, y1), (x, y)| (x0.min(x), y0.min(y), x1.max(x), y1.max(y)),
        );
        // The silhouette: red pixels' extent (a pixel spans [x, x + 1]).
        let (mut x0, mut y0, mut x1, mut y1) = (f32::INFINITY, f32::INFINITY, 0.0f32, 0.0f32);
        for (i, p) in image.rgba.chunks(4).enumerate() {
            if red([p[0], p[1], p[2], p[3]]) {
                let (x, y) = ((i as u32 % SIZE) as f32, (i as u32 / SIZE) as f32);
                (x0, y0) = (x0.min(x), y0.min(y));
                (x1, y1) = (x1.max(x + 1.0), y1.max(y + 1.0));
            }
        }
        let off = [x0 - bx0, y0 - by0, bx1 - x1, by1 - y1]
            .iter()
            .map(|d| d.abs())
            .fold(0.0f32, f32::max);
        findings.silhouette_off_px.push(off);
        let (ax, _) = project(camera.target);
        let (bx, _) = project(camera.target + camera.right() * 1e-3);
        findings.px_per_mm = (bx - ax).abs();
    }
    let wall = (hi - lo).length() * 3.0;
    for part in &geometry.parts {
        let (mut probes, mut found) = (0, 0);
        for direction in OBLIQUE_VIEWS {
            let camera = camera_at(lo, hi, direction);
            let spread_points = if spread { &part.spread_points[..] } else { &[] };
            for point in part.surface_points.iter().chain(spread_points) {
                let point = Vec3::from(*point);
                let probed = wall_behind(scene, &camera, point, 5e-4, wall);
                let image = renderer()
                    .render(&probed, &camera, PROBE_SIZE, PROBE_SIZE)
                    .expect("renders");
                let radius = axiscal::render::scene_radius(&probed, &camera);
                let (x, y) = camera
                    .project(point, PROBE_SIZE, PROBE_SIZE, radius)
                    .expect("in front");
                // The pixel or one beside it: a point on a face seen nearly edge-on may land
                // a pixel off it.
                let near = (-1..=1).flat_map(|dy| (-1..=1).map(move |dx| (dx, dy)));
                let hit = near.into_iter().any(|(dx, dy)| {
                    let (px, py) = (x as i64 + dx, y as i64 + dy);
                    (0..PROBE_SIZE as i64).contains(&px)
                        && (0..PROBE_SIZE as i64).contains(&py)
                        && red(image.pixel(px as u32, py as u32))
                });
                probes += 1;
                found += hit as usize;
            }
        }
        findings.probes.push((probes, found));
    }
    println!(
        "{name}: silhouette off by {:.2?} px ({:.1} px/mm) from +x -x +y -y +z -z; surface point probes (done, found) per part {:?}",
        findings.silhouette_off_px, findings.px_per_mm, findings.probes
    );
    findings
}

/// The parts of a mesh file as mesh-loader loads them unmerged (each in its own numbering).
fn parts(mesh: &str) -> Vec<mesh_loader::Mesh> {
    mesh_loader::Loader::default()
        .load(repo(&format!("{MESHES}/{mesh}")))
        .expect("loads")
        .meshes
}

/// The parts merged as mesh-loader 0.1.13's `merge_meshes(true)` did (its `Mesh::merge`,
/// line for line): each part's faces offset by the previous part's own last face index + 1,
/// instead of by the vertices of all the parts before it; `shift` added to every vertex.
fn merged_as_0_1_13(parts: &[mesh_loader::Mesh], shift: Vec3) -> TriangleMesh {
    let mut mesh = TriangleMesh {
        positions: Vec::new(),
        normals: Vec::new(),
        indices: Vec::new(),
    };
    let mut offset = 0u32;
    for part in parts {
        mesh.positions.extend(
            part.vertices
                .iter()
                .map(|v| (Vec3::from(*v) + shift).to_array()),
        );
        mesh.normals.extend(part.normals.iter().copied());
        if let Some(last) = part.faces.last() {
            mesh.indices
                .extend(part.faces.iter().flatten().map(|i| offset + i));
            offset = last[2] + 1;
        }
    }
    mesh.normals.resize(mesh.positions.len(), [0.0, 0.0, 1.0]);
    mesh
}

fn mesh_triangles(scene: &Scene) -> Vec<usize> {
    scene
        .items
        .iter()
        .filter_map(|i| match &i.geometry {
            Geometry::Mesh(m) => Some(m.indices.len() / 3),
            _ => None,
        })
        .collect()
}

#[test]
fn ur3_three_part_collada_draws_its_third_part() {
    let mesh = "ur_description/meshes/ur3/visual/wrist1.dae";
    let geometry = geometry(mesh);
    let (scene, warnings) = figure("ur3_wrist1.urdf");
    assert!(warnings.is_empty(), "{warnings:#?}");
    assert_eq!(mesh_triangles(&scene), vec![geometry.whole.triangles]);
    // Measured: every probe of the three parts finds its part (3 x 128), silhouettes within
    // 0.75 px of the box at 5.2 px/mm.
    let now = look("UR3 wrist1", &scene, &geometry);
    assert!(now.good(), "{now:#?}");
    // 0.1.13 made the third part's 4634 triangles copies: its last 2492 (the -z cover) were
    // not drawn at all. Measured: 9 of the third part's 128 probes show the wall (on the
    // cover, where nothing else is in front); the first two parts' all find them, and the
    // silhouettes do not move (the copies still reach the box).
    let old = look(
        "UR3 wrist1 as 0.1.13 drew it",
        &with_mesh(&scene, merged_as_0_1_13(&parts(mesh), Vec3::ZERO)),
        &geometry,
    );
    assert!(
        !old.good(),
        "the checks see the old output as right: {old:#?}"
    );
    let (probes, found) = old.probes[2];
    assert!(found < probes, "the third part's probes: {old:#?}");
}

#[test]
fn panda_link4_is_drawn_with_its_3_mm_node_offset() {
    let mesh = "panda_description/meshes/visual/link4.dae";
    let geometry = geometry(mesh);
    let (scene, warnings) = figure("panda_link4.urdf");
    assert!(warnings.is_empty(), "{warnings:#?}");
    assert_eq!(mesh_triangles(&scene), vec![geometry.whole.triangles]);
    // Measured: all 4 x 128 probes find their part; silhouettes within 0.94 px at 2.2 px/mm.
    let now = look("Panda link4", &scene, &geometry);
    assert!(now.good(), "{now:#?}");
    // The offset alone, with the parts merged right: the silhouette seen from +-x and +-z
    // moves 6.6 to 7.4 px (3 mm), and 19 of 512 probes miss.
    let unmoved = parts(mesh);
    let shifted = look(
        "Panda link4 without its node offset",
        &with_mesh(&scene, merged_right(&unmoved, Vec3::new(0.0, -0.003, 0.0))),
        &geometry,
    );
    assert!(
        shifted.silhouette_off_px.iter().any(|&d| d > 5.0),
        "a 3 mm shift is not seen: {shifted:#?}"
    );
    // 0.1.13: the offset dropped and the third and fourth parts merged wrong; measured, the
    // same silhouettes 6.6 px off and 59 of 512 probes missing.
    let old = look(
        "Panda link4 as 0.1.13 drew it",
        &with_mesh(
            &scene,
            merged_as_0_1_13(&unmoved, Vec3::new(0.0, -0.003, 0.0)),
        ),
        &geometry,
    );
    assert!(
        !old.good(),
        "the checks see the old output as right: {old:#?}"
    );
}

/// The parts merged with the right offsets, `shift` added to every vertex.
fn merged_right(parts: &[mesh_loader::Mesh], shift: Vec3) -> TriangleMesh {
    let mut mesh = merged_as_0_1_13(&[], Vec3::ZERO);
    for part in parts {
        let base = mesh.positions.len() as u32;
        mesh.positions.extend(
            part.vertices
                .iter()
                .map(|v| (Vec3::from(*v) + shift).to_array()),
        );
        mesh.indices
            .extend(part.faces.iter().flatten().map(|i| base + i));
    }
    mesh.normals.resize(mesh.positions.len(), [0.0, 0.0, 1.0]);
    mesh
}

#[test]
fn solo_foot_binary_stl_with_a_solid_header_is_drawn() {
    let mesh = "solo_description/meshes/stl/with_foot/solo_foot.stl";
    let geometry = geometry(mesh);
    let bytes = std::fs::read(repo(&format!("{MESHES}/{mesh}"))).expect("stl");
    assert!(bytes.starts_with(b"solid"), "the case this test is for");
    let (scene, warnings) = figure("solo_foot.urdf");
    assert!(warnings.is_empty(), "{warnings:#?}");
    assert_eq!(mesh_triangles(&scene), vec![geometry.whole.triangles]);
    // Measured: 128 of 128 probes, silhouettes within 0.35 px at 14.4 px/mm.
    let now = look("Solo foot", &scene, &geometry);
    assert!(now.good(), "{now:#?}");
    // 0.1.13 failed on the file ("expected facet normal or endsolid"): a grey 50 mm
    // placeholder box stood in, and not one red pixel was drawn.
}

#[test]
fn anymal_hip_draws_every_part_and_counts_no_empty_geometry_as_one() {
    let mesh = "anymal_b_simple_description/meshes/hip/anymal_hip_l.dae";
    let geometry = geometry(mesh);
    // pycollada: 14 <geometry>, one of them empty (no <triangles> at all), another with two
    // triangle sets: 14 triangle sets of 60 to 19,258 triangles in 13 parts, 36,608 in all.
    assert_eq!(geometry.geometries, Some(14));
    let sets: Vec<usize> = geometry
        .parts
        .iter()
        .flat_map(|p| p.triangle_sets.clone().expect("COLLADA"))
        .collect();
    assert_eq!((sets.len(), geometry.parts.len()), (14, 13));
    assert_eq!(
        sets.iter().min().zip(sets.iter().max()),
        Some((&60, &19258))
    );
    assert_eq!(sets.iter().sum::<usize>(), geometry.whole.triangles);
    // mesh-loader's parts (geometry by geometry, by id) against them; the empty geometry was
    // a 14th part without triangles, which axiscal warned "is not drawn".
    let mut reference: Vec<(&str, usize)> = geometry
        .parts
        .iter()
        .map(|p| (p.geometry.as_deref().expect("an id"), p.triangles))
        .collect();
    reference.sort();
    let loaded = parts(mesh);
    let got: Vec<(&str, usize)> = loaded
        .iter()
        .map(|m| (m.name.as_str(), m.faces.len()))
        .collect();
    assert_eq!(got, reference);
    let library = MeshLibrary::new(
        &repo("tests/data/robots/anymal_hip_l.urdf"),
        PackageFinder::default(),
    );
    let file = library
        .mesh(&format!("package://example-robot-data/robots/{mesh}"))
        .expect("loads");
    assert_eq!((file.parts, file.empty_parts), (13, 0));
    let (scene, warnings) = figure("anymal_hip_l.urdf");
    assert!(warnings.is_empty(), "{warnings:#?}");
    assert_eq!(mesh_triangles(&scene), vec![36_608]);
    // Every part where pycollada puts it; measured: silhouettes within 0.86 px at 2.9 px/mm,
    // all 13 x 32 probes of the parts' largest triangles found. Not the spread points: the
    // probes' 0.6 px/mm leave some of a 160 mm part's thin ribs between pixels (measured 127
    // of the largest part's 128 with them), and 13 parts of them take minutes.
    let now = look_at("ANYmal hip", &scene, &geometry, false);
    assert!(now.good(), "{now:#?}");
}

#[test]
fn package_names_with_three_slashes_resolve() {
    let mesh = "solo_description/meshes/stl/with_foot/solo_foot.stl";
    let geometry = geometry(mesh);
    // Its only joint is fixed, so it is no axiscal model: its visuals are drawn as a model's
    // are, each link at its joint's origin.
    let urdf = repo("tests/data/robots/package_triple_slash.urdf");
    let robot = urdf_rs::read_file(&urdf).expect("fixture parses");
    let library = MeshLibrary::new(&urdf, PackageFinder::default());
    let mut scene = Scene::new();
    let warnings = add_visuals(
        &mut scene,
        &robot,
        &|link| {
            Some(Isometry3::translation(
                0.0,
                0.0,
                if link == "foot" { 0.0 } else { 100.0 },
            ))
        },
        Some(&library),
        Layer::Robot,
    );
    // TALOS's torso is named verbatim and not vendored: it resolves inside the package, then
    // is missing; before, `package:///` was an empty package name and both were unknown.
    let [
        Warning::MeshNotDrawn {
            reason: MeshError::Missing { path },
            ..
        },
    ] = warnings.as_slice()
    else {
        panic!("one missing mesh expected: {warnings:#?}");
    };
    assert!(
        path.ends_with("example-robot-data/robots/talos_data/meshes/torso/torso_1.STL"),
        "{}",
        path.display()
    );
    assert!(Path::new(path).starts_with(repo("tests/data/robots")));
    assert_eq!(mesh_triangles(&scene), vec![geometry.whole.triangles]);
    // The foot alone (the torso's placeholder box would hide part of it).
    let mut foot = scene.clone();
    foot.items
        .retain(|i| matches!(i.geometry, Geometry::Mesh(_)));
    foot.items[0].colour = Vec3::new(0.6, 0.0, 0.0);
    let now = look("triple-slash foot", &foot, &geometry);
    assert!(now.good(), "{now:#?}");
}
