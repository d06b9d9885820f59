//! The calibrated URDF as an edit of the model's own text: only the `<origin>` of each joint
//! whose origin changed is rewritten, and a comment line before that joint keeps the values it
//! replaced. Every other byte (comments, `<gazebo>`, `<transmission>`, `<ros2_control>`,
//! unknown tags, number formatting, attribute order, indentation) stays, so that the file can
//! go back into the robot it came from.

use std::ops::Range;

use nalgebra::Isometry3;

use super::RobotError;
use super::urdf::pose_to_isometry;

/// Origins closer than this to the nominal ones (mm, and rad) are kept as written: the
/// re-expression of an unmoved joint only differs from it by rounding.
const SAME_MM: f64 = 1e-9;
const SAME_RAD: f64 = 1e-12;

/// A URDF origin in the text: `xyz` and `rpy`, shortest round-trip decimals, never an
/// exponent (some URDF readers take none).
fn triple(values: &[f64; 3]) -> String {
    values
        .iter()
        .map(|v| format!("{v}"))
        .collect::<Vec<_>>()
        .join(" ")
}

fn same_place(a: &urdf_rs::Pose, b: &urdf_rs::Pose) -> bool {
    let (a, b): (Isometry3<f64>, Isometry3<f64>) = (pose_to_isometry(a), pose_to_isometry(b));
    (a.translation.vector - b.translation.vector).norm() < SAME_MM
        && a.rotation.angle_to(&b.rotation) < SAME_RAD
}

/// `calibrated` as its URDF text is written: origins that did not move keep the nominal
/// values (and the text that gave them), so that readers of the text and of the kinematics
/// YAML see the same numbers.
pub fn as_exported(nominal: &urdf_rs::Robot, calibrated: &urdf_rs::Robot) -> urdf_rs::Robot {
    let mut exported = calibrated.clone();
    for joint in &mut exported.joints {
        if let Some(old) = nominal.joints.iter().find(|j| j.name == joint.name)
            && same_place(&old.origin, &joint.origin)
        {
            joint.origin = old.origin.clone();
        }
    }
    exported
}

/// One replacement of a byte range of the text.
struct Edit {
    range: Range<usize>,
    text: String,
}

/// `text` (the nominal URDF that `nominal` was read from) with the joint origins of
/// `calibrated` wherever they differ from the nominal ones, and `provenance` as a comment
/// before the `<robot>` element. `measured` names the joints placed on measured axes; the
/// others that change were only re-expressed after a moved parent, and their comment says so.
pub fn edit_urdf_text(
    text: &str,
    nominal: &urdf_rs::Robot,
    calibrated: &urdf_rs::Robot,
    measured: &[&str],
    provenance: &str,
) -> Result<String, RobotError> {
    let document = roxmltree::Document::parse(text).map_err(|e| RobotError::Write {
        message: format!("the model's text does not parse as XML: {e}"),
    })?;
    let robot = document.root_element();
    let mut edits = Vec::new();
    for (old, new) in nominal.joints.iter().zip(&calibrated.joints) {
        if old.name != new.name {
            return Err(RobotError::Write {
                message: format!(
                    "joint '{}' is not the model's joint '{}'",
                    new.name, old.name
                ),
            });
        }
        if same_place(&old.origin, &new.origin) {
            continue;
        }
        // Joints of <transmission> and <gazebo> share the tag: only <robot>'s own children.
        let element = robot
            .children()
            .find(|n| n.has_tag_name("joint") && n.attribute("name") == Some(old.name.as_str()))
            .ok_or_else(|| RobotError::Write {
                message: format!("joint '{}' is not in the model's text", old.name),
            })?;
        let why = if measured.contains(&old.name.as_str()) {
            "calibrated"
        } else {
            "re-expressed to stay in place after its moved parent"
        };
        edits.extend(origin_edits(text, element, &new.origin, why)?);
    }
    let start = robot.range().start;
    edits.push(Edit {
        range: start..start,
        text: format!("{}\n", comment(provenance)),
    });
    edits.sort_by_key(|e| (e.range.start, e.range.end));
    let mut out = String::with_capacity(text.len() + 256 * edits.len());
    let mut at = 0;
    for edit in edits {
        out.push_str(&text[at..edit.range.start]);
        out.push_str(&edit.text);
        at = edit.range.end;
    }
    out.push_str(&text[at..]);
    Ok(out)
}

/// An XML comment that cannot end early.
fn comment(words: &str) -> String {
    format!("<!-- {} -->", words.replace("--", "- -"))
}

/// The whitespace before `at` on its line, when nothing else precedes it there.
fn indentation(text: &str, at: usize) -> &str {
    let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    let before = &text[line_start..at];
    if before.chars().all(char::is_whitespace) {
        before
    } else {
        ""
    }
}

/// The edits that give `joint` the origin `pose`: its attribute values in place (attributes
/// it lacks appended), or a new `<origin>` line where it had none, and the comment line.
fn origin_edits(
    text: &str,
    joint: roxmltree::Node,
    pose: &urdf_rs::Pose,
    why: &str,
) -> Result<Vec<Edit>, RobotError> {
    let name = joint.attribute("name").unwrap_or_default();
    let values = [("xyz", triple(&pose.xyz)), ("rpy", triple(&pose.rpy))];
    let indent = indentation(text, joint.range().start);
    let mut edits = Vec::new();
    let replaced = match joint.children().find(|n| n.has_tag_name("origin")) {
        Some(origin) => {
            let mut was = Vec::new();
            let mut missing = String::new();
            for (attribute, value) in &values {
                match origin.attributes().find(|a| a.name() == *attribute) {
                    Some(a) => {
                        was.push(format!("{attribute}=\"{}\"", &text[a.range_value()]));
                        edits.push(Edit {
                            range: a.range_value(),
                            text: value.clone(),
                        });
                    }
                    None => {
                        was.push(format!("no {attribute}"));
                        missing.push_str(&format!(" {attribute}=\"{value}\""));
                    }
                }
            }
            if !missing.is_empty() {
                // After the last attribute, or the tag name when there is none.
                let after =
                    origin.attributes().map(|a| a.range().end).max().unwrap_or(
                        origin.range().start + "<".len() + origin.tag_name().name().len(),
                    );
                edits.push(Edit {
                    range: after..after,
                    text: missing,
                });
            }
            format!("the origin was {}", was.join(" "))
        }
        None => {
            let open_end = joint_open_tag_end(text, joint)?;
            let child_indent = joint.children().find(|n| n.is_element()).map_or_else(
                || format!("{indent}  "),
                |n| indentation(text, n.range().start).to_string(),
            );
            edits.push(Edit {
                range: open_end..open_end,
                text: format!(
                    "\n{child_indent}<origin xyz=\"{}\" rpy=\"{}\"/>",
                    values[0].1, values[1].1
                ),
            });
            "it had no <origin> (the identity)".to_string()
        }
    };
    let start = joint.range().start;
    edits.push(Edit {
        range: start..start,
        text: format!(
            "{}\n{indent}",
            comment(&format!("axiscal: joint '{name}' {why}; {replaced}"))
        ),
    });
    Ok(edits)
}

/// The byte after the `>` that opens `joint` (which has children, or it would have none to
/// hold an origin: a self-closing joint is refused).
fn joint_open_tag_end(text: &str, joint: roxmltree::Node) -> Result<usize, RobotError> {
    let range = joint.range();
    let first_child = joint.first_child().map(|c| c.range().start);
    match first_child {
        Some(child) => text[range.start..child]
            .rfind('>')
            .map(|i| range.start + i + 1)
            .ok_or_else(|| RobotError::Write {
                message: format!(
                    "cannot find where joint '{}' opens",
                    joint.attribute("name").unwrap_or_default()
                ),
            }),
        None => Err(RobotError::Write {
            message: format!(
                "joint '{}' is an empty element: it has no parent and child to keep",
                joint.attribute("name").unwrap_or_default()
            ),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = r#"<?xml version="1.0"?>
<robot name="r">
  <link name="a"/> <link name="b"/>
  <!-- keep me -->
  <joint name="j" type="revolute">
    <parent link="a"/>  <child link="b"/>
    <origin rpy="0 0 0"    xyz="0.10 0 0"/>
    <axis xyz="0 0 1"/><limit effort="1" lower="-1" upper="1" velocity="1"/>
  </joint>
  <transmission name="t"><joint name="j"><hardwareInterface>x</hardwareInterface></joint></transmission>
</robot>
"#;

    fn robots(text: &str) -> (urdf_rs::Robot, urdf_rs::Robot) {
        let nominal = urdf_rs::read_from_string(text).expect("parses");
        let mut calibrated = nominal.clone();
        calibrated.joints[0].origin.xyz = urdf_rs::Vec3([0.1, 0.002, -0.25]);
        (nominal, calibrated)
    }

    #[test]
    fn only_the_origin_values_change_and_a_comment_says_what_they_were() {
        let (nominal, calibrated) = robots(TEXT);
        let out =
            edit_urdf_text(TEXT, &nominal, &calibrated, &["j"], "made -- here").expect("edits");
        let expected = TEXT
            .replace(
                "<robot name",
                "<!-- made - - here -->\n<robot name",
            )
            .replace(
                "  <joint name=\"j\"",
                "  <!-- axiscal: joint 'j' calibrated; the origin was xyz=\"0.10 0 0\" rpy=\"0 0 0\" -->\n  <joint name=\"j\"",
            )
            .replace("xyz=\"0.10 0 0\"/>", "xyz=\"0.1 0.002 -0.25\"/>");
        assert_eq!(out, expected);
        let back = urdf_rs::read_from_string(&out).expect("reads back");
        assert_eq!(
            (*back.joints[0].origin.xyz, *back.joints[0].origin.rpy),
            (
                *calibrated.joints[0].origin.xyz,
                *calibrated.joints[0].origin.rpy
            )
        );
    }

    #[test]
    fn a_joint_without_an_origin_gains_one_and_partial_origins_are_completed() {
        let no_origin = TEXT.replace("    <origin rpy=\"0 0 0\"    xyz=\"0.10 0 0\"/>\n", "");
        let (nominal, calibrated) = robots(&no_origin);
        let out = edit_urdf_text(&no_origin, &nominal, &calibrated, &[], "p").expect("edits");
        assert!(out.contains(
            "<joint name=\"j\" type=\"revolute\">\n    <origin xyz=\"0.1 0.002 -0.25\" rpy=\"0 0 0\"/>\n    <parent"
        ), "{out}");
        assert!(out.contains(
            "joint 'j' re-expressed to stay in place after its moved parent; it had no <origin>"
        ));
        let only_xyz = TEXT.replace("rpy=\"0 0 0\"    ", "");
        let (nominal, mut calibrated) = robots(&only_xyz);
        calibrated.joints[0].origin.rpy = urdf_rs::Vec3([0.0, 0.0, 0.5]);
        let out = edit_urdf_text(&only_xyz, &nominal, &calibrated, &["j"], "p").expect("edits");
        assert!(
            out.contains("<origin xyz=\"0.1 0.002 -0.25\" rpy=\"0 0 0.5\"/>"),
            "{out}"
        );
        let back = urdf_rs::read_from_string(&out).expect("reads back");
        assert_eq!(
            (*back.joints[0].origin.xyz, *back.joints[0].origin.rpy),
            (
                *calibrated.joints[0].origin.xyz,
                *calibrated.joints[0].origin.rpy
            )
        );
    }

    #[test]
    fn unchanged_origins_keep_their_text() {
        let (nominal, _) = robots(TEXT);
        let out = edit_urdf_text(TEXT, &nominal, &nominal, &["j"], "p").expect("edits");
        assert_eq!(out, TEXT.replace("<robot name", "<!-- p -->\n<robot name"));
    }
}
