//! The `[[material]]` tables: the keys common to every model and one table per model.
//!
//! A new model adds its variant of [`MaterialSpec`], its table (repeating the common keys) and
//! its arms of [`MaterialSpec::common`] and [`MaterialSpec::model`].

use serde::Deserialize;

/// `[[material]]`: a named material; the keys after `model` depend on the model.
///
/// `name` and `density` are optional in the structs so that the `[material]` table of an
/// element-test spec can use the same keys; a case file requires both (checked in
/// [`crate::plan`]).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(tag = "model", rename_all = "kebab-case")]
pub enum MaterialSpec {
    /// Isotropic linear elasticity.
    LinearElastic(LinearElasticSpec),
    /// Modified Cam Clay (theory.md 5d).
    Mcc(MccSpec),
    /// SANISAND, Dafalias & Manzari 2004 (theory.md 5b).
    Sanisand(SanisandSpec),
    /// SANISAND-Sf, the semifluidised extension (theory.md 5c).
    SanisandSf(SanisandSpec),
}

/// The keys every material table has, whatever its model (serde cannot flatten them into the
/// model tables and still refuse unknown keys, so each model's table repeats them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CommonKeys<'a> {
    /// Name referenced by regions.
    pub name: Option<&'a str>,
    /// Density, kg/m³.
    pub density: Option<f64>,
    /// Fully saturated (u–p) with the pore water of `[water]`.
    pub saturated: bool,
    /// Hydraulic conductivity k_w, m/s.
    pub permeability: Option<f64>,
    /// Saturated above the water table too.
    pub saturated_above_table: bool,
    /// Initial void ratio e0 (–).
    pub void_ratio: Option<f64>,
    /// At-rest ratio K0 (–).
    pub k0: Option<f64>,
}

impl MaterialSpec {
    /// The keys of the table that do not depend on the model.
    pub fn common(&self) -> CommonKeys<'_> {
        // The common keys of a model's table `$m`, whose void ratio is `$e0`.
        macro_rules! common {
            ($m:expr, $e0:expr) => {
                CommonKeys {
                    name: $m.name.as_deref(),
                    density: $m.density,
                    saturated: $m.saturated,
                    permeability: $m.permeability,
                    saturated_above_table: $m.saturated_above_table,
                    void_ratio: $e0,
                    k0: $m.k0,
                }
            };
        }
        match self {
            MaterialSpec::LinearElastic(m) => common!(m, m.void_ratio),
            MaterialSpec::Mcc(m) => common!(m, Some(m.void_ratio)),
            MaterialSpec::Sanisand(m) | MaterialSpec::SanisandSf(m) => {
                common!(m, Some(m.void_ratio))
            }
        }
    }

    /// The material's name, if given.
    pub fn name(&self) -> Option<&str> {
        self.common().name
    }

    /// The material's density, kg/m³, if given.
    pub fn density(&self) -> Option<f64> {
        self.common().density
    }

    /// Whether the material is saturated, and its permeability (m/s) if given.
    pub fn hydraulics(&self) -> (bool, Option<f64>) {
        let c = self.common();
        (c.saturated, c.permeability)
    }

    /// The initial void ratio, if the table gives one.
    pub fn void_ratio(&self) -> Option<f64> {
        self.common().void_ratio
    }

    /// The model name as written in the file (`linear-elastic`, `mcc`, ...).
    pub fn model(&self) -> &'static str {
        match self {
            MaterialSpec::LinearElastic(_) => "linear-elastic",
            MaterialSpec::Mcc(_) => "mcc",
            MaterialSpec::Sanisand(_) => "sanisand",
            MaterialSpec::SanisandSf(_) => "sanisand-sf",
        }
    }
}

/// Keys of a `linear-elastic` material.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LinearElasticSpec {
    /// Name referenced by regions (required in a case file).
    pub name: Option<String>,
    /// Density, kg/m³ (required in a case file).
    pub density: Option<f64>,
    /// Fully saturated (u–p) with the pore water of `[water]` (default false: dry or
    /// single phase).
    #[serde(default)]
    pub saturated: bool,
    /// Hydraulic conductivity k_w, m/s (required when saturated).
    pub permeability: Option<f64>,
    /// A saturated material stays saturated above the water table too (default false: it is
    /// dry there, theory.md 2.10).
    #[serde(default)]
    pub saturated_above_table: bool,
    /// Young's modulus E, Pa.
    pub young_modulus: f64,
    /// Poisson's ratio ν, in (−1, 0.5).
    pub poisson_ratio: f64,
    /// At-rest ratio K0 for `initial_stress = "k0"` and wall corrections (default ν/(1−ν)).
    pub k0: Option<f64>,
    /// Initial void ratio e0 (–): required when saturated (porosity n0 = e0/(1+e0)).
    pub void_ratio: Option<f64>,
}

/// Keys of an `mcc` (Modified Cam Clay) material; give exactly one of `M` and `phi`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MccSpec {
    /// Name referenced by regions (required in a case file).
    pub name: Option<String>,
    /// Density, kg/m³ (required in a case file).
    pub density: Option<f64>,
    /// Fully saturated (u–p) with the pore water of `[water]` (default false: dry or
    /// single phase).
    #[serde(default)]
    pub saturated: bool,
    /// Hydraulic conductivity k_w, m/s (required when saturated).
    pub permeability: Option<f64>,
    /// A saturated material stays saturated above the water table too (default false: it is
    /// dry there, theory.md 2.10).
    #[serde(default)]
    pub saturated_above_table: bool,
    /// Swelling index κ (–).
    pub kappa: f64,
    /// Compression index λ (–), > κ.
    pub lambda: f64,
    /// Critical-state stress ratio M (–).
    #[serde(rename = "M")]
    pub m: Option<f64>,
    /// Critical-state friction angle φ, degrees (M = 6 sin φ / (3 − sin φ)).
    pub phi: Option<f64>,
    /// Poisson's ratio ν (default 0.3).
    pub nu: Option<f64>,
    /// Initial void ratio e0 (–).
    pub void_ratio: f64,
    /// Isotropic overconsolidation ratio, p_c0 = OCR · p0 (default 1).
    pub ocr: Option<f64>,
    /// Floor of p in the elastic moduli, Pa (default 1 kPa).
    pub p_min: Option<f64>,
    /// Floor of the initial preconsolidation pressure, Pa (default 10 kPa).
    pub pc_min: Option<f64>,
    /// At-rest ratio K0 (default ν/(1−ν), theory.md 7.2).
    pub k0: Option<f64>,
}

/// Keys of a `sanisand` or `sanisand-sf` material (theory.md Table 5.1). The semifluidised keys
/// `x` … `sf_normalise` belong to `sanisand-sf` only.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SanisandSpec {
    /// Name referenced by regions (required in a case file).
    pub name: Option<String>,
    /// Density, kg/m³ (required in a case file).
    pub density: Option<f64>,
    /// Fully saturated (u–p) with the pore water of `[water]` (default false: dry or
    /// single phase).
    #[serde(default)]
    pub saturated: bool,
    /// Hydraulic conductivity k_w, m/s (required when saturated).
    pub permeability: Option<f64>,
    /// A saturated material stays saturated above the water table too (default false: it is
    /// dry there, theory.md 2.10).
    #[serde(default)]
    pub saturated_above_table: bool,
    /// Elastic shear constant G0 (–).
    #[serde(rename = "G0")]
    pub g0: f64,
    /// Poisson's ratio ν (–).
    pub nu: f64,
    /// Critical stress ratio in triaxial compression M = M_c (–).
    #[serde(rename = "M")]
    pub m_c: f64,
    /// Ratio c = M_e / M_c (–), in (0, 1].
    pub c: f64,
    /// Critical-state line slope λ_c (–).
    pub lambda_c: f64,
    /// Critical-state line intercept e_c,ref (–).
    pub e_c_ref: f64,
    /// Critical-state line exponent ξ (–).
    pub xi: f64,
    /// Yield-surface size m (–).
    pub m: f64,
    /// Hardening constant h0 (–).
    pub h0: f64,
    /// Hardening constant c_h (–).
    pub c_h: f64,
    /// Bounding-surface constant n^b (–).
    pub n_b: f64,
    /// Dilatancy constant A0 (–).
    #[serde(rename = "A0")]
    pub a0: f64,
    /// Dilatancy-surface constant n^d (–).
    pub n_d: f64,
    /// Fabric constant z_max (–).
    pub z_max: f64,
    /// Fabric constant c_z (–).
    pub c_z: f64,
    /// Atmospheric pressure p_at, Pa (default 101325).
    pub p_at: Option<f64>,
    /// Initial void ratio e0 (–).
    pub void_ratio: f64,
    /// At-rest ratio K0 (default 1 − sin φ_cs with sin φ_cs = 3M/(6+M), theory.md 7.2).
    pub k0: Option<f64>,
    /// Substep error tolerance STOL (default 1e-4).
    pub stol: Option<f64>,
    /// Yield tolerance FTOL relative to p (default 1e-7).
    pub ftol: Option<f64>,
    /// Smallest pseudo-time substep ΔT_min (default 1e-6).
    pub dt_min: Option<f64>,
    /// Largest number of substeps per call (default 10000).
    pub max_substeps: Option<usize>,
    /// Floor of p as a fraction of p_at (default 1e-4).
    pub p_min_ratio: Option<f64>,
    /// Cone-apex shift p_r as a fraction of p_at (default 0.01; 0 is the pure model).
    pub p_r_ratio: Option<f64>,
    /// SANISAND-Sf: exponent constant x (–, required).
    pub x: Option<f64>,
    /// SANISAND-Sf: growth constant c_l of l (–, required).
    pub c_l: Option<f64>,
    /// SANISAND-Sf: threshold mean effective stress p_th, Pa (default 25e3).
    pub p_th: Option<f64>,
    /// SANISAND-Sf: residual fraction f_l (default 0.01).
    pub f_l: Option<f64>,
    /// SANISAND-Sf: growth exponent n_l (default 8).
    pub n_l: Option<f64>,
    /// SANISAND-Sf: recovery constant c_r (default 0).
    pub c_r: Option<f64>,
    /// SANISAND-Sf: divide the Sf factor by (1 + f_l) (default false).
    pub sf_normalise: Option<bool>,
}
