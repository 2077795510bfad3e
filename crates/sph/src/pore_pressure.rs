//! The pore-pressure equation of the u–p formulation (theory.md 2.3, eq. 17; seed eq. 4):
//!
//! `dp_w/dt = K_w/n [ −Θ + (1/g) Σ V_j k̄_ij (a_j − a_i)·L_i∇_iW_ij + D_i(h) ]`,
//!
//! with the Darcy term written on the total head `h = p_w/γ_w + y` (the two brackets of seed
//! eq. 4, `D(p_w)/γ_w + D(y)`, are one operator on `h` because eq. 9 is linear in `f`; the
//! elevation part is scaled by ρ_w g / γ_w so that it vanishes in a model without gravity):
//!
//! `D_i(h) = (2/K_i) [ Σ_j V_j k̄_ij h_ji F_ij − k_i (∇h)_i · Σ_j V_j x_ji F_ij ]`,
//! `F_ij = x_ji·∇_iW_ij / |x_ji|²`, `k̄_ij = 2 k_i k_j / (k_i + k_j)` (eq. 9).
//!
//! A hydrostatic field has a uniform head, so every pair difference vanishes and the rate is
//! zero to round-off (theory.md V0). Neighbours without pore water (dry materials, impermeable
//! boundaries) take the ghost head `h_j = h_i` (theory.md 2.8): no flow across the pair, while
//! they still count in `K_i`, `L_i` and the correction sum.

use crate::material::{
    Material, SurfaceExchange, Water, pore_pressure_diffusivity, undrained_p_wave_speed,
};
use crate::neighbours::PairList;
use crate::operators::{Kinematics, invert_correction};
use crate::particles::{Hydraulic, Particles};
use crate::workspace::Workspace;
use geosph_core::Vec2;
use geosph_core::vec2::Mat2;
use rayon::prelude::*;

/// Read-only inputs of the pore-pressure rate.
pub(crate) struct PorePressureInputs<'a> {
    /// Pairs of the real particles at this step.
    pub pairs: &'a PairList,
    /// Volumes, m².
    pub volume: &'a [f64],
    /// Positions (elevation = y), m.
    pub position: &'a [Vec2],
    /// Pore pressures, Pa.
    pub pore_pressure: &'a [f64],
    /// Hydraulic role of each particle.
    pub hydraulic: &'a [Hydraulic],
    /// Material index of each particle (the diffusion acts within one material).
    pub material: &'a [u16],
    /// Hydraulic conductivity of each particle (0 where dry), m/s.
    pub permeability: &'a [f64],
    /// Porosity of each particle.
    pub porosity: &'a [f64],
    /// Correction matrices L.
    pub correction: &'a [Mat2],
    /// Laplacian normalisation K_i (real particles).
    pub laplacian_norm: &'a [f64],
    /// Velocity gradient of each real particle (its divergence Θ is the volumetric strain rate,
    /// expansion positive, 1/s).
    pub kinematics: &'a [Kinematics],
    /// Accelerations a^n of the real particles, m/s².
    pub acceleration: &'a [Vec2],
    /// Water bulk modulus K_w, Pa.
    pub bulk_modulus: f64,
    /// Water unit weight γ_w, N/m³.
    pub unit_weight: f64,
    /// Gravitational acceleration g, m/s².
    pub gravity: f64,
    /// ρ_w g / γ_w: 1 normally; 0 in a model without gravity, where the head is p_w/γ_w only.
    pub elevation_factor: f64,
    /// Include the inertial seepage term.
    pub inertial: bool,
    /// Coefficient δ_p of the pore-pressure diffusion of eq. 26 (0: off).
    pub diffusion: f64,
    /// Smoothing length h, m.
    pub h: f64,
    /// Gradient of the total head of each real particle over its diffusion neighbours (only
    /// read when `diffusion` is on; `None` where it has none), 1.
    pub head_gradient: &'a [Option<Vec2>],
    /// Coefficient of the diffusion at each real particle ([`diffusion_deficit`]; only read
    /// when `diffusion` is on), m²/s.
    pub diffusion_coefficient: &'a [f64],
    /// Skeleton P-wave speed of each particle, m/s (with the water's stiffness it gives c_φ
    /// of eq. 26).
    pub sound_speed: &'a [f64],
    /// Density of each particle (mixture), kg/m³.
    pub density: &'a [f64],
    /// Shepard sum of each particle (free-surface detection, 1.4).
    pub kernel_sum: &'a [f64],
    /// Drained free surfaces exchange water through a Darcy link
    /// ([`SurfaceExchange::Darcy`]): their particles' own rates are used.
    pub surface_link: bool,
}

/// Writes dp_w/dt (Pa/s) of each real particle into `out` (zero for non-saturated ones).
pub(crate) fn rates(inp: &PorePressureInputs<'_>, out: &mut [f64]) {
    out.par_iter_mut()
        .with_min_len(crate::PAR_MIN_LEN)
        .enumerate()
        .for_each(|(i, rate)| {
            if inp.hydraulic[i] != Hydraulic::Saturated {
                *rate = 0.0;
                return;
            }
            let ki = inp.permeability[i];
            let gw = inp.unit_weight;
            let ef = inp.elevation_factor;
            let head_i = inp.pore_pressure[i] / gw + ef * inp.position[i].y;
            let ai = inp.acceleration[i];
            let mut grad = Vec2::ZERO;
            let mut pair_sum = 0.0;
            let mut corr = Vec2::ZERO;
            let mut diffusion = 0.0;
            // A particle whose Darcy term is strong enough has no bracket to sum.
            let coefficient = if inp.diffusion > 0.0 {
                inp.diffusion_coefficient[i]
            } else {
                0.0
            };
            let gi = if coefficient > 0.0 {
                inp.head_gradient[i]
            } else {
                None
            };
            let n_real = inp.acceleration.len();
            // Σ V_j k̄ (a_j − a_i) ⊗ ∇_iW, contracted with L_i at the end.
            let mut inertial = Mat2::ZERO;
            for p in inp.pairs.of(i, inp.position) {
                let j = p.j as usize;
                let vj = inp.volume[j];
                let (head_j, kbar, flowing) = match inp.hydraulic[j] {
                    Hydraulic::Saturated | Hydraulic::Drained => {
                        let kj = inp.permeability[j];
                        let kbar = if ki + kj > 0.0 {
                            2.0 * ki * kj / (ki + kj)
                        } else {
                            0.0
                        };
                        (
                            inp.pore_pressure[j] / gw + ef * inp.position[j].y,
                            kbar,
                            true,
                        )
                    }
                    Hydraulic::Dry | Hydraulic::Impermeable => (head_i, ki, false),
                };
                let dh = head_j - head_i;
                // x_ji = −x_ij; F_ij = x_ji·∇_iW / |x_ji|² (> 0).
                // F_ij = −(dW/dr)/r exactly.
                let xji = -p.xij;
                let f = -p.factor;
                grad += p.grad * (vj * dh);
                pair_sum += vj * kbar * dh * f;
                corr += xji * (vj * f);
                if inp.inertial && flowing && j < inp.acceleration.len() {
                    inertial.add_outer(inp.acceleration[j] - ai, p.grad, vj * kbar);
                }
                // eq. 26 on the head, between diffusion neighbours (see `diffuses_with`) that
                // both have a gradient: the bracket vanishes for a linear head, so the
                // hydrostatic state and any uniform seepage are left alone, next to boundaries
                // and dry soil too.
                if let Some(gi) = gi
                    && diffuses_with(inp, i, j, n_real)
                    && let Some(gj) = inp.head_gradient[j]
                {
                    diffusion += vj * (2.0 * dh - (gi + gj).dot(xji)) * f;
                }
            }
            let li = &inp.correction[i];
            let grad_h = li.mul_vec(grad);
            let kn = inp.laplacian_norm[i];
            // With the Darcy link (`SurfaceExchange::Darcy`) a drained-surface particle's own
            // rate is used, and it exchanges water with its neighbours through the
            // pairwise (conservative) form of (9): its missing support is the surface, through
            // which the soil side carries no flux (what crosses it is handled in `advance`).
            // The corrected form is exact for a linear head but is not a flux balance there:
            // a uniform upward gradient would leave the particle's water budget unchanged.
            let at_surface = inp.surface_link && inp.kernel_sum[i] < FREE_SURFACE_KERNEL_SUM;
            let darcy = if at_surface {
                2.0 * pair_sum
            } else if kn > 0.0 {
                2.0 / kn * (pair_sum - ki * grad_h.dot(corr))
            } else {
                0.0
            };
            // The inertial seepage term is left out on the surface, where its one-sided sum
            // is not small (it drove the top row of V6 into ±0.4 m/s oscillations).
            let accel = if at_surface {
                0.0
            } else if inp.inertial && inp.gravity > 0.0 {
                let (m, l) = (&inertial.m, &li.m);
                (m[0][0] * l[0][0] + m[0][1] * l[0][1] + m[1][0] * l[1][0] + m[1][1] * l[1][1])
                    / inp.gravity
            } else {
                0.0
            };
            let n = inp.porosity[i].max(1e-6);
            let mut r = inp.bulk_modulus / n * (-inp.kinematics[i].divergence + accel + darcy);
            if gi.is_some() {
                r += coefficient * gw * diffusion;
            }
            *rate = r;
        });
}

/// Below this Shepard kernel sum a saturated particle counts as lying on a free surface (for
/// h = 1.2 Δx: 0.785 on a straight surface, 0.61 at a corner, 0.996 one row below, 1 inside).
pub(crate) const FREE_SURFACE_KERNEL_SUM: f64 = 0.85;

/// The coefficient of the pore-pressure diffusion at saturated particle `i`, m²/s: what the
/// Darcy term lacks of `δ_p h c_u`, with `c_u` the undrained P-wave speed (eq. 28), the speed of
/// the pressure waves of (17)–(18), whose stiffness is the water's (the mode damped is theirs,
/// and the skeleton's speed vanishes where the sand liquefies). (17)'s own Laplacian damps the
/// mode with the diffusivity `D = K_w k/(n γ_w)` of eq. 29 (the same pair sum), so a soil that is
/// permeable enough at this resolution is left to its physics (theory.md 3.3).
#[inline]
fn diffusion_deficit(inp: &PorePressureInputs<'_>, i: usize) -> f64 {
    let (kw, n) = (inp.bulk_modulus, inp.porosity[i]);
    let c = undrained_p_wave_speed(inp.sound_speed[i], kw, n, inp.density[i]);
    let darcy = pore_pressure_diffusivity(kw, inp.permeability[i], n, inp.unit_weight);
    (inp.diffusion * inp.h * c - darcy).max(0.0)
}

/// Whether `j` takes part in the pore-pressure diffusion of `i`: a real saturated particle of
/// the same material. Dummies carry the value of their condition, not a continuation of the
/// field, dry neighbours have no head, and the head gradient jumps at an interface where the
/// permeability does: a bracket through any of them is not small for a smooth field.
#[inline]
fn diffuses_with(inp: &PorePressureInputs<'_>, i: usize, j: usize, n_real: usize) -> bool {
    j < n_real && inp.hydraulic[j] == Hydraulic::Saturated && inp.material[j] == inp.material[i]
}

/// Gradient of the total head `p_w/γ_w + y` (eq. 4) of each saturated real particle over its
/// diffusion neighbours ([`diffuses_with`]), with the correction matrix inverted from those
/// neighbours, into `out`: exact for a linear head there, also next to a boundary, a dry soil
/// or another material (the solver's correction matrix, which counts every neighbour, is not
/// when the ghost head stands in for the missing ones). `None` where that matrix cannot be
/// inverted (theory.md 1.5's safeguard). The input of the diffusion of eq. 26.
pub(crate) fn head_gradients(inp: &PorePressureInputs<'_>, out: &mut [Option<Vec2>]) {
    let n_real = out.len();
    out.par_iter_mut()
        .with_min_len(crate::PAR_MIN_LEN)
        .enumerate()
        .for_each(|(i, g)| {
            if inp.hydraulic[i] != Hydraulic::Saturated {
                *g = None;
                return;
            }
            let gw = inp.unit_weight;
            let ef = inp.elevation_factor;
            let head_i = inp.pore_pressure[i] / gw + ef * inp.position[i].y;
            let mut sum = Vec2::ZERO;
            let mut m = Mat2::ZERO;
            for p in inp.pairs.of(i, inp.position) {
                let j = p.j as usize;
                if diffuses_with(inp, i, j, n_real) {
                    let head_j = inp.pore_pressure[j] / gw + ef * inp.position[j].y;
                    let v = inp.volume[j];
                    sum += p.grad * (v * (head_j - head_i));
                    m.add_outer(p.grad, -p.xij, v);
                }
            }
            *g = invert_correction(&m).map(|l| l.mul_vec(sum));
        });
}

/// Hydraulic conductivity of each particle into `out`: the material's for saturated and
/// drained particles, 0 for dry and impermeable ones (theory.md 2.8–2.9).
pub(crate) fn permeabilities(p: &Particles, materials: &[Material], out: &mut [f64]) {
    out.par_iter_mut()
        .with_min_len(crate::PAR_MIN_LEN)
        .enumerate()
        .for_each(|(i, k)| {
            *k = match p.hydraulic[i] {
                Hydraulic::Saturated | Hydraulic::Drained => materials[p.material[i] as usize]
                    .saturated
                    .map_or(0.0, |s| s.permeability),
                Hydraulic::Dry | Hydraulic::Impermeable => 0.0,
            };
        });
}

/// Advances the pore pressure (eq. 17) and the porosity (eq. 20) of the real particles over
/// `dt`, then applies the hydraulic conditions: hydrostatic everywhere when `hold` (the
/// geostatic stage), else the exchange of drained free surfaces with the outside
/// ([`drained_surface_exchange`], theory.md 2.9). The rates go through
/// `work.pore_pressure_rate`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn advance(
    particles: &mut Particles,
    work: &mut Workspace,
    water: &Water,
    gravity: f64,
    h: f64,
    diffusion: f64,
    dt: f64,
    hold: bool,
) {
    let n_real = particles.n_real;
    if !hold {
        let mut head_gradient = std::mem::take(&mut work.head_gradient);
        let mut coefficient = std::mem::take(&mut work.diffusion_coefficient);
        let mut inputs = PorePressureInputs {
            pairs: &work.pairs,
            volume: &particles.volume,
            position: &particles.position,
            pore_pressure: &particles.pore_pressure,
            hydraulic: &particles.hydraulic,
            material: &particles.material,
            permeability: &work.permeability,
            porosity: &particles.porosity,
            correction: &work.correction,
            laplacian_norm: &work.laplacian_norm,
            kinematics: &work.kinematics,
            acceleration: &particles.acceleration[..n_real],
            bulk_modulus: water.bulk_modulus,
            unit_weight: water.unit_weight,
            gravity,
            elevation_factor: water.density * gravity / water.unit_weight,
            inertial: water.inertial_seepage,
            diffusion,
            h,
            head_gradient: &[],
            diffusion_coefficient: &[],
            sound_speed: work.momentum.sound_speed(),
            density: &particles.density,
            kernel_sum: &work.kernel_sum,
            surface_link: water.drained_surface && water.surface_exchange == SurfaceExchange::Darcy,
        };
        // Where every saturated particle is permeable enough for the Darcy term alone (the
        // liquefiable sand of the lateral spread at 0.5 m), the term is zero everywhere: the
        // gradients are not computed (the rates are bitwise the same).
        let mut needed = false;
        if diffusion > 0.0 {
            coefficient.resize(n_real, 0.0);
            coefficient
                .par_iter_mut()
                .with_min_len(crate::PAR_MIN_LEN)
                .enumerate()
                .for_each(|(i, c)| {
                    *c = if particles.hydraulic[i] == Hydraulic::Saturated {
                        diffusion_deficit(&inputs, i)
                    } else {
                        0.0
                    };
                });
            needed = coefficient.par_iter().any(|&c| c > 0.0);
        }
        if needed {
            head_gradient.resize(n_real, None);
            head_gradients(&inputs, &mut head_gradient);
        } else {
            inputs.diffusion = 0.0;
        }
        inputs.head_gradient = &head_gradient;
        inputs.diffusion_coefficient = &coefficient;
        rates(&inputs, &mut work.pore_pressure_rate);
        work.head_gradient = head_gradient;
        work.diffusion_coefficient = coefficient;
    }
    let p = particles;
    let kin = &work.kinematics;
    let rate = &work.pore_pressure_rate;
    let surface = &work.kernel_sum;
    let drained = water.drained_surface;
    let linked = water.surface_exchange == SurfaceExchange::Darcy;
    // The water that crosses a drained surface (theory.md 2.9, decision 65).
    let link = surface_conductance(h);
    let perm = &work.permeability;
    p.pore_pressure[..n_real]
        .par_iter_mut()
        .zip(p.porosity[..n_real].par_iter_mut())
        .zip(p.surface_water[..n_real].par_iter_mut())
        .zip(p.hydraulic[..n_real].par_iter())
        .zip(p.position[..n_real].par_iter())
        .with_min_len(crate::PAR_MIN_LEN)
        .enumerate()
        .for_each(|(i, ((((pw, n), ponded), h), x))| {
            if *h != Hydraulic::Saturated {
                return;
            }
            *n = (*n + dt * kin[i].porosity_rate).clamp(1e-3, 0.999);
            let hydrostatic = water.hydrostatic(x.y);
            if hold {
                *pw = hydrostatic;
                *ponded = 0.0;
            } else if drained && surface[i] < FREE_SURFACE_KERNEL_SUM && !linked {
                // The seed's drained surface: held hydrostatic, water leaves and enters freely.
                *pw = hydrostatic;
            } else if drained && surface[i] < FREE_SURFACE_KERNEL_SUM {
                let trial = *pw + dt * rate[i];
                let compliance = n.max(1e-6) / water.bulk_modulus;
                // Relaxation rate of the link, k / (γ_w d² n/K_w), 1/s.
                let rate_of_link = perm[i] * link / (water.unit_weight * compliance);
                let (p_new, s_new) = drained_surface_exchange(
                    trial,
                    hydrostatic,
                    *ponded,
                    compliance,
                    (-rate_of_link * dt).exp(),
                );
                *pw = p_new;
                *ponded = s_new;
            } else {
                *pw += dt * rate[i];
            }
        });
}

/// Conductance factor `1/d²` of the link between a surface particle and the surface, with
/// `d = h/2` (about half a particle spacing: the surface lies half a spacing above the top
/// row), 1/m².
fn surface_conductance(h: f64) -> f64 {
    let d = 0.5 * h;
    1.0 / (d * d)
}

/// The water a drained-surface particle exchanges with the surface in one step
/// (theory.md 2.9, decision 65): from the trial pressure `trial` that (17) gives it, the
/// hydrostatic pressure `hydrostatic`, the water it has let out so far `ponded` (a volumetric
/// strain of the particle), its storage compliance `n/K_w` (1/Pa) and the decay
/// `exp(−Δt k K_w / (n γ_w d²))` of a pressure difference across the half spacing above it in
/// one step, returns the new pressure and the new ponded water.
///
/// The surface is a Darcy link of length d to the hydrostatic pressure, integrated exactly (so
/// it is stable at any permeability and time step):
/// - above hydrostatic the excess decays through the link, and the water that leaves is added
///   to `ponded` (it stays on the surface);
/// - below, the particle draws water back through the link, but no more than is ponded:
///   without ponded water a dilating surface particle keeps the suction (17) gives it, and the
///   water that fills it must come through the soil.
fn drained_surface_exchange(
    trial: f64,
    hydrostatic: f64,
    ponded: f64,
    compliance: f64,
    decay: f64,
) -> (f64, f64) {
    let excess = trial - hydrostatic;
    let relaxed = excess * decay;
    if excess >= 0.0 {
        return (
            hydrostatic + relaxed,
            ponded + (excess - relaxed) * compliance,
        );
    }
    let wanted = (relaxed - excess) * compliance;
    let taken = wanted.min(ponded);
    (trial + taken / compliance, ponded - taken)
}

#[cfg(test)]
mod tests {
    use super::drained_surface_exchange;

    /// n/K_w of a sand with n = 0.45 and K_w = 1 GPa, 1/Pa.
    const C: f64 = 0.45 / 1e9;

    #[test]
    fn water_that_leaves_is_ponded_and_only_that_comes_back() {
        // 10 kPa above hydrostatic, a link that halves a difference per step: 5 kPa leave.
        let (p, s) = drained_surface_exchange(110e3, 100e3, 0.0, C, 0.5);
        assert!((p - 105e3).abs() < 1e-9);
        assert!((s - 5e3 * C).abs() < 1e-18);
        // Then 10 kPa below: the link would bring back 5 kPa worth, the pond holds 5 kPa worth.
        let (p, s2) = drained_surface_exchange(90e3, 100e3, s, C, 0.5);
        assert!((p - 95e3).abs() < 1e-6, "{p}");
        assert!(s2.abs() < 1e-18);
        // With an empty pond a dilating particle keeps its suction.
        let (p, s3) = drained_surface_exchange(90e3, 100e3, 0.0, C, 0.5);
        assert_eq!((p, s3), (90e3, 0.0));
        // A pond smaller than the link's share limits the inflow to it.
        let (p, s4) = drained_surface_exchange(90e3, 100e3, 1e3 * C, C, 0.0);
        assert!((p - 91e3).abs() < 1e-6, "{p}");
        assert_eq!(s4, 0.0);
    }

    #[test]
    fn the_exchange_conserves_water_and_never_overshoots_hydrostatic() {
        // Water in the particle (n/K_w × p) plus ponded water is conserved by the exchange.
        for &(trial, ponded, decay) in &[
            (130e3, 0.0, 0.3),
            (70e3, 2e-5, 0.3),
            (70e3, 1e-6, 0.9),
            (100e3, 1e-5, 0.0),
            (99e3, 1.0, 1e-3),
        ] {
            let (p, s) = drained_surface_exchange(trial, 100e3, ponded, C, decay);
            let before = trial * C + ponded;
            let after = p * C + s;
            assert!((before - after).abs() <= 1e-12 * before.abs().max(1.0));
            assert!(s >= 0.0);
            // The pressure moves toward hydrostatic and never past it.
            assert!((p - 100e3) * (trial - 100e3) >= 0.0);
            assert!((p - 100e3).abs() <= (trial - 100e3).abs());
        }
    }
}
