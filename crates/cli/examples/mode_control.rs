//! Measures the particle-to-particle mode in the V1 column (theory.md 3.3): surface velocity
//! against the analytic layer response over a whole record, and the checkerboard content of the
//! velocity and shear-stress fields, for a set of artificial-viscosity, velocity-diffusion and
//! stress-diffusion coefficients.
//!
//! Run: `cargo run --release --example mode_control -- <record.AT2> [alpha:delta_v[:delta_s] ...]`

use geosph_motion::{Accelerogram, Format, Motion, Processing, Units, process};
use geosph_sph::stabilisation::StabilisationParams;
use geosph_sph::verification::SiteColumn;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = std::path::PathBuf::from(args.next().ok_or("usage: mode_control <record.AT2>")?);
    let acc = Accelerogram::read(&path, Format::At2, Units::G)?;
    let record = process(&acc, &Processing::default())?;
    let duration = record.record_duration() + 2.0;
    let settings: Vec<(f64, f64, f64)> = {
        let mut given = Vec::new();
        for a in args {
            let f: Vec<&str> = a.split(':').collect();
            if f.len() < 2 || f.len() > 3 {
                return Err(format!("`{a}`: expected alpha:delta_v[:delta_s]").into());
            }
            let delta_s = f.get(2).map_or(Ok(0.0), |s| s.parse())?;
            given.push((f[0].parse()?, f[1].parse()?, delta_s));
        }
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
    for (alpha, delta_v, delta_s) in settings {
        let column = SiteColumn::v1(StabilisationParams {
            alpha,
            artificial_stress: 0.0,
            velocity_diffusion: delta_v,
            stress_diffusion: delta_s,
            ..StabilisationParams::default()
        });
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
