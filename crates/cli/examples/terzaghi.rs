//! Draws the Terzaghi consolidation figure of `docs/verification.md`: pore-pressure isochrones
//! of the SPH u–p solver against the series solution (theory.md V6).
//!
//! Run: `cargo run --release --example terzaghi -- docs/img/terzaghi.png`

use geosph_io::plot::{Figure, LineStyle, Panel, Series, render_png};
use geosph_sph::verification::{consolidation_column, terzaghi, terzaghi_excess};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "terzaghi.png".into());
    let tv = [0.02, 0.05, 0.1, 0.2, 0.5, 1.0];
    let column = consolidation_column();
    let result = terzaghi(&column, 20e3, &tv, 10.0)?;
    let mut isochrones = Panel {
        title: "Excess pore pressure isochrones (lines: SPH, grey: series)".into(),
        x_label: "u / u0".into(),
        y_label: "depth below the drained row / H'".into(),
        series: Vec::new(),
    };
    let mut degree = Panel {
        title: "Degree of consolidation".into(),
        x_label: "T_v".into(),
        y_label: "U".into(),
        series: Vec::new(),
    };
    let mut measured = Vec::new();
    for (t, u_num, u_series, iso) in &result.samples {
        println!("T_v = {t:.3}: U = {u_num:.4}, series {u_series:.4}");
        isochrones.series.push(Series::new(
            format!("T_v = {t:.2}"),
            iso.iter().map(|(z, um, _)| (*um, -z)).collect(),
        ));
        let fine: Vec<(f64, f64)> = (0..=100)
            .map(|k| {
                let z = k as f64 / 100.0;
                (terzaghi_excess(z, *t), -z)
            })
            .collect();
        isochrones.series.push(Series {
            label: String::new(),
            points: fine,
            style: LineStyle::Reference,
        });
        measured.push((*t, *u_num));
    }
    let series_u: Vec<(f64, f64)> = (1..=200)
        .map(|k| {
            let t = k as f64 * 0.0055;
            let n = 400;
            let mean: f64 = (0..n)
                .map(|m| terzaghi_excess((m as f64 + 0.5) / n as f64, t))
                .sum::<f64>()
                / n as f64;
            (t, 1.0 - mean)
        })
        .collect();
    degree.series.push(Series {
        label: "series".into(),
        points: series_u,
        style: LineStyle::Reference,
    });
    degree.series.push(Series::new("SPH", measured));
    let figure = Figure {
        title: format!(
            "Terzaghi consolidation: {} rows, c_v = {:.2} m²/s, u0 = {:.1} kPa",
            column.height_cells,
            result.cv,
            result.u0 / 1e3
        ),
        panels: vec![isochrones, degree],
        columns: 2,
        size: (1400, 650),
    };
    render_png(&figure, std::path::Path::new(&out))?;
    println!("wrote {out}");
    Ok(())
}
