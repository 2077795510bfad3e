//! Modified Cam Clay with pressure-dependent elasticity (theory.md 5d, eqs. 53–59).
//!
//! Compression positive. Integration: strain substeps of at most `max_strain_substep`, each an
//! elastic trial followed by cutting-plane return (Ortiz & Simo 1986).
//!
//! Integration details (theory.md 5d, with the choices it leaves open):
//! - the increment is cut into `n = ceil(‖Δε‖ / max_strain_substep)` equal substeps; if `n`
//!   exceeds `max_substeps` the update fails at once with [`MaterialError::TooManySubsteps`];
//! - each substep: elastic trial with K, G (eq. 54) at the substep start; if
//!   `f > FTOL p_c²`, cutting-plane iterations of eq. 59 with C^e fixed at the substep start and
//!   `a`, `H_c` at the current iterate, until `|f| ≤ FTOL p_c²` (two-sided, so an overshoot inside
//!   the surface is corrected too); e is updated with `Δe = −(1+e) Δε_v` of the substep;
//! - a substep whose return does not converge in [`MAX_RETURN_ITERATIONS`] iterations (or has a
//!   non-positive denominator or non-finite values), or whose p_c changes by more than
//!   [`MAX_PC_CHANGE`], is halved (at most [`MAX_HALVINGS`] times in a row; after an accepted
//!   substep the length doubles again up to `1/n`). On the smallest substep a converged return
//!   with a larger p_c change is accepted (it then comes from a start state outside the surface,
//!   not from the substep size); a non-converged one fails with
//!   [`MaterialError::ReturnMappingFailed`]. Rejected substeps count towards `max_substeps`;
//! - tension cut-off: a substep that ends with `p < p_min` sets the stress to `p_min I`, floors
//!   p_c at p_min (so that the cut-off state is admissible) and increments
//!   [`MccState::tension_cutoffs`];
//! - on any error the stress and the state are left as they were on entry.
//!
//! | symbol | field | unit |
//! |---|---|---|
//! | κ | `kappa` | – |
//! | λ | `lambda` | – |
//! | M | `m` | – |
//! | ν | `nu` | – |
//! | e0 | `void_ratio` | – |
//! | OCR | `ocr` | – |

use crate::model::{ConstitutiveModel, ElasticModuli, MaterialError, ParamError, poisson_ratio};
use geosph_core::persist::{DecodeError, Decoder, Encoder, Persist};
use geosph_core::{Sym3, rules};

/// Parameters of Modified Cam Clay.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MccParams {
    /// Swelling index κ (–).
    pub kappa: f64,
    /// Compression index λ (–), > κ.
    pub lambda: f64,
    /// Critical-state stress ratio M (–); from φ: M = 6 sin φ / (3 − sin φ).
    pub m: f64,
    /// Poisson's ratio ν (–), default 0.3 (theory.md decision 22).
    pub nu: f64,
    /// Initial void ratio e0 (–).
    pub void_ratio: f64,
    /// Overconsolidation ratio: p_c0 = OCR · (p0 + q0²/(M² p0)) (theory.md 5d, decision 23).
    pub ocr: f64,
    /// Floor of p in the elastic moduli, Pa (default 1 kPa).
    pub p_min: f64,
    /// Floor of the initial preconsolidation pressure, Pa (default 10 kPa).
    pub pc_min: f64,
    /// Yield tolerance FTOL relative to p_c² (default 1e-8).
    pub ftol: f64,
    /// Largest strain-norm per substep (default 1e-4).
    pub max_strain_substep: f64,
    /// Largest number of substeps per call before giving up with an error (default 100000).
    pub max_substeps: usize,
}

impl MccParams {
    /// Parameters with the numerical defaults of theory.md 5d.
    pub fn new(kappa: f64, lambda: f64, m: f64, void_ratio: f64, ocr: f64) -> Self {
        MccParams {
            kappa,
            lambda,
            m,
            nu: 0.3,
            void_ratio,
            ocr,
            p_min: 1e3,
            pc_min: 10e3,
            ftol: 1e-8,
            max_strain_substep: 1e-4,
            max_substeps: 100_000,
        }
    }

    /// M from a critical-state friction angle in degrees (theory.md eq. 53).
    pub fn m_from_friction_angle(phi_degrees: f64) -> f64 {
        let s = phi_degrees.to_radians().sin();
        6.0 * s / (3.0 - s)
    }
}

/// State of a Modified Cam Clay point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MccState {
    /// Preconsolidation pressure p_c, Pa.
    pub pc: f64,
    /// Void ratio e (–).
    pub e: f64,
    /// Number of tension cut-offs (substeps that ended with p < p_min) so far.
    pub tension_cutoffs: u32,
}

/// Exact checkpoint encoding: p_c, e, the cut-off count.
impl Persist for MccState {
    fn encode(&self, e: &mut Encoder) {
        e.f64(self.pc);
        e.f64(self.e);
        e.put(&self.tension_cutoffs);
    }

    fn decode(d: &mut Decoder<'_>) -> Result<Self, DecodeError> {
        Ok(MccState {
            pc: d.f64()?,
            e: d.f64()?,
            tension_cutoffs: d.get()?,
        })
    }
}

/// Modified Cam Clay.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mcc {
    /// Parameters.
    pub params: MccParams,
}

/// Most cutting-plane iterations in one substep before it is rejected and halved (theory.md 5d).
pub const MAX_RETURN_ITERATIONS: usize = 50;

/// Largest relative change of p_c accepted in one substep before it is halved (theory.md 5d).
pub const MAX_PC_CHANGE: f64 = 0.1;

/// Most successive halvings of a substep; the smallest substep is `2^-MAX_HALVINGS` of the first.
pub const MAX_HALVINGS: i32 = 20;

/// Why one substep was not accepted as it stands.
enum Rejection {
    /// No converged, finite end state (or a non-positive plastic denominator).
    Failed,
    /// Converged, but p_c changed by more than [`MAX_PC_CHANGE`]; carries the end state.
    PcChange(Sym3, f64, f64),
}

impl Mcc {
    /// Model name used in errors.
    const NAME: &'static str = "mcc";

    /// Yield function f = q²/M² + p (p − p_c) of theory.md eq. 55, Pa².
    #[inline]
    pub fn yield_function(&self, stress: &Sym3, pc: f64) -> f64 {
        let p = stress.mean();
        let s = stress.dev();
        1.5 * s.ddot(s) / (self.params.m * self.params.m) + p * (p - pc)
    }

    /// The size p_c of the yield surface through `stress`, p + q²/(M² p), Pa (0 at p ≤ 0): the
    /// OCR multiplies it (theory.md 5d), so that a state at rest with q > 0 starts inside the
    /// surface for OCR > 1 and on it for OCR = 1, rather than outside it.
    pub fn yield_size_through(&self, stress: &Sym3) -> f64 {
        let p = stress.mean();
        if p <= 0.0 {
            return 0.0;
        }
        let s = stress.dev();
        p + 1.5 * s.ddot(s) / (self.params.m * self.params.m * p)
    }

    /// Elastic moduli of theory.md eq. 54 at mean stress `p` (floored at p_min) and void ratio `e`.
    #[inline]
    pub fn moduli(&self, p: f64, e: f64) -> ElasticModuli {
        let pr = &self.params;
        let bulk = (1.0 + e) * p.max(pr.p_min) / pr.kappa;
        ElasticModuli {
            bulk,
            shear: 3.0 * (1.0 - 2.0 * pr.nu) / (2.0 * (1.0 + pr.nu)) * bulk,
        }
    }

    /// One substep: elastic trial with the moduli at the substep start, then, if the trial is
    /// outside the yield surface, the cutting-plane return of theory.md eq. 59.
    ///
    /// Returns the end stress, p_c and void ratio.
    fn substep(
        &self,
        sigma: Sym3,
        pc: f64,
        e: f64,
        de: Sym3,
    ) -> Result<(Sym3, f64, f64), Rejection> {
        let pr = &self.params;
        let dev = de.dev();
        let dv = de.trace();
        let e_new = e - (1.0 + e) * dv;
        if !(e_new.is_finite() && e_new > -1.0) {
            return Err(Rejection::Failed);
        }
        let mo = self.moduli(sigma.mean(), e);
        let (k, g) = (mo.bulk, mo.shear);
        let mut s = sigma + Sym3::iso(k * dv) + dev * (2.0 * g);
        if !s.is_finite() {
            return Err(Rejection::Failed);
        }
        if self.yield_function(&s, pc) <= pr.ftol * pc * pc {
            return Ok((s, pc, e_new));
        }
        // Cutting plane (Ortiz & Simo 1986) with C^e fixed at the substep start and a, H_c at
        // the current iterate; p_c follows the exponential form of eq. 59.
        let m2 = pr.m * pr.m;
        let theta = (1.0 + e) / (pr.lambda - pr.kappa);
        let mut pcn = pc;
        let mut converged = false;
        for it in 0..=MAX_RETURN_ITERATIONS {
            let p = s.mean();
            let sd = s.dev();
            let q2 = 1.5 * sd.ddot(sd);
            let f = q2 / m2 + p * (p - pcn);
            if !f.is_finite() {
                return Err(Rejection::Failed);
            }
            if f.abs() <= pr.ftol * pcn * pcn {
                converged = true;
                break;
            }
            if it == MAX_RETURN_ITERATIONS {
                break;
            }
            let x = 2.0 * p - pcn;
            let denom = k * x * x + 12.0 * g * q2 / (m2 * m2) + theta * p * pcn * x;
            if !(denom > 0.0 && denom.is_finite()) {
                return Err(Rejection::Failed);
            }
            let dl = f / denom;
            s -= Sym3::iso(dl * k * x) + sd * (dl * 6.0 * g / m2);
            pcn *= (theta * dl * x).exp();
        }
        if !(converged && s.is_finite() && pcn > 0.0 && pcn.is_finite()) {
            return Err(Rejection::Failed);
        }
        if (pcn / pc - 1.0).abs() > MAX_PC_CHANGE {
            return Err(Rejection::PcChange(s, pcn, e_new));
        }
        Ok((s, pcn, e_new))
    }
}

impl ConstitutiveModel for Mcc {
    type State = MccState;

    fn name(&self) -> &'static str {
        Self::NAME
    }

    fn validate(&self) -> Result<(), ParamError> {
        let pr = &self.params;
        let kappa = rules::positive(pr.kappa, "").map_err(ParamError::at("kappa"))?;
        let lambda = rules::positive(pr.lambda, "").map_err(ParamError::at("lambda"))?;
        if lambda <= kappa {
            return Err(ParamError {
                key: "lambda",
                reason: format!("lambda must be greater than kappa = {kappa}, found {lambda}"),
            });
        }
        let m = rules::positive(pr.m, "").map_err(ParamError::at("m"))?;
        if m >= 3.0 {
            return Err(ParamError {
                key: "m",
                reason: format!("M must be < 3, found {m}"),
            });
        }
        rules::positive(pr.void_ratio, "").map_err(ParamError::at("void_ratio"))?;
        let ocr = rules::finite(pr.ocr).map_err(ParamError::at("ocr"))?;
        if ocr < 1.0 {
            return Err(ParamError {
                key: "ocr",
                reason: format!("OCR must be >= 1, found {ocr}"),
            });
        }
        poisson_ratio(pr.nu).map_err(ParamError::at("nu"))?;
        rules::positive(pr.p_min, "Pa").map_err(ParamError::at("p_min"))?;
        rules::non_negative(pr.pc_min).map_err(ParamError::at("pc_min"))?;
        rules::positive(pr.ftol, "").map_err(ParamError::at("ftol"))?;
        rules::positive(pr.max_strain_substep, "").map_err(ParamError::at("max_strain_substep"))?;
        Ok(())
    }

    fn state_names(&self) -> &'static [&'static str] {
        &["pc", "e", "tension_cutoffs"]
    }

    fn state_values(&self, state: &MccState, out: &mut [f64]) {
        out[0] = state.pc;
        out[1] = state.e;
        out[2] = f64::from(state.tension_cutoffs);
    }

    fn initial_state(&self, stress: &Sym3) -> MccState {
        MccState {
            pc: (self.params.ocr * self.yield_size_through(stress)).max(self.params.pc_min),
            e: self.params.void_ratio,
            tension_cutoffs: 0,
        }
    }

    /// Substepped elastic trial + cutting-plane return (theory.md 5d).
    ///
    /// On error, `stress` and `state` are left exactly as they were on entry.
    fn update(
        &self,
        stress: &mut Sym3,
        state: &mut MccState,
        dstrain: &Sym3,
    ) -> Result<(), MaterialError> {
        self.validate().map_err(|e| MaterialError::InvalidInput {
            model: Self::NAME,
            what: e.to_string(),
        })?;
        let pr = &self.params;
        let non_finite = |what| {
            Err(MaterialError::NonFinite {
                model: Self::NAME,
                what,
            })
        };
        if !stress.is_finite() {
            return non_finite("stress");
        }
        if !dstrain.is_finite() {
            return non_finite("strain increment");
        }
        if !(state.pc.is_finite() && state.e.is_finite()) {
            return non_finite("state");
        }
        if state.pc <= 0.0 {
            return Err(MaterialError::InvalidInput {
                model: Self::NAME,
                what: "preconsolidation pressure (p_c must be > 0)".into(),
            });
        }
        if state.e <= -1.0 {
            return Err(MaterialError::InvalidInput {
                model: Self::NAME,
                what: "void ratio (e must be > -1)".into(),
            });
        }
        // Number of equal substeps with strain norm <= max_strain_substep.
        let n = (dstrain.norm() / pr.max_strain_substep).ceil().max(1.0);
        // n is not NaN: the norm is finite and max_strain_substep > 0 (checked above).
        if n > pr.max_substeps as f64 {
            return Err(MaterialError::TooManySubsteps {
                model: Self::NAME,
                substeps: n as usize,
            });
        }
        let dt0 = 1.0 / n;
        let dt_min = dt0 * 0.5f64.powi(MAX_HALVINGS);
        let (mut sigma, mut pc, mut e) = (*stress, state.pc, state.e);
        let mut cutoffs = state.tension_cutoffs;
        // Pseudo-time of the increment done so far, current substep length, substeps attempted.
        let (mut done, mut dt, mut attempts) = (0.0f64, dt0, 0usize);
        while done < 1.0 {
            attempts += 1;
            if attempts > pr.max_substeps {
                return Err(MaterialError::TooManySubsteps {
                    model: Self::NAME,
                    substeps: attempts,
                });
            }
            let remaining = 1.0 - done;
            let last = dt >= remaining - 0.5 * dt_min;
            let h = if last { remaining } else { dt };
            let at_min = h <= dt_min * (1.0 + 1e-9);
            let (s, pc_new, e_new) = match self.substep(sigma, pc, e, *dstrain * h) {
                Ok(end) => end,
                // On the smallest substep a large p_c change comes from the start state, not from
                // the substep size (e.g. a start state outside the surface): accept it.
                Err(Rejection::PcChange(s, pc_new, e_new)) if at_min => (s, pc_new, e_new),
                Err(_) if at_min => {
                    return Err(MaterialError::ReturnMappingFailed {
                        model: Self::NAME,
                        fraction: h,
                    });
                }
                Err(_) => {
                    dt = 0.5 * h;
                    continue;
                }
            };
            sigma = s;
            pc = pc_new;
            e = e_new;
            if sigma.mean() < pr.p_min {
                // Tension cut-off. p_c is kept, floored at p_min so that p_min I is admissible.
                sigma = Sym3::iso(pr.p_min);
                pc = pc.max(pr.p_min);
                cutoffs = cutoffs.saturating_add(1);
            }
            done = if last { 1.0 } else { done + h };
            dt = (2.0 * h).min(dt0);
        }
        if !sigma.is_finite() || !pc.is_finite() || !e.is_finite() {
            return non_finite("state");
        }
        *stress = sigma;
        *state = MccState {
            pc,
            e,
            tension_cutoffs: cutoffs,
        };
        Ok(())
    }

    fn elastic_moduli(&self, stress: &Sym3, state: &MccState) -> ElasticModuli {
        self.moduli(stress.mean(), state.e)
    }

    fn void_ratio(&self, state: &MccState) -> Option<f64> {
        Some(state.e)
    }

    fn with_void_ratio(&self, e0: f64) -> Self {
        let mut m = *self;
        m.params.void_ratio = e0;
        m
    }

    /// `ν/(1−ν)` with the model's own ν (theory.md 7.2: 0.43 for ν = 0.3).
    fn at_rest_k0(&self) -> f64 {
        self.params.nu / (1.0 - self.params.nu)
    }

    fn critical_stress_ratio(&self) -> Option<f64> {
        Some(self.params.m)
    }

    /// The stand-in is the model's own pressure-dependent K (eq. 54) and ν (the default
    /// moduli); the cut-off sets the stress to `p_min I` below `p_min`.
    fn tension_cut_off(&self, stress: &mut Sym3) {
        if stress.mean() < self.params.p_min {
            *stress = Sym3::iso(self.params.p_min);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seed_clay() -> Mcc {
        Mcc {
            params: MccParams::new(0.02, 0.13, MccParams::m_from_friction_angle(25.0), 0.7, 4.0),
        }
    }

    #[test]
    fn moduli_match_the_example_of_theory_5d() {
        // theory.md 5d: p = 50 kPa, e = 0.7: K = 4.25 MPa, G = 1.96 MPa; M = 0.984.
        let m = seed_clay();
        let mo = m.elastic_moduli(&Sym3::iso(50e3), &m.initial_state(&Sym3::iso(50e3)));
        assert!((mo.bulk - 4.25e6).abs() < 1.0);
        assert!((mo.shear / 1.96e6 - 1.0).abs() < 2e-3);
        assert!((m.params.m - 0.984).abs() < 5e-4);
        // p is floored at p_min in the moduli.
        assert_eq!(m.moduli(-5e3, 0.7), m.moduli(m.params.p_min, 0.7));
    }

    #[test]
    fn yield_function_vanishes_on_the_ellipse() {
        let m = seed_clay();
        let (p, pc): (f64, f64) = (60e3, 200e3);
        let q = m.params.m * (p * (pc - p)).sqrt();
        // Triaxial stress with mean p and von Mises q.
        let s = Sym3::new(p - q / 3.0, p + 2.0 * q / 3.0, p - q / 3.0, 0.0);
        assert!((s.von_mises() - q).abs() < 1e-9 * q);
        assert!(m.yield_function(&s, pc).abs() < 1e-9 * pc * pc);
        assert!(m.yield_function(&Sym3::iso(p), pc) < 0.0);
    }

    #[test]
    fn initial_state_uses_ocr_and_the_pc_floor() {
        let m = seed_clay();
        assert_eq!(m.initial_state(&Sym3::iso(100e3)).pc, 400e3);
        assert_eq!(m.initial_state(&Sym3::iso(1e3)).pc, m.params.pc_min);
        let st = m.initial_state(&Sym3::iso(100e3));
        let mut out = [0.0; 3];
        m.state_values(&st, &mut out);
        assert_eq!(out, [400e3, 0.7, 0.0]);
        assert_eq!(m.state_names().len(), out.len());
    }
}
