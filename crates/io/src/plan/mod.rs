//! From a case file to a ready-to-run plan: parse (once), validate every value against what is
//! physical and consistent, and build the solver's typed inputs. Every failure is an
//! [`InputError`] that names the file, line, column and key.
//!
//! One file per part: [`validate`] (the context and checks of single values),
//! [`clearance`] (how far the sides stand from the slope, for `geosph check`),
//! [`toml_errors`] (parse errors located at their key), [`limits`] (model size and limits),
//! [`materials`], [`model`] (domain, regions, boundaries, motion) and [`stages`] (stages,
//! probes, output); this file holds the entry points and the solver, guard and water tables.

pub mod clearance;
mod limits;
pub(crate) mod materials;
mod model;
mod stages;
pub(crate) mod toml_errors;
pub(crate) mod validate;

pub use limits::{
    BOUNDING_BOX_SLACK, BYTES_PER_CELL, BYTES_PER_PARTICLE, DEFAULT_MAX_PARTICLES, Limits,
    MAX_CELLS, ResourceEstimate, machine_memory, thousands,
};
pub use stages::ProbePlan;
pub use validate::{MAX_DENSITY, MIN_DENSITY};

use crate::case::{
    Boundaries, Case, DrainageSpec, GuardsSpec, InitialStressSpec, Output, Solver, WaterSpec,
};
use crate::error::{InputError, KeyPath};
use geosph_sph::guard::GuardThresholds;
use geosph_sph::material::{SurfaceExchange, Water};
use geosph_sph::stabilisation::StabilisationParams;
use geosph_sph::stage::Stage;
use geosph_sph::{InitialStress, ModelSpec, Settings};
use std::path::{Path, PathBuf};
use toml_errors::parse_error;
use validate::Ctx;

/// Everything needed to run a case.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Case name.
    pub name: String,
    /// The case file (or a label for built-in cases).
    pub source: PathBuf,
    /// Folder against which relative paths resolve.
    pub base_dir: PathBuf,
    /// The model.
    pub model: ModelSpec,
    /// Stages in order.
    pub stages: Vec<Stage>,
    /// Probes.
    pub probes: Vec<ProbePlan>,
    /// Output settings from the case.
    pub output: Output,
    /// The parsed case (for reference and the summary).
    pub case: Case,
    /// Particles and memory of the model, counted on the filled lattice.
    pub estimate: ResourceEstimate,
}

impl Plan {
    /// Output folder: `override_dir` if given, else `[output] directory` resolved against the
    /// case folder, else `<case stem>_out` beside the case file.
    pub fn output_dir(&self, override_dir: Option<&Path>) -> PathBuf {
        if let Some(d) = override_dir {
            return d.to_path_buf();
        }
        match &self.output.directory {
            Some(d) => self.base_dir.join(d),
            None => self.base_dir.join(format!("{}_out", self.name)),
        }
    }
}

/// Reads, parses, validates and builds a case file, refusing models beyond the default
/// [`Limits`].
pub fn load(path: &Path) -> Result<Plan, InputError> {
    load_with_limits(path, &Limits::default())
}

/// Reads, parses, validates and builds a case file, refusing models beyond `limits` (unless
/// `limits.force`).
pub fn load_with_limits(path: &Path, limits: &Limits) -> Result<Plan, InputError> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        InputError::file(
            path,
            match e.kind() {
                std::io::ErrorKind::NotFound => "case file not found".to_string(),
                std::io::ErrorKind::InvalidData => {
                    "cannot read the case file: it is not UTF-8 text".to_string()
                }
                _ => format!("cannot read the case file: {e}"),
            },
        )
    })?;
    let base_dir = path
        .parent()
        .map(|p| {
            if p.as_os_str().is_empty() {
                Path::new(".")
            } else {
                p
            }
        })
        .unwrap_or(Path::new("."))
        .to_path_buf();
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "case".into());
    from_text_with_limits(&text, path, &base_dir, &stem, limits)
}

/// Parses and builds a case from its text; `source` names it in messages. Refuses models
/// beyond the default [`Limits`].
pub fn from_text(
    text: &str,
    source: &Path,
    base_dir: &Path,
    stem: &str,
) -> Result<Plan, InputError> {
    from_text_with_limits(text, source, base_dir, stem, &Limits::default())
}

/// As [`from_text`], refusing models beyond `limits` (unless `limits.force`).
pub fn from_text_with_limits(
    text: &str,
    source: &Path,
    base_dir: &Path,
    stem: &str,
    limits: &Limits,
) -> Result<Plan, InputError> {
    let case: Case = toml::from_str(text).map_err(|e| parse_error(text, source, &e))?;
    let ctx = Ctx { text, source };
    build(&ctx, case, base_dir, stem, limits)
}

/// The steps of building a plan, in the order the case's tables are checked.
fn build(
    ctx: &Ctx<'_>,
    case: Case,
    base_dir: &Path,
    stem: &str,
    limits: &Limits,
) -> Result<Plan, InputError> {
    let d = &case.domain;
    let grid = model::domain(ctx, d, limits)?;
    let s = &case.solver;
    let (cfl, default_stab) = solver(ctx, s)?;
    let guards = guards(ctx, &case.guards)?;
    let water = water(ctx, case.water.as_ref(), &case.boundaries)?;
    let materials = materials::materials(ctx, &case.materials, water.as_ref())?;
    let lattice = model::regions(ctx, &case.regions, d, &grid, &materials)?;
    let static_sides = model::boundaries(ctx, &case.boundaries, &lattice, &grid, limits)?;
    let speeds = model::shear_speeds_at_rest(&lattice, &materials, water.as_ref(), grid.gravity);
    let f_max = speeds.slowest / (10.0 * grid.dx);
    let mut base_motion = model::motion(ctx, case.motion.as_ref(), base_dir, f_max)?;
    let sides = model::sides(ctx, &case.boundaries, &static_sides, &mut base_motion)?;
    // Only a soil whose stand-in is not the model itself needs the re-equilibration.
    let stand_ins = materials
        .iter()
        .any(|m| !matches!(m.model, geosph_materials::AnyModel::LinearElastic(_)));
    let stages = stages::stages(ctx, &case.stages, &default_stab, &speeds, stand_ins)?;
    let probes = stages::probes(ctx, &case.probes, d, &grid, &lattice)?;
    stages::output(ctx, &case.output)?;

    let sk = |k: &str| KeyPath::root("solver").key(k);
    let model = ModelSpec {
        lattice,
        materials,
        sides,
        base_motion,
        initial_stress: match d.initial_stress {
            InitialStressSpec::Zero => InitialStress::Zero,
            InitialStressSpec::K0 => InitialStress::K0,
        },
        settings: Settings {
            smoothing_ratio: grid.ratio,
            gravity: grid.gravity,
            cfl,
            fixed_time_step: s.time_step,
            diffusion_number: ctx.range(
                sk("diffusion_number"),
                s.diffusion_number,
                1e-3,
                0.5,
                "the diffusion number",
            )?,
            water,
        },
        guards,
    };
    Ok(Plan {
        name: case.case.name.clone().unwrap_or_else(|| stem.to_string()),
        source: ctx.source.to_path_buf(),
        base_dir: base_dir.to_path_buf(),
        model,
        stages,
        probes,
        output: case.output.clone(),
        estimate: static_sides.estimate,
        case,
    })
}

/// `[solver]`: the Courant number and the stabilisation of stages that do not set their own
/// (the time step is checked here, the diffusion number with the settings).
fn solver(ctx: &Ctx<'_>, s: &Solver) -> Result<(f64, StabilisationParams), InputError> {
    let sk = |k: &str| KeyPath::root("solver").key(k);
    let cfl = ctx.range(sk("cfl"), s.cfl, 1e-3, 0.5, "the Courant number")?;
    if let Some(t) = s.time_step {
        ctx.positive(sk("time_step"), t, "s")?;
    }
    let default_stab = StabilisationParams {
        alpha: ctx.non_negative(sk("artificial_viscosity"), s.artificial_viscosity)?,
        beta: ctx.non_negative(
            sk("artificial_viscosity_quadratic"),
            s.artificial_viscosity_quadratic,
        )?,
        artificial_stress: ctx.non_negative(sk("artificial_stress"), s.artificial_stress)?,
        pore_pressure_diffusion: ctx
            .non_negative(sk("pore_pressure_diffusion"), s.pore_pressure_diffusion)?,
        velocity_diffusion: ctx.non_negative(sk("velocity_diffusion"), s.velocity_diffusion)?,
        stress_diffusion: ctx.non_negative(sk("stress_diffusion"), s.stress_diffusion)?,
    };
    Ok((cfl, default_stab))
}

/// `[guards] max_volume_ratio`: 0 (off) or a factor above 1 (a factor of 1 or less would stop
/// every run at its first step).
fn volume_ratio(ctx: &Ctx<'_>, v: f64) -> Result<f64, InputError> {
    let path = KeyPath::root("guards").key("max_volume_ratio");
    let v = ctx.non_negative(path.clone(), v)?;
    if v == 0.0 || v > 1.0 {
        Ok(v)
    } else {
        Err(ctx.err(
            path,
            format!("a volume factor must be above 1 (or 0 to switch the guard off), found {v}"),
        ))
    }
}

/// `[guards]`.
fn guards(ctx: &Ctx<'_>, g: &GuardsSpec) -> Result<GuardThresholds, InputError> {
    let gk = |k: &str| KeyPath::root("guards").key(k);
    let guards = GuardThresholds {
        max_speed: ctx.positive(gk("max_speed"), g.max_speed, "m/s")?,
        domain_margin: ctx.range(
            gk("domain_margin"),
            g.domain_margin,
            0.0,
            1e3,
            "model sizes",
        )?,
        min_time_step_ratio: ctx.range(
            gk("min_time_step_ratio"),
            g.min_time_step_ratio,
            0.0,
            1.0,
            "the fraction of the first time step",
        )?,
        max_pore_pressure_ratio: ctx
            .non_negative(gk("max_pore_pressure_ratio"), g.max_pore_pressure_ratio)?,
        max_volume_ratio: volume_ratio(ctx, g.max_volume_ratio)?,
    };
    Ok(guards)
}

/// `[water]`, with the drainage of free surfaces from `[boundaries]`.
fn water(
    ctx: &Ctx<'_>,
    w: Option<&WaterSpec>,
    b: &Boundaries,
) -> Result<Option<Water>, InputError> {
    let Some(w) = w else {
        return Ok(None);
    };
    let wk = |k: &str| KeyPath::root("water").key(k);
    Ok(Some(Water {
        table: ctx.finite(&wk("table"), w.table)?,
        bulk_modulus: ctx.positive(wk("bulk_modulus"), w.bulk_modulus, "Pa")?,
        unit_weight: ctx.positive(wk("unit_weight"), w.unit_weight, "N/m³")?,
        density: ctx.density(wk("density"), w.density)?,
        drained_surface: b.surface_drainage == DrainageSpec::Drained,
        inertial_seepage: w.inertial_seepage,
        surface_exchange: match w.surface_exchange {
            crate::case::SurfaceExchangeSpec::Hydrostatic => SurfaceExchange::Hydrostatic,
            crate::case::SurfaceExchangeSpec::Darcy => SurfaceExchange::Darcy,
        },
    }))
}
