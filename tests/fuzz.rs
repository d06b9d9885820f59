//! Every file reader fed random and mutated input: it must answer each with a value or an
//! error, never a panic, an abort (a refused allocation, a stack overflow) or a hang.
//!
//! A custom harness (`harness = false`), because an abort cannot be caught in the process it
//! happens in: the parent runs each reader's cases in a child process of this same binary and
//! reports a child that dies. In the child,
//!
//! - inputs come from proptest with a seeded ChaCha generator, so a run is repeatable: random
//!   bytes, random runs of the tokens the formats give meaning to, and (mostly) real files of
//!   the repository mutated by bit flips, byte writes, insertions, deletions, duplicated and
//!   spliced chunks, truncation, extreme numbers (`nan`, `1e308`, `4294967295`, ...) written
//!   over a number, and, for binary formats, extreme values written over header fields and
//!   over the values after a parameter's name;
//! - each input is written to a file before it is read (so that it survives an abort of the
//!   child), a panic hook records any panic (also one that a reader catches itself, as the
//!   mesh loading does around mesh-loader), and a failing input is shrunk by proptest and saved;
//! - a global allocator refuses any allocation that would take the live heap above
//!   [`MEMORY_LIMIT`], so an unbounded size from the input aborts the child instead of the
//!   machine;
//! - a watchdog thread ends the child when one case runs longer than the case time limit.
//!
//! Adding a reader is one row of [`targets`]. Environment: `AXISCAL_FUZZ_CASES` (cases per
//! reader), `AXISCAL_FUZZ_SEED`, `AXISCAL_FUZZ_JOBS` (children at once),
//! `AXISCAL_FUZZ_CASE_S` (the watchdog's limit), `AXISCAL_FUZZ_REPLAY=FILE` (read FILE once
//! with the named reader, in process); arguments name the readers to run (substrings).

use std::alloc::{GlobalAlloc, Layout, System};
use std::borrow::Cow;
use std::fmt::Display;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestError, TestRng, TestRunner};

use axiscal::calibration::{CalibrationOptions, Method, calibrate};
use axiscal::io::recordings::detect::detect;
use axiscal::io::recordings::joint_log::JointLog;
use axiscal::io::recordings::point_list::{NameTable, Naming, read_point_list};
use axiscal::io::recordings::{Format, LengthUnit, Limits, Recording, c3d_bytes, parse_recording};

/// The live heap a child may hold: an allocation beyond it means a size taken from the input
/// without a bound (the largest seed, 1.1 MB of COLLADA, parses in far less).
const MEMORY_LIMIT: usize = 1 << 30;

/// Cases per reader in `cargo test`: the whole harness in about 40 s in debug on 2 cores.
const DEFAULT_CASES: u32 = 300;

/// Seconds one case may run (debug build, the largest seeds) before it counts as a hang.
const DEFAULT_CASE_S: u64 = 20;

// ---------------------------------------------------------------------------------------------
// The readers

/// Where a reader's seed input comes from.
enum Seed {
    /// A file of the repository, by its path from the root.
    File(&'static str),
    /// A file of the project's shared data (`../shared/data/`: third-party recordings, never
    /// copied into the repository), by its path there; left out where that folder is absent,
    /// as in a user's own clone.
    Shared(&'static str),
    /// Bytes made by the library, for formats the repository holds no file of.
    Made(fn() -> Vec<u8>),
}
use Seed::{File, Made, Shared};

/// One reader under test.
struct Target {
    name: &'static str,
    /// The name the input is written as (its extension tells the mesh loader the format) and
    /// a failing input is saved as.
    file: &'static str,
    seeds: &'static [Seed],
    /// For binary formats: byte offsets of header fields, and names whose following bytes
    /// (a parameter's type, dimensions and value) are worth overwriting with extreme values.
    fields: &'static [usize],
    names: &'static [&'static str],
    /// Reads the input (given as bytes, and written at the path); `Err` is the reader's
    /// refusal, which is a correct answer for most inputs.
    read: fn(&[u8], &Path) -> Result<(), String>,
}

/// Every reader, one row each.
fn targets() -> Vec<Target> {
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
const MCAPS: &[Seed] = &[
    File("tests/data/rosbag/joints_pose_zstd.mcap"),
    File("tests/data/rosbag/tf_lz4.mcap"),
    File("tests/data/rosbag/joints_points_mcap/joints_points_mcap.mcap"),
    File("tests/data/rosbag/schema_differs.mcap"),
];
#[cfg(feature = "rosbag")]
const DB3S: &[Seed] = &[
    File("tests/data/rosbag/markers_db3/markers_db3.db3"),
    File("tests/data/rosbag/joints_points_db3/joints_points_db3.db3"),
];
/// A committed take: joint states and markers, put on one clock.
#[cfg(feature = "rosbag")]
const TAKES: &[Seed] = &[File("tests/data/rosbag/clock_out_of_order.mcap")];
/// Single CDR messages of each readable type, taken from the committed bags.
#[cfg(feature = "rosbag")]
const CDRS: &[Seed] = &[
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
fn bag(path: &Path) -> Result<(), String> {
    let bag = axiscal::io::rosbag::Bag::open(path).map_err(|e| e.to_string())?;
    done(bag.summary())?;
    done(bag.read(None, |_, _, _, _| Ok(())))
}

/// Reads a bag's joint states and marker topics as a take.
#[cfg(feature = "rosbag")]
fn bag_take(path: &Path) -> Result<(), String> {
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
fn first_message(bag: &str, topic: &str) -> Vec<u8> {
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

const REPORTS: &[Seed] = &[Made(report_json)];
const MARKER_SETS: &[Seed] = &[
    File("models/markers/t_bracket.json"),
    File("models/markers/flat_plate.json"),
    File("models/markers/cube.json"),
];
const URDFS: &[Seed] = &[
    File("models/motoman_aid810.urdf"),
    File("models/calibration_cube.urdf"),
    File("tests/data/robots/example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"),
    File("tests/data/robots/package_triple_slash.urdf"),
];
const XACROS: &[Seed] = &[
    File("tests/data/fuzz/arm.urdf.xacro"),
    File("tests/data/xacro/test/robots/pr2/common.xacro"),
    File("tests/data/xacro/test/robots/pr2/head_v0/head.urdf.xacro"),
];
/// A C3D take of our own writer, and real C3D files of several vendors, byte orders and
/// number formats.
const C3DS: &[Seed] = &[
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
const C3D_HEADER_FIELDS: &[usize] = &[
    0, 1, 2, 3, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 512, 513, 514, 515,
];
const C3D_PARAMETERS: &[&str] = &[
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
const TRCS: &[Seed] = &[
    File("tests/data/fuzz/small.trc"),
    File("tests/data/recordings/pose2sim_Standing_for_Scaling.trc"),
    Shared("mocap/trc_cortex8_walk_extra_names_crlf.trc"),
    Shared("mocap/trc_evart_init100_frame101.trc"),
];
const MOTIVES: &[Seed] = &[
    File("tests/data/fuzz/motive.csv"),
    Shared("mocap/motive_v1.21_rigidbody_markers_m.csv"),
];
const VICONS: &[Seed] = &[File("tests/data/fuzz/vicon.csv"), Made(older_vicon)];
const RECORDINGS: &[Seed] = &[
    File("tests/data/fuzz/small.trc"),
    File("tests/data/fuzz/motive.csv"),
    File("tests/data/fuzz/vicon.csv"),
    Made(older_vicon),
    Made(own_c3d),
    Shared("c3d/basketball.c3d"),
    File("tests/data/fuzz/point_list.txt"),
    File("tests/data/fuzz/validation.csv"),
];
const POINT_LISTS: &[Seed] = &[
    File("tests/data/fuzz/point_list.txt"),
    File("tests/data/fuzz/point_list_tabs.txt"),
];
#[cfg(feature = "render")]
const STLS: &[Seed] = &[
    File("tests/data/fuzz/tetrahedron.stl"),
    File(
        "tests/data/robots/example-robot-data/robots/solo_description/meshes/stl/with_foot/solo_foot.stl",
    ),
];
#[cfg(feature = "render")]
const DAES: &[Seed] = &[
    File("tests/data/fuzz/triangle.dae"),
    File("tests/data/robots/example-robot-data/robots/ur_description/meshes/ur3/visual/wrist1.dae"),
];

/// A reader of a format without binary fields.
fn text(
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

fn done<T, E: Display>(result: Result<T, E>) -> Result<(), String> {
    result.map(|_| ()).map_err(|e| e.to_string())
}

/// The text readers take `&str`: invalid UTF-8 becomes U+FFFD, as a lossy read would give.
fn utf8(bytes: &[u8]) -> Cow<'_, str> {
    String::from_utf8_lossy(bytes)
}

fn recording(bytes: &[u8], format: Format, path: &Path) -> Result<(), String> {
    done(parse_recording(bytes, format, path, &Limits::default()))
}

#[cfg(feature = "render")]
fn mesh(bytes: &[u8], path: &Path) -> Result<(), String> {
    done(axiscal::figure::meshes::parse_mesh(bytes, path))
}

/// A real report: the ml calibration of the bundled measurements on the bundled model.
/// A short C3D take of the library's writer (float storage, a gap), for a clone without the
/// shared data's C3D files.
fn own_c3d() -> Vec<u8> {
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
fn older_vicon() -> Vec<u8> {
    b"Title\nDate:\nTime:\nType:\nDescription:,\"\"\nNotes:,\"\"\n\nTRAJECTORIES\n100,Hz\n,LFHD,,,RFHD,,\nField #,X,Y,Z,X,Y,Z\n1,12.5,40.1,880,13.1,41,879.25\n2,12.6,40.2,880.5,,,\n3,12.7,40.3,881,13.3,41.2,879.5\n"
        .to_vec()
}

fn report_json() -> Vec<u8> {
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

// ---------------------------------------------------------------------------------------------
// Inputs

/// Text the formats give meaning to, and numbers at the edges of what they hold.
const TOKENS: &[&[u8]] = &[
    b"nan",
    b"NaN",
    b"inf",
    b"-inf",
    b"infinity",
    b"1e308",
    b"-1e308",
    b"1e309",
    b"1e-320",
    b"-0",
    b"0",
    b"-1",
    b"4294967295",
    b"4294967296",
    b"18446744073709551615",
    b"18446744073709551616",
    b"-2147483648",
    b"9223372036854775807",
    b"99999999999999999999",
    b"0.000000000000000000001",
    b"1.5",
    b"",
    b",",
    b";",
    b"\t",
    b" ",
    b"\n",
    b"\r\n",
    b"\r",
    b"\"",
    b"'",
    b"#",
    b":",
    b"{",
    b"}",
    b"[",
    b"]",
    b"<",
    b">",
    b"/>",
    b"</",
    b"&",
    b"&amp;",
    b"&#0;",
    b"<!--",
    b"-->",
    b"<![CDATA[",
    b"]]>",
    b"${",
    b"}",
    b"$(arg x)",
    b"${1/0}",
    b"${pi}",
    b"xacro:",
    b":=",
    b"package://",
    b"null",
    b"true",
    b"\xef\xbb\xbf",
    b"\xc3\xa9",
    b"\x00",
    b"\xff",
    b"\xe2\x82",
    b"Frame#",
    b"Time",
    b"X1",
    b"joint",
    b"pose",
    b"marker",
];

/// Bytes written over binary fields: integers at their edges as 1, 2 and 4 bytes, and f32
/// NaN, infinities, a huge value, -1, -0 (little-endian, the common C3D processor type).
const VALUES: &[&[u8]] = &[
    &[0],
    &[1],
    &[2],
    &[0x7f],
    &[0x80],
    &[0xff],
    &[0, 0],
    &[1, 0],
    &[0xff, 0xff],
    &[0, 0x80],
    &[0xff, 0x7f],
    &[0, 0, 0, 0],
    &[0xff, 0xff, 0xff, 0xff],
    &[0, 0, 0xc0, 0x7f],
    &[0, 0, 0x80, 0x7f],
    &[0, 0, 0x80, 0xff],
    &[0x99, 0x76, 0x96, 0x7e],
    &[0, 0, 0x80, 0xbf],
    &[0, 0, 0, 0x80],
    &[84],
    &[85],
    &[86],
];

/// One change to a seed; positions are proptest indices, so they fit any length and shrink
/// towards the start.
#[derive(Debug, Clone)]
enum Edit {
    FlipBit(Index, u8),
    Byte(Index, u8),
    Insert(Index, Vec<u8>),
    Delete(Index, usize),
    Duplicate {
        from: Index,
        len: usize,
        to: Index,
    },
    Truncate(Index),
    /// A token over the number or word at the position, or inserted where there is none.
    Token(Index, &'static [u8]),
    /// A chunk of another seed (or the same) written in at the position.
    Splice {
        seed: Index,
        from: Index,
        len: usize,
        to: Index,
    },
    /// A binary value over one of the target's header fields.
    Field(Index, &'static [u8]),
    /// A binary value a few bytes after an occurrence of one of the target's names.
    AfterName {
        name: Index,
        nth: Index,
        skip: usize,
        value: &'static [u8],
    },
}

/// A position in `0..=len`.
fn at(index: &Index, len: usize) -> usize {
    index.index(len + 1)
}

fn overwrite(bytes: &mut [u8], start: usize, value: &[u8]) {
    let end = (start + value.len()).min(bytes.len());
    if start < end {
        bytes[start..end].copy_from_slice(&value[..end - start]);
    }
}

impl Edit {
    fn apply(&self, bytes: &mut Vec<u8>, seeds: &[Vec<u8>], target: &Target) {
        let len = bytes.len();
        match self {
            Edit::FlipBit(i, bit) if len > 0 => bytes[i.index(len)] ^= 1 << (bit % 8),
            Edit::Byte(i, value) if len > 0 => bytes[i.index(len)] = *value,
            Edit::Insert(i, new) => {
                let p = at(i, len);
                bytes.splice(p..p, new.iter().copied());
            }
            Edit::Delete(i, n) => {
                let p = at(i, len);
                bytes.drain(p..(p + n).min(len));
            }
            Edit::Duplicate { from, len: n, to } => {
                let p = at(from, len);
                let chunk = bytes[p..(p + n).min(len)].to_vec();
                let q = at(to, len);
                bytes.splice(q..q, chunk);
            }
            Edit::Truncate(i) => bytes.truncate(at(i, len)),
            Edit::Token(i, token) => {
                let p = at(i, len);
                let word = |b: &u8| b.is_ascii_alphanumeric() || b"+-.".contains(b);
                let start = p - bytes[..p].iter().rev().take_while(|b| word(b)).count();
                let end = p + bytes[p..].iter().take_while(|b| word(b)).count();
                bytes.splice(start..end, token.iter().copied());
            }
            Edit::Splice {
                seed,
                from,
                len: n,
                to,
            } => {
                let other = seed.get(seeds);
                let p = at(from, other.len());
                let q = at(to, len);
                overwrite(bytes, q, &other[p..(p + n).min(other.len())]);
            }
            Edit::Field(field, value) if !target.fields.is_empty() => {
                overwrite(bytes, *field.get(target.fields), value);
            }
            Edit::AfterName {
                name,
                nth,
                skip,
                value,
            } if !target.names.is_empty() => {
                let name = name.get(target.names).as_bytes();
                let found: Vec<usize> = bytes
                    .windows(name.len())
                    .enumerate()
                    .filter(|(_, w)| *w == name)
                    .map(|(p, _)| p + name.len() + skip)
                    .collect();
                if !found.is_empty() {
                    overwrite(bytes, *nth.get(found.as_slice()), value);
                }
            }
            _ => {}
        }
    }
}

fn edit(binary: bool) -> BoxedStrategy<Edit> {
    let small = || prop::collection::vec(any::<u8>(), 1..32);
    let token = || prop::sample::select(TOKENS);
    let value = || prop::sample::select(VALUES);
    let common = prop_oneof![
        1 => (any::<Index>(), any::<u8>()).prop_map(|(i, b)| Edit::FlipBit(i, b)),
        1 => (any::<Index>(), any::<u8>()).prop_map(|(i, b)| Edit::Byte(i, b)),
        1 => (any::<Index>(), small()).prop_map(|(i, b)| Edit::Insert(i, b)),
        1 => (any::<Index>(), 1..256usize).prop_map(|(i, n)| Edit::Delete(i, n)),
        1 => (any::<Index>(), 1..512usize, any::<Index>())
            .prop_map(|(from, len, to)| Edit::Duplicate { from, len, to }),
        1 => any::<Index>().prop_map(Edit::Truncate),
        3 => (any::<Index>(), token()).prop_map(|(i, t)| Edit::Token(i, t)),
        1 => (any::<Index>(), any::<Index>(), 1..512usize, any::<Index>())
            .prop_map(|(seed, from, len, to)| Edit::Splice { seed, from, len, to }),
    ];
    if !binary {
        return common.boxed();
    }
    prop_oneof![
        2 => common,
        1 => (any::<Index>(), value()).prop_map(|(i, v)| Edit::Field(i, v)),
        2 => (any::<Index>(), any::<Index>(), 0..16usize, value())
            .prop_map(|(name, nth, skip, value)| Edit::AfterName { name, nth, skip, value }),
    ]
    .boxed()
}

/// Random bytes, random token runs, and (mostly) seeds with one to eight edits.
fn inputs(target: &'static Target, seeds: Arc<Vec<Vec<u8>>>) -> impl Strategy<Value = Vec<u8>> {
    let binary = !target.fields.is_empty() || !target.names.is_empty();
    let random = prop::collection::vec(any::<u8>(), 0..2048);
    let tokens =
        prop::collection::vec(prop::sample::select(TOKENS), 0..128).prop_map(|t| t.concat());
    // Most cases change a seed once or twice, so that they reach past its first check.
    let edits = prop_oneof![
        2 => prop::collection::vec(edit(binary), 1..3),
        1 => prop::collection::vec(edit(binary), 3..9),
    ];
    let mutated = (any::<Index>(), edits).prop_map(move |(seed, edits)| {
        let mut bytes = seed.get(seeds.as_slice()).clone();
        for edit in &edits {
            edit.apply(&mut bytes, &seeds, target);
        }
        bytes
    });
    prop_oneof![1 => random, 1 => tokens, 8 => mutated]
}

fn seed_bytes(target: &Target) -> Vec<Vec<u8>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let shared = root.join("../shared/data");
    let read = |path: &Path| {
        std::fs::read(path).unwrap_or_else(|e| panic!("seed {}: {e}", path.display()))
    };
    target
        .seeds
        .iter()
        .filter_map(|seed| match seed {
            File(path) => Some(read(&root.join(path))),
            Shared(path) => shared.is_dir().then(|| read(&shared.join(path))),
            Made(make) => Some(make()),
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// Memory, panics and time

/// The system allocator, refusing what would take the live heap above [`MEMORY_LIMIT`]: the
/// refused allocation aborts the child ("memory allocation of N bytes failed"), a fallible
/// one (`try_reserve`) gets its error.
struct Bounded;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

#[global_allocator]
static ALLOCATOR: Bounded = Bounded;

fn reserve(bytes: usize) -> bool {
    let live = LIVE
        .fetch_add(bytes, Ordering::Relaxed)
        .saturating_add(bytes);
    if live > MEMORY_LIMIT {
        LIVE.fetch_sub(bytes, Ordering::Relaxed);
        return false;
    }
    PEAK.fetch_max(live, Ordering::Relaxed);
    true
}

// SAFETY: every call is forwarded to the system allocator with the caller's own arguments;
// only the byte count is kept on the side.
unsafe impl GlobalAlloc for Bounded {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if !reserve(layout.size()) {
            return std::ptr::null_mut();
        }
        // SAFETY: the caller's layout, as GlobalAlloc::alloc requires.
        let p = unsafe { System.alloc(layout) };
        if p.is_null() {
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        if !reserve(layout.size()) {
            return std::ptr::null_mut();
        }
        // SAFETY: as for alloc.
        let p = unsafe { System.alloc_zeroed(layout) };
        if p.is_null() {
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: ptr came from this allocator with this layout.
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let old = layout.size();
        if new_size > old && !reserve(new_size - old) {
            return std::ptr::null_mut();
        }
        // SAFETY: ptr came from this allocator with this layout; new_size is the caller's.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if p.is_null() {
            if new_size > old {
                LIVE.fetch_sub(new_size - old, Ordering::Relaxed);
            }
        } else if new_size < old {
            LIVE.fetch_sub(old - new_size, Ordering::Relaxed);
        }
        p
    }
}

/// The first panic since the last case, with where it was raised.
static PANIC: Mutex<Option<String>> = Mutex::new(None);

fn record_panics() {
    std::panic::set_hook(Box::new(|info| {
        let message = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_default();
        let place = info
            .location()
            .map_or(String::new(), |l| format!(" at {l}"));
        let mut slot = PANIC.lock().unwrap_or_else(|e| e.into_inner());
        slot.get_or_insert(format!("panic{place}: {message}"));
    }));
}

/// When the running case began (ms since the watchdog started), 0 when none is running.
static STARTED_MS: AtomicU64 = AtomicU64::new(0);

/// Ends the process, saving the input, when one case runs over `limit`.
fn watchdog(limit: Duration, input: PathBuf, saved: PathBuf, clock: Instant) {
    std::thread::spawn(move || {
        loop {
            std::thread::sleep(Duration::from_millis(50));
            let started = STARTED_MS.load(Ordering::Relaxed);
            let now = clock.elapsed().as_millis() as u64;
            if started != 0 && now.saturating_sub(started) > limit.as_millis() as u64 {
                let _ = std::fs::copy(&input, &saved);
                eprintln!(
                    "HANG: a case ran over {} s; its input is saved at {}",
                    limit.as_secs(),
                    saved.display()
                );
                std::process::exit(3);
            }
        }
    });
}

// ---------------------------------------------------------------------------------------------
// Running

fn env_number<T: std::str::FromStr>(name: &str, default: T) -> T {
    match std::env::var(name) {
        Ok(value) => value
            .parse()
            .unwrap_or_else(|_| panic!("{name}={value} is not a number")),
        Err(_) => default,
    }
}

fn all_targets() -> &'static [Target] {
    static TARGETS: OnceLock<Vec<Target>> = OnceLock::new();
    TARGETS.get_or_init(targets)
}

/// Where failing inputs and each child's working file go.
fn out_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz")
}

/// A failing input's file: the reader's name, the kind of failure, the format's extension.
fn saved_path(target: &Target, kind: &str) -> PathBuf {
    out_dir().join(format!("{}-{kind}-{}", target.name, target.file))
}

/// The 32-byte ChaCha seed of one reader's run.
fn rng_seed(name: &str, seed: u64) -> [u8; 32] {
    let mut state = name.bytes().fold(0xcbf2_9ce4_8422_2325_u64 ^ seed, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
    });
    let mut out = [0u8; 32];
    for chunk in out.chunks_exact_mut(8) {
        // splitmix64
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        chunk.copy_from_slice(&(z ^ (z >> 31)).to_le_bytes());
    }
    out
}

/// The child: one reader's cases; the exit status says how they went.
fn child(target: &'static Target) -> ExitCode {
    let cases = env_number("AXISCAL_FUZZ_CASES", DEFAULT_CASES);
    let seed = env_number("AXISCAL_FUZZ_SEED", 1u64);
    let work = out_dir().join(target.name);
    std::fs::create_dir_all(&work).expect("the fuzz working folder");
    let input = work.join(target.file);
    let clock = Instant::now();
    watchdog(
        Duration::from_secs(env_number("AXISCAL_FUZZ_CASE_S", DEFAULT_CASE_S)),
        input.clone(),
        saved_path(target, "hang"),
        clock,
    );
    record_panics();
    let seeds = Arc::new(seed_bytes(target));
    let config = Config {
        cases,
        failure_persistence: None,
        max_shrink_time: 60_000,
        max_shrink_iters: 2_000,
        rng_algorithm: RngAlgorithm::ChaCha,
        ..Config::default()
    };
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &rng_seed(target.name, seed));
    let mut runner = TestRunner::new_with_rng(config, rng);
    let accepted = AtomicU64::new(0);
    let largest = AtomicUsize::new(0);
    let result = runner.run(&inputs(target, seeds), |bytes| {
        std::fs::write(&input, &bytes).expect("the fuzz input file");
        largest.fetch_max(bytes.len(), Ordering::Relaxed);
        *PANIC.lock().unwrap_or_else(|e| e.into_inner()) = None;
        STARTED_MS.store(clock.elapsed().as_millis() as u64 + 1, Ordering::Relaxed);
        let read = std::panic::catch_unwind(|| (target.read)(&bytes, &input));
        STARTED_MS.store(0, Ordering::Relaxed);
        // Also a panic the reader caught itself (axiscal's mesh loader turns one of the mesh
        // library's into a warning): a reader must not panic at all.
        if let Some(panic) = PANIC.lock().unwrap_or_else(|e| e.into_inner()).take() {
            return Err(TestCaseError::fail(panic));
        }
        if matches!(read, Ok(Ok(()))) {
            accepted.fetch_add(1, Ordering::Relaxed);
        }
        Ok(())
    });
    let summary = format!(
        "{:<20} {cases:>7} cases {:>7} read without error, largest input {:>8} B, peak heap {:>6.1} MB, {:>6.1} s",
        target.name,
        accepted.load(Ordering::Relaxed),
        largest.load(Ordering::Relaxed),
        PEAK.load(Ordering::Relaxed) as f64 / 1e6,
        clock.elapsed().as_secs_f64(),
    );
    match result {
        Ok(()) => {
            println!("{summary}");
            ExitCode::SUCCESS
        }
        Err(TestError::Fail(reason, bytes)) => {
            let saved = saved_path(target, "panic");
            std::fs::write(&saved, &bytes).expect("the failing input");
            println!(
                "{summary}\nFAIL {}: {reason}\n  the shrunk input ({} B) is saved at {}\n  replay it: AXISCAL_FUZZ_REPLAY={} cargo test --test fuzz -- {} (found with AXISCAL_FUZZ_SEED={seed} AXISCAL_FUZZ_CASES={cases})",
                target.name,
                bytes.len(),
                saved.display(),
                saved.display(),
                target.name,
            );
            ExitCode::FAILURE
        }
        Err(TestError::Abort(reason)) => {
            println!(
                "{summary}\nFAIL {}: proptest aborted: {reason}",
                target.name
            );
            ExitCode::FAILURE
        }
    }
}

/// Reads the file `AXISCAL_FUZZ_REPLAY` names once with each selected reader, in process.
fn replay(file: &Path, selected: &[&'static Target]) -> ExitCode {
    let bytes = std::fs::read(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    for target in selected {
        let work = out_dir().join(target.name);
        std::fs::create_dir_all(&work).expect("the fuzz working folder");
        let input = work.join(target.file);
        std::fs::write(&input, &bytes).expect("the fuzz input file");
        match (target.read)(&bytes, &input) {
            Ok(()) => println!("{}: read without error", target.name),
            Err(error) => println!("{}: refused: {error}", target.name),
        }
    }
    ExitCode::SUCCESS
}

/// How a child that did not exit by itself ended, from its status and its last words.
fn death(status: std::process::ExitStatus, stderr: &str) -> String {
    use std::os::unix::process::ExitStatusExt;
    let why = if stderr.contains("memory allocation of") {
        format!("an allocation over the {} MiB bound", MEMORY_LIMIT >> 20)
    } else if stderr.contains("overflowed its stack") {
        "a stack overflow".to_owned()
    } else {
        "an abort".to_owned()
    };
    match status.signal() {
        Some(signal) => format!("killed by signal {signal} ({why})"),
        None => format!("exit status {status}"),
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let Ok(name) = std::env::var("AXISCAL_FUZZ_CHILD") {
        let target = all_targets()
            .iter()
            .find(|t| t.name == name)
            .expect("a known reader");
        return child(target);
    }
    // Arguments that are not flags select readers by substring, as test filters do.
    let filters: Vec<&String> = args.iter().filter(|a| !a.starts_with('-')).collect();
    let selected: Vec<&'static Target> = all_targets()
        .iter()
        .filter(|t| filters.is_empty() || filters.iter().any(|f| t.name.contains(f.as_str())))
        .collect();
    if let Ok(file) = std::env::var("AXISCAL_FUZZ_REPLAY") {
        return replay(Path::new(&file), &selected);
    }
    std::fs::create_dir_all(out_dir()).expect("the fuzz folder");
    let jobs = env_number(
        "AXISCAL_FUZZ_JOBS",
        std::thread::available_parallelism().map_or(1, |n| n.get()),
    );
    println!(
        "fuzzing {} readers, {} cases each (AXISCAL_FUZZ_CASES), seed {} (AXISCAL_FUZZ_SEED), {jobs} at a time",
        selected.len(),
        env_number("AXISCAL_FUZZ_CASES", DEFAULT_CASES),
        env_number("AXISCAL_FUZZ_SEED", 1u64),
    );
    let next = AtomicUsize::new(0);
    let failures = Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for _ in 0..jobs.max(1) {
            scope.spawn(|| {
                while let Some(target) = selected.get(next.fetch_add(1, Ordering::Relaxed)) {
                    let output = Command::new(std::env::current_exe().expect("this test binary"))
                        .env("AXISCAL_FUZZ_CHILD", target.name)
                        .output()
                        .expect("the child starts");
                    let stderr = String::from_utf8_lossy(&output.stderr);
                    let mut report = String::from_utf8_lossy(&output.stdout).into_owned();
                    if !output.status.success() {
                        if output.status.code().is_none() {
                            let saved = saved_path(target, "crash");
                            let _ = std::fs::copy(
                                out_dir().join(target.name).join(target.file),
                                &saved,
                            );
                            report.push_str(&format!(
                                "FAIL {}: {}; the input is saved at {}\n",
                                target.name,
                                death(output.status, &stderr),
                                saved.display()
                            ));
                        }
                        report.push_str(&stderr);
                        failures
                            .lock()
                            .unwrap_or_else(|e| e.into_inner())
                            .push(target.name);
                    }
                    print!("{report}");
                    let _ = std::io::stdout().flush();
                }
            });
        }
    });
    let failures = failures.into_inner().unwrap_or_else(|e| e.into_inner());
    if failures.is_empty() {
        ExitCode::SUCCESS
    } else {
        println!("readers that failed: {}", failures.join(", "));
        ExitCode::FAILURE
    }
}
