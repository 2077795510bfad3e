//! Bitwise end-state regression (issue 13): three small runs whose complete particle state at the
//! end (every particle column of the model and of its free-field columns, each material point's
//! internal variables, the clock and the steps of each stage) must stay bit for bit what it was
//! before the restructuring of the solver. A restructuring that changes the order of a single
//! floating-point sum changes the digest, so this test tells "moved code" from "changed physics".
//!
//! The digests were recorded at commit 0b167b1 (before the restructuring of issue 13). If a
//! deliberate change of the physics moves them, record the new values and say why here and in
//! the commit. Changes so far:
//! - issue 14: the free-field sides' boundary particles move with the edge of the model and
//!   their dashpots take the edge soil's current impedance (quickstart and slope; the column,
//!   without free-field sides, is unchanged).
//! - issue 15: the MCC p_c at the switch is OCR times the size of the yield surface through the
//!   stress, and a geostatic stage with the elastic stand-ins is followed by a re-equilibration
//!   with the real models (slope and column; the quickstart, all linear elastic, is unchanged).
//! - issue 15: the velocity diffusion (theory.md 3.3) is on by default, δ_v = 0.1 (all three;
//!   the column's geostatic stages now settle in 8,810 and 2,944 steps instead of 5,501 and
//!   1,534).
//! - issue 15: a geostatic stage, which holds the pore pressure, takes the time step of the
//!   skeleton's P wave, without the water's stiffness (theory.md 4.2, decision 63: the column
//!   and the slope, whose geostatic stages now take 3,078 / 1,093 and 1,539 / 1,539 steps; the
//!   dry quickstart is unchanged). The optional stress diffusion, off by default, leaves all
//!   three unchanged.
//! - issue 15: each particle carries the water a drained surface has let out (ponded water,
//!   theory.md 2.9, decision 65), a new column that the default `surface_exchange =
//!   "hydrostatic"` leaves at zero: the states only gain 8 bytes per particle. Encoded without
//!   that column, all three digests are the ones recorded before it (checked).
//! - issue 15: the pore-pressure diffusion (theory.md 3.3) is on by default, δ_p = 0.02, with
//!   the undrained P-wave speed and only for what the Darcy term lacks (the slope; the column's
//!   sand, k = 1e-4 m/s at 0.5 m, is permeable enough for the term to be zero there, and the
//!   quickstart is dry: both unchanged).
//! - issue 14: the normal dashpot of a free-field side takes the skeleton's P-wave impedance
//!   also where the soil is saturated (theory.md 6.3, decision 46: the slope; the column has no
//!   free-field sides and the quickstart is dry: both unchanged).
//! - issue 15 (review): eqs. 28 and 29 in one helper each, shared by the time step and the
//!   pore-pressure diffusion; the diffusion's undrained speed now rounds `K_w/n/ρ` as the time
//!   step does instead of `K_w/(n ρ)` (the slope: with the old rounding kept, all three digests
//!   were unchanged, checked; the column's sand has no diffusion, the quickstart no water).
//! - issue 15: the compliant base's dummies take the antisymmetric image of the soil through
//!   the base line in σ_xy and σ_yy (theory.md 6.4, decision 66: all three).
//! - issue 16: the default Courant number is 0.2 instead of 0.1 (theory.md 4.2, decision 67:
//!   all three take half the steps; the compliant base's new dashpot limit does not bind in
//!   any of them, their bottom layer being the half-space's own rock).
//!
//! The three runs:
//! - the built-in quickstart (layered elastic slope, free-field sides, compliant base, Ricker
//!   pulse), with its stages shortened;
//! - a saturated SANISAND-Sf column (periodic sides, compliant base) under a Ricker pulse strong
//!   enough to raise the pore pressure;
//! - a small saturated slope (MCC clay on SANISAND-Sf sand on elastic rock, water table, free-field
//!   sides, compliant base), coarse.

use geosph_core::persist::Encoder;
use geosph_sph::Simulation;
use geosph_sph::observer::NoObserver;
use std::path::Path;

/// FNV-1a, 64 bit: a digest that depends on every byte and its order.
fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Runs `text` to its end and returns (digest, bytes) of its complete particle state.
fn end_state(text: &str, name: &str) -> (u64, usize, Vec<u64>) {
    let plan = geosph_io::plan::from_text(
        text,
        Path::new(&format!("{name}.toml")),
        Path::new("."),
        name,
    )
    .unwrap();
    let stages = plan.stages.clone();
    let mut sim = Simulation::build(plan.model.clone()).unwrap();
    let reports = sim.run(&stages, &mut NoObserver).unwrap();
    let mut e = Encoder::new();
    encode_state(&sim, &mut e);
    let bytes = e.into_bytes();
    let steps = reports.iter().map(|r| r.steps).collect();
    let p = &sim.model().particles;
    let ru = (0..p.n_real)
        .filter(|&i| p.vertical_stress_ref[i] > 0.0)
        .map(|i| (p.pore_pressure[i] - p.pore_pressure_ref[i]) / p.vertical_stress_ref[i])
        .fold(0.0, f64::max);
    println!("{name}: largest excess pore pressure over the initial vertical total stress {ru:.3}");
    (fnv1a(&bytes), bytes.len(), steps)
}

/// Every particle column, the clock, and the same for each free-field column.
fn encode_state(sim: &Simulation, e: &mut Encoder) {
    let model = sim.model();
    model.particles.save_state(e);
    e.f64(model.time());
    e.put(&model.step());
    e.put(&sim.columns().len());
    for column in sim.columns() {
        column.model().particles.save_state(e);
        e.f64(column.model().time());
        e.put(&column.model().step());
    }
}

/// The quickstart with its stages cut to 0.4 s of geostatic settling and 0.4 s of shaking.
fn quickstart() -> String {
    let mut doc: toml_edit::DocumentMut = geosph_io::templates::QUICKSTART.parse().unwrap();
    let stages = doc["stage"].as_array_of_tables_mut().unwrap();
    for stage in stages.iter_mut() {
        stage["duration"] = toml_edit::value(0.4);
    }
    doc.to_string()
}

const SAND: &str = r#"
[[material]]
name = "sand"
model = "sanisand-sf"
density = 2070.0
saturated = true
permeability = 1e-4
G0 = 125.0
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
void_ratio = 0.81
x = 20.0
c_l = 600.0
p_th = 25e3

[[material]]
name = "rock"
model = "linear-elastic"
density = 2200.0
young_modulus = 250e6
poisson_ratio = 0.25
"#;

fn saturated_column() -> String {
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
{SAND}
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
duration = 1.0
"#
    )
}

fn saturated_slope() -> String {
    format!(
        r#"
[case]
name = "slope"

[domain]
x = [0.0, 40.0]
y = [0.0, 10.0]
spacing = 1.0
initial_stress = "k0"

[water]
table = 7.0
bulk_modulus = 1e9

[[material]]
name = "clay"
model = "mcc"
density = 2000.0
kappa = 0.02
lambda = 0.13
phi = 25.0
nu = 0.3
void_ratio = 0.7
ocr = 4.0
{SAND}
[[region]]
material = "clay"
polygon = [[0.0, 7.0], [25.0, 7.0], [16.0, 10.0], [0.0, 10.0]]

[[region]]
material = "sand"
rectangle = [[0.0, 2.0], [40.0, 7.0]]

[[region]]
material = "rock"
rectangle = [[0.0, 0.0], [40.0, 2.0]]

[boundaries]
left = "free-slip"
right = "free-slip"
base = "fixed"
dynamic_left = "free-field"
dynamic_right = "free-field"
dynamic_base = "compliant"

[boundaries.half_space]
density = 2200.0
young_modulus = 250e6
poisson_ratio = 0.25

[motion]
type = "ricker"
component = "horizontal"
amplitude = 0.3
peak_frequency = 2.0

[[stage]]
name = "geostatic"
kind = "geostatic"
duration = 0.5
damping = "auto"

[[stage]]
name = "shaking"
kind = "dynamic"
duration = 0.8
"#
    )
}

/// Compares with the recorded digest and prints what was measured (to record new values).
fn check(name: &str, got: (u64, usize, Vec<u64>), want: (u64, usize, &[u64])) {
    println!(
        "{name}: digest {:#018x}, {} bytes, steps per stage {:?}",
        got.0, got.1, got.2
    );
    assert_eq!(got.2, want.2, "{name}: steps per stage changed");
    assert_eq!(got.1, want.1, "{name}: size of the encoded state changed");
    assert_eq!(
        got.0, want.0,
        "{name}: the end state is no longer bit for bit what it was"
    );
}

#[test]
fn quickstart_end_state_is_bitwise_unchanged() {
    check(
        "quickstart",
        end_state(&quickstart(), "quickstart"),
        (0xde53_36d8_2d5e_2dcb, 1_127_000, &[1231, 1232]),
    );
}

#[test]
fn saturated_sanisand_sf_column_end_state_is_bitwise_unchanged() {
    check(
        "column",
        end_state(&saturated_column(), "column"),
        (0x1063_09c0_1ab8_280b, 24_424, &[1539, 590, 8723]),
    );
}

#[test]
fn saturated_free_field_slope_end_state_is_bitwise_unchanged() {
    check(
        "slope",
        end_state(&saturated_slope(), "slope"),
        (0xcc5a_c277_c3b7_9881, 192_500, &[770, 770, 3507]),
    );
}
