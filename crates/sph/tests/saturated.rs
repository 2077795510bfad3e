//! The u–p formulation (issue 4): hydrostatic rest (V0), Terzaghi consolidation (V6),
//! undrained loading (Skempton), and the undrained P-wave speed (eq. 28).

mod common;

use geosph_core::Vec2;
use geosph_motion::{Component, Motion, Ricker};
use geosph_sph::Simulation;
use geosph_sph::boundary::free_field::SideProfiles;
use geosph_sph::material::SurfaceExchange;
use geosph_sph::observer::NoObserver;
use geosph_sph::stabilisation::StabilisationParams;
use geosph_sph::stage::{Equilibrium, Stage, StageKind, StepMode};
use geosph_sph::verification::{SaturatedColumn, consolidation_column, terzaghi};

#[test]
fn terzaghi_consolidation_degree_within_three_percent() {
    for exchange in [SurfaceExchange::Hydrostatic, SurfaceExchange::Darcy] {
        println!("drained top: {exchange:?}");
        terzaghi_with(SaturatedColumn {
            surface_exchange: exchange,
            ..consolidation_column()
        });
    }
}

/// V6 with the drained top of `column`.
fn terzaghi_with(column: SaturatedColumn) {
    // Mass damping of 10 1/s in the consolidation stage: Terzaghi's solution is quasi-static,
    // while the instantaneous drainage of the top sends a pressure wave through the column.
    // Measured without damping: 2.5 %, 0.45 %, 0.56 % at T_v = 0.1, 0.5, 1 (inside the
    // tolerance, but dominated by that wave); with 10 1/s the wave is gone. The drag of the
    // damping on the settlement, ρ c_d v H, is below 1 % of the load here.
    let result = terzaghi(&column, 20e3, &[0.1, 0.5, 1.0], 10.0).unwrap();
    println!(
        "u0 = {:.1} kPa, c_v = {:.3} m²/s, H' = {:.4} m, {} steps of {:.3e} s",
        result.u0 / 1e3,
        result.cv,
        result.drainage_length,
        result.steps,
        result.time_step
    );
    assert_eq!(result.samples.len(), 3);
    let mut worst: f64 = 0.0;
    for (tv, measured, series, iso) in &result.samples {
        let err = (measured - series).abs() / series;
        println!(
            "T_v = {tv:.3}: U = {measured:.4} (series {series:.4}), error {:.2} %",
            100.0 * err
        );
        for (z, um, ut) in iso.iter().step_by(4) {
            println!("   zeta {z:.3}: u/u0 {um:.4} series {ut:.4}");
        }
        worst = worst.max(err);
    }
    // 3 %: the tolerance on the degree of consolidation. With the Darcy link the top
    // drains through half a smoothing length to the surface, which lies about half a spacing
    // above the top row: the drainage length is then nearer H than H', and U comes out a
    // little low (measured −1.51, −0.74, −0.31 %; held hydrostatic +0.58, +0.09, +0.04 %).
    assert!(worst < 0.03);
}

/// Largest |p_w − hydrostatic| of the real saturated particles, Pa.
fn max_excess(sim: &Simulation) -> f64 {
    let water = sim.model().settings().water.unwrap();
    let p = &sim.model().particles;
    (0..p.n_real)
        .map(|i| (p.pore_pressure[i] - water.hydrostatic(p.position[i].y)).abs())
        .fold(0.0, f64::max)
}

#[test]
fn hydrostatic_rest() {
    // V0: a 10 m saturated column (4 x 40 particles at 0.25 m), hydrostatic pore pressure and
    // K0 effective stress, K_w = 2.2 GPa, k = 1e-4 m/s.
    let mut column = consolidation_column();
    column.spacing = 0.25;
    column.young_modulus = 40e6;
    column.water_bulk_modulus = 2.2e9;
    column.permeability = 1e-4;
    let mut sim = Simulation::build(column.spec()).unwrap();
    // 1. The pore-pressure operator on the hydrostatic field at rest: every pair head
    // difference vanishes, so the rate is zero to round-off. One evaluation at t = 0 with
    // the velocities and accelerations zeroed isolates the Darcy and inertial terms.
    sim.model_mut()
        .evaluate(&StepMode::default(), 0.0, SideProfiles::default())
        .unwrap();
    sim.model_mut().particles.acceleration.fill(Vec2::ZERO);
    sim.model_mut()
        .advance(&StepMode::default(), 0.0, 1e-9, SideProfiles::default())
        .unwrap();
    let rate = sim
        .model()
        .pore_pressure_rates()
        .iter()
        .fold(0.0f64, |a, b| a.max(b.abs()));
    println!("hydrostatic field at rest: max |dp/dt| = {rate:.3e} Pa/s");
    // Round-off of heads of ~10 m (1e-15 relative) times K_w/n (5e9 Pa) over a kernel
    // support of 0.6 m: ~1e-4 Pa/s; a 1 mm head error would give 1e4 Pa/s.
    assert!(rate < 1e-2, "{rate}");
    // 2. A damped geostatic stage removes the small SPH imbalance of the K0 state, then the
    // column must stay at rest with the pore pressure integrated.
    let vs = (40e6 / 2.6 / 2000.0f64).sqrt();
    let stages = [
        Stage {
            name: "geostatic".into(),
            kind: StageKind::Geostatic {
                elastic_initialisation: true,
                damping: std::f64::consts::PI * vs / column.height(),
                equilibrium: Some(Equilibrium {
                    kinetic_energy_ratio: 1e-12,
                    max_speed: 1e-8,
                }),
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
    println!(
        "geostatic: {} steps, ended by {:?}; after 1 s: max speed {:.3e} m/s, max |p - p_hyd| {:.3e} Pa",
        reports[0].steps,
        reports[0].end,
        reports[1].max_speed,
        max_excess(&sim)
    );
    assert!(reports[1].max_speed < 1e-6, "{}", reports[1].max_speed);
}

#[test]
fn undrained_loading_is_carried_by_the_water() {
    // A 5 m column (4 x 20 at 0.25 m) of low permeability (1e-12 m/s: no drainage over the
    // test), K_w = 2.2 GPa, skeleton M = 13.5 MPa: the oedometric Skempton ratio
    // B = m_v / (m_v + n/K_w) = 0.9976. The 20 kPa surcharge is ramped over 0.2 s (many wave
    // periods, so the response is quasi-static) in damped steps, then held.
    let mut column = consolidation_column();
    column.spacing = 0.25;
    column.height_cells = 20;
    column.water_bulk_modulus = 2.2e9;
    column.permeability = 1e-12;
    let mut sim = Simulation::build(column.spec()).unwrap();
    let vs = (10e6 / 2.6 / 2000.0f64).sqrt();
    let settle = [Stage {
        name: "geostatic".into(),
        kind: StageKind::Geostatic {
            elastic_initialisation: true,
            damping: std::f64::consts::PI * vs / column.height(),
            equilibrium: None,
        },
        duration: 0.3,
        stabilisation: StabilisationParams::geostatic(),
    }];
    sim.run(&settle, &mut NoObserver).unwrap();
    let p0 = sim.model().particles.pore_pressure.clone();
    let load = 20e3;
    let dx = column.spacing;
    let top: Vec<usize> = (0..sim.model().particles.n_real)
        .filter(|&i| sim.model().particles.position[i].y > column.height() - dx)
        .collect();
    let steps = 20;
    for k in 1..=steps + 10 {
        let f = load * (k.min(steps) as f64 / steps as f64);
        for &i in &top {
            sim.model_mut().particles.external_force[i] = Vec2::new(0.0, -f * dx);
        }
        let stage = [Stage {
            name: format!("load {k}"),
            kind: StageKind::Dynamic { damping: 60.0 },
            duration: 0.01,
            stabilisation: StabilisationParams::default(),
        }];
        sim.run(&stage, &mut NoObserver).unwrap();
    }
    let mv = 1.0 / column.constrained_modulus();
    let b = mv / (mv + column.porosity() / column.water_bulk_modulus);
    // Mid-depth rows, away from the drained top and the base.
    let p = &sim.model().particles;
    let (mut sum, mut count) = (0.0, 0);
    for (i, p0i) in p0.iter().enumerate().take(p.n_real) {
        let y = p.reference_position[i].y;
        if (1.0..4.0).contains(&y) {
            sum += p.pore_pressure[i] - p0i;
            count += 1;
        }
    }
    let measured = sum / count as f64 / load;
    let err = (measured - b).abs() / b;
    println!(
        "undrained loading: B = {measured:.4} (theory {b:.4}), error {:.2} %",
        100.0 * err
    );
    // 2 %: the tolerance.
    assert!(err < 0.02);
}

#[test]
fn undrained_p_wave_speed() {
    // Eq. 28: Vp = sqrt((K + 4G/3 + K_w/n) / rho_t). Periodic saturated column 60 m high at
    // 0.5 m, E = 40 MPa, nu = 0.35, e0 = 0.8 (n = 0.444), K_w = 1 GPa, k = 1e-6 m/s, no gravity
    // (no hydrostatic pressure), a vertical 40 Hz Ricker pulse at the base: wavelength 27 m
    // = 54 spacings.
    let column = SaturatedColumn {
        width_cells: 4,
        height_cells: 120,
        spacing: 0.5,
        young_modulus: 40e6,
        poisson_ratio: 0.35,
        density: 2000.0,
        void_ratio: 0.8,
        permeability: 1e-6,
        water_bulk_modulus: 1e9,
        gravity: 0.0,
        inertial: true,
        surface_exchange: Default::default(),
    };
    let vp = ((column.constrained_modulus() + column.water_bulk_modulus / column.porosity())
        / column.density)
        .sqrt();
    let mut spec = column.spec();
    spec.base_motion = Some((Motion::Ricker(Ricker::new(0.01, 40.0)), Component::Vertical));
    let mut sim = Simulation::build(spec).unwrap();
    let (y1, y2) = (10.0, 35.0);
    let mut rec = common::ProbeRecorder::new(vec![Vec2::new(1.0, y1), Vec2::new(1.0, y2)]);
    // The reflection from the top reaches y = 35 m at t0 + 85/Vp = 0.115 s.
    let t_max = 0.1;
    let stages = [Stage {
        name: "pulse".into(),
        kind: StageKind::Dynamic { damping: 0.0 },
        duration: t_max,
        stabilisation: StabilisationParams {
            artificial_stress: 0.0,
            ..Default::default()
        },
    }];
    sim.run(&stages, &mut rec).unwrap();
    let vy = |k: usize| -> Vec<f64> { rec.velocity[k].iter().map(|v| v.y).collect() };
    let d = common::delay(&rec.times, &vy(0), &vy(1), t_max);
    let measured = (y2 - y1) / d;
    let err = (measured - vp).abs() / vp;
    println!(
        "undrained Vp: measured {measured:.1} m/s, eq. 28 {vp:.1} m/s, error {:.2} %",
        100.0 * err
    );
    assert!(err < 0.02);
}

#[test]
fn a_dry_layer_over_saturated_soil_is_an_impermeable_interface() {
    // Saturated sand (y < 5 m) under dry clay (y > 5 m), water table at the interface, an
    // excess pore pressure u0 set in the sand. With a drained surface the sand would lose it
    // through the top in about a second (k = 1e-2 m/s, c_v ~ 10 m²/s over 5 m); under the dry
    // layer the interface is impermeable (ghost rule, theory.md 2.8) and the impermeable base
    // keeps it too, so the excess must stay (its mean changes only by the skeleton's own
    // compressibility).
    let column = dry_layer_column(1e-2);
    let run = |with_clay: bool| -> f64 {
        let mut sim = sand_under_dry_clay(&column, with_clay);
        let u0 = 10e3;
        let sand: Vec<usize> = (0..sim.model().particles.n_real)
            .filter(|&i| {
                sim.model().particles.hydraulic[i] == geosph_sph::particles::Hydraulic::Saturated
            })
            .collect();
        assert_eq!(sand.len(), 40);
        add_excess_pore_pressure(&mut sim, &sand, |_| u0);
        let hold = [Stage {
            name: "hold".into(),
            kind: StageKind::Dynamic { damping: 30.0 },
            duration: 1.0,
            stabilisation: StabilisationParams::default(),
        }];
        sim.run(&hold, &mut NoObserver).unwrap();
        let water = sim.model().settings().water.unwrap();
        let mean: f64 = sand
            .iter()
            .map(|&i| {
                sim.model().particles.pore_pressure[i]
                    - water.hydrostatic(sim.model().particles.position[i].y)
            })
            .sum::<f64>()
            / sand.len() as f64;
        mean / u0
    };
    let (under_clay, exposed) = (run(true), run(false));
    println!(
        "mean excess after 1 s: under the dry layer {under_clay:.4} u0, with a drained surface {exposed:.4} u0"
    );
    assert!((under_clay - 1.0).abs() < 0.02, "{under_clay}");
    // The same sand with its surface exposed drains: the test can tell the two apart.
    assert!(exposed < 0.5, "{exposed}");
}

/// Adds the excess pore pressure `excess(y)` (Pa, y the elevation in m) to the particles
/// `sand`, to their pore pressure and, undrained, to their total stress (the effective stress
/// unchanged).
fn add_excess_pore_pressure(sim: &mut Simulation, sand: &[usize], excess: impl Fn(f64) -> f64) {
    let p = &mut sim.model_mut().particles;
    for &i in sand {
        let u = excess(p.position[i].y);
        p.pore_pressure[i] += u;
        p.stress[i] += geosph_core::Sym3::iso(u);
    }
}

/// The 10 m column of the two dry-layer tests (4 × 20 particles of 0.5 m, E = 40 MPa, K_w =
/// 100 MPa, gravity) with hydraulic conductivity `permeability`, m/s.
fn dry_layer_column(permeability: f64) -> SaturatedColumn {
    SaturatedColumn {
        width_cells: 4,
        height_cells: 20,
        spacing: 0.5,
        young_modulus: 40e6,
        poisson_ratio: 0.3,
        density: 2000.0,
        void_ratio: 0.8,
        permeability,
        water_bulk_modulus: 1e8,
        gravity: 9.81,
        inertial: true,
        surface_exchange: Default::default(),
    }
}

/// The column with its upper half (rows 10 to 19 of 20, y > 5 m) dry clay of the same skeleton
/// (or, without `clay`, left empty: the sand's surface exposed), the water table at 5 m, settled
/// by a damped geostatic stage of 0.3 s.
fn sand_under_dry_clay(column: &SaturatedColumn, clay: bool) -> Simulation {
    let mut spec = column.spec();
    let dry = geosph_sph::material::Material {
        name: "clay".into(),
        saturated: None,
        ..spec.materials[0].clone()
    };
    spec.materials.push(dry);
    for j in 10..20 {
        for i in 0..column.width_cells {
            spec.lattice.set(i, j, if clay { Some(1) } else { None });
        }
    }
    spec.settings.water.as_mut().unwrap().table = 5.0;
    let mut sim = Simulation::build(spec).unwrap();
    let settle = [Stage {
        name: "geostatic".into(),
        kind: StageKind::Geostatic {
            elastic_initialisation: true,
            damping: 30.0,
            equilibrium: None,
        },
        duration: 0.3,
        stabilisation: StabilisationParams::geostatic(),
    }];
    sim.run(&settle, &mut NoObserver).unwrap();
    sim
}

/// Mean porosity and excess pore pressure (over hydrostatic) of the real particles whose
/// reference elevation is above `y`.
fn top_state(sim: &Simulation, y: f64) -> (f64, f64) {
    let water = sim.model().settings().water.unwrap();
    let p = &sim.model().particles;
    let top: Vec<usize> = (0..p.n_real)
        .filter(|&i| p.reference_position[i].y > y)
        .collect();
    let m = top.len() as f64;
    let n = top.iter().map(|&i| p.porosity[i]).sum::<f64>() / m;
    let u = top
        .iter()
        .map(|&i| p.pore_pressure[i] - water.hydrostatic(p.position[i].y))
        .sum::<f64>()
        / m;
    (n, u)
}

#[test]
fn a_drained_surface_particle_pulled_up_takes_in_water_only_through_the_soil() {
    // Issue 15, item 3 (theory.md 2.9, decision 65). The toe instability of the 1.25 m lateral
    // spread began with liquefied surface sand lifted by seepage off the settling sand below:
    // a drained surface held hydrostatic supplied the growing pore volume with water from
    // nowhere, and the particles swelled into water pockets (porosity 0.45 -> 0.99). Here a
    // 4 m saturated column with a very soft skeleton (E = 100 kPa) has its top row pulled up
    // by a force of twice its buoyant weight for 0.5 s.
    // - Held hydrostatic (the default, the seed's rule), the top row stretches its skeleton
    //   until the tension carries the pull: its porosity rose by 1.06e-2 (measured); asserted
    //   above 5e-3, so the test keeps reproducing the mechanism.
    // - With the Darcy link the water can only come through the soil: Darcy flow from the row
    //   below under the suction that carries the pull (≈ γ' Δx = 2.5 kPa, Δh ≈ 0.25 m over Δx)
    //   brings in at most k Δh / Δx² ≈ 4e-4 per second. The bound 1e-3 on the rise over 0.5 s
    //   is that figure with a margin of five; the suction must carry at least half the pull.
    let run = |exchange: SurfaceExchange| {
        let column = SaturatedColumn {
            width_cells: 4,
            height_cells: 16,
            spacing: 0.25,
            young_modulus: 1e5,
            poisson_ratio: 0.3,
            density: 2000.0,
            void_ratio: 0.8,
            permeability: 1e-4,
            water_bulk_modulus: 1e9,
            gravity: 9.81,
            inertial: true,
            surface_exchange: exchange,
        };
        let h = column.height();
        let dx = column.spacing;
        let mut sim = Simulation::build(column.spec()).unwrap();
        let buoyant = (2000.0 - 1000.0) * 9.81;
        let (n0, _) = top_state(&sim, h - dx);
        {
            let p = &mut sim.model_mut().particles;
            for i in 0..p.n_real {
                if p.position[i].y > h - dx {
                    p.external_force[i] = Vec2::new(0.0, 2.0 * buoyant * dx * dx);
                }
            }
        }
        let stages = [Stage {
            name: "pull".into(),
            kind: StageKind::Dynamic { damping: 20.0 },
            duration: 0.5,
            stabilisation: StabilisationParams::default(),
        }];
        sim.run(&stages, &mut NoObserver).unwrap();
        let (n1, u1) = top_state(&sim, h - dx);
        println!(
            "{exchange:?}: top row porosity {n0:.6} -> {n1:.6} (rise {:.2e}), excess pore \
             pressure {u1:.0} Pa against a net pull of {:.0} Pa",
            n1 - n0,
            buoyant * dx
        );
        (n1 - n0, u1, buoyant * dx)
    };
    let (rise, _, _) = run(SurfaceExchange::Hydrostatic);
    assert!(
        rise > 5e-3,
        "held hydrostatic, the top row swelled by only {rise:.2e}"
    );
    let (rise, suction, pull) = run(SurfaceExchange::Darcy);
    assert!(rise < 1e-3, "the top row swelled by {rise:.2e}");
    assert!(
        suction < -0.5 * pull,
        "suction {suction:.0} Pa does not carry the pull"
    );
}

#[test]
fn the_pore_pressure_diffusion_leaves_a_linear_excess_head_alone_next_to_dry_soil() {
    // Sand (y < 5 m) sealed between dry clay above and the impermeable base, with an excess
    // pore pressure that grows linearly with depth (as after liquefaction, where it equals the
    // initial vertical effective stress). The diffusion of eq. 26 must not move water in a
    // field whose head is linear: its bracket vanishes for one, provided the gradient in it is
    // exact over the neighbours it sums. The solver's own correction matrix counts the dry and
    // boundary neighbours too, whose ghost head stands in for the missing ones: a gradient made
    // with it is off by a fraction of itself in the rows next to them, and the diffusion then
    // moved water there (theory.md 3.3). The permeability is tiny, so Darcy flow is nil over the 0.05 s, and the runs with and without
    // the diffusion differ by what the diffusion does alone.
    let column = dry_layer_column(1e-9);
    let u0 = 10e3;
    let run = |delta: f64| -> Vec<(f64, f64)> {
        let mut sim = sand_under_dry_clay(&column, true);
        let n_real = sim.model().particles.n_real;
        let sand: Vec<usize> = (0..n_real)
            .filter(|&i| {
                sim.model().particles.hydraulic[i] == geosph_sph::particles::Hydraulic::Saturated
            })
            .collect();
        add_excess_pore_pressure(&mut sim, &sand, |y| u0 * (5.0 - y) / 5.0);
        let shake = [Stage {
            name: "hold".into(),
            kind: StageKind::Dynamic { damping: 0.0 },
            duration: 0.05,
            stabilisation: StabilisationParams {
                pore_pressure_diffusion: delta,
                ..StabilisationParams::default()
            },
        }];
        sim.run(&shake, &mut NoObserver).unwrap();
        let p = &sim.model().particles;
        sand.iter()
            .map(|&i| (p.position[i].y, p.pore_pressure[i]))
            .collect()
    };
    let (plain, diffused) = (run(0.0), run(0.3));
    let worst = plain
        .iter()
        .zip(&diffused)
        .map(|(a, b)| (b.1 - a.1).abs())
        .fold(0.0, f64::max);
    println!(
        "linear excess head under dry soil: largest change made by the diffusion (δ_p = 0.3, 0.05 s) {:.3e} u0",
        worst / u0
    );
    // Measured 1.7e-5 u0 with the gradient over the diffusion neighbours, 2.0e-2 u0 with the
    // gradient of the solver's correction matrix (the form before). The bound, 1e-3 u0 (10 Pa),
    // lies between the two with a factor of 20 or more on either side; what remains is the
    // slightly different motion the two runs take.
    assert!(
        worst < 1e-3 * u0,
        "the diffusion changed a linear head by {worst} Pa"
    );
}
