//! SANISAND (DM04) element behaviour against theory.md V5, with the Toyoura constants of
//! Dafalias & Manzari (2004).

use geosph_core::Sym3;
use geosph_materials::{ConstitutiveModel, Sanisand, SanisandParams, SanisandState};

fn toyoura(e0: f64) -> Sanisand {
    Sanisand {
        params: SanisandParams::toyoura(e0),
        sf: None,
    }
}

#[derive(Debug, Clone, Copy)]
struct Row {
    eps_v: f64,
    p: f64,
    q: f64,
    e: f64,
}

fn q_of(s: &Sym3) -> f64 {
    // Signed deviator for triaxial states: axial (y) minus radial (x).
    s.yy - s.xx
}

fn row(eps_v: f64, s: &Sym3, st: &SanisandState) -> Row {
    Row {
        eps_v,
        p: s.mean(),
        q: q_of(s),
        e: st.e,
    }
}

/// Undrained (constant-volume) triaxial: d eps_yy = d, d eps_xx = d eps_zz = -d/2.
fn undrained(m: &Sanisand, p0: f64, eps_final: f64, steps: usize) -> Vec<Row> {
    let mut s = Sym3::iso(p0);
    let mut st = m.initial_state(&s);
    let d = eps_final / steps as f64;
    let de = Sym3::new(-0.5 * d, d, -0.5 * d, 0.0);
    let mut out = vec![row(0.0, &s, &st)];
    for _ in 0..steps {
        m.update(&mut s, &mut st, &de).unwrap();
        out.push(row(0.0, &s, &st));
    }
    out
}

/// Drained triaxial at constant radial stress: the radial strain of each step is found by a
/// secant iteration so that sigma_xx (= sigma_zz) stays at its initial value.
fn drained(m: &Sanisand, p0: f64, eps_final: f64, steps: usize) -> Vec<Row> {
    let mut s = Sym3::iso(p0);
    let mut st = m.initial_state(&s);
    let d = eps_final / steps as f64;
    let mut out = vec![row(0.0, &s, &st)];
    let mut eps_v = 0.0;
    let mut guess = -0.3 * d;
    for k in 1..=steps {
        let residual = |x: f64| -> (f64, Sym3, SanisandState) {
            let mut s1 = s;
            let mut st1 = st;
            m.update(&mut s1, &mut st1, &Sym3::new(x, d, x, 0.0))
                .unwrap();
            (s1.xx - p0, s1, st1)
        };
        let (mut x0, mut x1) = (guess, guess * 0.9 + 1e-9);
        let (mut r0, _, _) = residual(x0);
        let mut best = residual(x1);
        for _ in 0..50 {
            if best.0.abs() < 1e-6 * p0 {
                break;
            }
            let x2 = x1 - best.0 * (x1 - x0) / (best.0 - r0);
            x0 = x1;
            r0 = best.0;
            x1 = x2;
            best = residual(x1);
        }
        assert!(
            best.0.abs() < 1e-4 * p0,
            "drained iteration failed at step {k}: {}",
            best.0
        );
        s = best.1;
        st = best.2;
        guess = x1;
        eps_v += d + 2.0 * x1;
        out.push(row(eps_v, &s, &st));
    }
    out
}

#[test]
fn isotropic_compression_is_purely_elastic() {
    // The cone contains the isotropic axis, so isotropic loading never yields: the p–eps_v
    // curve is the integral of eqs. 31–32, dp = K(p, e) d eps_v with de = −(1+e) d eps_v,
    // and α stays zero. Reference: a 100-times finer explicit integration of the same ODE.
    let m = toyoura(0.8);
    let mut s = Sym3::iso(50e3);
    let mut st = m.initial_state(&s);
    let steps = 2000;
    let d = 0.02 / steps as f64;
    for _ in 0..steps {
        m.update(&mut s, &mut st, &Sym3::iso(d / 3.0)).unwrap();
    }
    assert_eq!(st.alpha, Sym3::ZERO);
    let (mut p, mut e) = (50e3, 0.8);
    let fine = steps * 100;
    let dd = 0.02 / fine as f64;
    for _ in 0..fine {
        let k1 = m.bulk_modulus(p, e);
        let p1 = p + k1 * dd;
        let e1 = e - (1.0 + e) * dd;
        let k2 = m.bulk_modulus(p1, e1);
        p += 0.5 * (k1 + k2) * dd;
        e -= 0.5 * ((1.0 + e) + (1.0 + e1)) * dd;
    }
    println!(
        "isotropic compression: p = {:.2} kPa vs {:.2} kPa",
        s.mean() / 1e3,
        p / 1e3
    );
    assert!((s.mean() - p).abs() < 1e-6 * p);
    assert!((st.e - e).abs() < 1e-9);
    assert!((s.xx - s.yy).abs() < 1e-6 * p && s.xy == 0.0);
}

#[test]
fn drained_triaxial_reaches_the_critical_state() {
    for &e0 in &[0.831, 0.917, 0.996] {
        let m = toyoura(e0);
        let rows = drained(&m, 100e3, 1.0, 10000);
        let last = rows.last().unwrap();
        let ratio = last.q / last.p;
        let ec = m.critical_void_ratio(last.p);
        println!(
            "drained e0 = {e0}: q/p = {ratio:.4} (M = 1.25), e = {:.4}, e_c(p) = {ec:.4}, eps_v = {:.4}",
            last.e, last.eps_v
        );
        assert!((ratio - 1.25).abs() < 0.0125, "q/p {ratio}");
        assert!((last.e - ec).abs() < 0.01 * ec, "e {} vs e_c {ec}", last.e);
        let peak = rows.iter().map(|r| r.q / r.p).fold(0.0, f64::max);
        if e0 < 0.85 {
            // Dense: a peak above M and net dilation.
            assert!(peak > 1.3, "dense peak {peak}");
            assert!(last.eps_v < 0.0, "dense sample should dilate");
        }
        if e0 > 0.95 {
            // Loose: contraction throughout, no peak above M.
            assert!(last.eps_v > 0.0, "loose sample should contract");
            assert!(peak < 1.26, "loose peak {peak}");
        }
    }
}

#[test]
fn undrained_triaxial_dilative_at_low_and_contractive_at_high_confinement() {
    let m = toyoura(0.735);
    let low = undrained(&m, 100e3, 0.3, 6000);
    let pmin_low = low.iter().map(|r| r.p).fold(f64::INFINITY, f64::min);
    let last = low.last().unwrap();
    println!(
        "undrained e0 0.735 p0 100 kPa: min p = {:.1} kPa, final p = {:.1} kPa, q/p = {:.4}",
        pmin_low / 1e3,
        last.p / 1e3,
        last.q / last.p
    );
    // Phase transformation: p first drops, then rises well above p0 (dilative hardening).
    assert!(pmin_low < 100e3 && last.p > 2.0 * 100e3);
    assert!((last.q / last.p - 1.25).abs() < 0.0125);

    let m = toyoura(0.833);
    let high = undrained(&m, 3000e3, 0.3, 6000);
    let qmax = high.iter().map(|r| r.q).fold(0.0, f64::max);
    let last = high.last().unwrap();
    println!(
        "undrained e0 0.833 p0 3000 kPa: q_peak = {:.0} kPa, final p = {:.1} kPa, q = {:.1} kPa",
        qmax / 1e3,
        last.p / 1e3,
        last.q / 1e3
    );
    // Contractive: p falls far below p0 and q softens after its peak (measured 2.7 %), ending
    // on the critical state line.
    assert!(last.p < 0.5 * 3000e3);
    assert!(last.q < 0.99 * qmax);
    assert!((last.q / last.p - 1.25).abs() < 0.0125);
}

#[test]
fn triaxial_extension_approaches_c_times_m() {
    let m = toyoura(0.8);
    let rows = undrained(&m, 200e3, -0.3, 6000);
    let last = rows.last().unwrap();
    let ratio = -last.q / last.p;
    println!("extension: q/p = {ratio:.4}, c M = {:.4}", 0.712 * 1.25);
    assert!((ratio - 0.712 * 1.25).abs() < 0.01 * 0.89);
}

#[test]
fn halving_the_increment_changes_the_result_little() {
    // Undrained triaxial compression to 5 % axial strain in 250, 500 and 1000 increments.
    let m = toyoura(0.8);
    let end = |steps: usize| {
        let r = *undrained(&m, 200e3, 0.05, steps).last().unwrap();
        (r.p, r.q)
    };
    let (a, b, c) = (end(250), end(500), end(1000));
    let d1 = ((a.0 - b.0).abs() + (a.1 - b.1).abs()) / b.1;
    let d2 = ((b.0 - c.0).abs() + (b.1 - c.1).abs()) / c.1;
    println!("step halving: relative change {d1:.2e} (250 -> 500), {d2:.2e} (500 -> 1000)");
    // Each call is integrated to the relative tolerance STOL = 1e-4 whatever its size, so the
    // result should not depend on how the strain is split: measured about 1e-6; bound STOL.
    assert!(d1 < 1e-4 && d2 < 1e-4);
}

#[test]
fn a_purely_elastic_increment_is_reversible() {
    let m = toyoura(0.8);
    // A state well inside the cone: isotropic, with the cone centred on it.
    let start = Sym3::new(150e3, 150e3, 150e3, 0.0);
    let mut s = start;
    let mut st = m.initial_state(&s);
    let st0 = st;
    // Small enough to stay inside the cone of radius sqrt(2/3) m p ~ 1.2 kPa.
    let de = Sym3::new(1e-6, -2e-6, 0.0, 1.5e-6);
    m.update(&mut s, &mut st, &de).unwrap();
    assert!(
        m.yield_function(&s, &st.alpha) < 0.0,
        "the increment must stay elastic"
    );
    m.update(&mut s, &mut st, &(-de)).unwrap();
    let err = (s - start).norm() / start.norm();
    println!("elastic round trip: relative stress error {err:.2e}");
    // Hypoelastic with p-dependent moduli integrated by modified Euler: reversible to the
    // third order of the increment, far below 1e-10 here.
    assert!(err < 1e-10);
    assert!((st.e - st0.e).abs() < 1e-14 && st.alpha == st0.alpha);
}

mod robustness {
    use super::*;
    use geosph_materials::SemifluidParams;
    use proptest::prelude::*;

    fn model(sf: bool, e0: f64) -> Sanisand {
        let mut m = toyoura(e0);
        m.params.z_max = 30.0;
        m.params.c_z = 3000.0;
        if sf {
            m.sf = Some(SemifluidParams {
                x: 20.0,
                c_l: 600.0,
                p_th: 25e3,
                f_l: 0.01,
                n_l: 8.0,
                c_r: 0.0,
                normalise: false,
            });
        }
        m
    }

    /// A case the property test found: an elastic phase that ended inside the shifted cone
    /// below the p floor (p = −30 Pa) before the update floored every returned state.
    #[test]
    fn regression_elastic_phase_below_the_floor() {
        let m = model(true, 0.9308754034875069);
        let p = 370370.41433697764;
        let ratio = (0.28028108485887016, 0.6937756549640621, 0.2724979544047902);
        let r = Sym3::new(ratio.0, ratio.1, -ratio.0 - ratio.1, ratio.2);
        let mut s = Sym3::iso(p) + r * p;
        if s.xx <= 0.0 || s.yy <= 0.0 || s.zz <= 0.0 {
            s = Sym3::iso(p);
        }
        let mut st = m.initial_state(&s);
        st.z = Sym3::new(
            -11.31353935961712,
            16.104223290420084,
            11.31353935961712 - 16.104223290420084,
            -0.5362261960738623,
        );
        st.l = 0.9913731527817639;
        let inc = Sym3::new(
            0.0004611162411721615,
            -0.0008023469878881568,
            0.0,
            0.0003907620539600263,
        );
        for _ in 0..6 {
            if m.update(&mut s, &mut st, &inc).is_err() {
                break;
            }
            assert!(s.mean() >= 0.0, "p = {}", s.mean());
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, failure_persistence: None, ..ProptestConfig::default() })]
        #[test]
        fn random_increments_never_produce_nan_or_negative_p(
            sf in any::<bool>(),
            e0 in 0.6..1.0f64,
            p in 1e3..1e6f64,
            ratio in (-0.8..0.8f64, -0.8..0.8f64, -0.5..0.5f64),
            z in (-20.0..20.0f64, -20.0..20.0f64, -10.0..10.0f64),
            l in 0.0..1.0f64,
            de in (-1e-3..1e-3f64, -1e-3..1e-3f64, -1e-3..1e-3f64, -1e-3..1e-3f64),
            repeats in 1..20usize,
        ) {
            let m = model(sf, e0);
            // A deviatoric stress ratio (xx, yy, zz = −xx − yy) and the cone centred on it.
            let r = Sym3::new(ratio.0, ratio.1, -ratio.0 - ratio.1, ratio.2);
            let mut s = Sym3::iso(p) + r * p;
            if s.xx <= 0.0 || s.yy <= 0.0 || s.zz <= 0.0 {
                s = Sym3::iso(p);
            }
            let mut st = m.initial_state(&s);
            st.z = Sym3::new(z.0, z.1, -z.0 - z.1, z.2);
            st.l = l;
            let inc = Sym3::new(de.0, de.1, 0.0, de.3);
            for _ in 0..repeats {
                match m.update(&mut s, &mut st, &inc) {
                    Ok(()) => {
                        prop_assert!(s.is_finite() && st.alpha.is_finite() && st.z.is_finite());
                        prop_assert!(st.e.is_finite() && (0.0..=1.0).contains(&st.l));
                        prop_assert!(s.mean() >= 0.0, "p = {}", s.mean());
                    }
                    // A reported failure is acceptable; a panic or a NaN is not.
                    Err(_) => break,
                }
            }
        }
    }
}

/// A failed update leaves stress and state as they were (the contract of
/// `ConstitutiveModel::update`), so that the solver can report the exact failing point: here the
/// substep limit is hit after a load reversal has already moved α_in.
#[test]
fn a_failed_update_leaves_the_point_unchanged() {
    let mut model = toyoura(0.81);
    model.params.numerics.max_substeps = 2;
    // Without the sub-increment fallback, which would integrate this increment.
    model.params.numerics.subincrements = false;
    let stress = Sym3::new(100e3, 60e3, 60e3, 15e3);
    let mut state = model.initial_state(&stress);
    state.alpha_in = Sym3::new(0.05, -0.03, -0.02, 0.01);
    let (s0, st0) = (stress, state);
    let mut s = stress;
    // Unloading in shear against α_in (a reversal), large enough to need many substeps.
    let de = Sym3::new(0.0, 0.0, 0.0, -2e-2);
    let err = model.update(&mut s, &mut state, &de).unwrap_err();
    assert!(err.to_string().contains("substeps"), "{err}");
    assert_eq!(s, s0);
    assert_eq!(state, st0);
}

/// The SANISAND-Sf sand of the lateral-spread case (seed 4, `cases/liquefaction_slope.toml`),
/// whose points the regressions below replay.
fn lateral_spread_sand() -> Sanisand {
    use geosph_materials::SemifluidParams;
    let mut params = SanisandParams::toyoura(0.81);
    params.z_max = 30.0;
    params.c_z = 3000.0;
    Sanisand {
        params,
        sf: Some(SemifluidParams {
            x: 20.0,
            c_l: 600.0,
            p_th: 25e3,
            f_l: 0.01,
            n_l: 8.0,
            c_r: 0.0,
            normalise: false,
        }),
    }
}

/// Regression: the SANISAND-Sf point that stopped the liquefaction slope at 1.25 m after 44 s
/// of shaking (a liquefied sand particle at the drained surface beyond the toe, p' at the
/// floor p_min = 10.13 Pa, e = 1.20, l = 0.69), replayed exactly from the run's
/// `failed_update.txt`. Its Euler predictor dipped below the p floor, the error test compared
/// rates across the cut-off and rejected every substep longer than about 8e-4 of the increment:
/// 10,253 substeps, over the limit of 10,000. With the corrector taken at the floored
/// predictor it takes a handful of substeps, and the result agrees with the increment split
/// into 1,000 parts to within the substep tolerance (STOL = 1e-4 of max(|σ|, 500 Pa)).
#[test]
fn liquefied_point_at_the_pressure_floor_integrates_in_few_substeps() {
    let mut model = lateral_spread_sand();
    let stress = Sym3::new(
        439.2002951499976,
        -237.8297596622515,
        -170.97300553872444,
        -88.13981870509646,
    );
    let de = Sym3::new(
        -1.729193771105889e-6,
        -3.989400234674739e-5,
        -0.0,
        4.640049759686956e-5,
    );
    let state = SanisandState {
        alpha: Sym3::new(
            0.4179038642761249,
            -0.2393835210350428,
            -0.17852034324108082,
            -0.09132478250854188,
        ),
        alpha_in: Sym3::new(
            -0.031351343389452044,
            0.30081143250502884,
            -0.2694600891155768,
            0.12051854874043497,
        ),
        z: Sym3::new(
            14.223523420208258,
            -19.738291178824767,
            5.514767758616564,
            -7.933938246836872,
        ),
        e: 1.2034354280059705,
        l: 0.6912609639835716,
    };
    // Few substeps suffice (the limit is lowered from 10,000 to 100 to say so, and the
    // sub-increment fallback is off so that it cannot be what succeeds).
    model.params.numerics.max_substeps = 100;
    model.params.numerics.subincrements = false;
    let (mut s, mut st) = (stress, state);
    model.update(&mut s, &mut st, &de).unwrap();
    // Reference: the increment in 1,000 parts.
    model.params.numerics.max_substeps = 10_000;
    let (mut r, mut rt) = (stress, state);
    for _ in 0..1000 {
        model.update(&mut r, &mut rt, &(de * 1e-3)).unwrap();
    }
    let scale = r.norm().max(500.0);
    let diff = (s - r).norm() / scale;
    assert!(diff < 1e-3, "relative difference {diff:e}");
    assert!(s.mean() >= model.p_min() * (1.0 - 1e-12));
}

/// The point that stopped the 1.25 m lateral spread after the free-field change of issue 14
/// (t = 11.5 s, a liquefied sand particle at (137.8, 19.4) m near the toe surface, from its
/// `failed_update.txt`): p' = 172 Pa, q = 890 Pa, e = 1.105, under a shear increment that moves q
/// by about a sixth. Its substep error estimate jumps with the loading/unloading test at every
/// step, the substeps shrink to ΔT_min and 10,000 of them cover only 0.73 of the increment. The
/// update integrates it again as equal sub-increments, and the result agrees with the increment
/// split into 10,000 parts.
#[test]
fn liquefied_point_under_a_large_shear_increment_integrates_in_sub_increments() {
    let mut model = lateral_spread_sand();
    let stress = Sym3::new(
        599.5199092056941,
        -128.74646308128519,
        45.34179953752979,
        -345.35003283840814,
    );
    let de = Sym3::new(
        -1.1213235038094848e-6,
        -1.844169328761302e-5,
        -0.0,
        -3.0918037052121744e-5,
    );
    let state = SanisandState {
        alpha: Sym3::new(
            0.36987809004627836,
            -0.24577617485213532,
            -0.0989137854540637,
            -0.2912107479751152,
        ),
        alpha_in: Sym3::new(
            0.5757716504664102,
            -0.24100309386362329,
            -0.3347685566027869,
            -0.15278424016742376,
        ),
        z: Sym3::new(
            -15.061627900603897,
            8.770959467590096,
            6.290668433013897,
            16.219316197597017,
        ),
        e: 1.1051116165072008,
        l: 0.6777246166728987,
    };
    // Without the fallback the one call fails, as it did in the run.
    model.params.numerics.subincrements = false;
    let (mut s, mut st) = (stress, state);
    assert!(model.update(&mut s, &mut st, &de).is_err());
    assert_eq!(
        (s, st),
        (stress, state),
        "a failed update leaves the point as it was"
    );
    // With it the update succeeds.
    model.params.numerics.subincrements = true;
    model.update(&mut s, &mut st, &de).unwrap();
    // Reference: the increment in 10,000 parts.
    let (mut r, mut rt) = (stress, state);
    for _ in 0..10_000 {
        model.update(&mut r, &mut rt, &(de * 1e-4)).unwrap();
    }
    let scale = r.norm().max(500.0);
    let diff = (s - r).norm() / scale;
    println!(
        "p' {:.2} Pa, q {:.2} Pa; 10,000 parts: p' {:.2} Pa, q {:.2} Pa; difference {diff:.2e}",
        s.mean(),
        s.von_mises(),
        r.mean(),
        r.von_mises()
    );
    // 0.5 %: 1,024 parts against 10,000 (both converged to the load-reversal test run at every
    // part; coarser splits scatter by 20 %, see `Sanisand::integrate_in_parts`).
    assert!(diff < 5e-3, "relative difference {diff:e}");
}
