//! The readers under test, one row each, and the seed inputs they start from.

use super::*;

// ---------------------------------------------------------------------------------------------
// The readers

/// Where a reader's seed input comes from.
pub(crate) enum Seed {
    /// A file of the repository, by its path from the root.
    File(&'static str),
    /// A file of the project's shared data (`../shared/data/`: third-party recordings, never
    /// copied into the repository), by its path there; left out where that folder is absent,
    /// as in a user's own clone.
    Shared(&'static str),
    /// Bytes made by the library, for formats the repository holds no file of.
    Made(fn() -> Vec<u8>),
}
pub(crate) use Seed::{File, Made, Shared};

/// One reader under test.
pub(crate) struct Target {
    pub(crate) name: &'static str,
    /// The name the input is written as (its extension tells the mesh loader the format) and
    /// a failing input is saved as.
    pub(crate) file: &'static str,
    pub(crate) seeds: &'static [Seed],
    /// For binary formats: byte offsets of header fields, and names whose following bytes
    /// (a parameter's type, dimensions and value) are worth overwriting with extreme values.
    pub(crate) fields: &'static [usize],
    pub(crate) names: &'static [&'static str],
    /// Reads the input (given as bytes, and written at the path); `Err` is the reader's
    /// refusal, which is a correct answer for most inputs.
    pub(crate) read: fn(&[u8], &Path) -> Result<(), String>,
}

/// Every reader, one row each.
pub(crate) fn targets() -> Vec<Target> {
    #[cfg_attr(not(feature = "render"), allow(unused_mut))]
    let mut all = vec![
        text(
            "measurements",
            "m.csv",
            &[File("tests/data/aid810_wrist.csv")],
            |b, p| done(axiscal::io::measurements::parse_measurements(b, p)),
        ),
        text(
            "validation-csv",
            "v.csv",
            &[File("tests/data/fuzz/validation.csv")],
            |b, p| done(axiscal::io::measurements::parse_validation(b, p)),
        ),
        text("marker-set", "markers.json", MARKER_SETS, |b, p| {
            done(axiscal::io::markers::parse_marker_set(&utf8(b), p))
        }),
        text(
            "noise-covariance",
            "noise.json",
            &[File("tests/data/fuzz/noise_covariance.json")],
            |b, p| {
                done(axiscal::solver::noise_file::parse_noise_covariance(
                    &utf8(b),
                    p,
                ))
            },
        ),
        text("report", "report.json", REPORTS, |b, p| {
            done(axiscal::calibration::report::parse_report(&utf8(b), p))
        }),
        text("urdf", "robot.urdf", URDFS, |b, p| {
            done(axiscal::robot::parse_urdf(&utf8(b), p))
        }),
        text("xacro", "robot.urdf.xacro", XACROS, |b, p| {
            std::fs::write(p, b).map_err(|e| e.to_string())?;
            done(axiscal::robot::load_model(p, &Default::default()))
        }),
        Target {
            fields: C3D_HEADER_FIELDS,
            names: C3D_PARAMETERS,
            ..text("c3d", "take.c3d", C3DS, |b, p| recording(b, Format::C3d, p))
        },
        text("trc", "take.trc", TRCS, |b, p| recording(b, Format::Trc, p)),
        text("motive", "take.csv", MOTIVES, |b, p| {
            recording(b, Format::Motive, p)
        }),
        text("vicon", "take.csv", VICONS, |b, p| {
            recording(b, Format::Vicon, p)
        }),
        text("recording-detected", "take", RECORDINGS, |b, p| {
            recording(b, detect(b), p)
        }),
        text("point-list", "points.txt", POINT_LISTS, |b, _| {
            let rule = "J{joint}_P{pose}_{marker}"
                .parse()
                .map_err(|e| format!("{e}"))?;
            done(read_point_list(
                b,
                &Naming::Rule(rule),
                LengthUnit::Millimetre,
                &Limits::default(),
            ))
        }),
        text(
            "name-table",
            "names.csv",
            &[File("tests/data/fuzz/name_table.csv")],
            |b, _| done(NameTable::read(b, &Limits::default())),
        ),
        text(
            "joint-log",
            "log.csv",
            &[File("tests/data/fuzz/joint_log.csv")],
            |b, _| done(JointLog::read(b, &Limits::default())),
        ),
    ];
    #[cfg(feature = "render")]
    all.extend([
        text("mesh-stl", "mesh.stl", STLS, mesh),
        text(
            "mesh-obj",
            "mesh.obj",
            &[File("tests/data/fuzz/tetrahedron.obj")],
            mesh,
        ),
        text("mesh-dae", "mesh.dae", DAES, mesh),
    ]);
    #[cfg(feature = "viewer")]
    all.push(text(
        "view-script",
        "events.txt",
        &[File("tests/data/fuzz/view_script.txt")],
        |b, p| done(axiscal::viewer::script::parse(&utf8(b), p)),
    ));
    #[cfg(feature = "rosbag")]
    all.extend([
        text("rosbag-mcap", "bag.mcap", MCAPS, |_, p| bag(p)),
        text("rosbag-db3", "bag.db3", DB3S, |_, p| bag(p)),
        text("rosbag-take", "take.mcap", TAKES, |_, p| bag_take(p)),
        text("cdr", "message.cdr", CDRS, |b, _| {
            // Decoded as every readable type: each must answer, none panic.
            let decoded = axiscal::io::rosbag::READABLE
                .iter()
                .filter_map(|t| axiscal::io::rosbag::decode(t, b))
                .filter(Result::is_ok)
                .count();
            if decoded > 0 {
                Ok(())
            } else {
                Err("no type decodes it".to_owned())
            }
        }),
    ]);
    all
}

/// The committed bags of tests/data/rosbag (make_bags.py: written by rosbags and mcap).
#[cfg(feature = "rosbag")]
pub(crate) const MCAPS: &[Seed] = &[
    File("tests/data/rosbag/joints_pose_zstd.mcap"),
    File("tests/data/rosbag/tf_lz4.mcap"),
    File("tests/data/rosbag/joints_points_mcap/joints_points_mcap.mcap"),
    File("tests/data/rosbag/schema_differs.mcap"),
];
#[cfg(feature = "rosbag")]
pub(crate) const DB3S: &[Seed] = &[
    File("tests/data/rosbag/markers_db3/markers_db3.db3"),
    File("tests/data/rosbag/joints_points_db3/joints_points_db3.db3"),
];
/// A committed take: joint states and markers, put on one clock.
#[cfg(feature = "rosbag")]
pub(crate) const TAKES: &[Seed] = &[File("tests/data/rosbag/clock_out_of_order.mcap")];
/// Single CDR messages of each readable type, taken from the committed bags.
#[cfg(feature = "rosbag")]
pub(crate) const CDRS: &[Seed] = &[
    Made(|| first_message("markers_db3", "/markers")),
    Made(|| first_message("markers_db3", "/marker_array")),
    Made(|| first_message("markers_db3", "/big_endian/point")),
    Made(|| first_message("joints_points_db3", "/joint_states")),
    Made(|| first_message("tf_lz4.mcap", "/tf")),
    Made(|| first_message("tf_lz4.mcap", "/flange/transform")),
    Made(|| first_message("joints_pose_zstd.mcap", "/vrpn_mocap/flange/pose")),
];

/// Opens a bag, summarizes it and decodes every message of a readable type.
#[cfg(feature = "rosbag")]
pub(crate) fn bag(path: &Path) -> Result<(), String> {
    let bag = axiscal::io::rosbag::Bag::open(path).map_err(|e| e.to_string())?;
    done(bag.summary())?;
    done(bag.read(None, |_, _, _, _| Ok(())))
}

/// Reads a bag's joint states and marker topics as a take.
#[cfg(feature = "rosbag")]
pub(crate) fn bag_take(path: &Path) -> Result<(), String> {
    use axiscal::io::rosbag::{Bag, BagTake, BagTakeOptions, Measured};
    let options = BagTakeOptions {
        joint_topic: "/joint_states".into(),
        measured: Measured::Markers(vec!["/mocap/m1".into(), "/mocap/m2".into()]),
        joint_names: None,
        max_gap_s: 0.5,
        limits: axiscal::io::recordings::Limits::default(),
    };
    let bag = Bag::open(path).map_err(|e| e.to_string())?;
    done(BagTake::read(&bag, &options))
}

/// The bytes of the first message of `topic` in a committed bag.
#[cfg(feature = "rosbag")]
pub(crate) fn first_message(bag: &str, topic: &str) -> Vec<u8> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/rosbag")
        .join(bag);
    let mut first = None;
    axiscal::io::rosbag::Bag::open(&path)
        .and_then(|bag| {
            bag.for_each_message(|m| {
                if first.is_none() && m.topic.name == topic {
                    first = Some(m.data.to_vec());
                }
                Ok(())
            })
        })
        .unwrap_or_else(|e| panic!("{e}"));
    first.unwrap_or_else(|| panic!("{bag} has no message on {topic}"))
}

pub(crate) const REPORTS: &[Seed] = &[Made(report_json)];
pub(crate) const MARKER_SETS: &[Seed] = &[
    File("models/markers/t_bracket.json"),
    File("models/markers/flat_plate.json"),
    File("models/markers/cube.json"),
];
pub(crate) const URDFS: &[Seed] = &[
    File("models/motoman_aid810.urdf"),
    File("models/calibration_cube.urdf"),
    File("tests/data/robots/example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"),
    File("tests/data/robots/package_triple_slash.urdf"),
];
pub(crate) const XACROS: &[Seed] = &[
    File("tests/data/fuzz/arm.urdf.xacro"),
    File("tests/data/xacro/test/robots/pr2/common.xacro"),
    File("tests/data/xacro/test/robots/pr2/head_v0/head.urdf.xacro"),
];
/// A C3D take of our own writer, and real C3D files of several vendors, byte orders and
/// number formats.
pub(crate) const C3DS: &[Seed] = &[
    Made(own_c3d),
    Shared("c3d/basketball.c3d"),
    Shared("c3d/pc_int.c3d"),
    Shared("c3d/pc_real.c3d"),
    Shared("c3d/sgi_int.c3d"),
    Shared("c3d/dec_real.c3d"),
    Shared("c3d/evart.c3d"),
    Shared("c3d/Capture0002.c3d"),
    Shared("c3d/codamotion_gaitwands_19970212.c3d"),
    Shared("c3d/standing.C3D"),
];
/// The C3D header's words (parameter block, points, analog, first and last frame, gap,
/// scale, data block, analog rate, frame rate) and the first parameter block's header
/// (block count, processor type) where files put it, block 2.
pub(crate) const C3D_HEADER_FIELDS: &[usize] = &[
    0, 1, 2, 3, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 512, 513, 514, 515,
];
pub(crate) const C3D_PARAMETERS: &[&str] = &[
    "POINT",
    "ANALOG",
    "USED",
    "SCALE",
    "RATE",
    "FRAMES",
    "DATA_START",
    "LABELS",
    "LABELS2",
    "UNITS",
    "DESCRIPTIONS",
    "ACTUAL_START_FIELD",
    "ACTUAL_END_FIELD",
    "GEN_SCALE",
    "OFFSET",
    "TRIAL",
    "LONG_FRAMES",
];
pub(crate) const TRCS: &[Seed] = &[
    File("tests/data/fuzz/small.trc"),
    File("tests/data/recordings/pose2sim_Standing_for_Scaling.trc"),
    Shared("mocap/trc_cortex8_walk_extra_names_crlf.trc"),
    Shared("mocap/trc_evart_init100_frame101.trc"),
];
pub(crate) const MOTIVES: &[Seed] = &[
    File("tests/data/fuzz/motive.csv"),
    Shared("mocap/motive_v1.21_rigidbody_markers_m.csv"),
];
pub(crate) const VICONS: &[Seed] = &[File("tests/data/fuzz/vicon.csv"), Made(older_vicon)];
pub(crate) const RECORDINGS: &[Seed] = &[
    File("tests/data/fuzz/small.trc"),
    File("tests/data/fuzz/motive.csv"),
    File("tests/data/fuzz/vicon.csv"),
    Made(older_vicon),
    Made(own_c3d),
    Shared("c3d/basketball.c3d"),
    File("tests/data/fuzz/point_list.txt"),
    File("tests/data/fuzz/validation.csv"),
];
pub(crate) const POINT_LISTS: &[Seed] = &[
    File("tests/data/fuzz/point_list.txt"),
    File("tests/data/fuzz/point_list_tabs.txt"),
];
#[cfg(feature = "render")]
pub(crate) const STLS: &[Seed] = &[
    File("tests/data/fuzz/tetrahedron.stl"),
    File(
        "tests/data/robots/example-robot-data/robots/solo_description/meshes/stl/with_foot/solo_foot.stl",
    ),
];
#[cfg(feature = "render")]
pub(crate) const DAES: &[Seed] = &[
    File("tests/data/fuzz/triangle.dae"),
    File("tests/data/robots/example-robot-data/robots/ur_description/meshes/ur3/visual/wrist1.dae"),
];

/// A reader of a format without binary fields.
pub(crate) fn text(
    name: &'static str,
    file: &'static str,
    seeds: &'static [Seed],
    read: fn(&[u8], &Path) -> Result<(), String>,
) -> Target {
    Target {
        name,
        file,
        seeds,
        fields: &[],
        names: &[],
        read,
    }
}

pub(crate) fn done<T, E: Display>(result: Result<T, E>) -> Result<(), String> {
    result.map(|_| ()).map_err(|e| e.to_string())
}

/// The text readers take `&str`: invalid UTF-8 becomes U+FFFD, as a lossy read would give.
pub(crate) fn utf8(bytes: &[u8]) -> Cow<'_, str> {
    String::from_utf8_lossy(bytes)
}

pub(crate) fn recording(bytes: &[u8], format: Format, path: &Path) -> Result<(), String> {
    done(parse_recording(bytes, format, path, &Limits::default()))
}

#[cfg(feature = "render")]
pub(crate) fn mesh(bytes: &[u8], path: &Path) -> Result<(), String> {
    done(axiscal::figure::meshes::parse_mesh(bytes, path))
}

/// A real report: the ml calibration of the bundled measurements on the bundled model.
/// A short C3D take of the library's writer (float storage, a gap), for a clone without the
/// shared data's C3D files.
pub(crate) fn own_c3d() -> Vec<u8> {
    let labels: Vec<String> = ["A", "B", "C"].map(String::from).to_vec();
    let points = (0..40 * labels.len())
        .map(|i| {
            if i == 7 {
                [f64::NAN; 3]
            } else {
                [i as f64, 2.0 * i as f64, 1000.0]
            }
        })
        .collect();
    c3d_bytes(&Recording {
        format: String::new(),
        rate_hz: 100.0,
        first_frame: 1,
        start_time_s: 0.0,
        labels,
        points,
        warnings: Vec::new(),
    })
}

/// The older Vicon layout (title lines, TRAJECTORIES, `100,Hz`, names from column 2,
/// `Field #,X,Y,Z`, no units row), as `src/io/recordings/vicon.rs` reads it.
pub(crate) fn older_vicon() -> Vec<u8> {
    b"Title\nDate:\nTime:\nType:\nDescription:,\"\"\nNotes:,\"\"\n\nTRAJECTORIES\n100,Hz\n,LFHD,,,RFHD,,\nField #,X,Y,Z,X,Y,Z\n1,12.5,40.1,880,13.1,41,879.25\n2,12.6,40.2,880.5,,,\n3,12.7,40.3,881,13.3,41.2,879.5\n"
        .to_vec()
}

pub(crate) fn report_json() -> Vec<u8> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let model = axiscal::robot::load_urdf(&root.join("models/motoman_aid810.urdf"))
        .expect("the bundled model");
    let measurements =
        axiscal::io::measurements::read_measurements(&root.join("tests/data/aid810_wrist.csv"))
            .expect("the bundled measurements");
    let report = calibrate(
        &measurements,
        Method::Ml,
        Some(&model),
        &CalibrationOptions::default(),
    )
    .expect("the bundled measurements solve");
    serde_json::to_vec_pretty(&report).expect("a report serialises")
}
