//! Analytic input wavelets (theory.md eq. 71) used to send clean pulses through a model.

use crate::VelocityHistory;
use std::f64::consts::PI;

/// Ricker wavelet in velocity:
/// `v(t) = A (1 − 2π² f_p² (t − t0)²) exp(−π² f_p² (t − t0)²)`.
///
/// | symbol | field | unit |
/// |---|---|---|
/// | A | `amplitude` | m/s |
/// | f_p | `peak_frequency` | Hz |
/// | t0 | `t0` | s |
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ricker {
    /// Peak velocity, m/s.
    pub amplitude: f64,
    /// Peak (dominant) frequency of the spectrum, Hz.
    pub peak_frequency: f64,
    /// Time of the central peak, s (theory.md uses 1.5 / f_p).
    pub t0: f64,
}

impl Ricker {
    /// A Ricker wavelet centred at the conventional `t0 = 1.5 / f_p`.
    pub fn new(amplitude: f64, peak_frequency: f64) -> Self {
        Ricker {
            amplitude,
            peak_frequency,
            t0: 1.5 / peak_frequency,
        }
    }
}

impl VelocityHistory for Ricker {
    fn velocity(&self, t: f64) -> f64 {
        let a = (PI * self.peak_frequency * (t - self.t0)).powi(2);
        self.amplitude * (1.0 - 2.0 * a) * (-a).exp()
    }

    fn end_time(&self) -> f64 {
        // exp(−a) with a = π² f² τ² is below 1e-15 of the peak for τ > 1.9 / f; beyond
        // t0 + 3/f the wavelet is zero to round-off.
        self.t0 + 3.0 / self.peak_frequency
    }
}

/// A sine pulse in velocity, `v(t) = A sin(2π f (t − t_start))` for `cycles` periods after
/// `t_start`, zero outside. With `taper`, a Hann window removes the jumps in acceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SinePulse {
    /// Peak velocity, m/s.
    pub amplitude: f64,
    /// Frequency, Hz.
    pub frequency: f64,
    /// Number of periods (may be fractional).
    pub cycles: f64,
    /// Start time, s.
    pub t_start: f64,
    /// Apply a Hann window over the pulse.
    pub taper: bool,
}

impl VelocityHistory for SinePulse {
    fn velocity(&self, t: f64) -> f64 {
        let tau = t - self.t_start;
        let length = self.cycles / self.frequency;
        if tau < 0.0 || tau > length {
            return 0.0;
        }
        let window = if self.taper {
            0.5 * (1.0 - (2.0 * PI * tau / length).cos())
        } else {
            1.0
        };
        self.amplitude * window * (2.0 * PI * self.frequency * tau).sin()
    }

    fn end_time(&self) -> f64 {
        self.t_start + self.cycles / self.frequency
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ricker_peaks_at_t0_with_its_amplitude() {
        let r = Ricker::new(0.1, 5.0);
        assert!((r.velocity(r.t0) - 0.1).abs() < 1e-15);
        assert!(r.velocity(0.0).abs() < 1e-3 * 0.1);
        assert!(r.velocity(r.end_time()).abs() < 1e-12);
    }

    #[test]
    fn ricker_has_zero_mean_velocity() {
        // The Ricker wavelet is the second derivative of a Gaussian: its integral vanishes, so
        // the base returns to its starting position (no residual displacement).
        let r = Ricker::new(1.0, 4.0);
        let n = 20_000;
        let dt = r.end_time() / n as f64;
        let s: f64 = (0..n).map(|k| r.velocity((k as f64 + 0.5) * dt) * dt).sum();
        assert!(s.abs() < 1e-6, "integral {s}");
    }

    #[test]
    fn sine_pulse_is_zero_outside_its_window() {
        let s = SinePulse {
            amplitude: 1.0,
            frequency: 2.0,
            cycles: 1.0,
            t_start: 0.5,
            taper: true,
        };
        assert_eq!(s.velocity(0.4), 0.0);
        assert_eq!(s.velocity(1.1), 0.0);
        assert!(s.velocity(0.75).abs() > 0.0);
    }
}
