//! Run guards (issue 8): an unstable run stops within a few steps with a diagnostic that names
//! the quantity, the step and the particles; each guard trips on its own fault.

mod common;

use common::{FIXED, FREE_SLIP, column};
use geosph_core::{Sym3, Vec2};
use geosph_sph::RunProgress;
use geosph_sph::boundary::free_field::SideProfiles;
use geosph_sph::guard::Quantity;
use geosph_sph::observer::NoObserver;
use geosph_sph::stabilisation::StabilisationParams;
use geosph_sph::stage::{Stage, StageKind, StepMode};
use geosph_sph::{Simulation, SimulationError};

fn shaking(duration: f64) -> Vec<Stage> {
    vec![Stage {
        name: "shaking".into(),
        kind: StageKind::Dynamic { damping: 0.0 },
        duration,
        stabilisation: StabilisationParams::default(),
    }]
}

/// A 2 m × 5 m elastic column under gravity at 0.25 m (160 particles).
fn block() -> geosph_sph::ModelSpec {
    column(8, 20, 0.25, FREE_SLIP, FIXED, 9.81, None)
}

#[test]
fn time_step_far_above_the_cfl_limit_stops_within_a_few_steps() {
    let mut spec = block();
    let stable = {
        let mut sim = Simulation::build(spec.clone()).unwrap();
        sim.model_mut()
            .evaluate(&StepMode::default(), 0.0, SideProfiles::default())
            .unwrap()
    };
    // The default Courant number gives `stable`; the step of a Courant number of 5 is far
    // beyond the Leap-Frog limit (about 1): the shortest modes grow by orders of magnitude per
    // step.
    spec.settings.fixed_time_step = Some(5.0 / spec.settings.cfl * stable);
    let mut sim = Simulation::build(spec).unwrap();
    let err = sim.run(&shaking(10.0), &mut NoObserver).unwrap_err();
    let SimulationError::Guard(v) = &err else {
        panic!("expected a guard, got: {err}");
    };
    println!("{err}");
    assert!(
        sim.model().step() <= 30,
        "the guard took {} steps to trip: {err}",
        sim.model().step()
    );
    assert!(matches!(
        v.quantity,
        Quantity::Speed | Quantity::NonFinite(_) | Quantity::OutOfBounds
    ));
    assert!(!v.worst.is_empty() && v.worst.len() <= 5);
    let text = err.to_string();
    for needle in ["run stopped by a guard", "step", "particle", "(soil)"] {
        assert!(text.contains(needle), "`{needle}` missing from: {text}");
    }
}

/// Builds the block, takes one stable step, applies `fault` and checks the guards.
fn tripped(fault: impl FnOnce(&mut Simulation)) -> (geosph_sph::guard::Violation, u32) {
    let mut sim = Simulation::build(block()).unwrap();
    let stages = shaking(1.0);
    let mut progress = RunProgress::default();
    assert!(
        !sim.run_step(&stages, &mut progress, &mut NoObserver)
            .unwrap()
    );
    sim.check_guards(1e-4).expect("a healthy state passes");
    fault(&mut sim);
    let id = sim.model().particles.id[17];
    let v = sim.check_guards(1e-4).unwrap_err();
    (v, id)
}

/// The block with its material saturated at an initial porosity of 0.4 and a volume guard of
/// `limit`, after one step, with particle 17 saturated at porosity `n`: the guards' verdict.
fn swollen(limit: f64, n: f64) -> Result<(), geosph_sph::guard::Violation> {
    let mut spec = block();
    spec.guards.max_volume_ratio = limit;
    spec.materials[0].saturated = Some(geosph_sph::material::Saturation::from_mixture(
        1e-4,
        2000.0,
        0.4 / 0.6,
        1000.0,
    ));
    spec.settings.water = Some(geosph_sph::material::Water {
        bulk_modulus: 2.2e9,
        unit_weight: 9810.0,
        density: 1000.0,
        table: 5.0,
        drained_surface: true,
        inertial_seepage: true,
        surface_exchange: Default::default(),
    });
    let mut sim = Simulation::build(spec).unwrap();
    sim.run_step(&shaking(1.0), &mut RunProgress::default(), &mut NoObserver)
        .unwrap();
    let p = &mut sim.model_mut().particles;
    p.hydraulic[17] = geosph_sph::particles::Hydraulic::Saturated;
    p.porosity[17] = n;
    sim.check_guards(1e-4)
}

#[test]
fn each_guard_trips_on_its_fault_and_names_the_particle() {
    let (v, id) = tripped(|s| s.model_mut().particles.velocity_half[17] = Vec2::new(0.0, 250.0));
    assert_eq!(v.quantity, Quantity::Speed);
    assert_eq!((v.count, v.worst[0].id), (1, id));
    assert!((v.worst[0].value - 250.0).abs() < 1e-9);

    let (v, id) = tripped(|s| s.model_mut().particles.position[17] = Vec2::new(1.0, -40.0));
    assert_eq!(v.quantity, Quantity::OutOfBounds);
    assert_eq!(v.worst[0].id, id);
    // The block spans y from 0.125 to 4.875 m (real particles) and the wall below it; the
    // bounds reach one model height below the lowest particle.
    assert!(v.worst[0].value > 30.0, "{}", v.worst[0].value);

    let (v, id) =
        tripped(|s| s.model_mut().particles.stress[17] = Sym3::new(f64::NAN, 0.0, 0.0, 0.0));
    assert_eq!(v.quantity, Quantity::NonFinite("stress"));
    assert_eq!(v.worst[0].id, id);

    let (v, id) = tripped(|s| s.model_mut().particles.pore_pressure[17] = f64::INFINITY);
    assert_eq!(v.quantity, Quantity::NonFinite("pore pressure"));
    assert_eq!(v.worst[0].id, id);

    // An excess pore pressure of 12 times (σ_v0 + p_atm) in a saturated particle whose
    // reference state is 20 kPa effective and 10 kPa of water; 9 times passes.
    let (v, id) = tripped(|s| {
        let p = &mut s.model_mut().particles;
        p.hydraulic[17] = geosph_sph::particles::Hydraulic::Saturated;
        p.vertical_stress_ref[17] = 20e3;
        p.pore_pressure_ref[17] = 10e3;
        p.pore_pressure[17] = 10e3 - 12.0 * (30e3 + geosph_sph::guard::ATMOSPHERIC_PRESSURE);
    });
    assert_eq!(v.quantity, Quantity::PorePressure);
    assert_eq!((v.count, v.worst[0].id), (1, id));
    assert!(v.to_string().contains("unphysical pore pressure"), "{v}");
    assert!(v.to_string().contains("max_pore_pressure_ratio"), "{v}");
    let mut sim = Simulation::build(block()).unwrap();
    let stages = shaking(1.0);
    let mut progress = RunProgress::default();
    sim.run_step(&stages, &mut progress, &mut NoObserver)
        .unwrap();
    let p = &mut sim.model_mut().particles;
    p.hydraulic[17] = geosph_sph::particles::Hydraulic::Saturated;
    p.vertical_stress_ref[17] = 20e3;
    p.pore_pressure_ref[17] = 10e3;
    p.pore_pressure[17] = 10e3 + 9.0 * (30e3 + geosph_sph::guard::ATMOSPHERIC_PRESSURE);
    sim.check_guards(1e-4)
        .expect("9 times the limit's base passes");

    // A saturated particle whose porosity rose from its material's 0.4 to 0.75: its volume
    // grew by (1 − 0.4)/(1 − 0.75) = 2.4, beyond the default factor 2; 0.68 (1.875) passes.
    let v = swollen(2.0, 0.75).unwrap_err();
    assert_eq!(v.quantity, Quantity::Volume);
    assert_eq!(v.count, 1);
    assert!(
        (v.worst[0].value - 2.4).abs() < 1e-9,
        "{}",
        v.worst[0].value
    );
    assert!(v.to_string().contains("unphysical volume change"), "{v}");
    assert!(v.to_string().contains("max_volume_ratio"), "{v}");
    swollen(2.0, 0.68).expect("a volume factor of 1.875 passes the default 2");
    // Shrinking counts too: n = 0.05 is a volume 0.6/0.95 = 0.632 of the initial one, a factor
    // 1.58, caught by a limit of 1.5 (no porosity can shrink a particle of n_0 = 0.4 by the
    // default factor 2: even n = 0 is a factor 1.67). 0 switches the guard off.
    let v = swollen(1.5, 0.05).unwrap_err();
    assert_eq!(v.quantity, Quantity::Volume);
    assert!(
        (v.worst[0].value - 0.6 / 0.95).abs() < 1e-9,
        "{}",
        v.worst[0].value
    );
    swollen(0.0, 0.95).expect("the guard is off");

    // A collapsed time step: a millionth of the first one.
    let mut sim = Simulation::build(block()).unwrap();
    let stages = shaking(1.0);
    let mut progress = RunProgress::default();
    sim.run_step(&stages, &mut progress, &mut NoObserver)
        .unwrap();
    let v = sim.check_guards(1e-12).unwrap_err();
    assert_eq!(v.quantity, Quantity::TimeStep);
    assert!(v.to_string().contains("collapsing time step"), "{v}");
}
