//! The water table is the phreatic level (issue 15, item 4; theory.md 2.10): a saturated
//! material is saturated below the table and dry above it (its skeleton's weight, no pore
//! pressure, no water stiffness), unless it says `saturated_above_table = true`.
//!
//! A level site of one saturated sand, 10 m deep, the table at mid-depth, periodic sides, at
//! rest (eq. 68) and through a geostatic stage; then a vertical P pulse from a compliant base,
//! whose travel time tells the undrained speed below the table from the dry one above.

use geosph_sph::Simulation;
use geosph_sph::particles::Hydraulic;

const CASE: &str = r#"
[case]
name = "water_table"

[domain]
x = [0.0, 1.0]
y = [0.0, 10.0]
spacing = 0.25
initial_stress = "k0"

[water]
table = 5.0
bulk_modulus = 1e9

[[material]]
name = "sand"
model = "linear-elastic"
density = 2000.0
young_modulus = 50e6
poisson_ratio = 0.3
saturated = true
permeability = 1e-5
void_ratio = 0.8
ABOVE

[[region]]
material = "sand"
rectangle = [[0.0, 0.0], [1.0, 10.0]]

[boundaries]
left = "periodic"
right = "periodic"
base = "fixed"

[[stage]]
name = "geostatic"
kind = "geostatic"
duration = 2.0
damping = "auto"
"#;

fn build(above: &str) -> (geosph_io::Plan, Simulation) {
    let folder = std::env::temp_dir();
    let text = CASE.replace("ABOVE", above);
    let plan = geosph_io::plan::from_text(&text, &folder.join("wt.toml"), &folder, "wt").unwrap();
    let sim = Simulation::build(plan.model.clone()).unwrap();
    (plan, sim)
}

#[test]
fn soil_above_the_table_is_dry_and_below_it_saturated() {
    let (_, sim) = build("");
    let p = &sim.model().particles;
    let (g, rho_w) = (9.81, 1000.0);
    let n0 = 0.8 / 1.8;
    let rho_s = (2000.0 - n0 * rho_w) / (1.0 - n0);
    let rho_d = (1.0 - n0) * rho_s;
    let (mut dry, mut wet) = (0, 0);
    for i in 0..p.n_real {
        let y = p.position[i].y;
        // Overburden of dry soil above the table and saturated soil below it, to mid-particle.
        let depth = 10.0 - y;
        let total = if y > 5.0 {
            rho_d * g * depth
        } else {
            rho_d * g * 5.0 + 2000.0 * g * (5.0 - y)
        };
        if y > 5.0 {
            dry += 1;
            assert_eq!(p.hydraulic[i], Hydraulic::Dry, "y = {y}");
            assert_eq!(p.pore_pressure[i], 0.0, "y = {y}");
            assert!(
                (p.density[i] - rho_d).abs() < 1e-9,
                "y = {y}: {}",
                p.density[i]
            );
        } else {
            wet += 1;
            assert_eq!(p.hydraulic[i], Hydraulic::Saturated, "y = {y}");
            let hydrostatic = rho_w * g * (5.0 - y);
            assert!((p.pore_pressure[i] - hydrostatic).abs() < 1e-6 * hydrostatic.max(1.0));
            assert_eq!(p.density[i], 2000.0);
        }
        // The at-rest effective stress of eq. 68 from those weights (exact on the lattice).
        let sv = -p.stress[i].yy;
        let expected = total - p.pore_pressure[i];
        assert!(
            (sv - expected).abs() < 1e-9 * expected.max(1.0),
            "y = {y}: σ'_v {sv} against {expected}"
        );
    }
    assert_eq!((dry, wet), (80, 80));
    // The old behaviour on request: saturated throughout, no pressure above the table.
    let (_, sim) = build("saturated_above_table = true");
    let p = &sim.model().particles;
    for i in 0..p.n_real {
        assert_eq!(p.hydraulic[i], Hydraulic::Saturated);
        assert_eq!(p.density[i], 2000.0);
        if p.position[i].y > 5.0 {
            assert_eq!(p.pore_pressure[i], 0.0);
        }
    }
}

#[test]
fn water_stiffens_the_soil_only_below_the_table() {
    // A uniform vertical compression rate ε̇ (v_y = −ε̇ y) over one tiny step: below the table
    // the pore pressure rises at K_w ε̇ / n0 (the water stiffness of the undrained P-wave
    // speed, eq. 17); above it there is no pore water to compress.
    use geosph_core::Vec2;
    use geosph_sph::boundary::free_field::SideProfiles;
    use geosph_sph::stage::StepMode;
    let (_, mut sim) = build("");
    let rate = 1e-3;
    let mode = StepMode::default();
    sim.model_mut()
        .evaluate(&mode, 0.0, SideProfiles::default())
        .unwrap();
    {
        let p = &mut sim.model_mut().particles;
        p.acceleration.fill(Vec2::ZERO);
        for i in 0..p.len() {
            p.velocity_half[i] = Vec2::new(0.0, -rate * p.position[i].y);
            p.velocity[i] = p.velocity_half[i];
        }
    }
    sim.model_mut()
        .advance(&mode, 0.0, 1e-9, SideProfiles::default())
        .unwrap();
    let model = sim.model();
    let p = &model.particles;
    let expected = 1e9 * rate / (0.8 / 1.8);
    let rates = model.pore_pressure_rates();
    let (mut below, mut above) = (0.0f64, 0.0f64);
    for (x, &r) in p.position[..p.n_real].iter().zip(rates) {
        if (1.0..4.0).contains(&x.y) {
            below = below.max((r - expected).abs() / expected);
        }
        if x.y > 5.0 {
            above = above.max(r.abs());
        }
    }
    println!(
        "below the table: largest relative error {below:.2e}; above: largest |rate| {above:e} Pa/s"
    );
    // The corrected SPH divergence of a linear field is exact to round-off away from the edges
    // (theory.md 1.3), so 1e-6 leaves room only for round-off.
    assert!(below < 1e-6, "{below}");
    assert_eq!(above, 0.0);
}
