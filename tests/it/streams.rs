//! Pipes and the standard streams: every input read once (a FIFO, `-`, `/dev/stdin`), `-o -`
//! writing the data to standard output and every human line to standard error, a closed pipe
//! (`| head -1`) cutting only what is printed, never a file; and the refusals around outputs:
//! an output that is an input of its run, a manifest naming files outside its folder, an
//! unwritable folder, a golden of another size.

use crate::common;

use std::io::Write;
use std::os::unix::fs::OpenOptionsExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use axiscal::io::measurements::{read_measurements, read_validation};
use common::{axiscal, ok, repo, text};

const MEASUREMENTS: &str = "tests/data/aid810_wrist.csv";
const MODEL: &str = "models/motoman_aid810.urdf";
const TRC: &str = "tests/data/recordings/pose2sim_Standing_for_Scaling.trc";

/// Longer than any of these runs takes on a loaded machine; a run that opens a FIFO twice
/// waits forever, and is killed at this.
const PATIENCE: Duration = Duration::from_secs(180);

fn s(path: &Path) -> &str {
    path.to_str().expect("utf-8 path")
}

fn mkfifo(path: &Path) {
    let status = Command::new("mkfifo")
        .arg(path)
        .status()
        .expect("mkfifo runs");
    assert!(status.success(), "mkfifo {}", path.display());
}

/// Waits for `child` for at most [`PATIENCE`]; panics, killing it, past that.
fn wait_patiently(mut child: std::process::Child, what: &str) -> Output {
    let start = Instant::now();
    loop {
        if child.try_wait().expect("waits").is_some() {
            return child.wait_with_output().expect("output");
        }
        if start.elapsed() > PATIENCE {
            let _ = child.kill();
            let out = child.wait_with_output().expect("output");
            panic!(
                "{what} still ran after {PATIENCE:?} (an input opened twice?): {}",
                text(&out.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Runs `run` while a thread writes each FIFO's bytes once (as `cat FILE > FIFO` would); once
/// it has returned, a writer still waiting for a reader is let go.
fn with_fifos<T>(fifos: &[(PathBuf, Vec<u8>)], run: impl FnOnce() -> T) -> T {
    for (path, _) in fifos {
        mkfifo(path);
    }
    let writers: Vec<_> = fifos
        .iter()
        .cloned()
        .map(|(path, bytes)| {
            std::thread::spawn(move || {
                // A reader that closes early ends the write with EPIPE: not this test's concern.
                if let Ok(mut fifo) = std::fs::OpenOptions::new().write(true).open(&path) {
                    let _ = fifo.write_all(&bytes);
                }
            })
        })
        .collect();
    let result = run();
    for (path, _) in fifos {
        // Opening the read end lets a writer that nobody read from finish.
        let _ = std::fs::OpenOptions::new()
            .read(true)
            .custom_flags(libc::O_NONBLOCK)
            .open(path);
    }
    for writer in writers {
        writer.join().expect("the writer ends");
    }
    result
}

/// Runs axiscal with `args` in the repository root, with patience.
fn axiscal_patiently(args: &[&str]) -> Output {
    let child = Command::new(env!("CARGO_BIN_EXE_axiscal"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    wait_patiently(child, &format!("axiscal {args:?}"))
}

/// Runs axiscal with `args`, `input` on its standard input.
fn axiscal_with_stdin(args: &[&str], input: &[u8]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_axiscal"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let mut stdin = child.stdin.take().expect("a pipe");
    let input = input.to_vec();
    // Written from a thread: the child may stop reading (an error) before the end.
    let writer = std::thread::spawn(move || {
        let _ = stdin.write_all(&input);
    });
    let out = wait_patiently(child, &format!("axiscal {args:?}"));
    writer.join().expect("the writer ends");
    out
}

/// A binary recording: a short take of axiscal's own C3D writer in `dir` (the third-party C3D
/// samples live in ../shared, which a user's clone lacks; what is tested here is that the
/// format is told from the bytes read once, whoever wrote them).
fn c3d_take(dir: &Path) -> String {
    let path = dir.join("take.c3d");
    ok(&["simulate", "--take", "--rate-hz", "60", "-o", s(&path)]);
    s(&path).to_owned()
}

fn read(path: &str) -> Vec<u8> {
    std::fs::read(repo(path)).expect("a repository file")
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(path).expect("written")).unwrap_or_else(|error| {
        panic!("{} is no complete JSON: {error}", path.display());
    })
}

/// A report solved with the model, in `dir`.
fn solved_report(dir: &Path) -> PathBuf {
    let report = dir.join("report.json");
    ok(&["solve", MEASUREMENTS, "--model", MODEL, "-o", s(&report)]);
    report
}

#[test]
fn a_fifo_is_read_once_for_every_kind_of_input() {
    let dir = tempfile::tempdir().expect("temp dir");
    let report = solved_report(dir.path());
    let validation = dir.path().join("validation.csv");
    ok(&[
        "simulate",
        "-o",
        s(&dir.path().join("sim.csv")),
        "--validation",
        "4",
        "--validation-output",
        s(&validation),
    ]);

    // Measurements and the model, both pipes.
    let (m, u) = (dir.path().join("m.fifo"), dir.path().join("u.fifo"));
    let out = with_fifos(
        &[(m.clone(), read(MEASUREMENTS)), (u.clone(), read(MODEL))],
        || axiscal_patiently(&["solve", s(&m), "--model", s(&u)]),
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains("joint 6:"),
        "{}",
        text(&out.stdout)
    );

    // Recordings, text and binary: their format is told from the bytes read.
    let c3d = c3d_take(dir.path());
    for (name, recording) in [("take.fifo", TRC), ("c3d.fifo", c3d.as_str())] {
        let fifo = dir.path().join(name);
        let frames = dir.path().join(format!("{name}.csv"));
        let out = with_fifos(&[(fifo.clone(), read(recording))], || {
            axiscal_patiently(&["import", s(&fifo), "--frames", "-o", s(&frames)])
        });
        assert!(out.status.success(), "{recording}: {}", text(&out.stderr));
        let direct = dir.path().join(format!("{name}.direct.csv"));
        ok(&["import", recording, "--frames", "-o", s(&direct)]);
        assert_eq!(
            std::fs::read(&frames).expect("written"),
            std::fs::read(&direct).expect("written"),
            "{recording} read from a pipe and from the file"
        );
    }

    // Two reports; a report and a validation file.
    let (old, new) = (dir.path().join("old.fifo"), dir.path().join("new.fifo"));
    let report_bytes = std::fs::read(&report).expect("written");
    let out = with_fifos(
        &[
            (old.clone(), report_bytes.clone()),
            (new.clone(), report_bytes.clone()),
        ],
        || axiscal_patiently(&["compare", s(&old), s(&new)]),
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let (r, v) = (dir.path().join("r.fifo"), dir.path().join("v.fifo"));
    let out = with_fifos(
        &[
            (r.clone(), report_bytes),
            (v.clone(), std::fs::read(&validation).expect("written")),
        ],
        || axiscal_patiently(&["validate", s(&r), s(&v), "--model", MODEL]),
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains("calibrated"),
        "{}",
        text(&out.stdout)
    );
}

/// A xacro template (told by its `.xacro` name) that is a FIFO, with an include beside it.
#[cfg(feature = "xacro")]
#[test]
fn a_xacro_template_in_a_fifo_is_expanded_from_the_text_read_once() {
    use axiscal::robot::{XacroInputs, load_model};
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(
        dir.path().join("tool.xacro"),
        r#"<robot xmlns:xacro="http://www.ros.org/wiki/xacro"><link name="tool"/><joint name="tool_joint" type="fixed"><parent link="l2"/><child link="tool"/></joint></robot>"#,
    )
    .expect("write");
    let template = br#"<?xml version="1.0"?>
<robot name="arm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:macro name="revolute" params="name parent child z">
    <joint name="${name}" type="revolute">
      <parent link="${parent}"/><child link="${child}"/>
      <origin xyz="0 0 ${z}" rpy="0 0 0"/><axis xyz="0 1 0"/>
      <limit effort="1" lower="-3" upper="3" velocity="1"/>
    </joint>
  </xacro:macro>
  <link name="base"/><link name="l1"/><link name="l2"/>
  <xacro:revolute name="j1" parent="base" child="l1" z="0.1"/>
  <xacro:revolute name="j2" parent="l1" child="l2" z="0.4"/>
  <xacro:include filename="tool.xacro"/>
</robot>
"#;
    let fifo = dir.path().join("arm.urdf.xacro");
    let model = with_fifos(&[(fifo.clone(), template.to_vec())], || {
        load_model(&fifo, &XacroInputs::default())
    })
    .expect("expands");
    assert_eq!(model.chain.len(), 2);
    assert!(
        model.urdf.links.iter().any(|l| l.name == "tool"),
        "the include beside the template was read"
    );
}

#[test]
fn dash_and_dev_stdin_read_standard_input() {
    let measurements = read(MEASUREMENTS);
    let from_file = ok(&["solve", MEASUREMENTS]);
    for name in ["-", "/dev/stdin"] {
        let out = axiscal_with_stdin(&["solve", name], &measurements);
        assert!(out.status.success(), "{name}: {}", text(&out.stderr));
        // The same table, but for the name of the input in its first line.
        let table = |out: &Output| {
            text(&out.stdout)
                .lines()
                .skip(1)
                .collect::<Vec<_>>()
                .join("\n")
        };
        assert_eq!(table(&out), table(&from_file), "solve {name}");
    }
    let dir = tempfile::tempdir().expect("temp dir");
    let frames = dir.path().join("frames.csv");
    let out = axiscal_with_stdin(
        &["import", "-", "--frames", "-o", s(&frames)],
        &read(&c3d_take(dir.path())),
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&std::fs::read(&frames).expect("written")).starts_with("frame,time_s,marker,x,y,z\n")
    );
    // Standard input is read once: two inputs named - are refused, the second one named.
    let out = axiscal_with_stdin(&["solve", "-", "--model", "-"], &measurements);
    assert_eq!(out.status.code(), Some(1));
    let message = text(&out.stderr);
    assert!(message.contains("at most one input can be -"), "{message}");
}

#[test]
fn dash_output_is_the_data_alone_on_standard_output() {
    let out = ok(&["solve", MEASUREMENTS, "--model", MODEL, "-o", "-"]);
    let report: serde_json::Value =
        serde_json::from_slice(&out.stdout).expect("standard output is the JSON report alone");
    assert_eq!(report["method"], "ml");
    let human = text(&out.stderr);
    assert!(
        human.contains("joint 6:") && human.contains("report written to standard output"),
        "{human}"
    );
    // A file named - is written only as ./-, and - names no file.
    assert!(!repo("-").exists());

    let dir = tempfile::tempdir().expect("temp dir");
    let out = ok(&["import", TRC, "--frames", "-o", "-"]);
    let file = dir.path().join("frames.csv");
    ok(&["import", TRC, "--frames", "-o", s(&file)]);
    assert_eq!(out.stdout, std::fs::read(&file).expect("written"));
    assert!(text(&out.stderr).contains("wrote standard output"));

    let out = axiscal(&[
        "solve",
        MEASUREMENTS,
        "--model",
        MODEL,
        "-o",
        "-",
        "--export-yaml",
        "-",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("only one output can be -"),
        "{}",
        text(&out.stderr)
    );
    let out = axiscal(&["study", "--out", "-"]);
    assert!(
        text(&out.stderr).contains("it cannot be - (standard output)"),
        "{}",
        text(&out.stderr)
    );
}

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

#[test]
fn a_manifest_naming_a_file_outside_its_folder_is_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let victim = dir.path().join("victim.txt");
    std::fs::write(&victim, "the user's").expect("write");
    for name in ["../victim.txt", "/etc/passwd", "a/b", ".."] {
        let folder = dir.path().join("study");
        std::fs::create_dir_all(&folder).expect("dir");
        std::fs::write(
            folder.join(".axiscal-study"),
            format!(
                "axiscal manifest 1: the files axiscal wrote here, with their FNV-1a 64-bit checksums\n\
                 0000000000000000 findings.txt\n\
                 cbf29ce484222325 {name}\n"
            ),
        )
        .expect("write");
        let out = axiscal(&[
            "study",
            "--factors",
            "noise",
            "--trials",
            "1",
            "--out",
            s(&folder),
        ]);
        assert_eq!(out.status.code(), Some(1), "{name}");
        let message = text(&out.stderr);
        assert!(
            message.contains(&format!(
                ".axiscal-study, line 3: the manifest lists '{name}', which is not a plain file name inside its folder"
            )) && message.contains("hint: "),
            "{name}: {message}"
        );
        assert!(!folder.join("findings.txt").exists(), "nothing was written");
    }
    assert_eq!(
        std::fs::read_to_string(&victim).expect("read"),
        "the user's"
    );
    // With --force the manifest is replaced, and its names are not followed.
    ok(&[
        "study",
        "--factors",
        "noise",
        "--trials",
        "1",
        "--force",
        "--out",
        s(&dir.path().join("study")),
    ]);
    let manifest =
        std::fs::read_to_string(dir.path().join("study/.axiscal-study")).expect("written");
    assert!(
        !manifest.contains("victim") && !manifest.contains(".."),
        "{manifest}"
    );
}

#[test]
fn an_output_that_is_an_input_of_its_run_is_refused_even_with_force() {
    let dir = tempfile::tempdir().expect("temp dir");
    let report = solved_report(dir.path());
    let validation = dir.path().join("v.csv");
    ok(&[
        "simulate",
        "-o",
        s(&dir.path().join("sim.csv")),
        "--validation",
        "3",
        "--validation-output",
        s(&validation),
    ]);
    let before = std::fs::read(&validation).expect("written");
    // Another name for the same file: a hard link in another folder.
    let elsewhere = dir.path().join("sub");
    std::fs::create_dir(&elsewhere).expect("dir");
    let alias = elsewhere.join("alias.json");
    std::fs::hard_link(&validation, &alias).expect("link");
    let mut cases = vec![vec!["-o", s(&alias)], vec!["-o", s(&validation)]];
    if cfg!(feature = "plots") {
        cases.push(vec!["--histogram", s(&validation)]);
    }
    for case in cases {
        let mut args = vec!["validate", s(&report), s(&validation), "--force"];
        args.extend(&case);
        let out = axiscal(&args);
        assert_eq!(out.status.code(), Some(1), "{case:?}");
        let message = text(&out.stderr);
        assert!(
            message.contains("is also an input of this run") && message.contains("--force or not"),
            "{case:?}: {message}"
        );
    }
    assert_eq!(std::fs::read(&validation).expect("read"), before);
    // solve's measurements and model, import's recording.
    let copy = dir.path().join("m.csv");
    std::fs::copy(repo(MEASUREMENTS), &copy).expect("copy");
    let out = axiscal(&["solve", s(&copy), "--force", "-o", s(&copy)]);
    assert!(
        text(&out.stderr).contains("is also an input"),
        "{}",
        text(&out.stderr)
    );
    let out = axiscal(&["import", s(&copy), "--force", "-o", s(&copy)]);
    assert!(
        text(&out.stderr).contains("is also an input"),
        "{}",
        text(&out.stderr)
    );
    assert_eq!(
        std::fs::read(&copy).expect("read"),
        std::fs::read(repo(MEASUREMENTS)).expect("read")
    );
}

#[cfg(feature = "render")]
#[test]
fn render_refuses_a_diff_over_its_golden_and_names_a_golden_of_another_size() {
    let dir = tempfile::tempdir().expect("temp dir");
    let golden = dir.path().join("golden.png");
    image::RgbImage::from_pixel(64, 48, image::Rgb([10, 20, 30]))
        .save(&golden)
        .expect("a PNG");
    let before = std::fs::read(&golden).expect("written");
    let figure = dir.path().join("figure.png");
    // Both refused before anything is drawn: no GPU needed.
    let out = axiscal(&[
        "render",
        "-o",
        s(&figure),
        "--check",
        s(&golden),
        "--diff",
        s(&golden),
        "--force",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("is also an input of this run"),
        "{}",
        text(&out.stderr)
    );
    assert_eq!(std::fs::read(&golden).expect("read"), before);

    let out = axiscal(&[
        "render",
        "-o",
        s(&figure),
        "--check",
        s(&golden),
        "--width",
        "320",
        "--height",
        "200",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let message = text(&out.stderr);
    assert!(
        message.contains(&format!(
            "the golden {} is 64 x 48 pixels",
            golden.display()
        )) && message.contains("drawn at 320 x 200")
            && message.contains("--width 64 --height 48")
            && message.contains("--update"),
        "{message}"
    );
    assert!(!figure.exists(), "nothing was drawn");

    let small = dir.path().join("small.png");
    image::RgbImage::from_pixel(8, 6, image::Rgb([10, 20, 30]))
        .save(&small)
        .expect("a PNG");
    let out = axiscal(&["diff-image", s(&golden), s(&small)]);
    assert_eq!(out.status.code(), Some(1));
    let message = text(&out.stderr);
    assert!(
        message.contains(&format!(
            "{} is 64 x 48 pixels but {} is 8 x 6",
            golden.display(),
            small.display()
        )),
        "{message}"
    );
}

#[test]
fn an_unwritable_output_is_named_with_its_reason_once() {
    let dir = tempfile::tempdir().expect("temp dir");
    // Root ignores permission bits: a path under a regular file cannot be written by anyone.
    let file = dir.path().join("FILE");
    std::fs::write(&file, "a file").expect("write");
    let output = file.join("out.json");
    let out = axiscal(&["solve", MEASUREMENTS, "-o", s(&output)]);
    assert_eq!(out.status.code(), Some(1));
    let message = text(&out.stderr);
    assert!(
        message.contains(&format!(
            "error: cannot write {}: {} is not a folder",
            output.display(),
            file.display()
        )),
        "{message}"
    );
    // A folder that exists and takes no file: the system's reason, once.
    let out = axiscal(&["solve", MEASUREMENTS, "-o", "/proc/out.json"]);
    assert_eq!(out.status.code(), Some(1));
    let message = text(&out.stderr);
    assert!(
        message
            .contains("error: cannot write /proc/out.json: no file can be created in its folder: ")
            && message.matches("os error").count() == 1
            && !message.contains(".tmp"),
        "{message}"
    );
}
