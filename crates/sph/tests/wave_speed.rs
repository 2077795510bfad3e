//! V3 (theory.md 8): shear and compressional pulses travelling up an elastic column arrive with
//! `Vs = sqrt(G/ρ)` and `Vp = sqrt((K + 4G/3)/ρ)` within 2 %.
//!
//! Set-up: a periodic column 4 Δx wide and 60 m high (Δx = 0.5 m, h = 1.2 Δx, 480 particles) of
//! the seed's slope material (E = 40 MPa, ν = 0.35, ρ = 1800 kg/m³: Vs = 90.72 m/s,
//! Vp = 188.85 m/s), and a fixed base wall that moves with a Ricker velocity pulse (horizontal
//! for S, vertical for P). The periodic sides make the column laterally infinite, so the P wave
//! travels with the constrained modulus. The arrival delay between probes at y = 10 m and
//! y = 35 m is measured by cross-correlation, before the reflection from the free top reaches
//! the upper probe.
//!
//! Tolerance: 2 % (the figure). The discretisation error expected from the SPH
//! dispersion of the two gradient passes at 45 particles per wavelength is 0.4 %; the measured
//! errors are printed.

mod common;

use common::*;
use geosph_core::Vec2;
use geosph_motion::{Component, Motion, Ricker};
use geosph_sph::stabilisation::StabilisationParams;
use geosph_sph::stage::{Stage, StageKind};
use geosph_sph::{InitialStress, SideCondition, Simulation};

const VS: f64 = 90.718;
const VP: f64 = 188.853;

fn measured_speed(
    component: Component,
    peak_frequency: f64,
    t_max: f64,
    loaded: bool,
    stabilisation: StabilisationParams,
) -> f64 {
    let dx = 0.5;
    let motion = Motion::Ricker(Ricker::new(0.01, peak_frequency));
    let gravity = if loaded { 9.81 } else { 0.0 };
    let mut spec = column(
        4,
        120,
        dx,
        SideCondition::Periodic,
        FIXED,
        gravity,
        Some((motion, component)),
    );
    if loaded {
        spec.initial_stress = InitialStress::K0;
    }
    let mut sim = Simulation::build(spec).unwrap();
    let (y1, y2) = (10.0, 35.0);
    let mut rec = ProbeRecorder::new(vec![Vec2::new(1.0, y1), Vec2::new(1.0, y2)]);
    let stages = [Stage {
        name: "shake".into(),
        kind: StageKind::Dynamic { damping: 0.0 },
        duration: t_max,
        stabilisation,
    }];
    sim.run(&stages, &mut rec).unwrap();
    let pick = |k: usize| -> Vec<f64> {
        rec.velocity[k]
            .iter()
            .map(|v| {
                if component == Component::Horizontal {
                    v.x
                } else {
                    v.y
                }
            })
            .collect()
    };
    let d = delay(&rec.times, &pick(0), &pick(1), t_max);
    (y2 - y1) / d
}

fn no_artificial_stress() -> StabilisationParams {
    StabilisationParams {
        artificial_stress: 0.0,
        ..StabilisationParams::default()
    }
}

fn check(name: &str, measured: f64, exact: f64) {
    let err = (measured - exact).abs() / exact;
    println!(
        "{name}: measured {measured:.2} m/s, exact {exact:.2} m/s, error {:.2} %",
        100.0 * err
    );
    assert!(err < 0.02, "{name}: error {:.2} %", 100.0 * err);
}

// f_p = 4 Hz for S: wavelength 22.7 m = 45 Δx; the direct pulse has passed y = 35 m by 1.15 s,
// the free-surface reflection arrives there at 1.3 s.
// f_p = 8 Hz for P: wavelength 23.6 m = 47 Δx; the reflection reaches y = 35 m at 0.64 s.

#[test]
fn shear_wave_speed_in_a_stress_free_column() {
    let v = measured_speed(
        Component::Horizontal,
        4.0,
        1.2,
        false,
        no_artificial_stress(),
    );
    check("Vs, stress-free, no artificial stress", v, VS);
}

#[test]
fn compressional_wave_speed_in_a_stress_free_column() {
    let v = measured_speed(Component::Vertical, 8.0, 0.6, false, no_artificial_stress());
    check("Vp, stress-free, no artificial stress", v, VP);
}

#[test]
fn wave_speeds_in_a_gravity_loaded_column_with_default_stabilisation() {
    // The realistic case: geostatic (K0) compression, so the default artificial stress
    // (ε_as = 0.3, acting on tensile principal stresses only) stays inactive where the pulse
    // travels.
    let s = measured_speed(
        Component::Horizontal,
        4.0,
        1.2,
        true,
        StabilisationParams::default(),
    );
    check("Vs, gravity-loaded, default stabilisation", s, VS);
    let p = measured_speed(
        Component::Vertical,
        8.0,
        0.6,
        true,
        StabilisationParams::default(),
    );
    check("Vp, gravity-loaded, default stabilisation", p, VP);
}

#[test]
fn artificial_stress_slows_waves_in_tension() {
    // Characterisation, not a feature: in a stress-free column half of every cycle is tensile
    // and the artificial stress (ε_as = 0.3) softens the response. Measured: Vs −5.2 %,
    // Vp −3.4 %. This is why the term must stay off where soil is not under compression, and
    // why the verification above uses a gravity-loaded column.
    let with = measured_speed(
        Component::Horizontal,
        4.0,
        1.2,
        false,
        StabilisationParams::default(),
    );
    let without = measured_speed(
        Component::Horizontal,
        4.0,
        1.2,
        false,
        no_artificial_stress(),
    );
    println!("Vs with artificial stress {with:.2}, without {without:.2} m/s");
    assert!(with < 0.97 * without);
}
