//! The containers: a rosbag2 folder's `metadata.yaml`, MCAP files and SQLite3 files, each
//! streamed message by message.

use std::collections::HashMap;
use std::fs::File;
use std::io::Read;
use std::path::{Component, Path, PathBuf};

use super::mcap::{MAGIC as MCAP_MAGIC, for_each_record};
use super::messages::{Message, READABLE, check_schema, decode};
use super::sqlite::{sqlite_counts, sqlite_messages};
use super::{BagError, TopicSummary};

/// The longest `metadata.yaml` read (rosbag2's are a few kilobytes).
const MAX_METADATA_BYTES: u64 = 16 << 20;

const SQLITE_MAGIC: &[u8] = b"SQLite format 3\0";

/// A bag's storage format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Storage {
    Mcap,
    Sqlite3,
}

impl Storage {
    /// The storage identifier as rosbag2 writes it in metadata.yaml.
    pub fn identifier(self) -> &'static str {
        match self {
            Storage::Mcap => "mcap",
            Storage::Sqlite3 => "sqlite3",
        }
    }
}

/// Whether `path` is a ROS 2 bag by its content: a folder with `metadata.yaml`, or a regular
/// file that begins with MCAP's or SQLite's magic, as [`crate::io::recordings::detect`] tells
/// bags from recordings.
pub fn detect_bag(path: &Path) -> bool {
    crate::io::recordings::detect::is_bag(path)
}

/// The storage of a single file, by its first bytes.
fn file_storage(path: &Path) -> Option<Storage> {
    let mut head = [0u8; 16];
    let file = File::open(path).ok()?;
    let read = file.take(16).read(&mut head).ok()?;
    let head = &head[..read];
    if head.starts_with(MCAP_MAGIC) {
        Some(Storage::Mcap)
    } else if head.starts_with(SQLITE_MAGIC) {
        Some(Storage::Sqlite3)
    } else {
        None
    }
}

/// A topic as the bag declares it.
#[derive(Debug, Clone, PartialEq)]
pub struct TopicInfo {
    pub name: String,
    /// The message type, e.g. `sensor_msgs/msg/JointState`.
    pub type_name: String,
    /// `cdr` for ROS 2.
    pub serialization_format: String,
    /// The bag's definition of the type (MCAP's schema record): its encoding (`ros2msg`,
    /// `ros2idl`) and text; `None` in SQLite3 bags.
    pub schema: Option<(String, String)>,
}

/// One message as stored, not decoded.
pub struct BagMessage<'a> {
    pub file: &'a Path,
    pub topic: &'a TopicInfo,
    /// The message's number in its topic, from 0, in the order the bag stores them.
    pub index: u64,
    /// When it was recorded, nanoseconds since the epoch.
    pub log_time_ns: u64,
    pub data: &'a [u8],
}

/// An opened bag: its storage files, in order.
#[derive(Debug, Clone)]
pub struct Bag {
    pub path: PathBuf,
    pub storage: Storage,
    pub files: Vec<PathBuf>,
}

impl Bag {
    /// Opens a rosbag2 folder or a single MCAP or SQLite3 file; reads no message yet.
    pub fn open(path: &Path) -> Result<Bag, BagError> {
        if path.is_dir() {
            return open_folder(path);
        }
        File::open(path).map_err(|source| BagError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let storage = file_storage(path).ok_or_else(|| BagError::NotABag {
            path: path.to_path_buf(),
        })?;
        Ok(Bag {
            path: path.to_path_buf(),
            storage,
            files: vec![path.to_path_buf()],
        })
    }

    /// Calls `each` on every message of every file in storage order (SQLite3: by log time),
    /// and returns the bag's topics.
    pub fn for_each_message(
        &self,
        mut each: impl FnMut(BagMessage) -> Result<(), BagError>,
    ) -> Result<Vec<TopicInfo>, BagError> {
        let mut counts: HashMap<String, u64> = HashMap::new();
        let mut topics: Vec<TopicInfo> = Vec::new();
        for file in &self.files {
            let found = match self.storage {
                Storage::Mcap => mcap_messages(file, &mut counts, &mut each)?,
                Storage::Sqlite3 => sqlite_messages(file, &mut counts, &mut each)?,
            };
            for topic in found {
                if !topics.iter().any(|t| t.name == topic.name) {
                    topics.push(topic);
                }
            }
        }
        Ok(topics)
    }

    /// Decodes the messages of `topics` (all topics of readable types where `None`) and
    /// calls `each` with the topic, the message's number in it and its log time. A topic
    /// named but not in the bag, of a type axiscal does not read, or whose schema differs
    /// from the standard definition is an error.
    pub fn read(
        &self,
        topics: Option<&[&str]>,
        mut each: impl FnMut(&str, u64, u64, Message) -> Result<(), BagError>,
    ) -> Result<(), BagError> {
        // Per topic, whether it is decoded (checked at its first message).
        let mut wanted: HashMap<String, bool> = HashMap::new();
        let found = self.for_each_message(|message| {
            let topic = message.topic;
            let decoded = match wanted.get(&topic.name) {
                Some(&decoded) => decoded,
                None => {
                    let decoded = wants(message.file, topic, topics)?;
                    wanted.insert(topic.name.clone(), decoded);
                    decoded
                }
            };
            if !decoded {
                return Ok(());
            }
            let value = decode(&topic.type_name, message.data)
                .ok_or_else(|| unreadable(message.file, topic))?
                .map_err(|source| BagError::Decode {
                    path: message.file.to_path_buf(),
                    topic: topic.name.clone(),
                    index: message.index,
                    source,
                })?;
            each(&topic.name, message.index, message.log_time_ns, value)
        })?;
        for topic in topics.unwrap_or_default() {
            if !found.iter().any(|t| t.name == *topic) {
                return Err(BagError::UnknownTopic {
                    path: self.path.clone(),
                    topic: (*topic).to_owned(),
                    topics: found.iter().map(|t| t.name.clone()).collect(),
                });
            }
        }
        Ok(())
    }

    /// Every topic with its message count and first and last log times, the bag's size and
    /// span: what `ros2 bag info` shows. SQLite3 counts in the database; MCAP reads the
    /// messages through.
    pub fn summary(&self) -> Result<super::Summary, BagError> {
        let mut topics: Vec<TopicSummary> = Vec::new();
        let mut add = |info: TopicInfo, count: u64, first_ns: u64, last_ns: u64| {
            let counted = TopicSummary {
                name: info.name,
                type_name: info.type_name,
                serialization_format: info.serialization_format,
                count,
                first_ns,
                last_ns,
            };
            match topics.iter_mut().find(|t| t.name == counted.name) {
                Some(topic) => topic.merge(&counted),
                None => topics.push(counted),
            }
        };
        match self.storage {
            Storage::Sqlite3 => {
                for file in &self.files {
                    for (info, count, first, last) in sqlite_counts(file)? {
                        add(info, count, first, last);
                    }
                }
            }
            Storage::Mcap => {
                let mut spans: HashMap<String, (u64, u64, u64)> = HashMap::new();
                let found = self.for_each_message(|m| {
                    let span = spans.entry(m.topic.name.clone()).or_insert((
                        0,
                        m.log_time_ns,
                        m.log_time_ns,
                    ));
                    span.0 += 1;
                    span.1 = span.1.min(m.log_time_ns);
                    span.2 = span.2.max(m.log_time_ns);
                    Ok(())
                })?;
                for info in found {
                    let (count, first, last) = spans.get(&info.name).copied().unwrap_or_default();
                    add(info, count, first, last);
                }
            }
        }
        let mut bytes = 0;
        for file in &self.files {
            bytes += std::fs::metadata(file)
                .map_err(|source| BagError::Io {
                    path: file.clone(),
                    source,
                })?
                .len();
        }
        Ok(super::Summary {
            path: self.path.clone(),
            storage: self.storage,
            files: self.files.clone(),
            bytes,
            topics,
        })
    }
}

fn unreadable(path: &Path, topic: &TopicInfo) -> BagError {
    BagError::UnreadableType {
        path: path.to_path_buf(),
        topic: topic.name.clone(),
        type_name: topic.type_name.clone(),
    }
}

/// Whether `topic` is to be decoded: named in `topics` (or any readable topic where `None`),
/// and then of a readable type, CDR, and of the standard definition.
fn wants(path: &Path, topic: &TopicInfo, topics: Option<&[&str]>) -> Result<bool, BagError> {
    let readable = READABLE.contains(&topic.type_name.as_str());
    match topics {
        None if !readable => return Ok(false),
        Some(names) if !names.contains(&topic.name.as_str()) => return Ok(false),
        Some(_) if !readable => return Err(unreadable(path, topic)),
        _ => {}
    }
    let unsupported = |what: String| BagError::Unsupported {
        path: path.to_path_buf(),
        what: format!("topic {}: {what}", topic.name),
    };
    if topic.serialization_format != "cdr" {
        return Err(unsupported(format!(
            "messages serialized as {:?}, not CDR",
            topic.serialization_format
        )));
    }
    match &topic.schema {
        Some((encoding, text)) if encoding == "ros2msg" => {
            check_schema(&topic.type_name, text).map_err(|what| BagError::SchemaDiffers {
                path: path.to_path_buf(),
                topic: topic.name.clone(),
                type_name: topic.type_name.clone(),
                what,
            })?;
        }
        Some((encoding, _)) => {
            return Err(unsupported(format!(
                "its schema is in {encoding:?}, which axiscal does not compare with the \
                 standard definition (it reads ros2msg schemas)"
            )));
        }
        None => {}
    }
    Ok(true)
}

/// A rosbag2 folder: the storage and files its metadata.yaml names, in order.
fn open_folder(folder: &Path) -> Result<Bag, BagError> {
    let path = folder.join("metadata.yaml");
    let io = |source| BagError::Io {
        path: path.clone(),
        source,
    };
    let file = File::open(&path).map_err(io)?;
    let mut text = String::new();
    file.take(MAX_METADATA_BYTES + 1)
        .read_to_string(&mut text)
        .map_err(io)?;
    if text.len() as u64 > MAX_METADATA_BYTES {
        return Err(BagError::Metadata {
            path,
            line: 1,
            what: format!("longer than {MAX_METADATA_BYTES} bytes"),
        });
    }
    let metadata = parse_metadata(&text).map_err(|(line, what)| BagError::Metadata {
        path: path.clone(),
        line,
        what,
    })?;
    if !metadata.compression_format.is_empty() {
        return Err(BagError::Unsupported {
            path,
            what: format!(
                "the bag is compressed ({} by {}); decompress it first: \
                 ros2 bag decompress (Humble) or ros2 bag convert",
                metadata.compression_format,
                if metadata.compression_mode.is_empty() {
                    "file"
                } else {
                    &metadata.compression_mode
                }
            ),
        });
    }
    let storage = match metadata.storage.as_str() {
        "mcap" => Storage::Mcap,
        "sqlite3" => Storage::Sqlite3,
        other => {
            return Err(BagError::Unsupported {
                path,
                what: format!("storage {other:?}: axiscal reads mcap and sqlite3"),
            });
        }
    };
    let files = metadata
        .files
        .iter()
        .map(|(line, name)| {
            let relative = Path::new(name);
            let inside = relative
                .components()
                .all(|c| matches!(c, Component::Normal(_)));
            if !inside {
                return Err(BagError::Metadata {
                    path: path.clone(),
                    line: *line,
                    what: format!("{name:?} is not a file inside the bag's folder"),
                });
            }
            Ok(folder.join(relative))
        })
        .collect::<Result<Vec<_>, _>>()?;
    if files.is_empty() {
        return Err(BagError::Metadata {
            path,
            line: 1,
            what: "relative_file_paths lists no storage file".to_owned(),
        });
    }
    Ok(Bag {
        path: folder.to_path_buf(),
        storage,
        files,
    })
}

/// What axiscal needs of metadata.yaml.
#[derive(Debug, Default, PartialEq)]
struct Metadata {
    storage: String,
    compression_format: String,
    compression_mode: String,
    /// (line, path) of each storage file.
    files: Vec<(usize, String)>,
}

/// Reads the keys rosbag2 writes at one indentation each (`storage_identifier`,
/// `compression_format`, `compression_mode`, and the list under `relative_file_paths`) by
/// their lines; the rest of the YAML is left alone. `Err` is (line, what).
fn parse_metadata(text: &str) -> Result<Metadata, (usize, String)> {
    let mut metadata = Metadata::default();
    let mut storage_line = None;
    let mut in_files = false;
    let unquote = |value: &str| {
        value
            .trim()
            .trim_matches(|c| c == '\'' || c == '"')
            .to_owned()
    };
    for (number, line) in text.lines().enumerate() {
        let number = number + 1;
        let trimmed = line.trim();
        if in_files {
            if let Some(item) = trimmed.strip_prefix("- ") {
                metadata.files.push((number, unquote(item)));
                continue;
            }
            in_files = false;
        }
        if let Some((key, value)) = trimmed.split_once(':') {
            match key {
                "storage_identifier" => {
                    metadata.storage = unquote(value);
                    storage_line = Some(number);
                }
                "compression_format" => metadata.compression_format = unquote(value),
                "compression_mode" => metadata.compression_mode = unquote(value),
                "relative_file_paths" => in_files = true,
                _ => {}
            }
        }
    }
    if storage_line.is_none() {
        return Err((
            1,
            "no storage_identifier: not a rosbag2 metadata.yaml".to_owned(),
        ));
    }
    Ok(metadata)
}

/// Streams one MCAP file's records: schemas and channels as they come, each message to
/// `each`; returns the file's topics.
fn mcap_messages(
    path: &Path,
    counts: &mut HashMap<String, u64>,
    each: &mut impl FnMut(BagMessage) -> Result<(), BagError>,
) -> Result<Vec<TopicInfo>, BagError> {
    let io = |source| BagError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mcap = |source| BagError::Mcap {
        path: path.to_path_buf(),
        source,
    };
    let file = File::open(path).map_err(io)?;
    let mut schemas: HashMap<u16, (String, String, String)> = HashMap::new();
    let mut channels: HashMap<u16, usize> = HashMap::new();
    let mut topics: Vec<TopicInfo> = Vec::new();
    let read = for_each_record(file, |opcode, data| {
        let mut fields = RecordFields { bytes: data, at: 0 };
        let malformed = |what: &str| BagError::Unsupported {
            path: path.to_path_buf(),
            what: format!("a malformed MCAP {what} record"),
        };
        match opcode {
            SCHEMA => {
                let parsed = (|| {
                    let id = fields.u16()?;
                    let name = fields.string()?;
                    let encoding = fields.string()?;
                    let text = fields.string()?;
                    Some((id, name, encoding, text))
                })();
                let (id, name, encoding, text) = parsed.ok_or_else(|| malformed("schema"))?;
                schemas.insert(id, (name, encoding, text));
            }
            CHANNEL => {
                let parsed = (|| {
                    let id = fields.u16()?;
                    let schema_id = fields.u16()?;
                    let topic = fields.string()?;
                    let encoding = fields.string()?;
                    Some((id, schema_id, topic, encoding))
                })();
                let (id, schema_id, name, serialization_format) =
                    parsed.ok_or_else(|| malformed("channel"))?;
                if channels.contains_key(&id) {
                    return Ok(());
                }
                let schema = schemas.get(&schema_id);
                let info = TopicInfo {
                    name,
                    type_name: schema.map(|s| s.0.clone()).unwrap_or_default(),
                    serialization_format,
                    schema: schema
                        .filter(|s| !s.2.is_empty())
                        .map(|s| (s.1.clone(), s.2.clone())),
                };
                let at = match topics.iter().position(|t| t.name == info.name) {
                    Some(at) => at,
                    None => {
                        topics.push(info);
                        topics.len() - 1
                    }
                };
                channels.insert(id, at);
            }
            MESSAGE => {
                let parsed = (|| {
                    let channel_id = fields.u16()?;
                    fields.u32()?; // sequence
                    let log_time = fields.u64()?;
                    fields.u64()?; // publish time
                    Some((channel_id, log_time))
                })();
                let (channel_id, log_time_ns) = parsed.ok_or_else(|| malformed("message"))?;
                let Some(&at) = channels.get(&channel_id) else {
                    return Err(BagError::Unsupported {
                        path: path.to_path_buf(),
                        what: format!(
                            "a message of channel {channel_id} before that channel's record"
                        ),
                    });
                };
                let topic = &topics[at];
                let count = counts.entry(topic.name.clone()).or_insert(0);
                let index = *count;
                *count += 1;
                each(BagMessage {
                    file: path,
                    topic,
                    index,
                    log_time_ns,
                    data: &data[fields.at..],
                })?;
            }
            _ => {}
        }
        Ok(())
    });
    read.map_err(mcap)??;
    Ok(topics)
}

/// MCAP's opcodes of the records read here; `super::mcap` frames every record and
/// decompresses the chunks.
const SCHEMA: u8 = 0x03;
const CHANNEL: u8 = 0x04;
const MESSAGE: u8 = 0x05;

/// The little-endian fields of one MCAP record, each length checked against the record's
/// bytes.
struct RecordFields<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl RecordFields<'_> {
    fn take<const N: usize>(&mut self) -> Option<[u8; N]> {
        let bytes = self
            .bytes
            .get(self.at..self.at.checked_add(N)?)?
            .try_into()
            .ok()?;
        self.at += N;
        Some(bytes)
    }

    fn u16(&mut self) -> Option<u16> {
        self.take().map(u16::from_le_bytes)
    }

    fn u32(&mut self) -> Option<u32> {
        self.take().map(u32::from_le_bytes)
    }

    fn u64(&mut self) -> Option<u64> {
        self.take().map(u64::from_le_bytes)
    }

    /// A u32 length and that many bytes, as text (a ros2msg schema's data is text too).
    fn string(&mut self) -> Option<String> {
        let length = self.u32()? as usize;
        let bytes = self.bytes.get(self.at..self.at.checked_add(length)?)?;
        self.at += length;
        Some(String::from_utf8_lossy(bytes).into_owned())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metadata_keys_and_file_list_are_read() {
        let text = "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n  \
                    relative_file_paths:\n    - a_0.db3\n    - 'a_1.db3'\n  duration:\n    \
                    nanoseconds: 5\n  compression_format: \"\"\n  compression_mode: \"\"\n";
        let metadata = parse_metadata(text).unwrap();
        assert_eq!(metadata.storage, "sqlite3");
        assert_eq!(
            metadata.files,
            vec![(5, "a_0.db3".to_owned()), (6, "a_1.db3".to_owned())]
        );
        assert_eq!(metadata.compression_format, "");
        assert!(parse_metadata("version: 5\n").is_err());
    }
}
