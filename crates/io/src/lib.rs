//! File formats and output of geosph: the case file (TOML) and its validation, geometry to
//! particles, ParaView VTU/PVD snapshots, probe CSV histories and the run summary.
//!
//! The case file is parsed once here, at the edge; the solver only receives typed values.

pub mod case;
pub mod error;
pub mod geometry;
pub mod output;
pub mod plan;
pub mod summary;
pub mod templates;
pub mod vtu;

pub use error::InputError;
pub use plan::{Plan, load};
