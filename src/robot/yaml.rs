//! The calibration as a kinematics YAML, the file ROS xacro descriptions read their joint
//! origins from: per revolute joint of the chain, `x, y, z, roll, pitch, yaw` of the joint
//! origin in its parent link (metres, radians), the values of the calibrated URDF.

use std::fmt::Write;

use super::{Chain, RobotError};
use crate::Choice;

/// How the joints are laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum YamlStyle {
    /// One top-level key per joint, by its URDF name.
    Joints,
    /// Universal Robots' `default_kinematics.yaml`: `kinematics:` with `shoulder`,
    /// `upper_arm`, `forearm`, `wrist_1`, `wrist_2` and `wrist_3`, joints 1 to 6 in order.
    Ur,
}

impl Choice for YamlStyle {
    const ALL: &'static [Self] = &[YamlStyle::Joints, YamlStyle::Ur];
    fn name(self) -> &'static str {
        match self {
            YamlStyle::Joints => "joints",
            YamlStyle::Ur => "ur",
        }
    }
    fn description(self) -> &'static str {
        match self {
            YamlStyle::Joints => "one entry per revolute joint, keyed by its URDF name",
            YamlStyle::Ur => {
                "Universal Robots' kinematics: shoulder, upper_arm, forearm, wrist_1..3 (no hash)"
            }
        }
    }
}

/// The UR keys of joints 1 to 6.
const UR_KEYS: [&str; 6] = [
    "shoulder",
    "upper_arm",
    "forearm",
    "wrist_1",
    "wrist_2",
    "wrist_3",
];

/// A number as YAML 1.1 and 1.2 both read a float: decimals with a point, never an exponent
/// (PyYAML, which xacro uses, reads `1e-5` as a string). Shortest round trip, so that the
/// values are the URDF's to the last bit.
fn number(v: f64) -> String {
    let text = format!("{v}");
    if text.contains('.') {
        text
    } else {
        format!("{text}.0")
    }
}

/// The YAML text for the revolute joints of `chain` in `robot` (the calibrated URDF), under a
/// `#` header of `header` lines.
pub fn kinematics_yaml(
    robot: &urdf_rs::Robot,
    chain: &Chain,
    style: YamlStyle,
    header: &[String],
) -> Result<String, RobotError> {
    let mut origins = Vec::with_capacity(chain.len());
    for joint in chain.joints() {
        let urdf_joint = robot
            .joints
            .iter()
            .find(|j| j.name == joint.name)
            .ok_or_else(|| RobotError::Write {
                message: format!("joint '{}' is not in the calibrated robot", joint.name),
            })?;
        origins.push((joint.name.as_str(), &urdf_joint.origin));
    }
    let mut out = String::new();
    for line in header {
        let _ = writeln!(out, "# {line}");
    }
    let (indent, keys): (&str, Vec<&str>) = match style {
        YamlStyle::Joints => ("", origins.iter().map(|(name, _)| *name).collect()),
        YamlStyle::Ur => {
            if origins.len() != UR_KEYS.len() {
                return Err(RobotError::Write {
                    message: format!(
                        "Universal Robots' kinematics has 6 joints; this chain has {}",
                        origins.len()
                    ),
                });
            }
            let _ = writeln!(
                out,
                "# The UR hash is left out: it identifies a controller's own calibration, which this is not."
            );
            let _ = writeln!(out, "kinematics:");
            ("  ", UR_KEYS.to_vec())
        }
    };
    for (key, (name, origin)) in keys.iter().zip(&origins) {
        if style == YamlStyle::Ur {
            let _ = writeln!(out, "{indent}# {name}");
        }
        let _ = writeln!(out, "{indent}{}:", yaml_key(key));
        let values = origin.xyz.iter().chain(origin.rpy.iter());
        for (field, value) in ["x", "y", "z", "roll", "pitch", "yaw"].iter().zip(values) {
            let _ = writeln!(out, "{indent}  {field}: {}", number(*value));
        }
    }
    Ok(out)
}

/// A mapping key: plain where YAML reads it back as the same string, else quoted.
fn yaml_key(key: &str) -> String {
    let plain = !key.is_empty()
        && key
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '/' | '.'))
        && key.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
        && !matches!(
            key.to_ascii_lowercase().as_str(),
            "y" | "n" | "yes" | "no" | "on" | "off" | "true" | "false" | "null"
        );
    if plain {
        key.to_string()
    } else {
        format!("\"{}\"", key.replace('\\', "\\\\").replace('"', "\\\""))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_floats_to_every_yaml_reader() {
        assert_eq!(number(0.0), "0.0");
        assert_eq!(number(-0.0), "-0.0");
        assert_eq!(number(1e-5), "0.00001");
        assert_eq!(number(0.089159), "0.089159");
        assert_eq!(number(2.0), "2.0");
    }

    #[test]
    fn keys_that_yaml_would_read_otherwise_are_quoted() {
        assert_eq!(yaml_key("wrist_1_joint"), "wrist_1_joint");
        assert_eq!(yaml_key("yes"), "\"yes\"");
        assert_eq!(yaml_key("1st"), "\"1st\"");
        assert_eq!(yaml_key("a: b"), "\"a: b\"");
    }
}
