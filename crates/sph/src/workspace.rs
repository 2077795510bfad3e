//! The per-step scratch of a model: derived quantities kept between steps (so that nothing is
//! allocated in the step) and the wall-clock time of each phase.

use crate::momentum::MomentumScratch;
use crate::neighbours::{CellGrid, NeighbourList, PairList};
use crate::operators::Kinematics;
use geosph_core::vec2::Mat2;
use geosph_core::{Sym3, Vec2};

/// Wall-clock time spent in each phase of the step, accumulated over the run, s.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PhaseTimes {
    /// Cell grid (binning).
    pub grid: f64,
    /// Neighbour lists.
    pub neighbours: f64,
    /// Boundary-particle assignments and motion.
    pub boundaries: f64,
    /// Correction matrices and Laplacian normalisation.
    pub correction: f64,
    /// Total/artificial stress and sound speeds.
    pub stress_prep: f64,
    /// Momentum equation.
    pub momentum: f64,
    /// Velocity gradient.
    pub kinematics: f64,
    /// Pore pressure and porosity.
    pub pore_pressure: f64,
    /// Constitutive update, volume and density.
    pub constitutive: f64,
    /// Kick, drift and bookkeeping.
    pub integration: f64,
}

/// Per-step derived quantities, kept between steps to avoid reallocation.
#[derive(Debug, Default)]
pub(crate) struct Workspace {
    /// Cell grid at `x^n`.
    pub grid: CellGrid,
    /// Neighbour lists at `x^n`.
    pub neighbours: NeighbourList,
    /// Pairs within 2h at `x^n`, filtered from the Verlet lists once per step.
    pub pairs: PairList,
    /// Correction matrices `L` (all particles; identity for boundary particles).
    pub correction: Vec<Mat2>,
    /// Laplacian normalisation `K_i` (real particles).
    pub laplacian_norm: Vec<f64>,
    /// Shepard kernel sum Σ V_j W_ij (real particles): a free-surface indicator.
    pub kernel_sum: Vec<f64>,
    /// Hydraulic conductivity of each particle (0 where dry), m/s.
    pub permeability: Vec<f64>,
    /// Pore-pressure rate of the real particles, Pa/s.
    pub pore_pressure_rate: Vec<f64>,
    /// Gradient of the total head of the real particles over their diffusion neighbours (when
    /// the pore pressure is diffused; `None` where there are too few).
    pub head_gradient: Vec<Option<Vec2>>,
    /// Coefficient of the pore-pressure diffusion at the real particles (when on), m²/s.
    pub diffusion_coefficient: Vec<f64>,
    /// Velocity gradient results (real particles).
    pub kinematics: Vec<Kinematics>,
    /// Gradient of the effective stress over same-material real neighbours (when the stress
    /// is diffused).
    pub stress_gradient: Vec<Option<crate::stress_diffusion::StressGradient>>,
    /// Diffusion rate of the effective stress of the real particles (when on), Pa/s.
    pub stress_diffusion: Vec<Sym3>,
    /// Per-particle inputs of the momentum pair loop (all particles).
    pub momentum: MomentumScratch,
    /// Number of identity-correction fallbacks in the last evaluation.
    pub correction_fallbacks: usize,
    /// Accumulated phase timings.
    pub timings: PhaseTimes,
}

impl Workspace {
    /// Scratch for `n` particles of which the first `n_real` are real.
    pub(crate) fn new(n: usize, n_real: usize) -> Self {
        Workspace {
            correction: vec![Mat2::IDENTITY; n],
            laplacian_norm: vec![1.0; n_real],
            kernel_sum: vec![1.0; n_real],
            permeability: vec![0.0; n],
            pore_pressure_rate: vec![0.0; n_real],
            kinematics: vec![Kinematics::default(); n_real],
            momentum: MomentumScratch::new(n),
            ..Workspace::default()
        }
    }

    /// Bytes held by the scratch arrays, the cell grid and the neighbour and pair lists.
    pub(crate) fn bytes(&self) -> usize {
        use crate::capacity_bytes as c;
        c(&self.correction)
            + c(&self.laplacian_norm)
            + c(&self.kernel_sum)
            + c(&self.permeability)
            + c(&self.pore_pressure_rate)
            + c(&self.head_gradient)
            + c(&self.diffusion_coefficient)
            + c(&self.kinematics)
            + c(&self.stress_gradient)
            + c(&self.stress_diffusion)
            + self.momentum.bytes()
            + self.grid.bytes()
            + self.neighbours.bytes()
            + self.pairs.bytes()
    }
}

impl PhaseTimes {
    /// Every phase with its name, in step order (the one list that reports and benchmarks
    /// print, so that none is left out).
    pub fn phases(&self) -> [(&'static str, f64); 10] {
        [
            ("grid", self.grid),
            ("neighbours", self.neighbours),
            ("correction", self.correction),
            ("boundaries", self.boundaries),
            ("stress prep", self.stress_prep),
            ("momentum", self.momentum),
            ("kinematics", self.kinematics),
            ("pore pressure", self.pore_pressure),
            ("constitutive", self.constitutive),
            ("integration", self.integration),
        ]
    }

    /// The sum over all phases, s.
    pub fn total(&self) -> f64 {
        self.phases().iter().map(|p| p.1).sum()
    }

    /// Adds `other` phase by phase (a model and its free-field columns).
    pub fn add(&mut self, other: &PhaseTimes) {
        self.grid += other.grid;
        self.neighbours += other.neighbours;
        self.boundaries += other.boundaries;
        self.correction += other.correction;
        self.stress_prep += other.stress_prep;
        self.momentum += other.momentum;
        self.kinematics += other.kinematics;
        self.pore_pressure += other.pore_pressure;
        self.constitutive += other.constitutive;
        self.integration += other.integration;
    }
}
