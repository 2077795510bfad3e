//! Draws the absorption figure of `docs/verification.md` (theory.md V2): energy in a column
//! while a Ricker pulse goes up, reflects at the surface and goes down, on a compliant base
//! and on a rigid one.
//!
//! Run: `cargo run --release --example absorption -- docs/img/absorption.png`

use geosph_io::plot::{Figure, Panel, Series, render_png};
use geosph_motion::Component;
use geosph_sph::verification::pulse_energy;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "absorption.png".into());
    let mut panels = Vec::new();
    for (name, component) in [
        ("S pulse", Component::Horizontal),
        ("P pulse", Component::Vertical),
    ] {
        let mut series = Vec::new();
        for (label, compliant) in [("compliant base", true), ("rigid base", false)] {
            let e = pulse_energy(80, compliant, component, 1.5)?;
            let peak = e.iter().map(|p| p.1).fold(0.0, f64::max);
            let points: Vec<(f64, f64)> =
                e.iter().step_by(10).map(|(t, v)| (*t, v / peak)).collect();
            series.push(Series::new(label, points));
        }
        panels.push(Panel {
            title: format!("{name}: energy in the column / its peak"),
            x_label: "time (s)".into(),
            y_label: "E / E_peak".into(),
            series,
        });
    }
    let figure = Figure {
        title: "Absorption by the compliant base (theory.md V2): 20 m column, Vs = 100 m/s, 5 Hz Ricker".into(),
        panels,
        columns: 2,
        size: (1400, 600),
    };
    render_png(&figure, std::path::Path::new(&out))?;
    println!("wrote {out}");
    Ok(())
}
