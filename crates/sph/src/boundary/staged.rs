//! A side that is a wall in static stages and a seismic boundary in dynamic ones (theory.md 4.3,
//! 6.2–6.4): the compliant base and the free-field sides share this wrapper, which owns the
//! static wall, switches at the first dynamic stage (when the dynamic condition records the
//! static state it adds its dynamic part to, theory.md eqs. 61 and 64) and moves the dummies
//! with their own velocity while shaking. A new seismic boundary implements [`DynamicSide`].

use super::walls::Wall;
use super::{Assignment, BoundaryCondition, BoundaryContext};
use crate::particles::Particles;
use crate::stage::StageKind;
use geosph_core::persist::{DecodeError, Decoder, Encoder};
use geosph_core::vec2::Mat2;
use std::ops::Range;

/// The dynamic part of a [`Staged`] side: what its dummies carry while shaking.
pub trait DynamicSide: Send + Sync + std::fmt::Debug {
    /// Short description; `wall` describes the static wall.
    fn describe(&self, wall: &str) -> String;

    /// The switch into shaking: records the static state of the dummies of `wall` (the
    /// particles and `ctx` of the last evaluation of the static stage).
    fn switch(&mut self, wall: &Wall, particles: &Particles, ctx: &BoundaryContext<'_>);

    /// Assigns the dummies of `wall` while shaking (see [`BoundaryCondition::assign`]).
    fn assign(
        &mut self,
        wall: &Wall,
        particles: &mut Particles,
        correction: &mut [Mat2],
        ctx: &BoundaryContext<'_>,
        what: Assignment,
    );

    /// The largest time step the dynamic side is stable with, s (see
    /// [`BoundaryCondition::time_step_limit`]); infinite by default.
    fn time_step_limit(&self, _particles: &Particles) -> f64 {
        f64::INFINITY
    }

    /// Writes what the switch recorded, for checkpoints.
    fn save_state(&self, e: &mut Encoder);

    /// Restores what [`DynamicSide::save_state`] wrote for `n` dummies of a model of
    /// `n_particles` particles.
    fn restore_state(
        &mut self,
        d: &mut Decoder<'_>,
        n: usize,
        n_particles: usize,
    ) -> Result<(), DecodeError>;
}

/// A wall in static stages, `D` in dynamic ones.
#[derive(Debug, Clone)]
pub struct Staged<D> {
    wall: Wall,
    dynamic: D,
    active: bool,
}

impl<D: DynamicSide> Staged<D> {
    /// The side over the dummies of `wall`, which becomes `dynamic` when shaking starts.
    pub fn new(wall: Wall, dynamic: D) -> Self {
        Staged {
            wall,
            dynamic,
            active: false,
        }
    }
}

/// Moves the particles `range` with their half-step velocity over `dt` (the dummies of a
/// seismic side move with the soil they are attached to).
pub(crate) fn drift(particles: &mut Particles, range: Range<usize>, dt: f64) {
    for b in range {
        let v = particles.velocity_half[b];
        particles.position[b] += v * dt;
        particles.displacement[b] += v * dt;
    }
}

impl<D: DynamicSide> BoundaryCondition for Staged<D> {
    fn describe(&self) -> String {
        self.dynamic.describe(&self.wall.describe())
    }

    fn particles(&self) -> Range<usize> {
        self.wall.particles()
    }

    fn begin_stage(&mut self, kind: &StageKind, particles: &Particles, ctx: &BoundaryContext<'_>) {
        self.wall.begin_stage(kind, particles, ctx);
        let dynamic = kind.is_dynamic();
        if dynamic && !self.active {
            self.dynamic.switch(&self.wall, particles, ctx);
        }
        self.active = dynamic;
    }

    fn assign(
        &mut self,
        particles: &mut Particles,
        correction: &mut [Mat2],
        ctx: &BoundaryContext<'_>,
        what: Assignment,
    ) {
        if self.active {
            self.dynamic
                .assign(&self.wall, particles, correction, ctx, what);
        } else {
            self.wall.assign(particles, correction, ctx, what);
        }
    }

    fn advance(&mut self, particles: &mut Particles, stage_time_mid: f64, dt: f64) {
        if self.active {
            drift(particles, self.wall.particles(), dt);
        } else {
            self.wall.advance(particles, stage_time_mid, dt);
        }
    }

    fn time_step_limit(&self, particles: &Particles) -> f64 {
        if self.active {
            self.dynamic.time_step_limit(particles)
        } else {
            f64::INFINITY
        }
    }

    fn save_state(&self, e: &mut Encoder) {
        self.wall.save_state(e);
        e.put(&self.active);
        self.dynamic.save_state(e);
    }

    fn restore_state(
        &mut self,
        d: &mut Decoder<'_>,
        n_particles: usize,
    ) -> Result<(), DecodeError> {
        self.wall.restore_state(d, n_particles)?;
        self.active = d.get()?;
        self.dynamic
            .restore_state(d, self.wall.particles().len(), n_particles)
    }
}
