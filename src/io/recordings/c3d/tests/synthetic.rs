//! A C3D writer for the reader's tests: the files the real samples cannot show.

use super::*;

/// A parameter's value, as the test writer stores it.
#[derive(Clone)]
pub(super) enum Written {
    Text(Vec<String>),
    Words(Vec<i16>),
    Floats(Vec<f32>),
    /// A record of type 3, which no C3D reader knows.
    UnknownType,
}

pub(super) fn text(value: &str) -> Written {
    Written::Text(vec![value.to_owned()])
}

/// A 32-bit number as two 16-bit words, low word first.
pub(super) fn long_word(value: u32) -> Written {
    Written::Words(vec![
        (value & 0xffff) as u16 as i16,
        (value >> 16) as u16 as i16,
    ])
}

/// A C3D file for the tests to read: what the real files cannot show (long takes, many
/// labels, other units, every processor with every storage).
pub(super) struct Synthetic {
    pub(super) processor: Processor,
    /// > 0: integer storage with this scale; < 0: float storage.
    pub(super) scale: f32,
    pub(super) rate: f32,
    pub(super) first_frame: u16,
    pub(super) frames: usize,
    pub(super) markers: usize,
    /// `None` for no POINT:LABELS; fewer than `markers` leaves the rest unnamed.
    pub(super) labels: Option<Vec<String>>,
    pub(super) analog_channels: u16,
    pub(super) analog_samples_per_frame: u16,
    /// The header's analog samples per frame where it should disagree with the data.
    pub(super) header_analog_samples: Option<u16>,
    /// Replace or add to the parameters the writer writes (group, name, value).
    pub(super) parameters: Vec<(&'static str, &'static str, Written)>,
    /// Write the group records last; the guide lets them come anywhere.
    pub(super) groups_after_parameters: bool,
}

impl Synthetic {
    pub(super) fn new(processor: Processor, scale: f32, frames: usize, markers: usize) -> Self {
        Self {
            processor,
            scale,
            rate: 100.0,
            first_frame: 1,
            frames,
            markers,
            labels: Some((0..markers).map(|marker| format!("M{marker}")).collect()),
            analog_channels: 0,
            analog_samples_per_frame: 0,
            header_analog_samples: None,
            parameters: Vec::new(),
            groups_after_parameters: false,
        }
    }

    pub(super) fn with(mut self, group: &'static str, name: &'static str, value: Written) -> Self {
        self.parameters.push((group, name, value));
        self
    }

    /// The point the writer stores; every seventh is invalid.
    pub(super) fn point(frame: usize, marker: usize) -> Option<[f32; 3]> {
        let t = frame as f32 * 0.25;
        (!(frame + 3 * marker).is_multiple_of(7))
            .then(|| [100.0 * marker as f32 + t, -50.0 + t, 1000.0 - 0.5 * t])
    }

    /// What the reader should return for it, in the file's units.
    pub(super) fn expected(&self, frame: usize, marker: usize) -> [f64; 3] {
        match Self::point(frame, marker) {
            None => [f64::NAN; 3],
            Some(xyz) if self.scale > 0.0 => {
                xyz.map(|c| f64::from((c / self.scale).round() as i16) * f64::from(self.scale))
            }
            Some(xyz) => xyz.map(f64::from),
        }
    }

    pub(super) fn word(&self, value: u16) -> [u8; 2] {
        match self.processor {
            Processor::Intel | Processor::Dec => value.to_le_bytes(),
            Processor::Mips => value.to_be_bytes(),
        }
    }

    pub(super) fn float(&self, value: f32) -> [u8; 4] {
        match self.processor {
            Processor::Intel => value.to_le_bytes(),
            Processor::Mips => value.to_be_bytes(),
            Processor::Dec if value == 0.0 => [0; 4],
            Processor::Dec => {
                let bits = (value * 4.0).to_bits();
                let [a, b] = ((bits >> 16) as u16).to_le_bytes();
                let [c, d] = (bits as u16).to_le_bytes();
                [a, b, c, d]
            }
        }
    }

    pub(super) fn parameter_body(&self, value: &Written) -> Vec<u8> {
        let mut body = Vec::new();
        match value {
            Written::Text(texts) => {
                let width = texts.iter().map(String::len).max().unwrap_or(0).max(1);
                let dims = if texts.len() == 1 {
                    vec![width as u8]
                } else {
                    vec![width as u8, texts.len() as u8]
                };
                body.extend([(-1i8) as u8, dims.len() as u8]);
                body.extend(dims);
                for text in texts {
                    body.extend(format!("{text:width$}").bytes());
                }
            }
            Written::Words(words) => {
                body.extend([2, u8::from(words.len() != 1)]);
                if words.len() != 1 {
                    body.push(words.len() as u8);
                }
                for &word in words {
                    body.extend(self.word(word as u16));
                }
            }
            Written::Floats(floats) => {
                body.extend([4, u8::from(floats.len() != 1)]);
                if floats.len() != 1 {
                    body.push(floats.len() as u8);
                }
                for &float in floats {
                    body.extend(self.float(float));
                }
            }
            Written::UnknownType => body.extend([3, 1, 2, 0xAB, 0xCD, 0xEF, 0x01, 0x23, 0x45]),
        }
        body.push(0); // no description
        body
    }

    pub(super) fn all_parameters(&self, data_block: u16) -> Vec<(&'static str, String, Written)> {
        let frames_word = self.frames.min(usize::from(u16::MAX)) as u16 as i16;
        let mut all: Vec<(&'static str, String, Written)> = vec![
            (
                "POINT",
                "USED".into(),
                Written::Words(vec![self.markers as u16 as i16]),
            ),
            ("POINT", "SCALE".into(), Written::Floats(vec![self.scale])),
            ("POINT", "RATE".into(), Written::Floats(vec![self.rate])),
            (
                "POINT",
                "DATA_START".into(),
                Written::Words(vec![data_block as i16]),
            ),
            ("POINT", "FRAMES".into(), Written::Words(vec![frames_word])),
            (
                "ANALOG",
                "USED".into(),
                Written::Words(vec![self.analog_channels as i16]),
            ),
            (
                "ANALOG",
                "RATE".into(),
                Written::Floats(vec![self.rate * f32::from(self.analog_samples_per_frame)]),
            ),
        ];
        for (part, labels) in self
            .labels
            .iter()
            .flat_map(|labels| labels.chunks(255))
            .enumerate()
        {
            let name = if part == 0 {
                "LABELS".to_owned()
            } else {
                format!("LABELS{}", part + 1)
            };
            all.push(("POINT", name, Written::Text(labels.to_vec())));
        }
        for (group, name, value) in &self.parameters {
            all.retain(|(g, n, _)| !(g == group && n == name));
            all.push((group, (*name).to_owned(), value.clone()));
        }
        all
    }

    pub(super) fn parameter_section(&self, data_block: u16) -> Vec<u8> {
        let parameters = self.all_parameters(data_block);
        let mut groups: Vec<&str> = Vec::new();
        for (group, _, _) in &parameters {
            if !groups.contains(group) {
                groups.push(group);
            }
        }
        let processor_code = match self.processor {
            Processor::Intel => 84,
            Processor::Dec => 85,
            Processor::Mips => 86,
        };
        // (name, id, locked, body); the POINT parameters locked, as many writers lock them.
        let group_records = groups
            .iter()
            .enumerate()
            .map(|(index, group)| (group.to_string(), -(index as i8 + 1), false, vec![0]));
        let parameter_records = parameters.iter().map(|(group, name, value)| {
            let id = groups.iter().position(|g| g == group).unwrap_or(0) as i8 + 1;
            (
                name.clone(),
                id,
                *group == "POINT",
                self.parameter_body(value),
            )
        });
        let records: Vec<_> = if self.groups_after_parameters {
            parameter_records.chain(group_records).collect()
        } else {
            group_records.chain(parameter_records).collect()
        };
        let mut section = vec![1, C3D_KEY, 0, processor_code];
        for (index, (name, id, locked, body)) in records.iter().enumerate() {
            let length = name.len() as i8;
            let last = index + 1 == records.len();
            section.extend([(if *locked { -length } else { length }) as u8, *id as u8]);
            section.extend(name.bytes());
            section.extend(self.word(if last { 0 } else { 2 + body.len() as u16 }));
            section.extend(body);
        }
        section.resize(section.len().div_ceil(BLOCK_BYTES) * BLOCK_BYTES, 0);
        section[2] = (section.len() / BLOCK_BYTES) as u8;
        section
    }

    pub(super) fn write(&self) -> Vec<u8> {
        let parameter_blocks = self.parameter_section(0).len() / BLOCK_BYTES;
        let data_block = 2 + parameter_blocks as u16;
        let mut file = vec![0; BLOCK_BYTES];
        let analog_values = self.analog_channels * self.analog_samples_per_frame;
        let last_frame =
            (usize::from(self.first_frame) + self.frames - 1).min(usize::from(u16::MAX)) as u16;
        let samples = self
            .header_analog_samples
            .unwrap_or(self.analog_samples_per_frame);
        let words = [
            (1, self.markers as u16),
            (2, self.analog_channels * samples),
            (3, self.first_frame),
            (4, last_frame),
            (5, 10),
            (8, data_block),
            (9, samples),
        ];
        file[0] = 2;
        file[1] = C3D_KEY;
        for (index, value) in words {
            file[2 * index..2 * index + 2].copy_from_slice(&self.word(value));
        }
        file[12..16].copy_from_slice(&self.float(self.scale));
        file[20..24].copy_from_slice(&self.float(self.rate));
        file.extend(self.parameter_section(data_block));
        let integer = self.scale > 0.0;
        for frame in 0..self.frames {
            for marker in 0..self.markers {
                let point = Self::point(frame, marker);
                if integer {
                    let xyz =
                        point.map_or([0; 3], |xyz| xyz.map(|c| (c / self.scale).round() as i16));
                    for c in xyz {
                        file.extend(self.word(c as u16));
                    }
                    file.extend(self.word(if point.is_some() { 0x0305 } else { u16::MAX }));
                } else {
                    for c in point.unwrap_or([0.0; 3]) {
                        file.extend(self.float(c));
                    }
                    file.extend(self.float(if point.is_some() { 2.0 } else { -1.0 }));
                }
            }
            // Analog samples that would be read as nonsense points if not skipped.
            for _ in 0..analog_values {
                if integer {
                    file.extend(self.word(0x7abc));
                } else {
                    file.extend(self.float(-12345.0));
                }
            }
        }
        file.resize(file.len().div_ceil(BLOCK_BYTES) * BLOCK_BYTES, 0);
        file
    }
}
