//! Pictures of the deformed model: every real particle drawn as a square of its spacing at its
//! current position, coloured by a scalar field, with a colour bar. Drawn by geosph itself
//! (plotters, bitmap backend, embedded font), so a run's figures need no post-processor.
//!
//! The fields an engineer reads after shaking: displacement magnitude, the accumulated
//! deviatoric strain `ε_q = √(2/3 e:e)` of the total strain since the start of shaking (plastic
//! strain is not stored; the elastic part is of order q / 3G, a few hundredths of a per cent in
//! sand and up to about half a per cent in soft clay), and the excess pore pressure ratio `r_u`.

use crate::output::excess_ratio;
use crate::plot::{FONT_FAMILY, PlotError};
use geosph_sph::Model;
use plotters::prelude::*;
use std::path::Path;

/// A scalar field of the particles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlotField {
    /// |u|, m.
    Displacement,
    /// Accumulated deviatoric strain ε_q, %.
    DeviatoricStrain,
    /// r_u (saturated particles; others grey).
    ExcessRatio,
}

impl PlotField {
    /// File-name tag.
    pub fn tag(self) -> &'static str {
        match self {
            PlotField::Displacement => "displacement",
            PlotField::DeviatoricStrain => "deviatoric_strain",
            PlotField::ExcessRatio => "ru",
        }
    }

    /// Colour-bar label.
    pub fn label(self) -> &'static str {
        match self {
            PlotField::Displacement => "|u| (m)",
            PlotField::DeviatoricStrain => "deviatoric strain (%)",
            PlotField::ExcessRatio => "r_u (-)",
        }
    }

    /// Value at particle `i` (`None` where the field does not apply).
    fn value(self, model: &Model, i: usize) -> Option<f64> {
        let p = &model.particles;
        match self {
            PlotField::Displacement => Some(p.displacement[i].norm()),
            PlotField::DeviatoricStrain => {
                let e = p.strain[i].dev();
                Some(100.0 * (2.0 / 3.0 * e.ddot(e)).sqrt())
            }
            PlotField::ExcessRatio => excess_ratio(p, i),
        }
    }

    /// Colour range for the values `v`: r_u on [0, 1]; the others from zero to their 98th
    /// percentile, so a few outliers do not wash the picture out.
    fn range(self, v: &[f64]) -> (f64, f64) {
        if self == PlotField::ExcessRatio {
            return (0.0, 1.0);
        }
        let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
        if s.is_empty() {
            return (0.0, 1.0);
        }
        s.sort_by(f64::total_cmp);
        let hi = s[((s.len() - 1) as f64 * 0.98) as usize];
        (0.0, if hi > 0.0 { hi } else { 1.0 })
    }
}

/// A perceptually ordered colour map (dark blue → teal → yellow) at `t ∈ [0, 1]`.
fn colour(t: f64) -> RGBColor {
    const STOPS: [(f64, (f64, f64, f64)); 5] = [
        (0.0, (68.0, 1.0, 84.0)),
        (0.25, (59.0, 82.0, 139.0)),
        (0.5, (33.0, 145.0, 140.0)),
        (0.75, (94.0, 201.0, 98.0)),
        (1.0, (253.0, 231.0, 37.0)),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let k = STOPS.iter().position(|s| s.0 >= t).unwrap_or(4).max(1);
    let (a, b) = (STOPS[k - 1], STOPS[k]);
    let f = (t - a.0) / (b.0 - a.0);
    let mix = |x: f64, y: f64| (x + f * (y - x)).round() as u8;
    RGBColor(mix(a.1.0, b.1.0), mix(a.1.1, b.1.1), mix(a.1.2, b.1.2))
}

fn err<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError(format!("{e:?}"))
}

/// Draws the real particles of `model` coloured by `field` into a PNG at `path`.
pub fn plot_field(
    model: &Model,
    field: PlotField,
    title: &str,
    path: &Path,
) -> Result<(), PlotError> {
    let p = &model.particles;
    let n = p.n_real;
    if n == 0 {
        return Err(PlotError("no particles to draw".into()));
    }
    let values: Vec<Option<f64>> = (0..n).map(|i| field.value(model, i)).collect();
    let finite: Vec<f64> = values.iter().flatten().copied().collect();
    let (lo, hi) = field.range(&finite);
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for x in &p.position[..n] {
        x0 = x0.min(x.x);
        x1 = x1.max(x.x);
        y0 = y0.min(x.y);
        y1 = y1.max(x.y);
    }
    let dx = model.spacing();
    let (x0, x1, y0, y1) = (x0 - dx, x1 + dx, y0 - dx, y1 + dx);
    // Width fixed, height from the aspect ratio of the model (at least 240 px of plot).
    let width = 1600u32;
    let plot_w = (width - 190) as f64;
    let plot_h = (plot_w * (y1 - y0) / (x1 - x0)).clamp(240.0, 1400.0);
    let height = plot_h as u32 + 130;
    crate::plot::register_embedded_font()?;
    let mut buf = vec![255u8; (width * height * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (main, bar) = root.split_horizontally(width - 110);
        let mut chart = ChartBuilder::on(&main)
            .caption(title, (FONT_FAMILY, 24))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .label_style((FONT_FAMILY, 16))
            .draw()
            .map_err(err)?;
        let half = 0.5 * dx;
        chart
            .draw_series((0..n).map(|i| {
                let c = match values[i] {
                    Some(v) => colour((v - lo) / (hi - lo)),
                    None => RGBColor(200, 200, 200),
                };
                let x = p.position[i];
                Rectangle::new(
                    [(x.x - half, x.y - half), (x.x + half, x.y + half)],
                    c.filled(),
                )
            }))
            .map_err(err)?;
        // Colour bar.
        let bar = bar.margin(50, 50, 10, 40);
        let mut cb = ChartBuilder::on(&bar)
            .y_label_area_size(0)
            .right_y_label_area_size(50)
            .build_cartesian_2d(0.0..1.0, lo..hi)
            .map_err(err)?;
        cb.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(field.label())
            .label_style((FONT_FAMILY, 14))
            .draw()
            .map_err(err)?;
        let steps = 100;
        cb.draw_series((0..steps).map(|k| {
            let a = lo + (hi - lo) * k as f64 / steps as f64;
            let b = lo + (hi - lo) * (k + 1) as f64 / steps as f64;
            Rectangle::new(
                [(0.0, a), (1.0, b)],
                colour((k as f64 + 0.5) / steps as f64).filled(),
            )
        }))
        .map_err(err)?;
        root.present().map_err(err)?;
    }
    crate::plot::write_rgb_png(&buf, width, height, path)
}

/// Draws the three fields of the current state into `dir/plots/<tag>_<label>.png`; returns
/// the files written.
pub fn plot_state(
    model: &Model,
    dir: &Path,
    label: &str,
    title: &str,
) -> Result<Vec<std::path::PathBuf>, PlotError> {
    let pdir = dir.join("plots");
    std::fs::create_dir_all(&pdir)
        .map_err(|e| PlotError(format!("cannot create {}: {e}", pdir.display())))?;
    let saturated = model.particles.hydraulic[..model.particles.n_real]
        .contains(&geosph_sph::particles::Hydraulic::Saturated);
    let mut written = Vec::new();
    for field in [
        PlotField::Displacement,
        PlotField::DeviatoricStrain,
        PlotField::ExcessRatio,
    ] {
        if field == PlotField::ExcessRatio && !saturated {
            continue;
        }
        let path = pdir.join(format!("{}_{label}.png", field.tag()));
        plot_field(model, field, &format!("{title}: {}", field.label()), &path)?;
        written.push(path);
    }
    Ok(written)
}

/// Draws [`plot_state`] at chosen times of shaking (seconds from the start of the first dynamic
/// stage).
pub struct FieldPlotter {
    times: Vec<f64>,
    next: usize,
    dir: std::path::PathBuf,
    name: String,
}

impl FieldPlotter {
    /// Plots into `dir/plots` at each of `times` (sorted here).
    pub fn new(dir: &Path, name: &str, mut times: Vec<f64>) -> Self {
        times.sort_by(f64::total_cmp);
        FieldPlotter {
            times,
            next: 0,
            dir: dir.to_path_buf(),
            name: name.to_string(),
        }
    }
}

impl geosph_sph::observer::Observer for FieldPlotter {
    fn save_state(
        &mut self,
        e: &mut geosph_core::persist::Encoder,
    ) -> Result<(), geosph_sph::observer::ObserverError> {
        e.put(&self.next);
        Ok(())
    }

    fn restore_state(
        &mut self,
        d: &mut geosph_core::persist::Decoder<'_>,
    ) -> Result<(), geosph_sph::observer::ObserverError> {
        self.next = d.get()?;
        Ok(())
    }

    fn observe(
        &mut self,
        view: &geosph_sph::observer::StepView<'_>,
    ) -> Result<(), geosph_sph::observer::ObserverError> {
        if !view.stage.kind.is_dynamic() || self.next >= self.times.len() {
            return Ok(());
        }
        let Some(t) = view.shaking_time else {
            return Ok(());
        };
        if t >= self.times[self.next] - 0.5 * view.dt {
            let label = format!("t{:07.2}s", self.times[self.next]);
            let title = format!("{} at t = {:.2} s of shaking", self.name, t);
            plot_state(view.model, &self.dir, &label, &title).map_err(|e| e.to_string())?;
            while self.next < self.times.len() && self.times[self.next] <= t + 0.5 * view.dt {
                self.next += 1;
            }
        }
        Ok(())
    }
}
