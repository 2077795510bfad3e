//! Intensity measures of a motion: peaks (PGA, PGV, PGD), Arias intensity, significant
//! duration D5–95 and the pseudo-acceleration response spectrum.
//!
//! - Arias intensity `I_a = π / (2 g) ∫ a² dt` (m/s, g = 9.80665 m/s²), trapezoidal rule.
//! - Husid function `H(t) = ∫₀ᵗ a² dt / ∫ a² dt`; D5–95 is the time between `H = 0.05` and
//!   `H = 0.95` (linear interpolation within a step).
//! - Response spectrum: peak relative displacement `S_d` of a damped single-degree-of-freedom
//!   oscillator `u'' + 2ζωu' + ω²u = −a(t)` from rest, with the acceleration linear between
//!   samples; the recurrence is the exact solution over each step (Nigam & Jennings 1969).
//!   Pseudo-velocity `ω S_d`, pseudo-acceleration `S_a = ω² S_d`. Steps longer than a tenth
//!   of the period are split (the linear input is still exact), so peaks between samples
//!   are caught.

use crate::read::STANDARD_GRAVITY;
use std::f64::consts::PI;

/// The largest absolute value of a series and when it occurs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// The largest absolute value (≥ 0).
    pub value: f64,
    /// Its time, s (the first if it repeats).
    pub time: f64,
    /// Its sample index.
    pub index: usize,
}

/// The peak of `x` sampled at step `dt` (zero at t = 0 for an empty series).
pub fn peak(x: &[f64], dt: f64) -> Peak {
    let mut best = Peak {
        value: 0.0,
        time: 0.0,
        index: 0,
    };
    for (k, v) in x.iter().enumerate() {
        if v.abs() > best.value {
            best = Peak {
                value: v.abs(),
                time: k as f64 * dt,
                index: k,
            };
        }
    }
    best
}

/// Arias intensity `π / (2 g) ∫ a² dt` of an acceleration in m/s², m/s.
pub fn arias_intensity(acc: &[f64], dt: f64) -> f64 {
    PI / (2.0 * STANDARD_GRAVITY) * husid_raw(acc, dt).last().copied().unwrap_or(0.0)
}

/// Cumulative `∫₀ᵗ a² dt` at each sample (trapezoidal rule).
fn husid_raw(acc: &[f64], dt: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(acc.len());
    let mut s = 0.0;
    for k in 0..acc.len() {
        if k > 0 {
            s += 0.5 * (acc[k - 1] * acc[k - 1] + acc[k] * acc[k]) * dt;
        }
        out.push(s);
    }
    out
}

/// The Husid function: cumulative `∫ a² dt` normalised to end at 1 (all zeros for a zero
/// record).
pub fn husid(acc: &[f64], dt: f64) -> Vec<f64> {
    let mut h = husid_raw(acc, dt);
    let total = h.last().copied().unwrap_or(0.0);
    if total > 0.0 {
        h.iter_mut().for_each(|v| *v /= total);
    }
    h
}

/// A significant duration: the times at which the Husid function reaches two levels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SignificantDuration {
    /// Time at the lower level, s.
    pub start: f64,
    /// Time at the upper level, s.
    pub end: f64,
}

impl SignificantDuration {
    /// `end − start`, s.
    pub fn duration(&self) -> f64 {
        self.end - self.start
    }
}

/// Time at which the Husid function `h` first reaches `level` (linear within a step).
fn crossing(h: &[f64], dt: f64, level: f64) -> f64 {
    for k in 1..h.len() {
        if h[k] >= level {
            let (a, b) = (h[k - 1], h[k]);
            let w = if b > a { (level - a) / (b - a) } else { 0.0 };
            return (k as f64 - 1.0 + w.clamp(0.0, 1.0)) * dt;
        }
    }
    h.len().saturating_sub(1) as f64 * dt
}

/// Significant duration between the Husid levels `lo` and `hi` (0.05 and 0.95 for D5–95).
pub fn significant_duration(acc: &[f64], dt: f64, lo: f64, hi: f64) -> SignificantDuration {
    let h = husid(acc, dt);
    SignificantDuration {
        start: crossing(&h, dt, lo),
        end: crossing(&h, dt, hi),
    }
}

/// The intensity measures printed by `geosph motion info`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundMotionMetrics {
    /// Peak ground acceleration, m/s².
    pub pga: Peak,
    /// Peak ground velocity, m/s.
    pub pgv: Peak,
    /// Peak ground displacement, m.
    pub pgd: Peak,
    /// Arias intensity, m/s.
    pub arias: f64,
    /// Significant duration D5–95.
    pub d5_95: SignificantDuration,
}

/// Peaks, Arias intensity and D5–95 of a motion given as acceleration (m/s²), velocity (m/s)
/// and displacement (m) at step `dt`.
pub fn ground_motion_metrics(
    acc: &[f64],
    vel: &[f64],
    disp: &[f64],
    dt: f64,
) -> GroundMotionMetrics {
    GroundMotionMetrics {
        pga: peak(acc, dt),
        pgv: peak(vel, dt),
        pgd: peak(disp, dt),
        arias: arias_intensity(acc, dt),
        d5_95: significant_duration(acc, dt, 0.05, 0.95),
    }
}

/// One ordinate of a response spectrum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectralOrdinate {
    /// Natural period T, s.
    pub period: f64,
    /// Peak relative displacement S_d, m.
    pub sd: f64,
    /// Pseudo-spectral velocity ω S_d, m/s.
    pub psv: f64,
    /// Pseudo-spectral acceleration S_a = ω² S_d, m/s².
    pub psa: f64,
}

/// `count` periods evenly spaced in log between `t_min` and `t_max`, s.
pub fn log_periods(t_min: f64, t_max: f64, count: usize) -> Vec<f64> {
    if count < 2 {
        return vec![t_min];
    }
    let (a, b) = (t_min.ln(), t_max.ln());
    (0..count)
        .map(|k| (a + (b - a) * k as f64 / (count - 1) as f64).exp())
        .collect()
}

/// The default periods of a response spectrum: 100 from 0.01 s to 10 s, evenly spaced in log.
pub fn default_periods() -> Vec<f64> {
    log_periods(0.01, 10.0, 100)
}

/// Exact one-step update of a damped oscillator under a linearly varying load.
struct Oscillator {
    /// Homogeneous transition matrix over one step.
    phi: [[f64; 2]; 2],
    omega2: f64,
    two_zeta_omega: f64,
    h: f64,
}

impl Oscillator {
    fn new(period: f64, damping: f64, h: f64) -> Self {
        let w = 2.0 * PI / period;
        let z = damping;
        let s1 = (1.0 - z * z).sqrt();
        let wd = w * s1;
        let e = (-z * w * h).exp();
        let (sn, cs) = (wd * h).sin_cos();
        Oscillator {
            phi: [
                [e * (cs + z / s1 * sn), e * sn / wd],
                [-e * w / s1 * sn, e * (cs - z / s1 * sn)],
            ],
            omega2: w * w,
            two_zeta_omega: 2.0 * z * w,
            h,
        }
    }

    /// Advances (u, v) over one step with load p(τ) = p0 + (p1 − p0) τ / h on the right-hand
    /// side of `u'' + 2ζωu' + ω²u = p`: the particular solution for a linear load is
    /// `u_p = (p0 + β τ − 2ζω β / ω²) / ω²` with β the slope; the homogeneous part carries the
    /// difference of the initial state from it.
    fn step(&self, u: f64, v: f64, p0: f64, p1: f64) -> (f64, f64) {
        let beta = (p1 - p0) / self.h;
        let up0 = (p0 - self.two_zeta_omega * beta / self.omega2) / self.omega2;
        let vp = beta / self.omega2;
        let (du, dv) = (u - up0, v - vp);
        let u1 = self.phi[0][0] * du + self.phi[0][1] * dv + up0 + vp * self.h;
        let v1 = self.phi[1][0] * du + self.phi[1][1] * dv + vp;
        (u1, v1)
    }
}

/// Relative displacement history of the oscillator of `period` (s) and `damping` (fraction of
/// critical, in [0, 1)) under the ground acceleration `acc` (m/s²), at the samples of `acc`.
pub fn sdof_displacement(acc: &[f64], dt: f64, period: f64, damping: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(acc.len());
    let osc = Oscillator::new(period, damping, dt);
    let (mut u, mut v) = (0.0, 0.0);
    for k in 0..acc.len() {
        if k > 0 {
            (u, v) = osc.step(u, v, -acc[k - 1], -acc[k]);
        }
        out.push(u);
    }
    out
}

/// Response spectrum of the ground acceleration `acc` (m/s², step `dt`) for oscillators of
/// `damping` (fraction of critical, in [0, 1); 0.05 for the usual 5 %) at `periods` (s, > 0).
pub fn response_spectrum(
    acc: &[f64],
    dt: f64,
    damping: f64,
    periods: &[f64],
) -> Vec<SpectralOrdinate> {
    periods
        .iter()
        .map(|&period| {
            let sub = ((10.0 * dt / period).ceil() as usize).clamp(1, 1000);
            let h = dt / sub as f64;
            let osc = Oscillator::new(period, damping, h);
            let (mut u, mut v) = (0.0f64, 0.0f64);
            let mut sd = 0.0f64;
            for k in 1..acc.len() {
                let (p0, p1) = (-acc[k - 1], -acc[k]);
                for j in 0..sub {
                    let q0 = p0 + (p1 - p0) * j as f64 / sub as f64;
                    let q1 = p0 + (p1 - p0) * (j + 1) as f64 / sub as f64;
                    (u, v) = osc.step(u, v, q0, q1);
                    sd = sd.max(u.abs());
                }
            }
            let w = 2.0 * PI / period;
            SpectralOrdinate {
                period,
                sd,
                psv: w * sd,
                psa: w * w * sd,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Fourth-order Runge–Kutta on a fine step, as an independent check of the recurrence.
    fn rk4(acc: &[f64], dt: f64, period: f64, z: f64, sub: usize) -> Vec<f64> {
        let w = 2.0 * PI / period;
        let f = |u: f64, v: f64, a: f64| (v, -a - 2.0 * z * w * v - w * w * u);
        let h = dt / sub as f64;
        let (mut u, mut v) = (0.0, 0.0);
        let mut out = vec![0.0];
        for k in 1..acc.len() {
            for j in 0..sub {
                let a_at = |s: f64| {
                    let x = (j as f64 + s) / sub as f64;
                    acc[k - 1] * (1.0 - x) + acc[k] * x
                };
                let (k1u, k1v) = f(u, v, a_at(0.0));
                let (k2u, k2v) = f(u + 0.5 * h * k1u, v + 0.5 * h * k1v, a_at(0.5));
                let (k3u, k3v) = f(u + 0.5 * h * k2u, v + 0.5 * h * k2v, a_at(0.5));
                let (k4u, k4v) = f(u + h * k3u, v + h * k3v, a_at(1.0));
                u += h / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u);
                v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
            }
            out.push(u);
        }
        out
    }

    #[test]
    fn recurrence_matches_runge_kutta() {
        let dt = 0.02;
        let acc: Vec<f64> = (0..400)
            .map(|k| {
                let t = k as f64 * dt;
                (7.0 * t).sin() * (-0.3 * t).exp() + 0.5 * ((k * 7919) % 13) as f64 / 13.0
            })
            .collect();
        for (period, z) in [(0.05, 0.05), (0.5, 0.02), (2.0, 0.2), (0.3, 0.0)] {
            let a = sdof_displacement(&acc, dt, period, z);
            let b = rk4(&acc, dt, period, z, 200);
            let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            for (x, y) in a.iter().zip(&b) {
                assert!((x - y).abs() < 1e-7 * scale, "T {period} ζ {z}: {x} vs {y}");
            }
        }
    }

    #[test]
    fn peak_finds_the_largest_magnitude() {
        let p = peak(&[0.0, -3.0, 2.0, 3.0], 0.5);
        assert_eq!((p.value, p.time, p.index), (3.0, 0.5, 1));
    }
}
