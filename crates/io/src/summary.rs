//! `summary.json`: the key numbers of a run, written at its end (also when it fails).

use serde::Serialize;

/// One stage of the summary.
#[derive(Debug, Clone, Serialize)]
pub struct StageSummary {
    /// Stage name.
    pub name: String,
    /// Steps taken.
    pub steps: u64,
    /// Start and end simulated time, s.
    pub start_time: f64,
    /// End time, s.
    pub end_time: f64,
    /// `duration` or `equilibrium`.
    pub ended_by: String,
    /// Kinetic energy at the end over its peak in the stage.
    pub kinetic_energy_ratio: f64,
    /// Largest particle speed at the end, m/s.
    pub max_speed: f64,
    /// Smallest time step, s.
    pub min_time_step: f64,
    /// Largest time step, s.
    pub max_time_step: f64,
    /// Largest out-of-balance force at the end, relative to the weight (–).
    pub max_unbalanced_force: f64,
    /// Mean out-of-balance force at the end, relative to the weight (–).
    pub mean_unbalanced_force: f64,
    /// Largest displacement accumulated in the stage, m.
    pub max_displacement: f64,
}

/// The whole summary.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// geosph version.
    pub geosph_version: String,
    /// Case name.
    pub case: String,
    /// `completed`, `failed` or `interrupted` (a checkpoint was written; `geosph resume`
    /// continues it).
    pub status: String,
    /// The error message of a failed run.
    pub error: Option<String>,
    /// Real (material) particles.
    pub particles: usize,
    /// Boundary (dummy) particles.
    pub boundary_particles: usize,
    /// Real particles per material name.
    pub particles_per_material: Vec<(String, usize)>,
    /// Total steps.
    pub steps: u64,
    /// Simulated time, s.
    pub simulated_time: f64,
    /// Stages.
    pub stages: Vec<StageSummary>,
    /// Wall-clock time of the time loop, s.
    pub wall_time: f64,
    /// Threads used.
    pub threads: usize,
    /// (real + boundary) particle-steps per second of wall time.
    pub particle_steps_per_second: f64,
    /// Snapshots written.
    pub snapshots: usize,
    /// Probe names.
    pub probes: Vec<String>,
    /// Engineering numbers: toe displacement, crest settlement, liquefaction onset
    /// (`crate::engineering`).
    pub engineering: crate::engineering::EngineeringSummary,
    /// Checkpoints written by this run (and its earlier segments, when resumed).
    pub checkpoints: CheckpointSummary,
}

/// The checkpoints of a run.
#[derive(Debug, Clone, Default, Serialize)]
pub struct CheckpointSummary {
    /// Checkpoints written in this segment of the run.
    pub written: usize,
    /// The newest one (relative to the output folder).
    pub last: Option<String>,
    /// Its size, bytes.
    pub last_bytes: Option<usize>,
    /// Time to encode, write, sync and rename it, s.
    pub last_write_seconds: Option<f64>,
    /// Total time spent writing checkpoints in this segment, s.
    pub total_write_seconds: f64,
    /// The checkpoint the run was resumed from, if it was.
    pub resumed_from: Option<String>,
}

impl Summary {
    /// Writes the summary as pretty JSON (atomically).
    pub fn write(&self, path: &std::path::Path) -> std::io::Result<()> {
        let text = serde_json::to_string_pretty(self).map_err(std::io::Error::other)?;
        crate::vtu::write_atomic(path, format!("{text}\n").as_bytes())
    }
}

/// Converts a stage report.
pub fn stage_summary(r: &geosph_sph::stage::StageReport) -> StageSummary {
    StageSummary {
        name: r.name.clone(),
        steps: r.steps,
        start_time: r.start_time,
        end_time: r.end_time,
        ended_by: match r.end {
            geosph_sph::stage::StageEnd::Duration => "duration".into(),
            geosph_sph::stage::StageEnd::Equilibrium => "equilibrium".into(),
        },
        kinetic_energy_ratio: r.kinetic_energy_ratio,
        max_speed: r.max_speed,
        min_time_step: r.time_step_range.0,
        max_time_step: r.time_step_range.1,
        max_unbalanced_force: r.unbalanced_force.0,
        mean_unbalanced_force: r.unbalanced_force.1,
        max_displacement: r.max_displacement,
    }
}
