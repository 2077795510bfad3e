//! File formats and output of geosph: the case file (TOML) and its validation, geometry to
//! particles, ParaView VTU/PVD snapshots, probe CSV histories, the run summary, element-test
//! specs with their CSV histories, and PNG plots.
//!
//! The case file is parsed once here, at the edge; the solver only receives typed values.

pub mod case;
pub mod checkpoint;
pub mod element_spec;
pub mod engineering;
pub mod error;
pub mod field_plot;
pub mod geometry;
pub mod history_plot;
pub mod motion_spec;
pub mod output;
pub mod plan;
pub mod plot;
pub mod summary;
pub mod templates;
pub mod vtu;

pub use error::InputError;
pub use plan::{Plan, load};
