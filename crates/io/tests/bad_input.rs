//! Bad input gets a clear error naming the file, line:column and key (issue 2, item 6): one
//! test per class of mistake.

mod common;

use geosph_io::plan::from_text;
use std::path::Path;

/// A small valid case; each test breaks one thing in it.
const GOOD: &str = r#"
[domain]
x = [0.0, 10.0]
y = [0.0, 5.0]
spacing = 0.5

[[material]]
name = "soil"
model = "linear-elastic"
density = 1800.0
young_modulus = 40e6
poisson_ratio = 0.35

[[region]]
material = "soil"
polygon = [[0.0, 0.0], [10.0, 0.0], [10.0, 3.0], [0.0, 5.0]]

[[stage]]
kind = "dynamic"
duration = 0.1

[[probe]]
name = "top"
position = [5.0, 4.0]
"#;

fn err(text: &str) -> String {
    match from_text(text, Path::new("case.toml"), Path::new("."), "case") {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

/// Asserts that `msg` points at the line of `needle` and contains every word.
fn assert_at(msg: &str, text: &str, needle: &str, words: &[&str]) {
    common::assert_at("case.toml", msg, text, needle, words)
}

#[test]
fn the_good_case_is_accepted() {
    let plan = from_text(GOOD, Path::new("case.toml"), Path::new("."), "case").unwrap();
    // 40 m² at 0.5 m spacing: 160 cells; centres exactly on the sloping top edge may fall on
    // either side, so the count matches the area to within the cells the edge cuts.
    let n = plan.model.lattice.occupied() as i64;
    assert!((n - 160).abs() <= 4, "{n}");
}

#[test]
fn unknown_key() {
    let t = GOOD.replace(
        "poisson_ratio = 0.35",
        "poisson_ratio = 0.35\npossion_ratio = 0.3",
    );
    let m = err(&t);
    assert_at(&m, &t, "possion_ratio", &["unknown field", "possion_ratio"]);
    let t = GOOD.replace("spacing = 0.5", "spacing = 0.5\nspaceing = 0.4");
    assert_at(
        &err(&t),
        &t,
        "spaceing",
        &["unknown field", "spaceing", "spacing"],
    );
}

#[test]
fn wrong_type() {
    let t = GOOD.replace("spacing = 0.5", "spacing = \"half a metre\"");
    assert_at(
        &err(&t),
        &t,
        "half a metre",
        &["`spacing`", "invalid type", "string", "f64"],
    );
}

#[test]
fn missing_value() {
    let t = GOOD.replace("young_modulus = 40e6\n", "");
    // The error points at the material table that lacks the key.
    let m = err(&t);
    assert!(m.contains("missing field `young_modulus`"), "{m}");
    assert!(m.starts_with("case.toml:"), "{m}");
    let t = GOOD.replace("duration = 0.1\n", "");
    assert!(err(&t).contains("missing field `duration`"));
}

#[test]
fn non_positive_density() {
    let t = GOOD.replace("density = 1800.0", "density = -5.0");
    assert_at(
        &err(&t),
        &t,
        "density = -5.0",
        &["material[1].density", "must be > 0", "-5"],
    );
}

#[test]
fn poisson_ratio_out_of_range() {
    for bad in ["0.5", "0.7", "-1.0"] {
        let t = GOOD.replace("poisson_ratio = 0.35", &format!("poisson_ratio = {bad}"));
        assert_at(
            &err(&t),
            &t,
            "poisson_ratio =",
            &["material[1].poisson_ratio", "(-1, 0.5)"],
        );
    }
}

#[test]
fn non_positive_spacing() {
    let t = GOOD.replace("spacing = 0.5", "spacing = 0.0");
    assert_at(
        &err(&t),
        &t,
        "spacing = 0.0",
        &["domain.spacing", "must be > 0"],
    );
    let t = GOOD.replace("spacing = 0.5", "spacing = nan");
    assert_at(&err(&t), &t, "spacing = nan", &["domain.spacing", "finite"]);
}

#[test]
fn empty_polygon() {
    let t = GOOD.replace(
        "polygon = [[0.0, 0.0], [10.0, 0.0], [10.0, 3.0], [0.0, 5.0]]",
        "polygon = [[0.0, 0.0], [5.0, 0.0], [10.0, 0.0]]",
    );
    assert_at(&err(&t), &t, "polygon =", &["region[1].polygon", "empty"]);
    let t = GOOD.replace(
        "polygon = [[0.0, 0.0], [10.0, 0.0], [10.0, 3.0], [0.0, 5.0]]",
        "polygon = []",
    );
    assert_at(&err(&t), &t, "polygon =", &["at least 3 vertices"]);
}

#[test]
fn self_intersecting_polygon() {
    let t = GOOD.replace(
        "polygon = [[0.0, 0.0], [10.0, 0.0], [10.0, 3.0], [0.0, 5.0]]",
        "polygon = [[0.0, 0.0], [10.0, 5.0], [10.0, 0.0], [0.0, 5.0]]",
    );
    assert_at(
        &err(&t),
        &t,
        "polygon =",
        &["region[1].polygon", "intersects itself"],
    );
}

#[test]
fn region_outside_the_domain() {
    let t = GOOD.replace(
        "polygon = [[0.0, 0.0], [10.0, 0.0], [10.0, 3.0], [0.0, 5.0]]",
        "rectangle = [[0.0, 0.0], [12.0, 5.0]]",
    );
    assert_at(
        &err(&t),
        &t,
        "rectangle =",
        &["region[1].rectangle", "outside the domain"],
    );
}

#[test]
fn probe_in_empty_space() {
    // Above the sloping surface (y = 3 at x = 10): no particle within one spacing.
    let t = GOOD.replace("position = [5.0, 4.0]", "position = [9.5, 4.8]");
    assert_at(
        &err(&t),
        &t,
        "position = [9.5",
        &["probe[1].position", "empty space"],
    );
}

#[test]
fn unknown_material_and_model() {
    let t = GOOD.replace("material = \"soil\"", "material = \"sand\"");
    assert_at(
        &err(&t),
        &t,
        "material = \"sand\"",
        &["unknown material `sand`", "soil"],
    );
    let t = GOOD.replace("model = \"linear-elastic\"", "model = \"hyperbolic\"");
    assert!(
        err(&t).contains("unknown variant `hyperbolic`"),
        "{}",
        err(&t)
    );
}

#[test]
fn missing_file() {
    let e = geosph_io::load(Path::new("no/such/case.toml")).unwrap_err();
    assert_eq!(e.to_string(), "no/such/case.toml: case file not found");
}

#[test]
fn saturated_material_needs_water_permeability_and_void_ratio() {
    let sat = GOOD.replace(
        "poisson_ratio = 0.35",
        "poisson_ratio = 0.35\nsaturated = true\npermeability = 1e-4\nvoid_ratio = 0.8",
    );
    // No [water] table.
    assert_at(
        &err(&sat),
        &sat,
        "saturated = true",
        &["material[1].saturated", "[water]"],
    );
    let with_water = format!("{sat}\n[water]\ntable = 5.0\n");
    assert!(from_text(&with_water, Path::new("case.toml"), Path::new("."), "case").is_ok());
    let t = with_water.replace("permeability = 1e-4\n", "");
    assert_at(&err(&t), &t, "saturated = true", &["permeability"]);
    let t = with_water.replace("void_ratio = 0.8\n", "");
    assert_at(&err(&t), &t, "saturated = true", &["void_ratio"]);
    let t = with_water.replace("permeability = 1e-4", "permeability = -1.0");
    assert_at(
        &err(&t),
        &t,
        "permeability = -1.0",
        &["material[1].permeability", ">= 0"],
    );
    let t = with_water.replace("table = 5.0", "table = 5.0\nbulk_modulus = 0.0");
    assert_at(
        &err(&t),
        &t,
        "bulk_modulus = 0.0",
        &["water.bulk_modulus", "> 0"],
    );
    // A dry material must not give a permeability.
    let t = GOOD.replace(
        "poisson_ratio = 0.35",
        "poisson_ratio = 0.35\npermeability = 1e-4",
    );
    assert_at(
        &err(&t),
        &t,
        "permeability = 1e-4",
        &["only used by a saturated material"],
    );
}

#[test]
fn a_volume_guard_of_one_or_less_is_refused() {
    // A factor of 1 or less would stop every saturated run at its first step.
    let t = format!("{GOOD}\n[guards]\nmax_volume_ratio = 0.8\n");
    let e = err(&t);
    assert_at(
        &e,
        &t,
        "max_volume_ratio",
        &["max_volume_ratio", "above 1", "0.8"],
    );
    let ok = format!("{GOOD}\n[guards]\nmax_volume_ratio = 0.0\n");
    let plan = from_text(&ok, Path::new("case.toml"), Path::new("."), "case").unwrap();
    assert_eq!(plan.model.guards.max_volume_ratio, 0.0);
}
