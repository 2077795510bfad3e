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

/// Cost of one (real + boundary) particle-step of an elastic model, measured on the quickstart
/// case on the reference 2-core machine (970 ns with 1 thread, 670 ns with 2); used only for
/// the run-time estimate of `check`.
const NS_PER_PARTICLE_STEP: [f64; 2] = [970.0, 670.0];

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
    let mut steps_total = 0.0;
    // A geostatic stage holds the pore pressure, so its step is the skeleton's (larger for
    // saturated soil, theory.md 4.2).
    let held = sim.model().time_step_limits_for(PorePressure::Hold);
    let dt_held = match plan.model.settings.fixed_time_step {
        Some(fixed) => fixed,
        None => held.cfl.min(held.diffusion),
    };
    for s in &plan.stages {
        let stage_dt = match s.mode().pore_pressure {
            PorePressure::Hold => dt_held,
            PorePressure::Integrate => dt,
        };
        let steps = (s.duration / stage_dt).ceil();
        steps_total += steps;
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
    outln!("{}", run_time(steps_total * n_total as f64));
    Ok(())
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

/// The run-time estimate for so many (real + boundary) particle-steps on the threads in use.
fn run_time(particle_steps: f64) -> String {
    let threads = rayon::current_num_threads();
    let ns = if threads >= 2 {
        NS_PER_PARTICLE_STEP[1] * 2.0 / threads as f64
    } else {
        NS_PER_PARTICLE_STEP[0]
    };
    format!(
        "estimated run time: {} on {} thread(s) (at most; geostatic stages may stop earlier)",
        progress::format_duration(particle_steps * ns * 1e-9),
        threads
    )
}
