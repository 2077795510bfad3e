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
//!
//! The whole equation is here: [`prepare`] computes the per-particle inputs of the pair loop
//! once per step into [`MomentumScratch`] (σL, the artificial stress R and its flag, the sound
//! speed of the viscosity), and [`accelerations`] runs the one fused pair loop (the measured hot
//! path: every pair term is added inside it). A new pair term adds its per-particle input to
//! the scratch and [`prepare`], its pair contribution to the loop, and its coefficient to
//! [`StabilisationParams`].
//!
//! The velocity diffusion of theory.md 3.3 (coefficient δ_v) is one more pair term,
//! `δ_v h Σ_j V_j (ρ̄_ij/ρ_i) c̄_ij [2(v_j − v_i) − (G_i + G_j) x_ji] F_ij`, with `G` the
//! corrected gradient of the integer-time velocity and `F_ij = x_ji·∇_iW_ij/|x_ji|²`: the
//! bracket vanishes for a linear velocity field, so rigid motion, uniform strain rates and long
//! waves are left almost alone (the residual is a fourth derivative, `O((k Δx)^4)`), while the
//! particle-to-particle mode, to which `G` is blind, is damped at the full rate of a viscous
//! Laplacian. The pair force is antisymmetric: linear momentum is conserved.

use crate::kernel::CubicSpline;
use crate::material::Material;
use crate::neighbours::PairList;
use crate::particles::Particles;
use crate::stabilisation::{
    ArtificialStressKernel, PlaneTensor, StabilisationParams, Viscosity, artificial_stress,
};
use crate::stage::{Models, StepMode};
use geosph_core::vec2::Mat2;
use geosph_core::{Sym3, Vec2};
use rayon::prelude::*;

/// Per-particle inputs of the momentum pair loop (all particles, real and boundary), computed
/// by [`prepare`] once per step and kept between steps to avoid reallocation.
#[derive(Debug, Default)]
pub(crate) struct MomentumScratch {
    /// `σ L` per particle (total stress times correction matrix, in-plane).
    pub(crate) stress_correction: Vec<Mat2>,
    /// Artificial stress R, in-plane block.
    pub(crate) artificial_stress: Vec<PlaneTensor>,
    /// True where the artificial stress is not zero.
    pub(crate) artificial_stress_active: Vec<bool>,
    /// Skeleton P-wave speed, m/s (also the CFL speed of dry particles).
    pub(crate) sound_speed: Vec<f64>,
    /// Gradient of the integer-time velocity at `x^n` of the real particles over their real
    /// neighbours (filled only when the velocity is diffused, theory.md 3.3), 1/s.
    pub(crate) velocity_gradient: Vec<Option<Mat2>>,
}

impl MomentumScratch {
    /// Scratch for `n` particles.
    pub(crate) fn new(n: usize) -> Self {
        MomentumScratch {
            stress_correction: vec![Mat2::ZERO; n],
            artificial_stress: vec![PlaneTensor::default(); n],
            artificial_stress_active: vec![false; n],
            sound_speed: vec![0.0; n],
            velocity_gradient: Vec::new(),
        }
    }

    /// Skeleton P-wave speed of each particle at the last evaluation, m/s.
    pub(crate) fn sound_speed(&self) -> &[f64] {
        &self.sound_speed
    }

    /// Bytes held by the arrays.
    pub(crate) fn bytes(&self) -> usize {
        use crate::capacity_bytes as c;
        c(&self.stress_correction)
            + c(&self.artificial_stress)
            + c(&self.artificial_stress_active)
            + c(&self.sound_speed)
            + c(&self.velocity_gradient)
    }
}

/// Total stress, `σ L`, artificial stress and sound speed of every particle (step 3 of
/// theory.md 4.1): the sound speed is the stand-in's in a stage that loads through the elastic
/// stand-ins (theory.md 7.2).
pub(crate) fn prepare(
    scratch: &mut MomentumScratch,
    p: &Particles,
    materials: &[Material],
    correction: &[Mat2],
    mode: &StepMode,
) {
    let eps = mode.stabilisation.artificial_stress;
    let stand_in = mode.models == Models::StandIn;
    scratch
        .artificial_stress
        .par_iter_mut()
        .zip(scratch.artificial_stress_active.par_iter_mut())
        .zip(scratch.sound_speed.par_iter_mut())
        .zip(scratch.stress_correction.par_iter_mut())
        .with_min_len(crate::PAR_MIN_LEN)
        .enumerate()
        .for_each(|(i, (((r, active), c), sl))| {
            let s = p.stress[i] - Sym3::iso(p.pore_pressure[i]);
            *sl = stress_times_correction(&s, &correction[i]);
            *r = PlaneTensor::from_sym3(&artificial_stress(s, p.density[i], eps));
            *active = !r.is_zero();
            let m = &materials[p.material[i] as usize];
            *c = if stand_in {
                m.initialisation_p_wave_speed(&p.stress[i], &p.model_state[i], p.density[i])
            } else {
                m.p_wave_speed(&p.stress[i], &p.model_state[i], p.density[i])
            };
        });
}

/// The accelerations of the real particles (eqs. 18–19) into `p.acceleration[..n_real]`, from
/// the scratch that [`prepare`] filled: the acceleration column is written in place, since the
/// pass reads other columns only.
pub(crate) fn accelerations(
    p: &mut Particles,
    scratch: &MomentumScratch,
    pairs: &PairList,
    kernel: &CubicSpline,
    spacing: f64,
    gravity: f64,
    mode: &StepMode,
) {
    let n_real = p.n_real;
    let inputs = MomentumInputs {
        velocity_gradient: &scratch.velocity_gradient,
        pairs,
        position: &p.position,
        kernel,
        volume: &p.volume,
        density: &p.density,
        velocity: &p.velocity,
        stress_correction: &scratch.stress_correction,
        artificial_stress: &scratch.artificial_stress,
        artificial_stress_active: &scratch.artificial_stress_active,
        sound_speed: &scratch.sound_speed,
        h: kernel.h(),
        stabilisation: mode.stabilisation,
        as_kernel: ArtificialStressKernel::new(kernel, spacing),
        gravity: Vec2::new(0.0, -gravity),
        damping: mode.damping,
        external_force: &p.external_force,
    };
    pair_sums(&inputs, &mut p.acceleration[..n_real]);
}

/// Read-only inputs of the momentum equation (all particles, real and boundary).
struct MomentumInputs<'a> {
    /// Pairs of the real particles at this step.
    pairs: &'a PairList,
    /// Positions (all particles), m.
    position: &'a [Vec2],
    /// Kernel.
    kernel: &'a crate::kernel::CubicSpline,
    /// Volumes, m².
    volume: &'a [f64],
    /// Densities, kg/m³.
    density: &'a [f64],
    /// Integer-time velocities (artificial viscosity, damping), m/s.
    velocity: &'a [Vec2],
    /// Total stress times correction matrix, `σ L` (in-plane, row-major), Pa·(–).
    stress_correction: &'a [Mat2],
    /// Artificial stress R (eq. 24), in-plane block.
    artificial_stress: &'a [PlaneTensor],
    /// True where R is not zero (the particle is in tension).
    artificial_stress_active: &'a [bool],
    /// Skeleton P-wave speed of each particle for the viscosity, m/s.
    sound_speed: &'a [f64],
    /// Smoothing length, m.
    h: f64,
    /// Stabilisation coefficients.
    stabilisation: StabilisationParams,
    /// Artificial-stress kernel constants.
    as_kernel: ArtificialStressKernel,
    /// Body force per unit mass, m/s².
    gravity: Vec2,
    /// Velocity-proportional damping coefficient c_d, 1/s.
    damping: f64,
    /// External forces per unit thickness (surface loads), N/m.
    external_force: &'a [Vec2],
    /// Gradient of the integer-time velocity of the real particles over their real neighbours
    /// (read only when the velocity diffusion is on), 1/s.
    velocity_gradient: &'a [Option<Mat2>],
}

/// `σ L` for the in-plane block of `sigma`: precomputed once per particle so that each pair
/// costs one matrix-vector product per side.
#[inline]
fn stress_times_correction(sigma: &Sym3, l: &Mat2) -> Mat2 {
    let (a, b, c) = (sigma.xx, sigma.xy, sigma.yy);
    let l = &l.m;
    Mat2 {
        m: [
            [a * l[0][0] + b * l[1][0], a * l[0][1] + b * l[1][1]],
            [b * l[0][0] + c * l[1][0], b * l[0][1] + c * l[1][1]],
        ],
    }
}

/// Writes the acceleration of each real particle into `out` (length `n_real`): the one fused
/// pair loop.
fn pair_sums(inp: &MomentumInputs<'_>, out: &mut [Vec2]) {
    let use_as = inp.stabilisation.artificial_stress != 0.0;
    let viscosity = Viscosity::new(&inp.stabilisation, inp.h);
    let diffusion = inp.stabilisation.velocity_diffusion * inp.h;
    let diffuse = diffusion > 0.0;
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
            let mut diffusion_part = Vec2::ZERO;
            // Only between real particles (operators::real_velocity_gradient).
            let gi = if diffuse {
                inp.velocity_gradient[i]
            } else {
                None
            };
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
                if let (Some(gi), Some(Some(gj))) = (gi, inp.velocity_gradient.get(j)) {
                    let xji = -p.xij;
                    let bracket = (inp.velocity[j] - vi) * 2.0 - gi.mul_vec(xji) - gj.mul_vec(xji);
                    let weight = vj * 0.5 * (rho_i + rho_j) * 0.5 * (ci + inp.sound_speed[j]);
                    diffusion_part += bracket * (-p.factor * weight);
                }
            }
            let load = inp.external_force[i] * (1.0 / (rho_i * inp.volume[i]));
            *a = (stress_part + diffusion_part * diffusion) * (1.0 / rho_i)
                + stab_part
                + inp.gravity
                - vi * inp.damping
                + load;
        });
}
