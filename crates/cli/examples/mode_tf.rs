//! Resonance peaks of the V1 column for a set of artificial-viscosity, velocity-diffusion and
//! stress-diffusion coefficients (theory.md 3.3): how much each costs the transfer function,
//! mode by mode.
//!
//! Run: `cargo run --release --example mode_tf -- [alpha:delta_v[:delta_s] ...]`; the Courant
//! number is `GEOSPH_CFL` (0.1 without it).

use geosph_motion::{Motion, Ricker};
use geosph_sph::verification::{SiteColumn, dft_amplitude, layer_transfer};

#[path = "common/coefficients.rs"]
mod coefficients;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    for a in std::env::args().skip(1) {
        let c = coefficients::parse(&a)?;
        let (alpha, delta_v, delta_s) = c;
        let column = SiteColumn {
            cfl: coefficients::cfl(),
            ..SiteColumn::v1(coefficients::stabilisation(c))
        };
        let ricker = Ricker::new(0.01, 8.0);
        let h = column.respond(Motion::Ricker(ricker), 10.0, 0.005)?;
        let freqs: Vec<f64> = (0..=3000).map(|k| 0.2 + k as f64 * 0.005).collect();
        let top = dft_amplitude(&h.surface, 0.005, &freqs);
        let outcrop: Vec<f64> = (0..h.surface.len())
            .map(|k| 2.0 * geosph_motion::VelocityHistory::velocity(&ricker, k as f64 * 0.005))
            .collect();
        let bottom = dft_amplitude(&outcrop, 0.005, &freqs);
        let alpha_z = column.impedance_ratio();
        print!(
            "alpha {alpha} delta_v {delta_v} delta_s {delta_s}: rms {:.4};",
            h.relative_rms_error()
        );
        for n in 0..6 {
            let fn_ = (2 * n + 1) as f64 * 100.0 / (4.0 * 20.0);
            let (mut best, mut bf) = (0.0, 0.0);
            for (k, &f) in freqs.iter().enumerate() {
                if (f - fn_).abs() < 0.4 && top[k] / bottom[k] > best {
                    best = top[k] / bottom[k];
                    bf = f;
                }
            }
            print!(
                " f{} {:.3} ({:.3}) |H| {:.3} ({:.3});",
                n + 1,
                bf,
                fn_,
                best,
                layer_transfer(fn_, 20.0, 100.0, alpha_z)
            );
        }
        println!();
    }
    Ok(())
}
