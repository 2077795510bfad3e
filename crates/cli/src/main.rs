//! `geosph`: SPH for large deformation of saturated soils under earthquake loading.
//!
//! A thin command-line layer over `geosph-io` (case files, output) and `geosph-sph` (the
//! solver). Exit codes: 0 success, 1 the run failed, 2 bad input.

mod progress;

use anyhow::Context;
use clap::{Parser, Subcommand};
use geosph_io::output::{ProbeWriter, SnapshotWriter, dynamic_flags};
use geosph_io::summary::{Summary, stage_summary};
use geosph_io::{InputError, Plan};
use geosph_sph::observer::Observers;
use geosph_sph::stage::StageKind;
use geosph_sph::{Simulation, SimulationError};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// Cost of one (real + boundary) particle-step of an elastic model, measured on the quickstart
/// case on the reference 2-core machine (970 ns with 1 thread, 670 ns with 2); used only for
/// the run-time estimate of `check`.
const NS_PER_PARTICLE_STEP: [f64; 2] = [970.0, 670.0];

#[derive(Parser)]
#[command(
    name = "geosph",
    version,
    about = "SPH for large deformation of saturated soils under earthquake loading"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a case (the built-in quickstart case when no file is given).
    Run {
        /// Case file (TOML).
        case: Option<PathBuf>,
        /// Output folder (default: [output] directory, or <case>_out beside the case file).
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Only print errors.
        #[arg(short, long)]
        quiet: bool,
    },
    /// Validate a case and print what a run would cost, without running it.
    Check {
        /// Case file (TOML).
        case: PathBuf,
    },
    /// Run a laboratory test on one material point (triaxial, simple shear, strain path) and
    /// write its history as CSV; cyclic tests print a one-line JSON summary on stdout.
    Element {
        /// Element-test spec (TOML, see docs/element-tests.md).
        spec: PathBuf,
        /// Output CSV file (default: <spec stem>.csv beside the spec).
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Also draw the classic views of the test into this PNG file.
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// Write a commented template case file to start from.
    Init {
        /// Name of the new case (writes NAME.toml; default `case`).
        name: Option<String>,
        /// Overwrite an existing file.
        #[arg(long)]
        force: bool,
    },
}

/// Errors sorted by exit code.
enum Failure {
    Input(String),
    Run(anyhow::Error),
}

impl From<InputError> for Failure {
    fn from(e: InputError) -> Self {
        Failure::Input(e.to_string())
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run {
            case,
            output,
            threads,
            quiet,
        } => run(case.as_deref(), output.as_deref(), threads, quiet),
        Command::Check { case } => check(&case),
        Command::Init { name, force } => init(name.as_deref(), force),
        Command::Element { spec, output, plot } => {
            element(&spec, output.as_deref(), plot.as_deref())
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(msg)) => {
            eprintln!("error: {msg}");
            ExitCode::from(2)
        }
        Err(Failure::Run(e)) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}

fn load_plan(case: Option<&Path>) -> Result<Plan, Failure> {
    match case {
        Some(path) => Ok(geosph_io::load(path)?),
        None => Ok(geosph_io::plan::from_text(
            geosph_io::templates::QUICKSTART,
            Path::new("quickstart (built-in)"),
            Path::new("."),
            "quickstart",
        )?),
    }
}

fn build(plan: &Plan) -> Result<Simulation, Failure> {
    Simulation::build(plan.model.clone()).map_err(|e| match e {
        SimulationError::Invalid(msg) => {
            Failure::Input(format!("{}: {msg}", plan.source.display()))
        }
        other => Failure::Run(other.into()),
    })
}

fn set_threads(threads: Option<usize>) -> Result<usize, Failure> {
    if let Some(n) = threads {
        if n == 0 {
            return Err(Failure::Input("--threads must be at least 1".into()));
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .map_err(|e| Failure::Run(e.into()))?;
    }
    Ok(rayon::current_num_threads())
}

fn run(
    case: Option<&Path>,
    output: Option<&Path>,
    threads: Option<usize>,
    quiet: bool,
) -> Result<(), Failure> {
    let threads = set_threads(threads)?;
    let plan = load_plan(case)?;
    let mut sim = build(&plan)?;
    let dir = plan.output_dir(output);
    std::fs::create_dir_all(&dir)
        .with_context(|| format!("cannot create the output folder {}", dir.display()))
        .map_err(Failure::Run)?;
    let fields = plan
        .output
        .fields
        .clone()
        .unwrap_or_else(|| geosph_io::case::Field::ALL.to_vec());
    let geostatic: Vec<bool> = plan
        .stages
        .iter()
        .map(|s| matches!(s.kind, StageKind::Geostatic { .. }))
        .collect();
    let mut snapshots = SnapshotWriter::new(
        &dir,
        &plan.name,
        plan.output.interval,
        fields,
        plan.output.boundary_particles,
        plan.output.geostatic_snapshots,
        geostatic,
    )
    .with_context(|| format!("cannot write into {}", dir.display()))
    .map_err(Failure::Run)?;
    let mut probes = ProbeWriter::new(
        &dir,
        &plan.probes,
        plan.output.probe_interval,
        dynamic_flags(&plan.stages),
    )
    .with_context(|| format!("cannot write probe files into {}", dir.display()))
    .map_err(Failure::Run)?;
    let n_total = sim.particles.len();
    if !quiet {
        eprintln!(
            "geosph {}: case `{}` ({}), {} particles + {} boundary particles, {} thread(s)",
            env!("CARGO_PKG_VERSION"),
            plan.name,
            plan.source.display(),
            sim.particles.n_real,
            n_total - sim.particles.n_real,
            threads
        );
        eprintln!("output: {}", dir.display());
    }
    let mut progress = progress::Progress::new(&plan.stages, quiet);
    let start = Instant::now();
    let result = {
        let mut all = Observers(vec![&mut snapshots, &mut probes, &mut progress]);
        sim.run(&plan.stages, &mut all)
    };
    let wall = start.elapsed().as_secs_f64();
    progress.finish();
    if !quiet {
        let t = &sim.work.timings;
        let phases = [
            ("neighbours", t.grid + t.neighbours),
            ("correction", t.correction),
            ("stress prep", t.stress_prep),
            ("momentum", t.momentum),
            ("kinematics", t.kinematics),
            ("constitutive", t.constitutive),
            ("boundaries", t.boundaries),
            ("integration", t.integration),
        ];
        let total: f64 = phases.iter().map(|p| p.1).sum::<f64>().max(1e-12);
        let list: Vec<String> = phases
            .iter()
            .map(|(n, v)| format!("{n} {v:.1} s ({:.0} %)", 100.0 * v / total))
            .collect();
        eprintln!("time per phase: {}", list.join(", "));
    }
    let flush = probes.flush();
    let counts = sim.particles_per_material();
    let (status, error, stages) = match &result {
        Ok(reports) => (
            "completed",
            None,
            reports.iter().map(stage_summary).collect(),
        ),
        Err(e) => ("failed", Some(e.to_string()), Vec::new()),
    };
    let summary = Summary {
        geosph_version: env!("CARGO_PKG_VERSION").into(),
        case: plan.name.clone(),
        status: status.into(),
        error,
        particles: sim.particles.n_real,
        boundary_particles: n_total - sim.particles.n_real,
        particles_per_material: sim
            .materials
            .iter()
            .zip(&counts)
            .map(|(m, &c)| (m.name.clone(), c))
            .collect(),
        steps: sim.step,
        simulated_time: sim.time,
        stages,
        wall_time: wall,
        threads,
        particle_steps_per_second: n_total as f64 * sim.step as f64 / wall.max(1e-9),
        snapshots: snapshots.count(),
        probes: plan.probes.iter().map(|p| p.name.clone()).collect(),
    };
    let summary_path = dir.join("summary.json");
    summary
        .write(&summary_path)
        .with_context(|| format!("cannot write {}", summary_path.display()))
        .map_err(Failure::Run)?;
    let reports = result.map_err(|e| Failure::Run(e.into()))?;
    flush.map_err(|e| Failure::Run(anyhow::anyhow!("{e}")))?;
    if !quiet {
        for r in &reports {
            eprintln!(
                "stage `{}`: {} steps, t = {:.3} → {:.3} s, ended by {}, final KE ratio {:.2e}, max speed {:.2e} m/s",
                r.name,
                r.steps,
                r.start_time,
                r.end_time,
                if r.end == geosph_sph::stage::StageEnd::Equilibrium {
                    "equilibrium"
                } else {
                    "duration"
                },
                r.kinetic_energy_ratio,
                r.max_speed
            );
        }
        eprintln!(
            "done: {} steps in {:.1} s ({:.2e} particle-steps/s); {} snapshots in {}; summary in {}",
            sim.step,
            wall,
            summary.particle_steps_per_second,
            snapshots.count(),
            snapshots.pvd_path().display(),
            summary_path.display()
        );
    }
    Ok(())
}

fn check(case: &Path) -> Result<(), Failure> {
    let plan = load_plan(Some(case))?;
    let mut sim = build(&plan)?;
    let stab = plan.stages[0].stabilisation;
    let dt = sim
        .evaluate(0.0, 0.0, &stab)
        .map_err(|e| Failure::Run(e.into()))?;
    let n_real = sim.particles.n_real;
    let n_total = sim.particles.len();
    println!("case `{}` ({}): valid", plan.name, plan.source.display());
    println!(
        "particles: {n_real} real + {} boundary (spacing {} m, h = {:.4} m)",
        n_total - n_real,
        plan.model.settings.spacing,
        plan.model.settings.smoothing_length
    );
    for (m, c) in sim.materials.iter().zip(sim.particles_per_material()) {
        println!("  {:<20} {:>9} particles ({})", m.name, c, m.model.name());
    }
    let limits = sim.time_step_limits();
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
    println!(
        "time step: {dt:.4e} s ({limit}; CFL number {})",
        plan.model.settings.cfl
    );
    let mut steps_total = 0.0;
    for s in &plan.stages {
        let steps = (s.duration / dt).ceil();
        steps_total += steps;
        let what = match s.kind {
            StageKind::Geostatic {
                damping,
                equilibrium,
            } => format!(
                "geostatic, damping {damping:.3} 1/s, {}",
                if equilibrium.is_some() {
                    "stops at equilibrium"
                } else {
                    "full duration"
                }
            ),
            StageKind::Dynamic { .. } => "dynamic".into(),
        };
        println!(
            "stage `{}`: {:.3} s, up to {:.0} steps ({what})",
            s.name, s.duration, steps
        );
    }
    let pairs = sim.work.neighbours.pair_count();
    let bytes = sim.memory_bytes();
    println!(
        "memory: about {:.1} MiB for the solver ({} bytes per particle, {} neighbour pairs)",
        bytes as f64 / (1 << 20) as f64,
        bytes / n_total,
        pairs
    );
    let threads = rayon::current_num_threads();
    let ns = if threads >= 2 {
        NS_PER_PARTICLE_STEP[1] * 2.0 / threads as f64
    } else {
        NS_PER_PARTICLE_STEP[0]
    };
    let seconds = steps_total * n_total as f64 * ns * 1e-9;
    println!(
        "estimated run time: {} on {} thread(s) (at most; geostatic stages may stop earlier)",
        progress::format_duration(seconds),
        threads
    );
    Ok(())
}

fn init(name: Option<&str>, force: bool) -> Result<(), Failure> {
    let name = name.unwrap_or("case");
    let path = if name.ends_with(".toml") {
        PathBuf::from(name)
    } else {
        PathBuf::from(format!("{name}.toml"))
    };
    if path.exists() && !force {
        return Err(Failure::Input(format!(
            "{} exists; use --force to overwrite it",
            path.display()
        )));
    }
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "case".into());
    let text =
        geosph_io::templates::TEMPLATE.replace("name = \"my-case\"", &format!("name = \"{stem}\""));
    std::fs::write(&path, text)
        .with_context(|| format!("cannot write {}", path.display()))
        .map_err(Failure::Run)?;
    println!(
        "wrote {}; check it with `geosph check {}`",
        path.display(),
        path.display()
    );
    Ok(())
}

fn element(spec: &Path, output: Option<&Path>, plot: Option<&Path>) -> Result<(), Failure> {
    use geosph_materials::element::{ElementError, ShearControl, Test};
    let plan = geosph_io::element_spec::load(spec)?;
    let out = output
        .map(Path::to_path_buf)
        .unwrap_or_else(|| spec.with_file_name(format!("{}.csv", plan.name)));
    let (history, failure) = match plan.test.run() {
        Ok(h) => (h, None),
        Err(f) => {
            let f = *f;
            if let ElementError::Invalid(m) = &f.error {
                return Err(Failure::Input(format!("{}: {m}", spec.display())));
            }
            (f.history, Some(f.error))
        }
    };
    geosph_io::element_spec::write_csv(&history, &out)
        .with_context(|| format!("cannot write {}", out.display()))
        .map_err(Failure::Run)?;
    eprintln!(
        "{} test `{}` ({}): {} rows written to {}",
        plan.spec.test.kind_name(),
        plan.name,
        plan.test.model.name(),
        history.rows.len(),
        out.display()
    );
    if let Some(png) = plot {
        let title = match &plan.test.test {
            Test::StrainPath { .. } => {
                format!("{}: strain path ({})", plan.name, plan.test.model.name())
            }
            t => format!(
                "{}: {} {} ({})",
                plan.name,
                drainage_name(t),
                plan.spec.test.kind_name(),
                plan.test.model.name()
            ),
        };
        geosph_io::plot::plot_element(&history, &plan.test.test, &plan.test.model, &title, png)
            .map_err(|e| Failure::Run(e.into()))?;
        eprintln!("plot written to {}", png.display());
    }
    if let Test::SimpleShear { control, .. } = &plan.test.test {
        let s = history.cyclic_summary();
        let json = serde_json::json!({
            "test": "simple-shear",
            "drainage": drainage_name(&plan.test.test),
            "control": match control {
                ShearControl::Stress { .. } => "stress",
                ShearControl::Strain { .. } => "strain",
            },
            "cycles_to_ru_0_95": s.cycles_to_ru,
            "cycles_to_gamma_3pct": s.cycles_to_gamma,
            "final_ru": s.final_ru,
            "cycles": s.cycles,
            "end": match (&failure, history.end) {
                (Some(_), _) => "failed",
                (None, Some(e)) => e.as_str(),
                (None, None) => "failed",
            },
        });
        println!("{json}");
    }
    match failure {
        None => Ok(()),
        Some(e) => Err(Failure::Run(anyhow::anyhow!(
            "{}: {e} (the {} rows before it are in {})",
            plan.source.display(),
            history.rows.len(),
            out.display()
        ))),
    }
}

fn drainage_name(test: &geosph_materials::element::Test) -> &'static str {
    use geosph_materials::element::{Drainage, Test};
    match test {
        Test::StrainPath { .. } => "prescribed-strain",
        t => match t.drainage() {
            Drainage::Undrained => "undrained",
            Drainage::Drained => "drained",
        },
    }
}
