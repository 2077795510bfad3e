//! Malformed record files give errors that name the file and the line (issue 5, AT2
//! verification): missing header, NPTS mismatch, non-numeric values, empty files.

mod common;

use geosph_motion::read::read_series;
use geosph_motion::{Format, MotionError};
use std::path::Path;

const HEADER: &str = "PEER NGA STRONG MOTION DATABASE RECORD\nLoma Prieta, 10/18/1989, Test, 0\nACCELERATION TIME SERIES IN UNITS OF G\n";

/// Writes `text` into a file `name` of a fresh folder and reads it as `format`; returns the
/// error message and the error, with the path it was written to.
fn fail(name: &str, text: &str, format: Format) -> (String, MotionError, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, text).unwrap();
    let e = read_series(&path, format).expect_err("a malformed file was accepted");
    (e.to_string(), e, path)
}

fn line_of(e: &MotionError) -> Option<usize> {
    match e {
        MotionError::Read(r) => r.line,
        _ => None,
    }
}

#[test]
fn a_missing_header_names_the_first_data_line() {
    let text = format!("{HEADER}  .1E-02  .2E-02\n  .3E-02\n");
    let (m, e, path) = fail("noheader.AT2", &text, Format::At2);
    assert!(m.starts_with(&format!("{}:4:", path.display())), "{m}");
    assert!(m.contains("missing header"), "{m}");
    assert_eq!(line_of(&e), Some(4));
    // Only header lines, no NPTS anywhere.
    let (m, _, _) = fail("short.AT2", HEADER, Format::At2);
    assert!(
        m.contains("missing header") && m.contains("short.AT2:3:"),
        "{m}"
    );
}

#[test]
fn an_npts_mismatch_names_the_header_and_the_data() {
    let text = format!("{HEADER}NPTS=      4, DT=   .0050 SEC,\n  .1E-02  .2E-02\n  .3E-02\n");
    let (m, e, path) = fail("few.AT2", &text, Format::At2);
    assert!(m.starts_with(&format!("{}:6:", path.display())), "{m}");
    assert!(
        m.contains("NPTS = 4") && m.contains("3 values") && m.contains("line 4"),
        "{m}"
    );
    assert_eq!(line_of(&e), Some(6));
    let text = format!("{HEADER}NPTS=      2, DT=   .0050 SEC,\n  .1E-02  .2E-02\n  .3E-02\n");
    let (m, _, path) = fail("many.AT2", &text, Format::At2);
    assert!(m.starts_with(&format!("{}:6:3:", path.display())), "{m}");
    assert!(m.contains("NPTS mismatch"), "{m}");
}

#[test]
fn a_non_numeric_value_names_line_and_column() {
    let text = format!(
        "{HEADER}NPTS=      4  DT=   .0050 SEC\r\n  .1E-02  .2E-02\r\n  .3E-02  x.4E-02\r\n"
    );
    let (m, _, path) = fail("text.AT2", &text, Format::At2);
    assert!(m.starts_with(&format!("{}:6:11:", path.display())), "{m}");
    assert!(m.contains("`x.4E-02` is not a number"), "{m}");
    let (m, _, _) = fail("nan.AT2", &text.replace("x.4E-02", "NaN"), Format::At2);
    assert!(m.contains(":6:11:") && m.contains("`NaN`"), "{m}");
    let (m, _, _) = fail("b.txt", "0 1\n0.01 2\n0.02 abc\n", Format::TwoColumn);
    assert!(m.contains("b.txt:3:6:") && m.contains("`abc`"), "{m}");
    let (m, _, _) = fail("c.txt", "1\n2\n3 4 z\n", Format::OneColumn { dt: 0.01 });
    assert!(m.contains("c.txt:3:5:") && m.contains("`z`"), "{m}");
}

#[test]
fn bad_header_values_are_named() {
    let text = format!("{HEADER}NPTS=   abc, DT=   .0050 SEC\n 1\n");
    let (m, _, _) = fail("npts.AT2", &text, Format::At2);
    assert!(m.contains("npts.AT2:4:") && m.contains("NPTS"), "{m}");
    let text = format!("{HEADER}NPTS=   1, DT=   -.0050 SEC\n 1\n");
    let (m, _, _) = fail("dt.AT2", &text, Format::At2);
    assert!(
        m.contains("dt.AT2:4:") && m.contains("DT must be > 0"),
        "{m}"
    );
    let text = format!("{HEADER}NPTS=   1.5, DT=   .0050 SEC\n 1\n");
    let (m, _, _) = fail("frac.AT2", &text, Format::At2);
    assert!(
        m.contains("frac.AT2:4:") && m.contains("whole number"),
        "{m}"
    );
}

#[test]
fn empty_files_are_refused() {
    for (name, format) in [
        ("empty.AT2", Format::At2),
        ("empty.txt", Format::TwoColumn),
        ("empty1.txt", Format::OneColumn { dt: 0.01 }),
    ] {
        for text in ["", "\n  \r\n"] {
            let (m, e, path) = fail(name, text, format);
            assert!(m.starts_with(&format!("{}:1:", path.display())), "{m}");
            assert!(m.contains("empty") || m.contains("no data"), "{m}");
            assert_eq!(line_of(&e), Some(1));
        }
    }
}

#[test]
fn a_missing_file_is_named() {
    let e = read_series(Path::new("no/such/file.AT2"), Format::At2).unwrap_err();
    assert_eq!(e.to_string(), "no/such/file.AT2: record file not found");
}

#[test]
fn a_real_record_with_a_wrong_npts_is_refused_at_its_last_line() {
    let Some(records) = common::records() else {
        return;
    };
    let (e, path) = &records[0];
    let text = std::fs::read_to_string(path).unwrap();
    let wrong = text.replacen(&format!("NPTS=   {}", e.npts), "NPTS=   7996", 1);
    assert_ne!(wrong, text);
    let (m, err, _) = fail(e.file, &wrong, Format::At2);
    // CLS000: 7995 values on lines 5..=1603 (line 1604 holds only spaces).
    assert_eq!(line_of(&err), Some(1603), "{m}");
    assert!(
        m.contains("NPTS = 7996") && m.contains("7995 values"),
        "{m}"
    );
}
