//! Draws the transfer-function figure of `docs/verification.md`: surface-to-outcrop |H(f)| of
//! an elastic column on an elastic half-space, SPH against theory.md eq. 69 (V1).
//!
//! Run: `cargo run --release --example transfer_function -- docs/img/transfer_function.png`

use geosph_io::plot::{Figure, LineStyle, Panel, Series, render_png};
use geosph_sph::verification::site_response;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "transfer_function.png".into());
    let freqs: Vec<f64> = (0..=1960).map(|k| 0.2 + k as f64 * 0.005).collect();
    let tf = site_response(80, 0.25, 100.0, 1800.0, 400.0, 2200.0, 8.0, 10.0, &freqs)?;
    let panel = Panel {
        title: "H = 20 m, Vs = 100 m/s on Vr = 400 m/s (alpha_z = 0.205), dx = 0.25 m".into(),
        x_label: "frequency (Hz)".into(),
        y_label: "|surface / outcrop|".into(),
        series: vec![
            Series {
                label: "analytic (eq. 69)".into(),
                points: tf
                    .freqs
                    .iter()
                    .copied()
                    .zip(tf.analytic.iter().copied())
                    .collect(),
                style: LineStyle::Reference,
            },
            Series::new(
                "SPH, compliant base",
                tf.freqs
                    .iter()
                    .copied()
                    .zip(tf.measured.iter().copied())
                    .collect(),
            ),
        ],
    };
    let figure = Figure {
        title: "1D site response: transfer function (theory.md V1)".into(),
        panels: vec![panel],
        columns: 1,
        size: (1200, 700),
    };
    render_png(&figure, std::path::Path::new(&out))?;
    println!("wrote {out}");
    Ok(())
}
