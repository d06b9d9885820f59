//! Which reader a file needs, told from its content rather than its extension: Motive and
//! Vicon exports, point lists and axiscal's own measurement CSV all end in `.csv`. A ROS 2
//! bag is told here too, by the same first bytes (or, a rosbag2 folder, its metadata.yaml).

use std::fmt;
use std::io::Read;
use std::path::Path;
use std::str::FromStr;

use super::{Limits, Line, Lines, Separator, parse_f64};

/// The formats axiscal reads measurements from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Format {
    C3d,
    Trc,
    Motive,
    Vicon,
    Measurements,
    PointList,
}

/// How many bytes of a file's start [`detect`] looks at, at most.
pub const DETECT_BYTES: usize = crate::io::lines::HEAD_BYTES;

/// The section names that a Vicon Nexus CSV export starts with.
const VICON_SECTIONS: [&str; 5] = [
    "Trajectories",
    "Devices",
    "Model Outputs",
    "Joints",
    "Segments",
];

/// How far into a file the older Vicon layout's TRAJECTORIES line may stand (it has seven
/// lines of title, date and notes before it).
const LEGACY_VICON_LINES: usize = 20;

/// The columns that make a CSV axiscal's measurement file.
const MEASUREMENT_COLUMNS: [&str; 6] = ["joint", "pose", "marker", "x", "y", "z"];

impl Format {
    pub const ALL: [Self; 6] = [
        Self::C3d,
        Self::Trc,
        Self::Motive,
        Self::Vicon,
        Self::Measurements,
        Self::PointList,
    ];

    /// The name that forces this format, as `--format` takes it.
    pub const fn name(self) -> &'static str {
        match self {
            Self::C3d => "c3d",
            Self::Trc => "trc",
            Self::Motive => "motive",
            Self::Vicon => "vicon",
            Self::Measurements => "measurements",
            Self::PointList => "point-list",
        }
    }

    /// What the format is, for messages.
    pub const fn description(self) -> &'static str {
        match self {
            Self::C3d => "C3D",
            Self::Trc => "TRC",
            Self::Motive => "OptiTrack Motive CSV",
            Self::Vicon => "Vicon Nexus CSV",
            Self::Measurements => "axiscal measurement CSV",
            Self::PointList => "laser-tracker point list",
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.description())
    }
}

/// A format name that [`Format`] does not know.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown format '{0}': use c3d, trc, motive, vicon, measurements or point-list")]
pub struct UnknownFormat(pub String);

impl FromStr for Format {
    type Err = UnknownFormat;

    /// Reads a [`Format::name`] in any case, with `_` for `-`.
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let name = text.trim().to_ascii_lowercase().replace('_', "-");
        Self::ALL
            .into_iter()
            .find(|format| format.name() == name)
            .ok_or_else(|| UnknownFormat(text.trim().to_owned()))
    }
}

/// The first bytes of a ROS 2 bag's storage files: MCAP's magic, and SQLite3's header.
const BAG_MAGICS: [&[u8]; 2] = [b"\x89MCAP0\r\n", b"SQLite format 3\0"];

/// Whether a file that starts with `head` is a ROS 2 bag's storage file (MCAP or SQLite3).
pub fn is_bag_start(head: &[u8]) -> bool {
    BAG_MAGICS.iter().any(|magic| head.starts_with(magic))
}

/// Whether `path` is a rosbag2 folder: one with a `metadata.yaml`.
pub fn is_bag_folder(path: &Path) -> bool {
    path.is_dir() && path.join("metadata.yaml").is_file()
}

/// Whether `path` is a ROS 2 bag by its content: a rosbag2 folder, or a regular file that
/// begins as a bag's storage file does. Only a regular file is opened to look: a FIFO or
/// standard input is read once, by the reader that takes it, and no bag is a stream.
pub fn is_bag(path: &Path) -> bool {
    if path.is_dir() {
        return is_bag_folder(path);
    }
    let longest = BAG_MAGICS.iter().map(|m| m.len()).max().unwrap_or(0);
    let mut head = Vec::with_capacity(longest);
    path.metadata().is_ok_and(|m| m.is_file())
        && std::fs::File::open(path)
            .and_then(|file| file.take(longest as u64).read_to_end(&mut head))
            .is_ok()
        && is_bag_start(&head)
}

/// The format of a file from its first bytes (the whole file, or its first [`DETECT_BYTES`]).
/// - C3D: byte 2 is 0x50, and byte 1 (the parameter section's block, 2 in every file seen) is
///   no text character, so that a text file with a `P` second is not taken for one.
/// - TRC: the first line starts with `PathFileType`; Motive: with `Format Version`.
/// - Vicon: the first line that is not blank is a Nexus section name alone (Trajectories,
///   Devices, Model Outputs, Joints, Segments); or, the older layout, one of the first lines
///   is TRAJECTORIES alone and the next one its rate and `Hz`.
/// - Measurements: the first line that is neither blank nor a `#` comment names the columns
///   joint, pose, marker, x, y and z (among others, in any order).
/// - Anything else is a point list.
pub fn detect(head: &[u8]) -> Format {
    let head = &head[..head.len().min(DETECT_BYTES)];
    if let [first, 0x50, ..] = head
        && !(first.is_ascii_graphic() || first.is_ascii_whitespace())
    {
        return Format::C3d;
    }
    let lines: Vec<Line> = Lines::new(head, Limits::default().max_line_bytes)
        .map_while(Result::ok)
        .collect();
    let Some(first) = lines.first() else {
        return Format::PointList;
    };
    let text = first.text.trim_ascii_start();
    let text = text.strip_prefix(b"\"").unwrap_or(text);
    if text.starts_with(b"PathFileType") {
        return Format::Trc;
    }
    if text.starts_with(b"Format Version") {
        return Format::Motive;
    }
    let comma = Separator::Byte(b',');
    let section = |line: &Line| {
        line.fields(comma).ok().and_then(|fields| {
            let alone = fields[1..].iter().all(|field| field.is_empty());
            alone.then(|| fields[0].to_ascii_lowercase())
        })
    };
    let mut filled = lines.iter().filter(|line| !line.is_blank());
    let Some(first_filled) = filled.next() else {
        return Format::PointList;
    };
    let is_vicon_section = section(first_filled).is_some_and(|name| {
        VICON_SECTIONS
            .iter()
            .any(|section| name == section.to_ascii_lowercase().as_bytes())
    });
    // The older layout's TRAJECTORIES line and its rate line, `100,Hz`, after a few lines
    // of Title, Date: and such.
    let is_older_vicon = lines.windows(2).take(LEGACY_VICON_LINES).any(|pair| {
        section(&pair[0]).is_some_and(|name| name == b"trajectories")
            && pair[1].fields(comma).is_ok_and(|fields| {
                fields.len() >= 2
                    && parse_f64(&fields[0]).is_some()
                    && fields[1].eq_ignore_ascii_case(b"Hz")
            })
    });
    if is_vicon_section || is_older_vicon {
        return Format::Vicon;
    }
    let header = std::iter::once(first_filled)
        .chain(filled)
        .find(|line| !line.text.trim_ascii_start().starts_with(b"#"))
        .and_then(|line| line.fields(Separator::Byte(b',')).ok());
    let names_every_column = header.is_some_and(|fields| {
        MEASUREMENT_COLUMNS.iter().all(|column| {
            fields
                .iter()
                .any(|field| field.eq_ignore_ascii_case(column.as_bytes()))
        })
    });
    if names_every_column {
        Format::Measurements
    } else {
        Format::PointList
    }
}

#[cfg(test)]
mod tests {
    use super::super::damaged_copies;
    use super::*;

    const MANIFEST: &str = env!("CARGO_MANIFEST_DIR");

    fn detect_file(path: &str) -> Format {
        let bytes = std::fs::read(path).unwrap_or_else(|error| panic!("{path}: {error}"));
        detect(&bytes)
    }

    #[test]
    fn detects_every_sample() {
        for name in [
            "pose2sim_Balancing_for_IK.trc",
            "pose2sim_Standing_for_Scaling.trc",
        ] {
            let path = format!("{MANIFEST}/tests/data/recordings/{name}");
            assert_eq!(detect_file(&path), Format::Trc, "{name}");
        }
        let measurements = format!("{MANIFEST}/tests/data/aid810_wrist.csv");
        assert_eq!(detect_file(&measurements), Format::Measurements);
        // The project's shared data beside the repository, where it is there (not in a
        // user's own clone).
        let shared = format!("{MANIFEST}/../shared/data");
        if !std::path::Path::new(&shared).is_dir() {
            eprintln!(
                "../shared/data is absent (a clone without the project's shared data): not checked"
            );
            return;
        }
        for name in [
            "Capture0002.c3d",
            "basketball.c3d",
            "codamotion_gaitwands_19970212.c3d",
            "dec_real.c3d",
            "evart.c3d",
            "pc_int.c3d",
            "pc_real.c3d",
            "sgi_int.c3d",
            "standing.C3D",
        ] {
            assert_eq!(
                detect_file(&format!("{shared}/c3d/{name}")),
                Format::C3d,
                "{name}"
            );
        }
        let mocap = [
            ("motive_v1.21_rigidbody_markers_m.csv", Format::Motive),
            (
                "motive_v1.23_m2x_rigidbody_markers_m_crlf.csv",
                Format::Motive,
            ),
            ("motive_v1.23_m3x_unlabeled_markers_mm.csv", Format::Motive),
            ("motive_v1.23_m3x_no_columns_mm.csv", Format::Motive),
            ("vicon_nexus_trajectories_2subjects.csv", Format::Vicon),
            ("vicon_legacy_TRAJECTORIES_fieldnum.csv", Format::Vicon),
            ("trc_evart_subject01_walk1.trc", Format::Trc),
            ("trc_evart_init100_frame101.trc", Format::Trc),
            ("trc_cortex8_walk_extra_names_crlf.trc", Format::Trc),
            ("trc_mokka_blanks_missing.trc", Format::Trc),
        ];
        for (name, format) in mocap {
            assert_eq!(
                detect_file(&format!("{shared}/mocap/{name}")),
                format,
                "{name}"
            );
        }
    }

    #[test]
    fn detects_text_formats_by_their_first_lines() {
        let cases: [(&str, Format); 14] = [
            ("PathFileType\t4\t(X/Y/Z)\tx.trc\n", Format::Trc),
            ("\u{feff}PathFileType 4 (X/Y/Z) x.trc\r\n", Format::Trc),
            (
                "Format Version,1.23,Take Name,t\n\n,Type,Marker\n",
                Format::Motive,
            ),
            ("\"Format Version\",\"1.25\"\n", Format::Motive),
            ("\u{feff}Devices\r\n1000\r\n", Format::Vicon),
            ("\n\nTrajectories,,\n100\n", Format::Vicon),
            (
                "Title\nDate:\nNotes:,\"\"\n\nTRAJECTORIES\n100,Hz\n,A,,\nField #,X,Y,Z\n",
                Format::Vicon,
            ),
            ("Title\nTRAJECTORIES\n100,fps\n", Format::PointList),
            (
                "# made by hand, \"quoted\n\njoint,pose,marker,sample,x,y,z\n",
                Format::Measurements,
            ),
            ("X,Y,Z,Marker,Pose,Joint\n", Format::Measurements),
            ("SP01,1,2,3\n", Format::PointList),
            ("Name;X;Y;Z\nJ1_P0_A;1;2;3\n", Format::PointList),
            ("joint,pose,marker,x,y\n", Format::PointList),
            ("", Format::PointList),
        ];
        for (text, format) in cases {
            assert_eq!(detect(text.as_bytes()), format, "{text:?}");
        }
        assert_eq!(detect(&[0x02, 0x50, 0x00, 0x00]), Format::C3d);
    }

    #[test]
    fn names_force_formats() {
        for format in Format::ALL {
            assert_eq!(format.name().parse(), Ok(format));
            assert_eq!(format.to_string(), format.description());
        }
        assert_eq!("Point_List".parse(), Ok(Format::PointList));
        assert_eq!(
            "csv".parse::<Format>(),
            Err(UnknownFormat("csv".to_owned()))
        );
    }

    #[test]
    fn no_damaged_input_panics() {
        let text = "\u{feff}# c\n\"joint\",pose,marker,x,y,z\nTrajectories\nFormat Version\n";
        for bytes in damaged_copies(text.as_bytes(), 3000) {
            let _ = detect(&bytes);
        }
    }
}
