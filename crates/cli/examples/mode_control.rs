//! Measures the particle-to-particle mode in the V1 column (theory.md 3.3): surface velocity
//! against the analytic layer response over a whole record, and the checkerboard content of the
//! velocity and shear-stress fields, for a set of artificial-viscosity, velocity-diffusion and
//! stress-diffusion coefficients.
//!
//! Run: `cargo run --release --example mode_control -- <record.AT2> [alpha:delta_v[:delta_s] ...]`;
//! the Courant number is `GEOSPH_CFL` (0.1 without it).

use geosph_motion::{Accelerogram, Format, Motion, Processing, Units, process};
use geosph_sph::verification::SiteColumn;

#[path = "common/coefficients.rs"]
mod coefficients;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = std::path::PathBuf::from(args.next().ok_or("usage: mode_control <record.AT2>")?);
    let acc = Accelerogram::read(&path, Format::At2, Units::G)?;
    let record = process(&acc, &Processing::default())?;
    let duration = record.record_duration() + 2.0;
    let settings: Vec<coefficients::Coefficients> = {
        let given = args
            .map(|a| coefficients::parse(&a))
            .collect::<Result<Vec<_>, _>>()?;
        if given.is_empty() {
            vec![
                (0.1, 0.0, 0.0),
                (0.02, 0.0, 0.0),
                (0.02, 0.1, 0.0),
                (0.02, 0.1, 0.1),
                (0.1, 0.1, 0.1),
            ]
        } else {
            given
        }
    };
    for c in settings {
        let (alpha, delta_v, delta_s) = c;
        let column = SiteColumn {
            cfl: coefficients::cfl(),
            ..SiteColumn::v1(coefficients::stabilisation(c))
        };
        let t = std::time::Instant::now();
        let h = column.respond(Motion::Record(record.clone()), duration, 0.005)?;
        let peak = h.analytic.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let peak_sph = h.surface.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        println!(
            "alpha {alpha:.3} delta_v {delta_v:.3} delta_s {delta_s:.3}: rms error {:.4}, peak {:.4} / {:.4} m/s, checkerboard v {:.3e}, tau {:.3e} ({:.0} s)",
            h.relative_rms_error(),
            peak_sph,
            peak,
            h.velocity_checkerboard.content(),
            h.shear_stress_checkerboard.content(),
            t.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
