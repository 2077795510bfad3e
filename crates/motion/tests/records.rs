//! Every real record of `shared/motions` is read with the NPTS of its header and the PGA of the
//! README's table (issue 5, AT2 verification).

mod common;

use geosph_motion::metrics::response_spectrum;
use geosph_motion::{Accelerogram, Format, Processing, STANDARD_GRAVITY, Units, process};

/// `x` rounded to `d` significant digits.
fn sig(x: f64, d: i32) -> f64 {
    let e = x.abs().log10().floor() as i32;
    let f = 10f64.powi(d - 1 - e);
    (x * f).round() / f
}

#[test]
fn every_record_has_the_npts_and_pga_of_the_readme() {
    let Some(records) = common::records() else {
        return;
    };
    for (e, path) in records {
        let raw = geosph_motion::read::read_series(&path, Format::At2).unwrap();
        assert_eq!(raw.values.len(), e.npts, "{}", e.file);
        assert!((raw.dt - e.dt).abs() < 1e-12, "{}: dt {}", e.file, raw.dt);
        let acc = Accelerogram::from_raw(raw, Units::G);
        let p = geosph_motion::metrics::peak(&acc.acceleration, acc.dt);
        let pga_g = p.value / STANDARD_GRAVITY;
        println!(
            "{:<28} NPTS {:>6} dt {:.3} s  PGA {:.5} g = {:.4} m/s2 at {:.3} s (README {} g at {} s)",
            e.file, e.npts, acc.dt, pga_g, p.value, p.time, e.pga_g, e.t_peak
        );
        // The README prints 4 decimals: 4 significant digits, 3 for YBI090's 0.0682 g.
        let decimals = if e.pga_g < 0.1 { 3 } else { 4 };
        assert_eq!(sig(pga_g, decimals), e.pga_g, "{}: PGA {pga_g} g", e.file);
        assert!(
            (p.time - e.t_peak).abs() <= 0.5 * e.dt + 0.005,
            "{}: t {}",
            e.file,
            p.time
        );
    }
}

#[test]
fn default_processing_keeps_every_pga_within_one_percent() {
    let Some(records) = common::records() else {
        return;
    };
    for (e, path) in records {
        let acc = Accelerogram::read(&path, Format::At2, Units::G).unwrap();
        let raw_pga = geosph_motion::metrics::peak(&acc.acceleration, acc.dt).value;
        let r = process(&acc, &Processing::default()).unwrap();
        let m = r.metrics();
        let change = m.pga.value / raw_pga - 1.0;
        let v_end = r.velocities()[r.record_points() - 1];
        println!(
            "{:<28} PGA change {:+.4} %, PGV {:.4} m/s, PGD {:.4} m, residual displacement {:+.4} m",
            e.file,
            100.0 * change,
            m.pgv.value,
            m.pgd.value,
            r.displacement().last().unwrap()
        );
        assert!(change.abs() < 0.01, "{}: PGA changed by {change}", e.file);
        assert_eq!(v_end, 0.0, "{}: the base must end at rest", e.file);
        assert_eq!(r.velocities()[0], 0.0);
        assert_eq!(*r.velocities().last().unwrap(), 0.0);
    }
}

#[test]
fn the_spectrum_at_very_short_period_is_the_pga() {
    let Some(records) = common::records() else {
        return;
    };
    for (e, path) in records {
        let acc = Accelerogram::read(&path, Format::At2, Units::G).unwrap();
        let pga = geosph_motion::metrics::peak(&acc.acceleration, acc.dt).value;
        let s = response_spectrum(&acc.acceleration, acc.dt, 0.05, &[0.001]);
        let ratio = s[0].psa / pga;
        println!("{:<28} Sa(0.001 s) / PGA = {ratio:.6}", e.file);
        assert!((ratio - 1.0).abs() < 0.01, "{}: {ratio}", e.file);
    }
}
