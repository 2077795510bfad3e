//! Undrained cyclic simple shear with SANISAND and SANISAND-Sf (theory.md V5, last two items).

use geosph_core::Sym3;
use geosph_materials::{ConstitutiveModel, Sanisand, SanisandParams, SemifluidParams};

fn liquefiable(sf: bool, normalise: bool) -> Sanisand {
    Sanisand {
        params: SanisandParams {
            z_max: 30.0,
            c_z: 3000.0,
            ..SanisandParams::toyoura(0.81)
        },
        sf: sf.then_some(SemifluidParams {
            x: 20.0,
            c_l: 600.0,
            p_th: 25e3,
            f_l: 0.01,
            n_l: 8.0,
            c_r: 0.0,
            normalise,
        }),
    }
}

/// Result of a stress-controlled undrained cyclic simple shear test.
#[derive(Debug)]
struct Cyclic {
    /// (cycle, tau, gamma, sigma_v, ru) samples, every 20 steps.
    rows: Vec<(f64, f64, f64, f64, f64)>,
    cycles_to_ru95: Option<f64>,
    cycles_to_3pct: Option<f64>,
    /// Peak-to-peak shear strain in each completed cycle.
    strain_per_cycle: Vec<f64>,
    /// Largest f / p̃ seen after an update (yield-surface drift).
    max_yield_excess: f64,
    /// ru after every step with its cycle count.
    ru_at_cycle_end: Vec<(f64, f64)>,
}

/// Undrained cyclic simple shear (eps_xx = eps_yy = eps_zz = 0) from sigma'_v0 with K0, driven
/// by shear-strain increments `dg` reversed whenever |tau| reaches csr * sigma'_v0; stops after
/// `cycles` cycles or when |gamma| exceeds `gamma_max`.
fn cyclic(
    m: &Sanisand,
    sv0: f64,
    k0: f64,
    csr: f64,
    cycles: f64,
    dg: f64,
    gamma_max: f64,
) -> Cyclic {
    let mut s = Sym3::new(k0 * sv0, sv0, k0 * sv0, 0.0);
    let mut st = m.initial_state(&s);
    let target = csr * sv0;
    let mut dir = 1.0;
    let mut gamma = 0.0;
    let mut reversals = 0usize;
    let mut out = Cyclic {
        rows: Vec::new(),
        cycles_to_ru95: None,
        cycles_to_3pct: None,
        strain_per_cycle: Vec::new(),
        max_yield_excess: f64::NEG_INFINITY,
        ru_at_cycle_end: Vec::new(),
    };
    let (mut gmin, mut gmax) = (0.0f64, 0.0f64);
    let mut steps = 0usize;
    while (reversals as f64) < 2.0 * cycles && steps < 2_000_000 {
        steps += 1;
        let de = Sym3::new(0.0, 0.0, 0.0, 0.5 * dg * dir);
        m.update(&mut s, &mut st, &de).unwrap();
        gamma += dg * dir;
        gmin = gmin.min(gamma);
        gmax = gmax.max(gamma);
        let n = reversals as f64 / 2.0;
        let ru = 1.0 - s.yy / sv0;
        if out.cycles_to_ru95.is_none() && ru >= 0.95 {
            out.cycles_to_ru95 = Some(n);
        }
        if out.cycles_to_3pct.is_none() && gamma.abs() >= 0.03 {
            out.cycles_to_3pct = Some(n);
        }
        if steps % 20 == 0 {
            out.rows.push((n, s.xy, gamma, s.yy, ru));
        }
        out.max_yield_excess = out
            .max_yield_excess
            .max(m.yield_function(&s, &st.alpha) / (s.mean() + 0.01 * 101_325.0));
        out.ru_at_cycle_end.push((n, ru));
        if gamma.abs() > gamma_max {
            break;
        }
        if s.xy * dir >= target {
            dir = -dir;
            reversals += 1;
            if reversals % 2 == 0 {
                out.strain_per_cycle.push(gmax - gmin);
                gmin = gamma;
                gmax = gamma;
            }
        }
    }
    out
}

/// ru at the end of each completed cycle.
fn ru_per_cycle(r: &Cyclic) -> Vec<f64> {
    let mut out = Vec::new();
    let mut k = 1.0;
    for &(n, ru) in &r.ru_at_cycle_end {
        if n >= k {
            out.push(ru);
            k += 1.0;
        }
    }
    out
}

#[test]
fn pore_pressure_builds_up_cycle_by_cycle_to_cyclic_mobility() {
    // SANISAND, "liquefiable soil" constants, e0 = 0.81, sigma'_v0 = 100 kPa, K0 = 0.5.
    let m = liquefiable(false, false);
    let r = cyclic(&m, 100e3, 0.5, 0.10, 12.0, 2e-5, 0.2);
    let ru = ru_per_cycle(&r);
    println!(
        "ru at the end of each cycle: {:?}",
        ru.iter()
            .map(|x| (x * 1000.0).round() / 1000.0)
            .collect::<Vec<_>>()
    );
    println!(
        "strain per cycle: {:?}",
        r.strain_per_cycle
            .iter()
            .map(|x| (x * 1e4).round() / 1e4)
            .collect::<Vec<_>>()
    );
    // Monotonic build-up until liquefaction.
    let n95 = r.cycles_to_ru95.expect("no liquefaction within 12 cycles");
    for w in ru.windows(2).take(n95 as usize - 1) {
        assert!(
            w[1] > w[0],
            "ru must rise cycle by cycle before liquefaction: {ru:?}"
        );
    }
    // Cyclic mobility: after liquefaction the strain per cycle stays bounded (no flow): the
    // last cycles grow by less than 10 % each and stay below 5 %.
    let last = &r.strain_per_cycle[r.strain_per_cycle.len() - 3..];
    for w in last.windows(2) {
        assert!(
            w[1] < 1.1 * w[0] && w[1] < 0.05,
            "strain per cycle {last:?}"
        );
    }
    // The drift correction keeps the stress on or inside the cone.
    assert!(
        r.max_yield_excess < 1e-6,
        "max f/p = {}",
        r.max_yield_excess
    );
}

#[test]
fn higher_stress_ratio_liquefies_in_fewer_cycles() {
    let m = liquefiable(false, false);
    let n: Vec<f64> = [0.10, 0.15, 0.20]
        .iter()
        .map(|&csr| {
            cyclic(&m, 100e3, 0.5, csr, 15.0, 2e-5, 0.2)
                .cycles_to_ru95
                .unwrap()
        })
        .collect();
    println!("cycles to ru >= 0.95 at CSR 0.10, 0.15, 0.20: {n:?}");
    assert!(n[0] > n[1] && n[1] > n[2], "{n:?}");
}

#[test]
fn sf_and_sanisand_agree_until_p_th_then_sf_accumulates_far_more_strain() {
    let dm04 = cyclic(&liquefiable(false, false), 100e3, 0.5, 0.15, 6.0, 2e-5, 0.2);
    let sf_norm = cyclic(&liquefiable(true, true), 100e3, 0.5, 0.15, 6.0, 2e-5, 0.2);
    let sf = cyclic(&liquefiable(true, false), 100e3, 0.5, 0.15, 6.0, 2e-5, 0.2);
    // Before the mean effective stress reaches p_th = 25 kPa (with K0 = 0.5 the mean stress is
    // about (1 + 2 K0)/3 of sigma_v), compare the paths sample by sample.
    let before = |r: &Cyclic| -> Vec<(f64, f64)> {
        r.rows
            .iter()
            .take_while(|row| row.3 * (1.0 + 2.0 * 0.5) / 3.0 > 25e3 * 1.2)
            .map(|row| (row.1, row.4))
            .collect()
    };
    let (a, b, c) = (before(&dm04), before(&sf_norm), before(&sf));
    let n = a.len().min(b.len()).min(c.len());
    assert!(n > 10, "{n} samples");
    let mut worst_norm: f64 = 0.0;
    let mut worst: f64 = 0.0;
    for k in 0..n {
        worst_norm = worst_norm.max((a[k].1 - b[k].1).abs());
        worst = worst.max((a[k].1 - c[k].1).abs());
    }
    println!(
        "before p_th: max |ru difference| normalised Sf {worst_norm:.2e}, default Sf (F = 1.01) {worst:.4}"
    );
    // With sf_normalise the factor is exactly 1 above p_th: the models are the same there.
    assert!(worst_norm < 1e-9);
    // As printed in the seed, F = 1 + f_l = 1.01 above p_th: 1 % stiffer hardening and
    // dilatancy, which moves ru by a few hundredths at most before p_th.
    assert!(worst < 0.05);
    // After liquefaction: the first cycle after ru >= 0.95.
    let after = |r: &Cyclic| -> f64 {
        let k = r.cycles_to_ru95.unwrap().ceil() as usize;
        r.strain_per_cycle.get(k).copied().unwrap_or(f64::INFINITY)
    };
    let (g_dm, g_sf) = (after(&dm04), after(&sf));
    println!(
        "strain per cycle after liquefaction: SANISAND {g_dm:.4}, SANISAND-Sf {} (driver cap |gamma| = 0.2)",
        if g_sf.is_finite() {
            format!("{g_sf:.4}")
        } else {
            "beyond the cap".into()
        }
    );
    assert!(g_sf > 5.0 * g_dm);
    assert!(sf.cycles_to_3pct.unwrap() <= dm04.cycles_to_3pct.unwrap_or(f64::INFINITY));
}

/// The seed's "Sendai sand" set (theory.md Table 5.1; λ_c = 0.279 kept as printed) with the
/// Sf constants x = 4, c_l = 100, p_th = 25 kPa. Its initial void ratio is not given by the
/// seed; `e0` is chosen by the caller.
fn sendai(sf: bool, e0: f64) -> Sanisand {
    let mut m = liquefiable(sf, false);
    let p = &mut m.params;
    p.c = 0.672;
    p.e_c_ref = 0.9;
    p.lambda_c = 0.279;
    p.m = 0.02;
    p.z_max = 11.0;
    p.c_z = 1500.0;
    p.void_ratio = e0;
    if let Some(s) = m.sf.as_mut() {
        s.x = 4.0;
        s.c_l = 100.0;
    }
    m
}

#[test]
fn cycles_to_liquefaction_table() {
    // The closing-note table: cycles to ru >= 0.95 and to 3 % single-amplitude shear strain,
    // undrained cyclic simple shear, sigma'_v0 = 100 kPa, K0 = 0.5. Sendai sand with
    // e0 = 0.70 (the seed gives no e0; with λ_c = 0.279 the critical state line is so steep
    // that e0 = 0.60 never liquefies in 40 cycles at CSR 0.2 and e0 = 0.80 flows in the first
    // quarter cycle). Liquefaction = the first of ru >= 0.95 or 3 % shear strain.
    for (name, make) in [
        (
            "liquefiable",
            Box::new(|sf| liquefiable(sf, false)) as Box<dyn Fn(bool) -> Sanisand>,
        ),
        ("sendai e0=0.70", Box::new(|sf| sendai(sf, 0.70))),
    ] {
        for sf in [false, true] {
            let mut last = f64::INFINITY;
            for csr in [0.10, 0.15, 0.20] {
                let r = cyclic(&make(sf), 100e3, 0.5, csr, 40.0, 2e-5, 0.1);
                println!(
                    "{name:<16} {:<12} CSR {csr:.2}: N(ru>=0.95) = {:?}, N(gamma>=3%) = {:?}",
                    if sf { "SANISAND-Sf" } else { "SANISAND" },
                    r.cycles_to_ru95,
                    r.cycles_to_3pct
                );
                let n = r
                    .cycles_to_ru95
                    .unwrap_or(f64::INFINITY)
                    .min(r.cycles_to_3pct.unwrap_or(f64::INFINITY));
                assert!(n.is_finite(), "no liquefaction within 40 cycles");
                assert!(n <= last, "more cycles at a higher CSR");
                last = n;
            }
        }
    }
}
