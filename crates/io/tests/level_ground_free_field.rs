//! Liquefied level ground with free-field sides against the exact 1D answer (issue 14): a level
//! site of dry MCC clay over saturated SANISAND-Sf sand over elastic rock, 40 m wide, under the
//! strong San Fernando (Pacoima Dam) record, once with free-field sides and once with periodic
//! sides (a periodic model of a level site is the 1D answer: its response does not depend on
//! its width). A level site with transparent sides must deform like the free field everywhere,
//! edge columns included.

use geosph_core::Vec2;
use geosph_sph::Simulation;
use geosph_sph::observer::{Observer, ObserverError, StepView};
use std::path::Path;

const CASE: &str = r#"
[case]
name = "level_ground"

[domain]
x = [0.0, 40.0]
y = [0.0, TOP]
spacing = DX
initial_stress = "k0"

[water]
table = TABLE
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

[[material]]
name = "sand"
model = "sanisand-sf"
density = 2070.0
saturated = true
permeability = 1e-4
SEED_SAND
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
material = "clay"
rectangle = [[0.0, TABLE], [40.0, TOP]]

[[region]]
material = "sand"
rectangle = [[0.0, ROCK], [40.0, TABLE]]

[[region]]
material = "rock"
rectangle = [[0.0, 0.0], [40.0, ROCK]]

[boundaries]
SIDES
base = "fixed"
dynamic_base = "compliant"

[boundaries.half_space]
density = 2200.0
young_modulus = 250e6
poisson_ratio = 0.25

[motion]
type = "record"
file = "RECORD"
site = "outcrop"

[[stage]]
name = "geostatic"
kind = "geostatic"
duration = 5.0
damping = "auto"

[[stage]]
name = "shaking"
kind = "dynamic"
duration = SHAKE
"#;

/// The layering (top, water table = top of the sand, top of the rock), spacing and record.
struct Site {
    top: f64,
    table: f64,
    rock: f64,
    dx: f64,
    record: &'static str,
}

/// Columns watched: the edge column, a quarter of the width and the centre.
const COLUMNS: [f64; 3] = [0.5, 10.5, 20.5];

/// Per column, while shaking: the largest |u_x(surface) − u_x(base)| and the r_u history at
/// mid-depth of the sand (every 0.1 s).
#[derive(Default)]
struct LevelGround {
    top: Vec<usize>,
    bottom: Vec<usize>,
    max_relative: Vec<f64>,
    ru: Vec<Vec<f64>>,
    next: f64,
    site_top: f64,
    mid_sand: f64,
}

fn nearest(view: &StepView<'_>, x: Vec2) -> usize {
    let p = &view.model.particles;
    (0..p.n_real)
        .min_by(|&a, &b| {
            (p.position[a] - x)
                .norm2()
                .total_cmp(&(p.position[b] - x).norm2())
        })
        .unwrap()
}

impl Observer for LevelGround {
    fn observe(&mut self, view: &StepView<'_>) -> Result<(), ObserverError> {
        let Some(t) = view.shaking_time else {
            return Ok(());
        };
        if self.top.is_empty() {
            for x in COLUMNS {
                self.top.push(nearest(view, Vec2::new(x, self.site_top)));
                self.bottom.push(nearest(view, Vec2::new(x, 0.0)));
            }
            self.max_relative = vec![0.0; COLUMNS.len()];
            self.ru = vec![Vec::new(); COLUMNS.len()];
        }
        let p = &view.model.particles;
        for k in 0..COLUMNS.len() {
            let rel = p.displacement[self.top[k]].x - p.displacement[self.bottom[k]].x;
            self.max_relative[k] = self.max_relative[k].max(rel.abs());
        }
        if t >= self.next - 0.5 * view.dt {
            self.next += 0.1;
            for (k, &x) in COLUMNS.iter().enumerate() {
                let s = view
                    .model
                    .sample(Vec2::new(x, self.mid_sand))
                    .ok_or("mid-depth")?;
                self.ru[k].push(s.ru);
            }
        }
        Ok(())
    }
}

fn run(site: &Site, sides: &str, shake: f64, folder: &Path) -> LevelGround {
    let text = CASE
        .replace("SIDES", sides)
        .replace("SHAKE", &format!("{shake:.1}"))
        .replace("TOP", &format!("{:.1}", site.top))
        .replace("TABLE", &format!("{:.1}", site.table))
        .replace("ROCK", &format!("{:.1}", site.rock))
        .replace("DX", &format!("{:.2}", site.dx))
        .replace("RECORD", site.record)
        .replace("SEED_SAND", geosph_testdata::SEED_SAND);
    let plan =
        geosph_io::plan::from_text(&text, &folder.join("level.toml"), folder, "level").unwrap();
    let mut sim = Simulation::build(plan.model.clone()).unwrap();
    let mut obs = LevelGround {
        site_top: site.top,
        mid_sand: 0.5 * (site.table + site.rock),
        ..LevelGround::default()
    };
    sim.run(&plan.stages, &mut obs).unwrap();
    obs
}

#[test]
fn liquefied_level_ground_with_free_field_sides_deforms_like_the_periodic_model() {
    let Some(folder) = geosph_testdata::records_folder() else {
        return;
    };
    // The level part of the seed's lateral spread (10 m of clay over 10 m of liquefiable sand
    // over 10 m of rock) at the CI resolution of that case, 2.5 m, under the whole San
    // Fernando record (41.7 s and 5 s of padding).
    let shake = 46.0;
    let site = Site {
        top: 30.0,
        table: 20.0,
        rock: 10.0,
        dx: 2.5,
        record: "RSN77_SFERN_PUL164.AT2",
    };
    let periodic = run(
        &site,
        "left = \"periodic\"\nright = \"periodic\"",
        shake,
        &folder,
    );
    let free_field = run(
        &site,
        "left = \"free-slip\"\nright = \"free-slip\"\ndynamic_left = \"free-field\"\ndynamic_right = \"free-field\"",
        shake,
        &folder,
    );
    let ru_max = periodic.ru[2].iter().fold(0.0f64, |a, &b| a.max(b));
    println!("periodic: largest r_u at mid-depth {ru_max:.3}");
    for (k, x) in COLUMNS.iter().enumerate() {
        let (a, b) = (free_field.max_relative[k], periodic.max_relative[k]);
        let ru_diff = free_field.ru[k]
            .iter()
            .zip(&periodic.ru[k])
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        println!(
            "x = {x:4.1} m: largest surface-base displacement {a:.4} m (free field) vs {b:.4} m (periodic), {:.1} %; largest r_u difference at mid-depth {ru_diff:.3}",
            100.0 * (a - b) / b
        );
        // The issue's bounds: 10 % + 2 cm on the displacement, 0.1 on r_u.
        assert!((a - b).abs() < 0.1 * b + 0.02, "x = {x}: {a} vs {b}");
        assert!(ru_diff < 0.1, "x = {x}: r_u differs by {ru_diff}");
    }
    // The site does liquefy (otherwise the comparison would not test the liquefied state).
    assert!(ru_max > 0.9, "largest r_u {ru_max}");
}
