//! The files of `models/` built into the binary, so that every command works without them on
//! disk: the Motoman AID 810, the calibration cube, the marker sets and the font.

/// The bundled Motoman AID 810 (`models/motoman_aid810.urdf`), for commands that default to it.
pub const AID810_URDF: &str = include_str!("../models/motoman_aid810.urdf");
/// Where the bundled AID 810 lives in the repository, for messages and reports.
pub const AID810_PATH: &str = "models/motoman_aid810.urdf";

/// The 533.4 mm calibration cube; its link frame is the measurement frame.
pub const CALIBRATION_CUBE_URDF: &str = include_str!("../models/calibration_cube.urdf");

/// The bundled marker sets, by the names the command line accepts.
pub const MARKER_SETS: [(&str, &str); 3] = [
    (
        "t-bracket",
        include_str!("../models/markers/t_bracket.json"),
    ),
    (
        "flat-plate",
        include_str!("../models/markers/flat_plate.json"),
    ),
    ("cube", include_str!("../models/markers/cube.json")),
];

/// DejaVu Sans, so that figures and plots have the same text on every machine.
#[cfg(any(feature = "render", feature = "plots"))]
pub const FONT: &[u8] = include_bytes!("../models/fonts/DejaVuSans.ttf");
