//! Progress of a run: a bar with simulated time, steps per second and ETA on a terminal, plain
//! periodic lines otherwise (logs, CI).

use geosph_sph::Model;
use geosph_sph::observer::{Observer, ObserverError, StepView};
use geosph_sph::stage::{Stage, StageEnd, StageKind, StageReport};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// Formats seconds as `1h 02m`, `3m 05s` or `12.3 s`.
pub fn format_duration(s: f64) -> String {
    if !s.is_finite() {
        return "unknown".into();
    }
    let total = s.round() as u64;
    if s >= 3600.0 {
        format!("{}h {:02}m", total / 3600, (total % 3600) / 60)
    } else if s >= 60.0 {
        format!("{}m {:02}s", total / 60, total % 60)
    } else {
        format!("{s:.1} s")
    }
}

/// The progress observer.
pub struct Progress {
    bar: Option<ProgressBar>,
    quiet: bool,
    /// Simulated time at the start of each stage if every stage ran its full duration.
    stage_offsets: Vec<f64>,
    total: f64,
    start: Instant,
    last_line: Instant,
    last_fraction: f64,
    /// Step counter at the first view (a resumed run starts past zero).
    first_step: Option<u64>,
    /// Duration and step mode of each stage.
    stages: Vec<(f64, geosph_sph::stage::PorePressure)>,
    /// The stage being timed: its index, the wall clock and the step counter at its first view,
    /// and the steps the later stages will take at the time steps of its first view.
    timed: Option<(usize, Instant, u64, f64)>,
}

const TICKS: u64 = 10_000;

impl Progress {
    /// Progress over `stages`; `quiet` silences everything.
    pub fn new(stages: &[Stage], quiet: bool) -> Self {
        let mut offsets = Vec::new();
        let mut t = 0.0;
        for s in stages {
            offsets.push(t);
            t += s.duration;
        }
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let bar = ProgressBar::with_draw_target(Some(TICKS), ProgressDrawTarget::stderr());
            bar.set_style(
                ProgressStyle::with_template("{bar:30.cyan/blue} {percent:>3}% {msg}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            bar
        });
        Progress {
            bar,
            quiet,
            stage_offsets: offsets,
            total: t,
            start: Instant::now(),
            last_line: Instant::now(),
            last_fraction: 0.0,
            first_step: None,
            stages: stages
                .iter()
                .map(|s| (s.duration, s.mode().pore_pressure))
                .collect(),
            timed: None,
        }
    }

    /// Prints a line above the bar (or plainly without one).
    pub fn note(&self, text: &str) {
        if self.quiet {
            return;
        }
        match &self.bar {
            Some(b) => b.suspend(|| eprintln!("{text}")),
            None => eprintln!("{text}"),
        }
    }

    /// Clears the bar.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// The equilibrium report of a geostatic stage (theory.md 7.1): how it ended, the residual
/// motion and out-of-balance force, the settlement, and per material the range of mean
/// effective stress and the mean at-rest ratio σ'_h/σ'_v.
pub fn equilibrium_report(model: &Model, stage: &Stage, report: &StageReport) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let criterion = match stage.kind {
        StageKind::Geostatic {
            equilibrium: Some(e),
            ..
        } => format!(
            " (criterion: below {:.0e} of the peak and {:.0e} m/s)",
            e.kinetic_energy_ratio, e.max_speed
        ),
        _ => " (no equilibrium criterion: full duration)".into(),
    };
    let _ = writeln!(
        out,
        "equilibrium report, stage `{}`: ended by {} at t = {:.3} s after {} steps",
        report.name,
        if report.end == StageEnd::Equilibrium {
            "equilibrium"
        } else {
            "duration (equilibrium NOT reached)"
        },
        report.end_time,
        report.steps
    );
    let _ = writeln!(
        out,
        "  kinetic energy {:.2e} of its peak, largest speed {:.2e} m/s{criterion}",
        report.kinetic_energy_ratio, report.max_speed
    );
    let _ = writeln!(
        out,
        "  out-of-balance force (undamped acceleration / g): largest {:.2e}, mean {:.2e}; largest displacement {:.4} m",
        report.unbalanced_force.0, report.unbalanced_force.1, report.max_displacement
    );
    let p = &model.particles;
    let _ = writeln!(
        out,
        "  {:<16} {:>9} {:>12} {:>12} {:>14}",
        "material", "particles", "p' min kPa", "p' max kPa", "mean s'h/s'v"
    );
    for (k, m) in model.materials().iter().enumerate() {
        let (mut n, mut lo, mut hi, mut ratio) = (0usize, f64::INFINITY, 0.0f64, 0.0);
        for i in 0..p.n_real {
            if p.material[i] as usize != k {
                continue;
            }
            let s = p.stress[i];
            let mean = -s.mean();
            n += 1;
            lo = lo.min(mean);
            hi = hi.max(mean);
            if s.yy < 0.0 {
                ratio += s.xx / s.yy;
            }
        }
        if n > 0 {
            let _ = writeln!(
                out,
                "  {:<16} {:>9} {:>12.2} {:>12.2} {:>14.3}",
                m.name,
                n,
                lo / 1e3,
                hi / 1e3,
                ratio / n as f64
            );
        }
    }
    out
}

impl Progress {
    /// Remaining wall time: the steps left in this stage and in the later ones (at the time
    /// steps the model allows them now: the skeleton's step for a geostatic stage, the
    /// undrained one for the shaking) at the wall time per step measured in this stage. Before
    /// 50 steps of a stage have been timed, the run's average over simulated time.
    fn eta(&mut self, view: &StepView<'_>, fraction: f64, elapsed: f64) -> f64 {
        let index = view.stage_index;
        if self.timed.is_none_or(|t| t.0 != index) {
            let later: f64 = self.stages[index + 1..]
                .iter()
                .map(|&(duration, pore_pressure)| {
                    if pore_pressure == self.stages[index].1 {
                        duration / view.dt
                    } else {
                        duration / view.model.time_step_limits_for(pore_pressure).step()
                    }
                })
                .sum();
            self.timed = Some((index, Instant::now(), view.step, later));
        }
        let Some((_, since, step0, later)) = self.timed else {
            return f64::INFINITY;
        };
        let steps = view.step.saturating_sub(step0);
        if steps >= 50 {
            let per_step = since.elapsed().as_secs_f64() / steps as f64;
            let left = (self.stages[index].0 - view.stage_time).max(0.0) / view.dt;
            (left + later) * per_step
        } else if fraction > 0.0 {
            elapsed * (1.0 - fraction) / fraction
        } else {
            f64::INFINITY
        }
    }
}

impl Observer for Progress {
    fn observe(&mut self, view: &StepView<'_>) -> Result<(), ObserverError> {
        if self.quiet {
            return Ok(());
        }
        // Refresh at most every 1000 steps' worth of checks to keep this off the hot path.
        if view.step % 50 != 0 && !view.last_in_stage {
            return Ok(());
        }
        let done = self.stage_offsets[view.stage_index] + view.stage_time;
        let fraction = (done / self.total).clamp(0.0, 1.0);
        let elapsed = self.start.elapsed().as_secs_f64();
        let first = *self.first_step.get_or_insert(view.step);
        let rate = (view.step - first) as f64 / elapsed.max(1e-9);
        let eta = self.eta(view, fraction, elapsed);
        let msg = format!(
            "stage `{}` t = {:.3} s, step {}, dt {:.2e} s, {:.0} steps/s, ETA {} (at most)",
            view.stage.name,
            view.time,
            view.step,
            view.dt,
            rate,
            format_duration(eta)
        );
        match &self.bar {
            Some(b) => {
                b.set_position((fraction * TICKS as f64) as u64);
                b.set_message(msg);
            }
            None => {
                if self.last_line.elapsed() >= Duration::from_secs(10)
                    || fraction - self.last_fraction >= 0.1
                    || view.last_in_stage
                {
                    eprintln!("[{:>5.1}%] {msg}", 100.0 * fraction);
                    self.last_line = Instant::now();
                    self.last_fraction = fraction;
                }
            }
        }
        Ok(())
    }

    fn stage_finished(
        &mut self,
        model: &Model,
        _index: usize,
        stage: &Stage,
        report: &StageReport,
    ) -> Result<(), ObserverError> {
        if self.quiet || !stage.kind.is_geostatic() {
            return Ok(());
        }
        let text = equilibrium_report(model, stage, report);
        match &self.bar {
            Some(b) => b.suspend(|| eprint!("{text}")),
            None => eprint!("{text}"),
        }
        Ok(())
    }
}
