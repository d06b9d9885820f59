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
    if !path.is_file() {
        return Err(MeshError::Missing {
            path: path.to_path_buf(),
        });
    }
    let bytes = std::fs::read(path).map_err(|e| MeshError::Unreadable {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    parse_mesh(&bytes, path)
}

/// Parses the bytes of a mesh file as a single triangle mesh with per-vertex normals; `path`
/// tells the format (by its extension where the content does not) and names it in errors,
/// and an OBJ's material files are looked for beside it.
pub fn parse_mesh(bytes: &[u8], path: &Path) -> Result<LoadedMesh, MeshError> {
    // A broken file must give a warning, never take the program down. The parts are merged
    // below, with a running vertex offset: loaded unmerged, the empty ones can be counted.
    let scene =
        std::panic::catch_unwind(|| mesh_loader::Loader::default().load_from_slice(bytes, path))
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
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const TRIANGLE: &str = include_str!("../../tests/data/fuzz/triangle.dae");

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
