//! Ground motions for geosph: the input velocity history applied at the base of a model.
//!
//! This crate never sees a particle. It turns a description of a motion (an analytic wavelet,
//! or a recorded accelerogram) into a velocity history `v(t)` in m/s that the solver samples at
//! its own time levels (theory.md 6.6).
//!
//! Records: [`read`] reads PEER `.AT2` files and plain text series, [`search`] finds them,
//! [`process`] turns them into a [`Record`] (integration, baseline, taper, padding, low-pass,
//! scaling, outcrop or within), [`metrics`] gives their intensity measures and response
//! spectrum, and [`spectrum`] their Fourier amplitude spectra with Konno–Ohmachi smoothing.
//! `docs/motions.md` is the user-facing reference.

pub mod error;
pub mod metrics;
pub mod process;
pub mod read;
pub mod record;
pub mod search;
pub mod spectrum;
pub mod wavelet;

pub use error::{MotionError, ReadError};
pub use metrics::{GroundMotionMetrics, Peak, SignificantDuration, SpectralOrdinate};
pub use process::{Baseline, Processing, Scaling, process};
pub use read::{Accelerogram, Format, RawSeries, STANDARD_GRAVITY, Units};
pub use record::{Record, Site};
pub use search::{MOTION_PATH_VAR, resolve_record};
pub use spectrum::{KONNO_OHMACHI_B, fourier_amplitude, konno_ohmachi};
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
    /// A processed recorded accelerogram; its velocity is the input velocity (half the
    /// recorded motion for an outcrop record, see [`Record`]).
    Record(Record),
}

impl VelocityHistory for Motion {
    fn velocity(&self, t: f64) -> f64 {
        match self {
            Motion::Ricker(r) => r.velocity(t),
            Motion::Sine(s) => s.velocity(t),
            Motion::Record(r) => r.velocity(t),
        }
    }

    fn end_time(&self) -> f64 {
        match self {
            Motion::Ricker(r) => r.end_time(),
            Motion::Sine(s) => s.end_time(),
            Motion::Record(r) => r.end_time(),
        }
    }
}
