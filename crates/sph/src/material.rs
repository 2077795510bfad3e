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
    /// Pore-water properties of a fully saturated (u–p) material; `None` for a dry or
    /// single-phase material.
    pub saturated: Option<Saturation>,
}

/// Hydraulic properties of a saturated material (theory.md 2.1, 2.5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Saturation {
    /// Hydraulic conductivity k_w, m/s.
    pub permeability: f64,
    /// Initial porosity n0 = e0 / (1 + e0) (–).
    pub initial_porosity: f64,
    /// Density of the solid grains ρ_s = (ρ_t − n0 ρ_w) / (1 − n0), kg/m³ (eq. 21).
    pub solid_density: f64,
    /// Whether the material is saturated above the water table too (default false: there it
    /// is dry, theory.md 2.10).
    pub above_table: bool,
}

impl Saturation {
    /// Saturation data from the mixture density, initial void ratio and water density.
    pub fn from_mixture(
        permeability: f64,
        density: f64,
        void_ratio: f64,
        water_density: f64,
    ) -> Self {
        let n0 = void_ratio / (1.0 + void_ratio);
        Saturation {
            permeability,
            initial_porosity: n0,
            solid_density: (density - n0 * water_density) / (1.0 - n0),
            above_table: false,
        }
    }
}

impl Saturation {
    /// Density of the material where it is dry (above the water table): the mixture without
    /// its pore water, (1 − n0) ρ_s, kg/m³.
    pub fn dry_density(&self) -> f64 {
        (1.0 - self.initial_porosity) * self.solid_density
    }
}

/// Pore-water properties and the water table (theory.md 0.3, 2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Water {
    /// Bulk modulus K_w, Pa.
    pub bulk_modulus: f64,
    /// Unit weight γ_w, N/m³.
    pub unit_weight: f64,
    /// Density ρ_w, kg/m³.
    pub density: f64,
    /// Elevation of the water table y_wt, m: hydrostatic pressure γ_w (y_wt − y) below it.
    pub table: f64,
    /// Free surfaces of saturated soil are drained (p_w held hydrostatic there) when true,
    /// impermeable when false.
    pub drained_surface: bool,
    /// Include the inertial seepage term A of eq. 17 (default true).
    pub inertial_seepage: bool,
    /// How a drained free surface exchanges water with the outside (theory.md 2.9).
    pub surface_exchange: SurfaceExchange,
}

/// How a drained free surface exchanges water with the outside (theory.md 2.9, decision 65).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum SurfaceExchange {
    /// The seed's rule: surface particles are held at the hydrostatic pressure, so water
    /// leaves and enters them freely.
    #[default]
    Hydrostatic,
    /// Surface particles integrate (17) and exchange water with the surface through a Darcy
    /// link of half a smoothing length; what leaves stays ponded on the surface, and only that
    /// can come back.
    Darcy,
}

impl Water {
    /// Hydrostatic pore pressure γ_w ⟨y_wt − y⟩ at elevation `y`, Pa.
    #[inline]
    pub fn hydrostatic(&self, y: f64) -> f64 {
        self.unit_weight * (self.table - y).max(0.0)
    }
}

/// Undrained P-wave speed of a saturated mixture, `sqrt(c² + K_w/(n ρ))` (theory.md eq. 28), m/s:
/// `skeleton_speed` c in m/s, `bulk_modulus` K_w in Pa, `density` ρ of the mixture in kg/m³; the
/// porosity is floored at 1e-6.
#[inline]
pub(crate) fn undrained_p_wave_speed(
    skeleton_speed: f64,
    bulk_modulus: f64,
    porosity: f64,
    density: f64,
) -> f64 {
    let n = porosity.max(1e-6);
    (skeleton_speed * skeleton_speed + bulk_modulus / n / density).sqrt()
}

/// Diffusivity of the pore pressure `K_w k/(n γ_w)` (theory.md eq. 29), m²/s: `conductivity` k in
/// m/s, `bulk_modulus` K_w in Pa, `unit_weight` γ_w in N/m³; the porosity is floored at 1e-6.
#[inline]
pub(crate) fn pore_pressure_diffusivity(
    bulk_modulus: f64,
    conductivity: f64,
    porosity: f64,
    unit_weight: f64,
) -> f64 {
    bulk_modulus * conductivity / (porosity.max(1e-6) * unit_weight)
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

    /// Tangent moduli of the material's geostatic stand-in (theory.md 7.2) at a
    /// tension-positive solver stress.
    #[inline]
    pub fn initialisation_moduli(&self, stress: &Sym3, state: &AnyState) -> ElasticModuli {
        self.model
            .initialisation_moduli(&sign::to_model(*stress), state)
    }

    /// Skeleton P-wave speed of the material's geostatic stand-in, m/s.
    #[inline]
    pub fn initialisation_p_wave_speed(
        &self,
        stress: &Sym3,
        state: &AnyState,
        density: f64,
    ) -> f64 {
        (self.initialisation_moduli(stress, state).constrained() / density).sqrt()
    }

    /// Shear wave speed `sqrt(G/ρ)`, m/s.
    #[inline]
    pub fn s_wave_speed(&self, stress: &Sym3, state: &AnyState, density: f64) -> f64 {
        (self.moduli(stress, state).shear / density).sqrt()
    }
}
