//! Diffusion of the effective stress against its particle-to-particle mode (theory.md 3.3,
//! decision 64).
//!
//! A stress that alternates from one particle row to the next has no corrected SPH divergence,
//! so it drives no motion and neither the artificial viscosity nor the velocity diffusion can
//! remove it: it stays frozen in (the geostatic stage and plastic yielding leave one,
//! theory.md 3.3).
//! The term is eq. 26 applied to each component of σ' between real particles of the same
//! material, with the gradient-corrected bracket that vanishes for a linear field:
//!
//! `(dσ'_i/dt)_diff = δ_σ h Σ_j V_j c̄_ij [2(σ'_j − σ'_i) − (∇σ'_i + ∇σ'_j)·x_ji] F_ij`.
//!
//! It is optional and off by default: a static stress that is not smooth to third order on the
//! scale of the support (the kink of the effective stress at the water table, a slope's crest,
//! toe and base corners) is diffused too, which moves the equilibrium, and a slope at rest
//! creeps (theory.md 3.3).
//!
//! It is not added to the stress directly: the constitutive model receives it as the elastic
//! strain that would produce it, `Δε = C_e⁻¹ : Δσ_diff`, on top of the kinematic strain
//! increment, so that every model's internal state stays consistent with its stress (a
//! hardening model yields, a yield surface is never left). The particle's strain and the
//! water balance see only the kinematic increment.
//!
//! Gather-style like every operator: particle `i` writes only its own entry.

use crate::neighbours::PairList;
use crate::operators::invert_correction;
use geosph_core::vec2::Mat2;
use geosph_core::{Sym3, Vec2};
use rayon::prelude::*;

/// Gradients of the four components of a stress (xx, yy, zz, xy), Pa/m.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct StressGradient {
    xx: Vec2,
    yy: Vec2,
    zz: Vec2,
    xy: Vec2,
}

impl StressGradient {
    /// `∇σ · d`, the change of the stress along `d` predicted by the gradient.
    #[inline]
    fn along(&self, d: Vec2) -> Sym3 {
        Sym3::new(
            self.xx.dot(d),
            self.yy.dot(d),
            self.zz.dot(d),
            self.xy.dot(d),
        )
    }
}

/// Largest departure of an entry of the moment matrix `M = Σ_j V_j ∇_i W_ij ⊗ x_ji` over all
/// neighbours from the identity for a complete support (one that no free surface cuts).
const COMPLETE: f64 = 0.05;

/// The gradient of the effective stress of each real particle over its real neighbours of the
/// same material, with the correction matrix inverted from those neighbours
/// (exact for a linear field, also at material interfaces, where σ'_xx and σ'_zz may jump):
/// `None` where that matrix cannot be inverted or the particle's support is not full.
pub(crate) fn stress_gradient(
    pairs: &PairList,
    positions: &[Vec2],
    volume: &[f64],
    material: &[u16],
    stress: &[Sym3],
    out: &mut [Option<StressGradient>],
) {
    let n_real = out.len();
    out.par_iter_mut()
        .with_min_len(crate::PAR_MIN_LEN)
        .enumerate()
        .for_each(|(i, out)| {
            let si = stress[i];
            let mut m = Mat2::ZERO;
            let mut all = Mat2::ZERO;
            let (mut gxx, mut gyy, mut gzz, mut gxy) =
                (Vec2::ZERO, Vec2::ZERO, Vec2::ZERO, Vec2::ZERO);
            for p in pairs.of(i, positions) {
                let j = p.j as usize;
                let v = volume[j];
                all.add_outer(p.grad, -p.xij, v);
                if j >= n_real || material[j] != material[i] {
                    continue;
                }
                let d = stress[j] - si;
                m.add_outer(p.grad, -p.xij, v);
                gxx += p.grad * (v * d.xx);
                gyy += p.grad * (v * d.yy);
                gzz += p.grad * (v * d.zz);
                gxy += p.grad * (v * d.xy);
            }
            // Only a particle whose support is full (M = I over all its neighbours, boundary
            // particles included): next to a free surface a curved field has a one-sided
            // gradient and the bracket is no longer small for it. Next to a wall or the
            // compliant base, and at a material interface, the support is full and the
            // same-material real gradient is exact for a linear field on either side.
            let complete = (all.m[0][0] - 1.0).abs() < COMPLETE
                && (all.m[1][1] - 1.0).abs() < COMPLETE
                && all.m[0][1].abs() < COMPLETE
                && all.m[1][0].abs() < COMPLETE;
            // The same safeguard as the solver's correction matrix (theory.md 1.5).
            *out = complete
                .then(|| invert_correction(&m))
                .flatten()
                .map(|l| StressGradient {
                    xx: l.mul_vec(gxx),
                    yy: l.mul_vec(gyy),
                    zz: l.mul_vec(gzz),
                    xy: l.mul_vec(gxy),
                });
        });
}

/// The diffusion rate of the effective stress of each real particle (the formula of the
/// module), Pa/s, into `out` (length `n_real`); zero where the particle has no gradient.
/// `coefficient` is `δ_σ h` (m) and `sound_speed` the skeleton P-wave speed of each particle,
/// m/s.
#[allow(clippy::too_many_arguments)]
pub(crate) fn stress_diffusion_rate(
    pairs: &PairList,
    positions: &[Vec2],
    volume: &[f64],
    material: &[u16],
    stress: &[Sym3],
    sound_speed: &[f64],
    gradient: &[Option<StressGradient>],
    coefficient: f64,
    out: &mut [Sym3],
) {
    out.par_iter_mut()
        .with_min_len(crate::PAR_MIN_LEN)
        .enumerate()
        .for_each(|(i, out)| {
            let Some(gi) = gradient[i] else {
                *out = Sym3::ZERO;
                return;
            };
            let (si, ci) = (stress[i], sound_speed[i]);
            let mut sum = Sym3::ZERO;
            for p in pairs.of(i, positions) {
                let j = p.j as usize;
                let Some(Some(gj)) = gradient.get(j) else {
                    continue;
                };
                if material[j] != material[i] {
                    continue;
                }
                let xji = -p.xij;
                let bracket = (stress[j] - si) * 2.0 - gi.along(xji) - gj.along(xji);
                sum += bracket * (-p.factor * volume[j] * 0.5 * (ci + sound_speed[j]));
            }
            *out = sum * coefficient;
        });
}

/// The elastic strain (tension positive) that produces the stress change `ds` with bulk modulus
/// `k` and shear modulus `g`, Pa: `Δε = dev(Δσ)/(2G) + tr(Δσ)/(9K) I`.
#[inline]
pub(crate) fn elastic_strain(ds: Sym3, k: f64, g: f64) -> Sym3 {
    let mean = ds.mean();
    ds.dev() * (0.5 / g) + Sym3::iso(mean / (3.0 * k))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_elastic_strain_gives_back_the_stress_change() {
        let (k, g) = (80e6, 30e6);
        let ds = Sym3::new(1.0e3, -2.0e3, 0.5e3, 0.7e3);
        let de = elastic_strain(ds, k, g);
        // Hooke: σ = K tr(ε) I + 2G dev(ε).
        let back = Sym3::iso(k * de.trace()) + de.dev() * (2.0 * g);
        assert!((back - ds).norm() < 1e-9 * ds.norm());
    }
}
