//! The 2D plane-strain SPH solver of geosph (theory.md sections 1–4 and 6).
//!
//! One module per concept: [`kernel`], [`neighbours`], [`particles`], [`operators`], the physics
//! terms ([`momentum`], [`pore_pressure`], [`stabilisation`]), [`boundary`] conditions, the
//! particle system ([`model`]) and its step ([`integrator`]), the [`stage`]s and the [`run`] that
//! couples a model to its [`free_field_column`]s, [`guard`]s and [`observer`]s. The solver never
//! reads a file or a string key: it receives typed values ([`model::ModelSpec`],
//! [`stage::Stage`]) built at the edge by `geosph-io`.
//!
//! Stresses are tension positive here; the single conversion to the compression-positive
//! constitutive models happens in the integrator through `geosph_core::sign`.
//!
//! Every pass over particles is a gather (particle `i` sums over its neighbours and writes only
//! its own entries) run with rayon, so results are bitwise identical whatever the thread count.

pub mod boundary;
pub mod checkerboard;
pub mod error;
pub mod free_field_column;
pub mod guard;
pub mod integrator;
pub mod interpolation;
pub mod kernel;
pub mod lattice;
pub mod liquefied_state;
pub mod material;
pub mod model;
pub mod momentum;
pub mod neighbours;
pub mod observer;
pub mod operators;
pub mod particles;
pub mod pore_pressure;
pub mod restart;
pub mod run;
pub mod stabilisation;
pub mod stage;
pub mod stress_diffusion;
pub mod verification;
pub mod workspace;

pub use material::{Saturation, Water};

/// Smallest number of particles a parallel task handles: below it a loop runs on one thread.
/// Tiny models (verification columns) are then not slowed down by task scheduling; results
/// stay independent of the thread count because every loop is a gather.
pub const PAR_MIN_LEN: usize = 512;
pub use boundary::compliant_base::HalfSpace;
pub use boundary::sides::{SeismicSide, SideCondition, SideSpec, Sides};
pub use error::SimulationError;
pub use model::{InitialStress, Model, ModelSpec, ParticleCounts, Settings, particle_counts};
pub use run::{RunProgress, Simulation};

/// Bytes an allocated vector holds (its capacity times the element size).
#[allow(clippy::ptr_arg)] // the capacity, not the length, is what is allocated
pub(crate) fn capacity_bytes<T>(v: &Vec<T>) -> usize {
    v.capacity() * std::mem::size_of::<T>()
}
