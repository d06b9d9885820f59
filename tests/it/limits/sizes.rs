//! Sizes from files and from flags: each refused beyond its limit, before it is held.

use super::*;

#[test]
fn a_measurement_file_of_too_many_poses_or_markers_is_refused_before_it_is_held() {
    let dir = tempfile::tempdir().expect("temp dir");
    // 10^5 poses, each with a new marker: 2 MB, and 10^10 pose-marker slots if accepted.
    let mut text = String::from("joint,pose,marker,x,y,z\n");
    for pose in 0..100_000 {
        text.push_str(&format!("1,{pose},M{pose},1,2,3\n"));
    }
    let markers = dir.path().join("markers.csv");
    std::fs::write(&markers, &text).expect("write");
    refused(
        &["solve", path_str(&markers)],
        &[
            // Pose 1001 of 1000 markers so far: the table would pass its limit first.
            &format!("markers.csv:{}", limits::MAX_MARKERS + 2),
            &format!("more than the limit of {}", limits::MAX_POSE_MARKERS),
        ],
    );

    // Few markers, too many poses.
    let mut text = String::from("joint,pose,marker,x,y,z\n");
    for pose in 0..=limits::MAX_POSES {
        text.push_str(&format!("2,{pose},A,1,2,3\n"));
    }
    let poses = dir.path().join("poses.csv");
    std::fs::write(&poses, &text).expect("write");
    refused(
        &["solve", path_str(&poses)],
        &[&format!("more than {} poses", limits::MAX_POSES)],
    );

    // Each within its own limit, the product not: 2000 poses of 600 markers.
    let mut text = String::from("joint,pose,marker,x,y,z\n");
    for pose in 0..2000 {
        text.push_str(&format!("3,{pose},M{},1,2,3\n", pose % 600));
    }
    let table = dir.path().join("table.csv");
    std::fs::write(&table, &text).expect("write");
    refused(
        &["solve", path_str(&table)],
        &[&format!(
            "markers is more than the limit of {}",
            limits::MAX_POSE_MARKERS
        )],
    );
}

#[test]
fn a_marker_set_of_too_many_markers_is_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let markers: Vec<String> = (0..=limits::MAX_MARKERS)
        .map(|i| format!(r#"{{"name": "M{i}", "position_mm": [{i}, 0, 0]}}"#))
        .collect();
    let set = dir.path().join("set.json");
    std::fs::write(
        &set,
        format!(
            r#"{{"name": "many", "frame": "link_6", "markers": [{}]}}"#,
            markers.join(",")
        ),
    )
    .expect("write");
    let out = dir.path().join("out.csv");
    refused(
        &[
            "simulate",
            "-o",
            path_str(&out),
            "--markers",
            path_str(&set),
        ],
        &[&format!("more than the limit of {}", limits::MAX_MARKERS)],
    );
    assert!(!out.exists());
}

// ----------------------------------------------------------------------------------------
// Sizes from flags.

#[test]
fn counts_from_flags_are_refused_beyond_their_limits() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("out.csv");
    let out = path_str(&out);
    let samples = format!("at most {}", limits::MAX_SAMPLES);
    refused(
        &["simulate", "-o", out, "--samples", "1000000000"],
        &[&samples],
    );
    refused(&["plan", "--samples", "1000000000"], &[&samples]);
    let steps = format!("at most {}", limits::MAX_STEPS);
    refused(&["plan", "--steps", "1000000000"], &[&steps]);
    refused(&["simulate", "-o", out, "--steps", "1000000000"], &[&steps]);
    refused(
        &[
            "study",
            "--trials",
            "1000000000",
            "--out",
            path_str(dir.path()),
        ],
        &[&limits::MAX_TRIALS.to_string()],
    );
    refused(
        &["simulate", "-o", out, "--decimals", "100000"],
        &[&format!("0 to {}", limits::MAX_DECIMALS)],
    );
    // Each count within its limit, the file not: 4 joints x 7 poses x 5 markers x 100,000.
    refused(
        &["simulate", "-o", out, "--samples", "100000"],
        &[
            "14000000 rows",
            &format!("the limit of {}", limits::MAX_SIMULATED_ROWS),
        ],
    );
    refused(
        &["simulate", "-o", out, "--validation", "10000000"],
        &[&format!("at most {}", limits::MAX_POSES)],
    );
    refused(
        &[
            "simulate",
            "-o",
            out,
            "--validation",
            "200",
            "--validation-repeats",
            "200",
        ],
        &["40000 poses", &format!("({})", limits::MAX_POSES)],
    );
    let take = dir.path().join("take.c3d");
    refused(
        &[
            "simulate",
            "--take",
            "-o",
            path_str(&take),
            "--still-s",
            "1e9",
        ],
        &["frames", "--still-s"],
    );
    assert!(!dir.path().join("out.csv").exists() && !take.exists());
}
