//! Momentum equation of the mixture (theory.md 2.4, eqs. 18–19):
//!
//! `dv_i/dt = Σ_j V_j [ (σ_i L_i + σ_j L_j) ∇_i W_ij / ρ_i + C_ij ] + g − c_d v_i + f_i/m_i`,
//! `C_ij = ρ_j (−Π_ij I + f_ij^n (R_i + R_j)) ∇_i W_ij`,
//!
//! with σ the tension-positive total stress, both correction matrices applied to the gradient
//! with respect to `x_i` (decision log #4: the pair force is antisymmetric, linear momentum is
//! conserved), and the stabilisation terms on the uncorrected gradient. `c_d` is the mass
//! damping of the geostatic stage (theory.md 7.1; zero when shaking); `f_i` an external load
//! lumped on the particle.

use crate::neighbours::PairList;
use crate::stabilisation::{ArtificialStressKernel, PlaneTensor, StabilisationParams, Viscosity};
use geosph_core::vec2::Mat2;
use geosph_core::{Sym3, Vec2};
use rayon::prelude::*;

/// Read-only inputs of the momentum equation (all particles, real and boundary).
pub struct MomentumInputs<'a> {
    /// Pairs of the real particles at this step.
    pub pairs: &'a PairList,
    /// Positions (all particles), m.
    pub position: &'a [Vec2],
    /// Kernel.
    pub kernel: &'a crate::kernel::CubicSpline,
    /// Volumes, m².
    pub volume: &'a [f64],
    /// Densities, kg/m³.
    pub density: &'a [f64],
    /// Integer-time velocities (artificial viscosity, damping), m/s.
    pub velocity: &'a [Vec2],
    /// Total stress times correction matrix, `σ L` (in-plane, row-major), Pa·(–).
    pub stress_correction: &'a [Mat2],
    /// Artificial stress R (eq. 24), in-plane block.
    pub artificial_stress: &'a [PlaneTensor],
    /// True where R is not zero (the particle is in tension).
    pub artificial_stress_active: &'a [bool],
    /// Skeleton P-wave speed of each particle for the viscosity, m/s.
    pub sound_speed: &'a [f64],
    /// Smoothing length, m.
    pub h: f64,
    /// Stabilisation coefficients.
    pub stabilisation: StabilisationParams,
    /// Artificial-stress kernel constants.
    pub as_kernel: ArtificialStressKernel,
    /// Body force per unit mass, m/s².
    pub gravity: Vec2,
    /// Velocity-proportional damping coefficient c_d, 1/s.
    pub damping: f64,
    /// External forces per unit thickness (surface loads), N/m.
    pub external_force: &'a [Vec2],
}

/// `σ L` for the in-plane block of `sigma`: precomputed once per particle so that each pair
/// costs one matrix-vector product per side.
#[inline]
pub fn stress_times_correction(sigma: &Sym3, l: &Mat2) -> Mat2 {
    let (a, b, c) = (sigma.xx, sigma.xy, sigma.yy);
    let l = &l.m;
    Mat2 {
        m: [
            [a * l[0][0] + b * l[1][0], a * l[0][1] + b * l[1][1]],
            [b * l[0][0] + c * l[1][0], b * l[0][1] + c * l[1][1]],
        ],
    }
}

/// Writes the acceleration of each real particle into `out` (length `n_real`).
pub fn accelerations(inp: &MomentumInputs<'_>, out: &mut [Vec2]) {
    let use_as = inp.stabilisation.artificial_stress != 0.0;
    let viscosity = Viscosity::new(&inp.stabilisation, inp.h);
    out.par_iter_mut()
        .with_min_len(crate::PAR_MIN_LEN)
        .enumerate()
        .for_each(|(i, a)| {
            let ai = inp.stress_correction[i];
            let ri = inp.artificial_stress[i];
            let ri_active = inp.artificial_stress_active[i];
            let rho_i = inp.density[i];
            let ci = inp.sound_speed[i];
            let vi = inp.velocity[i];
            let mut stress_part = Vec2::ZERO;
            let mut stab_part = Vec2::ZERO;
            for p in inp.pairs.of(i, inp.position) {
                let j = p.j as usize;
                let vj = inp.volume[j];
                let g = p.grad;
                let f_i = ai.mul_vec(g);
                let f_j = inp.stress_correction[j].mul_vec(g);
                stress_part += (f_i + f_j) * vj;
                let rho_j = inp.density[j];
                let pi_ij = viscosity.pi(
                    vi - inp.velocity[j],
                    p.xij,
                    0.5 * (ci + inp.sound_speed[j]),
                    0.5 * (rho_i + rho_j),
                );
                let mut c = g * (-pi_ij);
                // Artificial stress only where one of the two particles is in tension: the
                // flag array is one byte per particle, so compressive neighbourhoods cost a
                // load and a well-predicted branch.
                if use_as && (ri_active || inp.artificial_stress_active[j]) {
                    let rj = inp.artificial_stress[j];
                    let f = inp.as_kernel.factor(inp.kernel.value(p.xij.norm()));
                    c += ri.sum_times(&rj, g) * f;
                }
                stab_part += c * (vj * rho_j);
            }
            let load = inp.external_force[i] * (1.0 / (rho_i * inp.volume[i]));
            *a = stress_part * (1.0 / rho_i) + stab_part + inp.gravity - vi * inp.damping + load;
        });
}
