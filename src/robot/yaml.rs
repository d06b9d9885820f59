//! The calibration as a kinematics YAML, the file ROS xacro descriptions read their joint
//! origins from: per revolute joint of the chain, `x, y, z, roll, pitch, yaw` of the joint
//! origin in its parent link (metres, radians), the values of the calibrated URDF.
//!
//! Universal Robots' layout also carries the `hash` that ur_description reads (a file without
//! it does not expand). A controller's file holds `calib_` and the controller's own checksum;
//! axiscal writes `calib_axiscal_` and a digest of the values it wrote (see [`ur_hash`]), so
//! the two cannot be mistaken for one another.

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
                "Universal Robots' kinematics: shoulder, upper_arm, forearm, wrist_1..3, and a hash calib_axiscal_..."
            }
        }
    }
}

impl YamlStyle {
    /// Whether `chain` can be written in this layout: Universal Robots' has six joints. Checked
    /// before solving too, so that a wrong `--yaml-style` does not wait for the solve.
    pub fn check(self, chain: &Chain) -> Result<(), RobotError> {
        match self {
            YamlStyle::Ur if chain.len() != UR_KEYS.len() => Err(RobotError::Yaml {
                message: format!(
                    "--yaml-style ur writes Universal Robots' six joints ({}), and this model's chain \
                     has {} movable joints; pass --yaml-style joints, which writes every joint under \
                     its URDF name",
                    UR_KEYS.join(", "),
                    chain.len()
                ),
            }),
            _ => Ok(()),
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

/// The `hash:` of a UR kinematics file axiscal writes: `calib_axiscal_` and the 64-bit FNV-1a
/// digest, as 16 lower-case hex digits, of the `values` as written (each followed by a newline:
/// `x` to `yaw` of `shoulder`, then of `upper_arm`, ... `wrist_3`). The same values give the
/// same hash; a controller's is `calib_` and decimal digits, so none is mistaken for one.
pub fn ur_hash<'a>(values: impl IntoIterator<Item = &'a str>) -> String {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0100_0000_01b3;
    let mut digest = OFFSET;
    for value in values {
        for byte in value.bytes().chain(std::iter::once(b'\n')) {
            digest = (digest ^ u64::from(byte)).wrapping_mul(PRIME);
        }
    }
    format!("calib_axiscal_{digest:016x}")
}

/// The YAML text for the revolute joints of `chain` in `robot` (the calibrated URDF), under a
/// `#` header of `header` lines.
pub fn kinematics_yaml(
    robot: &urdf_rs::Robot,
    chain: &Chain,
    style: YamlStyle,
    header: &[String],
) -> Result<String, RobotError> {
    style.check(chain)?;
    let mut origins = Vec::with_capacity(chain.len());
    for joint in chain.joints() {
        let urdf_joint = robot
            .joints
            .iter()
            .find(|j| j.name == joint.name)
            .ok_or_else(|| RobotError::Yaml {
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
            let _ = writeln!(out, "kinematics:");
            ("  ", UR_KEYS.to_vec())
        }
    };
    let mut written = Vec::with_capacity(6 * origins.len());
    for (key, (name, origin)) in keys.iter().zip(&origins) {
        if style == YamlStyle::Ur {
            let _ = writeln!(out, "{indent}# {name}");
        }
        let _ = writeln!(out, "{indent}{}:", yaml_key(key));
        let values = origin.xyz.iter().chain(origin.rpy.iter());
        for (field, value) in ["x", "y", "z", "roll", "pitch", "yaw"].iter().zip(values) {
            let text = number(*value);
            let _ = writeln!(out, "{indent}  {field}: {text}");
            written.push(text);
        }
    }
    if style == YamlStyle::Ur {
        let _ = writeln!(
            out,
            "{indent}# Not a controller's calibration: calib_axiscal_ and the FNV-1a 64 digest of the values above (README)."
        );
        let _ = writeln!(
            out,
            "{indent}hash: {}",
            ur_hash(written.iter().map(String::as_str))
        );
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
    fn the_hash_is_fnv1a_of_the_values_as_written() {
        // FNV-1a 64's published vectors: "" and "a".
        let fnv = |text: &str| {
            text.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |d, b| {
                (d ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
            })
        };
        assert_eq!(fnv(""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv("a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(ur_hash(["a"]), format!("calib_axiscal_{:016x}", fnv("a\n")));
        assert_eq!(
            ur_hash(["0.0", "0.1625"]),
            format!("calib_axiscal_{:016x}", fnv("0.0\n0.1625\n"))
        );
        // Where one value's text ends is part of what is digested.
        assert_ne!(ur_hash(["0.01", "625"]), ur_hash(["0.0", "1625"]));
    }

    #[test]
    fn keys_that_yaml_would_read_otherwise_are_quoted() {
        assert_eq!(yaml_key("wrist_1_joint"), "wrist_1_joint");
        assert_eq!(yaml_key("yes"), "\"yes\"");
        assert_eq!(yaml_key("1st"), "\"1st\"");
        assert_eq!(yaml_key("a: b"), "\"a: b\"");
    }
}
