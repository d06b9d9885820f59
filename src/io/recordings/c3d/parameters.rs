//! The parameter section: records found by group and name, decoded only where the reader
//! needs them.

use super::*;

/// A parameter's record: found by group and name, decoded only where the reader needs it,
/// so a parameter the reader does not use never makes it fail.
pub(super) struct Parameter<'a> {
    pub(super) group: String,
    pub(super) name: String,
    /// Where its record starts.
    pub(super) offset: usize,
    /// From its type byte to the end of its record.
    pub(super) body: &'a [u8],
    pub(super) processor: Processor,
}

/// A parameter's element type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Kind {
    Char,
    Byte,
    Word,
    Float,
}

impl Kind {
    pub(super) fn bytes(self) -> usize {
        match self {
            Self::Char | Self::Byte => 1,
            Self::Word => 2,
            Self::Float => 4,
        }
    }
}

/// A parameter's decoded array: its dimensions and raw data, checked to lie in its record.
pub(super) struct Value<'a> {
    pub(super) kind: Kind,
    pub(super) dims: &'a [u8],
    pub(super) data: &'a [u8],
    pub(super) processor: Processor,
}

impl Value<'_> {
    pub(super) fn len(&self) -> usize {
        self.data.len() / self.kind.bytes()
    }

    pub(super) fn number(&self, index: usize) -> Option<f64> {
        match self.kind {
            Kind::Char => None,
            Kind::Byte => self.data.get(index).map(|&b| f64::from(b)),
            Kind::Word => array_at::<2>(self.data, 2 * index)
                .map(|w| f64::from(self.processor.word(w) as i16)),
            Kind::Float => array_at::<4>(self.data, 4 * index).map(|w| self.processor.float(w)),
        }
    }

    /// A count or a number of blocks: 16-bit words read unsigned (POINT:USED may exceed
    /// 32767), floats only where they hold a whole non-negative number.
    pub(super) fn count(&self, index: usize) -> Option<u64> {
        match self.kind {
            Kind::Char => None,
            Kind::Byte => self.data.get(index).map(|&b| u64::from(b)),
            Kind::Word => {
                array_at::<2>(self.data, 2 * index).map(|w| u64::from(self.processor.word(w)))
            }
            Kind::Float => self.number(index).and_then(whole_count),
        }
    }

    /// A 32-bit number stored as two 16-bit words, low word first.
    pub(super) fn long_word(&self) -> Option<u64> {
        if self.kind != Kind::Word {
            return None;
        }
        Some(self.count(0)? | (self.count(1)? << 16))
    }

    /// The strings of a char array: the first dimension is their length.
    pub(super) fn texts(&self) -> Vec<String> {
        match self.dims.first() {
            Some(&width) if width > 0 => self
                .data
                .chunks(usize::from(width))
                .map(padded_text)
                .collect(),
            _ => vec![padded_text(self.data)],
        }
    }
}

/// A float holding a count, where it holds a whole non-negative number.
pub(super) fn whole_count(value: f64) -> Option<u64> {
    (value.is_finite() && value >= 0.0 && value.fract() == 0.0 && value < u64::MAX as f64)
        .then_some(value as u64)
}

impl<'a> Parameter<'a> {
    pub(super) fn error(&self, problem: impl Into<String>, hint: &'static str) -> C3dError {
        C3dError::Parameter {
            offset: self.offset as u64,
            group: self.group.clone(),
            name: self.name.clone(),
            problem: problem.into(),
            hint,
        }
    }

    pub(super) fn value(&self) -> Result<Value<'a>, C3dError> {
        const DAMAGED: &str =
            "the parameter section is damaged; re-export the file from the capture software";
        let [kind, dim_count] = array_at::<2>(self.body, 0)
            .ok_or_else(|| self.error("its record ends before its type", DAMAGED))?;
        let kind = match kind as i8 {
            -1 => Kind::Char,
            1 => Kind::Byte,
            2 => Kind::Word,
            4 => Kind::Float,
            other => {
                return Err(self.error(
                    format!("its type is {other}, not -1 (char), 1 (byte), 2 (int16) or 4 (float)"),
                    DAMAGED,
                ));
            }
        };
        let data_start = 2 + usize::from(dim_count);
        let dims = self
            .body
            .get(2..data_start)
            .ok_or_else(|| self.error("its record ends inside its dimensions", DAMAGED))?;
        let data_len = dims
            .iter()
            .try_fold(kind.bytes(), |len, &dim| len.checked_mul(usize::from(dim)))
            .filter(|&len| len <= self.body.len() - data_start)
            .ok_or_else(|| {
                self.error(
                    format!("its dimensions {dims:?} run past the end of its record"),
                    DAMAGED,
                )
            })?;
        let data = self
            .body
            .get(data_start..data_start + data_len)
            .unwrap_or_default();
        Ok(Value {
            kind,
            dims,
            data,
            processor: self.processor,
        })
    }

    pub(super) fn numeric_value(&self) -> Result<Value<'a>, C3dError> {
        let value = self.value()?;
        if value.kind == Kind::Char || value.len() == 0 {
            return Err(self.error(
                "it holds no number",
                "the parameter section is damaged or was written by a non-conforming program",
            ));
        }
        Ok(value)
    }

    pub(super) fn first_number(&self) -> Result<f64, C3dError> {
        // A numeric value holds at least one number.
        Ok(self.numeric_value()?.number(0).unwrap_or(f64::NAN))
    }

    pub(super) fn first_count(&self) -> Result<u64, C3dError> {
        let value = self.numeric_value()?;
        value.count(0).ok_or_else(|| {
            let shown = value.number(0).unwrap_or(f64::NAN);
            self.error(
                format!("it holds {shown}, not a count"),
                "the parameter section is damaged",
            )
        })
    }

    pub(super) fn texts(&self) -> Result<Vec<String>, C3dError> {
        let value = self.value()?;
        if value.kind != Kind::Char {
            return Err(self.error(
                "it holds numbers, not text",
                "the parameter section is damaged or was written by a non-conforming program",
            ));
        }
        Ok(value.texts())
    }

    /// A 32-bit number stored as two 16-bit words, low word first (TRIAL's fields).
    pub(super) fn long_word(&self) -> Result<u64, C3dError> {
        self.value()?.long_word().ok_or_else(|| {
            self.error(
                "it does not hold two 16-bit words",
                "the parameter section is damaged or was written by a non-conforming program",
            )
        })
    }
}

/// The parameter section, as records found by group and name.
pub(super) struct Parameters<'a> {
    pub(super) list: Vec<Parameter<'a>>,
}

impl<'a> Parameters<'a> {
    /// Walks the records from the section's start. The walk ends at a record with an empty
    /// name, at a record whose offset to the next is zero or negative (it cannot go back),
    /// or at the end of the section: the header's block count, stretched to the start of
    /// the 3D data where that lies further (writers have been seen to count short), and
    /// never past the file. A next-record offset past that end (sgi_int.c3d has one on its
    /// last record) also ends it.
    pub(super) fn parse(bytes: &'a [u8], header: &Header, processor: Processor) -> Self {
        let counted_end = header.parameter_start + header.parameter_blocks * BLOCK_BYTES;
        let data_start = usize::from(header.data_block).saturating_sub(1) * BLOCK_BYTES;
        let section_end = counted_end.max(data_start).min(bytes.len());
        let section = bytes.get(..section_end).unwrap_or_default();
        let mut groups: Vec<(u8, String)> = Vec::new();
        let mut records: Vec<(u8, Parameter<'a>)> = Vec::new();
        let mut position = header.parameter_start + 4;
        while let Some([name_len, id]) = array_at::<2>(section, position) {
            // A negative length marks a locked record; the length is its magnitude.
            let name_end = position + 2 + usize::from((name_len as i8).unsigned_abs());
            if name_end == position + 2 {
                break;
            }
            let (Some(name), Some(to_next)) = (
                section.get(position + 2..name_end),
                array_at::<2>(section, name_end),
            ) else {
                break;
            };
            let to_next = processor.word(to_next) as i16;
            let next = (to_next > 0).then(|| name_end + to_next.unsigned_abs() as usize);
            let body_start = name_end + 2;
            let body_end = next
                .unwrap_or(section.len())
                .clamp(body_start.min(section.len()), section.len());
            let body = section.get(body_start..body_end).unwrap_or_default();
            let name = padded_text(name).to_ascii_uppercase();
            match id as i8 {
                group if group < 0 => groups.push((group.unsigned_abs(), name)),
                group if group > 0 => records.push((
                    group.unsigned_abs(),
                    Parameter {
                        group: String::new(),
                        name,
                        offset: position,
                        body,
                        processor,
                    },
                )),
                _ => {}
            }
            match next {
                Some(next) => position = next,
                None => break,
            }
        }
        let list = records
            .into_iter()
            .map(|(group_id, mut parameter)| {
                parameter.group = groups
                    .iter()
                    .find(|(id, _)| *id == group_id)
                    .map_or_else(|| format!("(group {group_id})"), |(_, name)| name.clone());
                parameter
            })
            .collect();
        Self { list }
    }

    pub(super) fn get(&self, group: &str, name: &str) -> Option<&Parameter<'a>> {
        self.list
            .iter()
            .find(|p| p.group == group && p.name == name)
    }
}
