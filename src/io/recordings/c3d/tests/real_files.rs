//! The sample files of c3d.org against their independent references (ezc3d's readings),
//! and cut or mutated, against panics.

use super::*;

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
