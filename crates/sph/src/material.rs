//! A material as the solver sees it: a constitutive model plus the properties the SPH equations
//! need (density, at-rest stress ratio).

use geosph_core::{Sym3, sign};
use geosph_materials::{AnyModel, AnyState, ElasticModuli};

/// One material of a model.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// Name from the case file (for messages and output).
    pub name: String,
    /// Constitutive model.
    pub model: AnyModel,
    /// Density (mixture density for saturated soil), kg/m³.
    pub density: f64,
    /// At-rest earth pressure ratio K0 = σ'_h / σ'_v used by wall overburden corrections and
    /// stress initialisation (–).
    pub k0: f64,
}

impl Material {
    /// Tangent elastic moduli at a tension-positive solver stress.
    #[inline]
    pub fn moduli(&self, stress: &Sym3, state: &AnyState) -> ElasticModuli {
        self.model.elastic_moduli(&sign::to_model(*stress), state)
    }

    /// Skeleton P-wave speed `sqrt((K + 4G/3)/ρ)`, m/s.
    #[inline]
    pub fn p_wave_speed(&self, stress: &Sym3, state: &AnyState, density: f64) -> f64 {
        (self.moduli(stress, state).constrained() / density).sqrt()
    }

    /// Shear wave speed `sqrt(G/ρ)`, m/s.
    #[inline]
    pub fn s_wave_speed(&self, stress: &Sym3, state: &AnyState, density: f64) -> f64 {
        (self.moduli(stress, state).shear / density).sqrt()
    }
}
