//! Outputs refused before anything is written: outside a manifest's folder, one of the run's
//! inputs, over a golden, unwritable.

use super::*;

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
