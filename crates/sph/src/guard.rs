//! Run guards: cheap checks after every step that stop a run which has gone wrong (a value that
//! is not finite, a particle moving implausibly fast or leaving the region the model can reach,
//! a time step that collapses) with a diagnostic, instead of letting it run on and fill the disk
//! with garbage. One parallel pass over the real particles, a few comparisons each.

use crate::model::Model;
use crate::particles::{Hydraulic, Particles};
use geosph_core::Vec2;
use rayon::prelude::*;

/// Thresholds of the guards.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Guards {
    /// Largest admissible particle speed, m/s. Strong-motion ground velocities stay below
    /// 3 m/s and flow slides below about 30 m/s; default 100 m/s.
    pub max_speed: f64,
    /// Lower-left corner of the region particles may reach, m.
    pub bounds_min: Vec2,
    /// Upper-right corner of that region, m.
    pub bounds_max: Vec2,
    /// Smallest admissible time step as a fraction of the run's first time step (–); the
    /// CFL step shrinks like 1/(c + |v|), so a thousandfold drop means the state has blown up.
    pub min_time_step_ratio: f64,
    /// Bounding box of all particles when the model was built (lower-left, upper-right), m.
    pub model_box: (Vec2, Vec2),
    /// Largest admissible |excess pore pressure| of a saturated particle as a multiple of its
    /// total vertical stress at the reference plus the atmospheric pressure (–); 0 switches it
    /// off. See [`DEFAULT_MAX_PORE_PRESSURE_RATIO`].
    pub max_pore_pressure_ratio: f64,
    /// Largest admissible change of a saturated particle's volume, as a factor either way
    /// relative to its material's initial porosity (–); 0 switches it off. See
    /// [`DEFAULT_MAX_VOLUME_RATIO`].
    pub max_volume_ratio: f64,
}

/// Default speed limit, m/s.
pub const DEFAULT_MAX_SPEED: f64 = 100.0;
/// Default time-step collapse ratio (–).
pub const DEFAULT_MIN_TIME_STEP_RATIO: f64 = 1e-3;
/// Default margin beyond the initial bounding box, in model widths and heights (–).
pub const DEFAULT_DOMAIN_MARGIN: f64 = 1.0;
/// Default pore-pressure limit (–): |p_w − p_w0| > 10 (σ_v0 + p_atm). Effective stress cannot
/// carry tension, so an excess pore pressure cannot exceed the total stress by much (the
/// settling clay of the 2.5 m lateral spread adds up to 2.8 times the initial overburden), and
/// water cavitates at about −p_atm; ten times the sum is beyond anything physical (the 1.25 m
/// run reached ±2 to 10 MPa under 7 kPa of overburden).
pub const DEFAULT_MAX_PORE_PRESSURE_RATIO: f64 = 10.0;
/// Default volume-change limit (–): a saturated particle whose volume, from its porosity with
/// incompressible grains, `V/V_0 = (1 − n_0)/(1 − n)`, has grown or shrunk by more than a factor
/// 2. The loosest and densest packings of a sand span a factor of about 1.4 in volume, and an
/// earthquake does not halve or double a clay's volume; a particle past that is no longer soil.
/// A drained-surface particle of liquefied sand that has swollen into a water pocket is what
/// it catches: in the 1.25 m lateral spread before the velocity diffusion, such pockets in
/// front of the toe (porosity 0.75 to 0.999) were buried by the advancing toe, took −13 to
/// −98 MPa of pore pressure and threw a neighbour to 100 m/s (theory.md 2.9, decision 65).
pub const DEFAULT_MAX_VOLUME_RATIO: f64 = 2.0;
/// Atmospheric pressure, Pa: the additive floor of the pore-pressure guard.
pub const ATMOSPHERIC_PRESSURE: f64 = 101_325.0;

/// The thresholds of the guards, the same for a model and its free-field columns (the bounds
/// follow from each one's own bounding box).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuardThresholds {
    /// Largest admissible particle speed, m/s.
    pub max_speed: f64,
    /// Margin beyond the initial bounding box, in model widths and heights (–).
    pub domain_margin: f64,
    /// Smallest admissible time step as a fraction of the first one (–).
    pub min_time_step_ratio: f64,
    /// Largest |excess pore pressure| over (σ_v0 + p_atm) (–); 0 switches the guard off.
    pub max_pore_pressure_ratio: f64,
    /// Largest volume change of a saturated particle, as a factor either way (–); 0 switches
    /// the guard off.
    pub max_volume_ratio: f64,
}

impl Default for GuardThresholds {
    fn default() -> Self {
        GuardThresholds {
            max_speed: DEFAULT_MAX_SPEED,
            domain_margin: DEFAULT_DOMAIN_MARGIN,
            min_time_step_ratio: DEFAULT_MIN_TIME_STEP_RATIO,
            max_pore_pressure_ratio: DEFAULT_MAX_PORE_PRESSURE_RATIO,
            max_volume_ratio: DEFAULT_MAX_VOLUME_RATIO,
        }
    }
}

impl Guards {
    /// The guards `thresholds` for a model whose particles start inside the box `min`–`max`.
    pub fn around(min: Vec2, max: Vec2, thresholds: &GuardThresholds) -> Self {
        Guards {
            max_speed: thresholds.max_speed,
            bounds_min: min,
            bounds_max: max,
            min_time_step_ratio: thresholds.min_time_step_ratio,
            model_box: (min, max),
            max_pore_pressure_ratio: thresholds.max_pore_pressure_ratio,
            max_volume_ratio: thresholds.max_volume_ratio,
        }
        .with_margin(thresholds.domain_margin)
    }

    /// The guards `thresholds` around the bounding box of every particle of `particles` (real
    /// and boundary).
    pub fn around_particles(particles: &Particles, thresholds: &GuardThresholds) -> Self {
        let (lo, hi) = particles.position.iter().fold(
            (
                Vec2::new(f64::INFINITY, f64::INFINITY),
                Vec2::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
            ),
            |(lo, hi), x| {
                (
                    Vec2::new(lo.x.min(x.x), lo.y.min(x.y)),
                    Vec2::new(hi.x.max(x.x), hi.y.max(x.y)),
                )
            },
        );
        Guards::around(lo, hi, thresholds)
    }

    /// The bounds `margin` times the model's width (in x) and height (in y) beyond its
    /// initial bounding box on every side.
    pub fn with_margin(mut self, margin: f64) -> Self {
        let (min, max) = self.model_box;
        let size = (max - min) * margin;
        self.bounds_min = min - size;
        self.bounds_max = max + size;
        self
    }
}

/// What a guard found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// A position, velocity, stress or pore pressure that is NaN or infinite.
    NonFinite(&'static str),
    /// A speed above [`Guards::max_speed`].
    Speed,
    /// A position outside the guard bounds.
    OutOfBounds,
    /// A time step below [`Guards::min_time_step_ratio`] of the first one.
    TimeStep,
    /// An excess pore pressure beyond [`Guards::max_pore_pressure_ratio`].
    PorePressure,
    /// A saturated particle's volume changed beyond [`Guards::max_volume_ratio`].
    Volume,
}

/// One offending particle.
#[derive(Debug, Clone, PartialEq)]
pub struct Offender {
    /// Particle id.
    pub id: u32,
    /// Position, m.
    pub position: Vec2,
    /// Material name.
    pub material: String,
    /// The offending value (speed in m/s, distance outside the bounds in m, excess pore
    /// pressure in Pa, volume ratio V/V_0, NaN otherwise).
    pub value: f64,
}

/// A guard that tripped.
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    /// Which check.
    pub quantity: Quantity,
    /// Simulated time, s.
    pub time: f64,
    /// Step counter.
    pub step: u64,
    /// Number of particles that failed the check.
    pub count: usize,
    /// The worst of them (at most [`MAX_REPORTED`]).
    pub worst: Vec<Offender>,
    /// What the limit was, in words.
    pub limit: String,
    /// For a free-field column: which side.
    pub column: Option<&'static str>,
}

/// Offending particles listed in a diagnostic.
pub const MAX_REPORTED: usize = 5;

impl std::fmt::Display for Violation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let what = match self.quantity {
            Quantity::NonFinite(q) => format!("non-finite {q}"),
            Quantity::Speed => "runaway velocity".into(),
            Quantity::OutOfBounds => "particles leaving the domain".into(),
            Quantity::TimeStep => "collapsing time step".into(),
            Quantity::PorePressure => "unphysical pore pressure".into(),
            Quantity::Volume => "unphysical volume change".into(),
        };
        write!(
            f,
            "run stopped by a guard at t = {:.6} s, step {}{}: {what} ({}), {} particle(s)",
            self.time,
            self.step,
            self.column
                .map_or(String::new(), |c| format!(" in the {c} free-field column")),
            self.limit,
            self.count
        )?;
        for o in &self.worst {
            write!(
                f,
                "\n  particle {} ({}) at ({:.4}, {:.4}) m",
                o.id, o.material, o.position.x, o.position.y
            )?;
            match self.quantity {
                Quantity::Speed => write!(f, ": speed {:.4e} m/s", o.value)?,
                Quantity::OutOfBounds => write!(f, ": {:.4e} m outside", o.value)?,
                Quantity::PorePressure => write!(f, ": excess pore pressure {:.4e} Pa", o.value)?,
                Quantity::Volume => write!(f, ": volume {:.3} times its initial one", o.value)?,
                _ => {}
            }
        }
        Ok(())
    }
}

/// Severity of one particle: `None` when it passes.
#[derive(Debug, Clone, Copy)]
enum Finding {
    NonFinite(&'static str),
    Speed(f64),
    OutOfBounds(f64),
    /// Excess pore pressure, Pa, and how many times the limit it is.
    PorePressure(f64, f64),
    /// Volume ratio V/V_0, and how many times the limit it is (as a factor either way).
    Volume(f64, f64),
}

impl Guards {
    /// Checks these guards on the state of `model` after a step of `dt` (the run's first step
    /// was `first_time_step`, 0 before it); an error names the offenders.
    pub fn check(&self, model: &Model, first_time_step: f64, dt: f64) -> Result<(), Violation> {
        let g = *self;
        let p = &model.particles;
        let find = |i: usize| -> Option<Finding> {
            let x = p.position[i];
            let v = p.velocity_half[i];
            if !x.is_finite() {
                return Some(Finding::NonFinite("position"));
            }
            if !v.is_finite() {
                return Some(Finding::NonFinite("velocity"));
            }
            let s = p.stress[i];
            if !(s.xx.is_finite() && s.yy.is_finite() && s.zz.is_finite() && s.xy.is_finite()) {
                return Some(Finding::NonFinite("stress"));
            }
            if !p.pore_pressure[i].is_finite() {
                return Some(Finding::NonFinite("pore pressure"));
            }
            let speed2 = v.norm2();
            if speed2 > g.max_speed * g.max_speed {
                return Some(Finding::Speed(speed2.sqrt()));
            }
            let lo = g.bounds_min - x;
            let hi = x - g.bounds_max;
            let out = lo.x.max(hi.x).max(lo.y).max(hi.y);
            // Periodic models wrap in x: only the vertical bounds apply there.
            let out = if model.periodic.is_some() {
                lo.y.max(hi.y)
            } else {
                out
            };
            if out > 0.0 {
                return Some(Finding::OutOfBounds(out));
            }
            if g.max_pore_pressure_ratio > 0.0 && p.hydraulic[i] == Hydraulic::Saturated {
                let excess = p.pore_pressure[i] - p.pore_pressure_ref[i];
                let total = p.vertical_stress_ref[i] + p.pore_pressure_ref[i];
                let limit = g.max_pore_pressure_ratio * (total.max(0.0) + ATMOSPHERIC_PRESSURE);
                if excess.abs() > limit {
                    return Some(Finding::PorePressure(excess, excess.abs() / limit));
                }
            }
            if g.max_volume_ratio > 0.0 && p.hydraulic[i] == Hydraulic::Saturated {
                if let Some(sat) = &model.materials[p.material[i] as usize].saturated {
                    // Grains are incompressible: (1 − n) V is the particle's grain volume.
                    let ratio = (1.0 - sat.initial_porosity) / (1.0 - p.porosity[i]);
                    let factor = ratio.max(1.0 / ratio);
                    if factor > g.max_volume_ratio {
                        return Some(Finding::Volume(ratio, factor / g.max_volume_ratio));
                    }
                }
            }
            None
        };
        // Cheap first pass: is anything wrong at all?
        let any = (0..p.n_real)
            .into_par_iter()
            .with_min_len(crate::PAR_MIN_LEN)
            .any(|i| find(i).is_some());
        let dt_collapsed = first_time_step > 0.0
            && model.settings.fixed_time_step.is_none()
            && dt < g.min_time_step_ratio * first_time_step;
        if !any && !dt_collapsed {
            return Ok(());
        }
        let offender = |i: usize, value: f64| Offender {
            id: p.id[i],
            position: p.position[i],
            material: model.materials[p.material[i] as usize].name.clone(),
            value,
        };
        let mut findings: Vec<(usize, Finding)> = (0..p.n_real)
            .filter_map(|i| find(i).map(|f| (i, f)))
            .collect();
        // Report the most serious kind: non-finite, then speed, then bounds.
        let rank = |f: &Finding| match f {
            Finding::NonFinite(_) => 0,
            Finding::Speed(_) => 1,
            Finding::OutOfBounds(_) => 2,
            Finding::PorePressure(..) => 3,
            Finding::Volume(..) => 4,
        };
        let (quantity, limit, worst, count) = if let Some(top) =
            findings.iter().map(|(_, f)| rank(f)).min()
        {
            findings.retain(|(_, f)| rank(f) == top);
            let value = |f: &Finding| match f {
                Finding::Speed(v)
                | Finding::OutOfBounds(v)
                | Finding::PorePressure(v, _)
                | Finding::Volume(v, _) => *v,
                Finding::NonFinite(_) => f64::NAN,
            };
            // Worst first (for the pore pressure: the largest multiple of its limit).
            let severity = |f: &Finding| match f {
                Finding::PorePressure(_, r) | Finding::Volume(_, r) => *r,
                other => value(other),
            };
            findings.sort_by(|a, b| severity(&b.1).total_cmp(&severity(&a.1)));
            let (quantity, limit) = match findings[0].1 {
                Finding::NonFinite(q) => (Quantity::NonFinite(q), "NaN or infinite".to_string()),
                Finding::Speed(_) => (
                    Quantity::Speed,
                    format!("limit {} m/s, [guards] max_speed", g.max_speed),
                ),
                Finding::OutOfBounds(_) => (
                    Quantity::OutOfBounds,
                    format!(
                        "bounds x {:.2} to {:.2} m, y {:.2} to {:.2} m, [guards] domain_margin",
                        g.bounds_min.x, g.bounds_max.x, g.bounds_min.y, g.bounds_max.y
                    ),
                ),
                Finding::PorePressure(..) => (
                    Quantity::PorePressure,
                    format!(
                        "|excess| above {} times the total vertical stress at the start of \
                         shaking plus the atmospheric pressure, [guards] max_pore_pressure_ratio",
                        g.max_pore_pressure_ratio
                    ),
                ),
                Finding::Volume(..) => (
                    Quantity::Volume,
                    format!(
                        "a saturated particle's volume changed by more than a factor {} from its \
                         material's initial porosity (grains incompressible), [guards] \
                         max_volume_ratio",
                        g.max_volume_ratio
                    ),
                ),
            };
            let worst = findings
                .iter()
                .take(MAX_REPORTED)
                .map(|(i, f)| offender(*i, value(f)))
                .collect();
            (quantity, limit, worst, findings.len())
        } else {
            // The time step collapsed: name the particles that set it (fastest first).
            let mut order: Vec<usize> = (0..p.n_real).collect();
            let speed = |i: usize| model.work.momentum.sound_speed[i] + p.velocity_half[i].norm();
            order.sort_by(|&a, &b| speed(b).total_cmp(&speed(a)));
            let worst = order
                .iter()
                .take(MAX_REPORTED)
                .map(|&i| offender(i, speed(i)))
                .collect();
            (
                Quantity::TimeStep,
                format!(
                    "dt = {dt:.3e} s, below {} of the first step {:.3e} s, [guards] min_time_step_ratio",
                    g.min_time_step_ratio, first_time_step
                ),
                worst,
                0,
            )
        };
        Err(Violation {
            quantity,
            time: model.time,
            step: model.step,
            count,
            worst,
            limit,
            column: None,
        })
    }
}
