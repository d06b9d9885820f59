//! Where ROS package NAME is, as a mesh's `package://NAME/...` and a xacro template's
//! `$(find NAME)` both ask, searched in this order:
//! 1. the packages named explicitly (NAME=DIR);
//! 2. the folders of ROS 1's `ROS_PACKAGE_PATH`, each a folder of packages or a package;
//! 3. the install prefixes of ROS 2's `AMENT_PREFIX_PATH`: the package is `PREFIX/share/NAME`;
//! 4. without ROS, descriptions are often shipped as a folder: a folder named NAME that holds
//!    the file asking, or one beside a folder that holds it.

use std::path::{Path, PathBuf};

/// The package folders known to a command: given explicitly, and from ROS's variables.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PackageFinder {
    explicit: Vec<(String, PathBuf)>,
    ros_roots: Vec<PathBuf>,
    ament_prefixes: Vec<PathBuf>,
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

impl PackageFinder {
    /// Packages given as (NAME, DIR) only.
    pub fn new(explicit: &[(String, PathBuf)]) -> Self {
        Self {
            explicit: explicit.to_vec(),
            ..Self::default()
        }
    }

    /// The given packages, then this process's `ROS_PACKAGE_PATH` and `AMENT_PREFIX_PATH`.
    pub fn from_env(explicit: &[(String, PathBuf)]) -> Self {
        Self::new(explicit)
            .with_ros_package_path(std::env::var("ROS_PACKAGE_PATH").ok().as_deref())
            .with_ament_prefix_path(std::env::var("AMENT_PREFIX_PATH").ok().as_deref())
    }

    /// Searches the folders of `ros_package_path` (ROS_PACKAGE_PATH's value) too.
    pub fn with_ros_package_path(mut self, ros_package_path: Option<&str>) -> Self {
        self.ros_roots = folders(ros_package_path);
        self
    }

    /// Searches the prefixes of `ament_prefix_path` (AMENT_PREFIX_PATH's value) too.
    pub fn with_ament_prefix_path(mut self, ament_prefix_path: Option<&str>) -> Self {
        self.ament_prefixes = folders(ament_prefix_path);
        self
    }

    /// The packages given explicitly, as (NAME, DIR).
    pub fn explicit(&self) -> &[(String, PathBuf)] {
        &self.explicit
    }

    /// The folder of package `name`, for a file in folder `near` that names it.
    pub fn locate(&self, name: &str, near: &Path) -> Option<PathBuf> {
        if let Some((_, dir)) = self.explicit.iter().find(|(given, _)| given == name) {
            return Some(dir.clone());
        }
        let named = |dir: &Path| dir.file_name().is_some_and(|n| n == name);
        for root in &self.ros_roots {
            for candidate in [root.join(name), root.clone()] {
                if named(&candidate) && candidate.is_dir() {
                    return Some(candidate);
                }
            }
        }
        for prefix in &self.ament_prefixes {
            let candidate = prefix.join("share").join(name);
            if candidate.is_dir() {
                return Some(candidate);
            }
        }
        let near = std::path::absolute(near).unwrap_or_else(|_| near.to_path_buf());
        for dir in near.ancestors() {
            if named(dir) {
                return Some(dir.to_path_buf());
            }
            let beside = dir.join(name);
            if beside.is_dir() {
                return Some(beside);
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packages_are_found_in_order() {
        let dir = tempfile::tempdir().expect("temp dir");
        let mkdir = |path: &str| {
            let path = dir.path().join(path);
            std::fs::create_dir_all(&path).expect("dirs");
            path
        };
        let template = mkdir("ws/src/arm_description/urdf");
        let tools = mkdir("ws/src/tools");
        let ros_root = mkdir("ros1");
        let ros_package = mkdir("ros1/gripper");
        let lone_package = mkdir("lone_pkg");
        let prefix = dir.path().join("install/camera");
        let ament_package = mkdir("install/camera/share/camera");
        let ros_path = format!("{}:{}", ros_root.display(), lone_package.display());
        let finder = PackageFinder::new(&[("given".to_string(), PathBuf::from("/opt/given"))])
            .with_ros_package_path(Some(&ros_path))
            .with_ament_prefix_path(Some(&format!("::{}", prefix.display())));
        let find = |name: &str| finder.locate(name, &template);
        assert_eq!(find("given"), Some(PathBuf::from("/opt/given")));
        assert_eq!(find("gripper"), Some(ros_package));
        assert_eq!(find("lone_pkg"), Some(lone_package));
        assert_eq!(find("camera"), Some(ament_package));
        assert_eq!(
            find("arm_description"),
            Some(dir.path().join("ws/src/arm_description"))
        );
        assert_eq!(find("tools"), Some(tools));
        assert_eq!(find("nowhere_to_be_found"), None);
        assert_eq!(finder.explicit().len(), 1);
    }
}
