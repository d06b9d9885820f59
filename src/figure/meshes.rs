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

/// Loads one mesh file as a single triangle mesh with per-vertex normals.
fn load(path: &Path) -> Result<LoadedMesh, MeshError> {
    if path.is_dir() {
        return Err(MeshError::IsAFolder {
            path: path.to_path_buf(),
        });
    }
    if !path.is_file() {
        return Err(MeshError::Missing {
            path: path.to_path_buf(),
        });
    }
    // mesh-loader's COLLADA reader (and the roxmltree under it) recurses per element: a file
    // nested 30,000 deep would overflow the stack, which `catch_unwind` cannot catch.
    let collada = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("dae"));
    if collada
        && let Ok(text) = std::fs::read_to_string(path)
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
    let bytes = std::fs::read(path).map_err(|e| MeshError::Unreadable {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let scene =
        std::panic::catch_unwind(|| mesh_loader::Loader::default().load_from_slice(&bytes, path))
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
        stl_count_mismatch: stl_count_mismatch(path, &bytes),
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
