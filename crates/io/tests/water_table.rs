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

/// The vertical velocity of the real particles nearest to `heights` (on the column's first
/// lattice column) at every step of the shaking, with the shaking time.
struct VerticalVelocity {
    heights: Vec<f64>,
    index: Vec<usize>,
    time: Vec<f64>,
    velocity: Vec<Vec<f64>>,
}

impl geosph_sph::observer::Observer for VerticalVelocity {
    fn observe(
        &mut self,
        view: &geosph_sph::observer::StepView<'_>,
    ) -> Result<(), geosph_sph::observer::ObserverError> {
        let Some(t) = view.shaking_time else {
            return Ok(());
        };
        let p = &view.model.particles;
        if self.index.is_empty() {
            self.index = self
                .heights
                .iter()
                .map(|&y| {
                    (0..p.n_real)
                        .min_by(|&a, &b| {
                            let d = |i: usize| {
                                (p.position[i].y - y).abs() + (p.position[i].x - 0.125).abs()
                            };
                            d(a).total_cmp(&d(b))
                        })
                        .unwrap()
                })
                .collect();
        }
        self.time.push(t);
        self.velocity
            .push(self.index.iter().map(|&i| p.velocity[i].y).collect());
        Ok(())
    }
}

/// The onset times (s of shaking) of a vertical Ricker pulse of `frequency` from a compliant
/// base at the two `heights` (m): the first time |v_y| passes a fifth of the lower probe's
/// peak, interpolated between steps.
fn onsets(frequency: f64, heights: [f64; 2]) -> [f64; 2] {
    let t0 = 1.5 / frequency;
    let case = CASE.replace("ABOVE", "").replace(
        "base = \"fixed\"",
        // A half-space of the undrained column's impedance, so that nothing returns from the
        // base: Cp = sqrt(E(1 − ν)/((1 + ν)(1 − 2ν))/ρ) = 1077 m/s.
        "base = \"fixed\"\ndynamic_base = \"compliant\"\n\n[boundaries.half_space]\ndensity = 2000.0\nyoung_modulus = 6.12e8\npoisson_ratio = 0.45",
    ) + &format!(
        r#"
[[stage]]
name = "shaking"
kind = "dynamic"
duration = {}

[motion]
type = "ricker"
component = "vertical"
amplitude = 0.01
peak_frequency = {frequency}
t0 = {t0}
"#,
        2.0 * t0
    );
    let folder = std::env::temp_dir();
    let plan = geosph_io::plan::from_text(&case, &folder.join("wt.toml"), &folder, "wt").unwrap();
    let mut sim = Simulation::build(plan.model.clone()).unwrap();
    let mut obs = VerticalVelocity {
        heights: heights.to_vec(),
        index: Vec::new(),
        time: Vec::new(),
        velocity: Vec::new(),
    };
    sim.run(&plan.stages, &mut obs).unwrap();
    let v0 = obs.velocity[0].clone();
    let level = 0.2
        * obs
            .velocity
            .iter()
            .fold(0.0f64, |m, v| m.max((v[0] - v0[0]).abs()));
    let onset = |k: usize| {
        let n = obs
            .velocity
            .iter()
            .position(|v| (v[k] - v0[k]).abs() > level)
            .expect("the pulse never arrived");
        let a = (obs.velocity[n - 1][k] - v0[k]).abs();
        let b = (obs.velocity[n][k] - v0[k]).abs();
        obs.time[n - 1] + (level - a) / (b - a) * (obs.time[n] - obs.time[n - 1])
    };
    [onset(0), onset(1)]
}

#[test]
fn a_p_wave_is_undrained_below_the_table_and_drained_above_it() {
    // The onset of a vertical pulse from the base crosses the saturated half at the undrained
    // speed of eq. 28 and the dry half at the dry one. Onsets, not peaks: they are timed before
    // the reflections at the table and at the surface reach the upper probe, and the two
    // probes of a pair see the same amplitude (the incident one below, the transmitted one
    // above). Below, the wave is five times faster, so its pulse is shorter: 150 Hz, 7.2 m
    // long (29 particles), whose leading edge reaches the upper probe 1.3 ms before the
    // reflection from the table; above, 25 Hz, 8.3 m (33 particles), probes 1.6 m from the
    // table (the SPH interface is 2h = 0.6 m thick) and 1.4 m from the surface.
    let below = onsets(150.0, [1.125, 3.625]);
    let above = onsets(25.0, [6.625, 8.625]);
    let (below, above) = (2.5 / (below[1] - below[0]), 2.0 / (above[1] - above[0]));
    // Eq. 28 with the material's constants: M = E(1 − ν)/((1 + ν)(1 − 2ν)), n0 = 0.8/1.8,
    // saturated density 2000 kg/m³ below, the dry density (1 − n0) ρ_s above.
    let (e, nu, n0): (f64, f64, f64) = (50e6, 0.3, 0.8 / 1.8);
    let m = e * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu));
    let rho_s = (2000.0 - n0 * 1000.0) / (1.0 - n0);
    let undrained = ((m + 1e9 / n0) / 2000.0).sqrt();
    let dry = (m / ((1.0 - n0) * rho_s)).sqrt();
    println!(
        "speed below the table {below:.1} m/s (undrained {undrained:.1}), above {above:.1} m/s (dry {dry:.1})"
    );
    // 5 %: the SPH dispersion at 29-33 particles per wavelength is about 1 % (V3: 0.4 % at 45),
    // the onsets are timed to a small fraction of the 83 (below) and 340 (above) steps of the
    // crossings, and the two speeds differ by a factor of five. Measured: -3.3 % below (the
    // leading edge of the reflection from the table is not quite absent), -0.2 % above.
    assert!(
        (below / undrained - 1.0).abs() < 0.05,
        "{below} vs {undrained}"
    );
    assert!((above / dry - 1.0).abs() < 0.05, "{above} vs {dry}");
}
