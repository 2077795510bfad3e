//! The `[motion]` keys of a recorded accelerogram (`type = "record"`): defaults, every check,
//! and errors at file:line:column and key.

use geosph_io::motion_spec::{
    RecordSpec, SpecSource, build_record_with, check_spec, parse_record_spec,
};
use geosph_motion::{Component, STANDARD_GRAVITY, Scaling, Site, VelocityHistory};
use std::path::{Path, PathBuf};

use geosph_testdata::records_path;

/// A fresh folder under the system's temporary folder, removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new(tag: &str) -> Self {
        let p =
            std::env::temp_dir().join(format!("geosph-motion-spec-{}-{tag}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        TempDir(p)
    }

    fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn case(motion: &str) -> String {
    format!(
        "[domain]\nx = [0.0, 1.0]\ny = [0.0, 1.0]\nspacing = 0.5\n\n[motion]\ntype = \"record\"\n{motion}\n\n[[stage]]\nkind = \"dynamic\"\nduration = 1.0\n"
    )
}

fn spec(text: &str) -> RecordSpec {
    parse_record_spec(text, Path::new("case.toml")).unwrap()
}

/// The error message of a case whose record motion is refused.
fn refused(motion: &str, base_dir: &Path, f_max: Option<f64>, search: Option<&str>) -> String {
    let text = case(motion);
    let src = SpecSource::new(&text, Path::new("case.toml"), base_dir);
    match parse_record_spec(&text, Path::new("case.toml"))
        .and_then(|s| build_record_with(&s, &src, f_max, search))
    {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn defaults_follow_theory_6_6() {
    let text = case("file = \"a.AT2\"");
    let s = spec(&text);
    let src = SpecSource::new(&text, Path::new("case.toml"), Path::new("."));
    let c = check_spec(&s, &src, None).unwrap();
    assert_eq!(c.format, geosph_motion::Format::At2);
    assert_eq!(c.units, geosph_motion::Units::G);
    assert_eq!(c.component, Component::Horizontal);
    assert_eq!(c.processing, geosph_motion::Processing::default());
    let text = case(
        "file = \"a.txt\"\ndt = 0.01\nunits = \"cm/s2\"\nbaseline = \"quadratic\"\nlowpass = \"auto\"\ntarget_pga = 0.5\nsite = \"within\"\ncomponent = \"vertical\"\ntaper = 0.05\npadding = 2",
    );
    let s = spec(&text);
    let src = SpecSource::new(&text, Path::new("case.toml"), Path::new("."));
    let c = check_spec(&s, &src, Some(12.5)).unwrap();
    assert_eq!(c.format, geosph_motion::Format::OneColumn { dt: 0.01 });
    assert_eq!(c.units, geosph_motion::Units::CentimetresPerSecondSquared);
    assert_eq!(c.component, Component::Vertical);
    let p = c.processing;
    assert_eq!(p.baseline, geosph_motion::Baseline::Quadratic);
    assert_eq!(p.lowpass, Some(12.5));
    assert_eq!(p.scaling, Scaling::TargetPga(0.5 * STANDARD_GRAVITY));
    assert_eq!((p.site, p.taper, p.padding), (Site::Within, 0.05, 2.0));
}

#[test]
fn a_real_record_is_found_along_the_search_path_and_scaled() {
    let Some(search) = records_path() else {
        return;
    };
    let text = case("file = \"RSN763_LOMAP_GIL067.AT2\"\ntarget_pga = 0.2\nlowpass = \"auto\"");
    let s = spec(&text);
    let empty = TempDir::new("empty");
    let src = SpecSource::new(&text, Path::new("case.toml"), empty.path());
    let (r, c) = build_record_with(&s, &src, Some(15.0), Some(&search)).unwrap();
    assert_eq!(c, Component::Horizontal);
    assert_eq!(r.record_points(), 7999);
    assert_eq!(r.len(), 7999 + 1000);
    assert_eq!(r.lowpass(), Some(15.0));
    let pga = r.metrics().pga.value;
    assert!((pga - 0.2 * STANDARD_GRAVITY).abs() < 1e-12, "{pga}");
    // Outcrop: the input velocity is half the recorded motion.
    assert_eq!(r.site(), Site::Outcrop);
    let t = 5.0;
    assert!((r.velocity(t) - 0.5 * r.motion_velocity(t)).abs() < 1e-15);
    assert!(r.source().ends_with("RSN763_LOMAP_GIL067.AT2"));
}

#[test]
fn a_text_series_next_to_the_case_file_is_read() {
    let dir = TempDir::new("text");
    let rows: String = (0..201)
        .map(|k| {
            format!(
                "{:.3} {:.6}\n",
                k as f64 * 0.01,
                (k as f64 * 0.1).sin() * 50.0
            )
        })
        .collect();
    std::fs::write(
        dir.path().join("two.txt"),
        format!("# t (s), a (cm/s2)\n{rows}"),
    )
    .unwrap();
    let text =
        case("file = \"two.txt\"\nunits = \"cm/s2\"\nbaseline = false\ntaper = 0\npadding = 0");
    let src = SpecSource::new(&text, Path::new("case.toml"), dir.path());
    let (r, _) = build_record_with(&spec(&text), &src, None, None).unwrap();
    assert_eq!(r.len(), 201);
    assert!((r.dt() - 0.01).abs() < 1e-12);
    assert!((r.metrics().pga.value - 0.5).abs() < 1e-3);
    let values: String = (0..100).map(|k| format!("{}\n", k % 7)).collect();
    std::fs::write(dir.path().join("one.dat"), values).unwrap();
    let text = case("file = \"one.dat\"\ndt = 0.02\nunits = \"m/s2\"\nscale = -2");
    let src = SpecSource::new(&text, Path::new("case.toml"), dir.path());
    let (r, _) = build_record_with(&spec(&text), &src, None, None).unwrap();
    assert_eq!(r.record_points(), 100);
    assert_eq!(r.scale(), -2.0);
}

#[test]
fn bad_values_are_refused_at_their_key() {
    let here = Path::new(".");
    for (motion, expected) in [
        (
            "file = \"a.AT2\"\nscale = 2\ntarget_pga = 0.3",
            "case.toml:10:14: `motion.target_pga`: give either `scale` or `target_pga`",
        ),
        (
            "file = \"a.AT2\"\ndt = 0.01",
            "case.toml:9:6: `motion.dt`: an AT2 record",
        ),
        (
            "file = \"a.txt\"\nformat = \"one-column\"\nunits = \"g\"",
            "case.toml:9:10: `motion.format`: a one-column series needs",
        ),
        (
            "file = \"a.txt\"",
            "`motion.units`: a text series needs its units",
        ),
        (
            "file = \"a.AT2\"\ntaper = 0.7",
            "case.toml:9:9: `motion.taper`: the tapered fraction",
        ),
        (
            "file = \"a.AT2\"\npadding = -1",
            "case.toml:9:11: `motion.padding`: must be >= 0 s",
        ),
        (
            "file = \"a.AT2\"\nlowpass = 0",
            "case.toml:9:11: `motion.lowpass`: must be > 0 Hz",
        ),
        (
            "file = \"a.AT2\"\nlowpass = \"auto\"",
            "case.toml:9:11: `motion.lowpass`: \"auto\" needs",
        ),
        (
            "file = \"a.AT2\"\nscale = 0",
            "case.toml:9:9: `motion.scale`: the scale factor must not be 0",
        ),
        (
            "file = \"a.AT2\"\ntarget_pga = -0.1",
            "case.toml:9:14: `motion.target_pga`: must be > 0 g",
        ),
        (
            "file = \"\"",
            "case.toml:8:8: `motion.file`: name the record file",
        ),
    ] {
        let m = refused(motion, here, None, None);
        assert!(m.contains(expected), "{motion}:\n{m}\nexpected: {expected}");
    }
}

#[test]
fn schema_errors_point_at_the_key() {
    let text = case("file = \"a.AT2\"\nscael = 2");
    let e = parse_record_spec(&text, Path::new("case.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("case.toml:9:9: `motion.scael`: unknown field `scael`"),
        "{e}"
    );
    let text = case("file = \"a.AT2\"\nunits = \"ft/s2\"");
    let e = parse_record_spec(&text, Path::new("case.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("case.toml:") && e.contains("ft/s2"), "{e}");
}

#[test]
fn a_missing_record_lists_where_it_was_looked_for() {
    let m = refused(
        "file = \"nowhere.AT2\"",
        Path::new("cases"),
        None,
        Some("m1:m2"),
    );
    assert!(
        m.starts_with("case.toml:8:8: `motion.file`: record `nowhere.AT2` not found"),
        "{m}"
    );
    for p in [
        "cases/nowhere.AT2",
        "m1/nowhere.AT2",
        "m2/nowhere.AT2",
        "GEOSPH_MOTION_PATH",
    ] {
        assert!(m.contains(p), "{m}");
    }
}

#[test]
fn a_malformed_record_is_reported_at_its_own_line() {
    let dir = TempDir::new("bad");
    std::fs::write(
        dir.path().join("bad.AT2"),
        "PEER\nX\nUNITS OF G\nNPTS=   3, DT= .01 SEC\n .1 .2\n .3 .4\n",
    )
    .unwrap();
    let m = refused("file = \"bad.AT2\"", dir.path(), None, None);
    let record = dir.path().join("bad.AT2");
    assert!(
        m.starts_with(&format!("{}:6:5: NPTS mismatch", record.display())),
        "{m}"
    );
    assert!(
        m.contains("(record named by `motion.file` at case.toml:8:8)"),
        "{m}"
    );
}
