//! Compliant base (theory.md 6.4, seed eqs. 24–25): during dynamic stages the base dummies carry
//! the static stress of the end of the static stage plus the stress of an elastic half-space
//! excited by the incident wave,
//!
//! `σ_xy = ρ_r C_s (v_b,x − 2 v_in,x)`, `σ_yy = ρ_r C_p (v_b,y − 2 v_in,y)` (tension positive),
//!
//! so twice the incident velocity drives the soil and the dashpots ρ_r C_s, ρ_r C_p absorb the
//! downgoing waves (Joyner & Chen 1975; the seed's shear dashpot typo ρ C_p fixed, decision 26).
//! The horizontal and out-of-plane normal stresses follow the changes of the soil above them
//! (`σ_r − σ_r,s`). `v_b` is the velocity of the real particle of the bottom row above each
//! dummy; the dummies move with it. During static stages the base behaves as the wall it wraps
//! ([`super::staged::Staged`]).
//!
//! The two prescribed components are not given to every dummy alike: (63) is the stress *on the
//! base line*, and a dummy at depth `d` below it takes the antisymmetric image
//! `2 σ_base − σ_m` of the soil's change at its mirror point `d` above the line (theory.md 6.4,
//! decision 66). The dynamic stress is then continuous and linear through the base, as the
//! corrected sums need it to be: a layer of dummies all carrying the line's value is a jump
//! one particle below the bottom row, which loads the rows above unevenly and feeds the
//! particle-to-particle mode; in the V1 column that cost 4–16 % of the resonance peaks.
//!
//! The particles above and the mirror partners are found once, at the switch into the dynamic
//! stage, so that each static reference and its current value always belong to the same particle.

use super::staged::DynamicSide;
use super::walls::Wall;
use super::{Assignment, BoundaryCondition, BoundaryContext};
use crate::particles::{Hydraulic, Particles};
use geosph_core::persist::{DecodeError, Decoder, Encoder};
use geosph_core::vec2::Mat2;
use geosph_core::{Sym3, Vec2};
use geosph_motion::{Component, Motion, VelocityHistory};

/// Elastic half-space under the model (the bedrock), SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfSpace {
    /// Density ρ_r, kg/m³.
    pub density: f64,
    /// Shear-wave speed C_s, m/s.
    pub s_wave_speed: f64,
    /// Compressional-wave speed C_p, m/s.
    pub p_wave_speed: f64,
}

/// The compliant base: the dynamic part of a base that is a wall in static stages.
#[derive(Debug, Clone)]
pub struct CompliantBase {
    half_space: HalfSpace,
    incident: Option<(Motion, Component)>,
    spacing: f64,
    /// Real particle above each dummy (bottom row), fixed at the switch.
    above: Vec<Option<u32>>,
    /// Total stress of each dummy at the switch (σ_b,s).
    static_stress: Vec<Sym3>,
    /// Total stress of the particle above at the switch (σ_r,s).
    static_above: Vec<Sym3>,
    /// Real particle at each dummy's mirror point above the base line, fixed at the switch.
    mirror: Vec<Option<u32>>,
    /// Total stress of the mirror partner at the switch.
    static_mirror: Vec<Sym3>,
}

impl CompliantBase {
    /// A compliant base of `n` dummies on the half-space `half_space`, driven by the incident
    /// velocity `incident`; `spacing` is the particle spacing Δx.
    pub fn new(
        n: usize,
        half_space: HalfSpace,
        incident: Option<(Motion, Component)>,
        spacing: f64,
    ) -> Self {
        CompliantBase {
            half_space,
            incident,
            spacing,
            above: vec![None; n],
            static_stress: vec![Sym3::ZERO; n],
            static_above: vec![Sym3::ZERO; n],
            mirror: vec![None; n],
            static_mirror: vec![Sym3::ZERO; n],
        }
    }

    fn incident_velocity(&self, t: f64) -> Vec2 {
        match &self.incident {
            None => Vec2::ZERO,
            Some((m, Component::Horizontal)) => Vec2::new(m.velocity(t), 0.0),
            Some((m, Component::Vertical)) => Vec2::new(0.0, m.velocity(t)),
        }
    }
}

/// The dashpot number `C_b` of the compliant base's time-step limit
/// `Δt ≤ C_b ρ Δx / (ρ_r max(C_p, C_s))` (theory.md 4.2): the dashpots act on the bottom row through the
/// predicted velocity of step 1 of 4.1, an explicit damping that is stable only while it takes
/// out less than about the whole velocity of that row in one step.
pub const DASHPOT_NUMBER: f64 = 0.5;

/// The compliant base's time-step limit `C_b ρ Δx / (ρ_r max(C_p, C_s))` for a bottom-row
/// particle of density `density` (kg/m³) and the spacing `spacing` (m), s.
pub fn dashpot_time_step(half_space: &HalfSpace, density: f64, spacing: f64) -> f64 {
    // The stiffer of the two dashpots on the particle's mass per unit base length, ρ Δx.
    let z = half_space.density * half_space.p_wave_speed.max(half_space.s_wave_speed);
    DASHPOT_NUMBER * density * spacing / z
}

/// Total stress σ' − p_w I of particle `i`.
#[inline]
pub(crate) fn total_stress(p: &Particles, i: usize) -> Sym3 {
    p.stress[i] - Sym3::iso(p.pore_pressure[i])
}

impl DynamicSide for CompliantBase {
    fn describe(&self, wall: &str) -> String {
        format!(
            "compliant base (half-space rho {:.0} kg/m³, Cs {:.1} m/s, Cp {:.1} m/s; static: {wall})",
            self.half_space.density, self.half_space.s_wave_speed, self.half_space.p_wave_speed,
        )
    }

    fn switch(&mut self, wall: &Wall, particles: &Particles, ctx: &BoundaryContext<'_>) {
        // Record the static stresses the dynamic part is added to.
        let line = wall.line();
        let dx_half = 0.5 * self.spacing;
        for (k, b) in wall.particles().enumerate() {
            let x = particles.position[b].x;
            let a = Wall::nearest_real(particles, ctx, Vec2::new(x, line + dx_half));
            self.above[k] = a.map(|a| a as u32);
            self.static_stress[k] = total_stress(particles, b);
            self.static_above[k] = a.map_or(Sym3::ZERO, |a| total_stress(particles, a));
            let depth = line - particles.position[b].y;
            // A dummy beyond the side of the model (the corner under a side wall) pairs with
            // the nearest real particle at its mirror height, the edge column's: the image the
            // side's own mirror would give.
            let m = Wall::nearest_real(particles, ctx, Vec2::new(x, line + depth));
            self.mirror[k] = m.map(|m| m as u32);
            self.static_mirror[k] = m.map_or(Sym3::ZERO, |m| total_stress(particles, m));
        }
    }

    fn assign(
        &mut self,
        wall: &Wall,
        particles: &mut Particles,
        correction: &mut [Mat2],
        _ctx: &BoundaryContext<'_>,
        what: Assignment,
    ) {
        let hs = self.half_space;
        let (zr, zs) = (hs.density * hs.p_wave_speed, hs.density * hs.s_wave_speed);
        for (k, b) in wall.particles().enumerate() {
            let Some(a) = self.above[k].map(|a| a as usize) else {
                continue;
            };
            match what {
                Assignment::Integer { stage_time } => {
                    let v_in = self.incident_velocity(stage_time);
                    let vb = particles.velocity[a];
                    let now = total_stress(particles, a);
                    let before = self.static_above[k];
                    let on_line = Sym3::new(
                        now.xx - before.xx,
                        zr * (vb.y - 2.0 * v_in.y),
                        now.zz - before.zz,
                        zs * (vb.x - 2.0 * v_in.x),
                    );
                    // The antisymmetric image through the base line of the prescribed
                    // components (module doc); a dummy without a mirror partner takes the
                    // line's value.
                    let dynamic = match self.mirror[k] {
                        Some(m) => {
                            let dm = total_stress(particles, m as usize) - self.static_mirror[k];
                            Sym3::new(
                                on_line.xx,
                                2.0 * on_line.yy - dm.yy,
                                on_line.zz,
                                2.0 * on_line.xy - dm.xy,
                            )
                        }
                        None => on_line,
                    };
                    let total = self.static_stress[k] + dynamic;
                    // The pore pressure of the dummy keeps the ghost role of an impermeable
                    // base (theory.md 6.4); the prescribed quantity is the total stress.
                    let p_b = particles.pore_pressure[b];
                    particles.stress[b] = total + Sym3::iso(p_b);
                    particles.velocity[b] = vb;
                    particles.density[b] = particles.density[a];
                    // Mirror image of the particle above, as for the static wall.
                    correction[b] = correction[a].reflect_shear();
                    if particles.hydraulic[a] == Hydraulic::Saturated {
                        particles.hydraulic[b] = Hydraulic::Impermeable;
                    }
                }
                Assignment::Half { .. } => {
                    particles.velocity_half[b] = particles.velocity_half[a];
                }
            }
        }
    }

    fn time_step_limit(&self, particles: &Particles) -> f64 {
        // The lightest bottom-row particle.
        self.above
            .iter()
            .flatten()
            .map(|&a| {
                dashpot_time_step(
                    &self.half_space,
                    particles.density[a as usize],
                    self.spacing,
                )
            })
            .fold(f64::INFINITY, f64::min)
    }

    fn save_state(&self, e: &mut Encoder) {
        e.put(&self.above);
        e.put(&self.static_stress);
        e.put(&self.static_above);
        e.put(&self.mirror);
        e.put(&self.static_mirror);
    }

    fn restore_state(
        &mut self,
        d: &mut Decoder<'_>,
        n: usize,
        n_particles: usize,
    ) -> Result<(), DecodeError> {
        self.above = d.column("compliant-base neighbours", n)?;
        super::check_indices("compliant-base neighbours", &self.above, n_particles)?;
        self.static_stress = d.column("compliant-base static stress", n)?;
        self.static_above = d.column("compliant-base static stress above", n)?;
        self.mirror = d.column("compliant-base mirror partners", n)?;
        super::check_indices("compliant-base mirror partners", &self.mirror, n_particles)?;
        self.static_mirror = d.column("compliant-base static stress of the mirror partners", n)?;
        Ok(())
    }
}
