//! The sign convention of geosph, stated once (theory.md 0.2).
//!
//! | Layer | Convention |
//! |---|---|
//! | SPH solver: total stress σ, effective stress σ', strain rate, artificial stress, boundaries | **tension positive**, expansion positive |
//! | Pore water pressure p_w | **compression positive** (a scalar pressure) |
//! | Constitutive models (`geosph-materials`): stress, strain, p, q, ε_v | **compression positive** |
//!
//! Total and effective stress are related by σ = σ' − p_w I (tension-positive σ, σ';
//! compression-positive p_w).
//!
//! The sign flips at exactly one place, the constitutive-model interface, through the two
//! functions of this module: the solver calls [`to_model`] on its tension-positive effective stress
//! and strain increment, hands the results to the model, and stores [`from_model`] of what comes
//! back. No other code in the project negates a stress to change convention.

use crate::Sym3;

/// Converts a tension-positive solver tensor (stress or strain increment) into the
/// compression-positive frame of the constitutive models.
#[inline]
pub fn to_model(t: Sym3) -> Sym3 {
    -t
}

/// Converts a compression-positive model tensor back into the tension-positive solver frame.
#[inline]
pub fn from_model(t: Sym3) -> Sym3 {
    -t
}
