//! Where geosph's test suites find the real ground-motion records. The records are not part of
//! the project (users download them from PEER): tests read them from `GEOSPH_MOTION_PATH`, or
//! from the shared folder beside this checkout, and skip with a message when neither exists.
//! It also holds the parameter sets that several suites' case files share. A dev-dependency
//! only; nothing here ships in the program.

use std::path::PathBuf;

/// The seed's SANISAND parameters (Toyoura sand at e0 = 0.81, theory.md 9.3) as `[[material]]`
/// lines, for the case files of the test suites (the model, name and density go around them).
pub const SEED_SAND: &str = "G0 = 125.0
nu = 0.05
M = 1.25
c = 0.712
lambda_c = 0.019
e_c_ref = 0.934
xi = 0.7
m = 0.01
h0 = 7.05
c_h = 0.968
n_b = 1.1
A0 = 0.704
n_d = 3.5
z_max = 30.0
c_z = 3000.0
void_ratio = 0.81";

/// The environment variable of the records' search path (also the program's).
pub const MOTION_PATH_VAR: &str = "GEOSPH_MOTION_PATH";

/// The search path and whether it came from [`MOTION_PATH_VAR`] (`true`) or is the default
/// shared folder beside this checkout (`false`, which may not exist).
pub fn search_path() -> (String, bool) {
    match std::env::var(MOTION_PATH_VAR) {
        Ok(v) if !v.is_empty() => (v, true),
        _ => (
            PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                .join("../../../shared/motions")
                .to_string_lossy()
                .into_owned(),
            false,
        ),
    }
}

/// The search path to hand to geosph, or `None` (with a `SKIPPED` message) when the variable
/// is unset and the default folder is absent.
pub fn records_path() -> Option<String> {
    let (path, from_env) = search_path();
    if from_env || std::path::Path::new(&path).is_dir() {
        Some(path)
    } else {
        eprintln!("SKIPPED: no records folder at {path} and {MOTION_PATH_VAR} unset");
        None
    }
}

/// The first folder of the search path, if any (see [`records_path`]).
pub fn records_folder() -> Option<PathBuf> {
    records_path().and_then(|p| p.split(':').next().map(PathBuf::from))
}
