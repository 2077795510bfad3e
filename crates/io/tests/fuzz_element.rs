//! Hostile element-test specs (issue 8): property tests of `element_spec::from_text` and
//! `element_spec::parse_strain_path` on arbitrary text and on structured mutations of the
//! specs in `cases/element/` (delete, duplicate or swap lines, truncate, replace a value by a
//! hostile token or number, insert key lines and headers, swap sections). Specs that validate
//! are run by the driver for their first 20 steps (at the spec's increments).
//!
//! Every property: parsing and validation never panic; they return a plan or an
//! [`InputError`] with a non-empty message (and a location within the text, when it names
//! one); a plan holds only finite values; the capped driver run does not panic.
//!
//! Generated inputs per property (`ProptestConfig::cases`):
//! - `element_mutations`: 3000 mutated specs (each valid one run for up to 20 steps);
//! - `element_arbitrary`: 2000 arbitrary texts;
//! - `strain_path_mutations`: 3000 mutated strain-path CSV texts.
//!
//! Failures are recorded in `proptest-regressions/fuzz_element.txt` (relative to this crate);
//! each defect found has a named regression test at the end of this file.

mod fuzz_support;

use fuzz_support::*;
use geosph_io::element_spec::{ElementPlan, from_text, parse_strain_path};
use geosph_materials::element::Test;
use proptest::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The shipped element specs, and a strain-path spec reading `path.csv` of the scratch folder.
const SEEDS: &[&str] = &[
    include_str!("../../../cases/element/clay_mcc_undrained_triaxial.toml"),
    include_str!("../../../cases/element/liquefiable_cyclic_simple_shear.toml"),
    include_str!("../../../cases/element/liquefiable_sf_cyclic_simple_shear.toml"),
    include_str!("../../../cases/element/toyoura_drained_triaxial.toml"),
    include_str!("../../../cases/element/toyoura_drained_triaxial_loose.toml"),
    include_str!("../../../cases/element/toyoura_undrained_triaxial.toml"),
    include_str!("../../../cases/element/toyoura_undrained_triaxial_high_p.toml"),
    "[material]\nmodel = \"linear-elastic\"\nyoung_modulus = 50e6\npoisson_ratio = 0.3\n\n\
     [initial]\np = 100e3\n\n[test]\ntype = \"strain-path\"\nfile = \"path.csv\"\n",
    "[material]\nmodel = \"mcc\"\nkappa = 0.02\nlambda = 0.13\nM = 1.0\nvoid_ratio = 0.7\n\n\
     [initial]\nstress = [80e3, 100e3, 80e3, 5e3]\nocr = 2.0\n\n[test]\ntype = \"simple-shear\"\n\
     drainage = \"drained\"\ncontrol = \"strain\"\ngamma_amplitude = 0.01\ncycles = 2\n\
     gamma_increment = 1e-3\n",
];

const STRAIN_PATH: &str = "# strain increments\ndeps_xx,deps_yy,deps_zz,deps_xy\n0,1e-4,0,0\n0,1e-4,0,1e-5\n-1e-5,1e-4,-1e-5,0\n";
const STRAIN_SEEDS: &[&str] = &[STRAIN_PATH];

const KEYS: &[&str] = &[
    "model",
    "G0",
    "nu",
    "M",
    "c",
    "lambda_c",
    "e_c_ref",
    "xi",
    "m",
    "h0",
    "c_h",
    "n_b",
    "A0",
    "n_d",
    "z_max",
    "c_z",
    "void_ratio",
    "kappa",
    "lambda",
    "phi",
    "ocr",
    "young_modulus",
    "poisson_ratio",
    "p",
    "stress",
    "type",
    "drainage",
    "axial_strain",
    "steps",
    "control",
    "csr",
    "gamma_amplitude",
    "cycles",
    "max_shear_strain",
    "steps_per_cycle",
    "gamma_increment",
    "max_steps",
    "file",
    "x",
    "c_l",
];

const REGRESSIONS: &str = "proptest-regressions/fuzz_element.txt";

/// Steps of a capped driver run.
const MAX_RUN_STEPS: usize = 20;

fn dir() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| scratch("fuzz_element"))
}

fn check_plan(plan: &ElementPlan) -> Result<(), TestCaseError> {
    let debug = format!("{:?}", plan.test);
    if let Some(at) = non_finite_at(&debug) {
        prop_assert!(false, "non-finite value in the element test: ...{at}...");
    }
    Ok(())
}

/// Runs the first [`MAX_RUN_STEPS`] steps of the test (at the spec's increments): the driver
/// must not panic (an error is fine).
fn run_capped(plan: &ElementPlan) {
    let mut test = plan.test.clone();
    match &mut test.test {
        Test::Triaxial {
            steps,
            axial_strain,
            ..
        } => {
            // The first steps of the spec's loading, at its strain increment.
            if *steps > MAX_RUN_STEPS {
                *axial_strain *= MAX_RUN_STEPS as f64 / *steps as f64;
                *steps = MAX_RUN_STEPS;
            }
        }
        Test::SimpleShear { max_steps, .. } => *max_steps = (*max_steps).min(MAX_RUN_STEPS),
        Test::StrainPath { increments } => increments.truncate(MAX_RUN_STEPS),
    }
    let _ = test.run();
}

fn check(text: &str) -> Result<(), TestCaseError> {
    match from_text(text, Path::new("fuzz.toml"), dir()) {
        Ok(plan) => {
            check_plan(&plan)?;
            run_capped(&plan);
        }
        Err(e) => check_error(&e, text)?,
    }
    Ok(())
}

proptest! {
    #![proptest_config(config(3000, REGRESSIONS))]
    #[test]
    fn element_mutations(text in mutated(SEEDS)) {
        check(&text)?;
    }
}

proptest! {
    #![proptest_config(config(2000, REGRESSIONS))]
    #[test]
    fn element_arbitrary(text in arbitrary_text(KEYS)) {
        check(&text)?;
    }
}

proptest! {
    #![proptest_config(config(3000, REGRESSIONS))]
    #[test]
    fn strain_path_mutations(text in prop_oneof![
        mutated(STRAIN_SEEDS),
        arbitrary_text(&["deps_xx", "deps_yy"]),
    ]) {
        match parse_strain_path(&text, Path::new("path.csv")) {
            Ok(v) => {
                prop_assert!(!v.is_empty());
                for s in &v {
                    prop_assert!(s.to_array().iter().all(|x| x.is_finite()), "{s:?}");
                }
            }
            Err(e) => check_error(&e, &text)?,
        }
    }
}

/// The unmutated seeds validate and run.
#[test]
fn seeds_are_valid() {
    for s in SEEDS {
        let plan = from_text(s, Path::new("seed.toml"), dir()).unwrap_or_else(|e| panic!("{e}"));
        check_plan(&plan).unwrap();
        run_capped(&plan);
    }
}

// Regression tests: one per defect found.

/// SANISAND with G0 = 5e-324 under stress-controlled simple shear: the elastic estimate of
/// the shear-strain increment, 4 csr σ'_v0 / (G steps_per_cycle), was infinite and reached
/// the driver. Refused now at `test.control`, asking for `gamma_increment`.
#[test]
fn regression_stress_control_increment_must_be_finite() {
    let text = SEEDS[2].replacen("G0 = 125.0", "G0 = 5e-324", 1);
    assert_ne!(text, SEEDS[2]);
    let e = from_text(&text, Path::new("fuzz.toml"), dir()).unwrap_err();
    let m = e.to_string();
    assert!(
        m.contains("test.control") && m.contains("gamma_increment"),
        "{m}"
    );
}
