//! The header block and the processor that wrote the file: byte order, float formats, and
//! where the sections lie.

use super::*;

/// The machine that wrote the file: the byte order of its words and its float format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Processor {
    Intel,
    Dec,
    Mips,
}

impl Processor {
    pub(super) fn from_code(code: u8) -> Option<Self> {
        match code {
            84 => Some(Self::Intel),
            85 => Some(Self::Dec),
            86 => Some(Self::Mips),
            _ => None,
        }
    }

    pub(super) fn description(self) -> &'static str {
        match self {
            Self::Intel => "Intel byte order",
            Self::Dec => "DEC byte order and VAX floating point",
            Self::Mips => "SGI/MIPS big-endian byte order",
        }
    }

    pub(super) fn word(self, bytes: [u8; 2]) -> u16 {
        match self {
            Self::Intel | Self::Dec => u16::from_le_bytes(bytes),
            Self::Mips => u16::from_be_bytes(bytes),
        }
    }

    pub(super) fn float(self, bytes: [u8; 4]) -> f64 {
        match self {
            Self::Intel => f64::from(f32::from_le_bytes(bytes)),
            Self::Mips => f64::from(f32::from_be_bytes(bytes)),
            Self::Dec => vax_float(bytes),
        }
    }
}

/// A VAX F float: two little-endian 16-bit words, the first holding the sign, the 8-bit
/// exponent (bias 128) and the top of the fraction, which has a hidden leading 0.1.
/// Converted through f64 so that every VAX value, the largest too, comes out exact (the
/// IEEE reading divided by 4 would overflow at the top exponent and lose bits at the
/// bottom). Exponent 0 is zero, or with the sign set VAX's "reserved operand": NaN.
pub(super) fn vax_float(bytes: [u8; 4]) -> f64 {
    let [b0, b1, b2, b3] = bytes;
    let bits =
        (u32::from(u16::from_le_bytes([b0, b1])) << 16) | u32::from(u16::from_le_bytes([b2, b3]));
    let negative = bits >> 31 != 0;
    let exponent = u64::from((bits >> 23) & 0xff);
    let fraction = u64::from(bits & 0x7f_ffff);
    if exponent == 0 {
        return if negative { f64::NAN } else { 0.0 };
    }
    // 0.1f x 2^(e-128) = 1.f x 2^(e-129): an f64 exponent field of e - 129 + 1023.
    let magnitude = f64::from_bits(((exponent + 1023 - 129) << 52) | (fraction << 29));
    if negative { -magnitude } else { magnitude }
}

/// `N` bytes at `offset`, or `None` past the end.
pub(super) fn array_at<const N: usize>(bytes: &[u8], offset: usize) -> Option<[u8; N]> {
    bytes.get(offset..)?.first_chunk::<N>().copied()
}

/// Text as C3D stores it: one byte per character (read as Latin-1), padded with spaces.
pub(super) fn padded_text(bytes: &[u8]) -> String {
    let text: String = bytes.iter().map(|&byte| char::from(byte)).collect();
    text.trim_end_matches([' ', '\0']).to_owned()
}

/// The words of the header block that locate and describe the 3D data.
pub(super) struct Header {
    pub(super) parameter_block: usize,
    pub(super) points: u16,
    pub(super) analog_values_per_frame: u16,
    pub(super) first_frame: u16,
    pub(super) last_frame: u16,
    pub(super) scale: f64,
    pub(super) data_block: u16,
    pub(super) analog_samples_per_frame: u16,
    pub(super) rate: f64,
    /// Where the parameter section begins, and how long it says it is.
    pub(super) parameter_start: usize,
    pub(super) parameter_blocks: usize,
}

/// Bytes of the header that the reader uses: words 1 to 12.
pub(super) const HEADER_BYTES_USED: usize = 24;

/// Checks a C3D file's first two bytes, its parameter block and check byte, and returns the
/// parameter block: a reader can refuse a file that is no C3D from its first bytes.
pub(crate) fn check_start(bytes: &[u8]) -> Result<u8, C3dError> {
    let Some([parameter_block, key]) = array_at::<2>(bytes, 0) else {
        return Err(C3dError::truncated(
            0,
            "the header",
            HEADER_BYTES_USED as u128,
            bytes.len(),
        ));
    };
    if key != C3D_KEY {
        return Err(C3dError::malformed(
            1,
            format!("the header's check byte is {key:#04x}, not 0x50"),
            "this is not a C3D file",
        ));
    }
    if parameter_block < 2 {
        return Err(C3dError::malformed(
            0,
            format!("the header says the parameter section starts at block {parameter_block}"),
            "a C3D file's parameters start at block 2 or later (block 1 is the header): the file is damaged",
        ));
    }
    Ok(parameter_block)
}

pub(super) fn read_header(bytes: &[u8]) -> Result<(Processor, Header), C3dError> {
    let parameter_block = check_start(bytes)?;
    let parameter_start = (usize::from(parameter_block) - 1) * BLOCK_BYTES;
    let Some([_, _, parameter_blocks, processor_code]) = array_at::<4>(bytes, parameter_start)
    else {
        return Err(C3dError::truncated(
            0,
            format!(
                "the parameter section's first word (block {parameter_block}, says the header)"
            ),
            parameter_start as u128 + 4,
            bytes.len(),
        ));
    };
    let Some(processor) = Processor::from_code(processor_code) else {
        return Err(C3dError::malformed(
            parameter_start + 3,
            format!("the processor type is {processor_code}"),
            "C3D knows 84 (Intel), 85 (DEC) and 86 (SGI/MIPS): the file is damaged or not C3D",
        ));
    };
    // Indexed from 0: `word(1)` is the guide's word 2.
    let word = |index: usize| array_at::<2>(bytes, 2 * index).map_or(0, |w| processor.word(w));
    let float =
        |index: usize| array_at::<4>(bytes, 2 * index).map_or(f64::NAN, |w| processor.float(w));
    let header = Header {
        parameter_block: usize::from(parameter_block),
        points: word(1),
        analog_values_per_frame: word(2),
        first_frame: word(3),
        last_frame: word(4),
        scale: float(6),
        data_block: word(8),
        analog_samples_per_frame: word(9),
        rate: float(10),
        parameter_start,
        parameter_blocks: usize::from(parameter_blocks),
    };
    Ok((processor, header))
}
