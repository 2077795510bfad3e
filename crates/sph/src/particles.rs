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

impl Particles {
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
