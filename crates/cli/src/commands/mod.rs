//! The subcommands of `geosph`, one file each (`run` and `resume` share `run/`), and what several
//! of them need: loading a case within the resource limits, building its model, and the worker
//! threads.

pub mod bench;
pub mod check;
pub mod element;
pub mod init;
pub mod motion;
pub mod plot;
pub mod run;

use crate::Failure;
use geosph_io::Plan;
use geosph_sph::{Simulation, SimulationError};
use std::path::Path;

/// Loads a case (the built-in quickstart without one); a model beyond the resource limits
/// (particle count, memory) is refused with its estimate unless `force`.
pub fn load_plan(case: Option<&Path>, force: bool) -> Result<Plan, Failure> {
    let limits = geosph_io::plan::Limits::default().with_force(force);
    match case {
        Some(path) => Ok(geosph_io::plan::load_with_limits(path, &limits)?),
        None => Ok(geosph_io::plan::from_text_with_limits(
            geosph_io::templates::QUICKSTART,
            Path::new("quickstart (built-in)"),
            Path::new("."),
            "quickstart",
            &limits,
        )?),
    }
}

/// Builds the model of `plan`; an inconsistent model is an input error naming the case file.
pub fn build(plan: &Plan) -> Result<Simulation, Failure> {
    Simulation::build(plan.model.clone()).map_err(|e| match e {
        SimulationError::Invalid(msg) => {
            Failure::input(format!("{}: {msg}", plan.source.display()))
        }
        other => Failure::Run(other.into()),
    })
}

/// What a model is, one line each: its particles (real and boundary, spacing, smoothing
/// length), the particles of each material, the base motion, the boundaries and the free-field
/// columns. `geosph check` prints it, and so does the banner of `geosph run` and `resume`.
pub fn describe_model(plan: &Plan, sim: &Simulation) -> Vec<String> {
    let model = sim.model();
    let n_real = model.particles.n_real;
    let mut lines = vec![format!(
        "particles: {n_real} real + {} boundary (spacing {} m, h = {:.4} m)",
        model.particles.len() - n_real,
        plan.model.lattice.spacing,
        plan.model.smoothing_length()
    )];
    let p = &model.particles;
    for (k, (m, c)) in model
        .materials()
        .iter()
        .zip(model.particles_per_material())
        .enumerate()
    {
        // A saturated material is dry above the water table unless it says otherwise: say how
        // much of it lies above (theory.md 2.10).
        let table = model.settings().water.map_or(f64::INFINITY, |w| w.table);
        let water = m.saturated.map(|sat| {
            let above = (0..n_real)
                .filter(|&i| p.material[i] as usize == k && p.position[i].y > table)
                .count();
            if sat.above_table {
                format!(", saturated; {above} above the water table (saturated_above_table)")
            } else {
                format!(", saturated below the water table; {above} dry above it")
            }
        });
        lines.push(format!(
            "  {:<20} {:>9} particles ({}{})",
            m.name,
            c,
            m.model.name(),
            water.unwrap_or_default()
        ));
    }
    if let Some((m, _)) = &plan.model.base_motion {
        let compliant = plan.model.sides.compliant_base().is_some();
        lines.push(format!(
            "motion: {}",
            geosph_io::motion_spec::describe_motion(m, compliant)
        ));
    }
    for b in model.boundaries() {
        lines.push(format!("boundary: {}", b.describe()));
    }
    if !sim.columns().is_empty() {
        let columns: Vec<String> = sim
            .columns()
            .iter()
            .map(|f| format!("{:?} ({} particles)", f.side, f.model().particles.n_real))
            .collect();
        lines.push(format!("free-field columns: {}", columns.join(", ")));
    }
    lines
}

/// Sets the number of worker threads (default: all cores) and returns the number in use.
pub fn set_threads(threads: Option<usize>) -> Result<usize, Failure> {
    if let Some(n) = threads {
        if n == 0 {
            return Err(Failure::input("--threads must be at least 1"));
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .map_err(|e| Failure::Run(e.into()))?;
    }
    Ok(rayon::current_num_threads())
}
