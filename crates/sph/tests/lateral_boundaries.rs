//! Lateral boundaries that let scattered waves out (issue 14): the seed's layered elastic slope
//! with free-field sides against the same slope in a domain four times wider, compared over the
//! whole velocity history, not only the peak of the main pulse.

mod common;

use common::{Peaks, layered_at, stages};
use geosph_core::Vec2;
use geosph_motion::{Motion, Ricker};
use geosph_sph::{ModelSpec, Saturation, Simulation, Water};

/// Horizontal velocity histories at the crest (2 m behind its edge), mid-slope and the toe of
/// the layered slope with its crest edge at `xc` in a domain `width` m wide, 5 Hz Ricker pulse;
/// with `saturated`, the foundation is saturated below the toe level (see [`saturate`]).
fn slope_histories(width: f64, xc: f64, duration: f64, saturated: bool) -> Vec<Vec<(f64, f64)>> {
    let dx = 1.0;
    let mut spec = layered_at(
        width,
        xc,
        dx,
        true,
        true,
        Motion::Ricker(Ricker::new(0.05, 5.0)),
    );
    if saturated {
        saturate(&mut spec);
    }
    let mut sim = Simulation::build(spec).unwrap();
    let points = vec![
        Vec2::new(xc - 2.0, 20.0 - 0.5 * dx),
        Vec2::new(xc + 10.0, 15.0 - 0.5 * dx),
        Vec2::new(xc + 20.0, 10.0 - 0.5 * dx),
    ];
    let mut peaks = Peaks {
        peak: vec![0.0; points.len()],
        history: vec![Vec::new(); points.len()],
        points,
        free_field: Vec::new(),
    };
    sim.run(&stages(duration), &mut peaks).unwrap();
    peaks.history
}

/// Both materials saturated below a water table at the toe level (10 m: the foundation, while
/// the slope body above is dry), K_w = 1 GPa, k = 1e-5 m/s: nearly undrained at 5 Hz, so the P
/// waves the slope scatters into the foundation travel at the undrained speed (about 1,200 m/s).
fn saturate(spec: &mut ModelSpec) {
    let water = Water {
        bulk_modulus: 1e9,
        unit_weight: 9810.0,
        density: 1000.0,
        table: 10.0,
        drained_surface: true,
        inertial_seepage: true,
        surface_exchange: Default::default(),
    };
    for (m, void_ratio) in spec.materials.iter_mut().zip([0.7, 0.5]) {
        m.saturated = Some(Saturation::from_mixture(
            1e-5,
            m.density,
            void_ratio,
            water.density,
        ));
    }
    spec.settings.water = Some(water);
}

/// The largest difference of each history of `narrow` from the same point's in `wide`, in
/// per cent of the wide model's peak, printed and asserted below `bound` per cent.
fn compare(narrow: &[Vec<(f64, f64)>], wide: &[Vec<(f64, f64)>], bound: f64) {
    for (name, (a, b)) in ["crest", "mid-slope", "toe"]
        .iter()
        .zip(narrow.iter().zip(wide))
    {
        let peak = b.iter().map(|s| s.1.abs()).fold(0.0, f64::max);
        let (t_worst, diff) = a
            .iter()
            .map(|&(t, v)| (t, (v - at(b, t)).abs()))
            .fold((0.0, 0.0), |m, d| if d.1 > m.1 { d } else { m });
        let percent = 100.0 * diff / peak;
        println!(
            "{name}: peak |v_x| {peak:.5} m/s (wide); largest history difference {percent:.2} % of the peak at t = {t_worst:.3} s"
        );
        assert!(percent < bound, "{name}: {percent:.2} %");
    }
}

/// `history` (time, value), linearly interpolated at `t` (the two models' time steps differ
/// slightly: the CFL step follows the particle speeds).
fn at(history: &[(f64, f64)], t: f64) -> f64 {
    let k = history.partition_point(|s| s.0 < t);
    if k == 0 {
        return history[0].1;
    }
    if k >= history.len() {
        return history[history.len() - 1].1;
    }
    let (t0, v0) = history[k - 1];
    let (t1, v1) = history[k];
    v0 + (v1 - v0) * (t - t0) / (t1 - t0)
}

#[test]
fn slope_with_free_field_sides_matches_a_four_times_wider_model_over_the_whole_history() {
    // The seed's elastic slope as the project's cases have it (crest edge 23 m from the left
    // side, toe 17 m from the right, 60 m wide) against the same slope with 90 m more level
    // ground on each side (240 m), both with free-field sides, 1 m spacing, 5 Hz Ricker pulse
    // (wavelength 18 m in the soft layer: 18 particles). 3 s of shaking covers the pulse and the
    // waves the slope scatters to the narrow model's sides and back; the wide model's sides are
    // too far for theirs to return in that time.
    //
    // 8 %: the bound. For reference, a finite-element model with standard free-field
    // columns gives 5 % and 7.5 % (crest, mid-slope) for the same comparison, and dummies
    // moving with the free field gave 16 / 22 / 4 % here.
    let duration = 3.0;
    let narrow = slope_histories(60.0, 23.0, duration, false);
    let wide = slope_histories(240.0, 113.0, duration, false);
    compare(&narrow, &wide, 8.0);
}

// Not in CI: with the water's stiffness its 2 s cost about as much as the rest of this file,
// and the clean-clone CI had reached 19 min 48 s with it (20 min budget). Run it with
// `cargo test --release -p geosph-sph --test lateral_boundaries -- --ignored`.
#[test]
#[ignore = "about 75 s; the CI time budget: run with --ignored"]
fn saturated_slope_with_free_field_sides_matches_a_four_times_wider_model() {
    // The same comparison with the foundation saturated and nearly undrained (see `saturate`):
    // the P waves the slope scatters reach the sides through soil whose water carries them, while
    // the sides' normal dashpots take the skeleton's impedance (theory.md 6.3, decision 46).
    // Measured: 4.2 / 6.4 / 1.4 % (crest, mid-slope, toe). Through case files with a 1 s
    // geostatic stage the same slopes gave 4.2 / 6.4 / 1.5 %, and 5.2 / 7.9 / 2.8 % with the
    // undrained impedance the dashpots had before. The 8 % holds here too. 2 s of
    // shaking instead of 3 s (the water's stiffness makes each step three times shorter): the
    // largest differences of the 3 s runs were all before 1.2 s.
    let duration = 2.0;
    let narrow = slope_histories(60.0, 23.0, duration, true);
    let wide = slope_histories(240.0, 113.0, duration, true);
    compare(&narrow, &wide, 8.0);
}
