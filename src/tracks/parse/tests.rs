use super::*;

fn error_of(text: &str) -> TrackError {
    parse_tracks(text).expect_err("the input is malformed")
}

#[test]
fn accepts_every_separator_comments_and_any_order() {
    let text = "# header\n\n5\t2\t1\t-3.25\n5, 2, 0, 1e2 # trailing comment\n  0 9 1 0.5\r\n0,9,0,4\n";
    let t = parse_tracks(text).unwrap();
    let o = t.observations();
    assert_eq!(o.len(), 2);
    assert_eq!(o[0], Observation { frame: 0, feature: 9, u: 4.0, v: 0.5 });
    assert_eq!(o[1], Observation { frame: 5, feature: 2, u: 100.0, v: -3.25 });
}

#[test]
fn empty_and_comment_only_files_have_no_observations() {
    assert!(parse_tracks("").unwrap().is_empty());
    assert!(parse_tracks("# nothing\n\n   \n").unwrap().is_empty());
}

#[test]
fn each_malformed_line_names_its_line_and_cause() {
    let ok = "0 0 0 1\n0 0 1 2\n";
    let cases: Vec<(String, u64, TrackErrorKind)> = vec![
        (format!("{ok}0 1 0\n"), 3, TrackErrorKind::FieldCount { found: 3 }),
        (format!("{ok}0 1 0 5 6\n"), 3, TrackErrorKind::FieldCount { found: 5 }),
        (format!("{ok}0,,1,0,5\n"), 3, TrackErrorKind::EmptyField),
        (format!("{ok}0,1,0,5,\n"), 3, TrackErrorKind::EmptyField),
        (format!("{ok}-1 1 0 5\n"), 3, TrackErrorKind::NotAnId { field: "frame", text: "-1".into() }),
        (format!("{ok}0 1.5 0 5\n"), 3, TrackErrorKind::NotAnId { field: "feature", text: "1.5".into() }),
        (
            format!("{ok}4294967296 1 0 5\n"),
            3,
            TrackErrorKind::IdTooLarge { field: "frame", text: "4294967296".into() },
        ),
        (format!("{ok}0 1 2 5\n"), 3, TrackErrorKind::BadDim { text: "2".into() }),
        (format!("{ok}0 1 u 5\n"), 3, TrackErrorKind::BadDim { text: "u".into() }),
        (format!("{ok}0 1 0 five\n"), 3, TrackErrorKind::NotANumber { text: "five".into() }),
        (format!("{ok}0 1 0 NaN\n"), 3, TrackErrorKind::NotFinite { text: "NaN".into() }),
        (format!("{ok}0 1 0 inf\n"), 3, TrackErrorKind::NotFinite { text: "inf".into() }),
        (format!("{ok}0 1 0 1e999\n"), 3, TrackErrorKind::NotFinite { text: "1e999".into() }),
        (format!("{ok}0 1 0 \0\n"), 3, TrackErrorKind::NulByte),
        (format!("{ok}0 0 0 7\n"), 3, TrackErrorKind::Duplicate { frame: 0, feature: 0, dim: 0, first_line: 1 }),
        (
            format!("{ok}\n2 4 1 7\n"),
            4,
            TrackErrorKind::MissingDim { frame: 2, feature: 4, present: "v (dim 1)", missing: "u (dim 0)" },
        ),
    ];
    for (text, line, kind) in cases {
        assert_eq!(error_of(&text), TrackError { line, kind }, "input {text:?}");
    }
}

#[test]
fn a_missing_dim_out_of_order_is_found_at_its_line() {
    // Unsorted input: the unpaired u of frame 1 is on line 3; line 5's error comes later.
    let text = "2 0 0 1\n2 0 1 1\n1 3 0 9\n0 0 1 1\n0 0 0 1\n4 4 0 1\n";
    let e = error_of(text);
    assert_eq!(e.line, 3);
    assert!(matches!(e.kind, TrackErrorKind::MissingDim { frame: 1, feature: 3, .. }));
}

#[test]
fn overlong_lines_are_refused_without_parsing() {
    let long = "1".repeat(MAX_LINE_BYTES + 1);
    assert_eq!(error_of(&long), TrackError { line: 1, kind: TrackErrorKind::LineTooLong });
}

#[test]
fn long_fields_are_shortened_in_messages() {
    let junk = "x".repeat(500);
    let e = error_of(&format!("0 0 0 {junk}\n"));
    assert!(e.to_string().len() < 120, "{e}");
}

#[test]
fn a_byte_order_mark_is_not_part_of_the_first_field() {
    let text = "\u{feff}0 1 0 5\n0 1 1 6\n";
    let expected = parse_tracks("0 1 0 5\n0 1 1 6\n").unwrap();
    assert_eq!(parse_tracks(text).unwrap(), expected);
    assert_eq!(read_tracks(text.as_bytes()).unwrap(), expected);
    let mut r = TrackReader::new();
    r.feed("").unwrap();
    r.feed(text).unwrap();
    assert_eq!(r.finish().unwrap(), expected);
    // Only at the start: elsewhere it is a bad field, with its line.
    assert_eq!(parse_tracks("0 1 0 5\n\u{feff}0 1 1 6\n").unwrap_err().line, 2);
}

#[test]
fn fed_chunks_split_anywhere_give_the_same_tracks() {
    let text = "# c\n0 1 0 5.5\n0 1 1 6\r\n3 2 1 1e2\n3 2 0 -4";
    let whole = parse_tracks(text).unwrap();
    for size in [1, 2, 3, 7, 100] {
        let mut r = TrackReader::new();
        let bytes = text.as_bytes();
        for chunk in bytes.chunks(size) {
            r.feed(std::str::from_utf8(chunk).unwrap()).unwrap();
        }
        assert_eq!(r.finish().unwrap(), whole, "chunks of {size}");
    }
    let mut r = TrackReader::new();
    r.feed("0 1 0 5\n0 1 1").unwrap();
    assert_eq!(r.finish().unwrap_err().line, 2, "the unfinished last line counts");
}

#[test]
fn a_stream_gives_the_same_tracks_and_errors() {
    let text = "0 1 0 5.5\n0 1 1 6\r\n3 2 1 1e2\n3 2 0 -4";
    assert_eq!(read_tracks(text.as_bytes()).unwrap(), parse_tracks(text).unwrap());
    assert_eq!(read_tracks(&b"0 1 0 5\n0 1 1\n"[..]).unwrap_err(), parse_tracks("0 1 0 5\n0 1 1\n").unwrap_err());
    let binary = b"0 1 0 5\n0 1 1 \xff\xfe\n";
    assert_eq!(read_tracks(&binary[..]).unwrap_err(), TrackError { line: 2, kind: TrackErrorKind::NotText });
    // A huge line is refused without reading it whole.
    let huge = vec![b'7'; MAX_LINE_BYTES * 3];
    assert_eq!(read_tracks(&huge[..]).unwrap_err(), TrackError { line: 1, kind: TrackErrorKind::LineTooLong });
}

#[test]
fn an_absurd_size_hint_is_harmless() {
    let mut r = TrackReader::with_size_hint(usize::MAX);
    r.feed("0 1 0 5\n0 1 1 6\n").unwrap();
    assert_eq!(r.finish().unwrap().len(), 1);
}

#[test]
fn located_message_has_the_compiler_form() {
    let e = error_of("0 0 0 1\n0 0 1 2\n\n\n0 0 0\n");
    assert_eq!(e.located("tracks.txt"), "tracks.txt:5: expected 4 fields (frame feature dim value), found 3");
}
