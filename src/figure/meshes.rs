//! Mesh files of URDF visuals (STL, COLLADA, OBJ through mesh-loader): where `package://`,
//! `file://` and relative names point, and the meshes themselves, loaded once each.
//!
//! urdf-rs's own `package://` expansion needs ROS and panics without it, so names are
//! resolved here: the packages named explicitly first, then the folders of ROS 1's
//! `ROS_PACKAGE_PATH`, then ROS 2's `AMENT_PREFIX_PATH` (a package lives in
//! `PREFIX/share/NAME`), then a package folder beside the URDF. `package:///NAME/...` (three
//! slashes, which ROS tools accept and TALOS's published URDFs use) means `package://NAME/...`.
//!
//! Files are loaded part by part (mesh-loader's own merge is not used: we merge here, and so
//! see the parts a file drops).

use std::cell::RefCell;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::scene::TriangleMesh;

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
    packages: Vec<(String, PathBuf)>,
    package_roots: Vec<PathBuf>,
    /// ROS 2 install prefixes: package NAME is PREFIX/share/NAME.
    ament_prefixes: Vec<PathBuf>,
    loaded: RefCell<HashMap<PathBuf, Result<LoadedMesh, MeshError>>>,
}

/// The non-empty folders of a colon-separated path variable.
fn folders(value: Option<&str>) -> Vec<PathBuf> {
    value
        .unwrap_or("")
        .split(':')
        .filter(|s| !s.is_empty())
        .map(PathBuf::from)
        .collect()
}

impl MeshLibrary {
    /// For the URDF at `urdf`, with explicit `packages` (NAME, DIR) and `ros_package_path` (the
    /// value of ROS_PACKAGE_PATH, colon-separated folders that hold packages or are one).
    pub fn new(
        urdf: &Path,
        packages: &[(String, PathBuf)],
        ros_package_path: Option<&str>,
    ) -> Self {
        MeshLibrary {
            urdf_folder: urdf.parent().map(Path::to_path_buf).unwrap_or_default(),
            packages: packages.to_vec(),
            package_roots: folders(ros_package_path),
            ament_prefixes: Vec::new(),
            loaded: RefCell::new(HashMap::new()),
        }
    }

    /// Also searches ROS 2's `ament_prefix_path` (the value of AMENT_PREFIX_PATH,
    /// colon-separated install prefixes), after the ROS_PACKAGE_PATH folders.
    pub fn with_ament_prefix_path(mut self, ament_prefix_path: Option<&str>) -> Self {
        self.ament_prefixes = folders(ament_prefix_path);
        self
    }

    /// The file a URDF mesh name points at.
    pub fn resolve(&self, filename: &str) -> Result<PathBuf, MeshError> {
        if let Some(rest) = filename.strip_prefix("package://") {
            let rest = rest.strip_prefix('/').unwrap_or(rest);
            let (package, inside) = rest.split_once('/').unwrap_or((rest, ""));
            if let Some((_, dir)) = self.packages.iter().find(|(name, _)| name == package) {
                return Ok(dir.join(inside));
            }
            for root in &self.package_roots {
                for candidate in [root.join(package), root.clone()] {
                    let named = candidate.file_name().is_some_and(|n| n == package);
                    if named && candidate.is_dir() {
                        return Ok(candidate.join(inside));
                    }
                }
            }
            for prefix in &self.ament_prefixes {
                let candidate = prefix.join("share").join(package);
                if candidate.is_dir() {
                    return Ok(candidate.join(inside));
                }
            }
            // Without ROS, descriptions are often shipped as a folder: the package may sit beside
            // the URDF, or be the folder above a PACKAGE/urdf/robot.urdf layout.
            let beside = self.urdf_folder.join(package);
            if beside.is_dir() {
                return Ok(beside.join(inside));
            }
            if let Some(above) = self.urdf_folder.parent()
                && above.file_name().is_some_and(|n| n == package)
            {
                return Ok(above.join(inside));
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
    // A broken file must give a warning, never take the program down. The parts are merged
    // below, with a running vertex offset: loaded unmerged, the empty ones can be counted.
    let scene = std::panic::catch_unwind(|| mesh_loader::Loader::default().load(path))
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
