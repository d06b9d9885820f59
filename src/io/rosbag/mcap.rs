//! A streaming MCAP reader (the format: mcap.dev's specification): the file is read record
//! by record through a `BufReader`, never whole; chunks are decompressed (zstd by `ruzstd`,
//! LZ4 frames by `lz4_flex`) and their CRC-32 checked. Every length is checked against the
//! bytes left in the file or chunk and against [`MAX_RECORD_BYTES`] before allocating.

use std::fs::File;
use std::io::{BufReader, Read};

/// The longest MCAP record (a chunk, compressed or decompressed, or a message) read: far
/// above what rosbag2 writes (chunks of about 1 MiB), so a corrupt length fails instead of
/// allocating.
pub const MAX_RECORD_BYTES: usize = 256 << 20;

pub const MAGIC: &[u8] = b"\x89MCAP0\r\n";

const FOOTER: u8 = 0x02;
const CHUNK: u8 = 0x06;

/// What is wrong with an MCAP file, at which byte.
#[derive(Debug, thiserror::Error)]
pub enum McapError {
    #[error("it does not begin with MCAP's magic bytes")]
    Magic,
    #[error("a record at byte {offset} is {length} bytes long, past the end of the file")]
    PastEnd { offset: u64, length: u64 },
    #[error(
        "a record at byte {offset} is {length} bytes long, above the {MAX_RECORD_BYTES} bytes \
         axiscal reads"
    )]
    TooLong { offset: u64, length: u64 },
    #[error(
        "the record at byte {at} of the decompressed records of the chunk at byte {offset} \
         runs past the end of that chunk"
    )]
    PastChunkEnd { offset: u64, at: usize },
    #[error("the file ends at byte {offset}, inside a record or before the footer (truncated?)")]
    Truncated { offset: u64 },
    #[error("the chunk at byte {offset} is malformed: {what}")]
    MalformedChunk { offset: u64, what: String },
    #[error(
        "the chunk at byte {offset} is compressed by {compression:?}; axiscal reads \
         uncompressed, zstd and lz4 chunks"
    )]
    Compression { offset: u64, compression: String },
    #[error("the chunk at byte {offset} decompresses to {found} bytes, not the {stated} it states")]
    ChunkSize {
        offset: u64,
        stated: u64,
        found: u64,
    },
    #[error(
        "the chunk at byte {offset} fails its CRC-32 check (stated {stated:#010x}, computed \
         {found:#010x}): the file is damaged"
    )]
    Crc {
        offset: u64,
        stated: u32,
        found: u32,
    },
    #[error("reading it: {0}")]
    Io(#[from] std::io::Error),
}

/// Calls `each` with the opcode and content of every record in file order, the records
/// inside chunks in place of their chunk, up to the footer. Unknown opcodes are passed on
/// too (the caller skips them). An error of `each` stops the reading and is returned inside
/// `Ok`; `Err` is what is wrong with the file.
pub fn for_each_record<E>(
    file: File,
    mut each: impl FnMut(u8, &[u8]) -> Result<(), E>,
) -> Result<Result<(), E>, McapError> {
    let size = file.metadata()?.len();
    let mut reader = BufReader::new(file);
    let mut magic = [0u8; 8];
    read_exact(&mut reader, &mut magic, 0)?;
    if magic != MAGIC {
        return Err(McapError::Magic);
    }
    let mut offset = MAGIC.len() as u64;
    let mut content = Vec::new();
    loop {
        let mut head = [0u8; 9];
        read_exact(&mut reader, &mut head, offset)?;
        let opcode = head[0];
        let length = u64::from_le_bytes(head[1..].try_into().expect("8 bytes"));
        let start = offset + 9;
        if length > size.saturating_sub(start) {
            return Err(McapError::PastEnd { offset, length });
        }
        if opcode == FOOTER {
            return Ok(Ok(()));
        }
        // Only schemas, channels, messages and chunks are read; the rest is skipped over.
        if !matches!(opcode, 0x03..=0x06) {
            // `length` is at most the file's size, which fits an i64.
            reader.seek_relative(length as i64)?;
            offset = start + length;
            continue;
        }
        if length > MAX_RECORD_BYTES as u64 {
            return Err(McapError::TooLong { offset, length });
        }
        content.resize(length as usize, 0);
        read_exact(&mut reader, &mut content, start)?;
        if opcode == CHUNK {
            let records = chunk_records(&content, offset)?;
            let mut at = 0;
            while at < records.len() {
                let (opcode, record, next) =
                    inner_record(&records, at).ok_or(McapError::PastChunkEnd { offset, at })?;
                if let Err(error) = each(opcode, record) {
                    return Ok(Err(error));
                }
                at = next;
            }
        } else if let Err(error) = each(opcode, &content) {
            return Ok(Err(error));
        }
        offset = start + length;
    }
}

fn read_exact(reader: &mut impl Read, into: &mut [u8], offset: u64) -> Result<(), McapError> {
    reader.read_exact(into).map_err(|error| match error.kind() {
        std::io::ErrorKind::UnexpectedEof => McapError::Truncated { offset },
        _ => McapError::Io(error),
    })
}

/// The record at `at` of a chunk's records: opcode, content and where the next begins;
/// `None` where its header or content runs past the chunk's end.
fn inner_record(records: &[u8], at: usize) -> Option<(u8, &[u8], usize)> {
    let head = records.get(at..at.checked_add(9)?)?;
    let length = u64::from_le_bytes(head[1..].try_into().ok()?);
    let start = at + 9;
    let end = start.checked_add(usize::try_from(length).ok()?)?;
    Some((head[0], records.get(start..end)?, end))
}

/// A chunk's records, decompressed, their size and CRC-32 checked.
fn chunk_records(chunk: &[u8], offset: u64) -> Result<Vec<u8>, McapError> {
    let malformed = |what: &str| McapError::MalformedChunk {
        offset,
        what: what.to_owned(),
    };
    // message_start_time, message_end_time: 16 bytes not needed here.
    let fields = chunk
        .get(16..16 + 8 + 4 + 4)
        .ok_or_else(|| malformed("shorter than its fixed fields"))?;
    let stated = u64::from_le_bytes(fields[..8].try_into().expect("8 bytes"));
    let crc = u32::from_le_bytes(fields[8..12].try_into().expect("4 bytes"));
    let compression_length = u32::from_le_bytes(fields[12..].try_into().expect("4 bytes"));
    let rest = &chunk[16 + 16..];
    let compression = rest
        .get(..compression_length as usize)
        .ok_or_else(|| malformed("its compression name runs past its end"))?;
    let rest = &rest[compression.len()..];
    let records_length = rest
        .get(..8)
        .map(|b| u64::from_le_bytes(b.try_into().expect("8 bytes")))
        .ok_or_else(|| malformed("it ends before the length of its records"))?;
    let compressed = rest[8..]
        .get(..usize::try_from(records_length).unwrap_or(usize::MAX))
        .ok_or_else(|| malformed("its records run past its end"))?;
    if stated > MAX_RECORD_BYTES as u64 {
        return Err(McapError::TooLong {
            offset,
            length: stated,
        });
    }
    // One byte more than stated is read, so that a longer output is seen.
    let limit = stated + 1;
    let mut records = Vec::new();
    let decompressed = match compression {
        b"" => {
            records.extend_from_slice(compressed);
            Ok(())
        }
        b"zstd" => ruzstd::decoding::StreamingDecoder::new(compressed)
            .map_err(|error| std::io::Error::other(error.to_string()))
            .and_then(|decoder| decoder.take(limit).read_to_end(&mut records).map(drop)),
        b"lz4" => lz4_flex::frame::FrameDecoder::new(compressed)
            .take(limit)
            .read_to_end(&mut records)
            .map(drop),
        other => {
            return Err(McapError::Compression {
                offset,
                compression: String::from_utf8_lossy(other).into_owned(),
            });
        }
    };
    decompressed.map_err(|error| {
        malformed(&format!(
            "its {} data does not decompress: {error}",
            String::from_utf8_lossy(compression)
        ))
    })?;
    if records.len() as u64 != stated {
        return Err(McapError::ChunkSize {
            offset,
            stated,
            found: records.len() as u64,
        });
    }
    if crc != 0 {
        let found = crc32fast::hash(&records);
        if found != crc {
            return Err(McapError::Crc {
                offset,
                stated: crc,
                found,
            });
        }
    }
    Ok(records)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(opcode: u8, content: &[u8]) -> Vec<u8> {
        let mut bytes = vec![opcode];
        bytes.extend_from_slice(&(content.len() as u64).to_le_bytes());
        bytes.extend_from_slice(content);
        bytes
    }

    /// An uncompressed chunk of `records`, stating `size` and `crc`.
    fn chunk(records: &[u8], size: u64, crc: u32) -> Vec<u8> {
        let mut content = vec![0u8; 16];
        content.extend_from_slice(&size.to_le_bytes());
        content.extend_from_slice(&crc.to_le_bytes());
        content.extend_from_slice(&0u32.to_le_bytes());
        content.extend_from_slice(&(records.len() as u64).to_le_bytes());
        content.extend_from_slice(records);
        record(CHUNK, &content)
    }

    /// The opcodes and contents `for_each_record` gives for a file of `records`.
    fn read(records: &[u8]) -> Result<Vec<(u8, Vec<u8>)>, McapError> {
        let mut bytes = MAGIC.to_vec();
        bytes.extend_from_slice(records);
        let file = tempfile::tempfile().unwrap();
        std::io::Write::write_all(&mut &file, &bytes).unwrap();
        std::io::Seek::rewind(&mut &file).unwrap();
        let mut found = Vec::new();
        let read: Result<(), std::convert::Infallible> =
            for_each_record(file, |opcode, content| {
                found.push((opcode, content.to_vec()));
                Ok(())
            })?;
        let Ok(()) = read;
        Ok(found)
    }

    #[test]
    fn records_inside_and_outside_chunks_come_in_order_and_others_are_skipped() {
        let inner = [record(0x03, b"schema"), record(0x05, b"message")].concat();
        let file = [
            record(0x01, b"header"),
            record(0x04, b"channel"),
            chunk(&inner, inner.len() as u64, crc32fast::hash(&inner)),
            record(0x07, b"message index"),
            record(0x77, b"unknown"),
            record(FOOTER, &[0; 20]),
            MAGIC.to_vec(),
        ]
        .concat();
        let found = read(&file).unwrap();
        let expected: Vec<(u8, Vec<u8>)> = vec![
            (0x04, b"channel".to_vec()),
            (0x03, b"schema".to_vec()),
            (0x05, b"message".to_vec()),
        ];
        assert_eq!(found, expected);
    }

    #[test]
    fn a_chunk_whose_crc_differs_is_refused_and_a_zero_crc_is_not_checked() {
        let inner = record(0x05, b"message");
        let crc = crc32fast::hash(&inner);
        let footer = record(FOOTER, &[0; 20]);
        let bad = [chunk(&inner, inner.len() as u64, crc ^ 1), footer.clone()].concat();
        assert!(matches!(
            read(&bad),
            Err(McapError::Crc { offset: 8, stated, found }) if stated == crc ^ 1 && found == crc
        ));
        let unchecked = [chunk(&inner, inner.len() as u64, 0), footer].concat();
        assert_eq!(read(&unchecked).unwrap().len(), 1);
    }

    #[test]
    fn a_chunk_of_another_size_than_stated_is_refused() {
        let inner = record(0x05, b"message");
        let file = [
            chunk(&inner, inner.len() as u64 + 1, 0),
            record(FOOTER, &[]),
        ]
        .concat();
        assert!(matches!(
            read(&file),
            Err(McapError::ChunkSize {
                stated: 17,
                found: 16,
                ..
            })
        ));
    }

    #[test]
    fn lengths_past_the_file_or_chunk_end_are_refused_before_allocating() {
        let mut past_file = record(0x05, b"message");
        past_file[1..9].copy_from_slice(&u64::MAX.to_le_bytes());
        assert!(matches!(
            read(&past_file),
            Err(McapError::PastEnd {
                offset: 8,
                length: u64::MAX
            })
        ));
        let mut inner = record(0x05, b"message");
        inner[1..9].copy_from_slice(&(1u64 << 40).to_le_bytes());
        let past_chunk = [chunk(&inner, inner.len() as u64, 0), record(FOOTER, &[])].concat();
        assert!(matches!(
            read(&past_chunk),
            Err(McapError::PastChunkEnd { offset: 8, at: 0 })
        ));
        let truncated = record(0x05, b"message");
        assert!(matches!(
            read(&truncated),
            Err(McapError::Truncated { offset: 24 })
        ));
    }
}
