//! Built-in case texts: the quickstart case run by `geosph run` without a file, and the
//! commented template written by `geosph init`.

/// The quickstart case (also in `cases/quickstart.toml`).
pub const QUICKSTART: &str = include_str!("../../../cases/quickstart.toml");

/// The commented template of `geosph init`.
pub const TEMPLATE: &str = include_str!("template.toml");
