//! Fourier amplitude spectra and their Konno–Ohmachi smoothing (Konno & Ohmachi 1998), for
//! transfer functions of site-response tests.
//!
//! - [`fourier_amplitude`]: `|X(f_k)| = dt |Σ_j x_j e^{−2πi jk/n}|` at `f_k = k / (n dt)`,
//!   `k = 0 … n/2`: the amplitude of the continuous Fourier transform (unit of the signal × s).
//!   The series is not padded; pad it first for a finer frequency step.
//! - [`konno_ohmachi`]: `S(f_c) = Σ W(f, f_c) A(f) / Σ W(f, f_c)` with the window
//!   `W = [sin(b log10(f/f_c)) / (b log10(f/f_c))]⁴`, over the positive frequencies. The window
//!   is cut where `b |log10(f/f_c)| > 6π` (weights below 8·10⁻⁶ of the centre).

use rustfft::FftPlanner;
use rustfft::num_complex::Complex;
use std::f64::consts::PI;

/// The usual Konno–Ohmachi bandwidth coefficient b.
pub const KONNO_OHMACHI_B: f64 = 40.0;

/// Where the Konno–Ohmachi window is cut, in units of `b log10(f / f_c)`.
const KO_CUTOFF: f64 = 6.0 * PI;

/// One-sided Fourier amplitude spectrum of `signal` sampled at `dt` (s): frequencies (Hz) and
/// amplitudes `dt |DFT|` (unit of the signal × s).
pub fn fourier_amplitude(signal: &[f64], dt: f64) -> (Vec<f64>, Vec<f64>) {
    let n = signal.len();
    if n == 0 {
        return (Vec::new(), Vec::new());
    }
    let mut buf: Vec<Complex<f64>> = signal.iter().map(|&v| Complex::new(v, 0.0)).collect();
    FftPlanner::<f64>::new()
        .plan_fft_forward(n)
        .process(&mut buf);
    let df = 1.0 / (n as f64 * dt);
    let m = n / 2 + 1;
    let freqs = (0..m).map(|k| k as f64 * df).collect();
    let amps = buf[..m].iter().map(|c| c.norm() * dt).collect();
    (freqs, amps)
}

/// The Konno–Ohmachi window `[sin(x)/x]⁴`, `x = b log10(f / f_c)` (0 for f ≤ 0).
pub fn konno_ohmachi_window(f: f64, fc: f64, b: f64) -> f64 {
    if f <= 0.0 || fc <= 0.0 {
        return 0.0;
    }
    let x = b * (f / fc).log10();
    if x.abs() < 1e-8 {
        1.0
    } else {
        (x.sin() / x).powi(4)
    }
}

/// Konno–Ohmachi smoothing of the spectrum `amps` at `freqs` (increasing, Hz), evaluated at
/// the same frequencies, with bandwidth coefficient `b` ([`KONNO_OHMACHI_B`] = 40 is usual).
/// Frequencies ≤ 0 keep their value.
pub fn konno_ohmachi(freqs: &[f64], amps: &[f64], b: f64) -> Vec<f64> {
    let table = LogTable::new(freqs, b);
    freqs
        .iter()
        .zip(amps)
        .map(|(&fc, &a)| {
            if fc <= 0.0 {
                a
            } else {
                table.smooth_at(freqs, amps, fc)
            }
        })
        .collect()
}

/// Konno–Ohmachi smoothing of `amps` at `freqs` (increasing, Hz) evaluated at the centre
/// frequencies `centres` (Hz, > 0).
pub fn konno_ohmachi_at(freqs: &[f64], amps: &[f64], b: f64, centres: &[f64]) -> Vec<f64> {
    let table = LogTable::new(freqs, b);
    centres
        .iter()
        .map(|&fc| table.smooth_at(freqs, amps, fc))
        .collect()
}

/// `log10 f` and `sin`, `cos` of `b log10 f` for every frequency, so that the window costs a
/// few multiplications per pair: `sin(b log10(f/f_c)) = sin(b lf) cos(b lc) − cos(b lf) sin(b lc)`.
struct LogTable {
    b: f64,
    log_f: Vec<f64>,
    sin_b: Vec<f64>,
    cos_b: Vec<f64>,
}

impl LogTable {
    fn new(freqs: &[f64], b: f64) -> Self {
        let log_f: Vec<f64> = freqs
            .iter()
            .map(|&f| if f > 0.0 { f.log10() } else { f64::NAN })
            .collect();
        let (sin_b, cos_b) = log_f.iter().map(|&l| (b * l).sin_cos()).unzip();
        LogTable {
            b,
            log_f,
            sin_b,
            cos_b,
        }
    }

    fn smooth_at(&self, freqs: &[f64], amps: &[f64], fc: f64) -> f64 {
        if fc.is_nan() || fc <= 0.0 {
            return f64::NAN;
        }
        let b = self.b;
        let span = 10f64.powf(KO_CUTOFF / b);
        let lo = freqs.partition_point(|&f| f < fc / span);
        let hi = freqs.partition_point(|&f| f <= fc * span).min(amps.len());
        let lc = fc.log10();
        let (sc, cc) = (b * lc).sin_cos();
        let (mut num, mut den) = (0.0, 0.0);
        for k in lo..hi {
            if freqs[k] <= 0.0 {
                continue;
            }
            let x = b * (self.log_f[k] - lc);
            let w = if x.abs() < 1e-6 {
                1.0
            } else {
                let sx = self.sin_b[k] * cc - self.cos_b[k] * sc;
                (sx / x).powi(4)
            };
            num += w * amps[k];
            den += w;
        }
        if den > 0.0 { num / den } else { f64::NAN }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sine_amplitude_is_half_the_duration() {
        // A sin(2π f0 t) over a whole number of periods: |X(f0)| = A T / 2.
        let (dt, n) = (0.01, 1000);
        let f0 = 5.0;
        let x: Vec<f64> = (0..n)
            .map(|k| 2.0 * (2.0 * PI * f0 * k as f64 * dt).sin())
            .collect();
        let (f, a) = fourier_amplitude(&x, dt);
        let k = f.iter().position(|&v| (v - f0).abs() < 1e-9).unwrap();
        assert!((a[k] - 2.0 * 10.0 / 2.0).abs() < 1e-9, "{}", a[k]);
        assert_eq!(f.len(), 501);
    }

    #[test]
    fn smoothing_keeps_a_constant_and_matches_the_full_sum() {
        let freqs: Vec<f64> = (0..2000).map(|k| k as f64 * 0.05).collect();
        let flat = vec![3.0; freqs.len()];
        for v in konno_ohmachi(&freqs, &flat, 40.0).iter().skip(1) {
            assert!((v - 3.0).abs() < 1e-12);
        }
        let amps: Vec<f64> = freqs.iter().map(|f| 1.0 + (0.7 * f).sin()).collect();
        let s = konno_ohmachi(&freqs, &amps, 40.0);
        for k in [10, 200, 1500] {
            let fc = freqs[k];
            let (mut num, mut den) = (0.0, 0.0);
            for (f, a) in freqs.iter().zip(&amps) {
                let w = konno_ohmachi_window(*f, fc, 40.0);
                num += w * a;
                den += w;
            }
            assert!((s[k] - num / den).abs() < 1e-4, "{} vs {}", s[k], num / den);
        }
    }
}
