//! `geosph check CASE`: validates a case and prints what a run would cost (size, memory, time
//! step, steps per stage, an estimate of the run time), without running it.

use crate::Failure;
use crate::commands::run::progress;
use crate::commands::{build, describe_model, load_plan};
use geosph_io::Plan;
use geosph_io::plan::clearance::{self, MIN_WAVELENGTHS};
use geosph_sph::Simulation;
use geosph_sph::boundary::walls::Side;
use geosph_sph::stage::{PorePressure, Stage, StageKind, StepMode};
use std::path::Path;

/// Measured cost of one real particle-step (boundary particles and free-field columns
/// included in the time), ns, with 1 and 2 threads, from `geosph bench` on the reference 2-core
/// machine (BENCHMARKS.md); used only for the run-time estimate of `check`.
#[derive(Debug, Clone, Copy)]
struct Rate {
    /// A dry model (workload `elastic-slope`).
    dry: [f64; 2],
    /// A saturated model before its sand liquefies (`liquefaction-slope`).
    saturated: [f64; 2],
    /// The same with its sand liquefied (`liquefied-slope`).
    liquefied: [f64; 2],
}

/// The rates of [`Rate`] as measured (BENCHMARKS.md, "Issue 16").
const RATE: Rate = Rate {
    dry: [925.0, 542.0],
    saturated: [1094.0, 652.0],
    liquefied: [1296.0, 732.0],
};

/// `geosph check CASE`: loads and builds the case, evaluates its first step and prints the
/// derived numbers.
pub fn check(case: &Path, force: bool) -> Result<(), Failure> {
    let plan = load_plan(Some(case), force)?;
    let mut sim = build(&plan)?;
    let mode = StepMode {
        stabilisation: plan.stages[0].stabilisation,
        ..Default::default()
    };
    let dt = sim
        .model_mut()
        .evaluate(&mode, 0.0, Default::default())
        .map_err(|e| Failure::Run(e.into()))?;
    outln!("case `{}` ({}): valid", plan.name, plan.source.display());
    outln!("{}", size(&plan));
    for line in describe_model(&plan, &sim) {
        outln!("{line}");
    }
    for line in side_clearances(&plan) {
        outln!("{line}");
    }
    outln!("{}", time_step(&plan, &sim, dt));
    let (mut steps_geostatic, mut steps_dynamic) = (0.0, 0.0);
    // A geostatic stage holds the pore pressure, so its step is the skeleton's (larger for
    // saturated soil, theory.md 4.2).
    let held = sim.model().time_step_limits_for(PorePressure::Hold);
    let dt_held = match plan.model.settings.fixed_time_step {
        Some(fixed) => fixed,
        None => held.step(),
    };
    // The compliant base's dashpots limit the step once the shaking has switched them on.
    let dt_base = dashpot_limit(&plan, &sim);
    if dt_base < dt {
        outln!(
            "time step while shaking: {dt_base:.4e} s (the compliant base's dashpots, theory.md 4.2)"
        );
    }
    for s in &plan.stages {
        let stage_dt = match s.mode().pore_pressure {
            PorePressure::Hold => dt_held,
            PorePressure::Integrate => dt.min(dt_base),
        };
        let steps = (s.duration / stage_dt).ceil();
        match s.kind {
            StageKind::Geostatic { .. } => steps_geostatic += steps,
            StageKind::Dynamic { .. } => steps_dynamic += steps,
        }
        outln!("{}", stage(s, steps));
    }
    let n_total = sim.model().particles.len();
    let bytes = sim.memory_bytes();
    outln!(
        "memory: about {:.1} MiB for the solver ({} bytes per particle, {} candidate pairs in the Verlet lists)",
        bytes as f64 / (1 << 20) as f64,
        bytes / n_total,
        sim.model().candidate_pairs()
    );
    let materials = sim.model().materials();
    let saturated = materials.iter().any(|m| m.saturated.is_some());
    let sand = materials
        .iter()
        .any(|m| m.saturated.is_some() && geosph_sph::liquefied_state::is_sand(m.model.name()));
    outln!(
        "{}",
        run_time(
            steps_geostatic,
            steps_dynamic,
            sim.model().particles.n_real as f64,
            saturated,
            sand
        )
    );
    Ok(())
}

/// The compliant base's time-step limit for the lightest particle of the bottom row (infinite
/// without a compliant base or with a fixed step).
fn dashpot_limit(plan: &Plan, sim: &Simulation) -> f64 {
    let Some(half_space) = plan.model.sides.compliant_base() else {
        return f64::INFINITY;
    };
    if plan.model.settings.fixed_time_step.is_some() {
        return f64::INFINITY;
    }
    let p = &sim.model().particles;
    let n = p.n_real;
    let spacing = plan.model.lattice.spacing;
    let bottom = p.position[..n]
        .iter()
        .fold(f64::INFINITY, |m, x| m.min(x.y));
    (0..n)
        .filter(|&i| p.position[i].y < bottom + 0.5 * spacing)
        .map(|i| {
            geosph_sph::boundary::compliant_base::dashpot_time_step(
                half_space,
                p.density[i],
                spacing,
            )
        })
        .fold(f64::INFINITY, f64::min)
}

/// The size of the model against the resource limits.
fn size(plan: &Plan) -> String {
    let limits = geosph_io::plan::Limits::default();
    format!(
        "size: {}; limits {} particles{}{}",
        plan.estimate.describe(),
        geosph_io::plan::thousands(limits.max_particles as u64),
        if limits.max_memory_bytes == u64::MAX {
            String::new()
        } else {
            format!(", {:.1} GB", limits.max_memory_bytes as f64 / 1e9)
        },
        if limits.exceeded_by(&plan.estimate).is_some() {
            " (exceeded: --force given)"
        } else {
            ""
        }
    )
}

/// For each lateral side that is not periodic: how far it stands from the nearest slope or
/// change of layering, in wavelengths of the motion's dominant period in the edge column's
/// slowest layer, with a warning below [`MIN_WAVELENGTHS`].
fn side_clearances(plan: &Plan) -> Vec<String> {
    clearance::side_clearances(plan)
        .iter()
        .map(|c| {
            let side = match c.side {
                Side::Left => "left",
                Side::Right => "right",
                Side::Base => "base",
            };
            match (c.distance, c.period, c.wavelengths()) {
                (None, _, _) => format!("{side} side: level ground of one layering across the model"),
                (Some(d), None, _) => format!(
                    "{side} side: {d:.1} m from the nearest slope or change of layering (no motion: no wavelength)"
                ),
                (Some(d), Some(t), Some(n)) => format!(
                    "{side} side: {d:.1} m from the nearest slope or change of layering, {n:.2} wavelengths of the dominant period {t:.3} s (Vs {:.0} m/s){}",
                    c.shear_speed,
                    if c.too_close() {
                        format!(
                            "; WARNING: closer than {MIN_WAVELENGTHS} wavelength, waves scattered by the slope reach the side before they leave its near field and are partly reflected (theory.md 6.3): widen the model"
                        )
                    } else {
                        String::new()
                    }
                ),
                (Some(d), Some(_), None) => format!("{side} side: {d:.1} m from the nearest slope or change of layering"),
            }
        })
        .collect()
}

/// The first time step `dt` and what limits it.
fn time_step(plan: &Plan, sim: &Simulation, dt: f64) -> String {
    let limits = sim.model().time_step_limits();
    let limit = if plan.model.settings.fixed_time_step.is_some() {
        "fixed in [solver]".to_string()
    } else if limits.boundary < limits.cfl.min(limits.diffusion) {
        format!(
            "the compliant base's dashpots, theory.md 4.2; CFL limit {:.4e} s",
            limits.cfl
        )
    } else if limits.diffusion < limits.cfl {
        format!(
            "pore-pressure diffusion limit, D = {:.3e} m²/s; CFL limit {:.4e} s",
            limits.largest_diffusivity, limits.cfl
        )
    } else if limits.diffusion.is_finite() {
        format!(
            "CFL limit, fastest wave {:.1} m/s; diffusion limit {:.4e} s",
            limits.fastest_wave, limits.diffusion
        )
    } else {
        format!("CFL limit, fastest wave {:.1} m/s", limits.fastest_wave)
    };
    format!(
        "time step: {dt:.4e} s ({limit}; CFL number {})",
        plan.model.settings.cfl
    )
}

/// A stage: its duration, the most steps it can take, and what kind of stage it is.
fn stage(s: &Stage, steps: f64) -> String {
    let what = match s.kind {
        StageKind::Geostatic {
            damping,
            equilibrium,
            elastic_initialisation,
        } => format!(
            "geostatic, damping {damping:.3} 1/s, {}, {}",
            if equilibrium.is_some() {
                "stops at equilibrium"
            } else {
                "full duration"
            },
            if elastic_initialisation {
                "elastic stand-in models"
            } else {
                "the materials' own models"
            }
        ),
        StageKind::Dynamic { .. } => "dynamic".into(),
    };
    format!(
        "stage `{}`: {:.3} s, up to {:.0} steps ({what})",
        s.name, s.duration, steps
    )
}

/// Nanoseconds per real particle-step at `rate` ([1 thread, 2 threads]) on the threads in use.
fn ns_per_particle_step(rate: [f64; 2]) -> f64 {
    let threads = rayon::current_num_threads();
    if threads >= 2 {
        rate[1] * 2.0 / threads as f64
    } else {
        rate[0]
    }
}

/// The run-time estimate from the steps of the geostatic and the dynamic stages of a model of
/// `n_real` particles, `saturated` or dry, with or without a sand that may liquefy.
fn run_time(geostatic: f64, dynamic: f64, n_real: f64, saturated: bool, sand: bool) -> String {
    let threads = rayon::current_num_threads();
    let base = if saturated { RATE.saturated } else { RATE.dry };
    let low = (geostatic + dynamic) * n_real * ns_per_particle_step(base) * 1e-9;
    let at_most = "at most; geostatic stages may stop earlier";
    if sand {
        let high = low
            + dynamic
                * n_real
                * (ns_per_particle_step(RATE.liquefied) - ns_per_particle_step(base))
                * 1e-9;
        format!(
            "estimated run time: {} to {} on {} thread(s) ({at_most}; the longer figure if all the \
             sand liquefies early in the shaking)",
            progress::format_duration(low),
            progress::format_duration(high),
            threads
        )
    } else {
        format!(
            "estimated run time: {} on {} thread(s) ({at_most})",
            progress::format_duration(low),
            threads
        )
    }
}
