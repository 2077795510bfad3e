//! Where geosph's test suites find the real ground-motion records. The records are not part of
//! the project (users download them from PEER): tests read them from `GEOSPH_MOTION_PATH`, or
//! from the shared folder beside this checkout, and skip with a message when neither exists.
//! A dev-dependency only; nothing here ships in the program.

use std::path::PathBuf;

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
