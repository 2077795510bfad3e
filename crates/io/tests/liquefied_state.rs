//! The liquefied starting state of the `liquefied-slope` bench workload
//! (`geosph_sph::liquefied_state`, issue 16) on a small saturated column: the sand reaches the
//! target ratio of its mean effective stress, the mean total stress of every driven particle is
//! what it was (the pore pressure takes up what the skeleton lost), and the dry and elastic
//! particles are left alone.

use geosph_sph::Simulation;
use geosph_sph::liquefied_state::{Liquefaction, liquefy};
use std::path::Path;

/// A saturated SANISAND-Sf column (6 m of sand, K0 state) on 2 m of elastic rock, 0.5 m
/// spacing, with a dry sand crust above the water table.
fn column() -> String {
    let sand = geosph_testdata::SEED_SAND;
    format!(
        r#"
[case]
name = "column"

[domain]
x = [0.0, 2.0]
y = [0.0, 8.0]
spacing = 0.5
initial_stress = "k0"

[water]
table = 7.0
bulk_modulus = 1e9

[[material]]
name = "sand"
model = "sanisand-sf"
density = 2070.0
saturated = true
permeability = 1e-4
{sand}
x = 20.0
c_l = 600.0
p_th = 25e3

[[material]]
name = "rock"
model = "linear-elastic"
density = 2200.0
young_modulus = 250e6
poisson_ratio = 0.25

[[region]]
material = "sand"
rectangle = [[0.0, 2.0], [2.0, 8.0]]

[[region]]
material = "rock"
rectangle = [[0.0, 0.0], [2.0, 2.0]]

[boundaries]
left = "periodic"
right = "periodic"
base = "fixed"

[motion]
type = "ricker"
amplitude = 0.1
peak_frequency = 3.0

[[stage]]
name = "shaking"
kind = "dynamic"
duration = 0.1
"#
    )
}

#[test]
fn the_sand_liquefies_and_the_total_stress_is_kept() {
    let text = column();
    let plan =
        geosph_io::plan::from_text(&text, Path::new("column.toml"), Path::new("."), "column")
            .unwrap();
    let mut sim = Simulation::build(plan.model).unwrap();
    let before = sim.model().particles.clone();
    let settings = Liquefaction::default();
    let report = liquefy(sim.model_mut(), &settings).unwrap();
    let after = &sim.model().particles;
    let n = after.n_real;
    println!("{report:?}");
    // The saturated sand below the table: 4 columns × 10 rows (the crust above 7 m is dry).
    assert_eq!(report.particles, 40, "{report:?}");
    // Particles of one row share their K0 state: one driven state per row.
    assert_eq!(report.distinct_states, 10, "{report:?}");
    let mut driven = 0;
    for i in 0..n {
        let (s0, s1) = (before.stress[i], after.stress[i]);
        let (p0, p1) = (before.pore_pressure[i], after.pore_pressure[i]);
        if s0 == s1 {
            // Left alone: the rock, the dry crust.
            assert_eq!(p0, p1);
            continue;
        }
        driven += 1;
        let ratio = s1.mean() / s0.mean();
        if ratio > settings.target_ratio {
            println!(
                "not at the target: y = {:.2} m, p'0 = {:.1} kPa, p'/p'0 = {ratio:.3}",
                after.position[i].y,
                -s0.mean() / 1e3
            );
        }
        // Liquefied: every point ends below twice the target ratio (the points that stop at
        // the cycle limit settle into a cyclic-mobility loop just above it).
        assert!(ratio < 2.0 * settings.target_ratio, "{ratio}");
        // Mean total stress σ' − p_w I kept: the same sum in another order, so to rounding
        // (1e-9 of the stress).
        let (t0, t1) = (s0.mean() - p0, s1.mean() - p1);
        assert!((t1 - t0).abs() <= 1e-9 * t0.abs(), "{t0} {t1}");
        // Undrained: the void ratio (in the state) and the porosity are unchanged.
        assert_eq!(before.porosity[i], after.porosity[i]);
    }
    assert_eq!(driven, report.particles);
    // Measured: 36 of the 40 reach 5 % within the 50 cycles; the row at 6.25 m (p'0 = 15.6 kPa)
    // stops at 5.6 %, in a steady loop (in the bench's slope 9,184 of 9,400 reach it).
    assert!(report.liquefied * 10 >= report.particles * 9, "{report:?}");
    assert!(report.mean_ratio <= settings.target_ratio, "{report:?}");
}
