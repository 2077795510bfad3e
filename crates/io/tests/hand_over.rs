//! The hand-over from the geostatic stage to the shaking moves nothing (issue 15, item 5): small
//! slopes of each soil model, dry and saturated, brought to equilibrium with the elastic
//! stand-ins, then shaken by a Ricker pulse of 1e-9 m/s (a null motion), move less than 0.1 mm
//! in the first 2 s.
//!
//! Two causes were found (theory.md 7.3). The MCC state at the switch had p_c = OCR · p, so a
//! state at rest with q/p > √(OCR − 1) M started outside the yield surface (every point with
//! q > 0 at OCR = 1); p_c is now OCR times the size of the yield surface through the stress.
//! And the stand-ins' elastic equilibrium may hold stresses the real model cannot carry (q/p up
//! to 4 at a sand slope's crest, M = 1.25), so the shaking began by flowing to the real
//! equilibrium (13 mm at the crest of a 10 m SANISAND slope); a geostatic stage with the
//! stand-ins is now followed by a damped re-equilibration with the real models
//! (`re_equilibrate`, default true). A third cause moved the saturated sand slopes: their
//! body above the water table was saturated with zero pore pressure; the table is now the
//! phreatic level (theory.md 2.10). The saturated slopes run with the defaults, so with the
//! pore-pressure diffusion (theory.md 3.3, on by default since issue 15): without it a nearly
//! undrained saturated slope developed the particle-to-particle mode of issue 15 even under a
//! null motion (measured before the velocity diffusion: 5.4 m/s within 2 s in a 60 m MCC
//! slope); these slopes were run with δ_p = 0.3 in its first form until then.

use geosph_sph::Simulation;
use geosph_sph::observer::{Observer, ObserverError, StepView};

const CASE: &str = r#"
[case]
name = "hand_over"

[domain]
x = [0.0, 30.0]
y = [0.0, 10.0]
spacing = 1.0
initial_stress = "k0"

[water]
table = 5.0
bulk_modulus = 1e9

[[material]]
name = "soil"
SOIL
SATURATED

[[region]]
material = "soil"
polygon = [[0.0, 0.0], [30.0, 0.0], [30.0, 5.0], [20.0, 5.0], [10.0, 10.0], [0.0, 10.0]]

[boundaries]
left = "free-slip"
right = "free-slip"
base = "fixed"
dynamic_base = "compliant"

[boundaries.half_space]
density = 2200.0
young_modulus = 250e6
poisson_ratio = 0.25

[motion]
type = "ricker"
amplitude = 1e-9
peak_frequency = 2.0
t0 = 1.0

[[stage]]
name = "geostatic"
kind = "geostatic"
duration = 20.0
damping = "auto"
RE_EQUILIBRATE

[[stage]]
name = "shaking"
kind = "dynamic"
duration = 2.0
"#;

const MCC: &str = r#"model = "mcc"
density = 2000.0
kappa = 0.02
lambda = 0.13
phi = 25.0
nu = 0.3
void_ratio = 0.7
ocr = 4.0"#;

const SANISAND: &str = "model = \"MODEL\"\ndensity = 2070.0\nSEED_SAND";

/// The seed sand with `model`.
fn sand(model: &str) -> String {
    SANISAND
        .replace("MODEL", model)
        .replace("SEED_SAND", geosph_testdata::SEED_SAND)
}

const SEMIFLUID: &str = "x = 20.0\nc_l = 600.0\np_th = 25e3";

/// The largest displacement of a real particle while shaking, m.
#[derive(Default)]
struct LargestDisplacement(f64);

impl Observer for LargestDisplacement {
    fn observe(&mut self, view: &StepView<'_>) -> Result<(), ObserverError> {
        if view.shaking_time.is_some() {
            let p = &view.model.particles;
            for d in &p.displacement[..p.n_real] {
                self.0 = self.0.max(d.norm());
            }
        }
        Ok(())
    }
}

/// Runs the slope of `soil` and returns its largest displacement while shaking, m.
fn run(soil: &str, saturated: bool, re_equilibrate: bool) -> f64 {
    // The plan only resolves paths against this folder; nothing is written.
    let folder = std::env::temp_dir();
    let text = CASE
        .replace("SOIL", soil)
        .replace(
            "SATURATED",
            if saturated {
                "saturated = true\npermeability = 1e-5"
            } else {
                ""
            },
        )
        .replace(
            "RE_EQUILIBRATE",
            if re_equilibrate {
                ""
            } else {
                "re_equilibrate = false"
            },
        );
    let plan =
        geosph_io::plan::from_text(&text, &folder.join("hand_over.toml"), &folder, "hand_over")
            .unwrap();
    let mut sim = Simulation::build(plan.model.clone()).unwrap();
    let mut obs = LargestDisplacement::default();
    sim.run(&plan.stages, &mut obs).unwrap();
    obs.0
}

/// Runs each case and fails with the list of those that moved 0.1 mm (the issue's bound) or more.
fn check(cases: &[(&str, &str, bool)]) {
    let mut failures = Vec::new();
    for &(name, soil, saturated) in cases {
        let u = run(soil, saturated, true);
        println!(
            "{name}: largest displacement in 2 s of a null motion {:.4} mm",
            1e3 * u
        );
        if u >= 1e-4 {
            failures.push(format!("{name}: {u:e} m"));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

#[test]
fn slopes_at_equilibrium_stay_still_under_a_null_motion() {
    let sanisand = sand("sanisand");
    // Measured: 0.025, 0.027 and 0.025 mm, the same at the Courant numbers of 0.1, 0.2 and 0.4
    // (0.041, 0.049 and 0.039 mm with the compliant base's first form, theory.md 6.4).
    check(&[
        ("MCC, dry", MCC, false),
        ("MCC, saturated", MCC, true),
        ("SANISAND, dry", &sanisand, false),
    ]);
}

/// The saturated sand slopes, whose body lies above the water table: before the table was the
/// phreatic level (theory.md 2.10) that body was saturated with zero pore pressure, and they
/// moved 0.25 mm (SANISAND) and 0.28 mm (SANISAND-Sf); measured now 0.024 and 0.050 mm (0.045
/// for SANISAND-Sf at a Courant number of 0.4; 0.036 and 0.043 mm with the compliant base's
/// first form, theory.md 6.4).
#[test]
fn saturated_sand_slopes_at_equilibrium_stay_still_under_a_null_motion() {
    let semifluid = format!("{}\n{SEMIFLUID}", sand("sanisand-sf"));
    check(&[
        ("SANISAND, saturated", &sand("sanisand"), true),
        ("SANISAND-Sf, saturated", &semifluid, true),
    ]);
}

#[test]
fn without_the_re_equilibration_a_sand_slope_starts_by_flowing() {
    // The test above must be able to fail: the same dry SANISAND slope without the
    // re-equilibration relaxes at the start of the shaking.
    let u = run(&sand("sanisand"), false, false);
    println!("SANISAND, dry, without re-equilibration: {:.4} mm", 1e3 * u);
    assert!(u > 1e-3, "{u:e} m");
}
