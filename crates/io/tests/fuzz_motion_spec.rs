//! Hostile `[motion]` tables and record files through geosph-io (issue 8): property tests of
//! `motion_spec::parse_record_spec`, `check_spec` and `build_record_with` on arbitrary text
//! and on structured mutations of record tables (AT2, two-column and one-column records in a
//! scratch folder; a mutated file name is missing: an error, not a panic), and of
//! `read_record_file` on mutated synthetic AT2 files.
//!
//! Every property: nothing panics; the result is a record or an [`InputError`] with a
//! non-empty message (and a location within the case text, when it points into it); a record
//! holds only finite values.
//!
//! Generated inputs per property (`ProptestConfig::cases`):
//! - `record_spec_mutations`: 3000 mutated `[motion]` tables, checked and built;
//! - `record_spec_arbitrary`: 2000 arbitrary texts;
//! - `record_file_mutations`: 1000 mutated AT2 files read from disk.
//!
//! Failures are recorded in `proptest-regressions/fuzz_motion_spec.txt` (relative to this
//! crate); each defect found has a named regression test at the end of this file.

mod fuzz_support;

use fuzz_support::*;
use geosph_io::motion_spec::{
    SpecSource, build_record_with, check_spec, parse_record_spec, read_record_file,
};
use proptest::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

const SEEDS: &[&str] = &[
    "[motion]\ntype = \"record\"\nfile = \"rec.AT2\"\ntarget_pga = 0.3\nlowpass = \"auto\"\n",
    "[motion]\ntype = \"record\"\nfile = \"rec.AT2\"\nscale = -2.0\nsite = \"within\"\n\
     taper = 0.05\npadding = 2.0\nbaseline = \"quadratic\"\nlowpass = 12.5\ncomponent = \"vertical\"\n",
    "[motion]\ntype = \"record\"\nfile = \"rec.txt\"\nformat = \"two-column\"\nunits = \"m/s2\"\n\
     baseline = false\n",
    "[motion]\ntype = \"record\"\nfile = \"rec1.txt\"\nformat = \"one-column\"\ndt = 0.01\n\
     units = \"cm/s2\"\npadding = 0.0\ntaper = 0.0\n",
];

const KEYS: &[&str] = &[
    "type",
    "file",
    "format",
    "dt",
    "units",
    "component",
    "scale",
    "target_pga",
    "site",
    "taper",
    "padding",
    "baseline",
    "lowpass",
];

const REGRESSIONS: &str = "proptest-regressions/fuzz_motion_spec.txt";

fn dir() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| scratch("fuzz_motion_spec"))
}

fn check_record(r: &geosph_io::motion_spec::geosph_motion::Record) -> Result<(), TestCaseError> {
    prop_assert!(r.dt() > 0.0 && r.dt().is_finite());
    for s in [r.acceleration(), r.velocities(), r.displacement()] {
        prop_assert!(s.iter().all(|v| v.is_finite()), "non-finite record");
    }
    prop_assert!(r.scale().is_finite());
    if let Some(f) = r.lowpass() {
        prop_assert!(f > 0.0 && f.is_finite());
    }
    Ok(())
}

fn check(text: &str, f_max: Option<f64>) -> Result<(), TestCaseError> {
    let file = Path::new("fuzz.toml");
    let spec = match parse_record_spec(text, file) {
        Ok(s) => s,
        Err(e) => return check_error(&e, text),
    };
    let src = SpecSource::new(text, file, dir());
    match check_spec(&spec, &src, f_max) {
        Ok(c) => {
            let p = c.processing;
            prop_assert!(p.taper.is_finite() && p.padding.is_finite());
        }
        Err(e) => check_error(&e, text)?,
    }
    match build_record_with(&spec, &src, f_max, None) {
        Ok((r, _)) => check_record(&r)?,
        // Errors in the record file point into that file, not the case text.
        Err(e) if e.file != file => prop_assert!(!e.message.trim().is_empty(), "{e:?}"),
        Err(e) => check_error(&e, text)?,
    }
    Ok(())
}

fn f_max() -> impl Strategy<Value = Option<f64>> {
    prop_oneof![
        Just(None),
        Just(Some(10.0)),
        Just(Some(0.0)),
        Just(Some(f64::INFINITY)),
        Just(Some(f64::NAN)),
        Just(Some(1e300)),
        Just(Some(5e-324)),
    ]
}

proptest! {
    #![proptest_config(config(3000, REGRESSIONS))]
    #[test]
    fn record_spec_mutations(text in mutated(SEEDS), f in f_max()) {
        check(&text, f)?;
    }
}

proptest! {
    #![proptest_config(config(2000, REGRESSIONS))]
    #[test]
    fn record_spec_arbitrary(text in arbitrary_text(KEYS), f in f_max()) {
        check(&text, f)?;
    }
}

fn at2_seed() -> &'static [&'static str] {
    static SEED: OnceLock<Vec<&'static str>> = OnceLock::new();
    SEED.get_or_init(|| vec![String::leak(synthetic_at2(50, 0.01))])
}

proptest! {
    #![proptest_config(config(1000, REGRESSIONS))]
    #[test]
    fn record_file_mutations(
        text in mutated(at2_seed()),
        units in prop::option::of(prop_oneof![
            Just(geosph_motion::Units::G),
            Just(geosph_motion::Units::CentimetresPerSecondSquared),
        ]),
    ) {
        let path = dir().join("mutated.AT2");
        std::fs::write(&path, &text).unwrap();
        match read_record_file(&path, units, None) {
            Ok(acc) => {
                prop_assert!(acc.dt > 0.0 && acc.dt.is_finite());
                prop_assert!(acc.acceleration.iter().all(|v| v.is_finite()));
            }
            Err(e) => check_error(&e, &text)?,
        }
    }
}

/// The unmutated seeds build.
#[test]
fn seeds_are_valid() {
    for s in SEEDS {
        let spec = parse_record_spec(s, Path::new("seed.toml")).unwrap();
        let src = SpecSource::new(s, Path::new("seed.toml"), dir());
        let (r, _) =
            build_record_with(&spec, &src, Some(10.0), None).unwrap_or_else(|e| panic!("{e}"));
        check_record(&r).unwrap();
    }
}

// Regression tests: one per defect found.

/// A padding of 1e300 s (or a tiny one-column step) asked `process` for more samples than
/// fit in memory (a capacity overflow, or an allocation of gigabytes). Refused now with an
/// error at the record's key.
#[test]
fn regression_huge_padding_is_refused() {
    let text = SEEDS[0].replace("target_pga = 0.3", "padding = 1e300");
    let spec = parse_record_spec(&text, Path::new("c.toml")).unwrap();
    let src = SpecSource::new(&text, Path::new("c.toml"), dir());
    let e = build_record_with(&spec, &src, Some(10.0), None).unwrap_err();
    assert!(e.to_string().contains("samples"), "{e}");
    let text = SEEDS[3]
        .replace("dt = 0.01", "dt = 5e-324")
        .replace("padding = 0.0", "padding = 5.0");
    let spec = parse_record_spec(&text, Path::new("c.toml")).unwrap();
    let src = SpecSource::new(&text, Path::new("c.toml"), dir());
    let e = build_record_with(&spec, &src, None, None).unwrap_err();
    assert!(e.to_string().contains("samples"), "{e}");
}
