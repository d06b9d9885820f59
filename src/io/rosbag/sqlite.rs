//! SQLite3 storage files (Humble's default): the topics table, and the messages streamed row
//! by row in log-time order.

use std::collections::HashMap;
use std::path::Path;

use rusqlite::{Connection, OpenFlags};

use super::{BagError, BagMessage, TopicInfo};

fn sqlite_open(path: &Path) -> Result<Connection, BagError> {
    Connection::open_with_flags(
        path,
        OpenFlags::SQLITE_OPEN_READ_ONLY | OpenFlags::SQLITE_OPEN_NO_MUTEX,
    )
    .map_err(|source| BagError::Sqlite {
        path: path.to_path_buf(),
        source,
    })
}

/// The topics table: id and topic.
fn sqlite_topics(path: &Path, db: &Connection) -> Result<Vec<(i64, TopicInfo)>, BagError> {
    let sqlite = |source| BagError::Sqlite {
        path: path.to_path_buf(),
        source,
    };
    let mut statement = db
        .prepare("SELECT id, name, type, serialization_format FROM topics ORDER BY id")
        .map_err(sqlite)?;
    let rows = statement
        .query_map([], |row| {
            Ok((
                row.get::<_, i64>(0)?,
                TopicInfo {
                    name: row.get(1)?,
                    type_name: row.get(2)?,
                    serialization_format: row.get(3)?,
                    schema: None,
                },
            ))
        })
        .map_err(sqlite)?;
    rows.collect::<Result<_, _>>().map_err(sqlite)
}

fn log_time(path: &Path, timestamp: i64) -> Result<u64, BagError> {
    u64::try_from(timestamp).map_err(|_| BagError::Unsupported {
        path: path.to_path_buf(),
        what: format!("a message recorded at {timestamp} ns, before 1970"),
    })
}

/// Streams one SQLite3 file's messages in log-time order, row by row.
pub(super) fn sqlite_messages(
    path: &Path,
    counts: &mut HashMap<String, u64>,
    each: &mut impl FnMut(BagMessage) -> Result<(), BagError>,
) -> Result<Vec<TopicInfo>, BagError> {
    let sqlite = |source| BagError::Sqlite {
        path: path.to_path_buf(),
        source,
    };
    let db = sqlite_open(path)?;
    let topics = sqlite_topics(path, &db)?;
    let mut statement = db
        .prepare("SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp")
        .map_err(sqlite)?;
    let mut rows = statement.query([]).map_err(sqlite)?;
    while let Some(row) = rows.next().map_err(sqlite)? {
        let topic_id: i64 = row.get(0).map_err(sqlite)?;
        let timestamp: i64 = row.get(1).map_err(sqlite)?;
        let data = row
            .get_ref(2)
            .and_then(|value| value.as_blob().map_err(Into::into))
            .map_err(sqlite)?;
        let Some((_, topic)) = topics.iter().find(|(id, _)| *id == topic_id) else {
            return Err(BagError::Unsupported {
                path: path.to_path_buf(),
                what: format!("a message of topic id {topic_id}, which the topics table lacks"),
            });
        };
        let count = counts.entry(topic.name.clone()).or_insert(0);
        let index = *count;
        *count += 1;
        each(BagMessage {
            file: path,
            topic,
            index,
            log_time_ns: log_time(path, timestamp)?,
            data,
        })?;
    }
    Ok(topics.into_iter().map(|(_, topic)| topic).collect())
}

/// Each topic of one SQLite3 file with its count and first and last log times, counted by
/// the database.
pub(super) fn sqlite_counts(path: &Path) -> Result<Vec<(TopicInfo, u64, u64, u64)>, BagError> {
    let sqlite = |source| BagError::Sqlite {
        path: path.to_path_buf(),
        source,
    };
    let db = sqlite_open(path)?;
    let topics = sqlite_topics(path, &db)?;
    let mut statement = db
        .prepare(
            "SELECT topic_id, COUNT(*), MIN(timestamp), MAX(timestamp) FROM messages \
             GROUP BY topic_id",
        )
        .map_err(sqlite)?;
    let counted: Vec<(i64, i64, i64, i64)> = statement
        .query_map([], |row| {
            Ok((row.get(0)?, row.get(1)?, row.get(2)?, row.get(3)?))
        })
        .map_err(sqlite)?
        .collect::<Result<_, _>>()
        .map_err(sqlite)?;
    topics
        .into_iter()
        .map(|(id, info)| match counted.iter().find(|c| c.0 == id) {
            Some(&(_, count, first, last)) => Ok((
                info,
                count as u64,
                log_time(path, first)?,
                log_time(path, last)?,
            )),
            None => Ok((info, 0, 0, 0)),
        })
        .collect()
}
