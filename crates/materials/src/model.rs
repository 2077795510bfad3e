//! The constitutive-model interface and the enum that dispatches to each model.

use crate::linear_elastic::LinearElastic;
use crate::mcc::Mcc;
use crate::sanisand::Sanisand;
use geosph_core::Sym3;
use geosph_core::persist::{DecodeError, Decoder, Encoder, Persist};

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
    /// The model's update is not available yet (development stub).
    #[error("{model}: stress update not implemented")]
    NotImplemented {
        /// Model name.
        model: &'static str,
    },
    /// Substepping needed more substeps than allowed.
    #[error("{model}: stress integration did not converge within {substeps} substeps")]
    TooManySubsteps {
        /// Model name.
        model: &'static str,
        /// Substeps attempted.
        substeps: usize,
    },
    /// The return mapping failed even on the smallest substep the model allows.
    #[error("{model}: return mapping failed on a substep of {fraction:e} of the increment")]
    ReturnMappingFailed {
        /// Model name.
        model: &'static str,
        /// Length of the failing substep as a fraction of the whole increment.
        fraction: f64,
    },
    /// A parameter or an input state variable is outside the model's domain.
    #[error("{model}: invalid {what}")]
    InvalidInput {
        /// Model name.
        model: &'static str,
        /// What is invalid, and the admissible range.
        what: &'static str,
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

    /// Advances `stress` and `state` by the strain increment `dstrain`. On an error both are
    /// left as they were, so that the failing point can be reported and replayed exactly.
    fn update(
        &self,
        stress: &mut Sym3,
        state: &mut Self::State,
        dstrain: &Sym3,
    ) -> Result<(), MaterialError>;

    /// Current tangent elastic moduli (for wave speeds and the time step).
    fn elastic_moduli(&self, stress: &Sym3, state: &Self::State) -> ElasticModuli;

    /// Current void ratio, for models that track it.
    fn void_ratio(&self, _state: &Self::State) -> Option<f64> {
        None
    }
}

/// Any constitutive model of geosph.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyModel {
    /// Isotropic linear elasticity.
    LinearElastic(LinearElastic),
    /// Modified Cam Clay.
    Mcc(Mcc),
    /// SANISAND or SANISAND-Sf.
    Sanisand(Sanisand),
}

/// The state of any constitutive model; the variant always matches the particle's model.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyState {
    /// State of [`LinearElastic`] (none).
    LinearElastic(<LinearElastic as ConstitutiveModel>::State),
    /// State of [`Mcc`].
    Mcc(<Mcc as ConstitutiveModel>::State),
    /// State of [`Sanisand`].
    Sanisand(<Sanisand as ConstitutiveModel>::State),
}

/// Calls `$body` with `$m` bound to the concrete model (and `$s` to its state).
macro_rules! dispatch {
    ($self:expr, $m:ident => $body:expr) => {
        match $self {
            AnyModel::LinearElastic($m) => $body,
            AnyModel::Mcc($m) => $body,
            AnyModel::Sanisand($m) => $body,
        }
    };
    ($self:expr, $state:expr, $m:ident, $s:ident => $body:expr) => {
        match ($self, $state) {
            (AnyModel::LinearElastic($m), AnyState::LinearElastic($s)) => $body,
            (AnyModel::Mcc($m), AnyState::Mcc($s)) => $body,
            (AnyModel::Sanisand($m), AnyState::Sanisand($s)) => $body,
            _ => panic!("material state does not match its model"),
        }
    };
}

impl AnyModel {
    /// Model name as used in case files.
    pub fn name(&self) -> &'static str {
        dispatch!(self, m => m.name())
    }

    /// Names of the scalar state variables of this model.
    pub fn state_names(&self) -> &'static [&'static str] {
        dispatch!(self, m => m.state_names())
    }

    /// Scalar state variables of `state` into `out`.
    pub fn state_values(&self, state: &AnyState, out: &mut [f64]) {
        dispatch!(self, state, m, s => m.state_values(s, out))
    }

    /// Initial state at `stress` (compression positive).
    pub fn initial_state(&self, stress: &Sym3) -> AnyState {
        match self {
            AnyModel::LinearElastic(m) => {
                m.initial_state(stress);
                AnyState::LinearElastic(())
            }
            AnyModel::Mcc(m) => AnyState::Mcc(m.initial_state(stress)),
            AnyModel::Sanisand(m) => AnyState::Sanisand(m.initial_state(stress)),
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
        dispatch!(self, state, m, s => m.update(stress, s, dstrain))
    }

    /// Tangent elastic moduli.
    #[inline]
    pub fn elastic_moduli(&self, stress: &Sym3, state: &AnyState) -> ElasticModuli {
        dispatch!(self, state, m, s => m.elastic_moduli(stress, s))
    }

    /// Current void ratio, if the model tracks one.
    pub fn void_ratio(&self, state: &AnyState) -> Option<f64> {
        dispatch!(self, state, m, s => m.void_ratio(s))
    }
}

/// Exact encoding of every internal variable, for checkpoints: a tag byte for the model, then
/// the model's own variables in declaration order.
impl Persist for AnyState {
    fn encode(&self, e: &mut Encoder) {
        match self {
            AnyState::LinearElastic(()) => e.put(&0u8),
            AnyState::Mcc(s) => {
                e.put(&1u8);
                e.f64(s.pc);
                e.f64(s.e);
                e.put(&s.tension_cutoffs);
            }
            AnyState::Sanisand(s) => {
                e.put(&2u8);
                e.put(&s.alpha);
                e.put(&s.alpha_in);
                e.put(&s.z);
                e.f64(s.e);
                e.f64(s.l);
            }
        }
    }

    fn decode(d: &mut Decoder<'_>) -> Result<Self, DecodeError> {
        Ok(match d.get::<u8>()? {
            0 => AnyState::LinearElastic(()),
            1 => AnyState::Mcc(crate::mcc::MccState {
                pc: d.f64()?,
                e: d.f64()?,
                tension_cutoffs: d.get()?,
            }),
            2 => AnyState::Sanisand(crate::sanisand::SanisandState {
                alpha: d.get()?,
                alpha_in: d.get()?,
                z: d.get()?,
                e: d.f64()?,
                l: d.f64()?,
            }),
            t => return Err(DecodeError::Invalid(format!("material state tag {t}"))),
        })
    }
}

impl AnyModel {
    /// True when `state` belongs to this model (a checkpoint restored into a rebuilt model
    /// must match it particle by particle).
    pub fn owns(&self, state: &AnyState) -> bool {
        matches!(
            (self, state),
            (AnyModel::LinearElastic(_), AnyState::LinearElastic(_))
                | (AnyModel::Mcc(_), AnyState::Mcc(_))
                | (AnyModel::Sanisand(_), AnyState::Sanisand(_))
        )
    }
}

#[cfg(test)]
mod persist_tests {
    use super::*;

    #[test]
    fn every_state_round_trips_exactly() {
        let states = [
            AnyState::LinearElastic(()),
            AnyState::Mcc(crate::mcc::MccState {
                pc: 1.0 / 3.0,
                e: 0.9,
                tension_cutoffs: 7,
            }),
            AnyState::Sanisand(crate::sanisand::SanisandState {
                alpha: Sym3::new(0.1, -0.2, 0.1, 1e-17),
                alpha_in: Sym3::new(0.3, 0.2, -0.5, 0.0),
                z: Sym3::new(-0.0, 0.0, 0.0, 2.0_f64.sqrt()),
                e: 0.8123456789,
                l: 0.25,
            }),
        ];
        let mut e = Encoder::new();
        for s in &states {
            e.put(s);
        }
        let bytes = e.into_bytes();
        let mut d = Decoder::new(&bytes);
        for s in &states {
            assert_eq!(&d.get::<AnyState>().unwrap(), s);
        }
        d.finish().unwrap();
        assert!(Decoder::new(&[9]).get::<AnyState>().is_err());
    }
}
