//! The paper's cases at CI resolution (issue 7): the `*_ci.toml` twins in `cases/` run end to
//! end through `geosph run` with the real records, and the outcomes are checked against physics,
//! not against exact numbers:
//!
//! - elastic slope under Loma Prieta: the shear wave reaches the crest point A after the toe-side
//!   point B by the travel time through the 10 m slope body, and the crest moves more;
//! - liquefaction slope under San Fernando: r_u rises above 0.9 in the sand, the toe moves toward
//!   the free side, and further with SANISAND-Sf than with the original SANISAND;
//! - the site-column template: a finite surface motion and pore pressure up to liquefaction.
//!
//! The records are not part of the project: the tests read them from `GEOSPH_MOTION_PATH`, or
//! from the shared folder beside this checkout, and are skipped (with a message) otherwise.

mod common;

use common::{command, shipped, stderr};
use geosph_testdata::records_path;
use std::path::{Path, PathBuf};

/// Runs `geosph run CASE -o OUT -q` and returns the output folder.
fn run(case_file: &Path, tag: &str, records: &str) -> PathBuf {
    let out = std::env::temp_dir().join(format!("geosph-paper-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = command()
        .arg("run")
        .arg(case_file)
        .arg("-o")
        .arg(&out)
        .arg("-q")
        .env("GEOSPH_MOTION_PATH", records)
        .output()
        .expect("cannot start geosph");
    assert!(
        o.status.success(),
        "geosph run {} failed: {}",
        case_file.display(),
        stderr(&o)
    );
    out
}

/// Column `col` of a probe CSV, with its time column.
fn probe(out: &Path, name: &str, col: &str) -> (Vec<f64>, Vec<f64>) {
    let text = std::fs::read_to_string(out.join("probes").join(format!("{name}.csv"))).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = header.iter().position(|h| *h == col).unwrap();
    let (mut t, mut v) = (Vec::new(), Vec::new());
    for l in lines {
        let f: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        t.push(f[0]);
        v.push(f[k]);
    }
    (t, v)
}

fn engineering(out: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["status"], "completed");
    v["engineering"].clone()
}

#[test]
fn elastic_slope_waves_reach_the_crest_after_the_toe_by_the_slope_travel_time() {
    let Some(records) = records_path() else {
        return;
    };
    let out = run(
        &shipped("elastic_slope_loma_prieta_ci.toml"),
        "elastic",
        &records,
    );
    let (t, va) = probe(&out, "A", "vx");
    let (_, vb) = probe(&out, "B", "vx");
    let n = va.len().min(vb.len());
    let dt = t[1] - t[0];
    // Lag of the best cross-correlation of the horizontal velocity at A against B.
    let mut best = (f64::NEG_INFINITY, 0isize);
    for lag in -100isize..=100 {
        let mut s = 0.0;
        for i in 0..n as isize {
            let j = i + lag;
            if j >= 0 && (j as usize) < n {
                s += vb[i as usize] * va[j as usize];
            }
        }
        if s > best.0 {
            best = (s, lag);
        }
    }
    let lag = best.1 as f64 * dt;
    let peak = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let (pa, pb) = (peak(&va[..n]), peak(&vb[..n]));
    println!("A lags B by {lag:.3} s; peak vx A {pa:.3} m/s, B {pb:.3} m/s");
    // The wave climbs 10 m of slope body (Vs = 90.7 m/s) between the foundation level of B and
    // the crest level of A: 0.110 s in 1D. Measured 0.102 s. The paths are two-dimensional
    // (the crest point is 22 m from the face), so the band is ±45 % of the 1D time.
    assert!((0.06..0.16).contains(&lag), "lag {lag} s");
    // The soft slope body amplifies: the crest moves more than the foundation surface.
    assert!(pa > pb, "peak at A {pa} not above B {pb}");
    assert!(pb > 0.05, "B hardly moved: {pb} m/s");
}

#[test]
fn liquefaction_slope_liquefies_and_spreads_further_with_the_semifluidised_model() {
    let Some(records) = records_path() else {
        return;
    };
    let sf_out = run(&shipped("liquefaction_slope_ci.toml"), "sf", &records);
    let sf = engineering(&sf_out);
    let dm = engineering(&run(
        &shipped("liquefaction_slope_sanisand_ci.toml"),
        "dm04",
        &records,
    ));
    println!("SANISAND-Sf: {sf}\nSANISAND: {dm}");
    // r_u above 0.9 in a tenth of the sand within the 8 s of shaking (the paper: from about 4 s
    // at full resolution; this coarse twin measured 3.2 s).
    let onset = sf["first_ru_09_tenth"]
        .as_f64()
        .expect("no liquefaction onset");
    assert!(onset < 8.0);
    assert!(dm["first_ru_09_any"].as_f64().is_some());
    // The toe moves toward the free side (+x), further with SANISAND-Sf.
    let toe_sf = sf["final_toe_displacement"].as_f64().unwrap();
    let toe_dm = dm["final_toe_displacement"].as_f64().unwrap();
    assert!(toe_sf > 0.0, "toe moved upslope: {toe_sf}");
    assert!(
        toe_sf > toe_dm,
        "SANISAND-Sf {toe_sf} m not beyond SANISAND {toe_dm} m"
    );
    // The free-field side holds the liquefied sand like the level ground it stands for (issue
    // 14): the top of the sand next to the left side (x = 1.25 m) and under the plateau 50 m
    // inside (both level ground of the same layering, over 50 m from the slope) build the same
    // excess pore pressure. With the water's stiffness in the side's normal dashpot the side
    // squeezed the layer: 253 kPa (r_u 1.16) at the side against 194 kPa inside, +30 %; with the
    // skeleton's, 198 against 194 kPa, +2 % (theory.md 6.3, decision 46). The bound of 10 % is
    // about three times the plateau's own spread: the largest excess pressure of the top sand
    // row between 20 and 60 m in, in the snapshots, spans 238 to 254 kPa, within 3.3 % of its mean.
    let peak = |name: &str| {
        let (_, p) = probe(&sf_out, name, "excess_pore_pressure");
        p.into_iter().fold(0.0_f64, f64::max)
    };
    let (edge, plateau) = (peak("sand_left_edge"), peak("sand_plateau"));
    println!("largest excess pore pressure: side {edge:.0} Pa, plateau {plateau:.0} Pa");
    assert!(
        (edge - plateau).abs() < 0.1 * plateau,
        "side {edge:.0} Pa against plateau {plateau:.0} Pa"
    );
}

#[test]
fn site_column_template_shakes_and_builds_pore_pressure() {
    let Some(records) = records_path() else {
        return;
    };
    let out = run(&shipped("site_column_ci.toml"), "site", &records);
    let e = engineering(&out);
    println!("site column: {e}");
    let (_, ax) = probe(&out, "surface", "ax");
    let pga = ax.iter().fold(0.0f64, |m, a| m.max(a.abs())) / 9.81;
    println!("surface PGA {pga:.3} g");
    // The outcrop record has PGA 0.36 g; the soft saturated column transmits a finite, non-zero
    // surface motion (neither a dead column nor an instability).
    assert!(pga > 0.05 && pga < 3.0, "surface PGA {pga} g");
    // The loose-to-critical Sendai-set sand builds excess pore pressure up to liquefaction
    // (measured: r_u 0.98, first above 0.9 at 4.7 s of shaking).
    let ru = e["max_ru"].as_f64().unwrap();
    assert!(ru > 0.9, "max r_u {ru}");
}
