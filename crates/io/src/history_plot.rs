//! Time-history figures of a finished (or running) analysis, drawn from the CSV files in its
//! output folder (`geosph plot OUTDIR`, also called at the end of `geosph run`):
//!
//! - `plots/probes_velocity.png`, `plots/probes_displacement.png`: horizontal and vertical
//!   velocity and displacement at every probe;
//! - `plots/probes_ru.png`: r_u at the probes that see saturated soil;
//! - `plots/results.png`: toe lateral displacement, crest settlement, the largest r_u and the
//!   liquefied fraction of the sand (from `results.csv`, see `crate::engineering`).

use crate::plot::{Figure, Panel, PlotError, Series, render_png};
use std::path::{Path, PathBuf};

/// A CSV table: header and rows of numbers (unparseable cells are NaN).
struct Table {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Table {
    fn read(path: &Path) -> Result<Table, PlotError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| PlotError(format!("cannot read {}: {e}", path.display())))?;
        let mut lines = text.lines();
        let header = lines
            .next()
            .ok_or_else(|| PlotError(format!("{} is empty", path.display())))?
            .split(',')
            .map(|s| s.trim().to_string())
            .collect();
        let rows = lines
            .filter(|l| !l.trim().is_empty())
            .map(|l| {
                l.split(',')
                    .map(|c| c.trim().parse().unwrap_or(f64::NAN))
                    .collect()
            })
            .collect();
        Ok(Table { header, rows })
    }

    fn series(&self, x: &str, y: &str, scale: f64) -> Vec<(f64, f64)> {
        let (Some(i), Some(j)) = (
            self.header.iter().position(|h| h == x),
            self.header.iter().position(|h| h == y),
        ) else {
            return Vec::new();
        };
        self.rows
            .iter()
            .filter(|r| r.len() > i.max(j))
            .map(|r| (r[i], r[j] * scale))
            .collect()
    }
}

/// Draws the history figures of the output folder `dir` into `dir/plots`; returns the files
/// written (none when there is nothing to draw).
pub fn plot_histories(dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let pdir = dir.join("plots");
    let mut written = Vec::new();
    let mut probes: Vec<(String, Table)> = Vec::new();
    if let Ok(entries) = std::fs::read_dir(dir.join("probes")) {
        let mut paths: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "csv"))
            .collect();
        paths.sort();
        for p in paths {
            let name = p
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            probes.push((name, Table::read(&p)?));
        }
    }
    let results = dir.join("results.csv");
    let results = if results.is_file() {
        Some(Table::read(&results)?)
    } else {
        None
    };
    if probes.is_empty() && results.is_none() {
        return Ok(written);
    }
    std::fs::create_dir_all(&pdir)
        .map_err(|e| PlotError(format!("cannot create {}: {e}", pdir.display())))?;
    let figure = |title: &str, panels: Vec<Panel>| Figure {
        title: title.to_string(),
        columns: if panels.len() > 1 { 2 } else { 1 },
        size: (1400, 380 * panels.len().div_ceil(2).max(1) as u32 + 60),
        panels,
    };
    let mut draw = |name: &str, fig: Figure| -> Result<(), PlotError> {
        let path = pdir.join(name);
        render_png(&fig, &path)?;
        written.push(path);
        Ok(())
    };
    if !probes.is_empty() {
        let panel = |name: &str, t: &Table, a: &str, b: &str, unit: &str| Panel {
            title: format!("probe {name}"),
            x_label: "time since the start of shaking (s)".into(),
            y_label: unit.into(),
            series: vec![
                Series::new(a, t.series("time", a, 1.0)),
                Series::new(b, t.series("time", b, 1.0)),
            ],
        };
        draw(
            "probes_velocity.png",
            figure(
                "Velocity at the probes",
                probes
                    .iter()
                    .map(|(n, t)| panel(n, t, "vx", "vy", "m/s"))
                    .collect(),
            ),
        )?;
        draw(
            "probes_displacement.png",
            figure(
                "Displacement at the probes",
                probes
                    .iter()
                    .map(|(n, t)| panel(n, t, "ux", "uy", "m"))
                    .collect(),
            ),
        )?;
        let wet: Vec<Panel> = probes
            .iter()
            .filter(|(_, t)| {
                t.series("time", "ru", 1.0)
                    .iter()
                    .any(|p| p.1 != 0.0 && p.1.is_finite())
            })
            .map(|(n, t)| Panel {
                title: format!("probe {n}"),
                x_label: "time since the start of shaking (s)".into(),
                y_label: "r_u (-)".into(),
                series: vec![Series::new("r_u", t.series("time", "ru", 1.0))],
            })
            .collect();
        if !wet.is_empty() {
            draw(
                "probes_ru.png",
                figure("Excess pore pressure ratio at the probes", wet),
            )?;
        }
    }
    if let Some(r) = results {
        let mut panels = Vec::new();
        let toe = r.series("time", "toe_ux", 1.0);
        if toe.iter().any(|p| p.1.is_finite()) {
            panels.push(Panel {
                title: "slope toe: lateral displacement".into(),
                x_label: "time since the start of shaking (s)".into(),
                y_label: "u_x (m)".into(),
                series: vec![Series::new("", toe)],
            });
        }
        let crest = r.series("time", "crest_uy", -1.0);
        if crest.iter().any(|p| p.1.is_finite()) {
            panels.push(Panel {
                title: "crest: settlement".into(),
                x_label: "time since the start of shaking (s)".into(),
                y_label: "settlement (m)".into(),
                series: vec![Series::new("", crest)],
            });
        }
        let ru = r.series("time", "ru_max", 1.0);
        if ru.iter().any(|p| p.1.is_finite()) {
            panels.push(Panel {
                title: "saturated soil: largest r_u".into(),
                x_label: "time since the start of shaking (s)".into(),
                y_label: "r_u (-)".into(),
                series: vec![Series::new("", ru)],
            });
            panels.push(Panel {
                title: "saturated soil: fraction with r_u >= 0.9".into(),
                x_label: "time since the start of shaking (s)".into(),
                y_label: "fraction (-)".into(),
                series: vec![Series::new(
                    "",
                    r.series("time", "ru_liquefied_fraction", 1.0),
                )],
            });
        }
        if !panels.is_empty() {
            draw("results.png", figure("Engineering results", panels))?;
        }
    }
    Ok(written)
}
