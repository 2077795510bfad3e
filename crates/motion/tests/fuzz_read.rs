//! Hostile input for the record readers and the processing (issue 8): property tests that
//! feed the PEER `.AT2` reader, the two- and one-column readers, the number parser and
//! [`process`] with arbitrary text and with structured mutations of a small synthetic record.
//!
//! Every property: the call never panics; it returns `Ok` or an error with a non-empty
//! message (and a line within the text, when it names one); on `Ok` every value is finite.
//!
//! Generated inputs per property (`ProptestConfig::cases`):
//! - `at2_mutations`: 4000 mutated AT2 texts, each read and (when read) processed;
//! - `at2_arbitrary`: 3000 arbitrary byte strings (decoded leniently, as `read_series` does);
//! - `two_column_mutations`: 3000 mutated two-column texts, read and processed;
//! - `one_column_mutations`: 3000 mutated one-column texts with hostile steps, read and
//!   processed;
//! - `parse_number_arbitrary`: 5000 arbitrary tokens;
//! - `process_hostile_options`: 2000 series with hostile processing options.
//!
//! Failures are recorded in `proptest-regressions/fuzz_read.txt` (relative to this crate);
//! each defect found has a named regression test at the end of this file.

use geosph_motion::read::{parse_at2, parse_number, parse_one_column, parse_two_column};
use geosph_motion::{
    Accelerogram, Baseline, MotionError, Processing, RawSeries, ReadError, Scaling, Site, Units,
    process,
};
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;
use std::path::Path;

/// `GEOSPH_FUZZ_MULTIPLIER` (a whole number, default 1) multiplies the cases for a longer
/// campaign.
fn config(cases: u32) -> ProptestConfig {
    let k: u32 = std::env::var("GEOSPH_FUZZ_MULTIPLIER")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1);
    ProptestConfig {
        cases: cases.saturating_mul(k.max(1)),
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(
            "proptest-regressions/fuzz_read.txt",
        ))),
        ..ProptestConfig::default()
    }
}

/// A synthetic PEER record: four header lines, then 40 values at 0.01 s, five per line.
fn synthetic_at2() -> String {
    let mut t = String::from(
        "PEER NGA STRONG MOTION DATABASE RECORD\n\
         SYNTHETIC 1/1/2000, STATION, 0\n\
         ACCELERATION TIME SERIES IN UNITS OF G\n\
         NPTS=   40, DT=   .0100 SEC\n",
    );
    for k in 0..40 {
        let x = k as f64 * 0.01;
        t.push_str(&format!(
            "  {:.7E}",
            0.2 * (-3.0 * x).exp() * (30.0 * x).sin()
        ));
        if k % 5 == 4 {
            t.push('\n');
        }
    }
    t
}

fn synthetic_two_column() -> String {
    let mut t = String::from("# synthetic\ntime, acc\n");
    for k in 0..30 {
        t.push_str(&format!(
            "{:.3}, {:.6}\n",
            k as f64 * 0.005,
            (k as f64).sin()
        ));
    }
    t
}

fn synthetic_one_column() -> String {
    let mut t = String::from("# dt = 0.01\n");
    for k in 0..30 {
        t.push_str(&format!("{:.5e}", (0.3 * k as f64).cos()));
        t.push(if k % 3 == 2 { '\n' } else { ' ' });
    }
    t
}

/// Hostile tokens: numbers at the edges of f64, non-numbers, separators.
const TOKENS: &[&str] = &[
    "-1",
    "0",
    "-0",
    "1e308",
    "-1e308",
    "1e309",
    "1e-308",
    "5e-324",
    "nan",
    "NaN",
    "inf",
    "-inf",
    "18446744073709551616",
    "999999999",
    "1000000000",
    "4000",
    "3.5",
    ".01",
    "1D+00",
    "1.5d-3",
    "E",
    "e5",
    ".",
    "-",
    "+",
    "",
    ",",
    "=",
    "NPTS",
    "DT",
    "NPTS=",
    "DT=",
    "NPTS= 3, DT= .01",
    "SEC",
    "\u{0}",
    "\u{FEFF}",
    "é",
    "\r",
    "\t",
    "#",
    ";",
];

/// One structured change of a text.
#[derive(Debug, Clone)]
enum Mutation {
    /// Delete line `k` (modulo the number of lines).
    DeleteLine(usize),
    /// Duplicate line `k`.
    DuplicateLine(usize),
    /// Truncate the text at byte `k` (modulo the length, on a character boundary).
    Truncate(usize),
    /// Replace token `t` of line `k` by a hostile token.
    ReplaceToken(usize, usize, usize),
    /// Insert a line made of hostile tokens before line `k`.
    InsertLine(usize, Vec<usize>),
    /// Swap lines `a` and `b`.
    SwapLines(usize, usize),
    /// Replace token `t` of line `k` by a number.
    ReplaceNumber(usize, usize, f64),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        any::<usize>().prop_map(Mutation::DeleteLine),
        any::<usize>().prop_map(Mutation::DuplicateLine),
        any::<usize>().prop_map(Mutation::Truncate),
        (any::<usize>(), any::<usize>(), 0..TOKENS.len())
            .prop_map(|(k, t, w)| Mutation::ReplaceToken(k, t, w)),
        (any::<usize>(), prop::collection::vec(0..TOKENS.len(), 0..5))
            .prop_map(|(k, w)| Mutation::InsertLine(k, w)),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        (any::<usize>(), any::<usize>(), any::<f64>())
            .prop_map(|(k, t, v)| Mutation::ReplaceNumber(k, t, v)),
    ]
}

/// Applies `m` to `text` (line structure kept with `\n`).
fn apply(text: &str, m: &Mutation) -> String {
    let mut lines: Vec<String> = text.split('\n').map(str::to_string).collect();
    let n = lines.len().max(1);
    let replace_token = |line: &str, t: usize, with: &str| -> String {
        let words: Vec<&str> = line.split_whitespace().collect();
        if words.is_empty() {
            return with.to_string();
        }
        let t = t % words.len();
        words
            .iter()
            .enumerate()
            .map(|(i, w)| if i == t { with } else { w })
            .collect::<Vec<_>>()
            .join(" ")
    };
    match m {
        Mutation::DeleteLine(k) => {
            if !lines.is_empty() {
                lines.remove(k % n);
            }
        }
        Mutation::DuplicateLine(k) => {
            if !lines.is_empty() {
                let l = lines[k % n].clone();
                lines.insert(k % n, l);
            }
        }
        Mutation::Truncate(k) => {
            let mut cut = if text.is_empty() { 0 } else { k % text.len() };
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            return text[..cut].to_string();
        }
        Mutation::ReplaceToken(k, t, w) => {
            if !lines.is_empty() {
                lines[k % n] = replace_token(&lines[k % n], *t, TOKENS[*w]);
            }
        }
        Mutation::ReplaceNumber(k, t, v) => {
            if !lines.is_empty() {
                lines[k % n] = replace_token(&lines[k % n], *t, &format!("{v:e}"));
            }
        }
        Mutation::InsertLine(k, words) => {
            let l: Vec<&str> = words.iter().map(|&w| TOKENS[w]).collect();
            lines.insert(k % (lines.len() + 1), l.join(" "));
        }
        Mutation::SwapLines(a, b) => {
            if !lines.is_empty() {
                lines.swap(a % n, b % n);
            }
        }
    }
    lines.join("\n")
}

fn mutated(base: String) -> impl Strategy<Value = String> {
    prop::collection::vec(mutation(), 1..5).prop_map(move |ms| {
        let mut t = base.clone();
        for m in &ms {
            t = apply(&t, m);
        }
        t
    })
}

/// A read error is usable: a non-empty message and, when it names a line, a line of the text.
fn check_read_error(e: &ReadError, text: &str) -> Result<(), TestCaseError> {
    prop_assert!(!e.message.trim().is_empty(), "empty message: {e:?}");
    prop_assert!(!e.to_string().is_empty());
    if let Some(l) = e.line {
        let lines = text.split('\n').count().max(1);
        prop_assert!(l >= 1 && l <= lines, "line {l} of {lines}: {e}");
    }
    if let Some(c) = e.column {
        prop_assert!(c >= 1, "column {c}: {e}");
    }
    Ok(())
}

/// A series read successfully holds finite values at a positive finite step.
fn check_series(r: &RawSeries) -> Result<(), TestCaseError> {
    prop_assert!(r.dt > 0.0 && r.dt.is_finite(), "dt = {}", r.dt);
    prop_assert!(!r.values.is_empty());
    prop_assert!(r.values.iter().all(|v| v.is_finite()), "non-finite value");
    Ok(())
}

/// Processes a series read successfully with the default options: a record of finite values
/// or an error with a message.
fn check_processing(r: RawSeries, p: &Processing) -> Result<(), TestCaseError> {
    let acc = Accelerogram::from_raw(r, Units::G);
    check_process_result(process(&acc, p))
}

fn check_process_result(
    r: Result<geosph_motion::Record, MotionError>,
) -> Result<(), TestCaseError> {
    match r {
        Ok(rec) => {
            prop_assert!(rec.dt() > 0.0 && rec.dt().is_finite());
            for s in [rec.acceleration(), rec.velocities(), rec.displacement()] {
                prop_assert!(s.iter().all(|v| v.is_finite()), "non-finite record");
            }
            let m = rec.metrics();
            prop_assert!(m.pga.value.is_finite() && m.pgv.value.is_finite());
        }
        Err(e) => prop_assert!(!e.to_string().trim().is_empty()),
    }
    Ok(())
}

proptest! {
    #![proptest_config(config(4000))]
    #[test]
    fn at2_mutations(text in mutated(synthetic_at2())) {
        match parse_at2(&text, Path::new("fuzz.AT2")) {
            Ok(r) => {
                check_series(&r)?;
                check_processing(r, &Processing::default())?;
            }
            Err(e) => check_read_error(&e, &text)?,
        }
    }
}

proptest! {
    #![proptest_config(config(3000))]
    #[test]
    fn at2_arbitrary(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        match parse_at2(&text, Path::new("fuzz.AT2")) {
            Ok(r) => check_series(&r)?,
            Err(e) => check_read_error(&e, &text)?,
        }
        for parse in [parse_two_column, |t: &str, s: &Path| parse_one_column(t, s, 0.01)] {
            match parse(&text, Path::new("fuzz.txt")) {
                Ok(r) => check_series(&r)?,
                Err(e) => check_read_error(&e, &text)?,
            }
        }
    }
}

proptest! {
    #![proptest_config(config(3000))]
    #[test]
    fn two_column_mutations(text in mutated(synthetic_two_column())) {
        match parse_two_column(&text, Path::new("fuzz.txt")) {
            Ok(r) => {
                check_series(&r)?;
                check_processing(r, &Processing::default())?;
            }
            Err(e) => check_read_error(&e, &text)?,
        }
    }
}

/// Time steps from ordinary to hostile.
fn hostile_dt() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.01),
        Just(0.0),
        Just(-0.01),
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::MIN_POSITIVE),
        Just(5e-324),
        Just(1e-300),
        Just(1e300),
        Just(f64::MAX),
        any::<f64>(),
    ]
}

proptest! {
    #![proptest_config(config(3000))]
    #[test]
    fn one_column_mutations(text in mutated(synthetic_one_column()), dt in hostile_dt()) {
        match parse_one_column(&text, Path::new("fuzz.txt"), dt) {
            Ok(r) => {
                check_series(&r)?;
                check_processing(r, &Processing::default())?;
            }
            Err(e) => check_read_error(&e, &text)?,
        }
    }
}

proptest! {
    #![proptest_config(config(5000))]
    #[test]
    fn parse_number_arbitrary(token in prop_oneof![
        "\\PC{0,30}",
        "[-+.0-9eEdD]{0,30}",
        (0..TOKENS.len()).prop_map(|k| TOKENS[k].to_string()),
    ]) {
        if let Some(v) = parse_number(&token) {
            prop_assert!(v.is_finite(), "{token:?} gave {v}");
        }
    }
}

/// Processing options from ordinary to hostile.
fn hostile_processing() -> impl Strategy<Value = Processing> {
    let f = || {
        prop_oneof![
            Just(0.0),
            Just(0.02),
            Just(0.5),
            Just(-1.0),
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(1e300),
            Just(5e-324),
            any::<f64>(),
        ]
    };
    (
        prop_oneof![
            Just(Baseline::None),
            Just(Baseline::Linear),
            Just(Baseline::Quadratic)
        ],
        f(),
        f(),
        prop::option::of(f()),
        prop_oneof![
            f().prop_map(Scaling::Factor),
            f().prop_map(Scaling::TargetPga)
        ],
        prop_oneof![Just(Site::Outcrop), Just(Site::Within)],
    )
        .prop_map(
            |(baseline, taper, padding, lowpass, scaling, site)| Processing {
                baseline,
                taper,
                padding,
                lowpass,
                scaling,
                site,
            },
        )
}

proptest! {
    #![proptest_config(config(2000))]
    #[test]
    fn process_hostile_options(
        dt in hostile_dt(),
        values in prop::collection::vec(
            prop_oneof![any::<f64>(), -1.0..1.0, Just(0.0), Just(1e308)], 0..60),
        p in hostile_processing(),
    ) {
        check_process_result(process(&Accelerogram::new(dt, values), &p))?;
    }
}

// Regression tests: one per defect the properties found.

/// A step of 1e-300 s with the default 5 s of padding asked for 5e300 samples: `process`
/// overflowed the vector's capacity (a panic) or, for smaller excesses, tried to allocate
/// gigabytes. Refused now with the sample count.
#[test]
fn regression_tiny_dt_with_padding_is_refused() {
    let text = synthetic_at2().replace("DT=   .0100", "DT= 1e-300");
    let r = parse_at2(&text, Path::new("x.AT2")).unwrap();
    let e = process(&Accelerogram::from_raw(r, Units::G), &Processing::default()).unwrap_err();
    let m = e.to_string();
    assert!(m.contains("samples") && m.contains("padding"), "{m}");
    // Ten million samples and beyond, however reached.
    let acc = Accelerogram::new(0.01, vec![0.0, 1.0, 0.0]);
    let p = Processing {
        padding: 1e6,
        ..Processing::default()
    };
    assert!(process(&acc, &p).is_err());
}

/// Values near the largest f64 overflowed the trapezoidal integration: `process` returned a
/// record of infinite velocity. Refused now, naming the sample.
#[test]
fn regression_huge_values_do_not_give_an_infinite_record() {
    let acc = Accelerogram::new(0.5, vec![1e308, 1e308, 1e308, -1e308]);
    let e = process(&acc, &Processing::none()).unwrap_err();
    assert!(e.to_string().contains("overflows at sample"), "{e}");
}

/// A two-column series spanning from -1e308 s to 1e308 s had an infinite time step and was
/// accepted. Refused now at the last line.
#[test]
fn regression_two_column_infinite_time_step_is_refused() {
    let e = parse_two_column("-1e308 1\n1e308 2\n", Path::new("t.txt")).unwrap_err();
    assert_eq!(e.line, Some(2), "{e}");
    assert!(e.message.contains("finite time step"), "{e}");
}

/// NPTS up to a billion was trusted for the initial allocation (8 GB before a value was read).
/// The capacity is bounded by the text now; the mismatch is reported as before.
#[test]
fn regression_huge_npts_does_not_preallocate() {
    let text = synthetic_at2().replace("NPTS=   40", "NPTS= 999999999");
    let e = parse_at2(&text, Path::new("x.AT2")).unwrap_err();
    assert!(e.message.contains("NPTS mismatch"), "{e}");
}
