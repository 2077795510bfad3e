//! Built-in case texts: the quickstart case run by `geosph run` without a file, and the
//! commented template written by `geosph init`.

/// The quickstart case (also in `cases/quickstart.toml`).
pub const QUICKSTART: &str = include_str!("../../../cases/quickstart.toml");

/// The commented template of `geosph init`.
pub const TEMPLATE: &str = include_str!("template.toml");

/// The seed's elastic slope (section 3.1) as shipped in `cases/` (used by `geosph bench`).
pub const ELASTIC_SLOPE: &str = include_str!("../../../cases/elastic_slope_loma_prieta.toml");

/// The seed's liquefaction slope (section 4) as shipped in `cases/` (used by `geosph bench`).
pub const LIQUEFACTION_SLOPE: &str = include_str!("../../../cases/liquefaction_slope.toml");
