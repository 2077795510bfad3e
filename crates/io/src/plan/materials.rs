//! `[[material]]` tables (and the `[material]` of an element spec): the keys each model takes,
//! mapped to its parameters, which the model checks itself ([`AnyModel::validate`]); its
//! refusal is reported at the case-file key of the parameter.

use super::validate::Ctx;
use crate::case::{LinearElasticSpec, MaterialSpec, MccSpec, SanisandSpec};
use crate::error::{InputError, KeyPath};
use geosph_materials::{
    AnyModel, LinearElastic, Mcc, MccParams, Sanisand, SanisandNumerics, SanisandParams,
    SemifluidParams,
};
use geosph_sph::material::{Material, Saturation, Water};

/// The materials of a case in order: at least one, names unique.
pub(super) fn materials(
    ctx: &Ctx<'_>,
    specs: &[MaterialSpec],
    water: Option<&Water>,
) -> Result<Vec<Material>, InputError> {
    if specs.is_empty() {
        return Err(ctx.err(KeyPath::default(), "the case defines no [[material]]"));
    }
    let mut materials = Vec::new();
    for (k, m) in specs.iter().enumerate() {
        if let Some(name) = m.name() {
            if specs[..k].iter().any(|o| o.name() == Some(name)) {
                return Err(ctx.err(
                    KeyPath::root("material").idx(k).key("name"),
                    format!("material name `{name}` is used twice"),
                ));
            }
        }
        materials.push(material(ctx, k, m, water)?);
    }
    if materials.len() > u16::MAX as usize {
        return Err(ctx.err(KeyPath::root("material"), "too many materials"));
    }
    Ok(materials)
}

fn material(
    ctx: &Ctx<'_>,
    k: usize,
    spec: &MaterialSpec,
    water: Option<&Water>,
) -> Result<Material, InputError> {
    let table = KeyPath::root("material").idx(k);
    let Some(name) = spec.name() else {
        return Err(ctx.err(table, "missing field `name`"));
    };
    let Some(density) = spec.density() else {
        return Err(ctx.err(table, "missing field `density`"));
    };
    let density = ctx.density(table.clone().key("density"), density)?;
    let built = material_model(ctx, &table, spec)?;
    let (saturated, permeability) = spec.hydraulics();
    let saturated = if saturated {
        let Some(w) = water else {
            return Err(ctx.err(
                table.clone().key("saturated"),
                "a saturated material needs a [water] table (water table elevation and properties)",
            ));
        };
        let Some(k) = permeability else {
            return Err(ctx.err(
                table.clone().key("saturated"),
                "a saturated material needs `permeability` (hydraulic conductivity, m/s)",
            ));
        };
        let k = ctx.non_negative(table.clone().key("permeability"), k)?;
        let Some(e0) = spec.void_ratio() else {
            return Err(ctx.err(
                table.clone().key("saturated"),
                "a saturated material needs `void_ratio` (initial porosity n0 = e0/(1+e0))",
            ));
        };
        let e0 = ctx.positive(table.clone().key("void_ratio"), e0, "")?;
        let sat = Saturation::from_mixture(k, density, e0, w.density);
        if sat.solid_density <= w.density {
            return Err(ctx.err(
                table.clone().key("density"),
                format!(
                    "the mixture density {density} kg/m³ with void ratio {e0} gives a grain density of {:.0} kg/m³, not above water's",
                    sat.solid_density
                ),
            ));
        }
        Some(Saturation {
            above_table: spec.common().saturated_above_table,
            ..sat
        })
    } else {
        if spec.common().saturated_above_table {
            return Err(ctx.err(
                table.clone().key("saturated_above_table"),
                "`saturated_above_table` is only used by a saturated material (set `saturated = true`)",
            ));
        }
        if permeability.is_some() {
            return Err(ctx.err(
                table.clone().key("permeability"),
                "`permeability` is only used by a saturated material (set `saturated = true`)",
            ));
        }
        None
    };
    Ok(Material {
        name: name.to_string(),
        model: built.model,
        density,
        k0: built.k0,
        saturated,
    })
}

/// A constitutive model built from a material table, with its at-rest ratio.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct BuiltModel {
    /// The model.
    pub(crate) model: AnyModel,
    /// At-rest ratio K0 (theory.md 7.2): the table's `k0`, else the model's own.
    pub(crate) k0: f64,
}

/// Validates the model keys of the material table at `table` and builds the model. Shared by
/// case files (`material[k]`) and element specs (`material`).
pub(crate) fn material_model(
    ctx: &Ctx<'_>,
    table: &KeyPath,
    spec: &MaterialSpec,
) -> Result<BuiltModel, InputError> {
    let model = match spec {
        MaterialSpec::LinearElastic(m) => linear_elastic(ctx, table, m)?,
        MaterialSpec::Mcc(m) => mcc(ctx, table, m)?,
        MaterialSpec::Sanisand(m) => sanisand(ctx, table, m, false)?,
        MaterialSpec::SanisandSf(m) => sanisand(ctx, table, m, true)?,
    };
    let k0 = match spec.common().k0 {
        Some(v) => ctx.positive(table.clone().key("k0"), v, "")?,
        None => model.at_rest_k0(),
    };
    Ok(BuiltModel { model, k0 })
}

/// Checks `model`, reporting a refused parameter at its case-file key `key(parameter)`.
fn checked(
    ctx: &Ctx<'_>,
    table: &KeyPath,
    model: AnyModel,
    key: fn(&'static str) -> &'static str,
) -> Result<AnyModel, InputError> {
    model
        .validate()
        .map_err(|e| ctx.param(table, key(e.key), e))?;
    Ok(model)
}

/// `linear-elastic`: the keys are the parameters' names.
fn linear_elastic(
    ctx: &Ctx<'_>,
    table: &KeyPath,
    m: &LinearElasticSpec,
) -> Result<AnyModel, InputError> {
    let model = LinearElastic {
        young_modulus: m.young_modulus,
        poisson_ratio: m.poisson_ratio,
    };
    checked(ctx, table, model.into(), |p| p)
}

/// `mcc`: exactly one of `M` (the parameter `m`) and `phi`; the other keys are the parameters'
/// names.
fn mcc(ctx: &Ctx<'_>, table: &KeyPath, m: &MccSpec) -> Result<AnyModel, InputError> {
    let at = |key: &str| table.clone().key(key);
    let mm = match (m.m, m.phi) {
        (Some(v), None) => v,
        (None, Some(phi)) => {
            let phi = ctx.finite(&at("phi"), phi)?;
            if !(phi > 0.0 && phi < 90.0) {
                return Err(ctx.err(
                    at("phi"),
                    format!("the friction angle must lie in (0, 90) degrees, found {phi}"),
                ));
            }
            MccParams::m_from_friction_angle(phi)
        }
        (Some(_), Some(_)) => {
            return Err(ctx.err(at("phi"), "give exactly one of `M` and `phi`, not both"));
        }
        (None, None) => {
            return Err(ctx.err(
                table.clone(),
                "missing field `M` or `phi` (give exactly one)",
            ));
        }
    };
    let mut params = MccParams::new(m.kappa, m.lambda, mm, m.void_ratio, m.ocr.unwrap_or(1.0));
    if let Some(nu) = m.nu {
        params.nu = nu;
    }
    if let Some(v) = m.p_min {
        params.p_min = v;
    }
    if let Some(v) = m.pc_min {
        params.pc_min = v;
    }
    let key = |p| match p {
        "m" => "M",
        p => p,
    };
    checked(ctx, table, Mcc { params }.into(), key)
}

/// `sanisand` and, with `is_sf`, `sanisand-sf` (which alone takes the semifluidised keys);
/// `G0`, `M` and `A0` are the parameters `g0`, `m_c` and `a0`.
fn sanisand(
    ctx: &Ctx<'_>,
    table: &KeyPath,
    m: &SanisandSpec,
    is_sf: bool,
) -> Result<AnyModel, InputError> {
    let at = |key: &str| table.clone().key(key);
    let sf_keys = [
        ("x", m.x.is_some()),
        ("c_l", m.c_l.is_some()),
        ("p_th", m.p_th.is_some()),
        ("f_l", m.f_l.is_some()),
        ("n_l", m.n_l.is_some()),
        ("c_r", m.c_r.is_some()),
        ("sf_normalise", m.sf_normalise.is_some()),
    ];
    let sf = if is_sf {
        let required = |key: &str, v: Option<f64>| {
            v.ok_or_else(|| ctx.err(table.clone(), format!("missing field `{key}`")))
        };
        Some(SemifluidParams {
            x: required("x", m.x)?,
            c_l: required("c_l", m.c_l)?,
            p_th: m.p_th.unwrap_or(25e3),
            f_l: m.f_l.unwrap_or(0.01),
            n_l: m.n_l.unwrap_or(8.0),
            c_r: m.c_r.unwrap_or(0.0),
            normalise: m.sf_normalise.unwrap_or(false),
        })
    } else {
        if let Some((key, _)) = sf_keys.iter().find(|(_, present)| *present) {
            return Err(ctx.err(
                at(key),
                "only a `sanisand-sf` material takes this key (use model = \"sanisand-sf\")",
            ));
        }
        None
    };
    let mut numerics = SanisandNumerics::default();
    if let Some(v) = m.stol {
        numerics.stol = v;
    }
    if let Some(v) = m.ftol {
        numerics.ftol = v;
    }
    if let Some(v) = m.dt_min {
        numerics.dt_min = v;
    }
    if let Some(v) = m.max_substeps {
        numerics.max_substeps = v;
    }
    if let Some(v) = m.p_min_ratio {
        numerics.p_min_ratio = v;
    }
    if let Some(v) = m.p_r_ratio {
        numerics.p_r_ratio = v;
    }
    let params = SanisandParams {
        g0: m.g0,
        nu: m.nu,
        m_c: m.m_c,
        c: m.c,
        lambda_c: m.lambda_c,
        e_c_ref: m.e_c_ref,
        xi: m.xi,
        m: m.m,
        h0: m.h0,
        c_h: m.c_h,
        n_b: m.n_b,
        a0: m.a0,
        n_d: m.n_d,
        z_max: m.z_max,
        c_z: m.c_z,
        p_at: m
            .p_at
            .unwrap_or(geosph_core::constants::ATMOSPHERIC_PRESSURE),
        void_ratio: m.void_ratio,
        numerics,
    };
    let key = |p| match p {
        "g0" => "G0",
        "m_c" => "M",
        "a0" => "A0",
        p => p,
    };
    checked(ctx, table, Sanisand { params, sf }.into(), key)
}
