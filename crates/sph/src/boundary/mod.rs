//! Boundary conditions (theory.md 6).
//!
//! A boundary condition owns a contiguous range of boundary (dummy) particles and assigns their
//! velocity, stress and density before every force evaluation; it may also move them. Periodic
//! sides are not particles: they are a property of the neighbour search
//! ([`crate::neighbours::PeriodicX`]). A new boundary is one new file implementing
//! [`BoundaryCondition`].

pub mod compliant_base;
pub mod free_field;
pub mod sides;
pub mod staged;
pub mod walls;

use crate::material::Material;
use crate::neighbours::CellGrid;
use crate::particles::Particles;
use crate::stage::StageKind;
use geosph_core::persist::{DecodeError, Decoder, Encoder};
use geosph_core::vec2::Mat2;
use std::ops::Range;

/// What the boundary particles are being assigned for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Assignment {
    /// Integer time level `t^n`: velocity (`Particles::velocity`), stress and density.
    Integer {
        /// Time since the start of the stage, s.
        stage_time: f64,
    },
    /// Half time level `t^{n+1/2}`: the Leap-Frog velocity (`Particles::velocity_half`).
    Half {
        /// Time since the start of the stage, s.
        stage_time: f64,
    },
}

/// Read-only context of a boundary assignment.
pub struct BoundaryContext<'a> {
    /// Cell grid of the current step (real and boundary particles at `x^n`).
    pub grid: &'a CellGrid,
    /// Material table.
    pub materials: &'a [Material],
    /// Magnitude of gravity, m/s².
    pub gravity: f64,
    /// Kernel support radius 2h, m.
    pub support: f64,
    /// Pore water, if any.
    pub water: Option<crate::material::Water>,
    /// Current response of the free-field columns (left, right), when the model has them.
    pub free_field: free_field::SideProfiles<'a>,
}

/// A boundary condition acting through its own boundary particles.
pub trait BoundaryCondition: Send + Sync + std::fmt::Debug {
    /// Short description for logs (e.g. `base wall (fixed)`).
    fn describe(&self) -> String;

    /// The boundary particles this condition owns.
    fn particles(&self) -> Range<usize>;

    /// Called when a stage starts, with that stage's kind (a wall picks up its prescribed
    /// motion in a dynamic stage; a seismic boundary records the static state it adds its
    /// dynamic part to, theory.md eqs. 61 and 64). `particles` and `ctx` are those of the last
    /// evaluation of the previous stage.
    fn begin_stage(&mut self, kind: &StageKind, particles: &Particles, ctx: &BoundaryContext<'_>);

    /// Assigns the state of the boundary particles from the real particles. At the integer
    /// time level the correction matrices of the real particles are already in `correction`,
    /// and the condition sets those of its own particles.
    fn assign(
        &mut self,
        particles: &mut Particles,
        correction: &mut [Mat2],
        ctx: &BoundaryContext<'_>,
        what: Assignment,
    );

    /// Moves the boundary particles over `dt` (`stage_time_mid` is the half-step time).
    fn advance(&mut self, particles: &mut Particles, stage_time_mid: f64, dt: f64);

    /// The largest time step this condition is stable with (its explicit dashpots, theory.md
    /// 4.2), s; infinite for a condition without such a limit.
    fn time_step_limit(&self, _particles: &Particles) -> f64 {
        f64::INFINITY
    }

    /// Writes the state this condition keeps between steps (what it recorded at a stage
    /// switch, whether its dynamic mode is on), for checkpoints. The particles are saved by
    /// the caller.
    fn save_state(&self, e: &mut Encoder);

    /// Restores what [`BoundaryCondition::save_state`] wrote, into a condition built from the
    /// same case with `n_particles` particles (every particle index read must be below it).
    fn restore_state(&mut self, d: &mut Decoder<'_>, n_particles: usize)
    -> Result<(), DecodeError>;
}

/// Fails unless every index of `indices` is below `n` (a checkpoint must not point past the
/// particle arrays).
pub(crate) fn check_indices(
    what: &str,
    indices: &[Option<u32>],
    n: usize,
) -> Result<(), DecodeError> {
    match indices.iter().flatten().find(|&&i| i as usize >= n) {
        Some(i) => Err(DecodeError::Invalid(format!("{what}: particle {i} of {n}"))),
        None => Ok(()),
    }
}
