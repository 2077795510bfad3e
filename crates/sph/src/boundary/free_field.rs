//! Free-field lateral boundaries (theory.md 6.3, seed eqs. 22–23).
//!
//! Two 1D soil columns ([`crate::free_field_column::FreeFieldColumn`]), built from the layering at the left and right
//! edges of the model, run alongside the main model with the same time step, the same
//! constitutive models and a compliant base. Their row-averaged response
//! ([`FreeFieldProfile`]: dynamic stress increment, velocity, pore pressure) is imposed on the
//! main model's lateral dummies by [`FreeFieldSide`]:
//!
//! `σ_b = σ_b,s + σ_fd ∓ [ρ C_p (v_b,x − v_f,x) on xx; ρ C_s (v_b,y − v_f,y) on xy]`
//!
//! (minus on the right side, plus on the left, in global components; theory.md 6.3 table), with
//! `v_b` the velocity of the model's outermost particle at the dummy's elevation and the
//! impedances ρ C_p, ρ C_s of that particle's skeleton in its current state. Where the model
//! moves like the free field the sides carry exactly the free-field stress; waves scattered by
//! the model give a velocity difference that the dashpots absorb (Lysmer & Kuhlemeyer 1969).
//! The dummies move with the edge of the model, not with the free field, and hold the free
//! field's pore pressure (drained or impermeable as the case says). During static stages the
//! sides behave as the walls they wrap ([`super::staged::Staged`]).

use super::compliant_base::total_stress;
use super::staged::DynamicSide;
use super::walls::{Side, Wall};
use super::{Assignment, BoundaryCondition, BoundaryContext};
use crate::particles::{Hydraulic, Particles};
use geosph_core::persist::{DecodeError, Decoder, Encoder};
use geosph_core::vec2::Mat2;
use geosph_core::{Sym3, Vec2};

/// Row-averaged response of a free-field column at the current time level.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FreeFieldProfile {
    /// Which side of the main model the column serves.
    pub side: Option<Side>,
    /// Mean elevation of each row, m (increasing).
    pub y: Vec<f64>,
    /// Dynamic total-stress increment σ_f − σ_f,s of each row (tension positive), Pa.
    pub stress_increment: Vec<Sym3>,
    /// Integer-time velocity of each row, m/s.
    pub velocity: Vec<Vec2>,
    /// Pore pressure of each row, Pa.
    pub pore_pressure: Vec<f64>,
}

impl FreeFieldProfile {
    /// Interpolation weights (row, next row, fraction) at elevation `y` (clamped at the ends).
    fn locate(&self, y: f64) -> (usize, usize, f64) {
        let n = self.y.len();
        if n == 0 {
            return (0, 0, 0.0);
        }
        if y <= self.y[0] {
            return (0, 0, 0.0);
        }
        if y >= self.y[n - 1] {
            return (n - 1, n - 1, 0.0);
        }
        let k = self
            .y
            .partition_point(|&v| v <= y)
            .saturating_sub(1)
            .min(n - 2);
        let f = (y - self.y[k]) / (self.y[k + 1] - self.y[k]);
        (k, k + 1, f.clamp(0.0, 1.0))
    }

    /// Stress increment, integer velocity and pore pressure at elevation `y` (linear between
    /// rows, theory.md 6.3).
    pub fn at(&self, y: f64) -> (Sym3, Vec2, f64) {
        if self.y.is_empty() {
            return (Sym3::ZERO, Vec2::ZERO, 0.0);
        }
        let (a, b, f) = self.locate(y);
        (
            self.stress_increment[a] * (1.0 - f) + self.stress_increment[b] * f,
            self.velocity[a] * (1.0 - f) + self.velocity[b] * f,
            self.pore_pressure[a] * (1.0 - f) + self.pore_pressure[b] * f,
        )
    }
}

/// The response of the free-field columns that the model's lateral sides see at one time level
/// (none for a model without free-field sides, or for a column itself).
#[derive(Debug, Clone, Copy, Default)]
pub struct SideProfiles<'a> {
    /// Profile of the left column.
    pub left: Option<&'a FreeFieldProfile>,
    /// Profile of the right column.
    pub right: Option<&'a FreeFieldProfile>,
}

impl<'a> SideProfiles<'a> {
    /// The profile seen by `side` (lateral sides only).
    pub fn of(&self, side: Side) -> Option<&'a FreeFieldProfile> {
        match side {
            Side::Left => self.left,
            Side::Right => self.right,
            Side::Base => None,
        }
    }
}

/// A free-field side: the dynamic part of a lateral side that is a wall in static stages.
#[derive(Debug, Clone)]
pub struct FreeFieldSide {
    spacing: f64,
    /// Outermost real particle at the elevation of each dummy, fixed at the switch.
    edge: Vec<Option<u32>>,
    /// Total stress of each dummy at the switch (σ_b,s).
    static_stress: Vec<Sym3>,
}

impl FreeFieldSide {
    /// A free-field side of `n` dummies for particles of spacing `spacing`, m.
    pub fn new(n: usize, spacing: f64) -> Self {
        FreeFieldSide {
            spacing,
            edge: vec![None; n],
            static_stress: vec![Sym3::ZERO; n],
        }
    }
}

/// Outward normal +x on the right side, −x on the left (theory.md 6.3 table): the sign of the
/// dashpot terms in global components.
fn dashpot_sign(side: Side) -> f64 {
    if side == Side::Right { -1.0 } else { 1.0 }
}

/// ρ C_p and ρ C_s of the soil skeleton at real particle `a` in its current state, Pa·s/m
/// (theory.md 6.3, decision 46). Evaluated every step: when the soil softens (a liquefying
/// sand's G falls with p'), so does the impedance of the medium the boundary is cut through,
/// and a dashpot frozen at its small-strain value would tie the edge to the free field instead
/// of absorbing. C_p is the skeleton's also where the soil is saturated: with the water's
/// stiffness in it (the undrained speed, eq. 28) the normal dashpot resisted any slow lateral
/// drift of the edge from the free field with ρ C_u ≈ 2 MPa·s/m, 100 kPa for 5 cm/s, which a
/// liquefied layer cannot carry: the pressure built up at the side and squeezed the layer into
/// the model (the lateral spread's left side at 2.5 m: the edge's upper sand moved 4.4 m against
/// 2.3 m a plateau's width inside). The water-borne P wave is then only partly absorbed.
fn impedance(particles: &Particles, ctx: &BoundaryContext<'_>, a: usize) -> (f64, f64) {
    let mat = &ctx.materials[particles.material[a] as usize];
    let rho = particles.density[a];
    let m = mat.moduli(&particles.stress[a], &particles.model_state[a]);
    (
        rho * (m.constrained() / rho).sqrt(),
        rho * (m.shear / rho).sqrt(),
    )
}

impl DynamicSide for FreeFieldSide {
    fn describe(&self, wall: &str) -> String {
        format!("free-field side (static: {wall})")
    }

    fn switch(&mut self, wall: &Wall, particles: &Particles, ctx: &BoundaryContext<'_>) {
        let line = wall.line();
        let inward = if wall.side() == Side::Right {
            -1.0
        } else {
            1.0
        };
        for (k, b) in wall.particles().enumerate() {
            let y = particles.position[b].y;
            let point = Vec2::new(line + inward * 0.5 * self.spacing, y);
            let a = Wall::nearest_real(particles, ctx, point);
            self.edge[k] = a.map(|a| a as u32);
            self.static_stress[k] = total_stress(particles, b);
        }
    }

    /// The dummies carry the static stress, the free field's stress increment and the dashpots
    /// on the velocity difference between the edge and the free field (seed eqs. 22–23). Their
    /// velocity is the edge particle's: the free field acts through the stress only, so the
    /// edge is not dragged along with it (dummies moving with the free field would be a
    /// partly prescribed-velocity wall, which reflects the waves the model scatters).
    fn assign(
        &mut self,
        wall: &Wall,
        particles: &mut Particles,
        correction: &mut [Mat2],
        ctx: &BoundaryContext<'_>,
        what: Assignment,
    ) {
        let side = wall.side();
        let Some(profile) = ctx.free_field.of(side) else {
            return;
        };
        let sign = dashpot_sign(side);
        for (k, b) in wall.particles().enumerate() {
            let Some(a) = self.edge[k].map(|a| a as usize) else {
                continue;
            };
            match what {
                Assignment::Integer { .. } => {
                    let y = particles.position[b].y;
                    let (sfd, vf, pf) = profile.at(y);
                    let vb = particles.velocity[a];
                    let (zp, zs) = impedance(particles, ctx, a);
                    let mut total = self.static_stress[k] + sfd;
                    total.xx += sign * zp * (vb.x - vf.x);
                    total.xy += sign * zs * (vb.y - vf.y);
                    particles.stress[b] = total + Sym3::iso(pf);
                    particles.pore_pressure[b] = pf;
                    particles.velocity[b] = vb;
                    particles.density[b] = particles.density[a];
                    correction[b] = correction[a].reflect_shear();
                    // The sides hold the pore pressure of the free field; water flows through
                    // them only when the case drains that side (theory.md 2.9).
                    particles.hydraulic[b] = match (particles.hydraulic[a], wall.is_drained()) {
                        (Hydraulic::Saturated, true) => Hydraulic::Drained,
                        (Hydraulic::Saturated, false) => Hydraulic::Impermeable,
                        _ => Hydraulic::Dry,
                    };
                }
                Assignment::Half { .. } => {
                    particles.velocity_half[b] = particles.velocity_half[a];
                }
            }
        }
    }

    fn save_state(&self, e: &mut Encoder) {
        e.put(&self.edge);
        e.put(&self.static_stress);
    }

    fn restore_state(
        &mut self,
        d: &mut Decoder<'_>,
        n: usize,
        n_particles: usize,
    ) -> Result<(), DecodeError> {
        self.edge = d.column("free-field edge particles", n)?;
        super::check_indices("free-field edge particles", &self.edge, n_particles)?;
        self.static_stress = d.column("free-field static stress", n)?;
        Ok(())
    }
}
