//! Restart at the library level (issue 8): a run saved at some step, restored into a model
//! freshly built from the same description and carried on to the end, must end in exactly the
//! state of the uninterrupted run. "Exactly" is checked on the encoded state itself (every
//! column of every particle, every material variable, the boundaries, the clock): the two
//! encodings must be byte for byte equal. Configurations the program-level tests do not reach:
//! a periodic model, a wall moving with the base motion, a checkpoint taken between two stages
//! and one in the middle of an equilibrium-terminated geostatic stage.

mod common;

use common::*;
use geosph_core::persist::{Decoder, Encoder};
use geosph_motion::{Component, Motion, Ricker};
use geosph_sph::RunProgress;
use geosph_sph::observer::NoObserver;
use geosph_sph::stabilisation::StabilisationParams;
use geosph_sph::stage::{Equilibrium, Stage, StageKind};
use geosph_sph::{ModelSpec, SideCondition, Simulation};

fn stages() -> Vec<Stage> {
    vec![
        Stage {
            name: "geostatic".into(),
            kind: StageKind::Geostatic {
                elastic_initialisation: true,
                damping: 20.0,
                equilibrium: Some(Equilibrium {
                    kinetic_energy_ratio: 1e-3,
                    max_speed: 1e-3,
                }),
            },
            duration: 0.3,
            stabilisation: StabilisationParams::geostatic(),
        },
        Stage {
            name: "shake".into(),
            kind: StageKind::Dynamic { damping: 0.0 },
            duration: 0.15,
            stabilisation: StabilisationParams::default(),
        },
    ]
}

fn encoded(sim: &Simulation, progress: &RunProgress) -> Vec<u8> {
    let mut e = Encoder::new();
    sim.save_state(&mut e);
    e.put(progress);
    e.into_bytes()
}

/// Runs `spec` through [`stages`] uninterrupted, and again saved where `save_here` first holds,
/// restored into a fresh model and finished; asserts both end states are identical.
fn assert_restart_exact(spec: &ModelSpec, save_here: impl Fn(&Simulation, &RunProgress) -> bool) {
    let stages = stages();
    let mut reference = Simulation::build(spec.clone()).unwrap();
    let mut progress = RunProgress::default();
    while !reference
        .run_step(&stages, &mut progress, &mut NoObserver)
        .unwrap()
    {}
    let expected = encoded(&reference, &progress);

    let mut first = Simulation::build(spec.clone()).unwrap();
    let mut progress = RunProgress::default();
    while !save_here(&first, &progress) {
        assert!(
            !first
                .run_step(&stages, &mut progress, &mut NoObserver)
                .unwrap(),
            "the run ended before the save point"
        );
    }
    let saved = encoded(&first, &progress);
    drop(first);
    let mut resumed = Simulation::build(spec.clone()).unwrap();
    let mut d = Decoder::new(&saved);
    resumed.restore_state(&mut d).unwrap();
    let mut progress: RunProgress = d.get().unwrap();
    d.finish().unwrap();
    while !resumed
        .run_step(&stages, &mut progress, &mut NoObserver)
        .unwrap()
    {}
    assert_eq!(resumed.model().step(), reference.model().step());
    assert!(
        encoded(&resumed, &progress) == expected,
        "the resumed run ends in another state"
    );
}

fn periodic_shaken_column() -> ModelSpec {
    let motion = Motion::Ricker(Ricker::new(0.05, 8.0));
    column(
        6,
        20,
        0.5,
        SideCondition::Periodic,
        FIXED,
        9.81,
        Some((motion, Component::Horizontal)),
    )
}

#[test]
fn periodic_model_with_a_moving_base_restarts_exactly_between_the_stages() {
    // The geostatic stage has just ended (by its equilibrium test or its duration): the next
    // step applies the stage switch.
    assert_restart_exact(&periodic_shaken_column(), |_, p| p.stage == 1 && !p.begun);
}

#[test]
fn periodic_model_with_a_moving_base_restarts_exactly_while_shaking() {
    assert_restart_exact(&periodic_shaken_column(), |sim, p| {
        p.stage == 1 && sim.model().time() - p.start_time > 0.05
    });
}

#[test]
fn walled_block_restarts_exactly_in_the_middle_of_an_equilibrium_stage() {
    // The peak kinetic energy of the stage so far decides when it ends: it must survive.
    let spec = column(8, 16, 0.5, FREE_SLIP, FIXED, 9.81, None);
    assert_restart_exact(&spec, |sim, p| {
        p.stage == 0 && p.begun && sim.model().time() > 0.1
    });
}
