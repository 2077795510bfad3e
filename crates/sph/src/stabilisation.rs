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
}

impl Default for StabilisationParams {
    fn default() -> Self {
        StabilisationParams {
            alpha: 0.1,
            beta: 0.0,
            artificial_stress: 0.3,
        }
    }
}

/// Pre-computed constants of the artificial stress for a given kernel and spacing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArtificialStressKernel {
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
    let (s1, s2, c, s) = sigma.principal_in_plane();
    if s1 <= 0.0 {
        return Sym3::ZERO;
    }
    let k = -eps / (rho * rho);
    let r1 = k * s1;
    let r2 = if s2 > 0.0 { k * s2 } else { 0.0 };
    Sym3::from_principal_in_plane(r1, r2, c, s)
}

/// Monaghan artificial viscosity `Π_ij` (eq. 23) for a pair with relative velocity
/// `vij = v_i − v_j`, relative position `xij = x_i − x_j`, mean sound speed `c_bar` and mean
/// density `rho_bar`. Zero for separating pairs.
#[inline]
pub fn artificial_viscosity(
    vij: Vec2,
    xij: Vec2,
    h: f64,
    c_bar: f64,
    rho_bar: f64,
    params: &StabilisationParams,
) -> f64 {
    let vx = vij.dot(xij);
    if vx >= 0.0 {
        return 0.0;
    }
    let phi = h * vx / (xij.norm2() + 0.01 * h * h);
    (-params.alpha * c_bar * phi + params.beta * phi * phi) / rho_bar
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
    }
}
