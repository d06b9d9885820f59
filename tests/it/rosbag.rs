//! ROS 2 bags written by independent writers (`rosbags`, and Foxglove's `mcap` with
//! `mcap-ros2-support`; tests/data/rosbag/make_bags.py) read back: every decoded value
//! bit-equal to the JSON the script wrote with them, the summary's counts and span, and the
//! refusals (a schema that differs, a type not read, a topic not in the bag); and the
//! calibration takes (calib_*) imported and solved to the axes of the same data as a TRC with
//! a joint log, their clock reported.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
#[cfg(feature = "cli")]
use std::process::Command;

use axiscal::io::recordings::Limits;
use axiscal::io::rosbag::{
    Bag, BagError, BagTake, BagTakeOptions, Clock, Header, Measured, Message, Storage,
    TransformStamped, detect_bag,
};
use serde_json::{Value, json};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/rosbag")
        .join(name)
}

fn expected() -> Value {
    let text = std::fs::read_to_string(data("expected.json")).expect("expected.json");
    serde_json::from_str(&text).expect("expected.json parses")
}

fn bits(values: &[f64]) -> Value {
    json!(values.iter().map(|v| v.to_bits()).collect::<Vec<_>>())
}

fn header(h: &Header) -> Value {
    json!({"sec": h.sec, "nanosec": h.nanosec, "frame_id": h.frame_id})
}

fn transform(t: &TransformStamped) -> Value {
    json!({"header": header(&t.header), "child_frame_id": t.child_frame_id,
           "translation": bits(&t.translation), "rotation": bits(&t.rotation)})
}

/// A decoded message in the shape of make_bags.py's `expected`.
fn as_json(message: &Message) -> Value {
    match message {
        Message::JointState(m) => json!({"header": header(&m.header), "name": m.name,
            "position": bits(&m.position), "velocity": bits(&m.velocity),
            "effort": bits(&m.effort)}),
        Message::PointStamped(m) => json!({"header": header(&m.header), "point": bits(&m.point)}),
        Message::PoseStamped(m) => json!({"header": header(&m.header),
            "position": bits(&m.pose.position), "orientation": bits(&m.pose.orientation)}),
        Message::TransformStamped(m) => transform(m),
        Message::Transforms(all) => {
            json!({"transforms": all.iter().map(transform).collect::<Vec<_>>()})
        }
        Message::MocapMarkers(m) => json!({"header": header(&m.header),
            "frame_number": m.frame_number,
            "markers": m.markers.iter().map(|k| json!({"id_type": k.id_type,
                "marker_index": k.marker_index, "marker_name": k.marker_name,
                "translation": bits(&k.translation)})).collect::<Vec<_>>()}),
        Message::MarkerArray(all) => json!({"markers": all.iter().map(|k| json!({
            "header": header(&k.header), "ns": k.ns, "id": k.id,
            "position": bits(&k.pose.position), "orientation": bits(&k.pose.orientation)
        })).collect::<Vec<_>>()}),
    }
}

/// Per topic, the (log time, value) of each message, in order.
type ByTopic = BTreeMap<String, Vec<(u64, Value)>>;

fn decoded(path: &Path) -> ByTopic {
    let bag = Bag::open(path).unwrap_or_else(|e| panic!("{e}"));
    let mut topics = ByTopic::new();
    bag.read(None, |topic, index, log_time, message| {
        let list = topics.entry(topic.to_owned()).or_default();
        assert_eq!(
            index as usize,
            list.len(),
            "{topic}: message numbers in order"
        );
        list.push((log_time, as_json(&message)));
        Ok(())
    })
    .unwrap_or_else(|e| panic!("{e}"));
    topics
}

fn expected_by_topic(bag: &Value) -> ByTopic {
    let mut topics = ByTopic::new();
    for message in bag["messages"].as_array().unwrap() {
        if message["value"].is_null() {
            continue; // a type axiscal does not read
        }
        topics
            .entry(message["topic"].as_str().unwrap().to_owned())
            .or_default()
            .push((
                message["log_time_ns"].as_u64().unwrap(),
                message["value"].clone(),
            ));
    }
    topics
}

#[test]
fn every_bag_decodes_to_the_values_written() {
    let expected = expected();
    let bags = expected["bags"].as_object().unwrap();
    assert_eq!(bags.len(), 5);
    for (name, bag) in bags {
        let got = decoded(&data(bag["path"].as_str().unwrap()));
        let want = expected_by_topic(bag);
        assert_eq!(
            got.keys().collect::<Vec<_>>(),
            want.keys().collect::<Vec<_>>(),
            "{name}"
        );
        for (topic, messages) in &want {
            assert_eq!(&got[topic], messages, "{name} {topic}");
        }
    }
}

#[test]
fn summary_counts_types_and_span_are_the_written_ones() {
    for (name, bag) in expected()["bags"].as_object().unwrap() {
        let summary = Bag::open(&data(bag["path"].as_str().unwrap()))
            .unwrap()
            .summary()
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let storage = match bag["storage"].as_str().unwrap() {
            "mcap" => Storage::Mcap,
            _ => Storage::Sqlite3,
        };
        assert_eq!(summary.storage, storage, "{name}");
        let topics = bag["topics"].as_object().unwrap();
        assert_eq!(summary.topics.len(), topics.len(), "{name}");
        for topic in &summary.topics {
            let want = &topics[&topic.name];
            assert_eq!(topic.type_name, want["type"].as_str().unwrap(), "{name}");
            assert_eq!(topic.count, want["count"].as_u64().unwrap(), "{name}");
            assert_eq!(topic.serialization_format, "cdr");
            // Every topic of the script is at 100 Hz.
            let rate = topic.rate_hz().unwrap();
            assert!((rate - 100.0).abs() < 1e-9, "{name} {}: {rate}", topic.name);
        }
        assert_eq!(
            summary.span_ns(),
            Some((
                bag["start_ns"].as_u64().unwrap(),
                bag["end_ns"].as_u64().unwrap()
            )),
            "{name}"
        );
        let total: u64 = topics.values().map(|t| t["count"].as_u64().unwrap()).sum();
        assert_eq!(summary.messages(), total);
        let shown = summary.to_string();
        for topic in &summary.topics {
            assert!(
                shown.contains(&format!(
                    "Topic: {} | Type: {} | Count: {} | Rate: 100.000 Hz",
                    topic.name, topic.type_name, topic.count
                )),
                "{shown}"
            );
        }
    }
}

#[test]
fn a_storage_file_reads_alone_as_in_its_folder() {
    for (folder, file) in [
        (
            "joints_points_db3",
            "joints_points_db3/joints_points_db3.db3",
        ),
        (
            "joints_points_mcap",
            "joints_points_mcap/joints_points_mcap.mcap",
        ),
    ] {
        assert!(detect_bag(&data(folder)) && detect_bag(&data(file)));
        assert_eq!(decoded(&data(file)), decoded(&data(folder)), "{file}");
    }
    // Both storages of the same messages decode alike.
    assert_eq!(
        decoded(&data("joints_points_db3")),
        decoded(&data("joints_points_mcap"))
    );
    assert!(!detect_bag(&data("expected.json")));
    assert!(matches!(
        Bag::open(&data("make_bags.py")),
        Err(BagError::NotABag { .. })
    ));
}

#[test]
fn the_big_endian_topic_is_big_endian_and_the_others_little() {
    let bag = Bag::open(&data("markers_db3")).unwrap();
    let mut seen = 0;
    bag.for_each_message(|m| {
        let big = m.topic.name == "/big_endian/point";
        assert_eq!(
            &m.data[..2],
            if big { [0, 0] } else { [0, 1] },
            "{}",
            m.topic.name
        );
        seen += usize::from(big);
        Ok(())
    })
    .unwrap();
    assert_eq!(seen, 8);
}

#[test]
fn the_compressed_mcaps_hold_zstd_and_lz4_chunks() {
    // A chunk record names its compression; the uncompressed bags name none.
    let holds = |file: &str, what: &[u8]| {
        let bytes = std::fs::read(data(file)).unwrap();
        bytes.windows(what.len()).any(|w| w == what)
    };
    assert!(holds("joints_pose_zstd.mcap", b"zstd"));
    assert!(holds("tf_lz4.mcap", b"lz4"));
    assert!(!holds(
        "joints_points_mcap/joints_points_mcap.mcap",
        b"zstd"
    ));
}

#[test]
fn a_schema_that_differs_from_the_standard_is_refused() {
    let bag = Bag::open(&data("schema_differs.mcap")).unwrap();
    let error = bag.read(None, |_, _, _, _| Ok(())).unwrap_err().to_string();
    assert!(
        error.contains("topic /mocap/m1")
            && error.contains("geometry_msgs/msg/PointStamped")
            && error.contains("`geometry_msgs/Point32 point`")
            && error.contains("`geometry_msgs/Point point`"),
        "{error}"
    );
}

#[test]
fn a_type_not_read_and_a_topic_not_in_the_bag_are_named() {
    let bag = Bag::open(&data("joints_pose_zstd.mcap")).unwrap();
    let error = bag
        .read(Some(&["/chatter"]), |_, _, _, _| Ok(()))
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("/chatter is of type std_msgs/msg/String")
            && error.contains("sensor_msgs/msg/JointState, geometry_msgs/msg/PointStamped"),
        "{error}"
    );
    let error = bag
        .read(Some(&["/joint_state"]), |_, _, _, _| Ok(()))
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("no topic /joint_state in the bag; it has /joint_states, /vrpn_mocap/flange/pose, /chatter"),
        "{error}"
    );
    // Only the named topic is decoded.
    let mut topics = Vec::new();
    bag.read(Some(&["/vrpn_mocap/flange/pose"]), |topic, _, _, _| {
        topics.push(topic.to_owned());
        Ok(())
    })
    .unwrap();
    assert_eq!(topics, vec!["/vrpn_mocap/flange/pose"; 10]);
}

#[test]
fn a_truncated_bag_is_an_error_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    for file in ["tf_lz4.mcap", "markers_db3/markers_db3.db3"] {
        let bytes = std::fs::read(data(file)).unwrap();
        let cut = dir.path().join(Path::new(file).file_name().unwrap());
        std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
        let error = Bag::open(&cut)
            .and_then(|bag| bag.read(None, |_, _, _, _| Ok(())))
            .unwrap_err()
            .to_string();
        assert!(error.contains(&cut.display().to_string()), "{error}");
    }
}

#[cfg(feature = "cli")]
#[test]
fn import_list_prints_the_summary() {
    let axiscal = env!("CARGO_BIN_EXE_axiscal");
    let out = Command::new(axiscal)
        .args(["import", "--list"])
        .arg(data("markers_db3"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for line in [
        "Storage id:        sqlite3",
        "Messages:          24",
        "Duration:          0.072000000s",
        "Start:             2023-11-14 22:13:20.000 UTC (1700000000.000000000)",
        "Topic information: Topic: /markers | Type: mocap4r2_msgs/msg/Markers | Count: 8 | Rate: 100.000 Hz",
    ] {
        assert!(stdout.contains(line), "{line}\n{stdout}");
    }
    let out = Command::new(axiscal)
        .args(["import", "--list"])
        .arg(data("expected.json"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("this is none"));
    // A bag imported without saying which topics hold the measurements: said, nothing written.
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("m.csv");
    let out = Command::new(axiscal)
        .arg("import")
        .arg(data("tf_lz4.mcap"))
        .arg("-o")
        .arg(&csv)
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("say which topics hold the measurements"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!csv.exists());
}

/// Where the content of the first chunk record of an MCAP file begins.
fn first_chunk(bytes: &[u8]) -> usize {
    let mut at = 8;
    loop {
        let length = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap()) as usize;
        if bytes[at] == 0x06 {
            return at + 9;
        }
        at += 9 + length;
    }
}

/// `file` with `change` applied to its bytes and the first chunk's content offset, written
/// to `dir`, and the error reading it gives.
fn read_changed(dir: &Path, file: &str, change: impl Fn(&mut [u8], usize)) -> String {
    let mut bytes = std::fs::read(data(file)).unwrap();
    let chunk = first_chunk(&bytes);
    change(&mut bytes, chunk);
    let changed = dir.join(file);
    std::fs::write(&changed, &bytes).unwrap();
    Bag::open(&changed)
        .and_then(|bag| bag.read(None, |_, _, _, _| Ok(())))
        .unwrap_err()
        .to_string()
}

#[test]
fn a_damaged_compressed_chunk_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    for file in ["joints_pose_zstd.mcap", "tf_lz4.mcap"] {
        // The chunk's uncompressed_size (after the two times) one more than it is.
        let error = read_changed(dir.path(), file, |bytes, chunk| {
            bytes[chunk + 16] = bytes[chunk + 16].wrapping_add(1);
        });
        assert!(error.contains("decompresses to"), "{file}: {error}");
        // Its uncompressed_crc changed.
        let error = read_changed(dir.path(), file, |bytes, chunk| bytes[chunk + 24] ^= 1);
        assert!(error.contains("fails its CRC-32 check"), "{file}: {error}");
    }
}

#[test]
fn a_record_length_past_the_end_of_the_file_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let error = read_changed(dir.path(), "tf_lz4.mcap", |bytes, chunk| {
        bytes[chunk - 8..chunk].copy_from_slice(&(1u64 << 40).to_le_bytes());
    });
    assert!(
        error.contains("tf_lz4.mcap") && error.contains("past the end of the file"),
        "{error}"
    );
}

mod takes;
