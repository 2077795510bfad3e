//! The engineering numbers of a shaking analysis, tracked while it runs and written to
//! `results.csv` and `summary.json`:
//!
//! - **toe**: lateral displacement of the material point nearest to the probe named `toe` at
//!   the start of shaking (followed as a particle, so it survives large run-out, unlike an
//!   Eulerian probe), its largest magnitude and final value;
//! - **crest**: settlement (downward displacement) of the material point nearest to the probe
//!   named `crest`, its largest value;
//! - **liquefaction**: over the saturated particles, the largest excess pore pressure ratio
//!   `r_u = Δp_w / σ'_v0` and the fraction with `r_u ≥ 0.9`; the first time any saturated
//!   particle reaches `r_u ≥ 0.9`, and the first time a tenth of them have (the onset used to
//!   compare with the paper's "about 4 s").
//!
//! Times are measured from the start of the first dynamic stage (the start of shaking).

use crate::output::{RU_FLOOR, excess_ratio};
use geosph_core::Vec2;
use geosph_core::persist::{Decoder, Encoder};
use geosph_sph::Model;
use geosph_sph::observer::{Observer, ObserverError, StepView};
use geosph_sph::stage::Stage;
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};

/// `r_u` above which a saturated particle counts as liquefied.
pub const RU_LIQUEFIED: f64 = 0.9;
/// Fraction of liquefied saturated particles that marks the onset of liquefaction.
pub const ONSET_FRACTION: f64 = 0.1;

/// The engineering numbers of a run (all `None` when the quantity does not apply).
#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct EngineeringSummary {
    /// Largest |lateral displacement| of the toe point, m.
    pub max_toe_displacement: Option<f64>,
    /// Lateral displacement of the toe point at the end (signed, +x), m.
    pub final_toe_displacement: Option<f64>,
    /// Largest settlement (downward displacement) of the crest point, m.
    pub max_crest_settlement: Option<f64>,
    /// First time (from the start of shaking) a saturated particle reached r_u ≥ 0.9, s (r_u
    /// here and below only where σ'_v0 ≥ `ru_floor`).
    pub first_ru_09_any: Option<f64>,
    /// First time a tenth of the saturated particles had r_u ≥ 0.9, s.
    pub first_ru_09_tenth: Option<f64>,
    /// Largest r_u over the saturated particles and the run (–).
    pub max_ru: Option<f64>,
    /// The σ'_v0 below which a particle's r_u is not reported nor counted here, Pa.
    pub ru_floor: RuFloor,
}

/// Written as [`RU_FLOOR`], Pa, so that `summary.json` says where r_u was left out.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RuFloor;

impl Serialize for RuFloor {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_f64(RU_FLOOR)
    }
}

/// The observer that tracks them.
pub struct EngineeringTracker {
    toe: Option<Vec2>,
    crest: Option<Vec2>,
    toe_particle: Option<usize>,
    crest_particle: Option<usize>,
    interval: f64,
    next_time: f64,
    writer: Option<(std::io::BufWriter<std::fs::File>, PathBuf)>,
    dir: PathBuf,
    /// What has been measured so far.
    pub summary: EngineeringSummary,
}

impl EngineeringTracker {
    /// Tracks the probes named `toe` and `crest` (if any) and the saturated particles; writes
    /// `dir/results.csv` every `interval` seconds of shaking.
    pub fn new(dir: &Path, probes: &[crate::plan::ProbePlan], interval: f64) -> Self {
        let find = |name: &str| probes.iter().find(|p| p.name == name).map(|p| p.position);
        EngineeringTracker {
            toe: find("toe"),
            crest: find("crest"),
            toe_particle: None,
            crest_particle: None,
            interval,
            next_time: 0.0,
            writer: None,
            dir: dir.to_path_buf(),
            summary: EngineeringSummary::default(),
        }
    }

    /// Flushes `results.csv`.
    pub fn flush(&mut self) -> Result<(), ObserverError> {
        if let Some((w, path)) = &mut self.writer {
            w.flush()
                .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        }
        Ok(())
    }

    fn nearest(model: &Model, x: Vec2) -> Option<usize> {
        let p = &model.particles;
        (0..p.n_real).min_by(|&a, &b| {
            (p.position[a] - x)
                .norm2()
                .total_cmp(&(p.position[b] - x).norm2())
        })
    }
}

impl Observer for EngineeringTracker {
    fn stage_started(
        &mut self,
        model: &Model,
        _index: usize,
        stage: &Stage,
    ) -> Result<(), ObserverError> {
        if stage.kind.is_dynamic() && self.writer.is_none() {
            self.toe_particle = self.toe.and_then(|x| Self::nearest(model, x));
            self.crest_particle = self.crest.and_then(|x| Self::nearest(model, x));
            let path = self.dir.join("results.csv");
            let file = std::fs::File::create(&path)
                .map_err(|e| format!("cannot create {}: {e}", path.display()))?;
            let mut w = std::io::BufWriter::new(file);
            writeln!(w, "time,toe_ux,crest_uy,ru_max,ru_liquefied_fraction")
                .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
            self.writer = Some((w, path));
        }
        Ok(())
    }

    fn save_state(&mut self, e: &mut Encoder) -> Result<(), ObserverError> {
        e.put(&self.toe_particle);
        e.put(&self.crest_particle);
        e.f64(self.next_time);
        let len = match &mut self.writer {
            Some((w, path)) => Some(crate::output::flushed_len(w, path)?),
            None => None,
        };
        e.put(&len);
        let s = &self.summary;
        for v in [
            s.max_toe_displacement,
            s.final_toe_displacement,
            s.max_crest_settlement,
            s.first_ru_09_any,
            s.first_ru_09_tenth,
            s.max_ru,
        ] {
            e.put(&v);
        }
        Ok(())
    }

    fn restore_state(&mut self, d: &mut Decoder<'_>) -> Result<(), ObserverError> {
        self.toe_particle = d.get()?;
        self.crest_particle = d.get()?;
        self.next_time = d.get()?;
        let len: Option<u64> = d.get()?;
        self.writer = match len {
            Some(len) => {
                let path = self.dir.join("results.csv");
                Some((crate::output::reopen_at(&path, len)?, path))
            }
            None => None,
        };
        self.summary = EngineeringSummary {
            max_toe_displacement: d.get()?,
            final_toe_displacement: d.get()?,
            max_crest_settlement: d.get()?,
            first_ru_09_any: d.get()?,
            first_ru_09_tenth: d.get()?,
            max_ru: d.get()?,
            ru_floor: RuFloor,
        };
        Ok(())
    }

    fn observe(&mut self, view: &StepView<'_>) -> Result<(), ObserverError> {
        if !view.stage.kind.is_dynamic() {
            return Ok(());
        }
        let Some(t) = view.shaking_time else {
            return Ok(());
        };
        let due = t >= self.next_time - 0.5 * view.dt || view.last_in_stage;
        if !due {
            return Ok(());
        }
        self.next_time += self.interval;
        let p = &view.model.particles;
        // `get`: an index restored from a checkpoint is not trusted blindly.
        let toe = self
            .toe_particle
            .and_then(|i| p.displacement[..p.n_real].get(i))
            .map(|u| u.x);
        let crest = self
            .crest_particle
            .and_then(|i| p.displacement[..p.n_real].get(i))
            .map(|u| u.y);
        let (mut saturated, mut liquefied, mut ru_max) = (0usize, 0usize, f64::NEG_INFINITY);
        for i in 0..p.n_real {
            // Only where r_u is defined: saturated, σ'_v0 above the floor.
            let Some(ru) = excess_ratio(p, i) else {
                continue;
            };
            saturated += 1;
            ru_max = ru_max.max(ru);
            liquefied += (ru >= RU_LIQUEFIED) as usize;
        }
        let s = &mut self.summary;
        if let Some(ux) = toe {
            s.max_toe_displacement = Some(s.max_toe_displacement.unwrap_or(0.0).max(ux.abs()));
            s.final_toe_displacement = Some(ux);
        }
        if let Some(uy) = crest {
            s.max_crest_settlement = Some(s.max_crest_settlement.unwrap_or(0.0).max(-uy));
        }
        let fraction = if saturated > 0 {
            s.max_ru = Some(s.max_ru.unwrap_or(f64::NEG_INFINITY).max(ru_max));
            if liquefied > 0 && s.first_ru_09_any.is_none() {
                s.first_ru_09_any = Some(t);
            }
            let f = liquefied as f64 / saturated as f64;
            if f >= ONSET_FRACTION && s.first_ru_09_tenth.is_none() {
                s.first_ru_09_tenth = Some(t);
            }
            f
        } else {
            f64::NAN
        };
        if let Some((w, path)) = &mut self.writer {
            let opt = |v: Option<f64>| v.map_or("nan".to_string(), |v| format!("{v:.6e}"));
            writeln!(
                w,
                "{t:.6},{},{},{},{}",
                opt(toe),
                opt(crest),
                if saturated > 0 {
                    format!("{ru_max:.6e}")
                } else {
                    "nan".into()
                },
                if saturated > 0 {
                    format!("{fraction:.6e}")
                } else {
                    "nan".into()
                }
            )
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        }
        Ok(())
    }
}
