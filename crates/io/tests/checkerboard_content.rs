//! Checkerboard content (issue 15, theory.md 3.3) of the velocity, shear stress and excess
//! pore pressure in two of the issue's settings: the elastic slope of seed 3.1 under the Loma
//! Prieta record at a CI resolution, and a liquefying saturated SANISAND-Sf column. The content
//! is the energy of the row- and column-alternating part of a field over its energy, summed over
//! the shaking (`geosph_sph::checkerboard`).

use geosph_sph::Simulation;
use geosph_sph::checkerboard::CheckerboardRecorder;
use std::path::Path;

/// Runs `text` and returns its recorder.
fn content(text: &str, folder: &Path, name: &str) -> CheckerboardRecorder {
    let plan = geosph_io::plan::from_text(text, &folder.join(format!("{name}.toml")), folder, name)
        .unwrap();
    let mut sim = Simulation::build(plan.model.clone()).unwrap();
    let mut rec = CheckerboardRecorder::new(0.01);
    sim.run(&plan.stages, &mut rec).unwrap();
    println!(
        "{name}: velocity {:.2e}, shear stress {:.2e}, excess pore pressure {:.2e}",
        rec.velocity.content(),
        rec.shear_stress.content(),
        rec.excess_pore_pressure.content()
    );
    rec
}

/// Sets `[solver] velocity_diffusion` and `stress_diffusion` of a case text.
fn with_diffusions(text: &str, delta_v: f64, delta_s: f64) -> String {
    let mut doc: toml_edit::DocumentMut = text.parse().unwrap();
    if doc.get("solver").is_none() {
        doc["solver"] = toml_edit::table();
    }
    doc["solver"]["velocity_diffusion"] = toml_edit::value(delta_v);
    doc["solver"]["stress_diffusion"] = toml_edit::value(delta_s);
    doc.to_string()
}

/// The elastic slope of seed 3.1 at 1 m spacing, 3 s of geostatic settling and the first 12 s
/// of the record (its strong part).
fn elastic_slope() -> String {
    let mut doc: toml_edit::DocumentMut = geosph_io::templates::ELASTIC_SLOPE.parse().unwrap();
    doc["domain"]["spacing"] = toml_edit::value(1.0);
    doc["stage"]
        .as_array_of_tables_mut()
        .unwrap()
        .iter_mut()
        .nth(1)
        .unwrap()["duration"] = toml_edit::value(12.0);
    doc.to_string()
}

#[test]
fn elastic_slope_under_a_record() {
    let Some(folder) = geosph_testdata::records_folder() else {
        return;
    };
    let plain = content(
        &with_diffusions(&elastic_slope(), 0.0, 0.0),
        &folder,
        "slope, no diffusion",
    );
    let damped = content(&elastic_slope(), &folder, "slope, defaults");
    // Measured: velocity 4.9e-3 without the diffusions, 2.5e-4 with the defaults; shear
    // stress 7.5e-3 and 6.3e-3, the same at the Courant numbers of 0.1, 0.2 and 0.4 (4.8e-3, 2.4e-4,
    // 7.5e-3 and 6.2e-3 with the compliant base's first form, theory.md 6.4).
    judge(&plain, &damped, 10.0);
}

/// The issue's bound (1e-3 of the energy) on the velocity and the excess pore pressure with
/// the defaults (the velocity diffusion), and a reduction of the velocity's content by at least
/// `factor` against a run without the diffusions. With the defaults the shear stress does NOT
/// meet the issue's 1e-3 (the alternating stress is frozen in, theory.md 3.3; the optional
/// stress diffusion reaches it, see the last test); the bound on it, 2e-2, only keeps it from
/// growing.
fn judge(plain: &CheckerboardRecorder, damped: &CheckerboardRecorder, factor: f64) {
    let (v0, v1) = (plain.velocity.content(), damped.velocity.content());
    assert!(v1 < 1e-3, "velocity {v1}");
    assert!(v1 * factor < v0, "velocity {v0} -> {v1}");
    assert!(damped.excess_pore_pressure.content() < 1e-3);
    assert!(damped.shear_stress.content() < 2e-2);
}

/// A saturated SANISAND-Sf column (8 m, 6 m of sand over 2 m of rock, 0.5 m spacing, periodic
/// sides, compliant base) that a strong Ricker pulse liquefies, and 3 s after it.
fn liquefying_column() -> String {
    let sand = geosph_testdata::SEED_SAND;
    format!(
        r#"
[case]
name = "column"

[domain]
x = [0.0, 2.0]
y = [0.0, 8.0]
spacing = 0.5
initial_stress = "k0"

[water]
table = 8.0
bulk_modulus = 1e9

[[material]]
name = "sand"
model = "sanisand-sf"
density = 2070.0
saturated = true
permeability = 1e-4
{sand}
x = 20.0
c_l = 600.0
p_th = 25e3

[[material]]
name = "rock"
model = "linear-elastic"
density = 2200.0
young_modulus = 250e6
poisson_ratio = 0.25

[[region]]
material = "sand"
rectangle = [[0.0, 2.0], [2.0, 8.0]]

[[region]]
material = "rock"
rectangle = [[0.0, 0.0], [2.0, 2.0]]

[boundaries]
left = "periodic"
right = "periodic"
base = "fixed"
dynamic_base = "compliant"

[boundaries.half_space]
density = 2200.0
young_modulus = 250e6
poisson_ratio = 0.25

[motion]
type = "ricker"
component = "horizontal"
amplitude = 0.4
peak_frequency = 3.0

[[stage]]
name = "geostatic"
kind = "geostatic"
duration = 0.5
damping = "auto"

[[stage]]
name = "shaking"
kind = "dynamic"
duration = 4.0
"#
    )
}

#[test]
fn liquefying_saturated_column() {
    let folder = Path::new(".");
    let plain = content(
        &with_diffusions(&liquefying_column(), 0.0, 0.0),
        folder,
        "column, no diffusion",
    );
    let damped = content(&liquefying_column(), folder, "column, defaults");
    // Measured: velocity 8.6e-3 without the velocity and stress diffusions, 2.7e-4 with the
    // defaults; excess pore pressure 5.4e-4 and 1.3e-4; shear stress 6.2e-3 and 1.3e-2 (1.0e-2
    // with the Courant number of 0.1 used before issue 16, theory.md 4.2, the same at 0.4; with the compliant
    // base's first form, theory.md 6.4: 8.9e-3, 3.5e-4, 3.3e-4, 1.2e-4, 6.0e-3 and 1.3e-2).
    judge(&plain, &damped, 10.0);
}

/// The optional stress diffusion (theory.md 3.3) reaches what the velocity terms cannot: the
/// alternating shear stress of the liquefying column.
#[test]
fn liquefying_saturated_column_with_the_stress_diffusion() {
    let diffused = content(
        &with_diffusions(&liquefying_column(), 0.1, 0.1),
        Path::new("."),
        "column, delta_v = 0.1, delta_s = 0.1",
    );
    // The issue's 1e-3 on every field (measured: shear stress 7.1e-4, against 1.0e-2 with the
    // velocity diffusion alone; velocity 1.4e-4; excess pore pressure 3.9e-5).
    assert!(diffused.shear_stress.content() < 1e-3);
    assert!(diffused.velocity.content() < 1e-3);
    assert!(diffused.excess_pore_pressure.content() < 1e-3);
}
