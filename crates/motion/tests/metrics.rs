//! Intensity measures against closed forms: Arias intensity, D5–95, and the response spectrum
//! of a sine at resonance.

use geosph_motion::STANDARD_GRAVITY;
use geosph_motion::metrics::{
    arias_intensity, ground_motion_metrics, response_spectrum, significant_duration,
};
use std::f64::consts::PI;

#[test]
fn arias_intensity_of_a_sine() {
    // a = A sin(2π f t) over whole periods: ∫a² dt = A² T / 2, I_a = π A² T / (4 g).
    let (a0, f, dt) = (2.5, 1.5, 0.002);
    let t_total = 20.0;
    let n = (t_total / dt) as usize + 1;
    let a: Vec<f64> = (0..n)
        .map(|k| a0 * (2.0 * PI * f * k as f64 * dt).sin())
        .collect();
    let ia = arias_intensity(&a, dt);
    let exact = PI * a0 * a0 * t_total / (4.0 * STANDARD_GRAVITY);
    println!("Arias intensity {ia:.6} m/s, closed form {exact:.6} m/s");
    assert!((ia / exact - 1.0).abs() < 1e-6, "{ia} vs {exact}");
}

#[test]
fn significant_duration_of_a_ramp_and_of_a_sine() {
    // a = c t on [0, T]: H(t) = (t/T)³, t_p = T p^(1/3).
    let (dt, t_total) = (0.001, 10.0);
    let n = (t_total / dt) as usize + 1;
    let a: Vec<f64> = (0..n).map(|k| 0.3 * k as f64 * dt).collect();
    let d = significant_duration(&a, dt, 0.05, 0.95);
    let (t5, t95) = (t_total * 0.05f64.cbrt(), t_total * 0.95f64.cbrt());
    println!(
        "ramp: D5-95 {:.5} s from {:.5} to {:.5} s; closed form {:.5} s",
        d.duration(),
        d.start,
        d.end,
        t95 - t5
    );
    assert!((d.start - t5).abs() < 1e-3 && (d.end - t95).abs() < 1e-3);
    // a = sin ωt on [0, T]: H(t) = (t/2 − sin(2ωt)/(4ω)) / (T/2), solved by bisection.
    let w = 2.0 * PI * 0.7;
    let a: Vec<f64> = (0..n).map(|k| (w * k as f64 * dt).sin()).collect();
    let total = t_total / 2.0 - (2.0 * w * t_total).sin() / (4.0 * w);
    let h = |t: f64| (t / 2.0 - (2.0 * w * t).sin() / (4.0 * w)) / total;
    let solve = |p: f64| {
        let (mut lo, mut hi) = (0.0, t_total);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if h(mid) < p { lo = mid } else { hi = mid }
        }
        0.5 * (lo + hi)
    };
    let d = significant_duration(&a, dt, 0.05, 0.95);
    println!(
        "sine: D5-95 {:.5} s, closed form {:.5} s",
        d.duration(),
        solve(0.95) - solve(0.05)
    );
    assert!((d.start - solve(0.05)).abs() < 1e-3);
    assert!((d.end - solve(0.95)).abs() < 1e-3);
    let m = ground_motion_metrics(&a, &a, &a, dt);
    assert_eq!(m.d5_95, d);
}

#[test]
fn response_at_resonance_is_the_sdof_amplification() {
    // a_g = A sin(ω_n t): the steady amplitude of u is A / (2 ζ ω_n²), so Sa = A / (2ζ) = 10 A
    // at 5 % damping; the response grows as 1 − exp(−ζ ω_n t) from rest.
    let (a0, period, z) = (1.2, 0.5, 0.05);
    let w = 2.0 * PI / period;
    for dt in [0.005, 0.02] {
        let n = (60.0 * period / dt) as usize + 1;
        let a: Vec<f64> = (0..n).map(|k| a0 * (w * k as f64 * dt).sin()).collect();
        let s = response_spectrum(&a, dt, z, &[period])[0];
        let exact = a0 / (2.0 * z);
        println!(
            "dt {dt} s: Sa(T = {period} s) = {:.5} m/s2, analytic {exact:.5} m/s2 ({:+.3} %)",
            s.psa,
            100.0 * (s.psa / exact - 1.0)
        );
        assert!((s.psa / exact - 1.0).abs() < 0.01, "{} vs {exact}", s.psa);
        assert!((s.psv - s.psa / w).abs() < 1e-12 * s.psa);
        assert!((s.sd - s.psa / (w * w)).abs() < 1e-12 * s.psa);
    }
}
