//! The inputs: random bytes, token runs and mutated real files.

use super::*;

// ---------------------------------------------------------------------------------------------
// Inputs

/// Text the formats give meaning to, and numbers at the edges of what they hold.
pub(crate) const TOKENS: &[&[u8]] = &[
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
pub(crate) const VALUES: &[&[u8]] = &[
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
pub(crate) enum Edit {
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
pub(crate) fn at(index: &Index, len: usize) -> usize {
    index.index(len + 1)
}

pub(crate) fn overwrite(bytes: &mut [u8], start: usize, value: &[u8]) {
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

pub(crate) fn edit(binary: bool) -> BoxedStrategy<Edit> {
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
pub(crate) fn inputs(
    target: &'static Target,
    seeds: Arc<Vec<Vec<u8>>>,
) -> impl Strategy<Value = Vec<u8>> {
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

pub(crate) fn seed_bytes(target: &Target) -> Vec<Vec<u8>> {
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
