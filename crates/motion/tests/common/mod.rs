//! Shared helpers of the motion tests: where the real records are.

#![allow(dead_code)]

use geosph_motion::search::{MOTION_PATH_VAR, resolve_record_in};
use std::path::PathBuf;

/// One row of the table of `shared/motions/README.md`: file, dt (s), NPTS, PGA (g) and the
/// time of the peak (s).
pub struct Expected {
    pub file: &'static str,
    pub dt: f64,
    pub npts: usize,
    pub pga_g: f64,
    pub t_peak: f64,
}

/// The README's table.
pub const RECORDS: [Expected; 11] = [
    Expected {
        file: "RSN753_LOMAP_CLS000.AT2",
        dt: 0.005,
        npts: 7995,
        pga_g: 0.6447,
        t_peak: 2.62,
    },
    Expected {
        file: "RSN763_LOMAP_GIL067.AT2",
        dt: 0.005,
        npts: 7999,
        pga_g: 0.3585,
        t_peak: 3.37,
    },
    Expected {
        file: "RSN808_LOMAP_TRI090.AT2",
        dt: 0.005,
        npts: 7999,
        pga_g: 0.1601,
        t_peak: 13.61,
    },
    Expected {
        file: "RSN813_LOMAP_YBI090.AT2",
        dt: 0.005,
        npts: 7999,
        pga_g: 0.0682,
        t_peak: 11.37,
    },
    Expected {
        file: "RSN77_SFERN_PUL164.AT2",
        dt: 0.01,
        npts: 4172,
        pga_g: 1.2190,
        t_peak: 7.75,
    },
    Expected {
        file: "IELC180.AT2",
        dt: 0.01,
        npts: 4000,
        pga_g: 0.3129,
        t_peak: 2.15,
    },
    Expected {
        file: "RSN1106_KOBE_KJM000.AT2",
        dt: 0.02,
        npts: 7500,
        pga_g: 0.8342,
        t_peak: 8.52,
    },
    Expected {
        file: "RSN1114_KOBE_PRI000.AT2",
        dt: 0.01,
        npts: 4200,
        pga_g: 0.3479,
        t_peak: 9.21,
    },
    Expected {
        file: "RSN1004_NORTHR_SPV360.AT2",
        dt: 0.005,
        npts: 9559,
        pga_g: 0.9320,
        t_peak: 7.79,
    },
    Expected {
        file: "RSN729_SUPER.B_B-IVW360.AT2",
        dt: 0.005,
        npts: 11999,
        pga_g: 0.2076,
        t_peak: 13.62,
    },
    Expected {
        file: "RSN8119_CCHURCH_PRPCW.AT2",
        dt: 0.005,
        npts: 4001,
        pga_g: 0.6697,
        t_peak: 4.82,
    },
];

pub use geosph_testdata::search_path;

/// Every record of the table, resolved along the search path; `None` (with a printed
/// message) only when the default folder is absent and the variable is unset. A set variable
/// that does not lead to the records fails the test.
pub fn records() -> Option<Vec<(&'static Expected, PathBuf)>> {
    let (path, from_env) = search_path();
    if !from_env && !std::path::Path::new(&path).is_dir() {
        eprintln!("SKIPPED: the records folder {path} is absent and {MOTION_PATH_VAR} is not set");
        return None;
    }
    Some(
        RECORDS
            .iter()
            .map(|e| {
                let p = resolve_record_in(std::path::Path::new(e.file), None, Some(&path))
                    .unwrap_or_else(|err| panic!("{err}"));
                (e, p)
            })
            .collect(),
    )
}
