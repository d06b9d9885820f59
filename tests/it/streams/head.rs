//! Every command piped into `head`: a closed pipe cuts what it prints, never its files.

use super::*;

/// Runs `axiscal ARGS | head -1` in `dir` through a real shell; axiscal's own exit status
/// (a process killed by SIGPIPE reads 141, as the shell tells it).
fn into_head(dir: &Path, args: &[&str]) -> i32 {
    let out = Command::new("bash")
        .arg("-c")
        .arg(r#""$@" | head -1 > /dev/null; exit "${PIPESTATUS[0]}""#)
        .arg("bash")
        .arg(env!("CARGO_BIN_EXE_axiscal"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("bash runs");
    out.status.code().expect("an exit status")
}

fn complete_png(path: &Path) {
    let bytes = std::fs::read(path).expect("written");
    assert!(
        bytes.starts_with(b"\x89PNG\r\n\x1a\n") && bytes.ends_with(b"IEND\xae\x42\x60\x82"),
        "{} is no complete PNG",
        path.display()
    );
}

fn complete_text(path: &Path, end: &str) {
    let text = std::fs::read_to_string(path).expect("written");
    assert!(
        text.trim_end().ends_with(end),
        "{} does not end with {end}",
        path.display()
    );
}

#[test]
fn every_command_piped_into_head_writes_all_its_files_complete() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    let root = repo("");
    let file = |name: &str| root.join(name).to_str().expect("utf-8").to_string();
    let (measurements, model) = (file(MEASUREMENTS), file(MODEL));

    let status = into_head(
        d,
        &[
            "solve",
            &measurements,
            "--model",
            &model,
            "-o",
            "r.json",
            "--export-urdf",
            "c.urdf",
            "--export-yaml",
            "c.yaml",
        ],
    );
    assert_eq!(status, 0, "solve");
    json(&d.join("r.json"));
    axiscal::robot::load_urdf(&d.join("c.urdf")).expect("the URDF is complete");
    let yaml: serde_norway::Value =
        serde_norway::from_slice(&std::fs::read(d.join("c.yaml")).expect("written"))
            .expect("the YAML is complete");
    assert!(yaml.as_mapping().is_some_and(|m| !m.is_empty()));

    let status = into_head(
        d,
        &[
            "simulate",
            "-o",
            "sim.csv",
            "--truth",
            "truth.json",
            "--validation",
            "5",
            "--validation-output",
            "val.csv",
        ],
    );
    assert_eq!(status, 0, "simulate");
    read_measurements(&d.join("sim.csv")).expect("the measurements are complete");
    read_validation(&d.join("val.csv")).expect("the validation file is complete");
    json(&d.join("truth.json"));

    let mut validate = vec!["validate", "r.json", "val.csv", "-o", "v.json"];
    if cfg!(feature = "plots") {
        validate.extend(["--histogram", "h.png"]);
    }
    assert_eq!(into_head(d, &validate), 0, "validate");
    json(&d.join("v.json"));
    if cfg!(feature = "plots") {
        complete_png(&d.join("h.png"));
        complete_text(&d.join("h.svg"), "</svg>");
    }

    assert_eq!(
        into_head(d, &["plan", "--model", &model, "-o", "plan.json"]),
        0,
        "plan"
    );
    json(&d.join("plan.json"));
    assert_eq!(
        into_head(d, &["compare", "r.json", "r.json", "-o", "changes.json"]),
        0,
        "compare"
    );
    json(&d.join("changes.json"));
    assert_eq!(
        into_head(d, &["import", &file(TRC), "--frames", "-o", "frames.csv"]),
        0,
        "import"
    );
    let frames = std::fs::read_to_string(d.join("frames.csv")).expect("written");
    let direct = ok(&["import", TRC, "--frames", "-o", "-"]);
    assert_eq!(
        frames.as_bytes(),
        direct.stdout,
        "import's frames are complete"
    );

    // The folders: every file, and a manifest that lets the next run replace them.
    let study = [
        "study",
        "--factors",
        "noise",
        "--trials",
        "1",
        "--out",
        "study",
    ];
    assert_eq!(into_head(d, &study), 0, "study");
    for name in axiscal::experiment::study::file_names(&[axiscal::experiment::study::Factor::Noise])
    {
        assert!(d.join("study").join(&name).is_file(), "study wrote {name}");
    }
    axiscal::present::study::read_study_folder(&d.join("study"))
        .expect("the study's files are complete");
    assert_eq!(
        into_head(d, &study),
        0,
        "a second study into its own folder"
    );
    assert_eq!(into_head(d, &["demo", "--out", "demo"]), 0, "demo");
    complete_text(&d.join("demo/report.html"), "</html>");
    for name in axiscal::experiment::demo::FILES {
        assert!(d.join("demo").join(name).is_file(), "demo wrote {name}");
    }
    json(&d.join("demo/report.json"));
    assert_eq!(
        into_head(d, &["demo", "--out", "demo"]),
        0,
        "a second demo into its own folder"
    );
}
