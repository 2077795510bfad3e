//! A processed recorded motion, sampled by the solver through [`VelocityHistory`].

use crate::VelocityHistory;
use crate::metrics::{GroundMotionMetrics, ground_motion_metrics};
use std::path::{Path, PathBuf};

/// Where a record was made, which decides the incident wave (theory.md 6.6, step 5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Site {
    /// At the free surface of rock: the incident wave is half the recorded motion (eq. 66).
    #[default]
    Outcrop,
    /// Inside a soil or rock column (downhole): up- and downgoing waves together, used as is.
    /// A compliant base must not be driven by such a record (the caller rejects it).
    Within,
}

impl Site {
    /// The factor from the recorded motion to the input velocity: 1/2 for an outcrop record,
    /// 1 for a within record.
    pub fn input_factor(self) -> f64 {
        match self {
            Site::Outcrop => 0.5,
            Site::Within => 1.0,
        }
    }
}

/// A processed record: acceleration, velocity and displacement at a uniform step, including
/// the zero padding (built by [`crate::process`]).
///
/// The series hold the processed (and scaled) motion as recorded. The [`VelocityHistory`]
/// view gives the **input velocity**: the recorded velocity times [`Record::input_factor`]
/// (by default [`Site::input_factor`]: half the motion of an outcrop record, the incident wave
/// for a compliant base; see [`Record::for_rigid_base`]), linearly interpolated between
/// samples and zero before 0 and after the end.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    dt: f64,
    acceleration: Vec<f64>,
    velocity: Vec<f64>,
    displacement: Vec<f64>,
    record_points: usize,
    site: Site,
    input_factor: f64,
    scale: f64,
    lowpass: Option<f64>,
    source: PathBuf,
}

impl Record {
    /// Assembles a record from processed series of equal length (used by
    /// [`crate::process`]).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn from_parts(
        dt: f64,
        acceleration: Vec<f64>,
        velocity: Vec<f64>,
        displacement: Vec<f64>,
        record_points: usize,
        site: Site,
        scale: f64,
        lowpass: Option<f64>,
        source: PathBuf,
    ) -> Self {
        debug_assert_eq!(acceleration.len(), velocity.len());
        debug_assert_eq!(acceleration.len(), displacement.len());
        Record {
            dt,
            acceleration,
            velocity,
            displacement,
            record_points,
            site,
            input_factor: site.input_factor(),
            scale,
            lowpass,
            source,
        }
    }

    /// Time step, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Processed acceleration at `k · dt`, m/s² (recorded motion, not halved).
    pub fn acceleration(&self) -> &[f64] {
        &self.acceleration
    }

    /// Processed velocity at `k · dt`, m/s (recorded motion, not halved).
    pub fn velocities(&self) -> &[f64] {
        &self.velocity
    }

    /// Displacement at `k · dt`, m (trapezoidal integral of the velocity).
    pub fn displacement(&self) -> &[f64] {
        &self.displacement
    }

    /// Number of samples, padding included.
    pub fn len(&self) -> usize {
        self.velocity.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.velocity.is_empty()
    }

    /// Number of samples of the record itself, before the padding.
    pub fn record_points(&self) -> usize {
        self.record_points
    }

    /// Duration of the record before the padding, s.
    pub fn record_duration(&self) -> f64 {
        self.record_points.saturating_sub(1) as f64 * self.dt
    }

    /// Where the record was made.
    pub fn site(&self) -> Site {
        self.site
    }

    /// The factor from the recorded velocity to the input velocity: [`Site::input_factor`],
    /// or 1 after [`Record::for_rigid_base`].
    pub fn input_factor(&self) -> f64 {
        self.input_factor
    }

    /// The same record prescribed as the velocity of a rigid base: the whole recorded motion,
    /// not halved (the rigid-bedrock idealisation, where incident plus reflected wave make the
    /// outcrop motion). [`Record::site`] is unchanged.
    pub fn for_rigid_base(mut self) -> Self {
        self.input_factor = 1.0;
        self
    }

    /// Scale factor applied to the record (the factor given, or the one that met the target
    /// PGA).
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// Corner of the low-pass filter applied, Hz.
    pub fn lowpass(&self) -> Option<f64> {
        self.lowpass
    }

    /// The file the record came from (empty for a synthetic one).
    pub fn source(&self) -> &Path {
        &self.source
    }

    /// The processed recorded velocity (not multiplied by the input factor) at time `t`, m/s:
    /// linear interpolation, zero outside the series.
    pub fn motion_velocity(&self, t: f64) -> f64 {
        let n = self.velocity.len();
        if n == 0 || t.is_nan() || t < 0.0 {
            return 0.0;
        }
        let x = t / self.dt;
        let k = x.floor();
        if k >= (n - 1) as f64 {
            return if x == (n - 1) as f64 {
                self.velocity[n - 1]
            } else {
                0.0
            };
        }
        let k0 = k as usize;
        let w = x - k;
        self.velocity[k0] * (1.0 - w) + self.velocity[k0 + 1] * w
    }

    /// Peaks, Arias intensity and significant duration of the processed motion.
    pub fn metrics(&self) -> GroundMotionMetrics {
        ground_motion_metrics(
            &self.acceleration,
            &self.velocity,
            &self.displacement,
            self.dt,
        )
    }
}

impl VelocityHistory for Record {
    fn velocity(&self, t: f64) -> f64 {
        self.input_factor() * self.motion_velocity(t)
    }

    fn end_time(&self) -> f64 {
        self.velocity.len().saturating_sub(1) as f64 * self.dt
    }
}
