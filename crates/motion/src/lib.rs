//! Ground motions for geosph: the input velocity history applied at the base of a model.
//!
//! This crate never sees a particle. It turns a description of a motion (an analytic wavelet
//! now; recorded accelerograms with the seismic-boundary work) into a velocity history
//! `v(t)` in m/s that the solver samples at its own time levels (theory.md 6.6).

pub mod wavelet;

pub use wavelet::{Ricker, SinePulse};

/// A velocity history that the solver can sample at any time.
pub trait VelocityHistory: Send + Sync {
    /// Velocity at time `t` (s since the start of the dynamic stage), m/s.
    fn velocity(&self, t: f64) -> f64;
    /// Time after which the history is identically zero, s (`f64::INFINITY` if never).
    fn end_time(&self) -> f64;
}

/// Which component of the base motion a history drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Component {
    /// Horizontal (x) motion: vertically propagating shear waves.
    Horizontal,
    /// Vertical (y) motion: vertically propagating compressional waves.
    Vertical,
}

/// Any supported motion, dispatched once per call.
#[derive(Debug, Clone, PartialEq)]
pub enum Motion {
    /// Ricker wavelet in velocity.
    Ricker(Ricker),
    /// Tapered or untapered sine pulse in velocity.
    Sine(SinePulse),
}

impl VelocityHistory for Motion {
    fn velocity(&self, t: f64) -> f64 {
        match self {
            Motion::Ricker(r) => r.velocity(t),
            Motion::Sine(s) => s.velocity(t),
        }
    }

    fn end_time(&self) -> f64 {
        match self {
            Motion::Ricker(r) => r.end_time(),
            Motion::Sine(s) => s.end_time(),
        }
    }
}
