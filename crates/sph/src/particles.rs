//! Particle storage as a structure of arrays.
//!
//! Real (material) particles occupy indices `0..n_real`; boundary (dummy) particles follow at
//! `n_real..len`. Boundary particles take part in every neighbour sum but their equations of
//! motion are not integrated: their velocity and stress are assigned by the boundary conditions
//! before each force evaluation (theory.md 6.1).
//!
//! Stresses are stored in the solver's **tension-positive** convention (`geosph_core::sign`).

use geosph_core::{Sym3, Vec2};
use geosph_materials::AnyState;

/// How a particle takes part in the pore-water flow (theory.md 2.8–2.9).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Hydraulic {
    /// No pore water (dry or single-phase material): seen by a saturated neighbour through
    /// the ghost pressure of theory.md 2.8 (no flow across the pair).
    #[default]
    Dry,
    /// Fully saturated (u–p): integrates the pore-pressure equation.
    Saturated,
    /// Boundary particle of an impermeable boundary: no flow (ghost pressure).
    Impermeable,
    /// Boundary particle of a drained boundary: holds the hydrostatic pressure at its
    /// elevation, water flows through it.
    Drained,
}

/// All per-particle data, one column per quantity.
#[derive(Debug, Clone, Default)]
pub struct Particles {
    /// Number of real (material) particles; boundary particles follow.
    pub n_real: usize,
    /// Stable identifier (creation order), used for output ordering and diagnostics.
    pub id: Vec<u32>,
    /// Position, m.
    pub position: Vec<Vec2>,
    /// Position at the start of the current stage, m (for displacement output).
    pub reference_position: Vec<Vec2>,
    /// Displacement since the start of the current stage, m.
    pub displacement: Vec<Vec2>,
    /// Velocity at the half step `n + 1/2` (the Leap-Frog velocity), m/s.
    pub velocity_half: Vec<Vec2>,
    /// Velocity at the integer step `n`, m/s (output, artificial viscosity, dashpots).
    pub velocity: Vec<Vec2>,
    /// Acceleration at step `n`, m/s².
    pub acceleration: Vec<Vec2>,
    /// Effective stress σ' (total stress for dry materials), tension positive, Pa.
    pub stress: Vec<Sym3>,
    /// Pore water pressure p_w, compression positive, Pa (zero for dry materials).
    pub pore_pressure: Vec<f64>,
    /// Pore water pressure at the start of the current stage (reference of the excess), Pa.
    pub pore_pressure_ref: Vec<f64>,
    /// Vertical effective stress σ'_v0 = −σ'_yy at the start of the current stage (reference of
    /// r_u), Pa.
    pub vertical_stress_ref: Vec<f64>,
    /// Porosity n (–).
    pub porosity: Vec<f64>,
    /// Water a drained-surface particle has let out and may take back (volumetric strain).
    pub surface_water: Vec<f64>,
    /// Role in the pore-water flow.
    pub hydraulic: Vec<Hydraulic>,
    /// External force per unit thickness (surface loads lumped on particles), N/m.
    pub external_force: Vec<Vec2>,
    /// Volume per unit thickness, m².
    pub volume: Vec<f64>,
    /// Mass per unit thickness, kg/m.
    pub mass: Vec<f64>,
    /// Density, kg/m³.
    pub density: Vec<f64>,
    /// Index into the material table.
    pub material: Vec<u16>,
    /// Accumulated total strain since the start of the current stage (tension positive).
    pub strain: Vec<Sym3>,
    /// Constitutive state of each particle (matches its material's model); boundary particles
    /// carry the state of their material but never update it.
    pub model_state: Vec<AnyState>,
}

/// Calls the macro `$m` with the name of every column of [`Particles`] (one list, so that a new
/// column cannot be forgotten by one of the whole-array operations).
macro_rules! particle_columns {
    ($m:ident) => {
        $m!(
            id,
            position,
            reference_position,
            displacement,
            velocity_half,
            velocity,
            acceleration,
            stress,
            pore_pressure,
            pore_pressure_ref,
            vertical_stress_ref,
            porosity,
            surface_water,
            hydraulic,
            external_force,
            volume,
            mass,
            density,
            material,
            strain,
            model_state
        )
    };
}

pub(crate) use particle_columns;

impl Particles {
    /// Releases the spare capacity left by pushing particles one by one (up to half of
    /// each array), once the particle set is complete.
    pub(crate) fn shrink_to_fit(&mut self) {
        macro_rules! shrink {
            ($($f:ident),*) => { $(self.$f.shrink_to_fit();)* };
        }
        particle_columns!(shrink);
    }

    /// Bytes held by the particle arrays (capacities, so what the allocator holds).
    pub fn bytes(&self) -> usize {
        macro_rules! sum {
            ($($f:ident),*) => { 0 $(+ crate::capacity_bytes(&self.$f))* };
        }
        particle_columns!(sum)
    }

    /// Total number of particles (real and boundary).
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// True when particle `i` is a boundary (dummy) particle.
    #[inline]
    pub fn is_boundary(&self, i: usize) -> bool {
        i >= self.n_real
    }

    /// Appends one particle with zero velocity and the given state; returns its index.
    #[allow(clippy::too_many_arguments)]
    pub fn push(
        &mut self,
        position: Vec2,
        volume: f64,
        density: f64,
        material: u16,
        stress: Sym3,
        model_state: AnyState,
    ) -> usize {
        let i = self.position.len();
        self.id.push(i as u32);
        self.position.push(position);
        self.reference_position.push(position);
        self.displacement.push(Vec2::ZERO);
        self.velocity_half.push(Vec2::ZERO);
        self.velocity.push(Vec2::ZERO);
        self.acceleration.push(Vec2::ZERO);
        self.stress.push(stress);
        self.pore_pressure.push(0.0);
        self.pore_pressure_ref.push(0.0);
        self.vertical_stress_ref.push(0.0);
        self.porosity.push(0.0);
        self.surface_water.push(0.0);
        self.hydraulic.push(Hydraulic::Dry);
        self.external_force.push(Vec2::ZERO);
        self.volume.push(volume);
        self.mass.push(volume * density);
        self.density.push(density);
        self.material.push(material);
        self.strain.push(Sym3::ZERO);
        self.model_state.push(model_state);
        i
    }

    /// Total kinetic energy of the real particles, J per unit thickness, summed in index order
    /// (deterministic whatever the thread count).
    pub fn kinetic_energy(&self) -> f64 {
        (0..self.n_real)
            .map(|i| 0.5 * self.mass[i] * self.velocity[i].norm2())
            .sum()
    }

    /// Largest speed among the real particles, m/s.
    pub fn max_speed(&self) -> f64 {
        self.velocity[..self.n_real]
            .iter()
            .map(|v| v.norm())
            .fold(0.0, f64::max)
    }
}
