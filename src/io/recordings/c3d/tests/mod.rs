//! The C3D reader's tests: the real files against their independent references, and
//! synthetic files for what the real ones cannot show.

use super::header::{HEADER_BYTES_USED, vax_float};
use super::*;
use synthetic::{Synthetic, Written, long_word, text};
mod real_files;
mod synthetic;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn read(bytes: &[u8]) -> Recording {
    read_c3d(bytes, &Limits::default()).unwrap_or_else(|error| panic!("{error}"))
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
