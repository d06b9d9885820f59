//! xacro descriptions in: `robot.urdf.xacro` expanded in process by xacro-rs (properties,
//! macros, includes, if/unless, args, `load_yaml`), with `$(find PKG)` resolved by a
//! [`PackageFinder`], as meshes' `package://` names are.
//! The expanded text is then the model's text, which the calibrated URDF edits. Built without
//! the `xacro` feature, a template is refused with the command that expands it.

use std::path::{Path, PathBuf};

use super::PackageFinder;
use crate::io::InputError;

/// How a model is read: what a xacro expansion is given (its args, `name:=value`, and where
/// packages are), and the link its chain ends at, template or not.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct XacroInputs {
    pub args: Vec<(String, String)>,
    pub packages: PackageFinder,
    /// The link the chain ends at (`--tip`, see [`crate::robot::RobotModel::with_tip`]);
    /// `None` for the default chain.
    pub tip: Option<String>,
}

/// Whether `path` names a xacro template (`.xacro`, as in `robot.urdf.xacro`).
pub fn is_xacro(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("xacro"))
}

/// The command that expands `path` with ROS's own xacro, for errors.
fn ros_command(path: &Path) -> String {
    format!("xacro {} > robot.urdf", path.display())
}

/// `$(find PKG)`: the folder of package PKG.
#[cfg_attr(not(feature = "xacro"), allow(dead_code))]
struct Find {
    packages: PackageFinder,
    /// The template's folder: a package holds it, or sits beside one of its ancestors.
    start: PathBuf,
}

#[cfg(feature = "xacro")]
impl xacro_rs::extensions::ExtensionHandler for Find {
    fn resolve(
        &self,
        command: &str,
        args_raw: &str,
    ) -> Result<Option<String>, Box<dyn std::error::Error>> {
        if command != "find" {
            return Ok(None);
        }
        let package = args_raw.trim();
        match self.packages.locate(package, &self.start) {
            Some(dir) => Ok(Some(dir.display().to_string())),
            None => Err(format!(
                "package '{package}' not found: it is neither given (--package-path), nor on ROS_PACKAGE_PATH or AMENT_PREFIX_PATH, nor a folder holding or beside the template's folders"
            )
            .into()),
        }
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}

/// The URDF text that the xacro template at `path` expands to.
#[cfg(feature = "xacro")]
pub fn expand_xacro(path: &Path, inputs: &XacroInputs) -> Result<String, InputError> {
    // xacro-rs recurses per element: a template nested too deep is refused before it runs, and
    // one that is no text (or never ends) before it is read unbounded.
    let text = crate::io::lines::read_text(path, "xacro template")?;
    crate::io::xml::check_xml_depth(&text, path)?;
    let start = std::fs::canonicalize(path)
        .ok()
        .and_then(|p| p.parent().map(Path::to_path_buf))
        .unwrap_or_else(|| PathBuf::from("."));
    // Every included file is read as the template is: bounded in size, no NUL byte, nested
    // at most MAX_XML_DEPTH deep (xmltree, which parses it, recurses per element too). Chains
    // of includes are bounded by xacro-rs's expansion depth (50: includes, macro calls and
    // elements nested together), past which it stops with its recursion-limit error.
    let mut builder = xacro_rs::XacroProcessor::builder()
        .with_extension(Box::new(Find {
            packages: inputs.packages.clone(),
            start,
        }))
        .with_include_reader(|included: &Path| {
            let text = crate::io::lines::read_text(included, "included xacro file")
                .map_err(|e| e.to_string())?;
            crate::io::xml::check_xml_depth(&text, included).map_err(|e| e.to_string())?;
            Ok(text)
        });
    for (name, value) in &inputs.args {
        builder = builder.with_arg(name.clone(), value.clone());
    }
    // Run on the text read above: the template is read once (a pipe cannot be read twice).
    builder.build().run_from_string_at(&text, path).map_err(|e| {
        InputError::new(
            path,
            format!("cannot expand the xacro template: {e}"),
            format!(
                "give the args and package folders it needs, or expand it with ROS's own tool (`{}`) and pass the URDF",
                ros_command(path)
            ),
        )
    })
}

/// Without the `xacro` feature: a clear refusal that says how to expand the template.
#[cfg(not(feature = "xacro"))]
pub fn expand_xacro(path: &Path, _inputs: &XacroInputs) -> Result<String, InputError> {
    Err(InputError::new(
        path,
        "this axiscal was built without xacro support (its `xacro` feature)",
        format!(
            "expand the template with ROS's xacro (`{}`) and pass the URDF, or build axiscal with its default features",
            ros_command(path)
        ),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xacro_files_are_told_by_their_extension() {
        assert!(is_xacro(Path::new("ur5.urdf.xacro")));
        assert!(is_xacro(Path::new("arm.XACRO")));
        assert!(!is_xacro(Path::new("ur5.urdf")));
    }

    #[cfg(not(feature = "xacro"))]
    #[test]
    fn without_the_feature_a_template_is_refused_with_the_command_that_expands_it() {
        let e = expand_xacro(Path::new("arm.urdf.xacro"), &XacroInputs::default())
            .expect_err("refused");
        assert!(
            e.to_string().contains("xacro arm.urdf.xacro > robot.urdf"),
            "{e}"
        );
    }
}
