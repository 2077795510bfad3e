//! Standard verification set-ups with known answers (theory.md 8), shared by the tests, the
//! examples that draw the documentation figures, and benchmarks.

use crate::boundary::sides::{SeismicSide, SideCondition, Sides};
use crate::boundary::walls::WallKind;
use crate::lattice::Lattice;
use crate::material::{Material, Saturation, Water};
use crate::model::{InitialStress, ModelSpec, Settings};
use crate::observer::{Observer, ObserverError, StepView};
use crate::particles::Hydraulic;
use crate::stabilisation::StabilisationParams;
use crate::stage::{Stage, StageKind};
use crate::{Simulation, SimulationError};
use geosph_core::{Sym3, Vec2};
use geosph_materials::{AnyModel, LinearElastic};
use std::f64::consts::PI;

/// A rectangular column of one saturated linear-elastic material, periodic sides, fixed and
/// impermeable base, water table at the top surface.
#[derive(Debug, Clone, PartialEq)]
pub struct SaturatedColumn {
    /// Cells across (periodic width = cells × spacing).
    pub width_cells: usize,
    /// Cells up.
    pub height_cells: usize,
    /// Spacing Δx, m.
    pub spacing: f64,
    /// Young's modulus of the skeleton, Pa.
    pub young_modulus: f64,
    /// Poisson's ratio of the skeleton.
    pub poisson_ratio: f64,
    /// Mixture density ρ_t, kg/m³.
    pub density: f64,
    /// Initial void ratio.
    pub void_ratio: f64,
    /// Hydraulic conductivity, m/s.
    pub permeability: f64,
    /// Water bulk modulus K_w, Pa.
    pub water_bulk_modulus: f64,
    /// Gravity, m/s² (0 puts the water table at the base: no hydrostatic pressure).
    pub gravity: f64,
    /// Include the inertial seepage term of eq. 17.
    pub inertial: bool,
    /// How the drained top exchanges water with the outside.
    pub surface_exchange: crate::material::SurfaceExchange,
}

impl SaturatedColumn {
    /// Height H of the column, m.
    pub fn height(&self) -> f64 {
        self.height_cells as f64 * self.spacing
    }

    /// Constrained modulus of the skeleton K + 4G/3, Pa.
    pub fn constrained_modulus(&self) -> f64 {
        let (e, nu) = (self.young_modulus, self.poisson_ratio);
        e * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu))
    }

    /// Porosity n0.
    pub fn porosity(&self) -> f64 {
        self.void_ratio / (1.0 + self.void_ratio)
    }

    /// The model description.
    pub fn spec(&self) -> ModelSpec {
        let mut lattice = Lattice::new(
            Vec2::ZERO,
            self.spacing,
            self.width_cells,
            self.height_cells,
        );
        lattice.cells.fill(Some(0));
        let nu = self.poisson_ratio;
        let water = Water {
            bulk_modulus: self.water_bulk_modulus,
            unit_weight: 9810.0,
            density: 1000.0,
            table: if self.gravity > 0.0 {
                self.height()
            } else {
                0.0
            },
            drained_surface: true,
            inertial_seepage: self.inertial,
            surface_exchange: self.surface_exchange,
        };
        let material = Material {
            name: "saturated soil".into(),
            model: AnyModel::LinearElastic(LinearElastic {
                young_modulus: self.young_modulus,
                poisson_ratio: nu,
            }),
            density: self.density,
            k0: nu / (1.0 - nu),
            // Saturated throughout: without gravity the table sits at the base (no
            // hydrostatic pressure), and the column must not turn dry above it.
            saturated: Some(Saturation {
                above_table: true,
                ..Saturation::from_mixture(
                    self.permeability,
                    self.density,
                    self.void_ratio,
                    water.density,
                )
            }),
        };
        let settings = Settings {
            water: Some(water),
            ..Settings::dry(self.gravity)
        };
        ModelSpec {
            sides: Sides::new(
                SideCondition::Periodic,
                SideCondition::Wall(WallKind::Fixed),
            ),
            initial_stress: InitialStress::K0,
            ..ModelSpec::new(lattice, vec![material], settings)
        }
    }
}

/// Terzaghi's excess pore pressure `u/u0` at relative depth `zeta` below the drained top and
/// time factor `tv` (theory.md eq. 74), summed to convergence.
pub fn terzaghi_excess(zeta: f64, tv: f64) -> f64 {
    let mut u = 0.0;
    for j in 0..400 {
        let m = (2 * j + 1) as f64;
        let term =
            4.0 / (m * PI) * (m * PI * zeta / 2.0).sin() * (-(m * m) * PI * PI / 4.0 * tv).exp();
        u += term;
        if term.abs() < 1e-14 && j > 3 {
            break;
        }
    }
    u
}

/// One isochrone sample: (T_v, U measured, U of the series at the same points, per particle
/// row (ζ, u/u0 measured, u/u0 series)).
pub type IsochroneSample = (f64, f64, f64, Vec<(f64, f64, f64)>);

/// Result of the consolidation benchmark.
#[derive(Debug, Clone, PartialEq)]
pub struct Consolidation {
    /// Initial excess pore pressure u0, Pa.
    pub u0: f64,
    /// Coefficient of consolidation c_v, m²/s.
    pub cv: f64,
    /// Drainage length H' (impermeable base to the drained top row of particles), m.
    pub drainage_length: f64,
    /// For each requested time factor: (T_v, U measured, U of the series at the same points,
    /// isochrone as (ζ, u/u0 measured, u/u0 series) per particle row).
    pub samples: Vec<IsochroneSample>,
    /// Steps taken in the consolidation stage.
    pub steps: u64,
    /// Time step of the consolidation stage, s.
    pub time_step: f64,
}

/// Records isochrones at the requested times.
struct Isochrones<'a> {
    targets: Vec<f64>,
    next: usize,
    column: &'a SaturatedColumn,
    top_row: f64,
    u0: f64,
    drainage_length: f64,
    cv: f64,
    out: Vec<IsochroneSample>,
    dt: f64,
}

impl Observer for Isochrones<'_> {
    fn observe(&mut self, view: &StepView<'_>) -> Result<(), ObserverError> {
        self.dt = view.dt;
        while self.next < self.targets.len()
            && view.stage_time + 0.5 * view.dt >= self.targets[self.next]
        {
            let t = view.stage_time;
            let tv = self.cv * t / (self.drainage_length * self.drainage_length);
            let p = &view.model.particles;
            let water = view.model.settings.water.expect("saturated column");
            let rows = self.column.height_cells;
            let mut sum = vec![(0.0, 0usize); rows];
            for i in 0..p.n_real {
                let row =
                    ((p.reference_position[i].y / self.column.spacing) as usize).min(rows - 1);
                let u = p.pore_pressure[i] - water.hydrostatic(p.position[i].y);
                sum[row].0 += u;
                sum[row].1 += 1;
            }
            let mut iso = Vec::new();
            let (mut meas, mut theo) = (0.0, 0.0);
            for (row, (s, c)) in sum.iter().enumerate().take(rows - 1) {
                let y = (row as f64 + 0.5) * self.column.spacing;
                let zeta = (self.top_row - y) / self.drainage_length;
                let um = s / *c as f64 / self.u0;
                let ut = terzaghi_excess(zeta, tv);
                meas += um;
                theo += ut;
                iso.push((zeta, um, ut));
            }
            let n = (rows - 1) as f64;
            self.out.push((tv, 1.0 - meas / n, 1.0 - theo / n, iso));
            self.next += 1;
        }
        Ok(())
    }
}

/// Terzaghi 1D consolidation (theory.md V6): the column settles under gravity (hydrostatic pore
/// pressure), a surcharge `load` (Pa) is applied on its top row and the undrained state it
/// produces is set directly (excess u0 = Δσ m_v / (m_v + n/K_w) in the water, the rest in the
/// skeleton), so that consolidation starts without a stress wave. Isochrones are recorded at
/// the time factors `tv` (in increasing order). `damping` (1/s) is the mass damping of the
/// consolidation stage: Terzaghi's solution neglects inertia, and without damping the
/// instantaneous drainage of the top sends a pressure wave that rings through the column.
pub fn terzaghi(
    column: &SaturatedColumn,
    load: f64,
    tv: &[f64],
    damping: f64,
) -> Result<Consolidation, SimulationError> {
    let mut sim = Simulation::build(column.spec())?;
    let dx = column.spacing;
    let vs = (column.young_modulus / (2.0 * (1.0 + column.poisson_ratio)) / column.density).sqrt();
    let settle = [Stage {
        name: "geostatic".into(),
        kind: StageKind::Geostatic {
            elastic_initialisation: true,
            damping: PI * vs / column.height(),
            equilibrium: None,
        },
        duration: 0.2,
        stabilisation: StabilisationParams::geostatic(),
    }];
    sim.run(&settle, &mut crate::observer::NoObserver)?;
    let mv = 1.0 / column.constrained_modulus();
    let n = column.porosity();
    let kw = column.water_bulk_modulus;
    let u0 = load * mv / (mv + n / kw);
    let nu = column.poisson_ratio;
    let k0 = nu / (1.0 - nu);
    let top_row = column.height() - 0.5 * dx;
    {
        let p = &mut sim.model_mut().particles;
        for i in 0..p.n_real {
            let top = p.position[i].y > column.height() - dx;
            if top {
                p.external_force[i] = Vec2::new(0.0, -load * dx);
            }
            // Undrained response: the water carries u0, the skeleton Δσ − u0 (oedometric).
            // The drained top row carries the whole load in its skeleton.
            let skeleton = if top { load } else { load - u0 };
            if !top && p.hydraulic[i] == Hydraulic::Saturated {
                p.pore_pressure[i] += u0;
            }
            p.stress[i] += Sym3::new(-k0 * skeleton, -skeleton, -k0 * skeleton, 0.0);
        }
    }
    let h_prime = top_row;
    let cv = column.permeability / (9810.0 * (mv + n / kw));
    let targets: Vec<f64> = tv.iter().map(|t| t * h_prime * h_prime / cv).collect();
    let duration = targets.last().copied().unwrap_or(0.0) * 1.0001 + 1e-6;
    let mut rec = Isochrones {
        targets,
        next: 0,
        column,
        top_row,
        u0,
        drainage_length: h_prime,
        cv,
        out: Vec::new(),
        dt: 0.0,
    };
    let consolidate = [Stage {
        name: "consolidation".into(),
        kind: StageKind::Dynamic { damping },
        duration,
        stabilisation: StabilisationParams::default(),
    }];
    let reports = sim.run(&consolidate, &mut rec)?;
    Ok(Consolidation {
        u0,
        cv,
        drainage_length: h_prime,
        samples: rec.out,
        steps: reports[0].steps,
        time_step: rec.dt,
    })
}

/// The consolidation column used by the test and the documentation figure: 2.5 m of soft
/// saturated soil (E = 10 MPa, ν = 0.3) at Δx = 6.25 cm (40 rows), K_w = 10 MPa (the fluid
/// compressibility then matters and the time step stays affordable), k = 1.5e-3 m/s:
/// c_v = 1.34 m²/s, T_v = 1 after 4.6 s, while the undrained P wave crosses the column in
/// 0.018 s, so consolidation is slow compared with the skeleton dynamics (with k ten times
/// larger, T_v = 0.1 falls within the first wave periods and the error there reaches 5–11 %).
pub fn consolidation_column() -> SaturatedColumn {
    SaturatedColumn {
        width_cells: 4,
        height_cells: 40,
        spacing: 0.0625,
        young_modulus: 10e6,
        poisson_ratio: 0.3,
        density: 2000.0,
        void_ratio: 2.0 / 3.0,
        permeability: 1.5e-3,
        water_bulk_modulus: 10e6,
        gravity: 9.81,
        inertial: true,
        surface_exchange: crate::material::SurfaceExchange::Hydrostatic,
    }
}

/// Analytic surface-to-outcrop transfer function of a uniform elastic layer of height `h` and
/// shear-wave speed `vs` on an elastic half-space with impedance ratio `alpha_z = ρ Vs / (ρ_r V_r)`
/// (theory.md eq. 69).
pub fn layer_transfer(f: f64, h: f64, vs: f64, alpha_z: f64) -> f64 {
    let kh = 2.0 * PI * f / vs * h;
    1.0 / (kh.cos().powi(2) + (alpha_z * kh.sin()).powi(2)).sqrt()
}

/// Amplitude of the discrete Fourier transform of `signal` (uniform step `dt`) at each
/// frequency of `freqs` (a direct sum: exact at any frequency, for short records).
pub fn dft_amplitude(signal: &[f64], dt: f64, freqs: &[f64]) -> Vec<f64> {
    freqs
        .iter()
        .map(|&f| {
            let w = 2.0 * PI * f * dt;
            let (mut re, mut im) = (0.0, 0.0);
            for (k, s) in signal.iter().enumerate() {
                let a = w * k as f64;
                re += s * a.cos();
                im -= s * a.sin();
            }
            (re * re + im * im).sqrt() * dt
        })
        .collect()
}

/// Records the horizontal velocity at a point every `interval` seconds.
struct SurfaceRecorder {
    point: Vec2,
    interval: f64,
    next: f64,
    samples: Vec<f64>,
}

impl Observer for SurfaceRecorder {
    fn observe(&mut self, view: &StepView<'_>) -> Result<(), ObserverError> {
        // Linear sampling at the fixed interval (the time step is far smaller).
        while view.stage_time + 0.5 * view.dt >= self.next {
            let s = view
                .model
                .sample(self.point)
                .ok_or("surface point outside the model")?;
            self.samples.push(s.velocity.x);
            self.next += self.interval;
        }
        Ok(())
    }
}

/// Result of the site-response benchmark (theory.md V1).
#[derive(Debug, Clone, PartialEq)]
pub struct TransferFunction {
    /// Frequencies, Hz.
    pub freqs: Vec<f64>,
    /// Measured |surface / outcrop| at each frequency.
    pub measured: Vec<f64>,
    /// Analytic |H(f)| (eq. 69).
    pub analytic: Vec<f64>,
}

/// Site response of a periodic elastic column (`rows` × 4 at `dx`, shear-wave speed `vs`,
/// ν = 0.3, density `rho`) on a compliant base (half-space `rho_r`, `vr`), excited by a Ricker
/// incident wave of peak frequency `fp` for `duration` seconds. The surface motion is sampled at
/// 200 Hz and divided by the outcrop motion 2 v_in in the frequency domain.
#[allow(clippy::too_many_arguments)]
pub fn site_response(
    rows: usize,
    dx: f64,
    vs: f64,
    rho: f64,
    vr: f64,
    rho_r: f64,
    fp: f64,
    duration: f64,
    freqs: &[f64],
) -> Result<TransferFunction, SimulationError> {
    use crate::boundary::compliant_base::HalfSpace;
    use geosph_motion::{Component, Motion, Ricker, VelocityHistory};
    let ricker = Ricker::new(0.01, fp);
    let vp_r = vr * (2.0 * (1.0 - 0.25) / (1.0 - 2.0 * 0.25f64)).sqrt();
    let mut spec = elastic_periodic_column("layer", dx, rows, rho, vs, 0.3);
    spec.base_motion = Some((Motion::Ricker(ricker), Component::Horizontal));
    spec.sides.base.seismic = SeismicSide::Compliant(HalfSpace {
        density: rho_r,
        s_wave_speed: vr,
        p_wave_speed: vp_r,
    });
    let mut sim = Simulation::build(spec)?;
    let interval = 0.005;
    let height = rows as f64 * dx;
    let mut rec = SurfaceRecorder {
        point: Vec2::new(2.0 * dx, height),
        interval,
        next: 0.0,
        samples: Vec::new(),
    };
    let stages = [Stage {
        name: "site response".into(),
        kind: StageKind::Dynamic { damping: 0.0 },
        duration,
        stabilisation: StabilisationParams {
            artificial_stress: 0.0,
            ..StabilisationParams::default()
        },
    }];
    sim.run(&stages, &mut rec)?;
    let outcrop: Vec<f64> = (0..rec.samples.len())
        .map(|k| 2.0 * ricker.velocity(k as f64 * interval))
        .collect();
    let top = dft_amplitude(&rec.samples, interval, freqs);
    let bottom = dft_amplitude(&outcrop, interval, freqs);
    let alpha_z = rho * vs / (rho_r * vr);
    Ok(TransferFunction {
        freqs: freqs.to_vec(),
        measured: top.iter().zip(&bottom).map(|(a, b)| a / b).collect(),
        analytic: freqs
            .iter()
            .map(|&f| layer_transfer(f, height, vs, alpha_z))
            .collect(),
    })
}

/// A periodic linear-elastic column on a compliant base (theory.md V1): `rows` × 4 particles
/// of spacing `dx` (m), shear-wave speed `vs` (m/s), ν = 0.3, density `rho` (kg/m³), over a
/// half-space of density `rho_r` and shear-wave speed `vr` (ν = 0.25), no gravity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SiteColumn {
    /// Particle rows.
    pub rows: usize,
    /// Particle spacing, m.
    pub dx: f64,
    /// Shear-wave speed of the layer, m/s.
    pub vs: f64,
    /// Density of the layer, kg/m³.
    pub rho: f64,
    /// Shear-wave speed of the half-space, m/s.
    pub vr: f64,
    /// Density of the half-space, kg/m³.
    pub rho_r: f64,
    /// Stabilisation of the shaking stage.
    pub stabilisation: StabilisationParams,
    /// Courant number C_CFL of theory.md eq. 27 (–).
    pub cfl: f64,
}

/// The response of a [`SiteColumn`] to an input motion.
#[derive(Debug, Clone, PartialEq)]
pub struct SiteHistory {
    /// Sampling interval of the histories, s.
    pub interval: f64,
    /// Horizontal velocity at the surface, m/s.
    pub surface: Vec<f64>,
    /// The surface velocity of the analytic solution (the outcrop motion `2 v_in` through the
    /// transfer function of eq. 69 with its phase), m/s.
    pub analytic: Vec<f64>,
    /// Alternating and total energy of the horizontal velocity, summed over the samples.
    pub velocity_checkerboard: crate::checkerboard::AlternatingEnergy,
    /// Alternating and total energy of the shear stress σ_xy, summed over the samples.
    pub shear_stress_checkerboard: crate::checkerboard::AlternatingEnergy,
}

impl SiteHistory {
    /// The rms difference between the surface velocity and the analytic one over the whole
    /// history, over the rms of the analytic one.
    pub fn relative_rms_error(&self) -> f64 {
        let (mut d, mut a) = (0.0, 0.0);
        for (s, e) in self.surface.iter().zip(&self.analytic) {
            d += (s - e) * (s - e);
            a += e * e;
        }
        (d / a).sqrt()
    }
}

impl SiteColumn {
    /// V1's column (theory.md 8): H = 20 m, Vs = 100 m/s, ρ = 1800 kg/m³ on Vr = 400 m/s,
    /// ρ_r = 2200 kg/m³ (α_z = 0.205, f_n = 1.25 (2n + 1) Hz, |H(f_n)| = 4.89), Δx = 0.25 m
    /// (80 rows), with `stabilisation`.
    pub fn v1(stabilisation: StabilisationParams) -> Self {
        SiteColumn {
            rows: 80,
            dx: 0.25,
            vs: 100.0,
            rho: 1800.0,
            vr: 400.0,
            rho_r: 2200.0,
            stabilisation,
            cfl: Settings::dry(0.0).cfl,
        }
    }

    /// Height of the layer, m.
    pub fn height(&self) -> f64 {
        self.rows as f64 * self.dx
    }

    /// Impedance ratio α_z = ρ Vs / (ρ_r V_r).
    pub fn impedance_ratio(&self) -> f64 {
        self.rho * self.vs / (self.rho_r * self.vr)
    }

    /// The model: the column on its compliant base, driven by `motion` (the incident velocity
    /// at the base, horizontal).
    pub fn spec(&self, motion: geosph_motion::Motion) -> ModelSpec {
        use crate::boundary::compliant_base::HalfSpace;
        use geosph_motion::Component;
        let vp_r = self.vr * (2.0 * (1.0 - 0.25) / (1.0 - 2.0 * 0.25f64)).sqrt();
        let mut spec = elastic_periodic_column("layer", self.dx, self.rows, self.rho, self.vs, 0.3);
        spec.settings.cfl = self.cfl;
        spec.base_motion = Some((motion, Component::Horizontal));
        spec.sides.base.seismic = SeismicSide::Compliant(HalfSpace {
            density: self.rho_r,
            s_wave_speed: self.vr,
            p_wave_speed: vp_r,
        });
        spec
    }

    /// Runs `motion` (the incident velocity at the base, horizontal) for `duration` seconds and
    /// samples the surface velocity and the checkerboard content every `interval` seconds.
    pub fn respond(
        &self,
        motion: geosph_motion::Motion,
        duration: f64,
        interval: f64,
    ) -> Result<SiteHistory, SimulationError> {
        use geosph_motion::VelocityHistory;
        let mut sim = Simulation::build(self.spec(motion.clone()))?;
        let stencils = crate::checkerboard::LatticeStencils::new(&sim.model().particles, self.dx);
        let mut rec = HistoryRecorder {
            point: Vec2::new(2.0 * self.dx, self.height()),
            interval,
            next: 0.0,
            stencils,
            history: SiteHistory {
                interval,
                surface: Vec::new(),
                analytic: Vec::new(),
                velocity_checkerboard: Default::default(),
                shear_stress_checkerboard: Default::default(),
            },
        };
        let stages = [Stage {
            name: "site response".into(),
            kind: StageKind::Dynamic { damping: 0.0 },
            duration,
            stabilisation: self.stabilisation,
        }];
        sim.run(&stages, &mut rec)?;
        let mut history = rec.history;
        let outcrop: Vec<f64> = (0..history.surface.len())
            .map(|k| 2.0 * motion.velocity(k as f64 * interval))
            .collect();
        history.analytic = layer_response(
            &outcrop,
            interval,
            self.height(),
            self.vs,
            self.impedance_ratio(),
        );
        Ok(history)
    }
}

/// The surface velocity of a uniform undamped elastic layer (height `h`, shear-wave speed
/// `vs`, impedance ratio `alpha_z`) on an elastic half-space whose outcrop moves with
/// `outcrop` (sampled at `dt`): the outcrop spectrum times the complex transfer function
/// `1 / (cos kH + i α_z sin kH)`, `k = ω / vs` (the modulus of eq. 69), zero-padded eightfold
/// so that the response has decayed before it wraps around.
pub fn layer_response(outcrop: &[f64], dt: f64, h: f64, vs: f64, alpha_z: f64) -> Vec<f64> {
    use rustfft::FftPlanner;
    use rustfft::num_complex::Complex;
    let n = (8 * outcrop.len()).next_power_of_two();
    let mut x: Vec<Complex<f64>> = (0..n)
        .map(|k| Complex::new(outcrop.get(k).copied().unwrap_or(0.0), 0.0))
        .collect();
    let mut planner = FftPlanner::new();
    planner.plan_fft_forward(n).process(&mut x);
    for (k, xk) in x.iter_mut().enumerate() {
        // Frequency of bin k (negative above n/2); the transfer function of a real system is
        // conjugate-symmetric.
        let f = if k <= n / 2 {
            k as f64
        } else {
            k as f64 - n as f64
        } / (n as f64 * dt);
        let kh = 2.0 * PI * f / vs * h;
        *xk /= Complex::new(kh.cos(), alpha_z * kh.sin());
    }
    planner.plan_fft_inverse(n).process(&mut x);
    x[..outcrop.len()].iter().map(|c| c.re / n as f64).collect()
}

/// Records the surface velocity and the checkerboard content of a [`SiteColumn`].
struct HistoryRecorder {
    point: Vec2,
    interval: f64,
    next: f64,
    stencils: crate::checkerboard::LatticeStencils,
    history: SiteHistory,
}

impl Observer for HistoryRecorder {
    fn observe(&mut self, view: &StepView<'_>) -> Result<(), ObserverError> {
        while view.stage_time + 0.5 * view.dt >= self.next {
            let p = &view.model.particles;
            let s = view
                .model
                .sample(self.point)
                .ok_or("surface point outside the model")?;
            self.history.surface.push(s.velocity.x);
            let h = &mut self.history;
            h.velocity_checkerboard
                .add(self.stencils.energy(p, |i| p.velocity[i].x));
            h.shear_stress_checkerboard
                .add(self.stencils.energy(p, |i| p.stress[i].xy));
            self.next += self.interval;
        }
        Ok(())
    }
}

/// Kinetic plus elastic energy of the real particles at every step (per unit thickness).
struct EnergyRecorder(Vec<(f64, f64)>);

impl Observer for EnergyRecorder {
    fn observe(&mut self, view: &StepView<'_>) -> Result<(), ObserverError> {
        let p = &view.model.particles;
        let mut e = 0.0;
        for i in 0..p.n_real {
            let (s, d) = (p.stress[i], p.strain[i]);
            e += 0.5 * p.mass[i] * p.velocity[i].norm2();
            e += 0.5 * p.volume[i] * (s.xx * d.xx + s.yy * d.yy + 2.0 * s.xy * d.xy);
        }
        self.0.push((view.stage_time, e));
        Ok(())
    }
}

/// Energy history of a periodic elastic column (`rows` × 4 at 0.25 m, Vs = 100 m/s, ν = 0.3,
/// ρ = 1800 kg/m³, no gravity) through which a 5 Hz Ricker pulse travels (theory.md V2): on a
/// compliant base over a half-space equal to the column (`compliant`), or on a rigid base
/// moving with the outcrop motion (twice the incident pulse). `component` selects S or P.
pub fn pulse_energy(
    rows: usize,
    compliant: bool,
    component: geosph_motion::Component,
    duration: f64,
) -> Result<Vec<(f64, f64)>, SimulationError> {
    pulse_energy_with(
        rows,
        compliant,
        component,
        duration,
        StabilisationParams {
            artificial_stress: 0.0,
            ..StabilisationParams::default()
        },
    )
}

/// [`pulse_energy`] with the given stabilisation.
pub fn pulse_energy_with(
    rows: usize,
    compliant: bool,
    component: geosph_motion::Component,
    duration: f64,
    stabilisation: StabilisationParams,
) -> Result<Vec<(f64, f64)>, SimulationError> {
    use crate::boundary::compliant_base::HalfSpace;
    use geosph_motion::{Motion, Ricker};
    let (vs, nu, rho, dx): (f64, f64, f64, f64) = (100.0, 0.3, 1800.0, 0.25);
    let vp = vs * (2.0 * (1.0 - nu) / (1.0 - 2.0 * nu)).sqrt();
    let amplitude = if compliant { 0.01 } else { 0.02 };
    let mut spec = elastic_periodic_column("column", dx, rows, rho, vs, nu);
    spec.base_motion = Some((Motion::Ricker(Ricker::new(amplitude, 5.0)), component));
    if compliant {
        spec.sides.base.seismic = SeismicSide::Compliant(HalfSpace {
            density: rho,
            s_wave_speed: vs,
            p_wave_speed: vp,
        });
    }
    let mut sim = Simulation::build(spec)?;
    let mut energy = EnergyRecorder(Vec::new());
    let stages = [Stage {
        name: "pulse".into(),
        kind: StageKind::Dynamic { damping: 0.0 },
        duration,
        stabilisation,
    }];
    sim.run(&stages, &mut energy)?;
    Ok(energy.0)
}

/// A dry linear-elastic column of `rows` × 4 particles of spacing `dx` (density `rho`, shear
/// wave speed `vs`, Poisson ratio `nu`), periodic sides, a fixed base wall, no gravity.
fn elastic_periodic_column(
    name: &str,
    dx: f64,
    rows: usize,
    rho: f64,
    vs: f64,
    nu: f64,
) -> ModelSpec {
    let g = rho * vs * vs;
    let mut lattice = Lattice::new(Vec2::ZERO, dx, 4, rows);
    lattice.cells.fill(Some(0));
    let material = Material {
        name: name.into(),
        model: AnyModel::LinearElastic(LinearElastic {
            young_modulus: 2.0 * g * (1.0 + nu),
            poisson_ratio: nu,
        }),
        density: rho,
        k0: nu / (1.0 - nu),
        saturated: None,
    };
    ModelSpec {
        sides: Sides::new(
            SideCondition::Periodic,
            SideCondition::Wall(WallKind::Fixed),
        ),
        ..ModelSpec::new(lattice, vec![material], Settings::dry(0.0))
    }
}
