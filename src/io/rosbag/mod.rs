//! ROS 2 bags as `ros2 bag record` writes them: a rosbag2 folder (its `metadata.yaml` and
//! the storage files it lists) or one storage file, MCAP (Iron's default; chunks plain,
//! zstd or lz4) or SQLite3 `.db3` (Humble's). Messages are streamed, never read whole: MCAP
//! record by record by axiscal's own reader (`mcap.rs`), every length checked against the
//! bytes left and [`MAX_RECORD_BYTES`], each chunk's size and CRC-32 checked; SQLite row by
//! row. Their CDR is decoded for the types of
//! [`READABLE`], checked against the bag's own schema where it carries one (MCAP).

mod cdr;
mod container;
mod mcap;
mod messages;
mod pose_file;
mod sqlite;
mod summary;
mod timeline;

use std::path::PathBuf;

pub use cdr::CdrError;
pub use container::{Bag, BagMessage, Storage, TopicInfo, detect_bag};
pub use mcap::{MAX_RECORD_BYTES, McapError};
pub use messages::{
    Header, JointState, Message, MocapMarker, MocapMarkers, PointStamped, Pose, PoseStamped,
    READABLE, TransformStamped, VisualMarker, check_schema, decode,
};
pub use pose_file::{PoseRow, pose_file_csv};
pub use summary::{Summary, TopicSummary};
pub use timeline::{BODY_POINT_MM, BagTake, BagTakeOptions, BodyPose, Clock, Measured};

/// What was wrong with a bag: the file, and where in it (the topic and message) if anywhere.
#[derive(Debug, thiserror::Error)]
pub enum BagError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error(
        "{}: not a ROS 2 bag (a folder with metadata.yaml, an MCAP file or a SQLite3 .db3 file)",
        path.display()
    )]
    NotABag { path: PathBuf },
    #[error("{}:{line}: {what}", path.display())]
    Metadata {
        path: PathBuf,
        line: usize,
        what: String,
    },
    #[error("{}: {what}", path.display())]
    Unsupported { path: PathBuf, what: String },
    #[error("{}: not a readable MCAP file: {source}", path.display())]
    Mcap {
        path: PathBuf,
        source: mcap::McapError,
    },
    #[error("{}: not a readable rosbag2 SQLite3 file: {source}", path.display())]
    Sqlite {
        path: PathBuf,
        source: rusqlite::Error,
    },
    #[error("{}: topic {topic}, message {index} (from 0): {source}", path.display())]
    Decode {
        path: PathBuf,
        topic: String,
        index: u64,
        source: CdrError,
    },
    #[error(
        "{}: topic {topic} is of type {type_name}, which axiscal does not read; it reads {}",
        path.display(), READABLE.join(", ")
    )]
    UnreadableType {
        path: PathBuf,
        topic: String,
        type_name: String,
    },
    #[error(
        "{}: topic {topic}: the bag's definition of {type_name} is not the standard one \
         that axiscal decodes by: {what}",
        path.display()
    )]
    SchemaDiffers {
        path: PathBuf,
        topic: String,
        type_name: String,
        what: String,
    },
    #[error("{}: topic {topic} has no messages; the bag's topics: {}", path.display(), shown_topics(topics))]
    EmptyTopic {
        path: PathBuf,
        topic: String,
        topics: Vec<String>,
    },
    #[error("{}: {what}", path.display())]
    Take { path: PathBuf, what: String },
    #[error("{}: no topic {topic} in the bag; it has {}", path.display(), shown_topics(topics))]
    UnknownTopic {
        path: PathBuf,
        topic: String,
        topics: Vec<String>,
    },
}

fn shown_topics(topics: &[String]) -> String {
    if topics.is_empty() {
        "none".to_owned()
    } else {
        topics.join(", ")
    }
}
