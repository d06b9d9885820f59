//! The shared parts of the readers: lines as a text editor numbers them, fields, units.
use super::*;

fn lines(text: &str) -> Vec<(u64, String)> {
    Lines::new(text.as_bytes(), Limits::default().max_line_bytes)
        .map(|line| {
            let line = line.expect("within limits");
            (line.number, String::from_utf8_lossy(line.text).into_owned())
        })
        .collect()
}

fn fields(text: &str, separator: Separator) -> Result<Vec<String>, ReadError> {
    let line = Line {
        number: 7,
        text: text.as_bytes(),
    };
    Ok(line
        .fields(separator)?
        .iter()
        .map(|field| String::from_utf8_lossy(field).into_owned())
        .collect())
}

#[test]
fn lines_are_numbered_as_an_editor_numbers_them() {
    assert_eq!(
        lines("\u{feff}a\r\n\r\n# c\r\nb\nc"),
        [(1, "a"), (2, ""), (3, "# c"), (4, "b"), (5, "c")].map(|(n, t)| (n, t.to_owned()))
    );
    assert_eq!(lines("a\n"), [(1, "a".to_owned())]);
    assert!(lines("").is_empty());
}

#[test]
fn a_long_line_is_an_error_with_its_number() {
    let limits = Limits {
        max_line_bytes: 3,
        ..Limits::default()
    };
    let mut lines = Lines::new(b"abc\nabcd\nab", limits.max_line_bytes);
    assert!(lines.next().is_some_and(|line| line.is_ok()));
    let error = lines.next().and_then(Result::err).expect("too long");
    assert_eq!(error.line, 2);
    assert!(lines.next().is_none());
}

#[test]
fn fields_are_trimmed_and_may_be_quoted() {
    let comma = Separator::Byte(b',');
    assert_eq!(fields(" a , b,,", comma).unwrap(), ["a", "b", "", ""]);
    assert_eq!(
        fields(r#""x, y" ,"say ""hi""",z"#, comma).unwrap(),
        ["x, y", r#"say "hi""#, "z"]
    );
    assert_eq!(
        fields("  a \t b  \"c d\" ", Separator::Whitespace).unwrap(),
        ["a", "b", "c d"]
    );
    assert_eq!(
        fields("a\t\tb\t", Separator::Byte(b'\t')).unwrap(),
        ["a", "", "b", ""]
    );
}

#[test]
fn a_broken_quote_names_its_column() {
    let comma = Separator::Byte(b',');
    let error = fields(r#"a,"b"#, comma).unwrap_err();
    assert_eq!((error.line, error.column), (7, Some(2)));
    let error = fields(r#"a,b,"c"d,e"#, comma).unwrap_err();
    assert_eq!((error.line, error.column), (7, Some(3)));
}

#[test]
fn units_read_symbols_and_names() {
    for (text, unit) in [
        ("mm", LengthUnit::Millimetre),
        ("Millimeters", LengthUnit::Millimetre),
        ("cm", LengthUnit::Centimetre),
        ("centimetres", LengthUnit::Centimetre),
        (" M ", LengthUnit::Metre),
        ("Meters", LengthUnit::Metre),
        ("in", LengthUnit::Inch),
        ("inches", LengthUnit::Inch),
    ] {
        assert_eq!(text.parse::<LengthUnit>(), Ok(unit), "{text}");
    }
    assert_eq!(
        "ft".parse::<LengthUnit>(),
        Err(UnknownUnit("ft".to_owned()))
    );
    assert_eq!(LengthUnit::Inch.millimetres(), 25.4);
}

#[test]
fn an_error_reads_line_column_problem_and_hint() {
    let error = ReadError::new(3, Some(5), "bad", "fix it");
    assert_eq!(error.to_string(), "line 3, column 5: bad\n  hint: fix it");
    let error = ReadError::new(3, None, "bad", "fix it");
    assert_eq!(error.to_string(), "line 3: bad\n  hint: fix it");
}

#[test]
fn frames_must_count_up_by_one() {
    let line = Line {
        number: 9,
        text: b"",
    };
    let mut frames = FrameBuilder::new(2, Some(1_000_000_000), 10, &Limits::default());
    assert!(frames.points.capacity() < 100);
    frames.start_frame(5, &line).unwrap()[1] = [1.0, 2.0, 3.0];
    frames.start_frame(6, &line).unwrap();
    let error = frames.start_frame(8, &line).unwrap_err();
    assert_eq!((error.line, error.column), (9, Some(1)));
    let recording = frames.finish("test".into(), 100.0, vec!["a".into(), "b".into()], 1);
    assert_eq!(recording.first_frame, 5);
    assert_eq!(recording.points.len(), 4);
    assert!(recording.points[0][0].is_nan());
    assert_eq!(recording.points[1], [1.0, 2.0, 3.0]);
}

#[test]
fn frames_stop_at_the_limits() {
    let line = Line {
        number: 1,
        text: b"",
    };
    let limits = Limits {
        max_frames: 2,
        ..Limits::default()
    };
    let mut frames = FrameBuilder::new(1, None, 0, &limits);
    frames.start_frame(1, &line).unwrap();
    frames.start_frame(2, &line).unwrap();
    assert!(frames.start_frame(3, &line).is_err());
    let limits = Limits {
        max_total_points: 5,
        ..Limits::default()
    };
    let mut frames = FrameBuilder::new(3, None, 0, &limits);
    frames.start_frame(1, &line).unwrap();
    assert!(frames.start_frame(2, &line).is_err());
}
