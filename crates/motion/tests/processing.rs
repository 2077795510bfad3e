//! Processing from an accelerogram to the input velocity (theory.md 6.6): integration,
//! baseline, taper, padding, low-pass, scaling, outcrop versus within.

use geosph_motion::process::{butterworth_lowpass, integrate};
use geosph_motion::{
    Accelerogram, Baseline, Motion, Processing, STANDARD_GRAVITY, Scaling, Site, VelocityHistory,
    process,
};
use std::f64::consts::PI;

fn sine(amplitude: f64, f: f64, dt: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| amplitude * (2.0 * PI * f * k as f64 * dt).sin())
        .collect()
}

#[test]
fn the_trapezoidal_rule_integrates_a_sine() {
    // a = A sin ωt from rest: v = A/ω (1 − cos ωt), d = A/ω (t − sin(ωt)/ω).
    let (a0, f, dt, n) = (3.0, 2.0, 1e-3, 5001);
    let w = 2.0 * PI * f;
    let a = sine(a0, f, dt, n);
    let v = integrate(&a, dt);
    let d = integrate(&v, dt);
    let (mut ev, mut ed) = (0.0f64, 0.0f64);
    for k in 0..n {
        let t = k as f64 * dt;
        ev = ev.max((v[k] - a0 / w * (1.0 - (w * t).cos())).abs());
        ed = ed.max((d[k] - a0 / w * (t - (w * t).sin() / w)).abs());
    }
    println!("largest error: velocity {ev:.2e} m/s, displacement {ed:.2e} m");
    // The trapezoidal rule is second order: the error is of order (ω dt)² of the amplitude.
    let bound = 0.25 * (w * dt).powi(2) * a0 / w;
    assert!(ev < bound, "velocity error {ev} > {bound}");
    assert!(ed < bound * (n - 1) as f64 * dt, "displacement error {ed}");
    // Processing::none keeps exactly this velocity.
    let r = process(&Accelerogram::new(dt, a.clone()), &Processing::none()).unwrap();
    assert_eq!(r.velocities(), &v[..]);
    assert_eq!(r.acceleration(), &a[..]);
}

#[test]
fn the_baseline_removes_a_drift_and_keeps_the_pga() {
    // A 1 Hz sine with a constant offset of 2 % of its amplitude: the uncorrected velocity
    // drifts linearly, the corrected one does not.
    let (dt, n) = (0.01, 2001);
    let a: Vec<f64> = sine(1.0, 1.0, dt, n).iter().map(|x| x + 0.02).collect();
    let raw = integrate(&a, dt);
    let p = Processing {
        padding: 0.0,
        ..Processing::default()
    };
    let r = process(&Accelerogram::new(dt, a.clone()), &p).unwrap();
    let v = r.velocities();
    // The trend 0.02 t has been removed: the mean of v over the last 5 s is that of a clean
    // sine integral, A / ω = 0.159, not 0.159 + 0.02 · 17.5.
    let tail: f64 = v[1500..1900].iter().sum::<f64>() / 400.0;
    let raw_tail: f64 = raw[1500..1900].iter().sum::<f64>() / 400.0;
    println!("mean velocity over 15-19 s: raw {raw_tail:.4}, corrected {tail:.4} m/s");
    assert!(raw_tail > 0.45 && tail.abs() < 0.02, "{raw_tail} {tail}");
    // The offset is what the correction removes: the PGA returns to that of the clean sine
    // (1 m/s²), within 1 %.
    let pga = r.metrics().pga.value;
    assert!((pga - 1.0).abs() < 0.01, "{pga}");
    // The quadratic variant also leaves a small residual displacement.
    let q = process(
        &Accelerogram::new(dt, a),
        &Processing {
            baseline: Baseline::Quadratic,
            ..p
        },
    )
    .unwrap();
    let d_end = q.displacement().last().unwrap().abs();
    println!(
        "residual displacement: linear {:.4} m, quadratic {d_end:.4} m",
        r.displacement().last().unwrap().abs()
    );
    assert!(d_end < 0.05, "{d_end}");
    assert!((q.metrics().pga.value - 1.0).abs() < 0.01);
}

#[test]
fn taper_and_padding_start_and_end_at_rest() {
    let (dt, n) = (0.01, 1001);
    let a = sine(2.0, 1.3, dt, n);
    let r = process(&Accelerogram::new(dt, a), &Processing::default()).unwrap();
    assert_eq!(r.len(), n + 500);
    assert_eq!(r.record_points(), n);
    assert_eq!(r.velocities()[0], 0.0);
    assert_eq!(r.velocities()[n - 1], 0.0);
    assert!(r.velocities()[n..].iter().all(|&v| v == 0.0));
    assert!(r.acceleration()[n..].iter().all(|&v| v == 0.0));
    assert!((r.end_time() - 15.0).abs() < 1e-12);
    assert!((r.record_duration() - 10.0).abs() < 1e-12);
}

#[test]
fn the_butterworth_filter_is_minus_3_db_at_the_corner_with_zero_phase() {
    let (dt, n) = (0.005, 8000);
    let fc = 5.0;
    for (f, expected) in [
        (fc, 1.0 / 2f64.sqrt()),
        (2.0 * fc, 1.0 / (1.0 + 2f64.powi(8)).sqrt()),
        (0.5 * fc, 1.0 / (1.0 + 0.5f64.powi(8)).sqrt()),
    ] {
        let x = sine(1.0, f, dt, n);
        let y = butterworth_lowpass(&x, dt, fc, 4);
        // Away from the ends, y = |H| x sample by sample: the gain is |H| and the phase zero.
        let mid = 2000..6000;
        let gain = y[mid.clone()].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let shape = mid
            .clone()
            .map(|k| (y[k] - expected * x[k]).abs())
            .fold(0.0f64, f64::max);
        println!(
            "f = {f} Hz: gain {gain:.5} (|H| = {expected:.5}, {:.3} dB), largest |y − |H| x| {shape:.1e}",
            20.0 * gain.log10()
        );
        assert!(
            (gain / expected - 1.0).abs() < 0.005,
            "f {f}: {gain} vs {expected}"
        );
        assert!(shape < 2e-3, "f {f}: phase shift, {shape}");
    }
    // A symmetric pulse stays symmetric about the same peak (no delay).
    let pulse: Vec<f64> = (0..2001)
        .map(|k| {
            let t = k as f64 * dt - 5.0;
            (-(t / 0.05).powi(2)).exp()
        })
        .collect();
    let y = butterworth_lowpass(&pulse, dt, fc, 4);
    let peak = (0..y.len()).max_by(|&i, &j| y[i].total_cmp(&y[j])).unwrap();
    assert_eq!(peak, 1000);
    for k in 1..300 {
        assert!(
            (y[1000 + k] - y[1000 - k]).abs() < 1e-9,
            "asymmetric at {k}"
        );
    }
}

#[test]
fn a_lowpassed_record_keeps_the_corner() {
    let (dt, n) = (0.005, 4001);
    let a: Vec<f64> = sine(1.0, 2.0, dt, n)
        .iter()
        .zip(sine(1.0, 40.0, dt, n))
        .map(|(x, y)| x + y)
        .collect();
    let p = Processing {
        lowpass: Some(10.0),
        ..Processing::default()
    };
    let r = process(&Accelerogram::new(dt, a), &p).unwrap();
    assert_eq!(r.lowpass(), Some(10.0));
    // The 40 Hz part is cut by |H| = 1/sqrt(1 + 4^8) = 0.004; the 2 Hz part is kept.
    let pga = r.metrics().pga.value;
    assert!(pga > 0.98 && pga < 1.03, "{pga}");
}

#[test]
fn target_pga_scaling_is_exact() {
    let (dt, n) = (0.01, 1501);
    let a: Vec<f64> = (0..n)
        .map(|k| {
            let t = k as f64 * dt;
            (3.0 * t).sin() * (-0.2 * t).exp() * 1.7
        })
        .collect();
    let target = 0.3 * STANDARD_GRAVITY;
    for lowpass in [None, Some(8.0)] {
        let r = process(
            &Accelerogram::new(dt, a.clone()),
            &Processing {
                scaling: Scaling::TargetPga(target),
                lowpass,
                ..Processing::default()
            },
        )
        .unwrap();
        let pga = r.metrics().pga.value;
        assert!((pga - target).abs() < 1e-12 * target, "{pga} vs {target}");
    }
    let one = process(&Accelerogram::new(dt, a.clone()), &Processing::default()).unwrap();
    let two = process(
        &Accelerogram::new(dt, a),
        &Processing {
            scaling: Scaling::Factor(2.0),
            ..Processing::default()
        },
    )
    .unwrap();
    assert_eq!(two.scale(), 2.0);
    for (x, y) in one.velocities().iter().zip(two.velocities()) {
        assert!((2.0 * x - y).abs() < 1e-15);
    }
}

#[test]
fn an_outcrop_record_gives_half_its_velocity_and_a_within_record_all_of_it() {
    let (dt, n) = (0.01, 801);
    let a = sine(1.0, 1.5, dt, n);
    let outcrop = process(&Accelerogram::new(dt, a.clone()), &Processing::default()).unwrap();
    let within = process(
        &Accelerogram::new(dt, a),
        &Processing {
            site: Site::Within,
            ..Processing::default()
        },
    )
    .unwrap();
    assert_eq!(outcrop.site(), Site::Outcrop);
    assert_eq!(within.input_factor(), 1.0);
    let (mo, mw) = (Motion::Record(outcrop.clone()), Motion::Record(within));
    let mut largest = 0.0f64;
    for k in 0..1300 {
        let t = k as f64 * 0.00937;
        assert!((mo.velocity(t) - 0.5 * mw.velocity(t)).abs() < 1e-15);
        assert!((mo.velocity(t) - 0.5 * outcrop.motion_velocity(t)).abs() < 1e-15);
        largest = largest.max(mw.velocity(t).abs());
    }
    assert!(largest > 0.05);
    // On a rigid base the whole motion is prescribed.
    let rigid = outcrop.clone().for_rigid_base();
    assert_eq!((rigid.site(), rigid.input_factor()), (Site::Outcrop, 1.0));
    assert_eq!(rigid.velocity(2.345), outcrop.motion_velocity(2.345));
    // Linear interpolation between samples; zero before the start and after the end.
    let v = outcrop.velocities();
    let t = 100.25 * dt;
    assert!((outcrop.motion_velocity(t) - 0.75 * v[100] - 0.25 * v[101]).abs() < 1e-14);
    assert_eq!(mo.velocity(-1.0), 0.0);
    assert_eq!(mo.velocity(mo.end_time() + 0.01), 0.0);
    assert!((mo.end_time() - (n - 1 + 500) as f64 * dt).abs() < 1e-9);
}
