//! Mesh files of URDF visuals (STL, COLLADA, OBJ through mesh-loader): where `package://`,
//! `file://` and relative names point, and the meshes themselves, loaded once each.
//!
//! urdf-rs's own `package://` expansion needs ROS and panics without it, so names are
//! resolved here, by a [`PackageFinder`] (given packages, ROS_PACKAGE_PATH, AMENT_PREFIX_PATH,
//! then folders around the URDF). `package:///NAME/...` (three slashes, which ROS tools
//! accept and TALOS's published URDFs use) means `package://NAME/...`.
//!
//! Files are loaded part by part (mesh-loader's own merge is not used: we merge here, and so
//! see the parts a file drops).

use std::cell::RefCell;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::scene::TriangleMesh;
use crate::io::lines::{MAX_FILE_BYTES, Shape, read_shaped};
use crate::io::xml::too_deep;
use crate::limits::MAX_XML_DEPTH;
use crate::robot::PackageFinder;

/// Why a mesh of a URDF visual could not be drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    #[error("no mesh folder was given")]
    NoLibrary,
    #[error(
        "package '{package}' is not known: name its folder, or set ROS_PACKAGE_PATH or AMENT_PREFIX_PATH"
    )]
    UnknownPackage { package: String },
    #[error("{} does not exist", path.display())]
    Missing { path: PathBuf },
    #[error("{} is a folder, not a mesh file", path.display())]
    IsAFolder { path: PathBuf },
    #[error("{}: the mesh parser failed on this file", path.display())]
    ParserFailed { path: PathBuf },
    #[error("{}: {message}", path.display())]
    Unreadable { path: PathBuf, message: String },
    #[error("{}: no triangles", path.display())]
    NoTriangles { path: PathBuf },
    #[error("{}: face index {index} beyond its vertices", path.display())]
    BadIndex { path: PathBuf, index: u32 },
}

/// A mesh file as loaded: its triangles, and how many of its parts had none (they are not
/// drawn, and a figure says so).
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedMesh {
    pub mesh: Arc<TriangleMesh>,
    /// Parts of the file that gave no triangles.
    pub empty_parts: usize,
    /// Every part of the file.
    pub parts: usize,
    /// A binary STL whose header's triangle count is not what the file holds: (the count
    /// the header claims, the triangles the file's length holds). mesh-loader reads what the
    /// length holds; a header that disagrees is a truncated or damaged file, said in a warning.
    pub stl_count_mismatch: Option<(u32, u64)>,
    /// Material files (an OBJ's `mtllib`) that were not read, each with why; the mesh is
    /// drawn without them (a figure colours visuals from the URDF anyway).
    pub refused_materials: Vec<String>,
}

/// The largest material file read: MTL files are short text (those of published robots are
/// a few kB), and an `mtllib` line can name any path, such as `/dev/zero`.
const MAX_MATERIAL_FILE_BYTES: u64 = 4 << 20;

/// Reads the material file an OBJ names, if it is a regular file of at most
/// [`MAX_MATERIAL_FILE_BYTES`] (checked before reading, and again while reading in case it
/// grows); mesh-loader ignores a reader's error, so the caller keeps it as a warning.
fn read_material_file(path: &Path) -> std::io::Result<Vec<u8>> {
    use std::io::{Error, ErrorKind, Read};
    let refuse = |why: String| Error::new(ErrorKind::InvalidInput, why);
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(refuse(format!("{} is not a regular file", path.display())));
    }
    let too_big = || {
        refuse(format!(
            "{} is over {} MiB, too big for a material file",
            path.display(),
            MAX_MATERIAL_FILE_BYTES >> 20
        ))
    };
    if meta.len() > MAX_MATERIAL_FILE_BYTES {
        return Err(too_big());
    }
    let mut bytes = Vec::new();
    std::fs::File::open(path)?
        .take(MAX_MATERIAL_FILE_BYTES + 1)
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_MATERIAL_FILE_BYTES {
        return Err(too_big());
    }
    Ok(bytes)
}

/// Finds and loads the mesh files of one URDF.
pub struct MeshLibrary {
    urdf_folder: PathBuf,
    packages: PackageFinder,
    loaded: RefCell<HashMap<PathBuf, Result<LoadedMesh, MeshError>>>,
}

impl MeshLibrary {
    /// For the URDF at `urdf`, its packages found by `packages`.
    pub fn new(urdf: &Path, packages: PackageFinder) -> Self {
        MeshLibrary {
            urdf_folder: urdf.parent().map(Path::to_path_buf).unwrap_or_default(),
            packages,
            loaded: RefCell::new(HashMap::new()),
        }
    }

    /// The file a URDF mesh name points at.
    pub fn resolve(&self, filename: &str) -> Result<PathBuf, MeshError> {
        if let Some(rest) = filename.strip_prefix("package://") {
            let rest = rest.strip_prefix('/').unwrap_or(rest);
            let (package, inside) = rest.split_once('/').unwrap_or((rest, ""));
            if let Some(dir) = self.packages.locate(package, &self.urdf_folder) {
                return Ok(dir.join(inside));
            }
            return Err(MeshError::UnknownPackage {
                package: package.to_string(),
            });
        }
        let path = filename.strip_prefix("file://").unwrap_or(filename);
        let path = Path::new(path);
        Ok(if path.is_absolute() {
            path.to_path_buf()
        } else {
            self.urdf_folder.join(path)
        })
    }

    /// The mesh a URDF names, loaded once; the error says what is wrong with it.
    pub fn mesh(&self, filename: &str) -> Result<LoadedMesh, MeshError> {
        let path = self.resolve(filename)?;
        if let Some(done) = self.loaded.borrow().get(&path) {
            return done.clone();
        }
        let result = load(&path);
        self.loaded.borrow_mut().insert(path, result.clone());
        result
    }
}

/// Loads one mesh file (see [`parse_mesh`]).
fn load(path: &Path) -> Result<LoadedMesh, MeshError> {
    if path.is_dir() {
        return Err(MeshError::IsAFolder {
            path: path.to_path_buf(),
        });
    }
    if !path.exists() {
        return Err(MeshError::Missing {
            path: path.to_path_buf(),
        });
    }
    if !path.is_file() {
        return Err(MeshError::Unreadable {
            path: path.to_path_buf(),
            message: "not a regular file (a device, a pipe or a socket), which a mesh always is"
                .to_string(),
        });
    }
    // Bounded like every input: a file above MAX_FILE_BYTES is refused before it is read.
    let bytes =
        read_shaped(path, "mesh file", MAX_FILE_BYTES, |_| Ok(Shape::Binary)).map_err(|e| {
            MeshError::Unreadable {
                path: path.to_path_buf(),
                message: e.message,
            }
        })?;
    parse_mesh(&bytes, path)
}

/// An XML file's text as mesh-loader decodes it: UTF-16 when a byte-order mark says so,
/// otherwise UTF-8; `None` for bytes that are neither (mesh-loader refuses those itself).
/// The depth check must see the same text the parser will, or a UTF-16 file slips past it.
fn xml_text(bytes: &[u8]) -> Option<std::borrow::Cow<'_, str>> {
    let utf16 = |rest: &[u8], unit: fn([u8; 2]) -> u16| {
        let units: Vec<u16> = rest
            .chunks_exact(2)
            .map(|pair| unit([pair[0], pair[1]]))
            .collect();
        String::from_utf16(&units).ok().map(std::borrow::Cow::Owned)
    };
    match bytes {
        [0xFF, 0xFE, rest @ ..] => utf16(rest, u16::from_le_bytes),
        [0xFE, 0xFF, rest @ ..] => utf16(rest, u16::from_be_bytes),
        _ => std::str::from_utf8(bytes)
            .ok()
            .map(std::borrow::Cow::Borrowed),
    }
}

/// Parses the bytes of a mesh file as a single triangle mesh with per-vertex normals; `path`
/// tells the format (by its extension where the content does not) and names it in errors,
/// and an OBJ's material files are looked for beside it (read by [`read_material_file`]).
pub fn parse_mesh(bytes: &[u8], path: &Path) -> Result<LoadedMesh, MeshError> {
    // mesh-loader's COLLADA reader (and the roxmltree under it) recurses per element: a file
    // nested 30,000 deep would overflow the stack, which `catch_unwind` cannot catch.
    let collada = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("dae"));
    if collada
        && let Some(text) = xml_text(bytes)
        && let Some(deep) = too_deep(&text, MAX_XML_DEPTH)
    {
        return Err(MeshError::Unreadable {
            path: path.to_path_buf(),
            message: format!(
                "line {}: <{}> is nested more than {MAX_XML_DEPTH} elements deep",
                deep.line, deep.element
            ),
        });
    }
    // A broken file must give a warning, never take the program down. The parts are merged
    // below, with a running vertex offset: loaded unmerged, the empty ones can be counted.
    let mut refused_materials = Vec::new();
    let scene = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        mesh_loader::Loader::default().load_from_slice_with_reader(bytes, path, |mtl: &Path| {
            // A missing material file is not worth a warning (mesh-loader skips it too).
            read_material_file(mtl).inspect_err(|e| {
                if e.kind() != std::io::ErrorKind::NotFound {
                    refused_materials.push(e.to_string());
                }
            })
        })
    }))
    .map_err(|_| MeshError::ParserFailed {
        path: path.to_path_buf(),
    })?
    .map_err(|e| MeshError::Unreadable {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let mut mesh = TriangleMesh {
        positions: Vec::new(),
        normals: Vec::new(),
        indices: Vec::new(),
    };
    for part in &scene.meshes {
        // Checked before the normals are computed from the faces: a file's indices are input.
        if let Some(&index) = part
            .faces
            .iter()
            .flatten()
            .find(|&&i| i as usize >= part.vertices.len())
        {
            return Err(MeshError::BadIndex {
                path: path.to_path_buf(),
                index,
            });
        }
        let base = mesh.positions.len() as u32;
        mesh.positions.extend(part.vertices.iter().copied());
        // Files may carry no normals, or zero ones (STL writers often leave them out).
        let usable = part.normals.len() == part.vertices.len()
            && part
                .normals
                .iter()
                .all(|n| glam::Vec3::from(*n).length_squared() > 1e-12);
        if usable {
            mesh.normals.extend(part.normals.iter().copied());
        } else {
            mesh.normals
                .extend(std::iter::repeat_n([0.0; 3], part.vertices.len()));
            for face in &part.faces {
                let [a, b, c] = face.map(|i| glam::Vec3::from(part.vertices[i as usize]));
                let n = (b - a).cross(c - a);
                for i in face {
                    let slot = &mut mesh.normals[(base + i) as usize];
                    *slot = (glam::Vec3::from(*slot) + n).to_array();
                }
            }
            for n in &mut mesh.normals[base as usize..] {
                *n = glam::Vec3::from(*n).normalize_or_zero().to_array();
            }
        }
        mesh.indices
            .extend(part.faces.iter().flatten().map(|i| base + i));
    }
    let empty_parts = scene.meshes.iter().filter(|m| m.faces.is_empty()).count();
    if mesh.indices.is_empty() {
        return Err(MeshError::NoTriangles {
            path: path.to_path_buf(),
        });
    }
    Ok(LoadedMesh {
        mesh: Arc::new(mesh),
        empty_parts,
        parts: scene.meshes.len(),
        stl_count_mismatch: stl_count_mismatch(path, bytes),
        refused_materials,
    })
}

/// A binary STL is 84 + 50 n bytes for the n triangles its header's bytes 80..84 claim.
/// For a `.stl` file that is not ASCII (does not begin with `solid`), the claimed count and
/// the count its length holds, where they differ.
fn stl_count_mismatch(path: &Path, bytes: &[u8]) -> Option<(u32, u64)> {
    const HEADER: usize = 84;
    const TRIANGLE: u64 = 50;
    let is_stl = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("stl"));
    if !is_stl || bytes.len() < HEADER || bytes.trim_ascii_start().starts_with(b"solid") {
        return None;
    }
    let claimed = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]);
    let held = (bytes.len() - HEADER) as u64 / TRIANGLE;
    (u64::from(claimed) != held || !((bytes.len() - HEADER) as u64).is_multiple_of(TRIANGLE))
        .then_some((claimed, held))
}

#[cfg(test)]
mod tests {
    use super::*;

    const TRIANGLE: &str = include_str!("../../tests/data/fuzz/triangle.dae");

    #[test]
    fn an_obj_material_file_is_read_only_if_regular_and_small() {
        let dir = tempfile::tempdir().unwrap();
        let obj = dir.path().join("t.obj");
        std::fs::write(dir.path().join("small.mtl"), "newmtl red\nKd 1 0 0\n").unwrap();
        // Sparse: 1 byte over the limit without writing it.
        std::fs::File::create(dir.path().join("huge.mtl"))
            .unwrap()
            .set_len(MAX_MATERIAL_FILE_BYTES + 1)
            .unwrap();
        std::fs::create_dir(dir.path().join("folder.mtl")).unwrap();
        let refused = |mtllib: &str| {
            let text = format!("mtllib {mtllib}\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
            let loaded = parse_mesh(text.as_bytes(), &obj).unwrap();
            assert_eq!(loaded.mesh.indices.len(), 3, "{mtllib}");
            loaded.refused_materials
        };
        assert_eq!(
            read_material_file(&dir.path().join("small.mtl")).unwrap(),
            b"newmtl red\nKd 1 0 0\n"
        );
        assert_eq!(refused("small.mtl"), Vec::<String>::new());
        assert_eq!(refused("missing.mtl"), Vec::<String>::new());
        // /dev/zero would be read without end; a folder is not a file either.
        for (mtllib, why) in [
            ("/dev/zero", "is not a regular file"),
            ("folder.mtl", "is not a regular file"),
            ("huge.mtl", "is over 4 MiB, too big for a material file"),
        ] {
            let refused = refused(mtllib);
            assert_eq!(refused.len(), 1, "{mtllib}: {refused:?}");
            assert!(
                refused[0].contains(why) && refused[0].contains(mtllib),
                "{refused:?}"
            );
        }
    }

    #[test]
    fn a_collada_source_that_is_not_there_is_an_error_not_a_panic() {
        let path = Path::new("triangle.dae");
        assert_eq!(
            parse_mesh(TRIANGLE.as_bytes(), path).map(|m| m.parts),
            Ok(1)
        );
        // The fuzz harness's shrunk input: the float array's id no longer matches the
        // accessor's source (mesh-loader panicked "no entry found for key").
        let broken = TRIANGLE.replace("id=\"tri-positions-array\"", "id=\"nan\"");
        match parse_mesh(broken.as_bytes(), path) {
            Err(MeshError::Unreadable { message, .. }) => {
                assert!(message.contains("tri-positions-array"), "{message}")
            }
            other => panic!("{other:?}"),
        }
        // A source that reads more floats than its array holds.
        let short = TRIANGLE.replace("count=\"3\" stride=\"3\"", "count=\"4\" stride=\"3\"");
        assert!(matches!(
            parse_mesh(short.as_bytes(), path),
            Err(MeshError::Unreadable { .. })
        ));
    }
}
