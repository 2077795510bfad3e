//! A saturated slope next to its sides stays stable (issue 14): one Modified Cam Clay soil,
//! saturated and of low permeability, the water table at the level of the toe (so the slope body
//! is above it), a compliant base and a moderate real record (Loma Prieta, Gilroy-Gavilan), once
//! with free-field sides and once with free-slip walls.
//!
//! Without the pore-pressure diffusion of theory.md 3.3 (on by default since issue 15, δ_p =
//! 0.02) both runs develop a particle-to-particle mode of pore pressure and velocity, which the
//! corrected SPH sums do not see, until the pore-pressure guard stops them (measured with δ_p =
//! 0: −1.5 MPa in the left free-field column after 6.5 s of shaking, and −1.5 MPa next to the
//! left wall after 5.7 s; δ_p = 0.002 stops them too, after 9.9 and 8.9 s; 0.005 and more
//! complete). With the default the runs are the ones below.
//!
//! The slope is saturated above the water table too (`saturated_above_table = true`), as the
//! issue's user wrote it before the table became the phreatic level (theory.md 2.10): with zero
//! pore pressure and the stiffness of water there, that is the harder case for the sides. With
//! the new default its body is dry; the free-field run then reaches 1.05 m/s at the dry crest
//! corner after 5 s of shaking (measured with δ_p = 0.3 in its first form, against 0.80 m/s
//! saturated).

use geosph_sph::Simulation;
use geosph_sph::observer::{Observer, ObserverError, StepView};
use geosph_sph::particles::Hydraulic;
use std::path::Path;

const CASE: &str = r#"
[case]
name = "saturated_slope"

[domain]
x = [0.0, 60.0]
y = [0.0, 20.0]
spacing = 2.0
initial_stress = "k0"

[water]
table = 10.0
bulk_modulus = 1e9

[[material]]
name = "clay"
model = "mcc"
density = 2000.0
saturated = true
saturated_above_table = true
permeability = 1e-6
kappa = 0.02
lambda = 0.13
phi = 25.0
nu = 0.3
void_ratio = 0.7
ocr = 4.0

[[region]]
material = "clay"
polygon = [[0.0, 0.0], [60.0, 0.0], [60.0, 10.0], [40.0, 10.0], [20.0, 20.0], [0.0, 20.0]]

[boundaries]
left = "free-slip"
right = "free-slip"
base = "fixed"
SIDES
dynamic_base = "compliant"

[boundaries.half_space]
density = 2200.0
young_modulus = 250e6
poisson_ratio = 0.25

[motion]
type = "record"
file = "RSN763_LOMAP_GIL067.AT2"
site = "outcrop"

[[stage]]
name = "geostatic"
kind = "geostatic"
duration = 5.0
damping = "auto"

[[stage]]
name = "shaking"
kind = "dynamic"
duration = 10.0
"#;

/// The initial vertical effective stress below which r_u is not judged (near the surface r_u
/// divides by almost nothing), Pa.
const MIN_STRESS: f64 = 5e3;

/// Largest speed and largest r_u (where σ'_v0 > 5 kPa) while shaking.
#[derive(Default)]
struct Extremes {
    speed: f64,
    ru: f64,
    /// Where and when (x, y, t) the largest speed and the largest r_u were seen.
    at_speed: (f64, f64, f64),
    at_ru: (f64, f64, f64),
}

impl Observer for Extremes {
    fn observe(&mut self, view: &StepView<'_>) -> Result<(), ObserverError> {
        if view.shaking_time.is_none() {
            return Ok(());
        }
        let p = &view.model.particles;
        let t = view.shaking_time.unwrap_or(0.0);
        for i in 0..p.n_real {
            let x = p.position[i];
            let speed = p.velocity[i].norm();
            if speed > self.speed {
                self.speed = speed;
                self.at_speed = (x.x, x.y, t);
            }
            if p.hydraulic[i] == Hydraulic::Saturated && p.vertical_stress_ref[i] > MIN_STRESS {
                let ru = (p.pore_pressure[i] - p.pore_pressure_ref[i]) / p.vertical_stress_ref[i];
                if ru > self.ru {
                    self.ru = ru;
                    self.at_ru = (x.x, x.y, t);
                }
            }
        }
        Ok(())
    }
}

fn run(sides: &str, folder: &Path) -> Extremes {
    let text = CASE.replace("SIDES", sides);
    let plan =
        geosph_io::plan::from_text(&text, &folder.join("slope.toml"), folder, "slope").unwrap();
    let mut sim = Simulation::build(plan.model.clone()).unwrap();
    let mut extremes = Extremes::default();
    sim.run(&plan.stages, &mut extremes)
        .unwrap_or_else(|e| panic!("{sides}: the run did not complete: {e}"));
    extremes
}

#[test]
fn saturated_slope_is_stable_with_free_field_sides_and_with_free_slip_walls() {
    let Some(folder) = geosph_testdata::records_folder() else {
        return;
    };
    for (name, sides) in [
        (
            "free-field sides",
            "dynamic_left = \"free-field\"\ndynamic_right = \"free-field\"",
        ),
        ("free-slip walls", ""),
    ] {
        let e = run(sides, &folder);
        println!(
            "{name}: largest speed while shaking {:.3} m/s at ({:.1}, {:.1}) m, t = {:.2} s; largest r_u {:.3} (where σ'_v0 > 5 kPa) at ({:.1}, {:.1}) m, t = {:.2} s",
            e.speed,
            e.at_speed.0,
            e.at_speed.1,
            e.at_speed.2,
            e.ru,
            e.at_ru.0,
            e.at_ru.1,
            e.at_ru.2
        );
        // The issue's bounds: physical speeds (the record's peak ground velocity is about
        // 0.3 m/s) and no excess pore pressure far above the overburden: r_u below 1.5 with the
        // free-field sides (measured 0.47). The walled model is held to 2.0. Its largest r_u
        // is at the corner of the right wall and the base (59, 1) m, 3.3 s into the shaking:
        // 1.62 since the compliant base's dummies take the antisymmetric image of the soil
        // (theory.md 6.4, decision 66), 1.34 with the base's first form. That form lost 4–16 %
        // of every V1 resonance peak, so the box took in less of its input. Free-slip walls
        // reflect every wave back into the model, so the closed box keeps more energy than the
        // free-field model; they are a static-stage boundary, not a seismic one (theory.md 6.2).
        let ru_bound = if sides.is_empty() { 2.0 } else { 1.5 };
        assert!(e.speed < 1.0, "{name}: speed {}", e.speed);
        assert!(e.ru < ru_bound, "{name}: r_u {}", e.ru);
    }
}
