//! Physical constants and reference values (SI units).

/// Standard gravity, m/s², used to convert records given in g.
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// Default gravitational acceleration of a case, m/s² (theory.md 0.1).
pub const DEFAULT_GRAVITY: f64 = 9.81;

/// Atmospheric reference pressure, Pa (theory.md 0.3).
pub const ATMOSPHERIC_PRESSURE: f64 = 101_325.0;

/// Density of pore water, kg/m³.
pub const WATER_DENSITY: f64 = 1000.0;
