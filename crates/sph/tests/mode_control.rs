//! The particle-to-particle mode and its control (issue 15, theory.md 3.3): the V1 column on a
//! compliant base with the artificial viscosity at 0.02 and the velocity diffusion, against the
//! analytic layer response over a whole earthquake record and the transfer function of a pulse;
//! the energy left in a matched column; the checkerboard content of the velocity and shear
//! stress.

mod common;

use common::{FIXED, column as block};
use geosph_motion::{Accelerogram, Component, Format, Motion, Processing, Ricker, Units, process};
use geosph_sph::observer::NoObserver;
use geosph_sph::stabilisation::StabilisationParams;
use geosph_sph::stage::{Stage, StageKind};
use geosph_sph::verification::{SiteColumn, dft_amplitude, layer_transfer, pulse_energy_with};
use geosph_sph::{RunProgress, SideCondition, Simulation};

/// The stabilisation under test: viscosity 0.02 (the ceiling), the velocity diffusion
/// at its default (0.1), no stress diffusion, no artificial stress (a gravity-free wave test,
/// theory.md 3.2). The compliant base's antisymmetric dummies (theory.md 6.4, decision 66) are
/// what lets the velocity diffusion alone meet the bounds here.
fn controlled() -> StabilisationParams {
    StabilisationParams {
        alpha: 0.02,
        artificial_stress: 0.0,
        velocity_diffusion: 0.1,
        stress_diffusion: 0.0,
        ..StabilisationParams::default()
    }
}

#[test]
fn column_follows_the_layer_response_over_a_whole_record() {
    let Some(folder) = geosph_testdata::records_folder() else {
        return;
    };
    // Loma Prieta at Gilroy #1 (rock), 40 s: the seed's S1 input.
    let path = folder.join("RSN763_LOMAP_GIL067.AT2");
    let acc = Accelerogram::read(&path, Format::At2, Units::G).unwrap();
    let record = process(&acc, &Processing::default()).unwrap();
    let duration = record.record_duration();
    let h = SiteColumn::v1(controlled())
        .respond(Motion::Record(record), duration, 0.005)
        .unwrap();
    let rms = h.relative_rms_error();
    let (cv, ct) = (
        h.velocity_checkerboard.content(),
        h.shear_stress_checkerboard.content(),
    );
    println!(
        "whole record: rms difference {:.2} % of the analytic; checkerboard content: velocity {cv:.2e}, shear stress {ct:.2e}",
        100.0 * rms
    );
    // The 5 % rms over the whole record (measured 2.93 %, 2.92 % before the dashpot
    // limit of theory.md 4.2; 5.02 % with the base's first form, whose dummies all carried the
    // base line's stress; what remains is mostly the dispersion of the record's shortest
    // waves, 10-20 Hz at 20-40 particles per wavelength).
    assert!(rms < 0.05, "{rms}");
    // The bound on the alternating part of the fields, 1e-3 of their energy
    // (measured: velocity 6.9e-6, shear stress 3.6e-4; with the optional stress diffusion as well
    // 5.7e-7 and 1.3e-6 with the base's first form; with neither diffusion 6.0e-4 and 1.2e-3).
    assert!(cv < 1e-3 && ct < 1e-3, "{cv} {ct}");
}

/// Frequency and value of the largest sample of `y` within `[lo, hi]`.
fn largest(f: &[f64], y: &[f64], lo: f64, hi: f64) -> (f64, f64) {
    f.iter()
        .zip(y)
        .filter(|(f, _)| **f >= lo && **f <= hi)
        .fold((0.0, 0.0), |b, (f, y)| if *y > b.1 { (*f, *y) } else { b })
}

#[test]
fn transfer_function_peaks_with_the_mode_control() {
    // A Ricker pulse (8 Hz) followed for 20 s, long enough for the response at the first
    // resonance to decay through the base (radiation damping only).
    let ricker = Ricker::new(0.01, 8.0);
    let h = SiteColumn::v1(controlled())
        .respond(Motion::Ricker(ricker), 20.0, 0.005)
        .unwrap();
    let freqs: Vec<f64> = (0..=1600).map(|k| 0.2 + k as f64 * 0.005).collect();
    let outcrop: Vec<f64> = (0..h.surface.len())
        .map(|k| 2.0 * geosph_motion::VelocityHistory::velocity(&ricker, k as f64 * 0.005))
        .collect();
    let top = dft_amplitude(&h.surface, 0.005, &freqs);
    let bottom = dft_amplitude(&outcrop, 0.005, &freqs);
    let tf: Vec<f64> = top.iter().zip(&bottom).map(|(a, b)| a / b).collect();
    let amp = layer_transfer(1.25, 20.0, 100.0, 1800.0 * 100.0 / (2200.0 * 400.0));
    for (n, fn_) in [1.25, 3.75].into_iter().enumerate() {
        let (f, peak) = largest(&freqs, &tf, fn_ - 0.4, fn_ + 0.4);
        println!("f{} = {f:.3} Hz ({fn_}), |H| = {peak:.3} ({amp:.3})", n + 1);
        // The 1 % on the resonance frequencies, within the 0.005 Hz frequency grid
        // (measured 0.0 and -0.13 %), and its 3 % on the peaks: 4.874 and 4.824 against 4.889
        // (-0.3 %, -1.3 %; 4.877 for the first before the dashpot limit of theory.md 4.2; -4.4 %
        // and -7.8 % with the base's first form, whose dummies all carried the base line's
        // stress and fed the alternating mode, theory.md 6.4).
        assert!((f / fn_ - 1.0).abs() < 0.01, "{f}");
        assert!((peak / amp - 1.0).abs() < 0.03, "{peak}");
    }
}

#[test]
fn matched_column_keeps_no_energy_after_the_pulse() {
    let e = pulse_energy_with(80, true, Component::Horizontal, 1.5, controlled()).unwrap();
    let peak = e.iter().map(|e| e.1).fold(0.0, f64::max);
    let late = e
        .iter()
        .filter(|e| e.0 >= 1.15)
        .map(|e| e.1)
        .fold(0.0, f64::max);
    println!(
        "energy left after the pulse: {:.2e} of the peak",
        late / peak
    );
    // The 1e-4 (measured 2.6e-7, 2.7e-7 before the dashpot limit; 4.6e-4 with the
    // base's first form, 3e-4 with the viscosity 0.1 and no diffusion).
    assert!(late / peak < 1e-4, "{}", late / peak);
}

/// Kinetic energy of a periodic elastic block, 4 x 40 particles at 0.25 m, whose particles
/// start with a horizontal velocity that alternates from row to row (0.01 m/s), after 0.05 s
/// (about 20 crossings of a particle spacing by the S wave) with `stabilisation`, over the
/// initial energy.
fn alternating_mode_left(stabilisation: StabilisationParams) -> f64 {
    let spec = block(4, 40, 0.25, SideCondition::Periodic, FIXED, 0.0, None);
    let mut sim = Simulation::build(spec).unwrap();
    {
        let p = &mut sim.model_mut().particles;
        for i in 0..p.n_real {
            let row = (p.position[i].y / 0.25).floor() as i64;
            let v = if row % 2 == 0 { 0.01 } else { -0.01 };
            p.velocity_half[i].x = v;
            p.velocity[i].x = v;
        }
    }
    let e0 = sim.model().particles.kinetic_energy();
    let stage = Stage {
        name: "free".into(),
        kind: StageKind::Dynamic { damping: 0.0 },
        duration: 0.05,
        stabilisation,
    };
    sim.run(&[stage], &mut NoObserver).unwrap();
    sim.model().particles.kinetic_energy() / e0
}

#[test]
fn the_velocity_diffusion_damps_the_alternating_mode_that_the_sums_cannot_see() {
    let off = StabilisationParams {
        alpha: 0.0,
        artificial_stress: 0.0,
        velocity_diffusion: 0.0,
        stress_diffusion: 0.0,
        ..StabilisationParams::default()
    };
    let free = alternating_mode_left(off);
    let damped = alternating_mode_left(StabilisationParams {
        velocity_diffusion: 0.1,
        ..off
    });
    let viscous = alternating_mode_left(StabilisationParams { alpha: 0.1, ..off });
    println!(
        "alternating mode, energy left after 0.05 s: no stabilisation {free:.3}, viscosity 0.1 {viscous:.3}, velocity diffusion 0.1 {damped:.2e}"
    );
    // Without stabilisation the mode is (nearly) a zero-energy mode: the corrected sums are
    // blind to it away from the base wall, so most of its energy stays.
    assert!(free > 0.5, "{free}");
    // The diffusion's rate on the mode is about 4 δ_v c_p / Δx = 300 /s (theory.md 3.3): in
    // 0.05 s the interior energy falls by e^-30; what is left (1.7e-3) sits in the rows next
    // to the base wall, whose dummies keep exciting it.
    assert!(damped < 0.05 * viscous.min(free), "{damped} {viscous}");
}

/// The rms shear stress of a periodic elastic block at rest, 4 x 40 particles at 0.25 m, whose
/// particles are given a shear stress that alternates from row to row (10 kPa) a few steps into
/// a dynamic stage (the diffusion acts on the change since the start of its window, theory.md
/// 3.3), 0.05 s later, with `stabilisation`, over its initial value.
fn alternating_stress_left(stabilisation: StabilisationParams) -> f64 {
    let spec = block(4, 40, 0.25, SideCondition::Periodic, FIXED, 0.0, None);
    let mut sim = Simulation::build(spec).unwrap();
    let stages = [Stage {
        name: "free".into(),
        kind: StageKind::Dynamic { damping: 0.0 },
        duration: 0.05,
        stabilisation,
    }];
    let mut progress = RunProgress::default();
    for _ in 0..5 {
        sim.run_step(&stages, &mut progress, &mut NoObserver)
            .unwrap();
    }
    {
        let p = &mut sim.model_mut().particles;
        for i in 0..p.n_real {
            let row = (p.position[i].y / 0.25).floor() as i64;
            p.stress[i].xy = if row % 2 == 0 { 1e4 } else { -1e4 };
        }
    }
    while !sim
        .run_step(&stages, &mut progress, &mut NoObserver)
        .unwrap()
    {}
    let p = &sim.model().particles;
    let n = p.n_real as f64;
    (p.stress[..p.n_real]
        .iter()
        .map(|s| s.xy * s.xy)
        .sum::<f64>()
        / n)
        .sqrt()
        / 1e4
}

#[test]
fn the_stress_diffusion_removes_the_alternating_stress_that_no_motion_shows() {
    let velocity_only = StabilisationParams {
        alpha: 0.1,
        artificial_stress: 0.0,
        velocity_diffusion: 0.1,
        stress_diffusion: 0.0,
        ..StabilisationParams::default()
    };
    let frozen = alternating_stress_left(velocity_only);
    let diffused = alternating_stress_left(StabilisationParams {
        stress_diffusion: 0.1,
        ..velocity_only
    });
    println!(
        "alternating shear stress left after 0.05 s: velocity terms only {frozen:.3}, with the stress diffusion 0.1 {diffused:.2e}"
    );
    // The alternating stress has no SPH divergence, so it drives no motion that the viscosity
    // or the velocity diffusion could damp: it stays (frozen in, theory.md 3.3).
    assert!(frozen > 0.5, "{frozen}");
    // With the stress diffusion it goes: measured 0.043 of the rms left after 0.05 s (0.92
    // without); the bound is a tenth of the frozen value.
    assert!(diffused < 0.1 * frozen, "{frozen} -> {diffused}");
}
