//! `[[stage]]`, `[[probe]]` and `[output]`: the stage sequence with its damping and
//! stabilisation, the probes placed in the filled lattice, and the output intervals.

use super::model::{AtRestSpeeds, Grid};
use super::validate::Ctx;
use crate::case::{AutoKeyword, Damping, Domain, Output, Probe, StageKindSpec, StageSpec, Until};
use crate::error::{InputError, KeyPath};
use geosph_core::Vec2;
use geosph_sph::lattice::Lattice;
use geosph_sph::stabilisation::StabilisationParams;
use geosph_sph::stage::{Equilibrium, Stage, StageKind};

/// A probe ready to record.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbePlan {
    /// Name (file stem of its CSV).
    pub name: String,
    /// Initial position, m.
    pub position: Vec2,
}

/// The stages in order, each with its stabilisation (`default_stab` from `[solver]` unless
/// overridden) and damping (geostatic `"auto"` from the at-rest shear-wave travel time), each
/// geostatic stage with the elastic stand-ins followed by its re-equilibration with the real
/// models when `stand_ins` (some material is not linear elastic).
pub(super) fn stages(
    ctx: &Ctx<'_>,
    specs: &[StageSpec],
    default_stab: &StabilisationParams,
    speeds: &AtRestSpeeds,
    stand_ins: bool,
) -> Result<Vec<Stage>, InputError> {
    if specs.is_empty() {
        return Err(ctx.err(KeyPath::default(), "the case defines no [[stage]]"));
    }
    let mut stages = Vec::new();
    for (k, st) in specs.iter().enumerate() {
        let sk = |key: &str| KeyPath::root("stage").idx(k).key(key);
        let duration = ctx.positive(sk("duration"), st.duration, "s")?;
        let stabilisation = StabilisationParams {
            alpha: match st.artificial_viscosity {
                Some(a) => ctx.non_negative(sk("artificial_viscosity"), a)?,
                None => default_stab.alpha,
            },
            artificial_stress: match st.artificial_stress {
                Some(a) => ctx.non_negative(sk("artificial_stress"), a)?,
                None => default_stab.artificial_stress,
            },
            pore_pressure_diffusion: match st.pore_pressure_diffusion {
                Some(d) => ctx.non_negative(sk("pore_pressure_diffusion"), d)?,
                None => default_stab.pore_pressure_diffusion,
            },
            velocity_diffusion: match st.velocity_diffusion {
                Some(d) => ctx.non_negative(sk("velocity_diffusion"), d)?,
                None => default_stab.velocity_diffusion,
            },
            // `[solver] stress_diffusion` is for dynamic stages: in a geostatic stage it would
            // diffuse the static field being built and keep a slope from settling (theory.md
            // 3.3). A geostatic stage diffuses only when its own `stress_diffusion` says so.
            stress_diffusion: match st.stress_diffusion {
                Some(d) => ctx.non_negative(sk("stress_diffusion"), d)?,
                None if st.kind == StageKindSpec::Geostatic => {
                    StabilisationParams::geostatic().stress_diffusion
                }
                None => default_stab.stress_diffusion,
            },
            beta: default_stab.beta,
        };
        // The re-equilibration with the real models that follows a geostatic stage with the
        // elastic stand-ins (theory.md 7.3): the stand-ins' equilibrium stress may lie outside
        // what the real model can carry (a sand slope's crest, q/p up to 4 against M = 1.25),
        // and without it the shaking stage starts by flowing to the real equilibrium.
        let mut re_equilibration = None;
        let kind = match st.kind {
            StageKindSpec::Geostatic => {
                let damping = match st.damping {
                    None | Some(Damping::Keyword(AutoKeyword::Auto)) => {
                        // c_d = 2 ω1 = π / t_s with t_s the vertical shear travel time
                        // (π Vs / H for a uniform layer; theory.md eq. 67).
                        std::f64::consts::PI / speeds.travel_time
                    }
                    Some(Damping::Value(v)) => ctx.non_negative(sk("damping"), v)?,
                };
                let mut e = Equilibrium::default();
                if let Some(r) = st.kinetic_energy_ratio {
                    e.kinetic_energy_ratio =
                        ctx.range(sk("kinetic_energy_ratio"), r, 0.0, 1.0, "the ratio")?;
                }
                if let Some(v) = st.max_speed {
                    e.max_speed = ctx.non_negative(sk("max_speed"), v)?;
                }
                let elastic_initialisation = st.elastic_initialisation.unwrap_or(true);
                if st.re_equilibrate.is_some() && !elastic_initialisation {
                    return Err(ctx.err(
                        sk("re_equilibrate"),
                        "only a geostatic stage with elastic_initialisation = true takes this key",
                    ));
                }
                if stand_ins && elastic_initialisation && st.re_equilibrate.unwrap_or(true) {
                    re_equilibration = Some(Stage {
                        name: format!("{}: real models", stage_name(st)),
                        kind: StageKind::Geostatic {
                            damping,
                            equilibrium: Some(e),
                            elastic_initialisation: false,
                        },
                        duration,
                        stabilisation,
                    });
                }
                StageKind::Geostatic {
                    damping,
                    equilibrium: match st.until.unwrap_or(Until::Equilibrium) {
                        Until::Equilibrium => Some(e),
                        Until::Duration => None,
                    },
                    elastic_initialisation,
                }
            }
            StageKindSpec::Dynamic => {
                for (key, present) in [
                    ("until", st.until.is_some()),
                    ("re_equilibrate", st.re_equilibrate.is_some()),
                    ("kinetic_energy_ratio", st.kinetic_energy_ratio.is_some()),
                    ("max_speed", st.max_speed.is_some()),
                    (
                        "elastic_initialisation",
                        st.elastic_initialisation.is_some(),
                    ),
                ] {
                    if present {
                        return Err(ctx.err(sk(key), "only a geostatic stage takes this key"));
                    }
                }
                let damping = match st.damping {
                    None => 0.0,
                    Some(Damping::Value(v)) => ctx.non_negative(sk("damping"), v)?,
                    Some(Damping::Keyword(AutoKeyword::Auto)) => {
                        return Err(ctx.err(
                            sk("damping"),
                            "a dynamic stage takes a damping value in 1/s (default 0), not \"auto\"",
                        ));
                    }
                };
                StageKind::Dynamic { damping }
            }
        };
        stages.push(Stage {
            name: stage_name(st),
            kind,
            duration,
            stabilisation,
        });
        stages.extend(re_equilibration);
    }
    Ok(stages)
}

/// The stage's name, or its kind's.
fn stage_name(st: &StageSpec) -> String {
    st.name.clone().unwrap_or_else(|| match st.kind {
        StageKindSpec::Geostatic => "geostatic".into(),
        StageKindSpec::Dynamic => "dynamic".into(),
    })
}

/// The probes, each within one spacing of a particle of the filled lattice.
pub(super) fn probes(
    ctx: &Ctx<'_>,
    specs: &[Probe],
    d: &Domain,
    grid: &Grid,
    lattice: &Lattice,
) -> Result<Vec<ProbePlan>, InputError> {
    let dx = grid.dx;
    let origin = Vec2::new(d.x[0], d.y[0]);
    let mut probes = Vec::new();
    for (k, p) in specs.iter().enumerate() {
        let pk = |key: &str| KeyPath::root("probe").idx(k).key(key);
        if p.name.is_empty()
            || !p
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            return Err(ctx.err(
                pk("name"),
                format!(
                    "probe names may hold letters, digits, `-` and `_` only, found `{}`",
                    p.name
                ),
            ));
        }
        if specs[..k].iter().any(|o| o.name == p.name) {
            return Err(ctx.err(pk("name"), format!("probe name `{}` is used twice", p.name)));
        }
        ctx.finite(&pk("position"), p.position[0])?;
        ctx.finite(&pk("position"), p.position[1])?;
        let pos = Vec2::new(p.position[0], p.position[1]);
        if pos.x < d.x[0] - dx || pos.x > d.x[1] + dx || pos.y < d.y[0] - dx || pos.y > d.y[1] + dx
        {
            return Err(ctx.err(
                pk("position"),
                format!(
                    "probe ({}, {}) lies outside the domain x = [{}, {}], y = [{}, {}]",
                    pos.x, pos.y, d.x[0], d.x[1], d.y[0], d.y[1]
                ),
            ));
        }
        let (ci, cj) = (
            ((pos.x - origin.x) / dx).floor() as isize,
            ((pos.y - origin.y) / dx).floor() as isize,
        );
        let mut nearest = f64::INFINITY;
        for j in cj - 2..=cj + 2 {
            for i in ci - 2..=ci + 2 {
                if lattice.get(i, j).is_some() {
                    nearest = nearest.min((lattice.centre(i, j) - pos).norm());
                }
            }
        }
        if nearest > dx {
            return Err(ctx.err(
                pk("position"),
                format!(
                    "probe ({}, {}) lies in empty space: no particle within one spacing ({dx} m)",
                    pos.x, pos.y
                ),
            ));
        }
        probes.push(ProbePlan {
            name: p.name.clone(),
            position: pos,
        });
    }
    Ok(probes)
}

/// Checks `[output]`.
pub(super) fn output(ctx: &Ctx<'_>, o: &Output) -> Result<(), InputError> {
    let ok = |k: &str| KeyPath::root("output").key(k);
    ctx.positive(ok("interval"), o.interval, "s")?;
    ctx.positive(ok("probe_interval"), o.probe_interval, "s")?;
    for &t in &o.plot_times {
        ctx.non_negative(ok("plot_times"), t)?;
    }
    Ok(())
}
