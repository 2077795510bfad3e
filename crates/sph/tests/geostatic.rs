//! Geostatic rest (issue 2): an elastic column under gravity, brought to equilibrium by the
//! damped geostatic stage from a stress-free start, carries `σ_yy = −ρ g depth` and stays at
//! rest once the damping is removed.
//!
//! Set-up: 2 m × 20 m column (Δx = 0.5 m, 160 particles) of the seed's slope material between
//! free-slip walls on a fixed base. Damping `c_d = π Vs / H` (theory.md eq. 67 for a uniform layer).

mod common;

use common::*;
use geosph_sph::Simulation;
use geosph_sph::observer::NoObserver;
use geosph_sph::stabilisation::StabilisationParams;
use geosph_sph::stage::{Equilibrium, Stage, StageEnd, StageKind};

#[test]
fn gravity_column_settles_to_the_overburden_stress_and_stays_at_rest() {
    let (dx, height) = (0.5, 20.0);
    let spec = column(4, 40, dx, FREE_SLIP, FIXED, 9.81, None);
    let mut sim = Simulation::build(spec).unwrap();
    let rho: f64 = 1800.0;
    let vs: f64 = (40e6 / 2.7 / rho).sqrt();
    let stages = [
        Stage {
            name: "geostatic".into(),
            kind: StageKind::Geostatic {
                elastic_initialisation: true,
                damping: std::f64::consts::PI * vs / height,
                equilibrium: Some(Equilibrium::default()),
            },
            duration: 5.0,
            stabilisation: StabilisationParams::geostatic(),
        },
        Stage {
            name: "rest".into(),
            kind: StageKind::Dynamic { damping: 0.0 },
            duration: 1.0,
            stabilisation: StabilisationParams::default(),
        },
    ];
    let reports = sim.run(&stages, &mut NoObserver).unwrap();
    println!("{:#?}", reports[0]);
    assert_eq!(
        reports[0].end,
        StageEnd::Equilibrium,
        "geostatic stage did not settle"
    );

    // Vertical stress against the overburden of the (mass-conserving) column: depth is
    // measured in the initial configuration, where the weight above a particle is ρ₀ g depth.
    let p = &sim.model().particles;
    let mut worst: f64 = 0.0;
    // Reconstruct the initial depth from the particle id (created row by row, 4 per row).
    for i in 0..p.n_real {
        let row = p.id[i] as usize / 4;
        let depth = height - (row as f64 + 0.5) * dx;
        // "Away from the ends": skip the two rows next to the free top (stress → 0, relative
        // error meaningless) and the two rows next to the base wall.
        if depth < 1.0 || depth > height - 1.0 {
            continue;
        }
        let expect = -rho * 9.81 * depth;
        let err = (p.stress[i].yy - expect).abs() / expect.abs();
        worst = worst.max(err);
    }
    println!(
        "largest relative error of sigma_yy away from the ends: {:.3} %",
        100.0 * worst
    );
    // 2 %: the tolerance; the measured figure is printed above.
    assert!(worst < 0.02);
    let stencils = geosph_sph::checkerboard::LatticeStencils::new(p, dx);
    let alternating = stencils.energy(p, |i| p.stress[i].yy).content().sqrt();
    println!(
        "row-alternating part of sigma_yy: {:.3e} of its rms",
        alternating
    );
    // Issue 15's bound on the row-alternating part of the vertical stress after loading from
    // zero stress, 1 % of its rms (measured 0.06 %).
    assert!(alternating < 0.01, "{alternating}");

    // At rest after one second without damping: the column must not pick up speed beyond the
    // equilibrium threshold of the geostatic stage (1e-5 m/s, theory.md 7.1), i.e. five orders
    // below g H / Vp ≈ 1 m/s, the particle speed of a suddenly applied gravity load.
    println!(
        "largest speed after 1 s without damping: {:.3e} m/s",
        reports[1].max_speed
    );
    assert!(reports[1].max_speed < 1e-5, "{}", reports[1].max_speed);
}

#[test]
fn a_failed_stress_update_reports_where_and_from_which_state() {
    // A SANISAND column allowed a single substep per update, loaded by gravity with its own
    // model: the first plastic increment cannot be integrated, and the error must say when,
    // which particle, where, and from which stress and strain increment (so that the point can
    // be replayed in an element test).
    use geosph_materials::{AnyModel, Sanisand, SanisandParams};
    let mut params = SanisandParams::toyoura(0.8);
    params.numerics.max_substeps = 1;
    let mut spec = column(4, 10, 0.5, FREE_SLIP, FIXED, 9.81, None);
    spec.materials[0].model = AnyModel::Sanisand(Sanisand { params, sf: None });
    spec.materials[0].density = 2000.0;
    let mut sim = Simulation::build(spec).unwrap();
    let stages = [Stage {
        name: "load".into(),
        kind: StageKind::Geostatic {
            elastic_initialisation: false,
            damping: 10.0,
            equilibrium: None,
        },
        duration: 1.0,
        stabilisation: StabilisationParams::geostatic(),
    }];
    let err = sim.run(&stages, &mut NoObserver).unwrap_err().to_string();
    println!("{err}");
    for part in [
        "stress update failed at t =",
        "for particle",
        "starting from p' =",
        "q =",
        "strain increment of norm",
        "substeps",
    ] {
        assert!(err.contains(part), "`{part}` missing from: {err}");
    }
}
