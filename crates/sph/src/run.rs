//! A run: one model, the free-field columns coupled to its sides, the run guards and the stage
//! loop that steps them together and reports to observers (theory.md 4.3, 6.3).
//!
//! Each step evaluates the columns first (their response at `t^n` is what the model's
//! free-field sides impose), then the model; then it advances the columns, then the model, and
//! checks the guards of all of them. Between two steps the run and its [`RunProgress`] are a
//! consistent state that a checkpoint can save.

use crate::boundary::free_field::SideProfiles;
use crate::boundary::walls::Side;
use crate::error::SimulationError;
use crate::free_field_column::FreeFieldColumn;
use crate::guard::{Guards, Violation};
use crate::model::{Model, ModelSpec};
use crate::observer::{Observer, StepView};
use crate::stage::{Stage, StageEnd, StageKind, StageReport, StepMode};
use crate::workspace::PhaseTimes;
use geosph_core::persist::{DecodeError, Decoder, Encoder, Persist};
use rayon::prelude::*;

/// A model ready to run, with the free-field columns its sides need.
#[derive(Debug)]
pub struct Simulation {
    /// The main model.
    model: Model,
    /// Free-field columns run in lockstep with the model (theory.md 6.3), left before right.
    columns: Vec<FreeFieldColumn>,
    /// Thresholds of the main model's run guards ([`crate::guard`]).
    guards: Guards,
    /// The first time step of the run (0 before it), the reference of the time-step guard, s.
    first_time_step: f64,
}

/// The profiles of `columns` as the model's sides see them.
fn side_profiles(columns: &[FreeFieldColumn]) -> SideProfiles<'_> {
    let mut profiles = SideProfiles::default();
    for c in columns {
        match c.side {
            Side::Left => profiles.left = Some(&c.profile),
            Side::Right => profiles.right = Some(&c.profile),
            Side::Base => {}
        }
    }
    profiles
}

/// Where the stage loop of a run is, and its bookkeeping so far.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunProgress {
    /// Index of the current stage (equal to the number of stages once the run is complete).
    pub stage: usize,
    /// True once the current stage's switch has been applied and its first step observed.
    pub begun: bool,
    /// Simulated time at the start of the current stage, s.
    pub start_time: f64,
    /// Step counter at the start of the current stage.
    pub start_step: u64,
    /// Peak kinetic energy in the current stage, J/m.
    pub ke_peak: f64,
    /// Smallest and largest time step of the current stage so far, s.
    pub dt_range: (f64, f64),
    /// Largest number of identity-correction fallbacks in one step of the current stage.
    pub fallbacks: usize,
    /// Reports of the stages already finished.
    pub reports: Vec<StageReport>,
    /// Simulated time at the start of the first dynamic stage (the zero of the shaking clock
    /// that observers are given), s; `None` before shaking.
    pub shaking_start: Option<f64>,
}

impl RunProgress {
    /// Fails unless this progress can belong to `sim` in a run of `stages` stages (a damaged
    /// checkpoint must not send the stage loop past its stages or back in time).
    pub fn validate(&self, sim: &Simulation, stages: usize) -> Result<(), DecodeError> {
        let (step, time) = (sim.model.step, sim.model.time);
        let finite = self.start_time.is_finite()
            && self.ke_peak.is_finite()
            && self
                .shaking_start
                .is_none_or(|t| t.is_finite() && t <= time);
        let ordered = self.start_step <= step && self.start_time <= time;
        if self.stage > stages || !finite || !ordered || self.reports.len() > stages {
            return Err(DecodeError::Invalid(format!(
                "stage loop (stage {} of {stages}, started at step {} and t = {} s) does not fit the model (step {}, t = {} s)",
                self.stage, self.start_step, self.start_time, step, time
            )));
        }
        Ok(())
    }
}

impl Persist for RunProgress {
    fn encode(&self, e: &mut Encoder) {
        e.put(&self.stage);
        e.put(&self.begun);
        e.f64(self.start_time);
        e.put(&self.start_step);
        e.f64(self.ke_peak);
        e.put(&self.dt_range);
        e.put(&self.fallbacks);
        e.put(&self.reports);
        e.put(&self.shaking_start);
    }

    fn decode(d: &mut Decoder<'_>) -> Result<Self, DecodeError> {
        Ok(RunProgress {
            stage: d.get()?,
            begun: d.get()?,
            start_time: d.get()?,
            start_step: d.get()?,
            ke_peak: d.get()?,
            dt_range: d.get()?,
            fallbacks: d.get()?,
            reports: d.get()?,
            shaking_start: d.get()?,
        })
    }
}

impl Simulation {
    /// Builds the model of `spec` and the free-field columns of its free-field sides.
    pub fn build(spec: ModelSpec) -> Result<Simulation, SimulationError> {
        let model = Model::build(&spec)?;
        let mut columns = Vec::new();
        for side in [Side::Left, Side::Right] {
            if spec.sides.get(side).free_field() {
                columns.push(FreeFieldColumn::build(&spec, side)?);
            }
        }
        let guards = Guards::around_particles(&model.particles, &spec.guards);
        Ok(Simulation {
            model,
            columns,
            guards,
            first_time_step: 0.0,
        })
    }

    /// The main model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The main model, to change its inputs (loads) between steps.
    pub fn model_mut(&mut self) -> &mut Model {
        &mut self.model
    }

    /// Simulated time since the start of the run, s.
    pub fn time(&self) -> f64 {
        self.model.time
    }

    /// Steps taken since the start of the run.
    pub fn step(&self) -> u64 {
        self.model.step
    }

    /// The free-field columns (left before right).
    pub fn columns(&self) -> &[FreeFieldColumn] {
        &self.columns
    }

    /// Thresholds of the main model's run guards.
    pub fn guards(&self) -> &Guards {
        &self.guards
    }

    /// Bytes held by every per-particle array of the model and its columns.
    pub fn memory_bytes(&self) -> usize {
        self.model.memory_bytes()
            + self
                .columns
                .iter()
                .map(|c| c.model.memory_bytes())
                .sum::<usize>()
    }

    /// Every particle of the model and its columns, real and boundary.
    pub fn total_particles(&self) -> usize {
        self.model.particles.len()
            + self
                .columns
                .iter()
                .map(|c| c.model.particles.len())
                .sum::<usize>()
    }

    /// Phase timings of the model and its columns together.
    pub fn timings(&self) -> PhaseTimes {
        let mut t = *self.model.timings();
        for c in &self.columns {
            t.add(c.model.timings());
        }
        t
    }

    /// Starts the phase timings of the model and its columns again from zero.
    pub fn reset_timings(&mut self) {
        self.model.reset_timings();
        for c in &mut self.columns {
            c.model.reset_timings();
        }
    }

    /// Checks the guards of the model and of each column on the state after a step of `dt`; an
    /// error names the offenders (and the column they are in).
    pub fn check_guards(&self, dt: f64) -> Result<(), Violation> {
        self.guards.check(&self.model, self.first_time_step, dt)?;
        for ff in &self.columns {
            ff.guards
                .check(&ff.model, self.first_time_step, dt)
                .map_err(|mut v| {
                    v.column = Some(if ff.side == Side::Left {
                        "left"
                    } else {
                        "right"
                    });
                    v
                })?;
        }
        Ok(())
    }

    /// Applies the switch into `stage` (theory.md 4.3) to the model, then to each column,
    /// which records its static state at the switch into shaking.
    fn begin_stage(
        &mut self,
        stage: &Stage,
        previous: Option<&Stage>,
    ) -> Result<(), SimulationError> {
        self.model
            .begin_stage(stage, previous, side_profiles(&self.columns))?;
        for ff in &mut self.columns {
            ff.model
                .begin_stage(stage, previous, SideProfiles::default())?;
            if stage.kind.is_dynamic() && !previous.is_some_and(|p| p.kind.is_dynamic()) {
                ff.record_static();
            }
            ff.update_profile();
        }
        Ok(())
    }

    /// Runs the stages in order, reporting to `observer`.
    pub fn run(
        &mut self,
        stages: &[Stage],
        observer: &mut dyn Observer,
    ) -> Result<Vec<StageReport>, SimulationError> {
        let mut progress = RunProgress::default();
        while !self.run_step(stages, &mut progress, observer)? {}
        Ok(progress.reports)
    }

    /// Takes one step of the run described by `stages` from `progress` (applying a stage
    /// switch first when a stage starts) and returns true once every stage has finished.
    /// Between two calls the model and `progress` are a consistent state that a checkpoint
    /// can save ([`crate::restart`]).
    pub fn run_step(
        &mut self,
        stages: &[Stage],
        progress: &mut RunProgress,
        observer: &mut dyn Observer,
    ) -> Result<bool, SimulationError> {
        let Some(stage) = stages.get(progress.stage) else {
            return Ok(true);
        };
        let index = progress.stage;
        if !progress.begun {
            self.start_stage(stages, progress, observer)?;
        }
        let mode = stage.mode();
        // Equilibrium is judged only after one period of the damping (π / c_d: the vertical
        // shear-wave travel time t_s with `damping = "auto"`), so that a stage which starts at
        // rest is not taken as settled before the model has had time to respond.
        let (equilibrium, settle_time) = match &stage.kind {
            StageKind::Geostatic {
                equilibrium,
                damping,
                ..
            } => (
                *equilibrium,
                if *damping > 0.0 {
                    std::f64::consts::PI / damping
                } else {
                    0.0
                },
            ),
            StageKind::Dynamic { .. } => (None, 0.0),
        };
        let stage_time = self.model.time - progress.start_time;
        let dt = self.evaluate(&mode, stage_time)?;
        let model = &self.model;
        progress.fallbacks = progress.fallbacks.max(model.work.correction_fallbacks);
        let ke = model.particles.kinetic_energy();
        progress.ke_peak = progress.ke_peak.max(ke);
        let max_speed = model.particles.max_speed();
        // Stop on time with a tolerance of a small fraction of a step, so that round-off in
        // the accumulated time never adds a needless extra step.
        let time_up = stage_time >= stage.duration - 1e-6 * dt;
        let settled = equilibrium.is_some_and(|e| {
            stage_time >= settle_time
                && progress.ke_peak > 0.0
                && ke <= e.kinetic_energy_ratio * progress.ke_peak
                && max_speed <= e.max_speed
        });
        let last = time_up || settled;
        let view = StepView {
            model,
            free_field: side_profiles(&self.columns),
            stage,
            stage_index: index,
            time: model.time,
            stage_time,
            shaking_time: progress.shaking_start.map(|t0| model.time - t0),
            step: model.step,
            dt,
            last_in_stage: last,
        };
        observer.observe(&view).map_err(SimulationError::Observer)?;
        if last {
            let report = StageReport {
                end: if settled && !time_up {
                    StageEnd::Equilibrium
                } else {
                    StageEnd::Duration
                },
                ..stage_report(model, stage, progress, dt, ke, max_speed)
            };
            observer
                .stage_finished(model, index, stage, &report)
                .map_err(SimulationError::Observer)?;
            progress.reports.push(report);
            progress.stage += 1;
            progress.begun = false;
            return Ok(progress.stage >= stages.len());
        }
        let dt_stable = dt;
        // Do not step past the end of the stage.
        let dt = dt.min(stage.duration - stage_time).max(1e-12 * dt);
        progress.dt_range = (progress.dt_range.0.min(dt), progress.dt_range.1.max(dt));
        self.advance(&mode, stage_time, dt)?;
        // The guards judge the step the stability limit allowed, not one clipped to the end
        // of the stage.
        if self.first_time_step == 0.0 {
            self.first_time_step = dt_stable;
        }
        self.check_guards(dt_stable)
            .map_err(|v| SimulationError::Guard(Box::new(v)))?;
        Ok(false)
    }

    /// Applies the switch into the stage `progress.stage`, tells `observer` and resets the
    /// stage's bookkeeping.
    fn start_stage(
        &mut self,
        stages: &[Stage],
        progress: &mut RunProgress,
        observer: &mut dyn Observer,
    ) -> Result<(), SimulationError> {
        let index = progress.stage;
        let stage = &stages[index];
        self.begin_stage(stage, index.checked_sub(1).map(|p| &stages[p]))?;
        if stage.kind.is_dynamic() && progress.shaking_start.is_none() {
            progress.shaking_start = Some(self.model.time);
        }
        observer
            .stage_started(&self.model, index, stage)
            .map_err(SimulationError::Observer)?;
        progress.begun = true;
        progress.start_time = self.model.time;
        progress.start_step = self.model.step;
        // A geostatic stage after a geostatic one (the re-equilibration with the real models,
        // theory.md 7.3) continues the same initialisation: its equilibrium test measures the
        // kinetic energy against the peak of the whole sequence, not against its own small one.
        let continues =
            stage.kind.is_geostatic() && index > 0 && stages[index - 1].kind.is_geostatic();
        if !continues {
            progress.ke_peak = 0.0;
        }
        progress.dt_range = (f64::INFINITY, 0.0);
        progress.fallbacks = 0;
        Ok(())
    }

    /// Evaluates the free-field columns (first: the model's sides take their state at `t^n`;
    /// the two are independent, one task each), then the model; returns the smallest stable
    /// time step of them all.
    fn evaluate(&mut self, mode: &StepMode, stage_time: f64) -> Result<f64, SimulationError> {
        let dt_ff = self
            .columns
            .par_iter_mut()
            .map(|ff| {
                let dt = ff
                    .model
                    .evaluate(mode, stage_time, SideProfiles::default())?;
                ff.update_profile();
                Ok(dt)
            })
            .collect::<Result<Vec<f64>, SimulationError>>()?
            .into_iter()
            .fold(f64::INFINITY, f64::min);
        Ok(self
            .model
            .evaluate(mode, stage_time, side_profiles(&self.columns))?
            .min(dt_ff))
    }

    /// Advances the free-field columns, then the model, over `dt`.
    fn advance(
        &mut self,
        mode: &StepMode,
        stage_time: f64,
        dt: f64,
    ) -> Result<(), SimulationError> {
        self.columns
            .par_iter_mut()
            .try_for_each(|ff| -> Result<(), SimulationError> {
                ff.model
                    .advance(mode, stage_time, dt, SideProfiles::default())
            })?;
        self.model
            .advance(mode, stage_time, dt, side_profiles(&self.columns))
    }

    /// Writes the evolving state of the run's models (the main model, then each column).
    pub fn save_state(&self, e: &mut Encoder) {
        self.model.save_state(e);
        e.f64(self.first_time_step);
        e.put(&self.columns.len());
        for ff in &self.columns {
            ff.model.save_state(e);
            ff.save_state(e);
        }
    }

    /// Restores a state written by [`Simulation::save_state`] into a run freshly built from the
    /// same case.
    pub fn restore_state(&mut self, d: &mut Decoder<'_>) -> Result<(), DecodeError> {
        self.model.restore_state(d)?;
        self.first_time_step = d.get()?;
        if !(self.first_time_step.is_finite() && self.first_time_step >= 0.0) {
            return Err(DecodeError::Invalid(format!(
                "clock: first step {} s",
                self.first_time_step
            )));
        }
        let n_ff: usize = d.get()?;
        if n_ff != self.columns.len() {
            return Err(DecodeError::Invalid(format!(
                "{n_ff} free-field columns saved, the model has {}",
                self.columns.len()
            )));
        }
        for ff in &mut self.columns {
            ff.model.restore_state(d)?;
            ff.restore_state(d)?;
        }
        Ok(())
    }
}

/// The report of `stage` ending now (its `end` set to `Duration`; the caller says why it
/// ended): `dt` is the step that would have come next, `ke` and `max_speed` the kinetic energy
/// and largest speed now.
fn stage_report(
    model: &Model,
    stage: &Stage,
    progress: &RunProgress,
    dt: f64,
    ke: f64,
    max_speed: f64,
) -> StageReport {
    let steps = model.step - progress.start_step;
    StageReport {
        name: stage.name.clone(),
        steps,
        start_time: progress.start_time,
        end_time: model.time,
        end: StageEnd::Duration,
        kinetic_energy_ratio: if progress.ke_peak > 0.0 {
            ke / progress.ke_peak
        } else {
            0.0
        },
        max_speed,
        time_step_range: if steps > 0 {
            progress.dt_range
        } else {
            (dt, dt)
        },
        correction_fallbacks: progress.fallbacks,
        unbalanced_force: model.unbalanced_force(stage.mode().damping),
        max_displacement: model.particles.displacement[..model.particles.n_real]
            .iter()
            .map(|u| u.norm())
            .fold(0.0, f64::max),
    }
}
