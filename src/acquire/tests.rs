//! The acquisition on the repository's own files: each kind of input read once and told
//! once, the options that do not apply refused, and what is noted coming before an error.

use super::*;
use crate::io::measurements::read_measurements;

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// Acquires `path` for `solve`, with the notes it made.
fn acquire(path: &Path, options: &TakeOptions) -> (Result<Acquired, AcquireError>, Vec<Note>) {
    let mut notes = Vec::new();
    let acquired = measurements_from_file(path, options, &mut |note| notes.push(note));
    (acquired, notes)
}

#[test]
fn a_measurement_file_is_read_as_it_is_and_refuses_take_options() {
    let path = repo("tests/data/aid810_wrist.csv");
    let (acquired, notes) = acquire(&path, &TakeOptions::default());
    let acquired = acquired.expect("a measurement file");
    assert_eq!(acquired.input, Input::Measurements);
    assert_eq!(acquired.recording_format, None);
    assert_eq!(
        acquired.measurements,
        read_measurements(&path).expect("reads")
    );
    assert!(notes.is_empty(), "{notes:?}");
    let options = TakeOptions {
        protocol: Some(TakeProtocol::default()),
        ..TakeOptions::default()
    };
    assert!(matches!(
        acquire(&path, &options).0,
        Err(AcquireError::TakeOptionsForMeasurementFile)
    ));
}

#[test]
fn a_recording_is_noted_as_read_before_its_take_is_refused() {
    let path = repo("tests/data/recordings/pose2sim_Balancing_for_IK.trc");
    let (acquired, notes) = acquire(&path, &TakeOptions::default());
    // A person balancing holds no still pose for the minimum time.
    match acquired {
        Err(AcquireError::Take { path: at, source }) => {
            assert_eq!(at, path);
            assert!(source.problem.contains("0 still pose(s)"), "{source}");
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(
        notes,
        [Note::Read(format!(
            "{}: TRC (PathFileType 4), units m, 100 frames of 21 markers at 60 Hz",
            path.display()
        ))]
    );
    let file = read_file(&path, &TakeOptions::default(), Purpose::Import).expect("reads");
    assert_eq!((file.input, file.detected), (Input::Recording, Format::Trc));
    let options = TakeOptions {
        units: Some(LengthUnit::Metre),
        ..TakeOptions::default()
    };
    assert!(matches!(
        file.recording(&options, &mut |_| {}),
        Err(AcquireError::ListOptionsForRecording)
    ));
}

#[test]
fn text_of_no_format_is_a_point_list_to_import_and_a_broken_measurement_file_to_solve() {
    let dir = tempfile::tempdir().expect("a folder");
    let path = dir.path().join("points.txt");
    std::fs::write(&path, "J1_P0_A,1,2,3\nJ1_P1_A,4,5,6\n").expect("written");
    let options = TakeOptions::default();
    let imported = read_file(&path, &options, Purpose::Import).expect("reads");
    assert_eq!(
        (imported.input, imported.detected),
        (Input::PointList, Format::PointList)
    );
    let mut notes = Vec::new();
    let acquired = imported
        .measurements(&options, &mut |note| notes.push(note))
        .expect("a point list");
    assert_eq!(acquired.input, Input::PointList);
    assert_eq!(acquired.measurements.joints.len(), 1);
    assert_eq!(acquired.measurements.joints[0].poses.len(), 2);
    assert!(
        matches!(&notes[..], [Note::Read(line)] if line.ends_with("2 points placed: 2 poses of 1 markers, joints 1 (2 poses)")),
        "{notes:?}"
    );
    assert!(matches!(
        acquire(&path, &options).0,
        Err(AcquireError::NeitherMeasurementsNorRecording { .. })
    ));
    // A joint log is for recordings.
    let options = TakeOptions {
        joint_log: Some(path.clone()),
        ..TakeOptions::default()
    };
    assert!(matches!(
        imported.measurements(&options, &mut |_| {}),
        Err(AcquireError::JointLogForPointList)
    ));
}

#[cfg(feature = "rosbag")]
#[test]
fn a_bag_is_told_by_the_same_read_where_it_is_imported() {
    for name in ["tf_lz4.mcap", "markers_db3", "joints_points_mcap"] {
        let path = repo(&format!("tests/data/rosbag/{name}"));
        assert!(
            matches!(
                read_file(&path, &TakeOptions::default(), Purpose::Import),
                Err(AcquireError::Bag { .. })
            ),
            "{name}"
        );
    }
    // Whatever --format says, and for solve as for import (`solve BAG` reads its topics).
    let path = repo("tests/data/rosbag/tf_lz4.mcap");
    let options = TakeOptions {
        format: Some(Format::Trc),
        ..TakeOptions::default()
    };
    for purpose in [Purpose::Import, Purpose::Solve] {
        assert!(matches!(
            read_file(&path, &options, purpose),
            Err(AcquireError::Bag { .. })
        ));
    }
}
