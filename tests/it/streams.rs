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

mod head;
mod outputs;
