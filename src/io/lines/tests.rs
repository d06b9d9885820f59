use super::*;

#[test]
fn an_endless_device_is_read_to_one_byte_past_the_limit_and_refused() {
    let error = read_shaped(Path::new("/dev/zero"), "recording", 4096, |_| {
        Ok(Shape::Binary)
    })
    .expect_err("/dev/zero never ends");
    assert!(
        error.message.contains("more than the limit of 4096 bytes")
            && error.message.contains("not a regular file"),
        "{error}"
    );
}

#[test]
fn an_endless_text_is_refused_at_its_first_overlong_line_not_at_the_size_limit() {
    // Before, /dev/zero was read to MAX_FILE_BYTES (1 GiB in memory) and refused there.
    let error =
        read_lines_file(Path::new("/dev/zero"), "measurement file", 1000).expect_err("no line end");
    assert_eq!(error.line, Some(1), "{error}");
    assert!(
        error
            .message
            .contains("more than the limit of 1000 bytes long")
            && error.message.contains("read no further"),
        "{error}"
    );
    let error = read_text(Path::new("/dev/zero"), "URDF file").expect_err("NUL bytes");
    assert_eq!(error.byte, Some(0), "{error}");
    assert!(error.message.contains("NUL byte"), "{error}");
}

#[test]
fn the_overlong_line_is_named_by_its_number_and_a_line_at_the_limit_passes() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("long.csv");
    // Longer than a chunk, so that the check runs on more than the head.
    let mut text = "a\r\n\nb\n".to_string() + &"x".repeat(100_000) + "\r\n";
    std::fs::write(&path, &text).expect("written");
    let bytes = read_lines_file(&path, "measurement file", 100_000).expect("at the limit");
    assert_eq!(bytes.len(), text.len());
    text.push_str(&"y".repeat(200_001));
    std::fs::write(&path, &text).expect("written");
    let error = read_lines_file(&path, "measurement file", 100_000).expect_err("too long");
    assert_eq!(error.line, Some(5), "{error}");
}

#[test]
fn a_large_regular_file_is_refused_before_it_is_read() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("big.csv");
    let file = std::fs::File::create(&path).expect("created");
    // Sparse: no disk is used.
    file.set_len(MAX_FILE_BYTES + 1).expect("sized");
    let error = read_lines_file(&path, "measurement file", MAX_LINE_BYTES).expect_err("too large");
    assert!(
        error.message.contains(&format!(
            "{} bytes, more than the limit",
            MAX_FILE_BYTES + 1
        )),
        "{error}"
    );
    let error =
        read_lines_file(dir.path(), "measurement file", MAX_LINE_BYTES).expect_err("a folder");
    assert!(error.message.contains("folder"), "{error}");
}

#[test]
fn text_that_is_not_utf8_names_its_byte() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("model.urdf");
    std::fs::write(&path, b"<robot>\xff</robot>").expect("written");
    let error = read_text(&path, "URDF file").expect_err("not UTF-8");
    assert_eq!(error.byte, Some(7), "{error}");
}
