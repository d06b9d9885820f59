//! The message types read from bags, decoded from CDR by their standard definitions, and
//! the check that a bag's own schema (an MCAP ros2msg record) has the same fields.

use std::collections::HashMap;

use super::cdr::{Cdr, CdrError};

/// A header: the stamp (seconds and nanoseconds) and the frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Header {
    pub sec: i32,
    pub nanosec: u32,
    pub frame_id: String,
}

impl Header {
    /// The stamp in nanoseconds since the epoch (negative before it).
    pub fn stamp_ns(&self) -> i64 {
        i64::from(self.sec) * 1_000_000_000 + i64::from(self.nanosec)
    }
}

/// `sensor_msgs/msg/JointState`: positions in radians (or metres), by joint name.
#[derive(Debug, Clone, PartialEq)]
pub struct JointState {
    pub header: Header,
    pub name: Vec<String>,
    pub position: Vec<f64>,
    pub velocity: Vec<f64>,
    pub effort: Vec<f64>,
}

/// `geometry_msgs/msg/PointStamped`.
#[derive(Debug, Clone, PartialEq)]
pub struct PointStamped {
    pub header: Header,
    pub point: [f64; 3],
}

/// A pose: position and orientation quaternion (x, y, z, w).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    pub position: [f64; 3],
    pub orientation: [f64; 4],
}

/// `geometry_msgs/msg/PoseStamped`.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseStamped {
    pub header: Header,
    pub pose: Pose,
}

/// `geometry_msgs/msg/TransformStamped`: the child frame in the header's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct TransformStamped {
    pub header: Header,
    pub child_frame_id: String,
    pub translation: [f64; 3],
    pub rotation: [f64; 4],
}

/// One marker of mocap4r2's `Markers`.
#[derive(Debug, Clone, PartialEq)]
pub struct MocapMarker {
    /// USE_NAME 0, USE_INDEX 1, USE_BOTH 2: which of index and name identify the marker.
    pub id_type: i8,
    pub marker_index: i32,
    pub marker_name: String,
    pub translation: [f64; 3],
}

/// `mocap4r2_msgs/msg/Markers`.
#[derive(Debug, Clone, PartialEq)]
pub struct MocapMarkers {
    pub header: Header,
    pub frame_number: u32,
    pub markers: Vec<MocapMarker>,
}

/// One marker of a `visualization_msgs/msg/MarkerArray`: what identifies it and its pose
/// (the rest, its look, is skipped).
#[derive(Debug, Clone, PartialEq)]
pub struct VisualMarker {
    pub header: Header,
    pub ns: String,
    pub id: i32,
    pub pose: Pose,
}

/// A decoded message of one of the [`READABLE`] types.
#[derive(Debug, Clone, PartialEq)]
pub enum Message {
    JointState(JointState),
    PointStamped(PointStamped),
    PoseStamped(PoseStamped),
    TransformStamped(TransformStamped),
    /// `tf2_msgs/msg/TFMessage`.
    Transforms(Vec<TransformStamped>),
    MocapMarkers(MocapMarkers),
    /// `visualization_msgs/msg/MarkerArray`.
    MarkerArray(Vec<VisualMarker>),
}

/// The message types decoded, as bags name them.
pub const READABLE: [&str; 7] = [
    "sensor_msgs/msg/JointState",
    "geometry_msgs/msg/PointStamped",
    "geometry_msgs/msg/PoseStamped",
    "geometry_msgs/msg/TransformStamped",
    "tf2_msgs/msg/TFMessage",
    "mocap4r2_msgs/msg/Markers",
    "visualization_msgs/msg/MarkerArray",
];

/// Decodes a message of `type_name` (one of [`READABLE`]; `None` for any other).
pub fn decode(type_name: &str, bytes: &[u8]) -> Option<Result<Message, CdrError>> {
    let decoder: fn(&mut Cdr) -> Result<Message, CdrError> = match type_name {
        "sensor_msgs/msg/JointState" => |c| joint_state(c).map(Message::JointState),
        "geometry_msgs/msg/PointStamped" => |c| {
            Ok(Message::PointStamped(PointStamped {
                header: header(c)?,
                point: xyz(c, "point")?,
            }))
        },
        "geometry_msgs/msg/PoseStamped" => |c| {
            Ok(Message::PoseStamped(PoseStamped {
                header: header(c)?,
                pose: pose(c)?,
            }))
        },
        "geometry_msgs/msg/TransformStamped" => |c| transform(c).map(Message::TransformStamped),
        "tf2_msgs/msg/TFMessage" => |c| {
            let count = c.count("transforms", TRANSFORM_MIN_BYTES)?;
            let transforms = (0..count).map(|_| transform(c)).collect::<Result<_, _>>()?;
            Ok(Message::Transforms(transforms))
        },
        "mocap4r2_msgs/msg/Markers" => |c| mocap_markers(c).map(Message::MocapMarkers),
        "visualization_msgs/msg/MarkerArray" => |c| {
            let count = c.count("markers", VISUAL_MARKER_MIN_BYTES)?;
            let markers = (0..count)
                .map(|_| visual_marker(c))
                .collect::<Result<_, _>>()?;
            Ok(Message::MarkerArray(markers))
        },
        _ => return None,
    };
    Some(Cdr::new(bytes).and_then(|mut cdr| decoder(&mut cdr)))
}

/// The fewest bytes of a serialized header (stamp, empty frame): bounds sequence counts.
const HEADER_MIN_BYTES: usize = 12;
const TRANSFORM_MIN_BYTES: usize = HEADER_MIN_BYTES + 4 + 7 * 8;
const VISUAL_MARKER_MIN_BYTES: usize = HEADER_MIN_BYTES + 4 + 12 + 7 * 8;

fn header(c: &mut Cdr) -> Result<Header, CdrError> {
    Ok(Header {
        sec: c.i32("header.stamp.sec")?,
        nanosec: c.u32("header.stamp.nanosec")?,
        frame_id: c.string("header.frame_id")?,
    })
}

fn xyz(c: &mut Cdr, what: &str) -> Result<[f64; 3], CdrError> {
    Ok([c.f64(what)?, c.f64(what)?, c.f64(what)?])
}

fn quaternion(c: &mut Cdr, what: &str) -> Result<[f64; 4], CdrError> {
    Ok([c.f64(what)?, c.f64(what)?, c.f64(what)?, c.f64(what)?])
}

fn pose(c: &mut Cdr) -> Result<Pose, CdrError> {
    Ok(Pose {
        position: xyz(c, "pose.position")?,
        orientation: quaternion(c, "pose.orientation")?,
    })
}

fn joint_state(c: &mut Cdr) -> Result<JointState, CdrError> {
    Ok(JointState {
        header: header(c)?,
        name: c.strings("name")?,
        position: c.f64s("position")?,
        velocity: c.f64s("velocity")?,
        effort: c.f64s("effort")?,
    })
}

fn transform(c: &mut Cdr) -> Result<TransformStamped, CdrError> {
    Ok(TransformStamped {
        header: header(c)?,
        child_frame_id: c.string("child_frame_id")?,
        translation: xyz(c, "transform.translation")?,
        rotation: quaternion(c, "transform.rotation")?,
    })
}

fn mocap_markers(c: &mut Cdr) -> Result<MocapMarkers, CdrError> {
    let header = header(c)?;
    let frame_number = c.u32("frame_number")?;
    let count = c.count("markers", 1 + 4 + 4 + 24)?;
    let markers = (0..count)
        .map(|_| {
            Ok(MocapMarker {
                id_type: c.i8("markers.id_type")?,
                marker_index: c.i32("markers.marker_index")?,
                marker_name: c.string("markers.marker_name")?,
                translation: xyz(c, "markers.translation")?,
            })
        })
        .collect::<Result<_, CdrError>>()?;
    Ok(MocapMarkers {
        header,
        frame_number,
        markers,
    })
}

/// A `visualization_msgs/msg/Marker` as Humble and later define it; the fields after the
/// pose are read only to reach the next marker.
fn visual_marker(c: &mut Cdr) -> Result<VisualMarker, CdrError> {
    let header = header(c)?;
    let ns = c.string("ns")?;
    let id = c.i32("id")?;
    c.i32("type")?;
    c.i32("action")?;
    let pose = pose(c)?;
    xyz(c, "scale")?;
    for _ in 0..4 {
        c.f32("color")?;
    }
    c.i32("lifetime.sec")?;
    c.u32("lifetime.nanosec")?;
    c.bool("frame_locked")?;
    c.skip_sequence("points", 24, 8)?;
    c.skip_sequence("colors", 16, 4)?;
    c.string("texture_resource")?;
    self::header(c)?; // texture.header
    c.string("texture.format")?;
    c.skip_sequence("texture.data", 1, 1)?;
    c.skip_sequence("uv_coordinates", 8, 4)?;
    c.string("text")?;
    c.string("mesh_resource")?;
    c.string("mesh_file.filename")?;
    c.skip_sequence("mesh_file.data", 1, 1)?;
    c.bool("mesh_use_embedded_materials")?;
    Ok(VisualMarker {
        header,
        ns,
        id,
        pose,
    })
}

/// The standard definitions of the decoded types and of every type inside them (Humble and
/// later): type, then its fields as `type name`, types written `package/Type`.
const STANDARD: &[(&str, &[&str])] = &[
    ("builtin_interfaces/Time", &["int32 sec", "uint32 nanosec"]),
    (
        "builtin_interfaces/Duration",
        &["int32 sec", "uint32 nanosec"],
    ),
    (
        "std_msgs/Header",
        &["builtin_interfaces/Time stamp", "string frame_id"],
    ),
    (
        "std_msgs/ColorRGBA",
        &["float32 r", "float32 g", "float32 b", "float32 a"],
    ),
    (
        "sensor_msgs/JointState",
        &[
            "std_msgs/Header header",
            "string[] name",
            "float64[] position",
            "float64[] velocity",
            "float64[] effort",
        ],
    ),
    (
        "sensor_msgs/CompressedImage",
        &["std_msgs/Header header", "string format", "uint8[] data"],
    ),
    (
        "geometry_msgs/Point",
        &["float64 x", "float64 y", "float64 z"],
    ),
    (
        "geometry_msgs/Vector3",
        &["float64 x", "float64 y", "float64 z"],
    ),
    (
        "geometry_msgs/Quaternion",
        &["float64 x", "float64 y", "float64 z", "float64 w"],
    ),
    (
        "geometry_msgs/Pose",
        &[
            "geometry_msgs/Point position",
            "geometry_msgs/Quaternion orientation",
        ],
    ),
    (
        "geometry_msgs/Transform",
        &[
            "geometry_msgs/Vector3 translation",
            "geometry_msgs/Quaternion rotation",
        ],
    ),
    (
        "geometry_msgs/PointStamped",
        &["std_msgs/Header header", "geometry_msgs/Point point"],
    ),
    (
        "geometry_msgs/PoseStamped",
        &["std_msgs/Header header", "geometry_msgs/Pose pose"],
    ),
    (
        "geometry_msgs/TransformStamped",
        &[
            "std_msgs/Header header",
            "string child_frame_id",
            "geometry_msgs/Transform transform",
        ],
    ),
    (
        "tf2_msgs/TFMessage",
        &["geometry_msgs/TransformStamped[] transforms"],
    ),
    (
        "mocap4r2_msgs/Marker",
        &[
            "int8 id_type",
            "int32 marker_index",
            "string marker_name",
            "geometry_msgs/Point translation",
        ],
    ),
    (
        "mocap4r2_msgs/Markers",
        &[
            "std_msgs/Header header",
            "uint32 frame_number",
            "mocap4r2_msgs/Marker[] markers",
        ],
    ),
    (
        "visualization_msgs/UVCoordinate",
        &["float32 u", "float32 v"],
    ),
    (
        "visualization_msgs/MeshFile",
        &["string filename", "uint8[] data"],
    ),
    (
        "visualization_msgs/Marker",
        &[
            "std_msgs/Header header",
            "string ns",
            "int32 id",
            "int32 type",
            "int32 action",
            "geometry_msgs/Pose pose",
            "geometry_msgs/Vector3 scale",
            "std_msgs/ColorRGBA color",
            "builtin_interfaces/Duration lifetime",
            "bool frame_locked",
            "geometry_msgs/Point[] points",
            "std_msgs/ColorRGBA[] colors",
            "string texture_resource",
            "sensor_msgs/CompressedImage texture",
            "visualization_msgs/UVCoordinate[] uv_coordinates",
            "string text",
            "string mesh_resource",
            "visualization_msgs/MeshFile mesh_file",
            "bool mesh_use_embedded_materials",
        ],
    ),
    (
        "visualization_msgs/MarkerArray",
        &["visualization_msgs/Marker[] markers"],
    ),
];

/// `pkg/msg/Type` as `pkg/Type`.
fn short_name(type_name: &str) -> String {
    type_name.replacen("/msg/", "/", 1)
}

/// A field type of a definition in package `package` as `pkg/Type` (primitives as they are,
/// ROS 1's `time` and `duration` as builtin_interfaces), its array suffix kept.
fn normalize_type(field_type: &str, package: &str) -> String {
    let (base, suffix) = match field_type.find('[') {
        Some(at) => field_type.split_at(at),
        None => (field_type, ""),
    };
    const PRIMITIVES: [&str; 17] = [
        "bool", "byte", "char", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64",
        "uint64", "float32", "float64", "string", "wstring", "float", "double",
    ];
    let base = match base {
        "time" => "builtin_interfaces/Time".to_owned(),
        "duration" => "builtin_interfaces/Duration".to_owned(),
        "Header" => "std_msgs/Header".to_owned(),
        b if PRIMITIVES.contains(&b) || b.starts_with("string<") => b.to_owned(),
        b if b.contains('/') => short_name(b),
        b => format!("{package}/{b}"),
    };
    format!("{base}{suffix}")
}

/// The fields of each type in a ros2msg schema text (the top type is `type_name`; the
/// types inside follow after lines of `=`, each from `MSG: pkg/Type`): `type name` each,
/// normalized, constants and comments left out.
fn schema_fields(type_name: &str, text: &str) -> HashMap<String, Vec<String>> {
    let mut types = HashMap::new();
    let mut current = short_name(type_name);
    let mut fields = Vec::new();
    for line in text.lines() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        if line.starts_with("===") {
            types.insert(std::mem::take(&mut current), std::mem::take(&mut fields));
            continue;
        }
        if let Some(name) = line.strip_prefix("MSG:") {
            current = short_name(name.trim());
            continue;
        }
        let mut words = line.split_whitespace();
        let (Some(field_type), Some(name)) = (words.next(), words.next()) else {
            continue;
        };
        if name.contains('=') || words.next().is_some_and(|w| w.starts_with('=')) {
            continue; // a constant
        }
        let package = current.split('/').next().unwrap_or("");
        fields.push(format!("{} {name}", normalize_type(field_type, package)));
    }
    types.insert(current, fields);
    types.remove("");
    types
}

/// Compares a bag's ros2msg schema for `type_name` with the standard definitions, for the
/// type and every type inside it that the schema defines: `Err` says the first field that
/// differs.
pub fn check_schema(type_name: &str, text: &str) -> Result<(), String> {
    let bag = schema_fields(type_name, text);
    let mut pending = vec![short_name(type_name)];
    let mut seen = Vec::new();
    while let Some(name) = pending.pop() {
        if seen.contains(&name) {
            continue;
        }
        let Some((_, standard)) = STANDARD.iter().find(|(n, _)| *n == name) else {
            continue;
        };
        seen.push(name.clone());
        for field in *standard {
            let field_type = field.split(' ').next().unwrap_or("");
            if field_type.contains('/') {
                pending.push(field_type.trim_end_matches("[]").to_owned());
            }
        }
        let Some(fields) = bag.get(&name) else {
            if name == short_name(type_name) {
                return Err(format!("the schema does not define {name}"));
            }
            continue; // a type the schema takes as known, such as builtin_interfaces/Time
        };
        if fields
            .iter()
            .map(String::as_str)
            .ne(standard.iter().copied())
        {
            let at = fields
                .iter()
                .zip(standard.iter())
                .position(|(a, b)| a != b)
                .unwrap_or(fields.len().min(standard.len()));
            let shown = |f: Option<&str>| f.map_or("nothing".to_owned(), |f| format!("`{f}`"));
            return Err(format!(
                "{name} field {}: the bag's schema has {}, the standard definition {}",
                at + 1,
                shown(fields.get(at).map(String::as_str)),
                shown(standard.get(at).copied())
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standard_ros2_text_matches_and_a_changed_field_is_named() {
        let text = "std_msgs/Header header\ngeometry_msgs/Point point\n\
                    ================\nMSG: std_msgs/Header\n# stamp\nbuiltin_interfaces/Time stamp\n\
                    string frame_id\n================\nMSG: geometry_msgs/Point\n\
                    float64 x\nfloat64 y\nfloat64 z\n";
        assert_eq!(check_schema("geometry_msgs/msg/PointStamped", text), Ok(()));
        let ros1_style = text.replace("builtin_interfaces/Time stamp", "time stamp");
        assert_eq!(
            check_schema("geometry_msgs/msg/PointStamped", &ros1_style),
            Ok(())
        );
        let changed = text.replace("float64 z", "float32 z");
        let error = check_schema("geometry_msgs/msg/PointStamped", &changed).unwrap_err();
        assert!(
            error.contains("geometry_msgs/Point field 3")
                && error.contains("`float32 z`")
                && error.contains("`float64 z`"),
            "{error}"
        );
    }

    #[test]
    fn constants_are_not_fields() {
        let text = "int8 USE_NAME=0\nint8 USE_BOTH = 2\nint8 id_type\nint32 marker_index\n\
                    string marker_name\ngeometry_msgs/Point translation\n";
        assert_eq!(check_schema("mocap4r2_msgs/msg/Marker", text), Ok(()));
    }

    #[test]
    fn big_and_little_endian_point_stamped_decode_alike() {
        // sec 7, nanosec 9, frame "m" (length 2 with its NUL): 14 bytes, 2 of padding to 16, x, y, z.
        let mut le = vec![0, 1, 0, 0];
        le.extend(7i32.to_le_bytes());
        le.extend(9u32.to_le_bytes());
        le.extend(2u32.to_le_bytes());
        le.extend(b"m\0");
        le.extend([0; 2]);
        let mut be = vec![0, 0, 0, 0];
        be.extend(7i32.to_be_bytes());
        be.extend(9u32.to_be_bytes());
        be.extend(2u32.to_be_bytes());
        be.extend(b"m\0");
        be.extend([0; 2]);
        for x in [1.5f64, -2.25, 1e-300] {
            le.extend(x.to_le_bytes());
            be.extend(x.to_be_bytes());
        }
        let expected = Message::PointStamped(PointStamped {
            header: Header {
                sec: 7,
                nanosec: 9,
                frame_id: "m".into(),
            },
            point: [1.5, -2.25, 1e-300],
        });
        let type_name = "geometry_msgs/msg/PointStamped";
        assert_eq!(decode(type_name, &le), Some(Ok(expected.clone())));
        assert_eq!(decode(type_name, &be), Some(Ok(expected)));
        let error = decode(type_name, &le[..le.len() - 1]).unwrap().unwrap_err();
        assert!(error.what.contains("ends inside point"), "{error}");
    }

    #[test]
    fn a_huge_sequence_count_is_refused_before_allocating() {
        let mut bytes = vec![0, 1, 0, 0];
        bytes.extend(0i32.to_le_bytes());
        bytes.extend(0u32.to_le_bytes());
        bytes.extend(1u32.to_le_bytes());
        bytes.extend(b"\0");
        bytes.extend([0; 3]);
        bytes.extend(u32::MAX.to_le_bytes());
        let error = decode("sensor_msgs/msg/JointState", &bytes)
            .unwrap()
            .unwrap_err();
        assert!(
            error.what.contains("name holds 4294967295 elements"),
            "{error}"
        );
        assert_eq!(decode("std_msgs/msg/String", &bytes), None);
    }
}
