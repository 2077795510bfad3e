//! Checkerboard content: how much of a particle field alternates from one lattice row (or
//! column) to the next, the particle-to-particle mode to which the corrected SPH sums are blind
//! (theory.md 3.3).
//!
//! The particles are located on the lattice they were created on (their position at the start
//! of the stage, rounded to the spacing), and each field is filtered along every lattice line
//! by the fourth difference `(f₋₂ − 4f₋₁ + 6f₀ − 4f₊₁ + f₊₂)/16`. The filter passes the
//! alternating mode `f = ±A` unchanged and a smooth wave of wavenumber `k` at `(k Δx)⁴/16` of its
//! amplitude (a wave ten particles long: 1 %, so 1e-4 of its energy), so its output is the
//! alternating part of the field. The content along one lattice direction is the energy of
//! that part over the energy of the field, both summed over the particles whose five-point
//! stencil along that direction is complete; the content of the field is the sum over the two
//! directions (1 for a field that alternates from row to row, 2 for a full checkerboard).

use crate::model::Model;
use crate::observer::{Observer, ObserverError, StepView};
use crate::particles::{Hydraulic, Particles};
use crate::stage::{Stage, StageKind};
use geosph_core::Vec2;
use std::collections::HashMap;

/// The five-point lattice stencils of the real particles of a model, along x and along y.
#[derive(Debug, Clone, Default)]
pub struct LatticeStencils {
    /// The five particles of each complete stencil along x (`[0]`) and along y (`[1]`), the
    /// centre in the middle.
    stencils: [Vec<[usize; 5]>; 2],
}

/// Energy of the alternating part of a field and of the whole field along each lattice
/// direction (x, y), in the field's units squared times m².
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AlternatingEnergy {
    /// Σ V (fourth difference)² over the stencils of each direction.
    pub alternating: [f64; 2],
    /// Σ V f² over the centres of the stencils of each direction.
    pub total: [f64; 2],
}

impl AlternatingEnergy {
    /// Adds `other` (another component, or another time).
    pub fn add(&mut self, other: AlternatingEnergy) {
        for d in 0..2 {
            self.alternating[d] += other.alternating[d];
            self.total[d] += other.total[d];
        }
    }

    /// The alternating fraction of the energy, summed over the two directions (0 for a zero
    /// field).
    pub fn content(&self) -> f64 {
        (0..2)
            .filter(|&d| self.total[d] > 0.0)
            .map(|d| self.alternating[d] / self.total[d])
            .fold(0.0, |a, b| a + b)
    }
}

impl LatticeStencils {
    /// The stencils of the real particles of `p`, located by their positions at the start of
    /// the stage on a lattice of `spacing` (m); a stencil's five particles are of one material.
    pub fn new(p: &Particles, spacing: f64) -> Self {
        let n = p.n_real;
        let origin = p.reference_position[..n]
            .iter()
            .fold(Vec2::new(f64::INFINITY, f64::INFINITY), |o, x| {
                Vec2::new(o.x.min(x.x), o.y.min(x.y))
            });
        let cell = |x: Vec2| {
            (
                ((x.x - origin.x) / spacing).round() as i64,
                ((x.y - origin.y) / spacing).round() as i64,
            )
        };
        let mut at = HashMap::with_capacity(n);
        for (i, x) in p.reference_position[..n].iter().enumerate() {
            at.insert(cell(*x), i);
        }
        let mut stencils: [Vec<[usize; 5]>; 2] = [Vec::new(), Vec::new()];
        for (i, x) in p.reference_position[..n].iter().enumerate() {
            let (cx, cy) = cell(*x);
            for (d, (dx, dy)) in [(1, 0), (0, 1)].into_iter().enumerate() {
                let mut line = [0; 5];
                // Within one material: a field that jumps at an interface (the excess pore
                // pressure at the top of the rock, the horizontal stress) is not a checkerboard.
                let material = p.material[i];
                let complete = (-2..=2i64).all(|k| {
                    at.get(&(cx + k * dx, cy + k * dy))
                        .filter(|&&j| p.material[j] == material)
                        .map(|&j| line[(k + 2) as usize] = j)
                        .is_some()
                });
                if complete {
                    stencils[d].push(line);
                }
            }
        }
        LatticeStencils { stencils }
    }

    /// Number of complete stencils.
    pub fn len(&self) -> usize {
        self.stencils[0].len() + self.stencils[1].len()
    }

    /// True when no particle has a complete stencil.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The alternating and total energy of the field `f` (one value per real particle),
    /// weighted by the particle volumes of `p`.
    pub fn energy(&self, p: &Particles, f: impl Fn(usize) -> f64) -> AlternatingEnergy {
        let mut e = AlternatingEnergy::default();
        for (d, stencils) in self.stencils.iter().enumerate() {
            for s in stencils {
                let (v, c) = (p.volume[s[2]], f(s[2]));
                let a = (f(s[0]) - 4.0 * f(s[1]) + 6.0 * c - 4.0 * f(s[3]) + f(s[4])) / 16.0;
                e.alternating[d] += v * a * a;
                e.total[d] += v * c * c;
            }
        }
        e
    }
}

/// The checkerboard content of the velocity, the shear stress and the excess pore pressure,
/// summed over the samples of the dynamic stages (every `interval` seconds), with the lattice
/// located at the start of each dynamic stage.
#[derive(Debug, Clone, Default)]
pub struct CheckerboardRecorder {
    /// Sampling interval, s.
    pub interval: f64,
    /// Both velocity components, m²/s² · m².
    pub velocity: AlternatingEnergy,
    /// The shear stress σ'_xy, Pa² · m².
    pub shear_stress: AlternatingEnergy,
    /// The excess pore pressure of the saturated particles, Pa² · m² (others count as 0).
    pub excess_pore_pressure: AlternatingEnergy,
    stencils: Option<LatticeStencils>,
    next: f64,
}

impl CheckerboardRecorder {
    /// A recorder sampling every `interval` seconds.
    pub fn new(interval: f64) -> Self {
        CheckerboardRecorder {
            interval,
            ..Default::default()
        }
    }
}

impl Observer for CheckerboardRecorder {
    fn stage_started(
        &mut self,
        model: &Model,
        _index: usize,
        stage: &Stage,
    ) -> Result<(), ObserverError> {
        self.stencils = matches!(stage.kind, StageKind::Dynamic { .. })
            .then(|| LatticeStencils::new(&model.particles, model.spacing()));
        self.next = 0.0;
        Ok(())
    }

    fn observe(&mut self, view: &StepView<'_>) -> Result<(), ObserverError> {
        let Some(stencils) = &self.stencils else {
            return Ok(());
        };
        if view.stage_time + 0.5 * view.dt < self.next {
            return Ok(());
        }
        self.next += self.interval;
        let p = &view.model.particles;
        self.velocity.add(stencils.energy(p, |i| p.velocity[i].x));
        self.velocity.add(stencils.energy(p, |i| p.velocity[i].y));
        self.shear_stress
            .add(stencils.energy(p, |i| p.stress[i].xy));
        self.excess_pore_pressure.add(stencils.energy(p, |i| {
            if p.hydraulic[i] == Hydraulic::Saturated {
                p.pore_pressure[i] - p.pore_pressure_ref[i]
            } else {
                0.0
            }
        }));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use geosph_core::Sym3;
    use geosph_materials::AnyState;

    fn lattice(nx: usize, ny: usize, dx: f64) -> Particles {
        let mut p = Particles::default();
        for j in 0..ny {
            for i in 0..nx {
                let x = Vec2::new(i as f64 * dx, j as f64 * dx);
                p.push(x, 1.0, 1.0, 0, Sym3::ZERO, AnyState::LinearElastic(()));
            }
        }
        p.n_real = p.len();
        p
    }

    #[test]
    fn the_alternating_mode_is_all_checkerboard_and_a_long_wave_almost_none() {
        let (nx, ny, dx) = (6, 40, 0.5);
        let p = lattice(nx, ny, dx);
        let s = LatticeStencils::new(&p, dx);
        // Every particle of a 6 x 40 lattice has a complete vertical stencil except the two
        // rows at each end, and a complete horizontal one only in the two middle columns.
        assert_eq!(s.len(), nx * (ny - 4) + 2 * ny);
        let row = |i: usize| (p.reference_position[i].y / dx).round() as i64;
        let alternating = s.energy(&p, |i| if row(i) % 2 == 0 { 1.0 } else { -1.0 });
        assert!((alternating.content() - 1.0).abs() < 1e-12);
        // A wave twenty particles long: (k dx)^4/16 = 6.1e-3 of the amplitude, 3.7e-5 of the
        // energy (times the share of stencils that run along the wave).
        let k = 2.0 * std::f64::consts::PI / (20.0 * dx);
        let wave = s.energy(&p, |i| (k * p.reference_position[i].y).sin());
        assert!(wave.content() < 4e-5, "{}", wave.content());
        // A uniform or linear field has none.
        let linear = s.energy(&p, |i| 3.0 + p.reference_position[i].y);
        assert!(linear.content() < 1e-28, "{}", linear.content());
    }
}
