//! Numerical stabilisation: Monaghan artificial viscosity and Gray–Monaghan artificial stress
//! (theory.md 3.1–3.2, eqs. 23–25), entering the momentum equation through `C_ij` (eq. 19).

use crate::kernel::CubicSpline;
use geosph_core::{Sym3, Vec2};

/// Coefficients of the stabilisation terms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StabilisationParams {
    /// Linear artificial viscosity coefficient α_Π (–).
    pub alpha: f64,
    /// Quadratic artificial viscosity coefficient β_Π (–).
    pub beta: f64,
    /// Artificial stress coefficient ε_as (–); 0 switches the term off.
    pub artificial_stress: f64,
    /// Coefficient δ_p of the diffusion of the pore pressure (theory.md eq. 26, –); 0 switches
    /// the term off.
    pub pore_pressure_diffusion: f64,
    /// Coefficient δ_v of the diffusion of the velocity (theory.md 3.3, eq. 26 applied to v,
    /// –): damps the particle-to-particle mode; 0 switches the term off.
    pub velocity_diffusion: f64,
    /// Coefficient δ_σ of the diffusion of the effective stress (theory.md 3.3, eq. 26 applied
    /// to σ' through the constitutive model, –): removes the frozen-in particle-to-particle
    /// stress mode; 0 switches the term off.
    pub stress_diffusion: f64,
}

impl Default for StabilisationParams {
    fn default() -> Self {
        StabilisationParams {
            alpha: 0.1,
            beta: 0.0,
            artificial_stress: 0.3,
            // theory.md 3.3: on by default since issue 15 (a nearly undrained saturated soil
            // next to a wall or a free-field side runs away without it).
            pore_pressure_diffusion: 0.02,
            // theory.md 3.3: on by default since issue 15 (the liquefied lateral spread runs
            // its record without a guard trip; it costs 0.3 and 1.9 % of V1's first two peaks).
            velocity_diffusion: 0.1,
            // theory.md 3.3: optional (a slope at rest creeps under it).
            stress_diffusion: 0.0,
        }
    }
}

impl StabilisationParams {
    /// The defaults of a geostatic stage: as [`Default`] with the stress diffusion off (it
    /// would diffuse the static field being built, theory.md 3.3).
    pub fn geostatic() -> Self {
        StabilisationParams {
            stress_diffusion: 0.0,
            ..StabilisationParams::default()
        }
    }
}

/// Pre-computed constants of the artificial stress for a given kernel and spacing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ArtificialStressKernel {
    inv_w_dx: f64,
    exponent: f64,
}

impl ArtificialStressKernel {
    /// `f_ij = W(r)/W(Δx)` and `n_as = W(0)/W(Δx)` (eq. 25).
    pub fn new(kernel: &CubicSpline, spacing: f64) -> Self {
        let w_dx = kernel.value(spacing);
        ArtificialStressKernel {
            inv_w_dx: 1.0 / w_dx,
            exponent: kernel.value(0.0) / w_dx,
        }
    }

    /// `f_ij^{n_as}` for a pair with kernel value `w`.
    #[inline]
    pub fn factor(&self, w: f64) -> f64 {
        (w * self.inv_w_dx).powf(self.exponent)
    }

    /// The exponent `n_as`.
    #[cfg(test)]
    pub fn exponent(&self) -> f64 {
        self.exponent
    }
}

/// Artificial stress `R_i` of a particle with total (tension-positive) stress `sigma` and
/// density `rho`: principal tensile components scaled by `−ε_as / ρ²`, compressive ones
/// dropped (eq. 24). Only the in-plane block is used; `R_zz = 0`. Units m²/s² per kg/m³.
#[inline]
pub fn artificial_stress(sigma: Sym3, rho: f64, eps: f64) -> Sym3 {
    if eps == 0.0 {
        return Sym3::ZERO;
    }
    // Most particles are compressed in every in-plane direction: test the larger principal
    // stress first (a square root) before the full decomposition (an atan2 and a sincos).
    let mean = 0.5 * (sigma.xx + sigma.yy);
    let half_diff = 0.5 * (sigma.xx - sigma.yy);
    if mean + (half_diff * half_diff + sigma.xy * sigma.xy).sqrt() <= 0.0 {
        return Sym3::ZERO;
    }
    let (s1, s2, c, s) = sigma.principal_in_plane();
    if s1 <= 0.0 {
        return Sym3::ZERO;
    }
    let k = -eps / (rho * rho);
    let r1 = k * s1;
    let r2 = if s2 > 0.0 { k * s2 } else { 0.0 };
    Sym3::from_principal_in_plane(r1, r2, c, s)
}

/// The in-plane block `[xx, xy, yy]` of a symmetric tensor: the artificial stress is stored
/// this way (24 bytes instead of 48; its zz component is always zero) because the momentum
/// pass reads it for every pair.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct PlaneTensor {
    /// xx component.
    pub xx: f64,
    /// xy component.
    pub xy: f64,
    /// yy component.
    pub yy: f64,
}

impl PlaneTensor {
    /// The in-plane block of `s`.
    #[inline]
    pub(crate) fn from_sym3(s: &Sym3) -> Self {
        PlaneTensor {
            xx: s.xx,
            xy: s.xy,
            yy: s.yy,
        }
    }

    /// True when every component is zero.
    #[inline]
    pub(crate) fn is_zero(&self) -> bool {
        self.xx == 0.0 && self.xy == 0.0 && self.yy == 0.0
    }

    /// `(self + other) u`.
    #[inline]
    pub(crate) fn sum_times(&self, other: &PlaneTensor, u: Vec2) -> Vec2 {
        let (xx, xy, yy) = (self.xx + other.xx, self.xy + other.xy, self.yy + other.yy);
        Vec2::new(xx * u.x + xy * u.y, xy * u.x + yy * u.y)
    }
}

/// Monaghan artificial viscosity `Π_ij` (eq. 23) for a pair with relative velocity
/// `vij = v_i − v_j`, relative position `xij = x_i − x_j`, mean sound speed `c_bar` and mean
/// density `rho_bar`. Zero for separating pairs.
///
/// Evaluated without a branch (separating pairs, `v_ij · x_ij >= 0`, get zero through a
/// `min`: about half the pairs approach, a branch the processor cannot predict) and over one
/// division: with `φ = h v·x / D`, `D = r² + 0.01 h²`,
/// `Π = (−α c̄ φ + β φ²) / ρ̄ = h v·x (β h v·x − α c̄ D) / (D² ρ̄)`.
#[inline]
pub fn artificial_viscosity(
    vij: Vec2,
    xij: Vec2,
    h: f64,
    c_bar: f64,
    rho_bar: f64,
    params: &StabilisationParams,
) -> f64 {
    Viscosity::new(params, h).pi(vij, xij, c_bar, rho_bar)
}

/// The constants of the artificial viscosity for one smoothing length, held by value in the
/// momentum loop (see [`artificial_viscosity`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Viscosity {
    h: f64,
    eps_h2: f64,
    alpha: f64,
    beta: f64,
}

impl Viscosity {
    /// Constants for `params` and smoothing length `h` (m).
    pub fn new(params: &StabilisationParams, h: f64) -> Self {
        Viscosity {
            h,
            eps_h2: 0.01 * h * h,
            alpha: params.alpha,
            beta: params.beta,
        }
    }

    /// `Π_ij` of [`artificial_viscosity`].
    #[inline]
    pub(crate) fn pi(&self, vij: Vec2, xij: Vec2, c_bar: f64, rho_bar: f64) -> f64 {
        let hvx = self.h * vij.dot(xij).min(0.0);
        let d = xij.norm2() + self.eps_h2;
        hvx * (self.beta * hvx - self.alpha * c_bar * d) / (d * d * rho_bar)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponent_for_h_equal_1_2_dx_is_2_55() {
        let k = CubicSpline::new(1.2);
        let a = ArtificialStressKernel::new(&k, 1.0);
        assert!((a.exponent() - 2.55).abs() < 0.01, "{}", a.exponent());
        assert!((a.factor(k.value(1.0)) - 1.0).abs() < 1e-14);
    }

    #[test]
    fn artificial_stress_acts_only_on_tension() {
        assert_eq!(
            artificial_stress(Sym3::new(-10.0, -5.0, -3.0, 1.0), 2.0, 0.3),
            Sym3::ZERO
        );
        let r = artificial_stress(Sym3::new(8.0, -4.0, 0.0, 0.0), 2.0, 0.3);
        assert!((r.xx + 0.3 * 8.0 / 4.0).abs() < 1e-14 && r.yy.abs() < 1e-14);
    }

    #[test]
    fn viscosity_only_for_approaching_pairs() {
        let p = StabilisationParams::default();
        let x = Vec2::new(1.0, 0.0);
        assert_eq!(
            artificial_viscosity(Vec2::new(1.0, 0.0), x, 1.2, 100.0, 2000.0, &p),
            0.0
        );
        assert!(artificial_viscosity(Vec2::new(-1.0, 0.0), x, 1.2, 100.0, 2000.0, &p) > 0.0);
        // Against eq. 23 written out: φ = h v·x/(r² + 0.01h²), Π = (−α c̄ φ + β φ²)/ρ̄.
        let p = StabilisationParams {
            alpha: 0.2,
            beta: 0.7,
            artificial_stress: 0.0,
            pore_pressure_diffusion: 0.0,
            velocity_diffusion: 0.0,
            stress_diffusion: 0.0,
        };
        let (v, x, h) = (Vec2::new(-3.0, 1.0), Vec2::new(0.4, -0.3), 0.6);
        let phi = h * v.dot(x) / (x.norm2() + 0.01 * h * h);
        let direct = (-0.2 * 150.0 * phi + 0.7 * phi * phi) / 1900.0;
        let pi = artificial_viscosity(v, x, h, 150.0, 1900.0, &p);
        // Two roundings apart: a few ulps.
        assert!((pi - direct).abs() <= 1e-14 * direct.abs(), "{pi} {direct}");
    }
}
