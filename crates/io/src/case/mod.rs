//! The case file schema (TOML), parsed once at the edge into these typed structs.
//!
//! Every table rejects unknown keys. Units are SI and stated on each field; `docs/case-format.md`
//! is the user-facing reference and must follow this file (the test `case_format_doc` checks
//! that it documents every key the schema takes). The tables of the materials, one per model,
//! are in `case/materials.rs`.

mod materials;

pub use materials::{CommonKeys, LinearElasticSpec, MaterialSpec, MccSpec, SanisandSpec};

use geosph_sph::stabilisation::StabilisationParams;
use serde::Deserialize;

/// A whole case file.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Optional metadata.
    #[serde(default)]
    pub case: CaseInfo,
    /// Domain extent, particle spacing, gravity.
    pub domain: Domain,
    /// Numerical settings.
    #[serde(default)]
    pub solver: Solver,
    /// Materials, referenced by name from regions.
    #[serde(rename = "material", default)]
    pub materials: Vec<MaterialSpec>,
    /// Regions filled with particles; later regions override earlier ones.
    #[serde(rename = "region", default)]
    pub regions: Vec<Region>,
    /// How the sides and base are closed.
    #[serde(default)]
    pub boundaries: Boundaries,
    /// Input motion applied at the base during dynamic stages.
    #[serde(default)]
    pub motion: Option<MotionSpec>,
    /// Pore water and water table (needed by saturated materials).
    #[serde(default)]
    pub water: Option<WaterSpec>,
    /// Stages, run in order.
    #[serde(rename = "stage", default)]
    pub stages: Vec<StageSpec>,
    /// Points whose time histories are recorded.
    #[serde(rename = "probe", default)]
    pub probes: Vec<Probe>,
    /// Snapshot and history output.
    #[serde(default)]
    pub output: Output,
    /// Thresholds of the run guards.
    #[serde(default)]
    pub guards: GuardsSpec,
}

/// `[guards]`: when a run is stopped as having gone wrong (docs/reliability.md).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GuardsSpec {
    /// Largest admissible particle speed, m/s (default 100).
    #[serde(default = "default_max_speed")]
    pub max_speed: f64,
    /// How far particles may go beyond the model's initial bounding box, in model widths
    /// (x) and heights (y) (default 1).
    #[serde(default = "default_domain_margin")]
    pub domain_margin: f64,
    /// Smallest admissible time step as a fraction of the first one (default 1e-3).
    #[serde(default = "default_min_time_step_ratio")]
    pub min_time_step_ratio: f64,
    /// Largest |excess pore pressure| as a multiple of the total vertical stress at the start
    /// of shaking plus the atmospheric pressure (default 10; 0 switches it off).
    #[serde(default = "default_max_pore_pressure_ratio")]
    pub max_pore_pressure_ratio: f64,
    /// Largest change of a saturated particle's volume (from its porosity, grains
    /// incompressible), as a factor either way (default 2; 0 switches it off).
    #[serde(default = "default_max_volume_ratio")]
    pub max_volume_ratio: f64,
}

fn default_max_speed() -> f64 {
    geosph_sph::guard::DEFAULT_MAX_SPEED
}
fn default_domain_margin() -> f64 {
    geosph_sph::guard::DEFAULT_DOMAIN_MARGIN
}
fn default_min_time_step_ratio() -> f64 {
    geosph_sph::guard::DEFAULT_MIN_TIME_STEP_RATIO
}
fn default_max_pore_pressure_ratio() -> f64 {
    geosph_sph::guard::DEFAULT_MAX_PORE_PRESSURE_RATIO
}
fn default_max_volume_ratio() -> f64 {
    geosph_sph::guard::DEFAULT_MAX_VOLUME_RATIO
}

impl Default for GuardsSpec {
    fn default() -> Self {
        GuardsSpec {
            max_speed: default_max_speed(),
            domain_margin: default_domain_margin(),
            min_time_step_ratio: default_min_time_step_ratio(),
            max_pore_pressure_ratio: default_max_pore_pressure_ratio(),
            max_volume_ratio: default_max_volume_ratio(),
        }
    }
}

/// `[case]`: descriptive metadata.
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CaseInfo {
    /// Short name, used in the summary (default: the file stem).
    pub name: Option<String>,
    /// Free text.
    pub description: Option<String>,
}

/// `[domain]`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Domain {
    /// Horizontal extent `[x_min, x_max]`, m. Lateral boundaries sit at the ends.
    pub x: [f64; 2],
    /// Vertical extent `[y_min, y_max]`, m (y upward). The base sits at `y_min`.
    pub y: [f64; 2],
    /// Particle spacing Δx, m. The extents must be whole multiples of it.
    pub spacing: f64,
    /// Smoothing ratio h / Δx (theory.md 1.2: 1.2 by default, 1.2–1.5 allowed).
    #[serde(default = "default_smoothing_ratio")]
    pub smoothing_ratio: f64,
    /// Gravitational acceleration, m/s², acting along −y.
    #[serde(default = "default_gravity")]
    pub gravity: f64,
    /// Initial stress: `zero` (stress-free; let a geostatic stage load the model) or `k0`
    /// (overburden with σ_h = K0 σ_v, theory.md eq. 68).
    #[serde(default)]
    pub initial_stress: InitialStressSpec,
}

fn default_smoothing_ratio() -> f64 {
    1.2
}

fn default_gravity() -> f64 {
    geosph_core::constants::DEFAULT_GRAVITY
}

/// Initial stress choice.
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum InitialStressSpec {
    /// Stress-free.
    #[default]
    Zero,
    /// Overburden with the material's K0.
    K0,
}

/// `[solver]`: numerical settings. The stabilisation defaults are the solver's own
/// ([`StabilisationParams::default`]).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Solver {
    /// Courant number C_CFL of theory.md eq. 27 (0.2 default; 0.001–0.5 accepted).
    #[serde(default = "default_cfl")]
    pub cfl: f64,
    /// A fixed time step, s, overriding the CFL estimate (for experts; unstable if too large).
    pub time_step: Option<f64>,
    /// Diffusion number C_d of the pore-pressure time-step limit C_d h² / D (default 0.1).
    #[serde(default = "default_diffusion_number")]
    pub diffusion_number: f64,
    /// Linear artificial viscosity α_Π (theory.md 3.1), default for every stage (default 0.1).
    #[serde(default = "default_alpha")]
    pub artificial_viscosity: f64,
    /// Quadratic artificial viscosity β_Π (default 0).
    #[serde(default = "default_beta")]
    pub artificial_viscosity_quadratic: f64,
    /// Artificial stress coefficient ε_as (theory.md 3.2); 0 switches it off (default 0.3).
    #[serde(default = "default_eps_as")]
    pub artificial_stress: f64,
    /// Pore-pressure diffusion δ_p (theory.md 3.3, eq. 26); 0 switches it off.
    #[serde(default = "default_delta_p")]
    pub pore_pressure_diffusion: f64,
    /// Velocity diffusion δ_v (theory.md 3.3): damps the particle-to-particle mode; 0 switches
    /// it off.
    #[serde(default = "default_delta_v")]
    pub velocity_diffusion: f64,
    /// Stress diffusion δ_σ (theory.md 3.3): removes the frozen-in particle-to-particle stress
    /// mode; 0 switches it off.
    #[serde(default = "default_delta_s")]
    pub stress_diffusion: f64,
}

fn default_cfl() -> f64 {
    geosph_sph::model::DEFAULT_CFL
}
fn default_diffusion_number() -> f64 {
    0.1
}
fn default_alpha() -> f64 {
    StabilisationParams::default().alpha
}
fn default_beta() -> f64 {
    StabilisationParams::default().beta
}
fn default_eps_as() -> f64 {
    StabilisationParams::default().artificial_stress
}
fn default_delta_p() -> f64 {
    StabilisationParams::default().pore_pressure_diffusion
}
fn default_delta_v() -> f64 {
    StabilisationParams::default().velocity_diffusion
}
fn default_delta_s() -> f64 {
    StabilisationParams::default().stress_diffusion
}

impl Default for Solver {
    fn default() -> Self {
        Solver {
            cfl: default_cfl(),
            time_step: None,
            diffusion_number: default_diffusion_number(),
            artificial_viscosity: default_alpha(),
            artificial_viscosity_quadratic: default_beta(),
            artificial_stress: default_eps_as(),
            pore_pressure_diffusion: default_delta_p(),
            velocity_diffusion: default_delta_v(),
            stress_diffusion: default_delta_s(),
        }
    }
}

/// `[[region]]`: a rectangle or polygon filled with one material.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Region {
    /// Name of the material.
    pub material: String,
    /// `[[x_min, y_min], [x_max, y_max]]`, m.
    pub rectangle: Option<[[f64; 2]; 2]>,
    /// Vertices `[[x, y], ...]` in order (either orientation), m; at least three.
    pub polygon: Option<Vec<[f64; 2]>>,
}

/// `[boundaries]`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Boundaries {
    /// Left side (x = x_min): `free-slip` (default), `fixed`, `free` or `periodic`.
    #[serde(default = "default_side")]
    pub left: SideKind,
    /// Right side (x = x_max): as `left`.
    #[serde(default = "default_side")]
    pub right: SideKind,
    /// Base (y = y_min): `fixed` (default), `free-slip` or `free`.
    #[serde(default = "default_base")]
    pub base: SideKind,
    /// Pore-water condition of the left wall (default impermeable).
    #[serde(default)]
    pub left_drainage: DrainageSpec,
    /// Pore-water condition of the right wall (default impermeable).
    #[serde(default)]
    pub right_drainage: DrainageSpec,
    /// Pore-water condition of the base wall (default impermeable).
    #[serde(default)]
    pub base_drainage: DrainageSpec,
    /// Pore-water condition of free surfaces of saturated soil (default drained).
    #[serde(default = "default_surface_drainage")]
    pub surface_drainage: DrainageSpec,
    /// Left side in dynamic stages: `free-field` or `same` (default: as in static stages).
    #[serde(default)]
    pub dynamic_left: DynamicSideSpec,
    /// Right side in dynamic stages: `free-field` or `same`.
    #[serde(default)]
    pub dynamic_right: DynamicSideSpec,
    /// Base in dynamic stages: `compliant` or `same`.
    #[serde(default)]
    pub dynamic_base: DynamicBaseSpec,
    /// The elastic half-space under a compliant base.
    pub half_space: Option<HalfSpaceSpec>,
}

/// A lateral side in dynamic stages.
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum DynamicSideSpec {
    /// As in static stages.
    #[default]
    Same,
    /// Free-field column and dashpots (theory.md 6.3).
    FreeField,
}

/// The base in dynamic stages.
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum DynamicBaseSpec {
    /// As in static stages (a rigid base, moving with [motion] if it is a wall).
    #[default]
    Same,
    /// Compliant base: the motion enters as a stress, dashpots absorb (theory.md 6.4).
    Compliant,
}

/// `[boundaries.half_space]`: give the two wave speeds, or Young's modulus and Poisson's ratio.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HalfSpaceSpec {
    /// Density ρ_r, kg/m³.
    pub density: f64,
    /// Shear-wave speed C_s, m/s.
    pub shear_wave_speed: Option<f64>,
    /// Compressional-wave speed C_p, m/s.
    pub p_wave_speed: Option<f64>,
    /// Young's modulus, Pa (instead of the wave speeds).
    pub young_modulus: Option<f64>,
    /// Poisson's ratio (with `young_modulus`).
    pub poisson_ratio: Option<f64>,
}

fn default_surface_drainage() -> DrainageSpec {
    DrainageSpec::Drained
}

fn default_side() -> SideKind {
    SideKind::FreeSlip
}
fn default_base() -> SideKind {
    SideKind::Fixed
}

impl Default for Boundaries {
    fn default() -> Self {
        Boundaries {
            left: default_side(),
            right: default_side(),
            base: default_base(),
            left_drainage: DrainageSpec::Impermeable,
            right_drainage: DrainageSpec::Impermeable,
            base_drainage: DrainageSpec::Impermeable,
            surface_drainage: DrainageSpec::Drained,
            dynamic_left: DynamicSideSpec::Same,
            dynamic_right: DynamicSideSpec::Same,
            dynamic_base: DynamicBaseSpec::Same,
            half_space: None,
        }
    }
}

/// `[water]`: pore-water properties and the water table.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WaterSpec {
    /// Elevation of the water table, m: hydrostatic pore pressure γ_w (table − y) below it.
    pub table: f64,
    /// Bulk modulus K_w, Pa (default 2.2e9; the seed uses 1e9).
    #[serde(default = "default_water_bulk")]
    pub bulk_modulus: f64,
    /// Unit weight γ_w, N/m³ (default 9810).
    #[serde(default = "default_water_unit_weight")]
    pub unit_weight: f64,
    /// Density ρ_w, kg/m³ (default 1000).
    #[serde(default = "default_water_density")]
    pub density: f64,
    /// Include the inertial seepage term of the pore-pressure equation (default true).
    #[serde(default = "default_true")]
    pub inertial_seepage: bool,
    /// How drained free surfaces exchange water with the outside: `"hydrostatic"` (default,
    /// held at the hydrostatic pressure) or `"darcy"` (through a Darcy link; only the water
    /// let out comes back).
    #[serde(default)]
    pub surface_exchange: SurfaceExchangeSpec,
}

/// `[water] surface_exchange`.
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum SurfaceExchangeSpec {
    /// Held at the hydrostatic pressure: water leaves and enters freely.
    #[default]
    Hydrostatic,
    /// A Darcy link to the surface; only the water let out comes back.
    Darcy,
}

fn default_water_bulk() -> f64 {
    2.2e9
}
fn default_water_unit_weight() -> f64 {
    9810.0
}
fn default_water_density() -> f64 {
    1000.0
}

/// Whether a boundary lets pore water through.
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum DrainageSpec {
    /// No flow.
    #[default]
    Impermeable,
    /// Pore pressure held hydrostatic: zero excess pore pressure.
    Drained,
}

/// Kinds of side and base boundaries.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum SideKind {
    /// No-slip wall of dummy particles (moves with the input motion when it is the base).
    Fixed,
    /// Roller wall of dummy particles: no normal motion, no shear traction.
    FreeSlip,
    /// No boundary: a traction-free surface.
    Free,
    /// Periodic (left and right together).
    Periodic,
}

/// `[motion]`: the input at the base.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(tag = "type", rename_all = "kebab-case")]
pub enum MotionSpec {
    /// Ricker wavelet in velocity.
    Ricker(RickerSpec),
    /// Sine pulse in velocity.
    Sine(SineSpec),
    /// A recorded accelerogram (docs/motions.md).
    Record(RecordSpec),
}

/// Direction of the input motion.
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum ComponentSpec {
    /// Horizontal (shear waves).
    #[default]
    Horizontal,
    /// Vertical (compressional waves).
    Vertical,
}

/// Keys of a `type = "record"` motion.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RecordSpec {
    /// The record file: an absolute path, or a name looked for next to the case file and then
    /// in the folders of `GEOSPH_MOTION_PATH`.
    pub file: String,
    /// `at2`, `two-column` or `one-column` (default: `at2` for a `.AT2` file, else
    /// `one-column` when `dt` is given, else `two-column`).
    pub format: Option<FormatSpec>,
    /// Time step of a one-column series, s.
    pub dt: Option<f64>,
    /// Units of the values: `g` (default for AT2; required for text series), `m/s2`, `cm/s2`.
    pub units: Option<UnitsSpec>,
    /// Direction of the base motion (default horizontal).
    #[serde(default)]
    pub component: ComponentSpec,
    /// Scale factor (default 1); exclusive with `target_pga`.
    pub scale: Option<f64>,
    /// Scale the processed record to this peak ground acceleration, g.
    pub target_pga: Option<f64>,
    /// `outcrop` (default: the input is half the recorded motion) or `within`.
    #[serde(default)]
    pub site: SiteSpec,
    /// Fraction of the record tapered at each end (default 0.02).
    pub taper: Option<f64>,
    /// Zeros appended after the record, s (default 5).
    pub padding: Option<f64>,
    /// Baseline correction: `true` (default, linear velocity trend), `false`, `"linear"`,
    /// `"quadratic"` or `"none"`.
    pub baseline: Option<BaselineSpec>,
    /// Low-pass corner, Hz, or `"auto"` for the model's resolvable frequency
    /// f_max = Vs,min / (10 Δx) (default: no filter).
    pub lowpass: Option<LowpassSpec>,
}

/// Record file layouts.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum FormatSpec {
    /// PEER `.AT2`.
    At2,
    /// Two columns: time (s), value.
    TwoColumn,
    /// Values only, at step `dt`.
    OneColumn,
}

/// Units of a record's values.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
pub enum UnitsSpec {
    /// Multiples of 9.80665 m/s².
    #[serde(rename = "g")]
    G,
    /// m/s².
    #[serde(rename = "m/s2", alias = "m/s^2")]
    MetresPerSecondSquared,
    /// cm/s².
    #[serde(rename = "cm/s2", alias = "cm/s^2", alias = "gal")]
    CentimetresPerSecondSquared,
}

/// Where the record was made.
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum SiteSpec {
    /// On rock outcrop: the incident wave is half the record.
    #[default]
    Outcrop,
    /// Within a column (downhole): used as is; not for a compliant base.
    Within,
}

/// `baseline`: a switch or a kind.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(untagged)]
pub enum BaselineSpec {
    /// `true` (linear) or `false` (none).
    Switch(bool),
    /// `"linear"`, `"quadratic"` or `"none"`.
    Kind(BaselineKind),
}

/// Named baseline corrections.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum BaselineKind {
    /// Least-squares linear trend of the velocity.
    Linear,
    /// Linear velocity trend, then a quadratic on the displacement.
    Quadratic,
    /// No correction.
    None,
}

/// `lowpass`: a corner frequency or `"auto"`.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum LowpassSpec {
    /// Corner frequency, Hz.
    Corner(f64),
    /// The keyword `auto`: the model's resolvable frequency.
    Keyword(AutoKeyword),
}

/// Keys of a Ricker motion.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RickerSpec {
    /// Direction of the base velocity.
    #[serde(default)]
    pub component: ComponentSpec,
    /// Peak velocity, m/s.
    pub amplitude: f64,
    /// Peak frequency, Hz.
    pub peak_frequency: f64,
    /// Time of the central peak, s (default 1.5 / peak_frequency).
    pub t0: Option<f64>,
}

/// Keys of a sine pulse.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SineSpec {
    /// Direction of the base velocity.
    #[serde(default)]
    pub component: ComponentSpec,
    /// Peak velocity, m/s.
    pub amplitude: f64,
    /// Frequency, Hz.
    pub frequency: f64,
    /// Number of periods (default 1).
    #[serde(default = "default_cycles")]
    pub cycles: f64,
    /// Start time within the dynamic stage, s (default 0).
    #[serde(default)]
    pub start: f64,
    /// Hann taper over the pulse (default true).
    #[serde(default = "default_true")]
    pub taper: bool,
}

fn default_cycles() -> f64 {
    1.0
}
fn default_true() -> bool {
    true
}

/// `[[stage]]`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StageSpec {
    /// Name for logs (default: the kind).
    pub name: Option<String>,
    /// `geostatic` (damped gravity loading) or `dynamic` (shaking).
    pub kind: StageKindSpec,
    /// Duration, s (for a geostatic stage that stops at equilibrium: the maximum).
    pub duration: f64,
    /// Geostatic: damping coefficient c_d in 1/s, or `"auto"` for π / t_s, t_s the largest
    /// vertical shear-wave travel time of the lattice columns (theory.md eq. 67; π Vs / H for a
    /// uniform layer).
    pub damping: Option<Damping>,
    /// Geostatic: `equilibrium` (default) or `duration`.
    pub until: Option<Until>,
    /// Geostatic: kinetic energy ratio of the equilibrium test (default 1e-6).
    pub kinetic_energy_ratio: Option<f64>,
    /// Geostatic: largest particle speed of the equilibrium test, m/s (default 1e-5).
    pub max_speed: Option<f64>,
    /// Geostatic: load with each soil's elastic stand-in and initialise the real model from
    /// the equilibrium stress at the switch (default true; theory.md 7.2–7.3).
    pub elastic_initialisation: Option<bool>,
    /// Geostatic with elastic initialisation: follow it with a damped stage of the same
    /// damping and duration with the real models, to their own equilibrium (default true;
    /// theory.md 7.3).
    pub re_equilibrate: Option<bool>,
    /// Artificial viscosity α_Π in this stage (default: `[solver]`).
    pub artificial_viscosity: Option<f64>,
    /// Artificial stress ε_as in this stage (default: `[solver]`).
    pub artificial_stress: Option<f64>,
    /// Pore-pressure diffusion δ_p in this stage (default: `[solver]`).
    pub pore_pressure_diffusion: Option<f64>,
    /// Velocity diffusion δ_v in this stage (default: `[solver]`).
    pub velocity_diffusion: Option<f64>,
    /// Stress diffusion δ_σ in this stage (default: `[solver]`).
    pub stress_diffusion: Option<f64>,
}

/// Stage kinds.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum StageKindSpec {
    /// Damped gravity loading to equilibrium.
    Geostatic,
    /// Shaking.
    Dynamic,
}

/// When a geostatic stage stops.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum Until {
    /// At equilibrium (or at `duration`, whichever comes first).
    Equilibrium,
    /// At `duration`.
    Duration,
}

/// Damping: a number (1/s) or `"auto"`.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Damping {
    /// A coefficient in 1/s.
    Value(f64),
    /// The keyword `auto`.
    Keyword(AutoKeyword),
}

/// The keyword `auto`.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum AutoKeyword {
    /// Automatic value.
    Auto,
}

/// `[[probe]]`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Probe {
    /// Name, used for the CSV file name (letters, digits, `-`, `_`).
    pub name: String,
    /// Initial position `[x, y]`, m; the probe then moves with the material.
    pub position: [f64; 2],
}

/// `[output]`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// Output folder, relative to the case file (default `<case stem>_out`); the command line
    /// `-o` overrides it.
    pub directory: Option<String>,
    /// Simulated time between snapshots, s (default 0.1).
    #[serde(default = "default_interval")]
    pub interval: f64,
    /// Simulated time between probe samples, s (default 0.005).
    #[serde(default = "default_probe_interval")]
    pub probe_interval: f64,
    /// Fields written to the snapshots (default: all).
    pub fields: Option<Vec<Field>>,
    /// Also write the boundary (dummy) particles (default false).
    #[serde(default)]
    pub boundary_particles: bool,
    /// Write snapshots during geostatic stages too (default true).
    #[serde(default = "default_true")]
    pub geostatic_snapshots: bool,
    /// Times (s from the start of shaking) at which PNG pictures of the deformed model
    /// (displacement, deviatoric strain, r_u) are drawn into `plots/`; the final state is
    /// always drawn (default: none besides the final state).
    #[serde(default)]
    pub plot_times: Vec<f64>,
}

fn default_interval() -> f64 {
    0.1
}
fn default_probe_interval() -> f64 {
    0.005
}

impl Default for Output {
    fn default() -> Self {
        Output {
            directory: None,
            interval: default_interval(),
            probe_interval: default_probe_interval(),
            fields: None,
            boundary_particles: false,
            geostatic_snapshots: true,
            plot_times: Vec::new(),
        }
    }
}

/// The snapshot fields, listed once: the enum and [`Field::ALL`] (what "all fields" writes)
/// come from the same list, so a new field cannot be left out of either.
macro_rules! snapshot_fields {
    ($($(#[$doc:meta])* $name:ident,)*) => {
        /// Snapshot fields.
        #[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Hash)]
        #[serde(rename_all = "snake_case")]
        pub enum Field {
            $($(#[$doc])* $name,)*
        }

        impl Field {
            /// Every field, in output order.
            pub const ALL: &[Field] = &[$(Field::$name),*];
        }
    };
}

snapshot_fields! {
    /// Displacement since the start of the stage (3 components, z = 0), m.
    Displacement,
    /// Velocity, m/s.
    Velocity,
    /// Acceleration, m/s².
    Acceleration,
    /// Stress components sigma_xx, sigma_yy, sigma_zz, sigma_xy (tension positive), Pa.
    Stress,
    /// Mean stress p = −tr σ / 3 (compression positive), Pa.
    MeanStress,
    /// Von Mises deviatoric stress q, Pa.
    DeviatoricStress,
    /// Pore water pressure (compression positive), Pa; also the excess pore pressure over the
    /// start of the stage and r_u.
    PorePressure,
    /// Porosity (–).
    Porosity,
    /// Density, kg/m³.
    Density,
    /// Accumulated strain since the start of the stage: eps_xx, eps_yy, eps_xy (tension
    /// positive, tensor shear).
    Strain,
    /// Material index.
    Material,
    /// Particle identifier.
    Id,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_tables_take_the_defaults_of_their_default_impls() {
        // Each default is written once (the serde default functions); the `Default` impls
        // used for absent tables must give the same values as empty tables.
        let text = "[domain]\nx = [0.0, 1.0]\ny = [0.0, 1.0]\nspacing = 0.5\n\
                    [solver]\n[boundaries]\n[output]\n[guards]\n";
        let case: Case = toml::from_str(text).unwrap();
        assert_eq!(case.solver, Solver::default());
        assert_eq!(case.boundaries, Boundaries::default());
        assert_eq!(case.output, Output::default());
        assert_eq!(case.guards, GuardsSpec::default());
        let stab = StabilisationParams::default();
        assert_eq!(
            (
                case.solver.artificial_viscosity,
                case.solver.artificial_viscosity_quadratic,
                case.solver.artificial_stress,
                case.solver.pore_pressure_diffusion,
                case.solver.velocity_diffusion,
                case.solver.stress_diffusion
            ),
            (
                stab.alpha,
                stab.beta,
                stab.artificial_stress,
                stab.pore_pressure_diffusion,
                stab.velocity_diffusion,
                stab.stress_diffusion
            )
        );
    }
}
