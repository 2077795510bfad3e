//! Helpers shared by the solver's physics tests.
#![allow(dead_code, missing_docs)]

use geosph_core::Vec2;
use geosph_materials::{AnyModel, LinearElastic};
use geosph_motion::{Component, Motion};
use geosph_sph::boundary::walls::WallKind;
use geosph_sph::lattice::Lattice;
use geosph_sph::material::Material;
use geosph_sph::observer::{Observer, ObserverError, StepView};
use geosph_sph::stabilisation::StabilisationParams;
use geosph_sph::stage::{Stage, StageKind};
use geosph_sph::{
    HalfSpace, InitialStress, ModelSpec, SeismicSide, Settings, SideCondition, Sides,
};

/// Slope material of the seed's Table 1 (E = 40 MPa, ν = 0.35, ρ = 1800 kg/m³).
pub fn soil() -> Material {
    let e = LinearElastic {
        young_modulus: 40e6,
        poisson_ratio: 0.35,
    };
    Material {
        name: "soil".into(),
        model: AnyModel::LinearElastic(e),
        density: 1800.0,
        k0: 0.35 / 0.65,
        saturated: None,
    }
}

/// A rectangular block of one material, `nx × ny` cells of spacing `dx` from the origin.
pub fn column(
    nx: usize,
    ny: usize,
    dx: f64,
    sides: SideCondition,
    base: SideCondition,
    gravity: f64,
    base_motion: Option<(Motion, Component)>,
) -> ModelSpec {
    let mut lattice = Lattice::new(Vec2::ZERO, dx, nx, ny);
    lattice.cells.fill(Some(0));
    ModelSpec {
        sides: Sides::new(sides, base),
        base_motion,
        ..ModelSpec::new(lattice, vec![soil()], Settings::dry(gravity))
    }
}

/// Fixed (no-slip) wall condition.
pub const FIXED: SideCondition = SideCondition::Wall(WallKind::Fixed);
/// Free-slip wall condition.
pub const FREE_SLIP: SideCondition = SideCondition::Wall(WallKind::FreeSlip);

/// Records interpolated velocities at fixed points at every step of the dynamic stages.
pub struct ProbeRecorder {
    pub points: Vec<Vec2>,
    pub times: Vec<f64>,
    pub velocity: Vec<Vec<Vec2>>,
}

impl ProbeRecorder {
    pub fn new(points: Vec<Vec2>) -> Self {
        let n = points.len();
        ProbeRecorder {
            points,
            times: Vec::new(),
            velocity: vec![Vec::new(); n],
        }
    }
}

impl Observer for ProbeRecorder {
    fn observe(&mut self, view: &StepView<'_>) -> Result<(), ObserverError> {
        self.times.push(view.stage_time);
        for (k, p) in self.points.iter().enumerate() {
            let s = view.model.sample(*p).ok_or("probe outside the model")?;
            self.velocity[k].push(s.velocity);
        }
        Ok(())
    }
}

/// Delay of `b` relative to `a` (both sampled at `times`, uniformly enough for linear
/// interpolation) by cross-correlation on a fine uniform grid, with parabolic refinement of the
/// peak. Only samples with `t < t_max` are used.
pub fn delay(times: &[f64], a: &[f64], b: &[f64], t_max: f64) -> f64 {
    let dt = 1e-4;
    let n = (t_max / dt) as usize;
    let resample = |y: &[f64]| -> Vec<f64> {
        let mut out = Vec::with_capacity(n);
        let mut k = 0;
        for m in 0..n {
            let t = m as f64 * dt;
            while k + 1 < times.len() && times[k + 1] < t {
                k += 1;
            }
            if k + 1 >= times.len() {
                out.push(0.0);
                continue;
            }
            let w = ((t - times[k]) / (times[k + 1] - times[k])).clamp(0.0, 1.0);
            out.push(y[k] * (1.0 - w) + y[k + 1] * w);
        }
        out
    };
    let (ra, rb) = (resample(a), resample(b));
    let corr = |lag: usize| -> f64 { (0..n - lag).map(|m| ra[m] * rb[m + lag]).sum() };
    let values: Vec<f64> = (0..n / 2).map(corr).collect();
    let (best, _) = values
        .iter()
        .enumerate()
        .fold(
            (0, f64::NEG_INFINITY),
            |acc, (k, &v)| if v > acc.1 { (k, v) } else { acc },
        );
    let frac = if best > 0 && best + 1 < values.len() {
        let (ym, y0, yp) = (values[best - 1], values[best], values[best + 1]);
        0.5 * (ym - yp) / (ym - 2.0 * y0 + yp)
    } else {
        0.0
    };
    (best as f64 + frac) * dt
}

/// Elastic material with shear-wave speed `vs`, Poisson's ratio `nu` and density `rho`.
pub fn elastic(vs: f64, nu: f64, rho: f64) -> Material {
    let g = rho * vs * vs;
    Material {
        name: "soil".into(),
        model: AnyModel::LinearElastic(LinearElastic {
            young_modulus: 2.0 * g * (1.0 + nu),
            poisson_ratio: nu,
        }),
        density: rho,
        k0: nu / (1.0 - nu),
        saturated: None,
    }
}

/// P-wave speed of an elastic material of shear-wave speed `vs` and Poisson ratio `nu`, m/s.
pub fn p_speed(vs: f64, nu: f64) -> f64 {
    vs * (2.0 * (1.0 - nu) / (1.0 - 2.0 * nu)).sqrt()
}

/// A layered level strip or slope: foundation (Vs 213 m/s) under a soft layer (Vs 90 m/s),
/// width `width` m at `dx`, with free-field sides (or free-slip walls when `free_field` is
/// false) and a compliant base on the foundation's half-space.
pub fn layered(width: f64, dx: f64, slope: bool, free_field: bool, motion: Motion) -> ModelSpec {
    layered_at(width, 0.5 * width - 10.0, dx, slope, free_field, motion)
}

/// [`layered`] with the crest edge of the slope at `xc` (the toe at `xc + 20` m).
pub fn layered_at(
    width: f64,
    xc: f64,
    dx: f64,
    slope: bool,
    free_field: bool,
    motion: Motion,
) -> ModelSpec {
    let nx = (width / dx).round() as usize;
    let ny = (20.0 / dx).round() as usize;
    let mut lattice = Lattice::new(Vec2::ZERO, dx, nx, ny);
    let soft = elastic(90.7, 0.35, 1800.0);
    let stiff = elastic(213.2, 0.25, 2200.0);
    for j in 0..ny {
        for i in 0..nx {
            let c = lattice.centre(i as isize, j as isize);
            let inside = if slope {
                // Crest at the left, a 2:1 face from x_c to x_c + 20 m, 10 m high.
                let top = if c.x < xc {
                    20.0
                } else if c.x > xc + 20.0 {
                    10.0
                } else {
                    20.0 - 0.5 * (c.x - xc)
                };
                c.y < top
            } else {
                true
            };
            if inside {
                lattice.set(i, j, Some(if c.y < 10.0 { 1 } else { 0 }));
            }
        }
    }
    let vs: f64 = 213.2;
    let mut sides = Sides::new(
        SideCondition::Wall(WallKind::FreeSlip),
        SideCondition::Wall(WallKind::Fixed),
    );
    sides.base.seismic = SeismicSide::Compliant(HalfSpace {
        density: 2200.0,
        s_wave_speed: vs,
        p_wave_speed: p_speed(vs, 0.25),
    });
    if free_field {
        sides.left.seismic = SeismicSide::FreeField;
        sides.right.seismic = SeismicSide::FreeField;
    }
    ModelSpec {
        sides,
        base_motion: Some((motion, Component::Horizontal)),
        initial_stress: InitialStress::K0,
        ..ModelSpec::new(lattice, vec![soft, stiff], Settings::dry(9.81))
    }
}

/// Peak |v_x| at fixed points during the dynamic stage, and at the top of each free-field
/// column.
pub struct Peaks {
    pub points: Vec<Vec2>,
    pub peak: Vec<f64>,
    pub free_field: Vec<f64>,
    pub history: Vec<Vec<(f64, f64)>>,
}

impl Observer for Peaks {
    fn observe(&mut self, v: &StepView<'_>) -> Result<(), ObserverError> {
        if v.stage_index == 0 {
            return Ok(());
        }
        for (k, p) in self.points.iter().enumerate() {
            let s = v.model.sample(*p).ok_or("point outside")?;
            self.peak[k] = self.peak[k].max(s.velocity.x.abs());
            self.history[k].push((v.stage_time, s.velocity.x));
        }
        let profiles: Vec<_> = [v.free_field.left, v.free_field.right]
            .into_iter()
            .flatten()
            .collect();
        self.free_field.resize(profiles.len(), 0.0);
        for (k, profile) in profiles.iter().enumerate() {
            let top = profile.velocity.last().map_or(0.0, |u| u.x.abs());
            self.free_field[k] = self.free_field[k].max(top);
        }
        Ok(())
    }
}

/// A 0.5 s geostatic stage (stand-ins, damping 15/s) and `shake` s of shaking.
pub fn stages(shake: f64) -> [Stage; 2] {
    [
        Stage {
            name: "geostatic".into(),
            kind: StageKind::Geostatic {
                elastic_initialisation: true,
                damping: 15.0,
                equilibrium: None,
            },
            duration: 0.5,
            stabilisation: StabilisationParams::geostatic(),
        },
        Stage {
            name: "shake".into(),
            kind: StageKind::Dynamic { damping: 0.0 },
            duration: shake,
            stabilisation: StabilisationParams::default(),
        },
    ]
}
