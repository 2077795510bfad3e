//! SPH interpolation at arbitrary points (probes), theory.md eq. 3 with Shepard normalisation:
//! `f(x) ≈ Σ_j V_j f_j W(x − x_j) / Σ_j V_j W(x − x_j)` over the real particles in the support.
//! The normalisation makes the estimate exact for constant fields and usable at free surfaces,
//! where a probe sees only part of a kernel support.

use crate::model::Model;
use geosph_core::{Sym3, Vec2};

/// Interpolated state at a point.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    /// Displacement since the start of the stage, m.
    pub displacement: Vec2,
    /// Velocity, m/s.
    pub velocity: Vec2,
    /// Acceleration, m/s².
    pub acceleration: Vec2,
    /// Effective stress (total for dry materials), tension positive, Pa.
    pub stress: Sym3,
    /// Pore pressure, Pa.
    pub pore_pressure: f64,
    /// Excess pore pressure over the start of the stage, Pa.
    pub excess_pore_pressure: f64,
    /// Excess pore pressure ratio r_u = excess / σ'_v0 (interpolated excess over interpolated
    /// σ'_v0 of the saturated particles; 0 where there is none).
    pub ru: f64,
    /// Interpolated initial vertical effective stress σ'_v0 of the saturated particles, Pa
    /// (0 where there is none): the denominator of `ru`.
    pub vertical_stress_ref: f64,
    /// Porosity (–).
    pub porosity: f64,
    /// Number of particles that contributed.
    pub particles: usize,
}

impl Model {
    /// Interpolates the state at `point` from the real particles within the kernel support;
    /// `None` if there is none.
    pub fn sample(&self, point: Vec2) -> Option<Sample> {
        let p = &self.particles;
        let mut wsum = 0.0;
        let mut out = Sample::default();
        let mut count = 0;
        let (mut sv0, mut sat_w) = (0.0, 0.0);
        self.work
            .grid
            .for_each_within(&p.position, point, self.kernel.support(), |j, _, r| {
                if j >= p.n_real {
                    return;
                }
                let w = p.volume[j] * self.kernel.value(r);
                wsum += w;
                count += 1;
                out.displacement += p.displacement[j] * w;
                out.velocity += p.velocity[j] * w;
                out.acceleration += p.acceleration[j] * w;
                out.stress += p.stress[j] * w;
                out.pore_pressure += p.pore_pressure[j] * w;
                out.excess_pore_pressure += (p.pore_pressure[j] - p.pore_pressure_ref[j]) * w;
                out.porosity += p.porosity[j] * w;
                if p.hydraulic[j] == crate::particles::Hydraulic::Saturated {
                    sv0 += p.vertical_stress_ref[j] * w;
                    sat_w += w;
                }
            });
        if count == 0 || wsum <= 0.0 {
            return None;
        }
        let inv = 1.0 / wsum;
        out.displacement = out.displacement * inv;
        out.velocity = out.velocity * inv;
        out.acceleration = out.acceleration * inv;
        out.stress = out.stress * inv;
        out.pore_pressure *= inv;
        out.excess_pore_pressure *= inv;
        out.porosity *= inv;
        if sat_w > 0.0 && sv0 > 0.0 {
            out.vertical_stress_ref = sv0 / sat_w;
            out.ru = out.excess_pore_pressure / out.vertical_stress_ref;
        }
        out.particles = count;
        Some(out)
    }
}
