//! Measures the particle-to-particle mode in the V1 column (theory.md 3.3): surface velocity
//! against the analytic layer response over a whole record, and the checkerboard content of the
//! velocity and shear-stress fields, for a set of artificial-viscosity and velocity-diffusion
//! coefficients.
//!
//! Run: `cargo run --release --example mode_control -- <record.AT2> [alpha:delta_v ...]`

use geosph_motion::{Accelerogram, Format, Motion, Processing, Units, process};
use geosph_sph::stabilisation::StabilisationParams;
use geosph_sph::verification::SiteColumn;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = std::path::PathBuf::from(args.next().ok_or("usage: mode_control <record.AT2>")?);
    let acc = Accelerogram::read(&path, Format::At2, Units::G)?;
    let record = process(&acc, &Processing::default())?;
    let duration = record.record_duration() + 2.0;
    let settings: Vec<(f64, f64)> = {
        let given: Vec<(f64, f64)> = args
            .map(|a| {
                let (x, y) = a.split_once(':').expect("alpha:delta_v");
                (x.parse().unwrap(), y.parse().unwrap())
            })
            .collect();
        if given.is_empty() {
            vec![
                (0.1, 0.0),
                (0.02, 0.0),
                (0.02, 0.1),
                (0.02, 0.3),
                (0.0, 0.3),
            ]
        } else {
            given
        }
    };
    for (alpha, delta_v) in settings {
        let column = SiteColumn::v1(StabilisationParams {
            alpha,
            artificial_stress: 0.0,
            velocity_diffusion: delta_v,
            ..StabilisationParams::default()
        });
        let t = std::time::Instant::now();
        let h = column.respond(Motion::Record(record.clone()), duration, 0.005)?;
        let peak = h.analytic.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let peak_sph = h.surface.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        println!(
            "alpha {alpha:.3} delta_v {delta_v:.3}: rms error {:.4}, peak {:.4} / {:.4} m/s, checkerboard v {:.3e}, tau {:.3e} ({:.0} s)",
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
