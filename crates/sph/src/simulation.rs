//! A ready-to-run model: particles, materials, boundaries, settings and the stage loop.

use crate::boundary::compliant_base::{CompliantBase, HalfSpace};
use crate::boundary::free_field::{FreeFieldColumn, FreeFieldProfile, FreeFieldSide};
use crate::boundary::walls::{Side, Wall, WallKind};
use crate::boundary::{BoundaryCondition, BoundaryContext};
use crate::guard::{Guards, Violation};
use crate::kernel::CubicSpline;
use crate::lattice::Lattice;
use crate::material::{Material, Water};
use crate::neighbours::{CellGrid, NeighbourError, NeighbourList, PairList, PeriodicX};
use crate::observer::{Observer, ObserverError, StepView};
use crate::operators::Kinematics;
use crate::particles::Hydraulic;
use crate::particles::Particles;
use crate::restart::RunProgress;
use crate::stabilisation::PlaneTensor;
use crate::stage::{Stage, StageEnd, StageKind, StageReport};
use geosph_core::vec2::Mat2;
use geosph_core::{Sym3, Vec2, sign};
use geosph_materials::MaterialError;
use geosph_motion::{Component, Motion};
use rayon::prelude::*;

/// How one lateral side or the base of the domain is closed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SideCondition {
    /// No boundary particles: a traction-free surface.
    Free,
    /// A wall of dummy particles.
    Wall(WallKind),
    /// Periodic in x (both lateral sides must be periodic).
    Periodic,
}

/// Initial stress of the real particles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InitialStress {
    /// Stress-free start (gravity is then applied by a geostatic stage).
    Zero,
    /// Geostatic stress from the overburden of each lattice column, theory.md eq. 68:
    /// `σ_v = Σ ρ g Δx` over the cells above (half the particle's own cell),
    /// `σ_yy = −σ_v`, `σ_xx = σ_zz = −K0 σ_v`. Exact for level ground; for slopes a damped
    /// geostatic stage must follow.
    K0,
}

/// Which walls let pore water through (theory.md 2.9); all impermeable by default.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DrainedWalls {
    /// Left wall drained.
    pub left: bool,
    /// Right wall drained.
    pub right: bool,
    /// Base wall drained.
    pub base: bool,
}

/// Solver settings that hold for the whole run.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Smoothing length h, m.
    pub smoothing_length: f64,
    /// Initial particle spacing Δx, m.
    pub spacing: f64,
    /// Gravitational acceleration (magnitude, acting along −y), m/s².
    pub gravity: f64,
    /// Courant number C_CFL of eq. 27 (–).
    pub cfl: f64,
    /// A fixed time step overriding the CFL estimate, s.
    pub fixed_time_step: Option<f64>,
    /// Diffusion number C_d of the pore-pressure time-step limit of eq. 27 (–).
    pub diffusion_number: f64,
    /// Pore water and water table, if the model has saturated materials.
    pub water: Option<Water>,
}

/// Everything needed to build a [`Simulation`].
#[derive(Debug, Clone)]
pub struct ModelSpec {
    /// Cells filled with material.
    pub lattice: Lattice,
    /// Material table (indices used by the lattice).
    pub materials: Vec<Material>,
    /// Left, right and base conditions.
    pub left: SideCondition,
    /// See `left`.
    pub right: SideCondition,
    /// See `left`.
    pub base: SideCondition,
    /// Prescribed velocity of the base wall during dynamic stages.
    pub base_motion: Option<(Motion, Component)>,
    /// Initial stress of the real particles.
    pub initial_stress: InitialStress,
    /// Which walls are drained (hold the hydrostatic pore pressure) rather than impermeable.
    pub drained_walls: DrainedWalls,
    /// Seismic boundaries of the dynamic stages (compliant base, free-field sides).
    pub seismic: SeismicBoundaries,
    /// Solver settings.
    pub settings: Settings,
}

/// Boundaries that replace the static walls during dynamic stages (theory.md 4.3, 6.3–6.4).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SeismicBoundaries {
    /// Compliant base on this half-space (the base must be a wall in static stages); the base
    /// motion is then the incident velocity of the half-space.
    pub compliant_base: Option<HalfSpace>,
    /// Free-field column and boundary on the left side (a wall in static stages).
    pub free_field_left: bool,
    /// Free-field column and boundary on the right side.
    pub free_field_right: bool,
}

/// Why a model could not be built or a run could not continue.
#[derive(Debug, thiserror::Error)]
pub enum SimulationError {
    /// The model description is inconsistent.
    #[error("invalid model: {0}")]
    Invalid(String),
    /// Neighbour search failed (non-finite positions, exploding domain).
    #[error("neighbour search failed at t = {time:.6} s: {source}")]
    Neighbours {
        /// Simulated time, s.
        time: f64,
        /// Cause.
        source: NeighbourError,
    },
    /// A constitutive update failed.
    #[error(
        "stress update failed at t = {time:.6} s for particle {particle} at ({x:.3}, {y:.3}) m, starting from p' = {mean_stress:.4e} Pa, q = {deviatoric_stress:.4e} Pa under a strain increment of norm {strain_increment:.3e}: {source}"
    )]
    Material {
        /// Simulated time, s.
        time: f64,
        /// Particle id.
        particle: u32,
        /// Position x, m.
        x: f64,
        /// Position y, m.
        y: f64,
        /// Mean effective stress at the start of the increment (compression positive), Pa.
        mean_stress: f64,
        /// Deviatoric (von Mises) stress q at the start of the increment, Pa.
        deviatoric_stress: f64,
        /// Norm of the strain increment that failed (–).
        strain_increment: f64,
        /// Cause.
        source: MaterialError,
        /// The exact failing point, for replaying it at a single material point.
        point: Box<FailedPoint>,
    },
    /// A non-finite value appeared.
    #[error("non-finite {what} at t = {time:.6} s, particle {particle} at ({x:.3}, {y:.3}) m")]
    NonFinite {
        /// Which quantity.
        what: &'static str,
        /// Simulated time, s.
        time: f64,
        /// Particle id.
        particle: u32,
        /// Position x, m.
        x: f64,
        /// Position y, m.
        y: f64,
    },
    /// An observer (output) failed.
    #[error("output failed: {0}")]
    Observer(ObserverError),
    /// A run guard tripped ([`crate::guard`]).
    #[error("{0}")]
    Guard(Box<Violation>),
}

/// The exact input of a stress update that failed, in the models' compression-positive
/// convention, so that it can be replayed at a single material point (`geosph element`).
#[derive(Debug, Clone, PartialEq)]
pub struct FailedPoint {
    /// Material name.
    pub material: String,
    /// Effective stress at the start of the increment (compression positive), Pa.
    pub stress: Sym3,
    /// Internal variables at the start of the increment.
    pub state: geosph_materials::AnyState,
    /// Strain increment (compression positive, tensor shear components).
    pub strain_increment: Sym3,
}

/// Wall-clock time spent in each phase of the step, accumulated over the run, s.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PhaseTimes {
    /// Cell grid (binning).
    pub grid: f64,
    /// Neighbour lists.
    pub neighbours: f64,
    /// Boundary-particle assignments and motion.
    pub boundaries: f64,
    /// Correction matrices and Laplacian normalisation.
    pub correction: f64,
    /// Total/artificial stress and sound speeds.
    pub stress_prep: f64,
    /// Momentum equation.
    pub momentum: f64,
    /// Velocity gradient.
    pub kinematics: f64,
    /// Pore pressure and porosity.
    pub pore_pressure: f64,
    /// Constitutive update, volume and density.
    pub constitutive: f64,
    /// Kick, drift and bookkeeping.
    pub integration: f64,
}

/// Per-step derived quantities, kept between steps to avoid reallocation.
#[derive(Debug, Default)]
pub struct Workspace {
    /// Cell grid at `x^n`.
    pub grid: CellGrid,
    /// Neighbour lists at `x^n`.
    pub neighbours: NeighbourList,
    /// Pairs within 2h at `x^n`, filtered from the Verlet lists once per step.
    pub pairs: PairList,
    /// Correction matrices `L` (all particles; identity for boundary particles).
    pub correction: Vec<Mat2>,
    /// Laplacian normalisation `K_i` (real particles).
    pub laplacian_norm: Vec<f64>,
    /// Shepard kernel sum Σ V_j W_ij (real particles): a free-surface indicator.
    pub kernel_sum: Vec<f64>,
    /// Hydraulic conductivity of each particle (0 where dry), m/s.
    pub permeability: Vec<f64>,
    /// Pore-pressure rate of the real particles, Pa/s.
    pub pore_pressure_rate: Vec<f64>,
    /// Velocity gradient results (real particles).
    pub kinematics: Vec<Kinematics>,
    /// Artificial stress R, in-plane block (all particles).
    pub artificial_stress: Vec<PlaneTensor>,
    /// True where the artificial stress is not zero (all particles).
    pub artificial_stress_active: Vec<bool>,
    /// `σ L` per particle for the momentum equation (all particles).
    pub stress_correction: Vec<Mat2>,
    /// Skeleton P-wave speed (all particles), m/s.
    pub sound_speed: Vec<f64>,
    /// Number of identity-correction fallbacks in the last evaluation.
    pub correction_fallbacks: usize,
    /// Accumulated phase timings.
    pub timings: PhaseTimes,
}

/// A model ready to run.
#[derive(Debug)]
pub struct Simulation {
    /// Particle data.
    pub particles: Particles,
    /// Material table.
    pub materials: Vec<Material>,
    /// Boundary conditions that own boundary particles.
    pub boundaries: Vec<Box<dyn BoundaryCondition>>,
    /// Free-field columns run in lockstep with the model (theory.md 6.3).
    pub free_field: Vec<FreeFieldColumn>,
    /// Periodicity in x, if the lateral sides are periodic.
    pub periodic: Option<PeriodicX>,
    /// Kernel.
    pub kernel: CubicSpline,
    /// Settings.
    pub settings: Settings,
    /// Derived per-step data.
    pub work: Workspace,
    /// Simulated time since the start of the run, s.
    pub time: f64,
    /// Steps taken since the start of the run.
    pub step: u64,
    /// The previous time step (0 before the first step of a stage), s.
    pub(crate) dt_prev: f64,
    /// True while a geostatic stage loads the soils through their elastic stand-ins
    /// (theory.md 7.2).
    pub(crate) elastic_initialisation: bool,
    /// Thresholds of the run guards checked after every step ([`crate::guard`]).
    pub guards: Guards,
    /// The first time step of the run (0 before it), the reference of the time-step guard, s.
    pub(crate) first_time_step: f64,
}

/// Number of boundary-particle layers needed for a full kernel support at the first row of
/// real particles (3 for h = 1.2 Δx, 4 for h = 1.5 Δx; theory.md 6.1).
pub fn boundary_layers(smoothing_ratio: f64) -> usize {
    (2.0 * smoothing_ratio).floor() as usize + 1
}

/// Width of a free-field column in particles (theory.md 6.3: 4 Δx, periodic).
pub const FREE_FIELD_WIDTH: usize = 4;

/// The free-field column of one side: the layering of lattice column `edge`, 4 Δx wide,
/// periodic, on the same base (wall in static stages, the same compliant base and incident
/// motion in dynamic ones).
fn free_field_column(
    spec: &ModelSpec,
    side: Side,
    edge: isize,
) -> Result<FreeFieldColumn, SimulationError> {
    let lat = &spec.lattice;
    let mut rows = 0usize;
    while lat.get(edge, rows as isize).is_some() {
        rows += 1;
    }
    let above = (rows..lat.ny).any(|j| lat.get(edge, j as isize).is_some());
    if rows == 0 || above {
        return Err(SimulationError::Invalid(format!(
            "a free-field column needs the {} edge of the model to be filled from the base up without gaps",
            if side == Side::Left { "left" } else { "right" }
        )));
    }
    let mut column = Lattice::new(lat.origin, lat.spacing, FREE_FIELD_WIDTH, rows);
    for j in 0..rows {
        for i in 0..FREE_FIELD_WIDTH {
            column.set(i, j, lat.get(edge, j as isize));
        }
    }
    let column_spec = ModelSpec {
        lattice: column,
        materials: spec.materials.clone(),
        left: SideCondition::Periodic,
        right: SideCondition::Periodic,
        base: spec.base,
        base_motion: spec.base_motion.clone(),
        initial_stress: spec.initial_stress,
        drained_walls: DrainedWalls {
            left: false,
            right: false,
            base: spec.drained_walls.base,
        },
        seismic: SeismicBoundaries {
            compliant_base: spec.seismic.compliant_base,
            free_field_left: false,
            free_field_right: false,
        },
        settings: spec.settings.clone(),
    };
    let sim = Simulation::build(column_spec)?;
    Ok(FreeFieldColumn::new(side, sim, FREE_FIELD_WIDTH))
}

/// Applies the K0 geostatic stress of [`InitialStress::K0`] to the real particles, which were
/// created row by row from `lat`: σ'_v = total overburden − p_w (the pore pressures must already
/// be hydrostatic).
fn initialise_k0(particles: &mut Particles, lat: &Lattice, materials: &[Material], g: f64) {
    let dx = lat.spacing;
    // Walk every column from the top down, accumulating the overburden.
    let mut index = vec![usize::MAX; lat.nx * lat.ny];
    let mut k = 0;
    for j in 0..lat.ny {
        for i in 0..lat.nx {
            if lat.cells[j * lat.nx + i].is_some() {
                index[j * lat.nx + i] = k;
                k += 1;
            }
        }
    }
    for i in 0..lat.nx {
        let mut above = 0.0;
        for j in (0..lat.ny).rev() {
            let Some(m) = lat.cells[j * lat.nx + i] else {
                continue;
            };
            let mat = &materials[m as usize];
            let weight = mat.density * g * dx;
            let p = index[j * lat.nx + i];
            // Effective vertical stress: total overburden minus the particle's pore pressure.
            let sv = above + 0.5 * weight - particles.pore_pressure[p];
            above += weight;
            let stress = Sym3::new(-mat.k0 * sv, -sv, -mat.k0 * sv, 0.0);
            particles.stress[p] = stress;
            particles.model_state[p] = mat
                .model
                .initial_state(&geosph_core::sign::to_model(stress));
        }
    }
}

impl Simulation {
    /// Builds particles and boundaries from a model description.
    pub fn build(spec: ModelSpec) -> Result<Simulation, SimulationError> {
        let lat = &spec.lattice;
        let dx = lat.spacing;
        let settings = spec.settings.clone();
        if (spec.left == SideCondition::Periodic) != (spec.right == SideCondition::Periodic) {
            return Err(SimulationError::Invalid(
                "periodic sides must be periodic on both the left and the right".into(),
            ));
        }
        if spec.base == SideCondition::Periodic {
            return Err(SimulationError::Invalid(
                "the base cannot be periodic".into(),
            ));
        }
        let kernel = CubicSpline::new(settings.smoothing_length);
        let periodic = (spec.left == SideCondition::Periodic).then_some(PeriodicX {
            x_min: lat.origin.x,
            width: lat.nx as f64 * dx,
        });
        if let Some(p) = periodic {
            if p.width < kernel.support() + dx {
                return Err(SimulationError::Invalid(format!(
                    "a periodic domain must be at least 2h + dx = {:.3} m wide (it is {:.3} m)",
                    kernel.support() + dx,
                    p.width
                )));
            }
        }
        let mut particles = Particles::default();
        let vol = dx * dx;
        let push = |particles: &mut Particles, pos: Vec2, m: u16| {
            let mat = &spec.materials[m as usize];
            let state = mat.model.initial_state(&Sym3::ZERO);
            particles.push(pos, vol, mat.density, m, Sym3::ZERO, state)
        };
        for j in 0..lat.ny as isize {
            for i in 0..lat.nx as isize {
                if let Some(m) = lat.get(i, j) {
                    push(&mut particles, lat.centre(i, j), m);
                }
            }
        }
        particles.n_real = particles.len();
        if particles.n_real == 0 {
            return Err(SimulationError::Invalid(
                "the model has no particles".into(),
            ));
        }
        let has_saturated = spec.materials.iter().any(|m| m.saturated.is_some());
        if has_saturated && settings.water.is_none() {
            return Err(SimulationError::Invalid(
                "saturated materials need water properties and a water table".into(),
            ));
        }
        for i in 0..particles.n_real {
            let mat = &spec.materials[particles.material[i] as usize];
            if let (Some(sat), Some(w)) = (mat.saturated, settings.water) {
                particles.hydraulic[i] = Hydraulic::Saturated;
                particles.porosity[i] = sat.initial_porosity;
                particles.pore_pressure[i] = w.hydrostatic(particles.position[i].y);
            }
        }
        if spec.initial_stress == InitialStress::K0 {
            initialise_k0(&mut particles, lat, &spec.materials, settings.gravity);
        }
        let nl = boundary_layers(settings.smoothing_length / dx) as isize;
        let (nx, ny) = (lat.nx as isize, lat.ny as isize);
        let mut boundaries: Vec<Box<dyn BoundaryCondition>> = Vec::new();
        let wall_kind = |c: SideCondition| match c {
            SideCondition::Wall(k) => Some(k),
            _ => None,
        };
        let left_line = lat.origin.x;
        let right_line = lat.origin.x + nx as f64 * dx;
        let lateral = (
            wall_kind(spec.left).map(|_| left_line),
            wall_kind(spec.right).map(|_| right_line),
        );
        // Lateral walls: one row of nl particles beside every occupied edge cell.
        for (side, cond, columns, edge) in [
            (Side::Left, spec.left, (-nl..0).collect::<Vec<_>>(), 0),
            (
                Side::Right,
                spec.right,
                (nx..nx + nl).collect::<Vec<_>>(),
                nx - 1,
            ),
        ] {
            let Some(kind) = wall_kind(cond) else {
                continue;
            };
            let start = particles.len();
            for j in 0..ny {
                if let Some(m) = lat.get(edge, j) {
                    for &i in &columns {
                        push(&mut particles, lat.centre(i, j), m);
                    }
                }
            }
            let line = if side == Side::Left {
                left_line
            } else {
                right_line
            };
            let drained = match side {
                Side::Left => spec.drained_walls.left,
                _ => spec.drained_walls.right,
            };
            let wall =
                Wall::new(side, kind, line, (None, None), start..particles.len()).drained(drained);
            let free_field = match side {
                Side::Left => spec.seismic.free_field_left,
                _ => spec.seismic.free_field_right,
            };
            if free_field {
                boundaries.push(Box::new(FreeFieldSide::new(wall, dx)));
            } else {
                boundaries.push(Box::new(wall));
            }
        }
        if let Some(kind) = wall_kind(spec.base) {
            let start = particles.len();
            let mut columns: Vec<isize> = Vec::new();
            if lateral.0.is_some() && lat.get(0, 0).is_some() {
                columns.extend(-nl..0);
            }
            columns.extend(0..nx);
            if lateral.1.is_some() && lat.get(nx - 1, 0).is_some() {
                columns.extend(nx..nx + nl);
            }
            for j in -nl..0 {
                for &i in &columns {
                    let m = lat.get(i.clamp(0, nx - 1), 0);
                    if let Some(m) = m {
                        push(&mut particles, lat.centre(i, j), m);
                    }
                }
            }
            let mut wall = Wall::new(
                Side::Base,
                kind,
                lat.origin.y,
                lateral,
                start..particles.len(),
            );
            wall = wall.drained(spec.drained_walls.base);
            match spec.seismic.compliant_base {
                Some(half_space) => boundaries.push(Box::new(CompliantBase::new(
                    wall,
                    half_space,
                    spec.base_motion.clone(),
                    dx,
                ))),
                None => {
                    if let Some((motion, component)) = spec.base_motion.clone() {
                        wall = wall.with_motion(motion, component);
                    }
                    boundaries.push(Box::new(wall));
                }
            }
        }
        let mut free_field = Vec::new();
        for (side, wanted, edge) in [
            (Side::Left, spec.seismic.free_field_left, 0isize),
            (Side::Right, spec.seismic.free_field_right, nx - 1),
        ] {
            if wanted {
                free_field.push(free_field_column(&spec, side, edge)?);
            }
        }
        particles.shrink_to_fit();
        let n = particles.len();
        let n_real = particles.n_real;
        let work = Workspace {
            correction: vec![Mat2::IDENTITY; n],
            laplacian_norm: vec![1.0; n_real],
            kernel_sum: vec![1.0; n_real],
            permeability: vec![0.0; n],
            pore_pressure_rate: vec![0.0; n_real],
            kinematics: vec![Kinematics::default(); n_real],
            artificial_stress: vec![PlaneTensor::default(); n],
            artificial_stress_active: vec![false; n],
            stress_correction: vec![Mat2::ZERO; n],
            sound_speed: vec![0.0; n],
            ..Workspace::default()
        };
        let (lo, hi) = particles.position.iter().fold(
            (
                Vec2::new(f64::INFINITY, f64::INFINITY),
                Vec2::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
            ),
            |(lo, hi), x| {
                (
                    Vec2::new(lo.x.min(x.x), lo.y.min(x.y)),
                    Vec2::new(hi.x.max(x.x), hi.y.max(x.y)),
                )
            },
        );
        let guards = Guards::around(lo, hi);
        Ok(Simulation {
            particles,
            materials: spec.materials,
            boundaries,
            free_field,
            periodic,
            kernel,
            settings,
            work,
            time: 0.0,
            step: 0,
            dt_prev: 0.0,
            elastic_initialisation: false,
            guards,
            first_time_step: 0.0,
        })
    }

    /// Bytes held by the particle arrays, the per-step workspace, the cell grid and the
    /// neighbour and pair lists (every per-particle array of the solver).
    pub fn memory_bytes(&self) -> usize {
        use crate::capacity_bytes as c;
        let w = &self.work;
        let work = c(&w.correction)
            + c(&w.laplacian_norm)
            + c(&w.kernel_sum)
            + c(&w.permeability)
            + c(&w.pore_pressure_rate)
            + c(&w.kinematics)
            + c(&w.artificial_stress)
            + c(&w.artificial_stress_active)
            + c(&w.stress_correction)
            + c(&w.sound_speed);
        self.particles.bytes() + work + w.grid.bytes() + w.neighbours.bytes() + w.pairs.bytes()
    }

    /// Largest and mean out-of-balance acceleration `|a + c_d v|` of the real particles
    /// relative to gravity (in m/s² when gravity is zero), at the last evaluation.
    pub fn unbalanced_force(&self, damping: f64) -> (f64, f64) {
        let p = &self.particles;
        let n = p.n_real.max(1);
        let g = if self.settings.gravity > 0.0 {
            self.settings.gravity
        } else {
            1.0
        };
        let (max, sum) = (0..p.n_real)
            .map(|i| (p.acceleration[i] + p.velocity[i] * damping).norm() / g)
            .fold((0.0f64, 0.0f64), |(m, s), r| (m.max(r), s + r));
        (max, sum / n as f64)
    }

    /// Number of real particles of each material.
    pub fn particles_per_material(&self) -> Vec<usize> {
        let mut counts = vec![0; self.materials.len()];
        for &m in &self.particles.material[..self.particles.n_real] {
            counts[m as usize] += 1;
        }
        counts
    }

    /// Applies the switch into a stage (theory.md 4.3): at the start of a dynamic stage that
    /// follows a geostatic one, velocities, accelerations and displacements are reset.
    fn begin_stage(
        &mut self,
        stage: &Stage,
        previous: Option<&Stage>,
    ) -> Result<(), SimulationError> {
        let after_geostatic =
            previous.is_some_and(|p| matches!(p.kind, StageKind::Geostatic { .. }));
        let after_initialisation = previous.is_some_and(|p| {
            matches!(
                p.kind,
                StageKind::Geostatic {
                    elastic_initialisation: true,
                    ..
                }
            )
        });
        self.elastic_initialisation = matches!(
            stage.kind,
            StageKind::Geostatic {
                elastic_initialisation: true,
                ..
            }
        );
        let p = &mut self.particles;
        if after_initialisation && !self.elastic_initialisation {
            // theory.md 7.3: the real models start from the equilibrium stress (SANISAND's
            // cone centred on the stress ratio, MCC's p_c from the OCR, e = e0). Boundary
            // particles too: they carry their material's state.
            let materials = &self.materials;
            p.model_state
                .par_iter_mut()
                .zip(p.stress.par_iter())
                .zip(p.material.par_iter())
                .with_min_len(crate::PAR_MIN_LEN)
                .for_each(|((state, stress), m)| {
                    *state = materials[*m as usize]
                        .model
                        .initial_state(&sign::to_model(*stress));
                });
        }
        if after_geostatic {
            // The static state is kept; the motion of the settling phase is not.
            p.velocity.fill(Vec2::ZERO);
            p.velocity_half.fill(Vec2::ZERO);
            p.acceleration.fill(Vec2::ZERO);
            self.dt_prev = 0.0;
        }
        if previous.is_none() || after_geostatic {
            p.displacement.fill(Vec2::ZERO);
            p.reference_position.copy_from_slice(&p.position);
            p.strain.fill(Sym3::ZERO);
            // References of the excess pore pressure and of r_u (theory.md 2.6).
            p.pore_pressure_ref.copy_from_slice(&p.pore_pressure);
            for i in 0..p.len() {
                p.vertical_stress_ref[i] = -p.stress[i].yy;
            }
        }
        // The boundaries record their static state (theory.md eqs. 61, 64) from an up-to-date
        // assignment of the previous mode.
        self.refresh_boundaries()?;
        let mut boundaries = std::mem::take(&mut self.boundaries);
        {
            let profiles: Vec<FreeFieldProfile> =
                self.free_field.iter().map(|f| f.profile.clone()).collect();
            let ctx = BoundaryContext {
                grid: &self.work.grid,
                materials: &self.materials,
                gravity: self.settings.gravity,
                support: self.kernel.support(),
                water: self.settings.water,
                free_field: &profiles,
            };
            for b in &mut boundaries {
                b.begin_stage(&stage.kind, &self.particles, &ctx);
            }
        }
        self.boundaries = boundaries;
        for ff in &mut self.free_field {
            ff.sim.begin_stage(stage, previous)?;
            if matches!(stage.kind, StageKind::Dynamic { .. })
                && !previous.is_some_and(|p| matches!(p.kind, StageKind::Dynamic { .. }))
            {
                ff.record_static();
            }
            ff.update_profile();
        }
        Ok(())
    }

    /// Runs the stages in order, reporting to `observer`.
    pub fn run(
        &mut self,
        stages: &[Stage],
        observer: &mut dyn Observer,
    ) -> Result<Vec<StageReport>, SimulationError> {
        let mut progress = RunProgress::default();
        while !self.run_step(stages, &mut progress, observer)? {}
        Ok(progress.reports)
    }

    /// Takes one step of the run described by `stages` from `progress` (applying a stage
    /// switch first when a stage starts) and returns true once every stage has finished.
    /// Between two calls the model and `progress` are a consistent state that a checkpoint
    /// can save ([`crate::restart`]).
    pub fn run_step(
        &mut self,
        stages: &[Stage],
        progress: &mut RunProgress,
        observer: &mut dyn Observer,
    ) -> Result<bool, SimulationError> {
        let Some(stage) = stages.get(progress.stage) else {
            return Ok(true);
        };
        let index = progress.stage;
        if !progress.begun {
            self.begin_stage(stage, index.checked_sub(1).map(|p| &stages[p]))?;
            observer
                .stage_started(self, index)
                .map_err(SimulationError::Observer)?;
            progress.begun = true;
            progress.start_time = self.time;
            progress.start_step = self.step;
            progress.ke_peak = 0.0;
            progress.dt_range = (f64::INFINITY, 0.0);
            progress.fallbacks = 0;
        }
        let (damping, equilibrium) = match &stage.kind {
            StageKind::Geostatic {
                damping,
                equilibrium,
                ..
            } => (*damping, *equilibrium),
            StageKind::Dynamic { damping } => (*damping, None),
        };
        let stage_time = self.time - progress.start_time;
        // Free-field columns first: the model's sides take their state at t^n.
        // The two columns are independent: one task each.
        let dt_ff = self
            .free_field
            .par_iter_mut()
            .map(|ff| {
                let dt = ff.sim.evaluate(stage_time, damping, &stage.stabilisation)?;
                ff.update_profile();
                Ok(dt)
            })
            .collect::<Result<Vec<f64>, SimulationError>>()?
            .into_iter()
            .fold(f64::INFINITY, f64::min);
        let dt = self
            .evaluate(stage_time, damping, &stage.stabilisation)?
            .min(dt_ff);
        let hold_hydrostatic = matches!(stage.kind, StageKind::Geostatic { .. });
        progress.fallbacks = progress.fallbacks.max(self.work.correction_fallbacks);
        let ke = self.particles.kinetic_energy();
        progress.ke_peak = progress.ke_peak.max(ke);
        let max_speed = self.particles.max_speed();
        // Stop on time with a tolerance of a small fraction of a step, so that round-off in
        // the accumulated time never adds a needless extra step.
        let time_up = stage_time >= stage.duration - 1e-6 * dt;
        let settled = equilibrium.is_some_and(|e| {
            progress.ke_peak > 0.0
                && ke <= e.kinetic_energy_ratio * progress.ke_peak
                && max_speed <= e.max_speed
        });
        let last = time_up || settled;
        let view = StepView {
            sim: self,
            stage: index,
            time: self.time,
            stage_time,
            step: self.step,
            dt,
            last_in_stage: last,
        };
        observer.observe(&view).map_err(SimulationError::Observer)?;
        if last {
            let steps = self.step - progress.start_step;
            let report = StageReport {
                name: stage.name.clone(),
                steps,
                start_time: progress.start_time,
                end_time: self.time,
                end: if settled && !time_up {
                    StageEnd::Equilibrium
                } else {
                    StageEnd::Duration
                },
                kinetic_energy_ratio: if progress.ke_peak > 0.0 {
                    ke / progress.ke_peak
                } else {
                    0.0
                },
                max_speed,
                time_step_range: if steps > 0 {
                    progress.dt_range
                } else {
                    (dt, dt)
                },
                correction_fallbacks: progress.fallbacks,
                unbalanced_force: self.unbalanced_force(damping),
                max_displacement: self.particles.displacement[..self.particles.n_real]
                    .iter()
                    .map(|u| u.norm())
                    .fold(0.0, f64::max),
            };
            observer
                .stage_finished(self, index, &report)
                .map_err(SimulationError::Observer)?;
            progress.reports.push(report);
            progress.stage += 1;
            progress.begun = false;
            return Ok(progress.stage >= stages.len());
        }
        let dt_stable = dt;
        // Do not step past the end of the stage.
        let dt = dt.min(stage.duration - stage_time).max(1e-12 * dt);
        progress.dt_range = (progress.dt_range.0.min(dt), progress.dt_range.1.max(dt));
        self.free_field
            .par_iter_mut()
            .try_for_each(|ff| -> Result<(), SimulationError> {
                ff.sim.advance(stage_time, dt, hold_hydrostatic)?;
                ff.update_half_velocity();
                Ok(())
            })?;
        self.advance(stage_time, dt, hold_hydrostatic)?;
        // The guards judge the step the stability limit allowed, not one clipped to the end
        // of the stage.
        if self.first_time_step == 0.0 {
            self.first_time_step = dt_stable;
        }
        self.check_guards(dt_stable)
            .map_err(|v| SimulationError::Guard(Box::new(v)))?;
        for ff in &mut self.free_field {
            if ff.sim.first_time_step == 0.0 {
                ff.sim.first_time_step = dt_stable;
            }
            ff.sim.check_guards(dt_stable).map_err(|mut v| {
                v.column = Some(if ff.side == Side::Left {
                    "left"
                } else {
                    "right"
                });
                SimulationError::Guard(Box::new(v))
            })?;
        }
        Ok(false)
    }
}
