//! The C3D reader's tests: the real files against their independent references, and
//! synthetic files for what the real ones cannot show.

use super::header::{HEADER_BYTES_USED, vax_float};
use super::*;
use synthetic::{Synthetic, Written, long_word, text};
mod synthetic;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The sample files of c3d.org (tests/data/c3d/README.md says what each exercises).
const REAL_FILES: [&str; 8] = [
    "pc_int.c3d",
    "pc_real.c3d",
    "dec_real.c3d",
    "sgi_int.c3d",
    "evart.c3d",
    "codamotion_gaitwands_19970212.c3d",
    "Capture0002.c3d",
    "basketball.c3d",
];

/// Where this reader and the reference part ways because the reference breaks the
/// guide: points that ezc3d reads as (0, 0, 0) but whose fourth word is 65535.0, the
/// 16-bit word -1 that marks a gap (tests/data/c3d/README.md).
const GAPS_THE_REFERENCE_READS_AS_POINTS: [(&str, usize); 1] = [("Capture0002.c3d", 818)];

/// The folder of the samples and their references: the project's shared data beside the
/// repository (never copied into it). `None`, said in one line, where it is absent (a
/// user's own clone): the test then checks nothing.
fn samples() -> Option<PathBuf> {
    let shared = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    if !shared.is_dir() {
        eprintln!(
            "../shared/data is absent (a clone without the project's shared data): not checked"
        );
        return None;
    }
    Some(shared.join("c3d"))
}

fn real_file(samples: &Path, name: &str) -> Vec<u8> {
    let path = samples.join(name);
    std::fs::read(&path).unwrap_or_else(|error| panic!("{}: {error}", path.display()))
}

fn read(bytes: &[u8]) -> Recording {
    read_c3d(bytes, &Limits::default()).unwrap_or_else(|error| panic!("{error}"))
}

fn reference_summary(samples: &Path, name: &str) -> serde_json::Value {
    let path = samples.join("reference").join(name).with_extension("json");
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|error| panic!("{}: {error}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|error| panic!("{}: {error}", path.display()))
}

/// The reference's rows: frame number, label, and the point (`None`: invalid).
fn reference_points(samples: &Path, name: &str) -> Vec<(u64, String, Option<[f64; 3]>)> {
    let path = samples.join("reference").join(name).with_extension("csv");
    let mut rows =
        csv::Reader::from_path(&path).unwrap_or_else(|error| panic!("{}: {error}", path.display()));
    rows.records()
        .map(|row| {
            let row = row.unwrap_or_else(|error| panic!("{}: {error}", path.display()));
            let number = |index: usize| row[index].parse::<f64>().ok();
            let point = match (number(2), number(3), number(4)) {
                (Some(x), Some(y), Some(z)) => Some([x, y, z]),
                _ => None,
            };
            (row[0].parse().unwrap_or(u64::MAX), row[1].to_owned(), point)
        })
        .collect()
}

#[test]
fn real_files_match_the_reference_summaries() {
    let Some(samples) = samples() else { return };
    for name in REAL_FILES {
        let recording = read(&real_file(&samples, name));
        let reference = reference_summary(&samples, name);
        assert_eq!(
            recording.frames() as u64,
            reference["frames"].as_u64().unwrap_or(0),
            "{name}: frames"
        );
        assert_eq!(
            recording.first_frame,
            reference["first_frame"].as_u64().unwrap_or(0),
            "{name}: first frame"
        );
        let rate = reference["rate_hz"].as_f64().unwrap_or(f64::NAN);
        assert!(
            (recording.rate_hz - rate).abs() <= 1e-9 * rate,
            "{name}: rate {} vs {rate}",
            recording.rate_hz
        );
        let labels: Vec<&str> = reference["labels"]
            .as_array()
            .map(|labels| labels.iter().filter_map(|label| label.as_str()).collect())
            .unwrap_or_default();
        assert_eq!(recording.labels, labels, "{name}: labels");
        let units = reference["units"]
            .as_str()
            .map_or(NO_UNITS.to_owned(), |units| format!("units {units}"));
        assert!(
            recording.format.ends_with(&units),
            "{name}: {}",
            recording.format
        );
    }
}

#[test]
fn real_points_match_the_reference_points() {
    let Some(samples) = samples() else { return };
    for name in REAL_FILES {
        let recording = read(&real_file(&samples, name));
        let scale = reference_summary(&samples, name)["point_scale"]
            .as_f64()
            .unwrap_or(f64::NAN);
        let tolerance = if scale > 0.0 { scale / 2.0 } else { 1e-4 };
        let rows = reference_points(&samples, name);
        assert_eq!(rows.len(), recording.points.len(), "{name}: points");
        let mut gaps_read_as_points = 0;
        for (index, ((frame, label, expected), actual)) in
            rows.iter().zip(&recording.points).enumerate()
        {
            let (frame_index, marker) = (
                index / recording.labels.len(),
                index % recording.labels.len(),
            );
            let at = format!("{name}: frame {frame}, {label}");
            assert_eq!(
                *frame,
                recording.first_frame + frame_index as u64,
                "{at}: frame number"
            );
            assert_eq!(*label, recording.labels[marker], "{at}: label");
            match expected {
                Some([0.0, 0.0, 0.0]) if actual[0].is_nan() => gaps_read_as_points += 1,
                Some(expected) => {
                    for axis in 0..3 {
                        let error = (actual[axis] - expected[axis]).abs();
                        assert!(error <= tolerance, "{at}: {actual:?} vs {expected:?}");
                    }
                }
                None => assert!(
                    actual.iter().all(|c| c.is_nan()),
                    "{at}: {actual:?}, invalid in the reference"
                ),
            }
        }
        let known = GAPS_THE_REFERENCE_READS_AS_POINTS
            .iter()
            .find(|(file, _)| *file == name);
        assert_eq!(
            gaps_read_as_points,
            known.map_or(0, |(_, count)| *count),
            "{name}: gaps"
        );
    }
}

#[test]
fn one_trial_in_four_formats_agrees_to_the_integer_scale() {
    let Some(samples) = samples() else { return };
    let trial = ["pc_int.c3d", "pc_real.c3d", "dec_real.c3d", "sgi_int.c3d"]
        .map(|name| read(&real_file(&samples, name)));
    let Storage::Integer { scale } = point_storage_of(&real_file(&samples, "pc_int.c3d")) else {
        panic!("pc_int.c3d has integer storage");
    };
    let [pc_int, pc_real, dec_real, sgi_int] = &trial;
    // Same storage, other byte order: the same recording, to the bit.
    assert_same_apart_from_format(pc_int, sgi_int);
    assert_same_apart_from_format(pc_real, dec_real);
    // Integers and floats: within a step of the integer grid (the integer file is not
    // always the float one rounded: 574.7357 mm is 2044 steps there, 2043 here).
    assert_eq!(pc_int.labels, pc_real.labels);
    assert_eq!(pc_int.points.len(), pc_real.points.len());
    for (integer, float) in pc_int.points.iter().zip(&pc_real.points) {
        assert_eq!(integer[0].is_nan(), float[0].is_nan());
        for axis in 0..3 {
            if float[axis].is_finite() {
                assert!(
                    (integer[axis] - float[axis]).abs() <= scale * (1.0 + 1e-9),
                    "{integer:?} vs {float:?}"
                );
            }
        }
    }
}

/// `Recording`'s `==` is IEEE's, and NaN (an invalid point) is equal to nothing.
fn assert_same_apart_from_format(a: &Recording, b: &Recording) {
    let bits = |recording: &Recording| -> Vec<[u64; 3]> {
        recording
            .points
            .iter()
            .map(|point| point.map(f64::to_bits))
            .collect()
    };
    let facts = |r: &Recording| {
        (
            r.rate_hz,
            r.first_frame,
            r.labels.clone(),
            r.format.rsplit(", ").next().map(str::to_owned),
        )
    };
    assert_eq!(facts(a), facts(b));
    assert!(
        bits(a) == bits(b),
        "{} and {} differ in their points",
        a.format,
        b.format
    );
}

fn point_storage_of(bytes: &[u8]) -> Storage {
    let (processor, header) = read_header(bytes).unwrap_or_else(|error| panic!("{error}"));
    point_storage(&header, &Parameters::parse(bytes, &header, processor))
        .unwrap_or_else(|error| panic!("{error}"))
}

fn assert_points_as_written(synthetic: &Synthetic, recording: &Recording, mm_per_unit: f64) {
    assert_eq!(recording.frames(), synthetic.frames);
    assert_eq!(recording.labels.len(), synthetic.markers);
    for frame in 0..synthetic.frames {
        for marker in 0..synthetic.markers {
            let expected = synthetic.expected(frame, marker).map(|c| c * mm_per_unit);
            let actual = recording.points[frame * synthetic.markers + marker];
            // Bit-exact in mm; a unit factor may round differently by an ulp.
            let same = (0..3).all(|axis| {
                (expected[axis] - actual[axis]).abs() <= 1e-12 * expected[axis].abs()
                    || (expected[axis].is_nan() && actual[axis].is_nan())
            });
            assert!(
                same,
                "frame {frame}, marker {marker}: {actual:?}, written {expected:?}"
            );
        }
    }
}

#[test]
fn every_processor_and_storage_reads_what_was_written() {
    for processor in [Processor::Intel, Processor::Dec, Processor::Mips] {
        for scale in [0.1, -0.1] {
            let mut synthetic = Synthetic::new(processor, scale, 30, 5);
            synthetic.analog_channels = 3;
            synthetic.analog_samples_per_frame = 4;
            let recording = read(&synthetic.write());
            let storage = if scale > 0.0 {
                "integer"
            } else {
                "floating-point"
            };
            assert_eq!(
                recording.format,
                format!(
                    "C3D, {}, {storage} storage, {NO_UNITS}",
                    processor.description()
                )
            );
            assert_eq!((recording.rate_hz, recording.first_frame), (100.0, 1));
            assert_eq!(recording.labels, ["M0", "M1", "M2", "M3", "M4"]);
            assert_points_as_written(&synthetic, &recording, 1.0);
        }
    }
}

#[test]
fn vax_floats_are_a_quarter_of_their_ieee_reading_with_the_halves_swapped() {
    // 1.0 in VAX F: exponent 129, fraction 0: words 0x4080, 0x0000.
    assert_eq!(vax_float([0x80, 0x40, 0, 0]), 1.0);
    assert_eq!(vax_float([0x80, 0xC0, 0, 0]), -1.0);
    assert_eq!(vax_float([0, 0, 0, 0]), 0.0);
    assert!(vax_float([0, 0x80, 0, 0]).is_nan(), "reserved operand");
    // The largest VAX float, 1.7e38, beyond what IEEE f32 / 4 could give.
    assert_eq!(
        vax_float([0xFF, 0x7F, 0xFF, 0xFF]),
        f64::from(f32::MAX) / 2.0
    );
}

#[test]
fn more_than_255_points_take_their_labels_from_labels2_and_on() {
    let synthetic = Synthetic::new(Processor::Intel, -1.0, 2, 600);
    let recording = read(&synthetic.write());
    let expected: Vec<String> = (0..600).map(|marker| format!("M{marker}")).collect();
    assert_eq!(recording.labels, expected);
    assert_points_as_written(&synthetic, &recording, 1.0);
}

#[test]
fn missing_and_blank_labels_get_generated_names() {
    let mut synthetic = Synthetic::new(Processor::Intel, 0.5, 3, 4);
    synthetic.labels = Some(vec!["HEAD  ".into(), " ".into(), "TOE".into()]);
    assert_eq!(
        read(&synthetic.write()).labels,
        ["HEAD", "point_2", "TOE", "point_4"]
    );
    synthetic.labels = None;
    assert_eq!(
        read(&synthetic.write()).labels,
        ["point_1", "point_2", "point_3", "point_4"]
    );
}

#[test]
fn repeated_labels_are_made_unique_with_a_warning() {
    let mut synthetic = Synthetic::new(Processor::Intel, -1.0, 2, 5);
    synthetic.labels = Some(
        ["M1", "M1", "M3", "M1 (2)", "M1"]
            .map(String::from)
            .to_vec(),
    );
    let recording = read(&synthetic.write());
    assert_eq!(
        recording.labels,
        ["M1", "M1 (3)", "M3", "M1 (2)", "M1 (4)"],
        "the file's own 'M1 (2)' keeps its name"
    );
    assert_eq!(
        recording.warnings,
        ["POINT:LABELS names 2 point(s) like an earlier one: they are read as 'M1 (3)', 'M1 (4)'"]
    );
    assert_points_as_written(&synthetic, &recording, 1.0);
    synthetic.labels = Some(["A", "B", "C", "D", "E"].map(String::from).to_vec());
    assert!(read(&synthetic.write()).warnings.is_empty());
}

const LONG_TAKE: usize = 70_000;

fn assert_long_take(synthetic: &Synthetic, first_frame: u64) {
    let recording = read(&synthetic.write());
    assert_eq!(recording.first_frame, first_frame);
    assert_points_as_written(synthetic, &recording, 1.0);
}

#[test]
fn trial_fields_carry_a_take_longer_than_65535_frames() {
    let mut synthetic = Synthetic::new(Processor::Intel, -0.1, LONG_TAKE, 2)
        .with("TRIAL", "ACTUAL_START_FIELD", long_word(7))
        .with(
            "TRIAL",
            "ACTUAL_END_FIELD",
            long_word(7 + LONG_TAKE as u32 - 1),
        );
    synthetic.first_frame = 7;
    assert_long_take(&synthetic, 7);
}

#[test]
fn a_float_point_frames_carries_a_long_take() {
    let synthetic = Synthetic::new(Processor::Mips, -0.1, LONG_TAKE, 2).with(
        "POINT",
        "FRAMES",
        Written::Floats(vec![LONG_TAKE as f32]),
    );
    assert_long_take(&synthetic, 1);
}

#[test]
fn long_frames_carries_a_long_take() {
    let synthetic = Synthetic::new(Processor::Dec, 0.1, LONG_TAKE, 2).with(
        "POINT",
        "LONG_FRAMES",
        Written::Floats(vec![LONG_TAKE as f32]),
    );
    assert_long_take(&synthetic, 1);
}

#[test]
fn a_header_at_its_65535_ceiling_alone_means_every_frame_in_the_file() {
    assert_long_take(&Synthetic::new(Processor::Intel, 0.1, LONG_TAKE, 2), 1);
}

#[test]
fn metres_and_centimetres_are_converted_to_millimetres() {
    for (units, mm_per_unit, scale) in [("m", 1000.0, -0.001), ("cm", 10.0, 0.01), ("MM", 1.0, 0.1)]
    {
        let synthetic =
            Synthetic::new(Processor::Intel, scale, 10, 3).with("POINT", "UNITS", text(units));
        let recording = read(&synthetic.write());
        assert!(recording.format.ends_with(&format!("units {units}")));
        assert_points_as_written(&synthetic, &recording, mm_per_unit);
    }
}

#[test]
fn units_that_are_no_length_are_refused_naming_the_parameter() {
    let synthetic =
        Synthetic::new(Processor::Intel, 0.1, 10, 3).with("POINT", "UNITS", text("pixels"));
    let message = read_c3d(&synthetic.write(), &Limits::default())
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(
        message.contains("parameter POINT:UNITS") && message.contains("\"pixels\""),
        "{message}"
    );
}

#[test]
fn analog_samples_follow_the_file_length_where_header_and_parameters_disagree() {
    // Like evart.c3d: 1000 Hz analog at 60 Hz, 17 samples a frame stored.
    let mut synthetic = Synthetic::new(Processor::Dec, 0.1, 243, 4)
        .with("ANALOG", "RATE", Written::Floats(vec![1000.0]))
        .with("POINT", "RATE", Written::Floats(vec![60.0]));
    synthetic.analog_channels = 6;
    synthetic.analog_samples_per_frame = 17;
    // The header's samples per frame says 16; its total (word 3) then says 6 x 16 too.
    // Only the rates, rounded up, match what is stored.
    synthetic.header_analog_samples = Some(16);
    assert_points_as_written(&synthetic, &read(&synthetic.write()), 1.0);
    // A header that says nothing about analog data: the parameters' rates decide.
    synthetic.header_analog_samples = Some(0);
    assert_points_as_written(&synthetic, &read(&synthetic.write()), 1.0);
}

/// The byte where the fourth word of a point in frame 0 starts, in a float file.
fn float_residual_offset(file: &[u8], marker: usize) -> usize {
    (usize::from(u16::from_le_bytes([file[16], file[17]])) - 1) * BLOCK_BYTES + 16 * marker + 12
}

#[test]
fn residual_words_say_which_points_are_invalid() {
    let synthetic = Synthetic::new(Processor::Intel, -0.1, 1, 6);
    let mut file = synthetic.write();
    for (marker, residual) in [
        (1, 65535.0f32),
        (2, 32768.0),
        (3, -0.5),
        (4, 32767.0),
        (5, 1e9),
    ] {
        let at = float_residual_offset(&file, marker);
        file[at..at + 4].copy_from_slice(&residual.to_le_bytes());
    }
    let start = float_residual_offset(&file, 0) - 12;
    file[start..start + 16].fill(0); // an all-zero point with residual 0: valid, as in ezc3d
    let points = read(&file).points;
    let valid: Vec<bool> = points.iter().map(|p| !p[0].is_nan()).collect();
    assert_eq!(valid, [true, false, false, false, true, true]);
    assert_eq!(points[0], [0.0; 3]);
}

#[test]
fn groups_may_come_after_their_parameters() {
    let mut synthetic = Synthetic::new(Processor::Mips, 0.1, 5, 3);
    synthetic.groups_after_parameters = true;
    let recording = read(&synthetic.write());
    assert_eq!(recording.labels, ["M0", "M1", "M2"]);
    assert_points_as_written(&synthetic, &recording, 1.0);
}

#[test]
fn locked_records_unknown_groups_and_unknown_types_are_skipped() {
    // The writer locks every POINT parameter; VENDOR's types are unknown or unused.
    let synthetic = Synthetic::new(Processor::Intel, 0.1, 5, 2)
        .with("VENDOR", "BLOB", Written::UnknownType)
        .with("FORCE_PLATFORM", "CHANNEL", Written::Words(vec![1, 2, 3]))
        .with("VENDOR", "NAME", text("x"));
    assert_points_as_written(&synthetic, &read(&synthetic.write()), 1.0);
}

fn error_of(file: &[u8], limits: &Limits) -> C3dError {
    match read_c3d(file, limits) {
        Ok(recording) => panic!("read {} frames of a damaged file", recording.frames()),
        Err(error) => error,
    }
}

#[test]
fn damaged_files_are_refused_saying_where_and_why() {
    let file = Synthetic::new(Processor::Intel, 0.1, 5, 2).write();
    let damaged = |at: usize, value: u8| {
        let mut copy = file.clone();
        copy[at] = value;
        error_of(&copy, &Limits::default()).to_string()
    };
    assert_eq!(
        damaged(0, 0),
        "byte 0: the header says the parameter section starts at block 0; a C3D file's parameters \
         start at block 2 or later (block 1 is the header): the file is damaged"
    );
    assert!(damaged(1, 0x51).starts_with("byte 1: the header's check byte is 0x51"));
    assert!(damaged(BLOCK_BYTES + 3, 99).starts_with("byte 515: the processor type is 99"));
    assert!(damaged(0, 200).contains("would end at byte 101892, but the file ends at byte"));
    let message = error_of(&file[..file.len() - BLOCK_BYTES], &Limits::default()).to_string();
    assert!(
        message.contains("the 3D data section (5 frames of 2 points"),
        "{message}"
    );
}

#[test]
fn a_billion_frames_in_a_small_file_are_refused_before_allocating() {
    let file = Synthetic::new(Processor::Intel, -0.1, 10, 20)
        .with("TRIAL", "ACTUAL_START_FIELD", long_word(1))
        .with("TRIAL", "ACTUAL_END_FIELD", long_word(1_000_000_000))
        .write();
    let error = error_of(&file, &Limits::default());
    assert!(
        matches!(
            error,
            C3dError::OverLimit {
                requested: 1_000_000_000,
                ..
            }
        ),
        "{error}"
    );
    let unlimited = Limits {
        max_points: usize::MAX,
        max_frames: u64::MAX,
        max_total_points: u64::MAX,
        ..Limits::default()
    };
    let error = error_of(&file, &unlimited);
    assert!(
        matches!(
            error,
            C3dError::Truncated {
                needed: 320_000_001_024,
                ..
            }
        ),
        "{error}"
    );
    let few_points = Limits {
        max_points: 19,
        ..Limits::default()
    };
    let twenty_points = Synthetic::new(Processor::Intel, -0.1, 10, 20).write();
    assert!(matches!(
        error_of(&twenty_points, &few_points),
        C3dError::OverLimit {
            field: "max_points",
            ..
        }
    ));
}

/// The lengths at which evart.c3d's data would end in the last block if it stored its
/// parameters' 16 analog samples a frame rather than its header's 17: 4608 bytes before
/// the data, 243 frames of 22 points (176 bytes) and 28 x 16 samples (896 bytes).
const EVART_16_SAMPLES: std::ops::Range<usize> = 265_104..265_104 + BLOCK_BYTES;

#[test]
fn truncated_real_files_never_panic_and_are_refused() {
    let Some(samples) = samples() else { return };
    for name in REAL_FILES {
        let file = real_file(&samples, name);
        let lengths = (0..2 * BLOCK_BYTES + 100).chain((2 * BLOCK_BYTES..file.len()).step_by(97));
        for length in lengths {
            let outcome = read_c3d(&file[..length], &Limits::default());
            // Every sample file's data end in its last block, so a shorter file lacks
            // frames. Except where the cut happens to end another layout's data.
            let other_layout_fits = name == "evart.c3d" && EVART_16_SAMPLES.contains(&length);
            if length + BLOCK_BYTES <= file.len() && !other_layout_fits {
                assert!(outcome.is_err(), "{name} cut to {length} bytes was read");
            }
        }
    }
}

#[test]
fn mutated_real_files_never_panic() {
    let Some(samples) = samples() else { return };
    let files = REAL_FILES.map(|name| real_file(&samples, name));
    let mut state = 0x2545_F491_4F6C_DD1D_u64;
    let mut random = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let (mut read_ok, mut refused) = (0, 0);
    for round in 0..4000 {
        let mut file = files[round % files.len()].clone();
        // Most changes land where the counts and offsets are: the header's words, the
        // parameter section (first records, which are POINT's, most often).
        let parameters = (usize::from(file[0]) - 1) * BLOCK_BYTES;
        let (from, to) = match round % 4 {
            0 => (0, file.len()),
            1 => (0, HEADER_BYTES_USED),
            2 => (parameters, parameters + 256),
            _ => (parameters, file.len().min(13 * BLOCK_BYTES)),
        };
        for _ in 0..1 + random() % 8 {
            let at = from + (random() % (to - from) as u64) as usize;
            file[at] = match random() % 3 {
                0 => file[at] ^ (1 << (random() % 8)),
                1 => [0x00, 0x01, 0x7f, 0x80, 0xff][(random() % 5) as usize],
                _ => random() as u8,
            };
        }
        match read_c3d(&file, &Limits::default()) {
            Ok(recording) => {
                assert_eq!(
                    recording.points.len(),
                    recording.frames() * recording.labels.len()
                );
                read_ok += 1;
            }
            Err(error) => {
                assert!(!error.to_string().is_empty());
                refused += 1;
            }
        }
    }
    println!("mutated files: {read_ok} read, {refused} refused");
    assert!(
        read_ok > 0 && refused > 0,
        "{read_ok} read, {refused} refused"
    );
}

#[test]
fn a_long_float_take_reads_at_memory_speed() {
    const FRAMES: usize = 144_000;
    let file = Synthetic::new(Processor::Intel, -0.1, FRAMES, 20)
        .with("TRIAL", "ACTUAL_START_FIELD", long_word(1))
        .with("TRIAL", "ACTUAL_END_FIELD", long_word(FRAMES as u32))
        .write();
    let started = Instant::now();
    let recording = read(&file);
    let elapsed = started.elapsed();
    assert_eq!(recording.frames(), FRAMES);
    println!(
        "read {FRAMES} frames of 20 float points ({:.1} MB) in {:.1} ms",
        file.len() as f64 / 1e6,
        elapsed.as_secs_f64() * 1e3
    );
    // Generous: it takes tens of milliseconds; this catches a reader gone quadratic.
    assert!(elapsed < Duration::from_secs(2), "{elapsed:?}");
}
