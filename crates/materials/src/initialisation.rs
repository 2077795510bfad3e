//! The elastic stand-in of each model during the geostatic stage (theory.md 7.2).
//!
//! Gravity loading of a SANISAND layer with its own Poisson ratio (0.05 in the seed) would give
//! `K0 = ν/(1−ν) = 0.053`, far outside the bounding surface, and a clay point could yield during
//! the settling transient. So during the geostatic stage every soil is replaced by a
//! hypoelastic model with the stiffness of the real one at the current mean stress and a
//! Poisson ratio chosen for the at-rest ratio `K0` (the OpenSees practice of an elastic first
//! stage):
//!
//! - SANISAND / SANISAND-Sf: `G` from eq. 31 at the current `p` and void ratio, fictitious
//!   `ν0 = K0/(1+K0)` with `K0 = 1 − sin φ_cs`, `sin φ_cs = 3M/(6+M)`;
//! - Modified Cam Clay: `K` from eq. 54 at the current `p`, and the model's own `ν` (0.3 in the
//!   seed, `K0 = 0.43`);
//! - linear elastic materials: themselves.
//!
//! The state of the real model is left untouched; the solver initialises it from the
//! equilibrium stress at the switch to shaking ([`AnyModel::initial_state`], theory.md 7.3).
//! Compression positive, like the rest of this crate.

use crate::CutOff;
use crate::model::{AnyModel, AnyState, ElasticModuli, MaterialError};
use geosph_core::Sym3;

/// At-rest ratio `K0 = 1 − sin φ_cs` with `sin φ_cs = 3M/(6+M)` of a SANISAND material of
/// critical stress ratio `m_c` (theory.md 7.2).
pub fn sanisand_k0(m_c: f64) -> f64 {
    1.0 - 3.0 * m_c / (6.0 + m_c)
}

/// Poisson ratio that gives the at-rest ratio `k0` under one-dimensional (plane-strain,
/// laterally confined) loading: `ν = K0/(1+K0)`.
pub fn poisson_for_k0(k0: f64) -> f64 {
    k0 / (1.0 + k0)
}

/// Bulk modulus from the shear modulus and a Poisson ratio, Pa.
fn bulk_from_shear(shear: f64, nu: f64) -> f64 {
    2.0 * (1.0 + nu) / (3.0 * (1.0 - 2.0 * nu)) * shear
}

impl AnyModel {
    /// Tangent moduli of the geostatic stand-in of this model at `stress` (compression
    /// positive), with the void ratio of `state`.
    pub fn initialisation_moduli(&self, stress: &Sym3, state: &AnyState) -> ElasticModuli {
        match (self, state) {
            (AnyModel::Sanisand(m), AnyState::Sanisand(s)) => {
                let shear = m.shear_modulus(stress.mean(), s.e);
                let nu0 = poisson_for_k0(sanisand_k0(m.params.m_c));
                ElasticModuli {
                    bulk: bulk_from_shear(shear, nu0),
                    shear,
                }
            }
            // MCC: its own pressure-dependent K and ν; linear elastic: itself.
            _ => self.elastic_moduli(stress, state),
        }
    }

    /// Applies this model's tension cut-off to `stress` (MCC: `p_min I` below `p_min`;
    /// SANISAND: the mean stress lifted to `p_min`, or `p_min I` with the reset variant;
    /// linear elasticity: none).
    pub fn apply_tension_cut_off(&self, stress: &mut Sym3) {
        let p = stress.mean();
        match self {
            AnyModel::Mcc(m) if p < m.params.p_min => *stress = Sym3::iso(m.params.p_min),
            AnyModel::Sanisand(m) if p < m.p_min() => match m.params.numerics.cut_off {
                CutOff::KeepDeviator => *stress += Sym3::iso(m.p_min() - p),
                CutOff::Reset => *stress = Sym3::iso(m.p_min()),
            },
            _ => {}
        }
    }

    /// At-rest ratio `σ_h/σ_v` that the geostatic stand-in produces under gravity loading of a
    /// level layer (–).
    pub fn initialisation_k0(&self) -> f64 {
        let nu = match self {
            AnyModel::Sanisand(m) => poisson_for_k0(sanisand_k0(m.params.m_c)),
            AnyModel::Mcc(m) => m.params.nu,
            AnyModel::LinearElastic(m) => m.poisson_ratio,
        };
        nu / (1.0 - nu)
    }

    /// Hypoelastic stress update of the geostatic stand-in: `σ += K tr(Δε) I + 2G dev(Δε)`
    /// with the moduli at the start of the increment (the geostatic stage seeks equilibrium,
    /// not a stress path, so one explicit step per increment is enough). `state` is not
    /// changed.
    pub fn initialisation_update(
        &self,
        stress: &mut Sym3,
        state: &AnyState,
        dstrain: &Sym3,
    ) -> Result<(), MaterialError> {
        if !dstrain.is_finite() || !stress.is_finite() {
            return Err(MaterialError::NonFinite {
                model: self.name(),
                what: "input of the geostatic initialisation model",
            });
        }
        let m = self.initialisation_moduli(stress, state);
        *stress += Sym3::iso(m.bulk * dstrain.trace()) + dstrain.dev() * (2.0 * m.shear);
        // The real model's tension cut-off applies to the stand-in too: otherwise the
        // equilibrium reached near a free surface (p below the floor in the top row) is not
        // admissible for the real model, which then resets it at the first dynamic step and
        // sets the crust in motion (measured: 1e-2 m/s in a 0.25 m column).
        self.apply_tension_cut_off(stress);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{LinearElastic, Mcc, MccParams, Sanisand, SanisandParams};

    #[test]
    fn seed_sand_gets_the_at_rest_ratio_of_theory_7_2() {
        // theory.md 7.2: M = 1.25 -> phi_cs = 31.1 deg, K0 = 0.483, nu0 = 0.326.
        let k0 = sanisand_k0(1.25);
        assert!((k0 - 0.483).abs() < 5e-4, "{k0}");
        assert!((poisson_for_k0(k0) - 0.326).abs() < 5e-4);
        let sand = AnyModel::Sanisand(Sanisand {
            params: SanisandParams::toyoura(0.81),
            sf: None,
        });
        assert!((sand.initialisation_k0() - k0).abs() < 1e-12);
    }

    #[test]
    fn laterally_confined_loading_gives_k0_for_every_model() {
        // One-dimensional compression (only eps_yy): sigma_xx / sigma_yy -> K0, whatever the
        // pressure dependence of the moduli, because both moduli scale together.
        let models = [
            AnyModel::LinearElastic(LinearElastic {
                young_modulus: 50e6,
                poisson_ratio: 0.25,
            }),
            AnyModel::Mcc(Mcc {
                params: MccParams::new(0.02, 0.13, 0.984, 0.7, 4.0),
            }),
            AnyModel::Sanisand(Sanisand {
                params: SanisandParams::toyoura(0.81),
                sf: None,
            }),
        ];
        for m in &models {
            let start = Sym3::iso(1e3);
            let state = m.initial_state(&start);
            let mut s = start;
            for _ in 0..2000 {
                m.initialisation_update(&mut s, &state, &Sym3::new(0.0, 1e-5, 0.0, 0.0))
                    .unwrap();
            }
            // The increments dominate the small isotropic start: 1e3 Pa against ~1e5 Pa.
            let ratio = (s.xx - start.xx) / (s.yy - start.yy);
            assert!(
                (ratio - m.initialisation_k0()).abs() < 1e-9,
                "{}: {ratio} vs {}",
                m.name(),
                m.initialisation_k0()
            );
            assert_eq!(s.xx, s.zz);
        }
    }
}
