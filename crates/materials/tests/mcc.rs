//! Element tests of Modified Cam Clay (theory.md 5d; verification case V4 of section 8).
//!
//! Every test drives a single material point with its own small strain-path loop (compression
//! positive, tensor strains, y is the axial direction). Run with `--nocapture` to see the
//! measured errors.

use geosph_core::Sym3;
use geosph_materials::{ConstitutiveModel, MaterialError, Mcc, MccParams, MccState};
use proptest::prelude::*;

const KAPPA: f64 = 0.02;
const LAMBDA: f64 = 0.13;
const E0: f64 = 0.7;
const P0: f64 = 100e3;

/// Seed clay of theory.md 5d (phi = 25 deg, nu = 0.3) with isotropic OCR `r0`.
fn seed_clay(r0: f64) -> Mcc {
    Mcc {
        params: MccParams::new(
            KAPPA,
            LAMBDA,
            MccParams::m_from_friction_angle(25.0),
            E0,
            r0,
        ),
    }
}

/// Constant-volume triaxial strain increment: d eps_yy = d, d eps_xx = d eps_zz = -d/2.
fn undrained_triaxial(d: f64) -> Sym3 {
    Sym3::new(-0.5 * d, d, -0.5 * d, 0.0)
}

/// Yield function relative to p_c^2.
fn f_rel(m: &Mcc, s: &Sym3, st: &MccState) -> f64 {
    m.yield_function(s, st.pc) / (st.pc * st.pc)
}

/// One recorded point of a strain path.
#[derive(Debug, Clone, Copy)]
struct Point {
    /// Mean stress, Pa.
    p: f64,
    /// Von Mises stress, Pa.
    q: f64,
    /// Preconsolidation pressure, Pa.
    pc: f64,
    /// Yield function after the update, relative to p_c^2.
    f_rel: f64,
    /// True when the update changed p_c (plastic).
    plastic: bool,
}

/// Undrained triaxial compression from `P0` isotropic with p_c0 = r0 P0: `steps` increments of
/// axial strain `d`. The first point is the initial state.
fn undrained_path(r0: f64, d: f64, steps: usize) -> Vec<Point> {
    let m = seed_clay(r0);
    let mut s = Sym3::iso(P0);
    let mut st = m.initial_state(&s);
    assert_eq!(st.pc, r0 * P0);
    let mut out = Vec::with_capacity(steps + 1);
    let record = |s: &Sym3, st: &MccState, plastic| Point {
        p: s.mean(),
        q: s.von_mises(),
        pc: st.pc,
        f_rel: f_rel(&m, s, st),
        plastic,
    };
    out.push(record(&s, &st, false));
    let de = undrained_triaxial(d);
    for _ in 0..steps {
        let pc_before = st.pc;
        m.update(&mut s, &mut st, &de).expect("undrained update");
        out.push(record(&s, &st, st.pc != pc_before));
    }
    out
}

/// q at first yield in undrained triaxial compression, located by refining the axial increment
/// (from 1e-5 down to 1e-9) whenever the next increment would be plastic.
fn undrained_yield_q(r0: f64) -> f64 {
    let m = seed_clay(r0);
    let mut s = Sym3::iso(P0);
    let mut st = m.initial_state(&s);
    let mut d = 1e-5;
    while d >= 1e-9 {
        let (mut s1, mut st1) = (s, st);
        m.update(&mut s1, &mut st1, &undrained_triaxial(d)).unwrap();
        if st1.pc != st.pc {
            d *= 0.1;
        } else {
            (s, st) = (s1, st1);
        }
    }
    s.von_mises()
}

/// Closed forms of theory.md eq. 73: (q_y, p_f, q_f).
fn v4_closed_form(r0: f64) -> (f64, f64, f64) {
    let m = MccParams::m_from_friction_angle(25.0);
    let big_lambda = (LAMBDA - KAPPA) / LAMBDA;
    let pf = P0 * (0.5 * r0).powf(big_lambda);
    (m * P0 * (r0 - 1.0).sqrt(), pf, m * pf)
}

/// Measured errors of one V4 run.
#[derive(Debug)]
struct V4Errors {
    /// |q_y − eq. 73| / q_y (/ p0 when q_y = 0).
    qy: f64,
    /// |p_f − eq. 73| / p_f.
    pf: f64,
    /// |q_f − eq. 73| / q_f.
    qf: f64,
    /// Largest error of the plastic path against eq. 72: max of |p_c − p_c(p)| / p_c(p) and
    /// |q − M sqrt(p (p_c(p) − p))| / (M p0).
    path: f64,
    /// Largest |f| / p_c^2 after a plastic update.
    f_max: f64,
}

/// V4: undrained triaxial compression to 30 % axial strain in increments of 1e-5.
fn v4(r0: f64) -> V4Errors {
    let path = undrained_path(r0, 1e-5, 30_000);
    let m = MccParams::m_from_friction_angle(25.0);
    let (qy, pf, qf) = v4_closed_form(r0);
    // Elastic phase: p stays p0 exactly (constant volume, K depends on p only).
    let first_plastic = path
        .iter()
        .position(|x| x.plastic)
        .expect("the path yields");
    for x in &path[..first_plastic] {
        assert!(
            (x.p - P0).abs() <= 1e-9 * P0,
            "elastic phase changed p: {x:?}"
        );
    }
    let q_yield = undrained_yield_q(r0);
    let end = path.last().unwrap();
    let err = V4Errors {
        qy: if qy > 0.0 {
            (q_yield - qy).abs() / qy
        } else {
            q_yield.abs() / P0
        },
        pf: (end.p - pf).abs() / pf,
        qf: (end.q - qf).abs() / qf,
        path: path
            .iter()
            .filter(|x| x.plastic)
            .map(|x| {
                let pc72 = r0 * P0 * (P0 / x.p).powf(KAPPA / (LAMBDA - KAPPA));
                let q72 = m * (x.p * (pc72 - x.p)).max(0.0).sqrt();
                ((x.pc - pc72).abs() / pc72).max((x.q - q72).abs() / (m * P0))
            })
            .fold(0.0, f64::max),
        f_max: path
            .iter()
            .filter(|x| x.plastic)
            .map(|x| x.f_rel.abs())
            .fold(0.0, f64::max),
    };
    // Critical state is approached asymptotically: the last 10 % of the path must not move.
    let at_27 = &path[27_000];
    let drift = ((end.p - at_27.p) / end.p)
        .abs()
        .max(((end.q - at_27.q) / end.q).abs());
    println!(
        "V4 R0 = {r0}: q_y {:.2} kPa (eq. 73: {:.2}) err {:.2e}; p_f {:.2} kPa ({:.2}) err {:.2e}; \
         q_f {:.2} kPa ({:.2}) err {:.2e}; eq. 72 path err {:.2e}; max |f|/pc^2 {:.2e}; \
         drift over the last 3 % strain {drift:.1e}",
        q_yield / 1e3,
        qy / 1e3,
        err.qy,
        end.p / 1e3,
        pf / 1e3,
        err.pf,
        end.q / 1e3,
        qf / 1e3,
        err.qf,
        err.path,
        err.f_max,
    );
    assert!(drift < 1e-4, "critical state not reached: drift {drift:e}");
    err
}

/// Tolerance of V4 (theory.md section 8, acceptance 0.5 %). The closed forms (72)–(73) are exact
/// for the continuum model, so the measured error is the integration error only: the explicit
/// elastic predictor with the moduli at the substep start (error per substep ~ (Δ ln p)^2, i.e.
/// ~1e-5 relative in total for substeps of 1e-5 axial strain), the yield tolerance
/// FTOL = 1e-8 p_c^2, the yield point located to an axial increment of 1e-9 (q error ~ 3G·1e-9),
/// and the truncation of the asymptotic approach to the critical state at 30 % axial strain
/// (checked separately: < 1e-4 over the last 3 %). All are well below 0.5 %, which is therefore
/// a safe but meaningful acceptance (an error in M, Λ or the hardening law would exceed it).
const V4_TOL: f64 = 5e-3;

#[test]
fn v4_undrained_triaxial_normally_consolidated_matches_eq_73() {
    // q_y = 0 here; the measured q_y is the largest q accepted as elastic, M sqrt(FTOL) p_c0
    // ≈ 10 Pa (the yield tolerance band), so its error is reported relative to p0.
    let err = v4(1.0);
    // The first increment of 1e-5 must already be plastic.
    assert!(undrained_path(1.0, 1e-5, 1)[1].plastic);
    assert!(
        err.qy < V4_TOL && err.pf < V4_TOL && err.qf < V4_TOL,
        "{err:?}"
    );
    assert!(err.path < V4_TOL, "{err:?}");
    assert!(err.f_max <= 1e-8 * (1.0 + 1e-9), "{err:?}");
}

#[test]
fn v4_undrained_triaxial_overconsolidated_matches_eq_73() {
    let err = v4(4.0);
    assert!(
        err.qy < V4_TOL && err.pf < V4_TOL && err.qf < V4_TOL,
        "{err:?}"
    );
    assert!(err.path < V4_TOL, "{err:?}");
    assert!(err.f_max <= 1e-8 * (1.0 + 1e-9), "{err:?}");
}

#[test]
fn v4_closed_forms_reproduce_theory_numbers() {
    // theory.md section 8: q_y = 1.704 p0, p_f = 1.798 p0, q_f = 1.769 p0 (R0 = 4); p_f = 0.556 p0
    // (R0 = 1). Guards the test's own closed forms against typos.
    let (qy, pf, qf) = v4_closed_form(4.0);
    assert!((qy / P0 - 1.704).abs() < 5e-4);
    assert!((pf / P0 - 1.798).abs() < 5e-4);
    assert!((qf / P0 - 1.769).abs() < 5e-4);
    assert!((v4_closed_form(1.0).1 / P0 - 0.556).abs() < 5e-4);
}

/// Isotropic compression (or swelling) from `start` with volumetric increments `dv` until p
/// passes `p_end`; returns the stress, state, and the largest |f|/p_c^2 after plastic updates.
fn isotropic_path(m: &Mcc, start: (Sym3, MccState), dv: f64, p_end: f64) -> (Sym3, MccState, f64) {
    let (mut s, mut st) = start;
    let de = Sym3::iso(dv / 3.0);
    let mut f_max: f64 = 0.0;
    while (dv > 0.0 && s.mean() < p_end) || (dv < 0.0 && s.mean() > p_end) {
        let pc_before = st.pc;
        m.update(&mut s, &mut st, &de).unwrap();
        assert!(
            s.dev().norm() <= 1e-12 * s.mean(),
            "isotropic path left the p axis"
        );
        if st.pc != pc_before {
            f_max = f_max.max(f_rel(m, &s, &st).abs());
        }
    }
    (s, st, f_max)
}

#[test]
fn drained_isotropic_compression_follows_lambda_and_kappa_lines() {
    // Normally consolidated at 100 kPa, compressed along the NCL to 1 MPa, then swollen back to
    // 200 kPa. Expected: e–ln p slope λ on loading (p = p_c all along), κ on unloading (p_c fixed).
    // Tolerance 0.2 %: the explicit elastic predictor (moduli at the substep start) is first order,
    // with a relative slope error ≈ (1+e)|Δε_v|/(2κ) on the elastic part: 3.6e-4 for swelling at
    // Δε_v = 1e-5, about κ/λ of that on the NCL (where the exponential p_c update is exact).
    let m = seed_clay(1.0);
    let s0 = Sym3::iso(P0);
    let st0 = m.initial_state(&s0);
    let (s1, st1, f_max) = isotropic_path(&m, (s0, st0), 1e-5, 1e6);
    let (p1, e1) = (s1.mean(), st1.e);
    let slope_load = -(e1 - E0) / (p1 / P0).ln();
    assert!((st1.pc - p1).abs() <= 1e-8 * p1, "loading left the NCL");
    let (s2, st2, _) = isotropic_path(&m, (s1, st1), -1e-5, 200e3);
    let slope_unload = -(st2.e - e1) / (s2.mean() / p1).ln();
    assert_eq!(st2.pc, st1.pc, "swelling must be elastic");
    // The same swelling with increments ten times larger shows the first-order error.
    let (s3, st3, _) = isotropic_path(&m, (s1, st1), -1e-4, 200e3);
    let slope_unload_coarse = -(st3.e - e1) / (s3.mean() / p1).ln();
    let err_load = (slope_load - LAMBDA).abs() / LAMBDA;
    let err_unload = (slope_unload - KAPPA).abs() / KAPPA;
    let err_coarse = (slope_unload_coarse - KAPPA).abs() / KAPPA;
    println!(
        "isotropic: NCL slope {slope_load:.6} (λ {LAMBDA}) err {err_load:.2e}; swelling slope \
         {slope_unload:.6} (κ {KAPPA}) err {err_unload:.2e} at Δε_v = 1e-5, {err_coarse:.2e} at \
         1e-4; max |f|/pc^2 {f_max:.1e}"
    );
    assert!(err_load < 2e-3 && err_unload < 2e-3);
    assert!(err_coarse < 2e-2);
    assert!(f_max <= 1e-8 * (1.0 + 1e-9));
}

#[test]
fn undrained_end_state_converges_when_the_increment_is_halved() {
    // Axial increments of 4e-5, 2e-5 and 1e-5 (each a single substep, below
    // max_strain_substep = 1e-4), to 2 % axial strain (mid plastic path, where the state still
    // moves fast) and to 10 % (near the critical state). The cutting plane is first order in the
    // substep, so halving the increment from 4e-5 to 2e-5 changes the state by about the error of
    // the coarse run; with an error constant of order ϑ = (1+e)/(λ−κ) ≈ 15 this is
    // ~ϑ·Δε ≈ 6e-4. Tolerance 1e-3 relative in p, q and p_c, and the change must shrink with the
    // increment (first-order convergence: ratio of successive changes close to 2).
    let mut worst: f64 = 0.0;
    for r0 in [1.0, 4.0] {
        for ea in [0.02, 0.1] {
            let n = (ea / 4e-5_f64).round() as usize;
            let end = |d: f64, k: usize| *undrained_path(r0, d, k * n).last().unwrap();
            let (a, b, c) = (end(4e-5, 1), end(2e-5, 2), end(1e-5, 4));
            let change = |x: &Point, y: &Point| {
                ((x.p - y.p) / y.p)
                    .abs()
                    .max(((x.q - y.q) / y.q).abs())
                    .max(((x.pc - y.pc) / y.pc).abs())
            };
            let (d1, d2) = (change(&a, &b), change(&b, &c));
            println!(
                "halving: R0 = {r0}, eps_a = {ea}: change 4e-5 -> 2e-5 {d1:.2e}, \
                 2e-5 -> 1e-5 {d2:.2e}, ratio {:.2}",
                d1 / d2
            );
            assert!(
                d1 / d2 > 1.5 && d1 / d2 < 2.5,
                "not first order: {d1:e} {d2:e}"
            );
            worst = worst.max(d1);
        }
    }
    assert!(worst < 1e-3, "{worst:e}");
}

#[test]
fn isochoric_elastic_increment_and_its_negative_return_to_the_start() {
    // Isochoric: p, K, G and e do not change, so the round trip is exact up to round-off.
    let m = seed_clay(4.0);
    let start = Sym3::new(90e3, 130e3, 95e3, 12e3);
    let st0 = m.initial_state(&Sym3::iso(100e3));
    assert!(m.yield_function(&start, st0.pc) < 0.0);
    let de = Sym3::new(2e-5, -3e-5, 1e-5, 1.5e-5);
    let (mut s, mut st) = (start, st0);
    m.update(&mut s, &mut st, &de).unwrap();
    m.update(&mut s, &mut st, &(-de)).unwrap();
    let err = (s - start).norm() / start.norm();
    println!("isochoric elastic round trip: relative stress error {err:.1e}");
    assert!(err < 1e-14, "{err:e}");
    assert_eq!(st, st0);
}

#[test]
fn volumetric_elastic_increment_and_its_negative_return_to_the_start() {
    // With volume change the explicit predictor (K at the substep start, theory.md 5d) is not
    // exactly reversible: p (1 + x)(1 − x') with x = (1+e) Δε_v / κ leaves an error O(x^2)
    // (and e an error O(Δε_v^2)). Round-off level is only reached for isochoric increments (test
    // above); here the error must stay below 2 x^2.
    let m = seed_clay(4.0);
    let start = Sym3::new(90e3, 130e3, 95e3, 12e3);
    let st0 = m.initial_state(&Sym3::iso(100e3));
    let de = Sym3::new(4e-6, -3e-6, 2e-6, 1.5e-6);
    let x = (1.0 + E0) * de.trace() / KAPPA;
    let (mut s, mut st) = (start, st0);
    m.update(&mut s, &mut st, &de).unwrap();
    assert_eq!(st.pc, st0.pc, "increment must be elastic");
    m.update(&mut s, &mut st, &(-de)).unwrap();
    let err = (s - start).norm() / start.norm();
    let err_e = (st.e - st0.e).abs();
    println!(
        "volumetric elastic round trip: stress error {err:.1e} (x^2 = {:.1e}), e error {err_e:.1e}",
        x * x
    );
    assert!(err < 2.0 * x * x, "{err:e}");
    assert!(err_e < 2.0 * de.trace().powi(2));
    assert_eq!(st.pc, st0.pc);
}

#[test]
fn yield_condition_holds_after_every_plastic_update_on_a_cyclic_path() {
    // Drained-like cyclic shear with volume change, both sides of the critical state, including
    // substepped increments (norm above max_strain_substep). After every update that changed
    // p_c, |f| <= FTOL p_c^2 (the return is iterated until |f| <= FTOL p_c^2, two-sided).
    let mut f_max: f64 = 0.0;
    let mut plastic_updates = 0;
    for r0 in [1.0, 2.0, 4.0] {
        let m = seed_clay(r0);
        let mut s = Sym3::iso(P0);
        let mut st = m.initial_state(&s);
        for i in 0..4000 {
            let phase = (i / 500) % 4;
            let sign = if phase == 0 || phase == 3 { 1.0 } else { -1.0 };
            let d = if i % 7 == 0 { 3e-4 } else { 2e-5 };
            let de = Sym3::new(-0.3 * d, d, 0.0, 0.4 * d) * sign;
            let pc_before = st.pc;
            m.update(&mut s, &mut st, &de).unwrap();
            if st.pc != pc_before {
                plastic_updates += 1;
                let f = m.yield_function(&s, st.pc);
                f_max = f_max.max(f.abs() / (st.pc * st.pc));
            }
            assert!(m.yield_function(&s, st.pc) <= 1e-8 * st.pc * st.pc * (1.0 + 1e-9));
        }
    }
    println!("cyclic path: {plastic_updates} plastic updates, max |f|/pc^2 {f_max:.2e}");
    assert!(plastic_updates > 1000);
    assert!(f_max <= 1e-8 * (1.0 + 1e-9));
}

#[test]
fn oversized_substeps_are_halved_until_p_c_changes_by_at_most_10_percent() {
    // With max_strain_substep = 1 the whole increment is first tried as one substep. Isotropic
    // compression by Δε_v = 5 % from the NCL raises p_c by ~90 % (Δ ln p_c = (1+e) Δε_v / λ),
    // so the driver must halve the substep (three times) before any is accepted. The result is
    // compared with the default substepping (≤ 1e-4): on the NCL the p_c update is exact and only
    // the elastic part, a fraction κ/λ of Δ ln p, carries the first-order predictor error
    // ≈ x/2 with x = (1+e) Δε_v,sub / λ ≈ 0.08 for substeps of Δε_v/8, i.e. ≲ 1 % in p and p_c.
    let fine = seed_clay(1.0);
    let mut coarse = fine;
    coarse.params.max_strain_substep = 1.0;
    let de = Sym3::iso(0.05 / 3.0);
    let s0 = Sym3::iso(P0);
    let st0 = fine.initial_state(&s0);
    let (mut sf, mut stf) = (s0, st0);
    fine.update(&mut sf, &mut stf, &de).unwrap();
    let (mut sc, mut stc) = (s0, st0);
    coarse.update(&mut sc, &mut stc, &de).unwrap();
    let diff = ((sc.mean() - sf.mean()) / sf.mean())
        .abs()
        .max(((stc.pc - stf.pc) / stf.pc).abs());
    println!(
        "halved substeps: p_c {:.2} kPa vs {:.2} kPa with substeps <= 1e-4 (start {:.0} kPa), \
         max relative difference {diff:.2e}",
        stc.pc / 1e3,
        stf.pc / 1e3,
        st0.pc / 1e3
    );
    assert!(stf.pc / st0.pc > 1.5, "test increment too small");
    assert!(diff < 1e-2, "{diff:e}");
    assert!(coarse.yield_function(&sc, stc.pc).abs() <= 1e-8 * stc.pc * stc.pc * (1.0 + 1e-9));
}

#[test]
fn too_many_substeps_is_an_error_and_leaves_the_point_unchanged() {
    let mut m = seed_clay(4.0);
    m.params.max_substeps = 10;
    let s0 = Sym3::iso(P0);
    let st0 = m.initial_state(&s0);
    let (mut s, mut st) = (s0, st0);
    let r = m.update(&mut s, &mut st, &undrained_triaxial(1e-2));
    assert!(
        matches!(r, Err(MaterialError::TooManySubsteps { .. })),
        "{r:?}"
    );
    assert_eq!((s, st), (s0, st0));
    // Within budget the same increment works.
    m.params.max_substeps = 1000;
    m.update(&mut s, &mut st, &undrained_triaxial(1e-2))
        .unwrap();
}

#[test]
fn tension_cut_off_returns_to_p_min_and_is_counted() {
    // Swelling far beyond the elastic range of a lightly stressed point.
    let m = seed_clay(4.0);
    let s0 = Sym3::new(2e3, 3e3, 2e3, 0.5e3);
    let mut st = m.initial_state(&s0);
    let mut s = s0;
    m.update(&mut s, &mut st, &Sym3::new(-1e-2, -1e-2, -1e-2, 3e-3))
        .unwrap();
    assert_eq!(s, Sym3::iso(m.params.p_min));
    assert!(st.tension_cutoffs > 0);
    assert!(st.pc >= m.params.p_min);
    // Reloading from the cut-off state works and stays admissible.
    m.update(&mut s, &mut st, &Sym3::new(1e-4, 2e-4, 0.0, 1e-4))
        .unwrap();
    assert!(s.is_finite() && s.mean() >= m.params.p_min);
    assert!(m.yield_function(&s, st.pc) <= 1e-8 * st.pc * st.pc * (1.0 + 1e-9));
}

#[test]
fn start_state_outside_the_surface_is_returned_to_it() {
    // Not produced by the model itself, but possible after stress initialisation.
    let m = seed_clay(1.0);
    for (s0, pc) in [
        (Sym3::iso(P0), 0.5 * P0),
        (Sym3::iso(P0), 0.05 * P0),
        (Sym3::new(50e3, 250e3, 50e3, 30e3), 60e3),
        (Sym3::new(5e3, 60e3, 5e3, 0.0), 40e3),
    ] {
        let (mut s, mut st) = (
            s0,
            MccState {
                pc,
                e: E0,
                tension_cutoffs: 0,
            },
        );
        assert!(m.yield_function(&s, st.pc) > 0.0);
        m.update(&mut s, &mut st, &Sym3::new(1e-6, 0.0, 0.0, 0.0))
            .unwrap();
        let f = m.yield_function(&s, st.pc) / (st.pc * st.pc);
        assert!(s.is_finite() && s.mean() >= m.params.p_min);
        assert!(f.abs() <= 1e-8 * (1.0 + 1e-9), "{f:e}");
    }
}

#[test]
fn invalid_input_is_an_error() {
    let m = seed_clay(4.0);
    let s0 = Sym3::iso(P0);
    let st0 = m.initial_state(&s0);
    let de = undrained_triaxial(1e-5);
    let (mut s, mut st) = (s0, st0);
    let nan = Sym3::new(f64::NAN, 0.0, 0.0, 0.0);
    assert!(matches!(
        m.update(&mut s, &mut st, &nan),
        Err(MaterialError::NonFinite { .. })
    ));
    let mut s_nan = nan;
    assert!(matches!(
        m.update(&mut s_nan, &mut st, &de),
        Err(MaterialError::NonFinite { .. })
    ));
    let mut st_bad = MccState { pc: 0.0, ..st0 };
    assert!(matches!(
        m.update(&mut s, &mut st_bad, &de),
        Err(MaterialError::InvalidInput { .. })
    ));
    let mut bad = m;
    bad.params.lambda = bad.params.kappa;
    assert!(matches!(
        bad.update(&mut s, &mut st, &de),
        Err(MaterialError::InvalidInput { .. })
    ));
    assert_eq!((s, st), (s0, st0));
}

/// A stress strictly inside the yield surface: p in [1 kPa, 1 MPa] (log-uniform), p_c / p in
/// [1, 4], q a fraction below 1 of the yield q at p (half of the cases within 5 % of the
/// surface), random deviatoric direction.
fn admissible_point(m: f64) -> impl Strategy<Value = (Sym3, MccState)> {
    (
        (1e3f64).ln()..(1e6f64).ln(),
        1.0..=4.0f64,
        prop_oneof![0.0..1.0f64, 0.95..1.0f64],
        prop::array::uniform4(-1.0..1.0f64),
        0.4..1.2f64,
    )
        .prop_map(move |(lnp, r, u, dir, e)| {
            let p = lnp.exp();
            let pc = r * p;
            let q = u * m * (p * (pc - p)).max(0.0).sqrt();
            let mut d = Sym3::from_array(dir).dev();
            if d.von_mises() < 1e-3 {
                d = Sym3::new(-1.0, 2.0, -1.0, 0.0);
            }
            let s = Sym3::iso(p) + d * (q / d.von_mises());
            (
                s,
                MccState {
                    pc,
                    e,
                    tension_cutoffs: 0,
                },
            )
        })
}

/// A strain increment of random direction and norm up to 1e-3.
fn strain_increment() -> impl Strategy<Value = Sym3> {
    (prop::array::uniform4(-1.0..1.0f64), 0.0..=1e-3f64).prop_map(|(dir, size)| {
        let d = Sym3::from_array(dir);
        let n = d.norm();
        if n > 0.0 { d * (size / n) } else { Sym3::ZERO }
    })
}

/// Outcome counts of the robustness tests.
#[derive(Debug, Default)]
struct Outcomes {
    /// Updates that left p_c unchanged.
    elastic: usize,
    /// Updates that changed p_c.
    plastic: usize,
    /// Updates with at least one tension cut-off.
    cutoff: usize,
    /// Updates that returned an error.
    errors: usize,
}

/// Checks the robustness contract for one update from `start`; returns the end point on success.
fn check_update(
    m: &Mcc,
    start: (Sym3, MccState),
    de: Sym3,
    count: &mut Outcomes,
) -> Result<Option<(Sym3, MccState)>, TestCaseError> {
    let (mut s, mut st) = start;
    // A panic inside the update would fail the test case (proptest reports it).
    match m.update(&mut s, &mut st, &de) {
        Ok(()) => {
            prop_assert!(s.is_finite(), "stress {s:?}");
            prop_assert!(s.mean() >= m.params.p_min, "p = {} below p_min", s.mean());
            prop_assert!(st.pc.is_finite() && st.pc > 0.0, "p_c {}", st.pc);
            prop_assert!(st.e.is_finite() && st.e > -1.0, "e {}", st.e);
            let f = m.yield_function(&s, st.pc) / (st.pc * st.pc);
            prop_assert!(f <= m.params.ftol * (1.0 + 1e-9), "f/pc^2 = {f:e}");
            if st.tension_cutoffs > start.1.tension_cutoffs {
                count.cutoff += 1;
            }
            if st.pc != start.1.pc {
                count.plastic += 1;
            } else {
                count.elastic += 1;
            }
            Ok(Some((s, st)))
        }
        Err(err) => {
            count.errors += 1;
            eprintln!("mcc update error (allowed): {err} from {start:?} with {de:?}");
            prop_assert!(
                matches!(
                    err,
                    MaterialError::TooManySubsteps { .. }
                        | MaterialError::ReturnMappingFailed { .. }
                ),
                "unexpected error {err:?}"
            );
            prop_assert_eq!((s, st), start, "failed update modified the point");
            Ok(None)
        }
    }
}

/// Runs `cases` random cases of `strategy` through `body`, which counts outcomes.
fn run_random<S: Strategy>(
    cases: u32,
    strategy: S,
    body: impl Fn(S::Value, &mut Outcomes) -> Result<(), TestCaseError>,
) -> Outcomes {
    let count = std::cell::RefCell::new(Outcomes::default());
    let config = ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    };
    let mut runner = proptest::test_runner::TestRunner::new(config);
    let result = runner.run(&strategy, |v| body(v, &mut count.borrow_mut()));
    if let Err(e) = result {
        panic!("{e}");
    }
    count.into_inner()
}

#[test]
fn random_increment_from_admissible_state_is_safe() {
    // Seed clay; one increment of norm up to 1e-3 from a random admissible point.
    let m = seed_clay(1.0);
    let strategy = (
        admissible_point(MccParams::m_from_friction_angle(25.0)),
        strain_increment(),
    );
    let count = run_random(5000, strategy, |(start, de), count| {
        check_update(&m, start, de, count).map(|_| ())
    });
    println!("random increments, seed clay: {count:?}");
    // Coverage (cut-offs are rare here, ~0.2 % of the cases; they are tested deterministically
    // in tension_cut_off_returns_to_p_min_and_is_counted).
    assert!(count.plastic > 500 && count.elastic > 500, "{count:?}");
}

#[test]
fn random_walk_with_random_parameters_is_safe() {
    // Random plausible clay parameters; a walk of 20 increments from a random admissible point.
    let strategy = (
        (0.005..0.05f64, 2.5..15.0f64, 15.0..40.0f64, 0.1..0.45f64),
        admissible_point(1.0),
        prop::collection::vec(strain_increment(), 20),
    );
    let count = run_random(
        1000,
        strategy,
        |((kappa, ratio, phi, nu), start, walk), count| {
            let mut p = MccParams::new(
                kappa,
                ratio * kappa,
                MccParams::m_from_friction_angle(phi),
                0.7,
                1.0,
            );
            p.nu = nu;
            let m = Mcc { params: p };
            // Rescale the deviator of the start (drawn for M = 1) so it is admissible for this M.
            let (s, st) = start;
            let (pm, dev) = (s.mean(), s.dev());
            let qmax = m.params.m * (pm * (st.pc - pm)).max(0.0).sqrt();
            let q = dev.von_mises();
            let s = if q > 0.0 {
                Sym3::iso(pm) + dev * (0.999 * qmax.min(q) / q)
            } else {
                s
            };
            let mut point = (s, st);
            for de in walk {
                match check_update(&m, point, de, count)? {
                    Some(next) => point = next,
                    None => break,
                }
            }
            Ok(())
        },
    );
    println!("random walks, random parameters: {count:?}");
    assert!(count.plastic > 1000 && count.elastic > 1000, "{count:?}");
}

/// The state at rest after a geostatic stage has q > 0 (K0 < 1). The OCR multiplies the size of
/// the yield surface through that stress (theory.md 5d), so a normally consolidated point
/// starts on the surface and an overconsolidated one inside it, and an elastic increment that
/// leaves the stress where it is changes nothing. With p_c = OCR · p instead, an OCR of 1 put
/// every such point outside the surface, and the first update of the shaking stage moved it
/// (the hand-over of issue 15: 2.9 mm just below the crest, 0.37 mm at the crest point, of a
/// dry OCR-4 slope whose crest points had q/p up to 1.8 > √3 M).
#[test]
fn the_state_at_rest_starts_on_or_inside_the_yield_surface() {
    for (k0, ocr) in [(0.58, 1.0), (0.58, 4.0), (0.3, 1.0), (0.2, 4.0)] {
        let m = seed_clay(ocr);
        let stress = Sym3::new(k0 * P0, P0, k0 * P0, 0.1 * P0);
        let state = m.initial_state(&stress);
        let f = f_rel(&m, &stress, &state);
        let p = stress.mean();
        let q = stress.von_mises();
        let expected = ocr * (p + q * q / (m.params.m * m.params.m * p));
        assert!(
            (state.pc - expected).abs() <= 1e-12 * expected,
            "K0 {k0}, OCR {ocr}: p_c {}",
            state.pc
        );
        if ocr == 1.0 {
            // On the surface to rounding (f relative to p_c²).
            assert!(f.abs() < 1e-12, "K0 {k0}: f/p_c² = {f:e}");
        } else {
            // f/p_c² = −(OCR − 1) p / (OCR² p_eq): −0.045 for the steepest state here.
            assert!(f < -0.01, "K0 {k0}, OCR {ocr}: f/p_c² = {f:e}");
        }
        // A zero increment leaves the point as it is.
        let (mut s, mut st) = (stress, state);
        m.update(&mut s, &mut st, &Sym3::ZERO).unwrap();
        assert!((s - stress).norm() <= 1e-9 * P0, "K0 {k0}, OCR {ocr}");
        assert_eq!(st.pc, state.pc);
    }
}
