//! One particle system and its description: the particles, materials, boundaries, kernel,
//! settings, per-step scratch and clock of a model, built from a [`ModelSpec`]. Its step (the
//! Leap-Frog evaluate/advance pair, theory.md 4.1) is in [`crate::integrator`]; the run that
//! couples a model to its free-field columns, guards and observers is [`crate::run`].

use crate::boundary::free_field::SideProfiles;
use crate::boundary::sides::{SideCondition, SideContext, Sides, boundary, layout};
use crate::boundary::walls::Side;
use crate::boundary::{BoundaryCondition, BoundaryContext};
use crate::error::SimulationError;
use crate::guard::GuardThresholds;
use crate::kernel::CubicSpline;
use crate::lattice::Lattice;
use crate::material::{Material, Water};
use crate::neighbours::PeriodicX;
use crate::particles::Hydraulic;
use crate::particles::Particles;
use crate::stage::{Models, Stage};
use crate::workspace::{PhaseTimes, Workspace};
use geosph_core::{Sym3, Vec2, sign};
use geosph_motion::{Component, Motion};
use rayon::prelude::*;

/// Initial stress of the real particles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InitialStress {
    /// Stress-free start (gravity is then applied by a geostatic stage).
    Zero,
    /// At-rest stress from the overburden of each lattice column, theory.md eq. 68: the
    /// vertical effective stress is the weight of the cells above plus half the particle's own
    /// cell, minus its (hydrostatic) pore pressure, `σ'_yy = −σ'_v`, `σ'_xx = σ'_zz = −K0 σ'_v`.
    /// Exact for level ground; for slopes a damped geostatic stage must follow.
    K0,
}

/// The default Courant number C_CFL of eq. 27 (theory.md 4.2: the largest value verified on the
/// V1 column, the elastic slope and the lateral spread at 2.5 m and 1.25 m).
pub const DEFAULT_CFL: f64 = 0.2;

/// Solver settings that hold for the whole run.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Smoothing length over the particle spacing, h/Δx (–); the spacing is the lattice's.
    pub smoothing_ratio: f64,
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

impl Settings {
    /// Dry settings: h = 1.2 Δx, gravity `gravity`, Courant number [`DEFAULT_CFL`], diffusion
    /// number 0.1.
    pub fn dry(gravity: f64) -> Self {
        Settings {
            smoothing_ratio: 1.2,
            gravity,
            cfl: DEFAULT_CFL,
            fixed_time_step: None,
            diffusion_number: 0.1,
            water: None,
        }
    }
}

/// Everything needed to build a [`Model`] (and a [`crate::run::Simulation`] around it).
#[derive(Debug, Clone)]
pub struct ModelSpec {
    /// Cells filled with material; its spacing is the particle spacing Δx.
    pub lattice: Lattice,
    /// Material table (indices used by the lattice).
    pub materials: Vec<Material>,
    /// How each side is closed, drained and shaken.
    pub sides: Sides,
    /// Velocity of the base during dynamic stages: prescribed on a base wall, the incident
    /// velocity of a compliant base.
    pub base_motion: Option<(Motion, Component)>,
    /// Initial stress of the real particles.
    pub initial_stress: InitialStress,
    /// Solver settings.
    pub settings: Settings,
    /// Thresholds of the run guards.
    pub guards: GuardThresholds,
}

impl ModelSpec {
    /// A model of `lattice` and `materials` with `settings`: sides free, no base motion, a
    /// stress-free start and the default guards.
    pub fn new(lattice: Lattice, materials: Vec<Material>, settings: Settings) -> Self {
        ModelSpec {
            lattice,
            materials,
            sides: Sides::new(SideCondition::Free, SideCondition::Free),
            base_motion: None,
            initial_stress: InitialStress::Zero,
            settings,
            guards: GuardThresholds::default(),
        }
    }

    /// The smoothing length h, m.
    pub fn smoothing_length(&self) -> f64 {
        self.settings.smoothing_ratio * self.lattice.spacing
    }
}

/// Number of boundary-particle layers needed for a full kernel support at the first row of
/// real particles (3 for h = 1.2 Δx, 4 for h = 1.5 Δx; theory.md 6.1).
pub fn boundary_layers(smoothing_ratio: f64) -> usize {
    (2.0 * smoothing_ratio).floor() as usize + 1
}

/// The particles a model creates (what [`crate::run::Simulation::build`] builds).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ParticleCounts {
    /// Real (soil) particles.
    pub real: usize,
    /// Dummy particles of the walls and the base.
    pub boundary: usize,
    /// Particles of the free-field columns, with their own base dummies.
    pub free_field: usize,
}

/// The particles of a model of `lattice` with `sides` and the smoothing ratio
/// `smoothing_ratio`, counted with the same [`layout`] the build uses (a free-field column
/// whose edge cannot carry one counts nothing: the build refuses it).
pub fn particle_counts(lattice: &Lattice, smoothing_ratio: f64, sides: &Sides) -> ParticleCounts {
    let layers = boundary_layers(smoothing_ratio);
    let mut spec = ModelSpec::new(lattice.clone(), Vec::new(), Settings::dry(0.0));
    spec.sides = *sides;
    let mut free_field = 0;
    for side in [Side::Left, Side::Right] {
        if sides.get(side).free_field() {
            if let Ok(column) = crate::free_field_column::column_spec(&spec, side) {
                free_field += column.lattice.occupied()
                    + layout(&column.lattice, layers, &column.sides).len();
            }
        }
    }
    ParticleCounts {
        real: lattice.occupied(),
        boundary: layout(lattice, layers, sides).len(),
        free_field,
    }
}

/// A particle system ready to step.
#[derive(Debug)]
pub struct Model {
    /// Particle data (real particles first, then the boundary particles).
    pub particles: Particles,
    /// Initial particle spacing Δx, m.
    pub(crate) spacing: f64,
    /// Material table.
    pub(crate) materials: Vec<Material>,
    /// Boundary conditions that own boundary particles.
    pub(crate) boundaries: Vec<Box<dyn BoundaryCondition>>,
    /// Periodicity in x, if the lateral sides are periodic.
    pub(crate) periodic: Option<PeriodicX>,
    /// Kernel.
    pub(crate) kernel: CubicSpline,
    /// Settings.
    pub(crate) settings: Settings,
    /// Derived per-step data.
    pub(crate) work: Workspace,
    /// Simulated time since the start of the run, s.
    pub(crate) time: f64,
    /// Steps taken since the start of the run.
    pub(crate) step: u64,
    /// The previous time step (0 before the first step of a stage), s.
    pub(crate) dt_prev: f64,
}

/// The read-only context of a boundary assignment, from the model's parts (borrowed field by
/// field so that the boundaries and the particles can be borrowed mutably beside it).
pub(crate) fn boundary_context<'a>(
    grid: &'a crate::neighbours::CellGrid,
    materials: &'a [Material],
    settings: &Settings,
    kernel: &CubicSpline,
    free_field: SideProfiles<'a>,
) -> BoundaryContext<'a> {
    BoundaryContext {
        grid,
        materials,
        gravity: settings.gravity,
        support: kernel.support(),
        water: settings.water,
        free_field,
    }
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
            let p = index[j * lat.nx + i];
            // The particle's own density: a saturated material is dry above the water table.
            let weight = particles.density[p] * g * dx;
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

impl Model {
    /// Builds particles and boundaries from a model description (the free-field columns that
    /// its free-field sides need are built by the run, [`crate::run::Simulation::build`]).
    pub fn build(spec: &ModelSpec) -> Result<Model, SimulationError> {
        let lat = &spec.lattice;
        let dx = lat.spacing;
        let settings = spec.settings.clone();
        spec.sides.check().map_err(SimulationError::Invalid)?;
        let kernel = CubicSpline::new(spec.smoothing_length());
        let periodic = spec.sides.periodic().then_some(PeriodicX {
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
                particles.porosity[i] = sat.initial_porosity;
                if sat.above_table || particles.position[i].y <= w.table {
                    particles.hydraulic[i] = Hydraulic::Saturated;
                    particles.pore_pressure[i] = w.hydrostatic(particles.position[i].y);
                } else {
                    // Above the water table the soil is dry (theory.md 2.10): its skeleton
                    // without pore water, no pore pressure, no water stiffness.
                    particles.density[i] = sat.dry_density();
                    particles.mass[i] = particles.density[i] * particles.volume[i];
                }
            }
        }
        if spec.initial_stress == InitialStress::K0 {
            initialise_k0(&mut particles, lat, &spec.materials, settings.gravity);
        }
        // The dummies of each side, then its boundary condition over them.
        let layout = layout(lat, boundary_layers(settings.smoothing_ratio), &spec.sides);
        let ctx = SideContext {
            lattice: lat,
            base_motion: &spec.base_motion,
            sides: &spec.sides,
        };
        let mut boundaries: Vec<Box<dyn BoundaryCondition>> = Vec::new();
        for (side, dummies) in [
            (Side::Left, &layout.left),
            (Side::Right, &layout.right),
            (Side::Base, &layout.base),
        ] {
            let start = particles.len();
            for (&cell, &m) in dummies.cells.iter().zip(&dummies.materials) {
                push(&mut particles, lat.centre(cell.0, cell.1), m);
            }
            boundaries.extend(boundary(side, &ctx, start..particles.len()));
        }
        particles.shrink_to_fit();
        let n = particles.len();
        let n_real = particles.n_real;
        let work = Workspace::new(n, n_real);
        Ok(Model {
            particles,
            spacing: dx,
            materials: spec.materials.clone(),
            boundaries,
            periodic,
            kernel,
            settings,
            work,
            time: 0.0,
            step: 0,
            dt_prev: 0.0,
        })
    }

    /// Bytes held by the particle arrays, the per-step workspace, the cell grid and the
    /// neighbour and pair lists (every per-particle array of the solver).
    pub fn memory_bytes(&self) -> usize {
        self.particles.bytes() + self.work.bytes()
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

    /// Material table.
    pub fn materials(&self) -> &[Material] {
        &self.materials
    }

    /// The boundary conditions, in the order they assign their particles.
    pub fn boundaries(&self) -> &[Box<dyn BoundaryCondition>] {
        &self.boundaries
    }

    /// The kernel.
    pub fn kernel(&self) -> &CubicSpline {
        &self.kernel
    }

    /// Solver settings.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Initial particle spacing Δx, m.
    pub fn spacing(&self) -> f64 {
        self.spacing
    }

    /// Periodicity in x, if the lateral sides are periodic.
    pub fn periodic(&self) -> Option<PeriodicX> {
        self.periodic
    }

    /// Simulated time since the start of the run, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps taken since the start of the run.
    pub fn step(&self) -> u64 {
        self.step
    }

    /// Cell grid of the last evaluation (real and boundary particles at `x^n`).
    pub fn grid(&self) -> &crate::neighbours::CellGrid {
        &self.work.grid
    }

    /// Wall-clock time spent in each phase so far.
    pub fn timings(&self) -> &PhaseTimes {
        &self.work.timings
    }

    /// Starts the phase timings again from zero.
    pub fn reset_timings(&mut self) {
        self.work.timings = PhaseTimes::default();
    }

    /// Number of Verlet-list builds so far.
    pub fn neighbour_rebuilds(&self) -> u64 {
        self.work.neighbours.builds()
    }

    /// Candidate pairs in the Verlet lists (within the support plus the skin).
    pub fn candidate_pairs(&self) -> usize {
        self.work.neighbours.pair_count()
    }

    /// Pore-pressure rate dp_w/dt of each real particle at the last advance, Pa/s.
    pub fn pore_pressure_rates(&self) -> &[f64] {
        &self.work.pore_pressure_rate
    }

    /// Particles that fell back to the identity correction matrix in the last evaluation.
    pub fn correction_fallbacks(&self) -> usize {
        self.work.correction_fallbacks
    }

    /// Assigns boundary particles for `what`, one boundary condition after the other.
    pub(crate) fn assign_boundaries(
        &mut self,
        what: crate::boundary::Assignment,
        free_field: SideProfiles<'_>,
    ) {
        let Model {
            boundaries,
            particles,
            work,
            materials,
            settings,
            kernel,
            ..
        } = self;
        let ctx = boundary_context(&work.grid, materials, settings, kernel, free_field);
        for b in boundaries.iter_mut() {
            b.assign(particles, &mut work.correction, &ctx, what);
        }
    }

    /// Applies the switch into a stage (theory.md 4.3): at the start of a dynamic stage that
    /// follows a geostatic one, velocities, accelerations and displacements are reset.
    /// `free_field` is the current response of the free-field columns, for the boundaries'
    /// assignment in their previous mode.
    pub(crate) fn begin_stage(
        &mut self,
        stage: &Stage,
        previous: Option<&Stage>,
        free_field: SideProfiles<'_>,
    ) -> Result<(), SimulationError> {
        let after_geostatic = previous.is_some_and(|p| p.kind.is_geostatic());
        let after_stand_in = previous.is_some_and(|p| p.mode().models == Models::StandIn);
        let stand_in = stage.mode().models == Models::StandIn;
        let p = &mut self.particles;
        if after_stand_in && !stand_in {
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
        self.refresh_boundaries(free_field)?;
        let Model {
            boundaries,
            particles,
            work,
            materials,
            settings,
            kernel,
            ..
        } = self;
        let ctx = boundary_context(&work.grid, materials, settings, kernel, free_field);
        for b in boundaries.iter_mut() {
            b.begin_stage(&stage.kind, particles, &ctx);
        }
        Ok(())
    }
}
