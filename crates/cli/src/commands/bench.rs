//! `geosph bench`: the standard performance workloads (issue 6), timed with output off.
//!
//! Workloads start from the K0 state of the shipped cases and run dynamic steps with the
//! seismic boundaries active (compliant base, free-field columns) under a Ricker input, so that
//! no record is needed:
//! - `elastic-slope`: the seed's elastic slope (23,250 particles at 0.2 m);
//! - `liquefaction-slope`: the seed's liquefaction slope (SANISAND-Sf sand, MCC clay, elastic
//!   bedrock; about 23,500 particles at 0.5 m);
//! - `liquefied-slope`: the liquefaction slope with its sand liquefied before the timed steps
//!   (every saturated sand particle driven at its material point through undrained cyclic shear
//!   to 5 % of its initial mean effective stress, `geosph_sph::liquefied_state`), so that the
//!   constitutive update is timed in the semifluidised state a lateral spread reaches;
//! - `scaled`: the elastic slope with `scale` times as many particles (spacing 0.2/√scale).

use crate::Failure;
use crate::commands::set_threads;
use geosph_io::Plan;
use geosph_sph::Simulation;
use geosph_sph::boundary::free_field::SideProfiles;
use geosph_sph::stage::{Stage, StageKind, StepMode};
use std::path::Path;
use std::time::Instant;

/// One benchmark measurement.
#[derive(Debug, Clone, serde::Serialize)]
pub struct BenchResult {
    /// Workload name.
    pub workload: String,
    /// Real particles.
    pub particles: usize,
    /// Real + boundary particles, including the free-field columns.
    pub total_particles: usize,
    /// Steps timed.
    pub steps: u64,
    /// Threads.
    pub threads: usize,
    /// Wall time of the timed steps, s.
    pub wall_time: f64,
    /// Real particle-steps per second.
    pub particle_steps_per_second: f64,
    /// Nanoseconds per real particle-step.
    pub ns_per_particle_step: f64,
    /// Seconds per phase (neighbours, correction, stress prep, momentum, kinematics, pore
    /// pressure, constitutive, boundaries, integration).
    pub phases: Vec<(String, f64)>,
    /// Peak resident memory of the process divided by the real particles, bytes (includes
    /// the program, the thread stacks and the transient set-up data).
    pub peak_memory_per_particle: f64,
    /// Resident memory added by the model (resident set after the timed steps minus before
    /// the case was read) divided by the real particles, bytes: all solver state, including
    /// the free-field columns and allocator slack.
    pub resident_memory_per_particle: f64,
    /// Memory held by the solver's arrays divided by the real particles, bytes.
    pub solver_memory_per_particle: f64,
    /// Time step, s.
    pub time_step: f64,
    /// Verlet-list rebuilds during the timed steps (main model).
    pub neighbour_rebuilds: u64,
}

/// The case text of a workload, with a Ricker input in place of the record.
fn workload_text(name: &str, scale: f64) -> anyhow::Result<String> {
    let ricker = "[motion]\ntype = \"ricker\"\namplitude = 0.2\npeak_frequency = 3.0\n";
    let replace_motion = |text: &str| -> String {
        let start = text.find("[motion]").expect("case has a [motion] table");
        let end = text[start..]
            .find("\n[[stage]]")
            .map_or(text.len(), |k| start + k);
        format!("{}{}{}", &text[..start], ricker, &text[end..])
    };
    match name {
        "elastic-slope" => Ok(replace_motion(geosph_io::templates::ELASTIC_SLOPE)),
        "liquefaction-slope" | "liquefied-slope" => {
            Ok(replace_motion(geosph_io::templates::LIQUEFACTION_SLOPE))
        }
        "scaled" => {
            let dx = 0.2 / scale.sqrt();
            let text = replace_motion(geosph_io::templates::ELASTIC_SLOPE);
            Ok(text.replace("spacing = 0.2\n", &format!("spacing = {dx}\n")))
        }
        other => Err(anyhow::anyhow!(
            "unknown workload `{other}` (expected elastic-slope, liquefaction-slope, \
             liquefied-slope or scaled)"
        )),
    }
}

/// Peak resident set size of this process, bytes (Linux `VmHWM`), if known.
fn peak_rss() -> Option<f64> {
    proc_status_kb("VmHWM:")
}

/// Current resident set size of this process, bytes (Linux `VmRSS`), if known.
fn current_rss() -> Option<f64> {
    proc_status_kb("VmRSS:")
}

fn proc_status_kb(key: &str) -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with(key))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
}

/// Builds and times one workload.
pub fn run_workload(name: &str, steps: u64, scale: f64) -> anyhow::Result<BenchResult> {
    let rss_before = current_rss();
    let text = workload_text(name, scale)?;
    // The scaled workload is meant to go beyond the default size limits.
    let limits = geosph_io::plan::Limits::default().with_force(true);
    let plan: Plan = geosph_io::plan::from_text_with_limits(
        &text,
        Path::new(name),
        Path::new("."),
        name,
        &limits,
    )?;
    let stab = plan.stages[0].stabilisation;
    let mut sim = Simulation::build(plan.model)?;
    if name == "liquefied-slope" {
        let settings = geosph_sph::liquefied_state::Liquefaction::default();
        let start = Instant::now();
        let r = geosph_sph::liquefied_state::liquefy(sim.model_mut(), &settings)?;
        eprintln!(
            "liquefied-slope: {} sand particles ({} distinct states) driven in {:.1} s; {} reached \
             p'/p'0 = {}, mean p'/p'0 {:.3}",
            r.particles,
            r.distinct_states,
            start.elapsed().as_secs_f64(),
            r.liquefied,
            settings.target_ratio,
            r.mean_ratio
        );
    }
    let mode = StepMode {
        stabilisation: stab,
        ..StepMode::default()
    };
    let dt = sim
        .model_mut()
        .evaluate(&mode, 0.0, SideProfiles::default())?;
    let stage = |n: u64| Stage {
        name: "bench".into(),
        kind: StageKind::Dynamic { damping: 0.0 },
        duration: n as f64 * dt * (1.0 - 1e-9),
        stabilisation: stab,
    };
    // Warm-up: allocation of every buffer, first neighbour lists.
    let warm = 5;
    sim.run(&[stage(warm)], &mut geosph_sph::observer::NoObserver)?;
    sim.reset_timings();
    let step0 = sim.model().step();
    let builds0 = sim.model().neighbour_rebuilds();
    let start = Instant::now();
    sim.run(&[stage(steps)], &mut geosph_sph::observer::NoObserver)?;
    let wall = start.elapsed().as_secs_f64();
    let done = sim.model().step() - step0;
    let n_real = sim.model().particles.n_real;
    let total = sim.total_particles();
    let t = sim.model().timings();
    // The model's own phases; what the wall time holds beyond them is the free-field columns'
    // steps (and the stage loop).
    let mut phases: Vec<(String, f64)> = t
        .phases()
        .iter()
        .map(|(name, seconds)| (name.to_string(), *seconds))
        .collect();
    phases.push(("free-field columns".into(), (wall - t.total()).max(0.0)));
    let solver_bytes = sim.memory_bytes();
    Ok(BenchResult {
        workload: if name == "scaled" {
            format!("scaled x{scale}")
        } else {
            name.to_string()
        },
        particles: n_real,
        total_particles: total,
        steps: done,
        threads: rayon::current_num_threads(),
        wall_time: wall,
        particle_steps_per_second: n_real as f64 * done as f64 / wall,
        ns_per_particle_step: wall * 1e9 / (n_real as f64 * done as f64),
        phases,
        peak_memory_per_particle: peak_rss().map_or(f64::NAN, |b| b / n_real as f64),
        resident_memory_per_particle: match (rss_before, current_rss()) {
            (Some(a), Some(b)) => (b - a) / n_real as f64,
            _ => f64::NAN,
        },
        solver_memory_per_particle: solver_bytes as f64 / n_real as f64,
        time_step: dt,
        neighbour_rebuilds: sim.model().neighbour_rebuilds() - builds0,
    })
}

/// Prints a result as a table.
pub fn print_table(r: &BenchResult) {
    println!(
        "workload {}: {} particles ({} with boundaries and free-field columns), {} steps of {:.3e} s, {} thread(s)",
        r.workload, r.particles, r.total_particles, r.steps, r.time_step, r.threads
    );
    println!(
        "  wall {:.3} s, {:.3e} particle-steps/s, {:.0} ns per particle-step, {} neighbour-list rebuild(s)",
        r.wall_time, r.particle_steps_per_second, r.ns_per_particle_step, r.neighbour_rebuilds
    );
    println!(
        "  memory: model resident {:.0} B/particle (solver arrays {:.0}), process peak {:.0} B/particle",
        r.resident_memory_per_particle, r.solver_memory_per_particle, r.peak_memory_per_particle
    );
    let total: f64 = r.phases.iter().map(|p| p.1).sum::<f64>().max(1e-12);
    for (name, v) in &r.phases {
        println!("  {name:<20} {v:8.3} s  {:5.1} %", 100.0 * v / total);
    }
}

/// `geosph bench`: times the chosen workloads (default: the three slopes) and prints a table or
/// JSON lines.
pub fn bench(
    workload: Option<&str>,
    steps: u64,
    threads: Option<usize>,
    scale: f64,
    json: bool,
) -> Result<(), Failure> {
    set_threads(threads)?;
    if !(scale >= 1.0 && scale.is_finite()) {
        return Err(Failure::input(format!(
            "--scale must be >= 1, found {scale}"
        )));
    }
    let names: Vec<&str> = match workload {
        None => vec!["elastic-slope", "liquefaction-slope", "liquefied-slope"],
        Some("all") => vec![
            "elastic-slope",
            "liquefaction-slope",
            "liquefied-slope",
            "scaled",
        ],
        Some(w) => vec![w],
    };
    for name in names {
        let r = run_workload(name, steps, scale).map_err(Failure::Input)?;
        if json {
            outln!("{}", serde_json::to_string(&r).unwrap_or_default());
        } else {
            print_table(&r);
        }
    }
    Ok(())
}
