//! The 2D plane-strain SPH solver of geosph (theory.md sections 1–4 and 6).
//!
//! One module per concept: [`kernel`], [`neighbours`], [`particles`], [`operators`], the physics
//! terms ([`momentum`], [`stabilisation`]), [`boundary`] conditions, the [`integrator`] and the
//! [`stage`] loop. The solver never reads a file or a string key: it receives typed values
//! ([`simulation::ModelSpec`], [`stage::Stage`]) built at the edge by `geosph-io`.
//!
//! Stresses are tension positive here; the single conversion to the compression-positive
//! constitutive models happens in the integrator through `geosph_core::sign`.
//!
//! Every pass over particles is a gather (particle `i` sums over its neighbours and writes only
//! its own entries) run with rayon, so results are bitwise identical whatever the thread count.

pub mod boundary;
pub mod guard;
pub mod integrator;
pub mod interpolation;
pub mod kernel;
pub mod lattice;
pub mod material;
pub mod momentum;
pub mod neighbours;
pub mod observer;
pub mod operators;
pub mod particles;
pub mod pore_pressure;
pub mod restart;
pub mod simulation;
pub mod stabilisation;
pub mod stage;
pub mod verification;

pub use material::{Saturation, Water};

/// Smallest number of particles a parallel task handles: below it a loop runs on one thread.
/// Tiny models (verification columns) are then not slowed down by task scheduling; results
/// stay independent of the thread count because every loop is a gather.
pub const PAR_MIN_LEN: usize = 512;
pub use boundary::compliant_base::HalfSpace;
pub use simulation::{
    DrainedWalls, InitialStress, ModelSpec, SeismicBoundaries, Settings, SideCondition, Simulation,
    SimulationError,
};

/// Bytes an allocated vector holds (its capacity times the element size).
#[allow(clippy::ptr_arg)] // the capacity, not the length, is what is allocated
pub fn capacity_bytes<T>(v: &Vec<T>) -> usize {
    v.capacity() * std::mem::size_of::<T>()
}
