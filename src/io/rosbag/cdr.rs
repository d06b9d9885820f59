//! The CDR that ROS 2 serializes messages in: a 4-byte encapsulation header (its second byte
//! says the byte order: 0 big-endian, 1 little-endian), then the fields in order, each
//! primitive aligned to its own size (at most 8) counted from the end of the header, as
//! Fast-CDR's plain (XCDR1) encoding does. Strings are a u32 length that counts their NUL,
//! sequences a u32 count; both are checked against the bytes left before anything is
//! allocated.

/// What was wrong with a message's bytes, at which byte (from the start of the message).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("byte {offset}: {what}")]
pub struct CdrError {
    pub offset: usize,
    pub what: String,
}

/// A cursor over one serialized message.
pub struct Cdr<'a> {
    bytes: &'a [u8],
    /// The next byte to read, an index into `bytes` (the header included).
    at: usize,
    little_endian: bool,
}

/// The encapsulation header's length; alignment counts from its end.
const HEADER: usize = 4;

impl<'a> Cdr<'a> {
    /// Reads the encapsulation header: plain CDR, either byte order. Parameter lists and
    /// XCDR2 are refused (ROS 2 does not write them for these messages).
    pub fn new(bytes: &'a [u8]) -> Result<Self, CdrError> {
        let Some(header) = bytes.get(..HEADER) else {
            return Err(CdrError {
                offset: 0,
                what: format!(
                    "{} bytes, shorter than the 4-byte CDR encapsulation header",
                    bytes.len()
                ),
            });
        };
        let little_endian = match (header[0], header[1]) {
            (0, 0) => false,
            (0, 1) => true,
            (a, b) => {
                return Err(CdrError {
                    offset: 0,
                    what: format!(
                        "encapsulation {a:#04x} {b:#04x} is not plain CDR (00 00 big-endian or \
                         00 01 little-endian)"
                    ),
                });
            }
        };
        Ok(Cdr {
            bytes,
            at: HEADER,
            little_endian,
        })
    }

    fn error(&self, what: impl Into<String>) -> CdrError {
        CdrError {
            offset: self.at,
            what: what.into(),
        }
    }

    fn remaining(&self) -> usize {
        self.bytes.len().saturating_sub(self.at)
    }

    /// Skips the padding before a primitive of `size` bytes.
    fn align(&mut self, size: usize) -> Result<(), CdrError> {
        let offset = self.at - HEADER;
        let padding = (size - offset % size) % size;
        if padding > self.remaining() {
            return Err(self.error("the message ends in the padding before a field"));
        }
        self.at += padding;
        Ok(())
    }

    fn take<const N: usize>(&mut self, what: &str) -> Result<[u8; N], CdrError> {
        self.align(N)?;
        let bytes: [u8; N] = self
            .bytes
            .get(self.at..self.at + N)
            .and_then(|slice| slice.try_into().ok())
            .ok_or_else(|| {
                self.error(format!(
                    "the message ends inside {what} ({N} bytes, {} left)",
                    self.remaining()
                ))
            })?;
        self.at += N;
        Ok(bytes)
    }

    pub fn u8(&mut self, what: &str) -> Result<u8, CdrError> {
        Ok(self.take::<1>(what)?[0])
    }

    pub fn i8(&mut self, what: &str) -> Result<i8, CdrError> {
        Ok(self.u8(what)? as i8)
    }

    pub fn bool(&mut self, what: &str) -> Result<bool, CdrError> {
        match self.u8(what)? {
            0 => Ok(false),
            1 => Ok(true),
            other => Err(self.error(format!("{what} is {other}, not a bool (0 or 1)"))),
        }
    }

    pub fn u32(&mut self, what: &str) -> Result<u32, CdrError> {
        let bytes = self.take::<4>(what)?;
        Ok(if self.little_endian {
            u32::from_le_bytes(bytes)
        } else {
            u32::from_be_bytes(bytes)
        })
    }

    pub fn i32(&mut self, what: &str) -> Result<i32, CdrError> {
        Ok(self.u32(what)? as i32)
    }

    pub fn f32(&mut self, what: &str) -> Result<f32, CdrError> {
        Ok(f32::from_bits(self.u32(what)?))
    }

    pub fn f64(&mut self, what: &str) -> Result<f64, CdrError> {
        let bytes = self.take::<8>(what)?;
        Ok(f64::from_bits(if self.little_endian {
            u64::from_le_bytes(bytes)
        } else {
            u64::from_be_bytes(bytes)
        }))
    }

    /// A sequence's element count, checked: `count` elements of at least `min_bytes` each
    /// must fit in the bytes left, so a corrupt count cannot make the caller allocate.
    pub fn count(&mut self, what: &str, min_bytes: usize) -> Result<usize, CdrError> {
        let count = self.u32(what)? as usize;
        if count.saturating_mul(min_bytes.max(1)) > self.remaining() {
            return Err(self.error(format!(
                "{what} holds {count} elements, more than the {} bytes left can",
                self.remaining()
            )));
        }
        Ok(count)
    }

    /// A string: its u32 length (counting the terminating NUL), checked against the bytes
    /// left, then UTF-8 text.
    pub fn string(&mut self, what: &str) -> Result<String, CdrError> {
        let length = self.u32(what)? as usize;
        if length > self.remaining() {
            return Err(self.error(format!(
                "{what} is {length} bytes long, more than the {} left",
                self.remaining()
            )));
        }
        let raw = &self.bytes[self.at..self.at + length];
        // ROS 2 counts and writes the NUL; an empty string may come as length 0 too.
        let text = match raw.split_last() {
            None => &[][..],
            Some((0, text)) => text,
            Some(_) => return Err(self.error(format!("{what} does not end in a NUL byte"))),
        };
        let text = std::str::from_utf8(text)
            .map_err(|_| self.error(format!("{what} is not UTF-8 text")))?
            .to_owned();
        self.at += length;
        Ok(text)
    }

    /// A sequence of f64.
    pub fn f64s(&mut self, what: &str) -> Result<Vec<f64>, CdrError> {
        let count = self.count(what, 8)?;
        (0..count).map(|_| self.f64(what)).collect()
    }

    /// A sequence of strings.
    pub fn strings(&mut self, what: &str) -> Result<Vec<String>, CdrError> {
        let count = self.count(what, 4)?;
        (0..count).map(|_| self.string(what)).collect()
    }

    /// Skips a sequence of elements of `element_bytes` made of primitives of `primitive_bytes`
    /// (points: 24 and 8; image bytes: 1 and 1), so aligned to the primitive.
    pub fn skip_sequence(
        &mut self,
        what: &str,
        element_bytes: usize,
        primitive_bytes: usize,
    ) -> Result<(), CdrError> {
        let count = self.count(what, element_bytes)?;
        if count > 0 {
            self.align(primitive_bytes)?;
        }
        let length = count * element_bytes;
        if length > self.remaining() {
            return Err(self.error(format!("the message ends inside {what}")));
        }
        self.at += length;
        Ok(())
    }
}
