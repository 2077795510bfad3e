//! The compliant base's time-step limit (theory.md 4.2, issue 16). Its dashpots act on the
//! bottom row through the predicted velocity of step 1 of 4.1, an explicit damping of rate
//! `γ = ρ_r C_p / (ρ Δx)` that Leap-Frog keeps stable only while `γ Δt < 1`. On the V1 column
//! (a soft layer on a stiff half-space, impedance ratio 0.205) that bound is far below the CFL
//! step: the shaking step is `C_b / γ` with `C_b` = [`DASHPOT_NUMBER`] = 0.5.

use geosph_motion::{Motion, Ricker};
use geosph_sph::Simulation;
use geosph_sph::boundary::compliant_base::{DASHPOT_NUMBER, HalfSpace, dashpot_time_step};
use geosph_sph::error::SimulationError;
use geosph_sph::observer::NoObserver;
use geosph_sph::stabilisation::StabilisationParams;
use geosph_sph::stage::{Stage, StageKind, StageReport};
use geosph_sph::verification::SiteColumn;

/// V1's column and its half-space (ρ_r = 2200 kg/m³, C_s = 400 m/s, ν = 0.25).
fn column() -> (SiteColumn, HalfSpace) {
    let column = SiteColumn::v1(StabilisationParams {
        artificial_stress: 0.0,
        ..StabilisationParams::default()
    });
    let half_space = HalfSpace {
        density: 2200.0,
        s_wave_speed: 400.0,
        p_wave_speed: 400.0 * 3f64.sqrt(),
    };
    (column, half_space)
}

/// One second of a Ricker pulse (8 Hz, 0.01 m/s) through V1's column with a fixed step, or
/// with the step of eq. 27 when `fixed` is `None`.
fn shake(fixed: Option<f64>) -> Result<Vec<StageReport>, SimulationError> {
    let (column, _) = column();
    let mut spec = column.spec(Motion::Ricker(Ricker::new(0.01, 8.0)));
    spec.settings.fixed_time_step = fixed;
    let mut sim = Simulation::build(spec)?;
    let stage = Stage {
        name: "pulse".into(),
        kind: StageKind::Dynamic { damping: 0.0 },
        duration: 1.0,
        stabilisation: column.stabilisation,
    };
    sim.run(&[stage], &mut NoObserver)
}

#[test]
fn the_shaking_step_of_a_soft_layer_on_a_stiff_half_space_is_the_dashpot_limit() {
    let (column, half_space) = column();
    let limit = dashpot_time_step(&half_space, column.rho, column.dx);
    // 0.5 · 1800 · 0.25 / (2200 · 692.8) s.
    assert!((limit - DASHPOT_NUMBER * 450.0 / (2200.0 * 400.0 * 3f64.sqrt())).abs() < 1e-12);
    let reports = shake(None).unwrap();
    let hi = reports[0].time_step_range.1;
    // The CFL step at the default Courant number is 0.2 · 0.3 / 186.9 = 3.2e-4 s, 2.2 times
    // the dashpot limit (1.48e-4 s): the limit sets every step (the last one is shortened to
    // end the stage). The limit follows the bottom row's density, which the pulse changes by
    // its strain (about 1e-8 here): 1e-6 relative.
    assert!((hi - limit).abs() < 1e-6 * limit, "{hi} {limit}");
    assert!(reports[0].max_speed < 0.1, "{}", reports[0].max_speed);
}

#[test]
fn the_dashpot_limit_keeps_the_base_stable_with_a_margin_of_about_two() {
    let (column, half_space) = column();
    let limit = dashpot_time_step(&half_space, column.rho, column.dx);
    // 1.6 times the limit (γΔt = 0.8): still stable, the incident pulse's peak 0.01 m/s doubled
    // at the surface and amplified by the layer stays well below 0.1 m/s (measured over a whole
    // record: 1.74 times the limit, γΔt = 0.87, gives V1's accuracy to the digits of the limit).
    let stable = shake(Some(1.6 * limit)).unwrap();
    assert!(stable[0].max_speed < 0.1, "{}", stable[0].max_speed);
    // 3 times the limit (γΔt = 1.5, beyond the bound γΔt < 1): the bottom row runs away and a
    // guard stops the run within the second (a Courant number of 0.3 without the limit did so
    // after 56 steps).
    match shake(Some(3.0 * limit)) {
        Err(SimulationError::Guard(_)) | Err(SimulationError::NonFinite { .. }) => {}
        other => panic!("expected a guard trip, got {other:?}"),
    }
}
