//! From an accelerogram to the input velocity (theory.md 6.6): trapezoidal integration,
//! baseline correction, cosine taper, zero padding, optional zero-phase low-pass, scaling, and
//! the outcrop/within flag.
//!
//! The steps, in order ([`process`]):
//! 1. `v = ∫a` by the trapezoidal rule from rest.
//! 2. Baseline: subtract the least-squares line `c0 + c1 t` fitted to `v` over the record (and,
//!    with [`Baseline::Quadratic`], the derivative of a quadratic `q0 + q1 t + q2 t²` fitted to
//!    the displacement of the corrected velocity); the acceleration loses the derivative of what
//!    the velocity lost (`c1`, `2 q2`), so the two stay consistent.
//! 3. Cosine taper of the velocity over the first and last `taper` fraction of the record: the
//!    base starts and ends at rest. The acceleration is the exact derivative of the tapered
//!    velocity, `w a + w' v`. (Without a taper the baseline lines are fitted through the
//!    origin, so that the velocity still starts at zero.)
//! 4. `padding` seconds of zeros after the record, so the model can come to rest.
//! 5. Optional low-pass: the amplitude response of a 4th-order Butterworth filter applied with
//!    zero phase (acausal) to acceleration and velocity alike, −3 dB at the corner.
//! 6. Scale by a factor, or to a target PGA (exact on the processed acceleration).
//!
//! The displacement is the trapezoidal integral of the final velocity.

use crate::error::MotionError;
use crate::read::Accelerogram;
use crate::record::{Record, Site};
use rustfft::FftPlanner;
use rustfft::num_complex::Complex;
use std::f64::consts::PI;

/// Order of the Butterworth amplitude response used by the low-pass filter.
pub const BUTTERWORTH_ORDER: u32 = 4;

/// Baseline correction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Baseline {
    /// None.
    None,
    /// Least-squares linear trend of the velocity.
    #[default]
    Linear,
    /// The linear velocity trend, then a least-squares quadratic on the displacement.
    Quadratic,
}

/// How the amplitude is set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scaling {
    /// Multiply by this factor (non-zero; negative flips the polarity).
    Factor(f64),
    /// Scale so that the processed acceleration peaks at this PGA, m/s².
    TargetPga(f64),
}

impl Default for Scaling {
    fn default() -> Self {
        Scaling::Factor(1.0)
    }
}

/// Processing options; [`Processing::default`] gives the defaults of theory.md 6.6.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Processing {
    /// Baseline correction (default linear).
    pub baseline: Baseline,
    /// Fraction of the record tapered at each end, in [0, 0.5] (default 0.02).
    pub taper: f64,
    /// Zeros appended after the record, s (default 5).
    pub padding: f64,
    /// Corner of the zero-phase low-pass filter, Hz (default none).
    pub lowpass: Option<f64>,
    /// Scaling (default factor 1).
    pub scaling: Scaling,
    /// Where the record was made (default outcrop).
    pub site: Site,
}

impl Default for Processing {
    fn default() -> Self {
        Processing {
            baseline: Baseline::Linear,
            taper: 0.02,
            padding: 5.0,
            lowpass: None,
            scaling: Scaling::Factor(1.0),
            site: Site::Outcrop,
        }
    }
}

impl Processing {
    /// No processing at all: the velocity is the plain trapezoidal integral of the
    /// acceleration (for synthetic inputs and the `motion info` view of a record as read).
    pub fn none() -> Self {
        Processing {
            baseline: Baseline::None,
            taper: 0.0,
            padding: 0.0,
            lowpass: None,
            scaling: Scaling::Factor(1.0),
            site: Site::Outcrop,
        }
    }
}

/// Cumulative trapezoidal integral from zero: `y_k = y_{k−1} + (x_{k−1} + x_k) dt / 2`.
pub fn integrate(x: &[f64], dt: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(x.len());
    let mut acc = 0.0;
    for (k, &v) in x.iter().enumerate() {
        if k > 0 {
            acc += 0.5 * (x[k - 1] + v) * dt;
        }
        out.push(acc);
    }
    out
}

/// Least-squares polynomial `Σ c_j t^j` (j = 0..=degree, degree ≤ 2) fitted to `y` at
/// `t_k = k dt`; with `through_origin` the constant term is held at zero. Returns the
/// coefficients in powers of t (s).
pub fn fit_polynomial(y: &[f64], dt: f64, degree: usize, through_origin: bool) -> Vec<f64> {
    assert!(degree <= 2, "fit_polynomial: degree {degree} > 2");
    let n = y.len();
    let tmax = ((n.max(2) - 1) as f64 * dt).max(f64::MIN_POSITIVE);
    // Powers of the scaled time τ = t / tmax for a well-conditioned normal matrix.
    let first = usize::from(through_origin);
    let m = degree + 1 - first;
    if m == 0 || n == 0 {
        return vec![0.0; degree + 1];
    }
    let mut a = [[0.0f64; 3]; 3];
    let mut b = [0.0f64; 3];
    for (k, &yk) in y.iter().enumerate() {
        let tau = k as f64 * dt / tmax;
        let mut p = [0.0; 3];
        for (j, pj) in p.iter_mut().enumerate().take(m) {
            *pj = tau.powi((j + first) as i32);
        }
        for r in 0..m {
            b[r] += p[r] * yk;
            for c in 0..m {
                a[r][c] += p[r] * p[c];
            }
        }
    }
    let sol = solve(a, b, m);
    let mut coef = vec![0.0; degree + 1];
    for j in 0..m {
        coef[j + first] = sol[j] / tmax.powi((j + first) as i32);
    }
    coef
}

/// Solves the m × m system (m ≤ 3) by Gaussian elimination with partial pivoting; a singular
/// system gives zeros.
fn solve(mut a: [[f64; 3]; 3], mut b: [f64; 3], m: usize) -> [f64; 3] {
    for col in 0..m {
        let piv = (col..m)
            .max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
            .unwrap_or(col);
        if a[piv][col].abs() < 1e-300 {
            return [0.0; 3];
        }
        a.swap(col, piv);
        b.swap(col, piv);
        for r in col + 1..m {
            let f = a[r][col] / a[col][col];
            let pivot_row = a[col];
            for (x, p) in a[r][col..m].iter_mut().zip(&pivot_row[col..m]) {
                *x -= f * p;
            }
            b[r] -= f * b[col];
        }
    }
    let mut x = [0.0; 3];
    for r in (0..m).rev() {
        let s: f64 = (r + 1..m).map(|c| a[r][c] * x[c]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    x
}

/// Cosine taper weight and its time derivative at sample `k` of `n`, for ramps of `ramp`
/// samples at both ends (`w = (1 − cos(π t / τ)) / 2` rising, mirrored at the end).
fn taper_weight(k: usize, n: usize, ramp: f64, dt: f64) -> (f64, f64) {
    if ramp <= 0.0 {
        return (1.0, 0.0);
    }
    let tau = ramp * dt;
    let t = k as f64 * dt;
    let t_end = (n - 1) as f64 * dt;
    if t < tau {
        let x = PI * t / tau;
        (0.5 * (1.0 - x.cos()), 0.5 * PI / tau * x.sin())
    } else if t_end - t < tau {
        let x = PI * (t_end - t) / tau;
        (0.5 * (1.0 - x.cos()), -0.5 * PI / tau * x.sin())
    } else {
        (1.0, 0.0)
    }
}

/// Zero-phase low-pass filter with the amplitude response of an `order`-th order Butterworth
/// filter, `|H(f)| = 1 / sqrt(1 + (f / corner)^(2 order))` (−3 dB at `corner`, Hz), applied in
/// the frequency domain on a zero-padded copy (at least twice the length, so the acausal
/// response does not wrap around onto the signal).
pub fn butterworth_lowpass(x: &[f64], dt: f64, corner: f64, order: u32) -> Vec<f64> {
    let n = x.len();
    if n == 0 {
        return Vec::new();
    }
    let m = (2 * n).next_power_of_two();
    let mut buf: Vec<Complex<f64>> = x.iter().map(|&v| Complex::new(v, 0.0)).collect();
    buf.resize(m, Complex::new(0.0, 0.0));
    let mut planner = FftPlanner::<f64>::new();
    planner.plan_fft_forward(m).process(&mut buf);
    let df = 1.0 / (m as f64 * dt);
    for (k, c) in buf.iter_mut().enumerate() {
        let f = k.min(m - k) as f64 * df;
        let g = 1.0 / (1.0 + (f / corner).powi(2 * order as i32)).sqrt();
        *c *= g;
    }
    planner.plan_fft_inverse(m).process(&mut buf);
    buf[..n].iter().map(|c| c.re / m as f64).collect()
}

/// Largest number of samples of a processed record (the record and its padding): 10 million
/// samples, 8 hours at 0.003 s. Beyond it the series and the filter's buffers (about 100 B
/// per sample) would not fit in memory; a hostile step or padding is refused instead.
pub const MAX_PROCESSED_SAMPLES: usize = 10_000_000;

/// Largest absolute value (0 for an empty slice).
fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// Processes an accelerogram into a [`Record`] (the steps in the module documentation).
pub fn process(input: &Accelerogram, p: &Processing) -> Result<Record, MotionError> {
    let invalid = |m: String| Err(MotionError::Invalid(m));
    let dt = input.dt;
    let n = input.acceleration.len();
    if !(dt > 0.0 && dt.is_finite()) {
        return invalid(format!("the time step must be > 0 s, found {dt}"));
    }
    if n < 2 {
        return invalid(format!("a record needs at least 2 samples, found {n}"));
    }
    if let Some(k) = input.acceleration.iter().position(|v| !v.is_finite()) {
        return invalid(format!("sample {} of the record is not finite", k + 1));
    }
    if !(0.0..=0.5).contains(&p.taper) {
        return invalid(format!(
            "the taper fraction must lie in [0, 0.5], found {}",
            p.taper
        ));
    }
    if !(p.padding >= 0.0 && p.padding.is_finite()) {
        return invalid(format!("the padding must be >= 0 s, found {}", p.padding));
    }
    if let Some(fc) = p.lowpass {
        if !(fc > 0.0 && fc.is_finite()) {
            return invalid(format!("the low-pass corner must be > 0 Hz, found {fc}"));
        }
    }
    match p.scaling {
        Scaling::Factor(s) if !(s.is_finite() && s != 0.0) => {
            return invalid(format!(
                "the scale factor must be finite and non-zero, found {s}"
            ));
        }
        Scaling::TargetPga(g) if !(g > 0.0 && g.is_finite()) => {
            return invalid(format!("the target PGA must be > 0, found {g}"));
        }
        _ => {}
    }

    let mut a = input.acceleration.clone();
    let mut v = integrate(&a, dt);
    let through_origin = p.taper == 0.0;
    if p.baseline != Baseline::None {
        let c = fit_polynomial(&v, dt, 1, through_origin);
        for (k, (ak, vk)) in a.iter_mut().zip(v.iter_mut()).enumerate() {
            let t = k as f64 * dt;
            *vk -= c[0] + c[1] * t;
            *ak -= c[1];
        }
        if p.baseline == Baseline::Quadratic {
            let d = integrate(&v, dt);
            let q = fit_polynomial(&d, dt, 2, through_origin);
            for (k, (ak, vk)) in a.iter_mut().zip(v.iter_mut()).enumerate() {
                let t = k as f64 * dt;
                *vk -= q[1] + 2.0 * q[2] * t;
                *ak -= 2.0 * q[2];
            }
        }
    }
    if p.taper > 0.0 {
        let ramp = p.taper * (n - 1) as f64;
        for k in 0..n {
            let (w, dw) = taper_weight(k, n, ramp, dt);
            a[k] = w * a[k] + dw * v[k];
            v[k] *= w;
        }
    }
    let pad = (p.padding / dt).round();
    if n > MAX_PROCESSED_SAMPLES || pad > (MAX_PROCESSED_SAMPLES - n) as f64 {
        return invalid(format!(
            "the record of {n} samples at dt = {dt} s with {} s of padding would hold {:.3e} samples, more than {MAX_PROCESSED_SAMPLES} (check the time step and the padding)",
            p.padding,
            n as f64 + pad
        ));
    }
    let pad = pad as usize;
    a.resize(n + pad, 0.0);
    v.resize(n + pad, 0.0);
    if let Some(fc) = p.lowpass {
        a = butterworth_lowpass(&a, dt, fc, BUTTERWORTH_ORDER);
        v = butterworth_lowpass(&v, dt, fc, BUTTERWORTH_ORDER);
    }
    let scale = match p.scaling {
        Scaling::Factor(s) => s,
        Scaling::TargetPga(target) => {
            let pga = max_abs(&a);
            if pga == 0.0 {
                return invalid(
                    "cannot scale a record of zero acceleration to a target PGA".into(),
                );
            }
            target / pga
        }
    };
    if scale != 1.0 {
        a.iter_mut().for_each(|x| *x *= scale);
        v.iter_mut().for_each(|x| *x *= scale);
    }
    let d = integrate(&v, dt);
    for (series, what) in [(&a, "acceleration"), (&v, "velocity"), (&d, "displacement")] {
        if let Some(k) = series.iter().position(|x| !x.is_finite()) {
            return invalid(format!(
                "the processed {what} overflows at sample {} (t = {:.6} s): the values, the time step or the scaling are too large",
                k + 1,
                k as f64 * dt
            ));
        }
    }
    Ok(Record::from_parts(
        dt,
        a,
        v,
        d,
        n,
        p.site,
        scale,
        p.lowpass,
        input.source.clone(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polynomial_fits_recover_exact_polynomials() {
        let dt = 0.01;
        let y: Vec<f64> = (0..500)
            .map(|k| {
                let t = k as f64 * dt;
                1.5 - 0.3 * t + 0.02 * t * t
            })
            .collect();
        let c = fit_polynomial(&y, dt, 2, false);
        assert!((c[0] - 1.5).abs() < 1e-10 && (c[1] + 0.3).abs() < 1e-10);
        assert!((c[2] - 0.02).abs() < 1e-10);
        let y: Vec<f64> = (0..500).map(|k| 2.0 * k as f64 * dt).collect();
        let c = fit_polynomial(&y, dt, 1, true);
        assert_eq!(c[0], 0.0);
        assert!((c[1] - 2.0).abs() < 1e-12);
    }

    #[test]
    fn taper_is_smooth_and_symmetric() {
        let n = 101;
        let (w0, _) = taper_weight(0, n, 10.0, 0.1);
        let (wm, dm) = taper_weight(50, n, 10.0, 0.1);
        let (we, _) = taper_weight(100, n, 10.0, 0.1);
        assert_eq!((w0, wm, dm, we), (0.0, 1.0, 0.0, 0.0));
        let (a, da) = taper_weight(3, n, 10.0, 0.1);
        let (b, db) = taper_weight(97, n, 10.0, 0.1);
        assert!((a - b).abs() < 1e-12 && (da + db).abs() < 1e-12);
    }

    #[test]
    fn process_rejects_bad_options() {
        let acc = Accelerogram::new(0.01, vec![0.0, 1.0, 0.0]);
        for p in [
            Processing {
                taper: 0.6,
                ..Processing::default()
            },
            Processing {
                padding: -1.0,
                ..Processing::default()
            },
            Processing {
                lowpass: Some(0.0),
                ..Processing::default()
            },
            Processing {
                scaling: Scaling::Factor(0.0),
                ..Processing::default()
            },
            Processing {
                scaling: Scaling::TargetPga(-1.0),
                ..Processing::default()
            },
        ] {
            assert!(matches!(process(&acc, &p), Err(MotionError::Invalid(_))));
        }
        assert!(process(&Accelerogram::new(0.01, vec![1.0]), &Processing::default()).is_err());
    }
}
