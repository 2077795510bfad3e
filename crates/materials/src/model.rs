//! The constitutive-model interface and the enum that dispatches to each model.

use crate::linear_elastic::LinearElastic;
use geosph_core::Sym3;

/// Current tangent elastic moduli of a material point, Pa.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElasticModuli {
    /// Bulk modulus K, Pa.
    pub bulk: f64,
    /// Shear modulus G, Pa.
    pub shear: f64,
}

impl ElasticModuli {
    /// Constrained (P-wave) modulus `K + 4G/3`, Pa.
    pub fn constrained(&self) -> f64 {
        self.bulk + 4.0 / 3.0 * self.shear
    }
}

/// Why a stress update could not be completed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MaterialError {
    /// A non-finite value appeared in the input or during integration.
    #[error("non-finite {what} in the {model} stress update")]
    NonFinite {
        /// Model name.
        model: &'static str,
        /// Which quantity was not finite.
        what: &'static str,
    },
    /// Substepping needed more substeps than allowed.
    #[error("{model}: stress integration did not converge within {substeps} substeps")]
    TooManySubsteps {
        /// Model name.
        model: &'static str,
        /// Substeps attempted.
        substeps: usize,
    },
}

/// A strain-driven constitutive model (compression positive).
///
/// `update` receives the effective stress and the model's state at the start of an increment and
/// the strain increment (tensor strains, `Δε_zz = 0` in plane strain), and overwrites both with
/// their values at the end. The rotation of the material (Jaumann rate) is not the model's
/// business: the solver adds it.
pub trait ConstitutiveModel: Send + Sync {
    /// The model's internal variables (back stress, fabric, void ratio, ...).
    type State: Clone + Send + Sync + std::fmt::Debug + PartialEq;

    /// Short name used in case files and messages (`linear-elastic`, `mcc`, ...).
    fn name(&self) -> &'static str;

    /// Names of the scalar state variables written to output, in the order of
    /// [`ConstitutiveModel::state_values`].
    fn state_names(&self) -> &'static [&'static str];

    /// Writes the scalar state variables into `out` (length `state_names().len()`).
    fn state_values(&self, state: &Self::State, out: &mut [f64]);

    /// The state of a material point that starts at `stress`.
    fn initial_state(&self, stress: &Sym3) -> Self::State;

    /// Advances `stress` and `state` by the strain increment `dstrain`.
    fn update(
        &self,
        stress: &mut Sym3,
        state: &mut Self::State,
        dstrain: &Sym3,
    ) -> Result<(), MaterialError>;

    /// Current tangent elastic moduli (for wave speeds and the time step).
    fn elastic_moduli(&self, stress: &Sym3, state: &Self::State) -> ElasticModuli;
}

/// Any constitutive model of geosph.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyModel {
    /// Isotropic linear elasticity.
    LinearElastic(LinearElastic),
}

/// The state of any constitutive model; the variant always matches the particle's model.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyState {
    /// State of [`LinearElastic`] (none).
    LinearElastic(<LinearElastic as ConstitutiveModel>::State),
}

impl AnyModel {
    /// Model name as used in case files.
    pub fn name(&self) -> &'static str {
        match self {
            AnyModel::LinearElastic(m) => m.name(),
        }
    }

    /// Names of the scalar state variables of this model.
    pub fn state_names(&self) -> &'static [&'static str] {
        match self {
            AnyModel::LinearElastic(m) => m.state_names(),
        }
    }

    /// Scalar state variables of `state` into `out`.
    pub fn state_values(&self, state: &AnyState, out: &mut [f64]) {
        match (self, state) {
            (AnyModel::LinearElastic(m), AnyState::LinearElastic(s)) => m.state_values(s, out),
        }
    }

    /// Initial state at `stress` (compression positive).
    pub fn initial_state(&self, stress: &Sym3) -> AnyState {
        match self {
            AnyModel::LinearElastic(m) => {
                m.initial_state(stress);
                AnyState::LinearElastic(())
            }
        }
    }

    /// Stress update (compression positive), dispatched to the model.
    #[inline]
    pub fn update(
        &self,
        stress: &mut Sym3,
        state: &mut AnyState,
        dstrain: &Sym3,
    ) -> Result<(), MaterialError> {
        match (self, state) {
            (AnyModel::LinearElastic(m), AnyState::LinearElastic(s)) => {
                m.update(stress, s, dstrain)
            }
        }
    }

    /// Tangent elastic moduli.
    #[inline]
    pub fn elastic_moduli(&self, stress: &Sym3, state: &AnyState) -> ElasticModuli {
        match (self, state) {
            (AnyModel::LinearElastic(m), AnyState::LinearElastic(s)) => m.elastic_moduli(stress, s),
        }
    }
}
