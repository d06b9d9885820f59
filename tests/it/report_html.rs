//! `axiscal report` in a real browser: the page of the bundled data's calibration, with a
//! validation and a study, loaded by headless chromium (Debian's package, installed by
//! `.ci/setup`). It must load without a console message, fetch nothing, show the DH table's
//! rows in its DOM and draw a screenshot that is not blank.

use crate::common;

use common::{axiscal, ok, text};
use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The longest a chromium run may take before it is killed and the test fails; a page of
/// ours loads in about 5 s.
const CHROMIUM_TIMEOUT: Duration = Duration::from_secs(120);

fn path(p: &Path) -> &str {
    p.to_str().expect("utf-8")
}

/// What chromium made of a page.
struct Loaded {
    /// Every console message (errors, warnings, logs, uncaught exceptions): a page of ours
    /// runs no script, so it must have none.
    console: Vec<String>,
    /// The DOM as rendered.
    dom: String,
    screenshot: image::RgbImage,
}

/// Loads `page` in headless chromium with a profile of its own in `work`, killed (with every
/// process it started) after [`CHROMIUM_TIMEOUT`].
fn load(page: &Path, work: &Path) -> Loaded {
    use std::os::unix::process::CommandExt as _;
    let profile = tempfile::tempdir_in(work).expect("profile dir");
    let shot = work.join(format!(
        "{}.png",
        page.file_stem().expect("a name").to_string_lossy()
    ));
    let stdout = work.join("chromium.stdout");
    let stderr = work.join("chromium.stderr");
    let mut child = Command::new("chromium")
        .args([
            "--headless",
            // As root in a container there is no sandbox to be had.
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--hide-scrollbars",
            // Console messages (and uncaught exceptions) as `CONSOLE` lines on stderr.
            "--enable-logging=stderr",
            "--v=0",
            "--window-size=1280,2400",
            &format!("--user-data-dir={}", path(profile.path())),
            &format!("--screenshot={}", path(&shot)),
            "--dump-dom",
            &format!("file://{}", path(page)),
        ])
        .stdin(Stdio::null())
        .stdout(File::create(&stdout).expect("stdout file"))
        .stderr(File::create(&stderr).expect("stderr file"))
        // Its own process group, so that a hung run is killed with its renderers.
        .process_group(0)
        .spawn()
        .unwrap_or_else(|e| {
            panic!(
                "chromium runs (install it with `bash .ci/setup`, Debian's package chromium): {e}"
            )
        });
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("waits") {
            break status;
        }
        if start.elapsed() > CHROMIUM_TIMEOUT {
            // SAFETY: a plain kill(2) of the process group this test started.
            unsafe { libc::kill(-(child.id() as i32), libc::SIGKILL) };
            let _ = child.wait();
            panic!("chromium did not finish within {CHROMIUM_TIMEOUT:?} on {page:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let log = std::fs::read_to_string(&stderr).expect("stderr");
    assert!(status.success(), "chromium failed ({status}): {log}");
    let screenshot = image::open(&shot)
        .unwrap_or_else(|e| panic!("chromium wrote no screenshot {shot:?} ({e}): {log}"))
        .to_rgb8();
    Loaded {
        console: log
            .lines()
            .filter(|l| l.contains(":CONSOLE"))
            .map(str::to_string)
            .collect(),
        dom: std::fs::read_to_string(&stdout).expect("the DOM"),
        screenshot,
    }
}

/// Every value of `attribute="..."` in `html`.
fn attribute_values<'a>(html: &'a str, attribute: &str) -> Vec<&'a str> {
    let key = format!(" {attribute}=\"");
    html.match_indices(&key)
        .filter_map(|(i, _)| {
            let rest = &html[i + key.len()..];
            rest.find('"').map(|end| &rest[..end])
        })
        .collect()
}

/// The bundled data solved against the bundled model, a validation of it and a small study,
/// as `axiscal` writes them into `dir`: (report, validation, study folder).
fn inputs(dir: &Path) -> (PathBuf, PathBuf, PathBuf) {
    let report = dir.join("report.json");
    ok(&[
        "solve",
        "tests/data/aid810_wrist.csv",
        "--model",
        "models/motoman_aid810.urdf",
        "-o",
        path(&report),
    ]);
    // The validation poses of the same simulated robot as the bundled file (seed 1).
    let poses = dir.join("validation.csv");
    ok(&[
        "simulate",
        "--seed",
        "1",
        "-o",
        path(&dir.join("simulated.csv")),
        "--validation",
        "8",
        "--validation-output",
        path(&poses),
    ]);
    let validation = dir.join("validation.json");
    ok(&[
        "validate",
        path(&report),
        path(&poses),
        "-o",
        path(&validation),
    ]);
    let study = dir.join("study");
    ok(&[
        "study",
        "--factors",
        "bracket,arc",
        "--trials",
        "3",
        "--out",
        path(&study),
    ]);
    (report, validation, study)
}

#[test]
fn the_report_page_loads_in_chromium_without_a_console_message() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (report, validation, study) = inputs(dir.path());
    let page = dir.path().join("report.html");
    let args = [
        "report",
        path(&report),
        "--validation",
        path(&validation),
        "--study",
        path(&study),
        "-o",
        path(&page),
    ];
    let out = ok(&args);
    assert!(text(&out.stdout).contains("report.html"));
    // Like every output, it is not replaced without --force.
    let refused = axiscal(&args);
    assert_eq!(refused.status.code(), Some(1));
    assert!(
        text(&refused.stderr).contains("already exists"),
        "{}",
        text(&refused.stderr)
    );
    let forced: Vec<&str> = args.iter().copied().chain(["--force"]).collect();
    ok(&forced);

    let loaded = load(&page, dir.path());
    assert!(loaded.console.is_empty(), "console: {:#?}", loaded.console);
    // One file: nothing is fetched (chromium does not log a failed fetch to the console, so
    // the DOM is read for it).
    for attribute in ["src", "href", "xlink:href"] {
        for value in attribute_values(&loaded.dom, attribute) {
            assert!(
                value.starts_with("data:") || value.starts_with('#'),
                "{attribute}=\"{value}\" fetches something"
            );
        }
    }
    assert!(!loaded.dom.contains("url(") && !loaded.dom.contains("@import"));
    // The DH table's rows as the browser parsed them, with the report's numbers.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).expect("report")).expect("json");
    let rows = json["dh"].as_array().expect("dh rows");
    assert!(rows.len() >= 3, "{rows:?}");
    for row in rows {
        let joint = row["joint"].as_u64().expect("joint");
        let id = format!("<tr id=\"dh-joint-{joint}\"><td>{joint}</td>");
        assert!(loaded.dom.contains(&id), "no DH row of joint {joint}");
    }
    let b4 = rows
        .iter()
        .find(|r| r["joint"] == 4)
        .and_then(|r| r["b_mm"].as_f64())
        .expect("b4");
    assert!(loaded.dom.contains(&format!("<td>{b4:.2}</td>")), "b4");
    // The validation's histogram inline, the study's two plots as SVG images.
    assert!(loaded.dom.contains("<svg"), "the histogram");
    assert_eq!(
        loaded
            .dom
            .matches("src=\"data:image/svg+xml;base64,")
            .count(),
        2,
        "the study's plots"
    );
    for section in [
        "id=\"dh\"",
        "id=\"axes\"",
        "id=\"base\"",
        "id=\"validation\"",
        "id=\"study\"",
    ] {
        assert!(loaded.dom.contains(section), "{section}");
    }
    // The screenshot shows a page: mostly white, with text and the table's colours on it.
    let shot = &loaded.screenshot;
    assert_eq!(shot.width(), 1280);
    let pixels = (shot.width() * shot.height()) as usize;
    let white = shot.pixels().filter(|p| p.0 == [255, 255, 255]).count();
    assert!(
        white > pixels / 2 && white < pixels * 98 / 100,
        "{white} of {pixels} white"
    );
    let dark = shot
        .pixels()
        .filter(|p| p.0.iter().all(|c| *c < 90))
        .count();
    assert!(dark > 5000, "{dark} dark pixels: no text?");
    let orange = shot
        .pixels()
        .filter(|p| p.0[0] > 200 && p.0[1] < 120 && p.0[2] < 60)
        .count();
    assert!(orange > 1000, "{orange} pixels of the calibrated orange");

    // The check can fail: the same page with a script error injected is caught.
    let broken = dir.path().join("broken.html");
    let html = std::fs::read_to_string(&page).expect("page");
    std::fs::write(
        &broken,
        html.replace("</body>", "<script>notDefined();</script></body>"),
    )
    .expect("write");
    let loaded = load(&broken, dir.path());
    assert!(
        loaded
            .console
            .iter()
            .any(|l| l.contains("notDefined is not defined")),
        "the injected error was not seen: {:#?}",
        loaded.console
    );
}

#[test]
fn bad_inputs_are_errors_that_name_the_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("out.html");
    let fails = |args: &[&str], wanted: &[&str]| {
        let result = axiscal(args);
        let stderr = text(&result.stderr);
        assert_eq!(result.status.code(), Some(1), "{args:?}: {stderr}");
        for w in wanted {
            assert!(stderr.contains(w), "{args:?}: '{w}' not in {stderr}");
        }
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(!out.exists(), "nothing written");
    };
    let missing = dir.path().join("missing.json");
    fails(
        &["report", path(&missing), "-o", path(&out)],
        &["missing.json", "cannot read the report"],
    );
    // A JSON that is not a report.
    let other = dir.path().join("other.json");
    std::fs::write(&other, "{\"validation\": \"v.csv\"}").expect("write");
    fails(
        &["report", path(&other), "-o", path(&out)],
        &["other.json", "not an axiscal report"],
    );
    let report = dir.path().join("report.json");
    ok(&["solve", "tests/data/aid810_wrist.csv", "-o", path(&report)]);
    fails(
        &[
            "report",
            path(&report),
            "--validation",
            path(&report),
            "-o",
            path(&out),
        ],
        &["report.json", "not an axiscal validation"],
    );
    // A folder that no study wrote.
    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).expect("dir");
    fails(
        &[
            "report",
            path(&report),
            "--study",
            path(&empty),
            "-o",
            path(&out),
        ],
        &["summary.csv", "axiscal study --out"],
    );
    fails(
        &[
            "report",
            path(&report),
            "--figure",
            path(&report),
            "-o",
            path(&out),
        ],
        &["report.json", "not a PNG or SVG image"],
    );
    // An endless figure is refused at its first bytes (it was read to 1 GiB first).
    let start = std::time::Instant::now();
    fails(
        &[
            "report",
            path(&report),
            "--figure",
            "/dev/zero",
            "-o",
            path(&out),
        ],
        &["/dev/zero", "not a PNG or SVG image"],
    );
    assert!(start.elapsed().as_secs() < 10, "{:?}", start.elapsed());
    // A report without a nominal model still makes a page.
    ok(&["report", path(&report), "-o", path(&out)]);
    let html = std::fs::read_to_string(&out).expect("page");
    assert!(
        html.contains("β deg"),
        "beta's column without a nominal model"
    );
}
