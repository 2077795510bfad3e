//! A liquefied starting state built directly, without shaking the model (issue 16): every
//! saturated sand particle is driven at its own material point through undrained cyclic simple
//! shear until its mean effective stress has fallen to a chosen fraction of its initial value,
//! and the pore pressure takes up what the skeleton lost.
//!
//! It exists so that `geosph bench` can time the constitutive update in the state a lateral
//! spread reaches after liquefaction (SANISAND-Sf in its semifluidised range) without a run of
//! hours to get there. The state is the material's own response to a shear history, but not the
//! one the model would reach under its record: the particles see no neighbours while they are
//! driven, and the total stress is kept only in its mean (`p_w` rises by the drop of `p'`), so
//! the model is not at equilibrium when it starts. It is a workload, not an initial condition for
//! a study.
//!
//! Undrained means isochoric here (`Δε_xx = Δε_yy = Δε_zz = 0`, shear only): the water is about a
//! hundred times stiffer than the liquefiable sand's skeleton (`K_w/n` = 2.2 GPa against a bulk
//! modulus of about 18 MPa at p' = 50 kPa from the seed's G0 = 125, e = 0.81, ν = 0.05), so the
//! volume change it allows is negligible for the state reached.

use crate::model::Model;
use crate::particles::Hydraulic;
use geosph_core::{Sym3, sign};
use geosph_materials::model::MaterialError;
use rayon::prelude::*;
use std::collections::HashMap;

/// How the sand is liquefied.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Liquefaction {
    /// The mean effective stress to reach, as a fraction of the initial one (–).
    pub target_ratio: f64,
    /// Amplitude of the engineering shear strain γ of the cycles (–).
    pub amplitude: f64,
    /// Number of strain increments per quarter cycle.
    pub increments_per_quarter: usize,
    /// Cycles after which a point stops even if it has not reached `target_ratio`.
    pub max_cycles: usize,
}

impl Default for Liquefaction {
    fn default() -> Self {
        Liquefaction {
            target_ratio: 0.05,
            amplitude: 0.005,
            increments_per_quarter: 25,
            max_cycles: 50,
        }
    }
}

/// What [`liquefy`] did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LiquefactionReport {
    /// Particles driven (saturated particles of a sand model).
    pub particles: usize,
    /// Distinct starting states among them (each was driven once).
    pub distinct_states: usize,
    /// Particles that reached the target ratio.
    pub liquefied: usize,
    /// Mean over the driven particles of the final over the initial mean effective stress (–).
    pub mean_ratio: f64,
}

/// True for the models that liquefy, the sand models of geosph, by their case-file name.
pub fn is_sand(name: &str) -> bool {
    name.starts_with("sanisand")
}

/// The key of a starting point: its material and its stress, bit for bit.
fn state_key(material: u16, s: Sym3) -> (u16, [u64; 4]) {
    (
        material,
        [
            s.xx.to_bits(),
            s.yy.to_bits(),
            s.zz.to_bits(),
            s.xy.to_bits(),
        ],
    )
}

/// Drives every saturated sand particle of `model` (its real particles) through undrained cyclic
/// simple shear (see the module), stopping at zero shear strain once its mean effective stress
/// is `target_ratio` of the initial one, and raises its pore pressure by the drop of the mean
/// effective stress. Particles with the same material and the same stress (bit for bit) share
/// one driven state.
pub fn liquefy(
    model: &mut Model,
    settings: &Liquefaction,
) -> Result<LiquefactionReport, MaterialError> {
    let p = &mut model.particles;
    let materials = &model.materials;
    let n = p.n_real;
    // Distinct starting points: (material, stress bits) -> first particle with them.
    let mut first: HashMap<(u16, [u64; 4]), usize> = HashMap::new();
    let mut driven: Vec<usize> = Vec::new();
    for i in 0..n {
        let m = &materials[p.material[i] as usize];
        if m.saturated.is_none()
            || p.hydraulic[i] != Hydraulic::Saturated
            || !is_sand(m.model.name())
        {
            continue;
        }
        let s = p.stress[i];
        let key = state_key(p.material[i], s);
        first.entry(key).or_insert(i);
        driven.push(i);
    }
    let mut keys: Vec<((u16, [u64; 4]), usize)> = first.into_iter().collect();
    keys.sort_by_key(|(_, i)| *i);
    let results: Vec<Result<(Sym3, _, f64, bool), MaterialError>> = keys
        .par_iter()
        .map(|&(_, i)| {
            let model = &materials[p.material[i] as usize].model;
            let mut stress = sign::to_model(p.stress[i]);
            let mut state = p.model_state[i].clone();
            let p0 = stress.mean();
            let q = settings.increments_per_quarter as i64;
            let dgamma = settings.amplitude / q as f64;
            // Strain position k·dγ with k in [−q, q]; one cycle is 4q increments.
            let (mut k, mut dir) = (0i64, 1i64);
            let mut reached = false;
            for _ in 0..4 * q as usize * settings.max_cycles {
                if k == q {
                    dir = -1;
                } else if k == -q {
                    dir = 1;
                }
                // Tensor shear strain ε_xy = γ/2.
                let de = Sym3::new(0.0, 0.0, 0.0, 0.5 * dir as f64 * dgamma);
                model.update(&mut stress, &mut state, &de)?;
                k += dir;
                if k == 0 && stress.mean() <= settings.target_ratio * p0 {
                    reached = true;
                    break;
                }
            }
            Ok((stress, state, p0 - stress.mean(), reached))
        })
        .collect();
    let mut by_key = HashMap::with_capacity(keys.len());
    for ((key, _), r) in keys.iter().zip(results) {
        by_key.insert(*key, r?);
    }
    let mut report = LiquefactionReport {
        particles: driven.len(),
        distinct_states: by_key.len(),
        ..Default::default()
    };
    for &i in &driven {
        let s = p.stress[i];
        let key = state_key(p.material[i], s);
        let (stress, state, drop, reached) = &by_key[&key];
        let p0 = -s.mean();
        p.stress[i] = sign::from_model(*stress);
        p.model_state[i] = state.clone();
        p.pore_pressure[i] += drop;
        report.liquefied += usize::from(*reached);
        report.mean_ratio += (p0 - drop) / p0;
    }
    if report.particles > 0 {
        report.mean_ratio /= report.particles as f64;
    }
    Ok(report)
}
