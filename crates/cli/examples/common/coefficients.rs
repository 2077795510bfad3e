//! The `alpha:delta_v[:delta_s]` arguments of the mode-control examples.

use geosph_sph::stabilisation::StabilisationParams;

/// The coefficients of one `alpha:delta_v[:delta_s]` argument (δ_σ is 0 when not given).
pub type Coefficients = (f64, f64, f64);

/// Parses `alpha:delta_v[:delta_s]`.
pub fn parse(arg: &str) -> Result<Coefficients, String> {
    let f: Vec<&str> = arg.split(':').collect();
    if f.len() < 2 || f.len() > 3 {
        return Err(format!("`{arg}`: expected alpha:delta_v[:delta_s]"));
    }
    let number = |s: &str| {
        s.parse::<f64>()
            .map_err(|e| format!("`{arg}`: `{s}` is not a number ({e})"))
    };
    let delta_s = f.get(2).map_or(Ok(0.0), |s| number(s))?;
    Ok((number(f[0])?, number(f[1])?, delta_s))
}

/// The V1 column's stabilisation for these coefficients: no artificial stress (a gravity-free
/// wave test, theory.md 3.2).
pub fn stabilisation((alpha, delta_v, delta_s): Coefficients) -> StabilisationParams {
    StabilisationParams {
        alpha,
        artificial_stress: 0.0,
        velocity_diffusion: delta_v,
        stress_diffusion: delta_s,
        ..StabilisationParams::default()
    }
}

/// The Courant number of the `GEOSPH_CFL` environment variable, 0.1 (the default) without it.
#[allow(dead_code)]
pub fn cfl() -> f64 {
    std::env::var("GEOSPH_CFL")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0.1)
}
