//! The step of a model: Leap-Frog time integration in kick–drift form (theory.md 4.1) and the
//! CFL time step (4.2).
//!
//! Velocities live at half steps, everything else at integer steps. One step is split in two:
//! [`Model::evaluate`] computes the accelerations `a^n` and the integer-time velocity
//! `v^n` at the current state (this is what observers see), and [`Model::advance`] kicks the
//! velocity to `v^{n+1/2}`, updates strain-driven quantities with it and drifts the positions.
//! With a variable step the kick uses `(Δt_{n−1} + Δt_n)/2`, which reduces to the classical
//! `Δt` for a constant step and to the start-up rule `v^{1/2} = v^0 + Δt a^0 / 2` when
//! `Δt_{−1} = 0`.

use crate::boundary::Assignment;
use crate::boundary::free_field::SideProfiles;
use crate::error::{FailedPoint, SimulationError};
use crate::material::{Material, pore_pressure_diffusivity, undrained_p_wave_speed};
use crate::model::Model;
use crate::operators::{Kinematics, pairs_and_corrections, velocity_gradient};
use crate::particles::{Hydraulic, Particles};
use crate::stage::{Models, PorePressure, StepMode};
use crate::stress_diffusion::elastic_strain;
use geosph_core::vec2::Mat2;
use geosph_core::{Sym3, Vec2, sign};
use geosph_materials::MaterialError;
use rayon::prelude::*;
use std::time::Instant;

/// The time-step limits of eq. 27.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeStepLimits {
    /// CFL limit C_CFL h / max(c_p + |v|), s.
    pub cfl: f64,
    /// Pore-pressure diffusion limit C_d h² / max D, s.
    pub diffusion: f64,
    /// Largest c_p + |v| (undrained for saturated particles), m/s.
    pub fastest_wave: f64,
    /// Largest pore-pressure diffusivity D, m²/s.
    pub largest_diffusivity: f64,
    /// Stability limit of the boundaries' explicit dashpots (the compliant base while
    /// shaking), s; infinite without one.
    pub boundary: f64,
}

impl TimeStepLimits {
    /// The step these limits allow, s: the smallest of the three.
    pub fn step(&self) -> f64 {
        self.cfl.min(self.diffusion).min(self.boundary)
    }
}

/// Adds the time since `*t` to `acc` and restarts `*t`.
#[inline]
fn lap(t: &mut Instant, acc: &mut f64) {
    let now = Instant::now();
    *acc += (now - *t).as_secs_f64();
    *t = now;
}

impl Model {
    /// Rebuilds the cell grid and the Verlet lists at the current positions (wrapping periodic
    /// positions first: between rebuilds they may stray outside the period, the lists keep
    /// their images).
    pub(crate) fn rebuild_neighbours(&mut self) -> Result<(), SimulationError> {
        if let Some(per) = self.periodic {
            for x in &mut self.particles.position {
                x.x = per.wrap(x.x);
            }
        }
        let time = self.time;
        let skin = crate::neighbours::SKIN_RATIO * self.kernel.h();
        self.work
            .grid
            .build(
                &self.particles.position,
                self.kernel.support() + skin,
                self.periodic,
            )
            .map_err(|source| SimulationError::Neighbours { time, source })?;
        self.work.neighbours.build(
            &self.work.grid,
            &self.particles.position,
            self.particles.n_real,
            &self.kernel,
            skin,
            self.periodic,
        );
        Ok(())
    }

    /// Rebuilds the cell grid and the Verlet lists at `reference`, the positions of their last
    /// build (a restart: the lists then hold the same entries in the same order as before).
    pub(crate) fn rebuild_neighbours_at(
        &mut self,
        reference: &[Vec2],
    ) -> Result<(), SimulationError> {
        let time = self.time;
        let skin = crate::neighbours::SKIN_RATIO * self.kernel.h();
        self.work
            .grid
            .build(reference, self.kernel.support() + skin, self.periodic)
            .map_err(|source| SimulationError::Neighbours { time, source })?;
        self.work.neighbours.build(
            &self.work.grid,
            reference,
            self.particles.n_real,
            &self.kernel,
            skin,
            self.periodic,
        );
        Ok(())
    }

    /// The step's pairs from the Verlet lists at the current positions, with the correction
    /// matrices, Laplacian normalisation and Shepard sums of the real particles; returns the
    /// number of identity-correction fallbacks.
    fn update_pairs_and_corrections(&mut self) -> usize {
        let n_real = self.particles.n_real;
        pairs_and_corrections(
            &self.work.neighbours,
            &mut self.work.pairs,
            &self.particles.position,
            &self.kernel,
            &self.particles.volume,
            &mut self.work.correction[..n_real],
            &mut self.work.laplacian_norm,
            &mut self.work.kernel_sum,
        )
    }

    /// Rebuilds the neighbour data at the current positions and assigns the boundary particles
    /// for `t^n` in their current mode (used at a stage switch).
    pub(crate) fn refresh_boundaries(
        &mut self,
        free_field: SideProfiles<'_>,
    ) -> Result<(), SimulationError> {
        self.rebuild_neighbours()?;
        self.update_pairs_and_corrections();
        self.assign_boundaries(Assignment::Integer { stage_time: 0.0 }, free_field);
        Ok(())
    }

    /// Computes `a^n` and `v^n` at the current state and returns the time step `Δt_n`
    /// (steps 1–4 of theory.md 4.1, without the kick). `free_field` is the response of the
    /// free-field columns at `t^n` for the model's free-field sides (none for a model without
    /// them).
    pub fn evaluate(
        &mut self,
        mode: &StepMode,
        stage_time: f64,
        free_field: SideProfiles<'_>,
    ) -> Result<f64, SimulationError> {
        let n_real = self.particles.n_real;
        let half_prev = 0.5 * self.dt_prev;
        let mut t = Instant::now();
        // 1. Predicted integer-time velocity for the viscosity and the boundary mirrors.
        {
            let p = &mut self.particles;
            p.velocity[..n_real]
                .par_iter_mut()
                .zip(&p.velocity_half[..n_real])
                .zip(&p.acceleration[..n_real])
                .with_min_len(crate::PAR_MIN_LEN)
                .for_each(|((v, vh), a)| *v = *vh + *a * half_prev);
        }
        lap(&mut t, &mut self.work.timings.integration);
        // 2. Neighbours at x^n (rebuilt only when a particle has moved half the skin) and
        // boundary states.
        if let Some(i) =
            (0..self.particles.len()).find(|&i| !self.particles.position[i].is_finite())
        {
            return Err(self.non_finite("position", i));
        }
        if self.work.neighbours.needs_rebuild(&self.particles.position) {
            lap(&mut t, &mut self.work.timings.integration);
            self.rebuild_neighbours()?;
            lap(&mut t, &mut self.work.timings.grid);
        }
        self.work.correction_fallbacks = self.update_pairs_and_corrections();
        self.work.correction[n_real..].fill(Mat2::IDENTITY);
        lap(&mut t, &mut self.work.timings.correction);
        self.assign_boundaries(Assignment::Integer { stage_time }, free_field);
        lap(&mut t, &mut self.work.timings.boundaries);
        // 3. Total stress, artificial stress and sound speed of every particle; conductivity.
        crate::momentum::prepare(
            &mut self.work.momentum,
            &self.particles,
            &self.materials,
            &self.work.correction,
            mode,
        );
        if self.settings.water.is_some() {
            crate::pore_pressure::permeabilities(
                &self.particles,
                &self.materials,
                &mut self.work.permeability,
            );
        }
        lap(&mut t, &mut self.work.timings.stress_prep);
        if mode.stabilisation.velocity_diffusion > 0.0 {
            // The diffusion's bracket needs the gradient of v^n at x^n (theory.md 3.3).
            self.work.momentum.velocity_gradient.resize(n_real, None);
            crate::operators::real_velocity_gradient(
                &self.work.pairs,
                &self.particles.position,
                &self.particles.volume,
                &self.work.correction,
                &self.particles.velocity,
                &mut self.work.momentum.velocity_gradient,
            );
        }
        crate::momentum::accelerations(
            &mut self.particles,
            &self.work.momentum,
            &self.work.pairs,
            &self.kernel,
            self.spacing,
            self.settings.gravity,
            mode,
        );
        lap(&mut t, &mut self.work.timings.momentum);
        // 4. Corrected integer-time velocity v^n = v^{n-1/2} + Δt_{n-1}/2 a^n.
        {
            let p = &mut self.particles;
            p.velocity[..n_real]
                .par_iter_mut()
                .zip(&p.velocity_half[..n_real])
                .zip(&p.acceleration[..n_real])
                .with_min_len(crate::PAR_MIN_LEN)
                .for_each(|((v, vh), a)| *v = *vh + *a * half_prev);
        }
        if let Some(i) = (0..n_real).find(|&i| !self.particles.acceleration[i].is_finite()) {
            return Err(self.non_finite("acceleration", i));
        }
        let dt = self.time_step(mode.pore_pressure);
        lap(&mut t, &mut self.work.timings.integration);
        Ok(dt)
    }

    /// The error of a failed stress update of particle `i`, which started from the
    /// (tension-positive) stress `start` under the strain increment `de`: the state the update
    /// started from, for the report (the model reports why).
    fn material_failure(
        &self,
        i: usize,
        source: MaterialError,
        start: Sym3,
        de: Sym3,
    ) -> SimulationError {
        let p = &self.particles;
        SimulationError::Material {
            time: self.time,
            particle: p.id[i],
            x: p.position[i].x,
            y: p.position[i].y,
            mean_stress: 0.0 - start.mean(),
            deviatoric_stress: start.von_mises(),
            strain_increment: de.norm(),
            source,
            point: Box::new(FailedPoint {
                material: self.materials[p.material[i] as usize].name.clone(),
                stress: sign::to_model(start),
                // A failed update leaves the state as it was (ConstitutiveModel::update).
                state: p.model_state[i].clone(),
                strain_increment: sign::to_model(de),
            }),
        }
    }

    fn non_finite(&self, what: &'static str, i: usize) -> SimulationError {
        let p = &self.particles;
        SimulationError::NonFinite {
            what,
            time: self.time,
            particle: p.id[i],
            x: p.position[i].x,
            y: p.position[i].y,
        }
    }

    /// Time step of eq. 27 from the sound speeds of the current evaluation (the fixed time
    /// step if one is set), for a step that treats the pore pressure as `pore_pressure` says.
    fn time_step(&self, pore_pressure: PorePressure) -> f64 {
        if let Some(dt) = self.settings.fixed_time_step {
            return dt;
        }
        self.time_step_limits_for(pore_pressure).step()
    }

    /// The two limits of eq. 27 at the current evaluation for a shaking step: the CFL limit
    /// with the undrained mixture P-wave speed of saturated particles (eq. 28) and the
    /// pore-pressure diffusion limit `C_d h² / D`, `D = K_w k / (n γ_w)` (eq. 29; infinite
    /// without saturated soil).
    pub fn time_step_limits(&self) -> TimeStepLimits {
        self.time_step_limits_for(PorePressure::Integrate)
    }

    /// The limits of eq. 27 for a step that treats the pore pressure as `pore_pressure` says.
    /// With [`PorePressure::Hold`] (geostatic stage, theory.md 7.1) the water neither stiffens
    /// the mixture nor diffuses: its pressure is a prescribed load, so only the skeleton's
    /// P wave limits the step (about three times fewer steps for a saturated sand).
    pub fn time_step_limits_for(&self, pore_pressure: PorePressure) -> TimeStepLimits {
        let water = match pore_pressure {
            PorePressure::Integrate => self.settings.water,
            PorePressure::Hold => None,
        };
        let n_real = self.particles.n_real;
        let h = self.kernel.h();
        let p = &self.particles;
        let perm = &self.work.permeability;
        let (fastest, diffusivity) = (0..n_real)
            .into_par_iter()
            .with_min_len(crate::PAR_MIN_LEN)
            .map(|i| {
                let c = self.work.momentum.sound_speed[i];
                match (p.hydraulic[i], water) {
                    (Hydraulic::Saturated, Some(w)) => {
                        let n = p.porosity[i];
                        let cu = undrained_p_wave_speed(c, w.bulk_modulus, n, p.density[i]);
                        let d =
                            pore_pressure_diffusivity(w.bulk_modulus, perm[i], n, w.unit_weight);
                        (cu + p.velocity[i].norm(), d)
                    }
                    _ => (c + p.velocity[i].norm(), 0.0),
                }
            })
            .reduce(|| (0.0, 0.0), |a, b| (a.0.max(b.0), a.1.max(b.1)));
        TimeStepLimits {
            cfl: self.settings.cfl * h / fastest,
            diffusion: if diffusivity > 0.0 {
                self.settings.diffusion_number * h * h / diffusivity
            } else {
                f64::INFINITY
            },
            fastest_wave: fastest,
            largest_diffusivity: diffusivity,
            boundary: self
                .boundaries
                .iter()
                .map(|b| b.time_step_limit(p))
                .fold(f64::INFINITY, f64::min),
        }
    }

    /// Kick, strain update and drift over `dt` (steps 4–9 of theory.md 4.1). With
    /// [`PorePressure::Hold`] (geostatic stage) the pore pressure of saturated particles is kept
    /// at its hydrostatic value instead of integrating eq. 17 (theory.md 7.1). `free_field` is
    /// the response of the free-field columns after their kick.
    pub fn advance(
        &mut self,
        mode: &StepMode,
        stage_time: f64,
        dt: f64,
        free_field: SideProfiles<'_>,
    ) -> Result<(), SimulationError> {
        let n_real = self.particles.n_real;
        let kick = 0.5 * (self.dt_prev + dt);
        let mut t = Instant::now();
        {
            let p = &mut self.particles;
            p.velocity_half[..n_real]
                .par_iter_mut()
                .zip(&p.acceleration[..n_real])
                .with_min_len(crate::PAR_MIN_LEN)
                .for_each(|(vh, a)| *vh += *a * kick);
        }
        lap(&mut t, &mut self.work.timings.integration);
        self.assign_boundaries(
            Assignment::Half {
                stage_time: stage_time + 0.5 * dt,
            },
            free_field,
        );
        lap(&mut t, &mut self.work.timings.boundaries);
        // 5. Velocity gradient from v^{n+1/2} at x^n.
        velocity_gradient(
            &self.work.pairs,
            &self.particles.position,
            &self.particles.volume,
            &self.work.correction,
            &self.particles.velocity_half,
            &self.particles.porosity,
            &mut self.work.kinematics,
        );
        lap(&mut t, &mut self.work.timings.kinematics);
        // 6. Pore pressure (eq. 17) from v^{n+1/2}, a^n and p^n; then porosity (eq. 20).
        if let Some(water) = self.settings.water {
            crate::pore_pressure::advance(
                &mut self.particles,
                &mut self.work,
                &water,
                self.settings.gravity,
                self.kernel.h(),
                mode.stabilisation.pore_pressure_diffusion,
                dt,
                mode.pore_pressure == PorePressure::Hold,
            );
        }
        lap(&mut t, &mut self.work.timings.pore_pressure);
        // 7. The stress diffusion's rate from σ'^n at x^n (theory.md 3.3).
        let stress_diffusion = mode.stabilisation.stress_diffusion;
        if stress_diffusion > 0.0 {
            let p = &self.particles;
            let w = &mut self.work;
            w.stress_gradient.resize(n_real, None);
            w.stress_diffusion.resize(n_real, Sym3::ZERO);
            crate::stress_diffusion::stress_gradient(
                &w.pairs,
                &p.position,
                &p.volume,
                &p.material,
                &p.stress,
                &mut w.stress_gradient,
            );
            crate::stress_diffusion::stress_diffusion_rate(
                &w.pairs,
                &p.position,
                &p.volume,
                &p.material,
                &p.stress,
                w.momentum.sound_speed(),
                &w.stress_gradient,
                stress_diffusion * self.kernel.h(),
                &mut w.stress_diffusion,
            );
        }
        lap(&mut t, &mut self.work.timings.stress_prep);
        // 7–8. Volume, density, constitutive update and Jaumann rotation.
        let failure = constitutive_update(
            &mut self.particles,
            &self.materials,
            &self.work.kinematics,
            (stress_diffusion > 0.0).then_some(&self.work.stress_diffusion[..]),
            self.settings.water.map_or(1000.0, |w| w.density),
            mode.models == Models::StandIn,
            dt,
        );
        lap(&mut t, &mut self.work.timings.constitutive);
        if let Some((i, source, start, de)) = failure {
            return Err(self.material_failure(i, source, start, de));
        }
        // 9. Drift.
        {
            let p = &mut self.particles;
            p.position[..n_real]
                .par_iter_mut()
                .zip(p.displacement[..n_real].par_iter_mut())
                .zip(&p.velocity_half[..n_real])
                .with_min_len(crate::PAR_MIN_LEN)
                .for_each(|((x, u), vh)| {
                    *x += *vh * dt;
                    *u += *vh * dt;
                });
        }
        let mid = stage_time + 0.5 * dt;
        for b in &mut self.boundaries {
            b.advance(&mut self.particles, mid, dt);
        }
        self.time += dt;
        self.step += 1;
        self.dt_prev = dt;
        lap(&mut t, &mut self.work.timings.integration);
        Ok(())
    }
}

/// Steps 7–8 of theory.md 4.1 for the real particles over `dt`: strain, volume, density
/// (eq. 21 for saturated materials, whose mass follows the water that flows in or out), the
/// stress update of each point through its model (or its geostatic stand-in, which leaves the
/// state alone, theory.md 7.2) and the Jaumann rotation. The sign flips here, the one place
/// (theory.md 0.2). With `diffusion` (the stress diffusion's rate, theory.md 3.3) the model
/// also receives the elastic strain that produces `diffusion · dt`, with its current tangent
/// moduli; the particle's strain stays the kinematic one. Returns the failed update of the
/// lowest-numbered particle, if any: its index, the error, and the stress and the strain
/// increment the model was given.
fn constitutive_update(
    p: &mut Particles,
    materials: &[Material],
    kin: &[Kinematics],
    diffusion: Option<&[Sym3]>,
    water_density: f64,
    stand_in: bool,
    dt: f64,
) -> Option<(usize, MaterialError, Sym3, Sym3)> {
    let n_real = p.n_real;
    let porosity = &p.porosity;
    let hydraulic = &p.hydraulic;
    p.stress[..n_real]
        .par_iter_mut()
        .zip(p.model_state[..n_real].par_iter_mut())
        .zip(p.strain[..n_real].par_iter_mut())
        .zip(p.volume[..n_real].par_iter_mut())
        .zip(p.density[..n_real].par_iter_mut())
        .zip(p.mass[..n_real].par_iter_mut())
        .zip(p.material[..n_real].par_iter())
        .with_min_len(crate::PAR_MIN_LEN)
        .enumerate()
        .map(
            |(i, ((((((stress, state), strain), vol), rho), mass), mat))| {
                let k = &kin[i];
                let de = k.strain_rate * dt;
                *strain += de;
                *vol *= 1.0 + dt * k.divergence;
                // Saturated particles only: a saturated material is dry above the water table.
                let saturated = materials[*mat as usize]
                    .saturated
                    .filter(|_| hydraulic[i] == Hydraulic::Saturated);
                if let Some(sat) = saturated {
                    let n = porosity[i];
                    *rho = (1.0 - n) * sat.solid_density + n * water_density;
                    *mass = *rho * *vol;
                } else {
                    *rho = *mass / *vol;
                }
                let start = *stress;
                let mut sc = sign::to_model(start);
                let material = &materials[*mat as usize];
                let model = &material.model;
                let de_model = match diffusion {
                    Some(rate) if rate[i] != Sym3::ZERO => {
                        let m = if stand_in {
                            material.initialisation_moduli(&start, state)
                        } else {
                            material.moduli(&start, state)
                        };
                        de + elastic_strain(rate[i] * dt, m.bulk, m.shear)
                    }
                    _ => de,
                };
                let result = if stand_in {
                    model.initialisation_update(&mut sc, state, &sign::to_model(de_model))
                } else {
                    model.update(&mut sc, state, &sign::to_model(de_model))
                };
                *stress = sign::from_model(sc) + start.jaumann_increment(k.spin, dt);
                result.err().map(|e| (i, e, start, de_model))
            },
        )
        .reduce_with(|a, b| match (a, b) {
            (Some(x), Some(y)) => Some(if x.0 <= y.0 { x } else { y }),
            (x, None) => x,
            (None, y) => y,
        })
        .flatten()
}
