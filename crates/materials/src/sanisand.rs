//! SANISAND (Dafalias & Manzari 2004) and its semifluidised extension SANISAND-Sf (Barrero,
//! Taiebat & Dafalias 2020), theory.md 5b–5c.
//!
//! Compression positive. Error-controlled explicit substepping (modified Euler, Sloan et al.
//! 2001) with cutting-plane drift correction, and the low-p rules of theory.md 5b.10.

use crate::model::{
    ConstitutiveModel, ElasticModuli, MaterialError, ParamError, bulk_from_shear, poisson_for_k0,
    poisson_ratio,
};
use geosph_core::persist::{DecodeError, Decoder, Encoder, Persist};
use geosph_core::{Sym3, rules};
use std::ops::{Add, Mul};

/// SANISAND constants (theory.md Table 5.1); stresses in Pa.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SanisandParams {
    /// Elastic shear constant G0 (–).
    pub g0: f64,
    /// Poisson's ratio ν (–).
    pub nu: f64,
    /// Critical stress ratio in triaxial compression M = M_c (–).
    pub m_c: f64,
    /// Ratio c = M_e / M_c (–).
    pub c: f64,
    /// Critical-state line slope λ_c (–).
    pub lambda_c: f64,
    /// Critical-state line intercept e_c,ref (DM04's e0) (–).
    pub e_c_ref: f64,
    /// Critical-state line exponent ξ (–).
    pub xi: f64,
    /// Yield-surface size m (–).
    pub m: f64,
    /// Hardening constant h0 (–).
    pub h0: f64,
    /// Hardening constant c_h (–).
    pub c_h: f64,
    /// Bounding-surface constant n^b (–).
    pub n_b: f64,
    /// Dilatancy constant A0 (–).
    pub a0: f64,
    /// Dilatancy-surface constant n^d (–).
    pub n_d: f64,
    /// Fabric constant z_max (–).
    pub z_max: f64,
    /// Fabric constant c_z (–).
    pub c_z: f64,
    /// Atmospheric pressure p_at, Pa.
    pub p_at: f64,
    /// Initial void ratio e0 (–).
    pub void_ratio: f64,
    /// Integration and low-pressure settings.
    pub numerics: SanisandNumerics,
}

/// Numerical settings of the SANISAND integration (theory.md 5b.9–5b.10).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SanisandNumerics {
    /// Relative error tolerance STOL of a substep (default 1e-4).
    pub stol: f64,
    /// Yield tolerance FTOL relative to p (default 1e-7).
    pub ftol: f64,
    /// Smallest pseudo-time substep ΔT_min (default 1e-6).
    pub dt_min: f64,
    /// Largest number of substeps per call (default 10000).
    pub max_substeps: usize,
    /// Floor p_min of p in the moduli and r, as a fraction of p_at (default 1e-4).
    pub p_min_ratio: f64,
    /// Cone-apex shift p_r as a fraction of p_at (default 0.01; 0 recovers the pure model).
    pub p_r_ratio: f64,
    /// What the tension cut-off does when p falls below p_min.
    pub cut_off: CutOff,
    /// When an increment exhausts `max_substeps`, integrate it again from the start as 1,024,
    /// then 16,384, equal sub-increments, within 4 × `max_substeps` substeps each (default true).
    pub subincrements: bool,
}

/// The tension cut-off rule of theory.md 5b.10.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CutOff {
    /// Lift the mean stress to p_min and keep the deviatoric stress, α, z and l (as the
    /// OpenSees implementation does). Default: the reset variant below traps a liquefied
    /// point at the apex (see `docs/materials.md`).
    #[default]
    KeepDeviator,
    /// The rule first specified (theory.md 5b.10, decision 35): σ = p_min I and α = 0 (the
    /// memory of the point is lost).
    Reset,
}

impl SanisandParams {
    /// The Toyoura sand constants of Dafalias & Manzari (2004), Table 1 (the seed's Table 5.1
    /// base set), at initial void ratio `void_ratio`; p_at = 101.325 kPa.
    pub fn toyoura(void_ratio: f64) -> Self {
        SanisandParams {
            g0: 125.0,
            nu: 0.05,
            m_c: 1.25,
            c: 0.712,
            lambda_c: 0.019,
            e_c_ref: 0.934,
            xi: 0.7,
            m: 0.01,
            h0: 7.05,
            c_h: 0.968,
            n_b: 1.1,
            a0: 0.704,
            n_d: 3.5,
            z_max: 4.0,
            c_z: 600.0,
            p_at: 101_325.0,
            void_ratio,
            numerics: SanisandNumerics::default(),
        }
    }
}

impl Default for SanisandNumerics {
    fn default() -> Self {
        SanisandNumerics {
            stol: 1e-4,
            ftol: 1e-7,
            dt_min: 1e-6,
            max_substeps: 10_000,
            p_min_ratio: 1e-4,
            p_r_ratio: 0.01,
            cut_off: CutOff::KeepDeviator,
            subincrements: true,
        }
    }
}

impl SanisandParams {
    /// Checks the DM04 constants and the numerical settings (the domain of theory.md 5b).
    pub fn validate(&self) -> Result<(), ParamError> {
        let pos = |key, v: f64| rules::positive(v, "").map_err(ParamError::at(key));
        let non_negative = |key, v: f64| rules::non_negative(v).map_err(ParamError::at(key));
        let fail = |key, reason| Err(ParamError { key, reason });
        pos("g0", self.g0)?;
        poisson_ratio(self.nu).map_err(ParamError::at("nu"))?;
        let m_c = pos("m_c", self.m_c)?;
        if m_c >= 3.0 {
            return fail("m_c", format!("M must be < 3, found {m_c}"));
        }
        let c = rules::finite(self.c).map_err(ParamError::at("c"))?;
        if !(c > 0.0 && c <= 1.0) {
            return fail("c", format!("c = M_e/M_c must lie in (0, 1], found {c}"));
        }
        non_negative("lambda_c", self.lambda_c)?;
        pos("e_c_ref", self.e_c_ref)?;
        pos("xi", self.xi)?;
        let cone = pos("m", self.m)?;
        if cone >= c * m_c {
            return fail(
                "m",
                format!(
                    "the yield-cone size m must be smaller than c·M = {:.4}, found {cone}",
                    c * m_c
                ),
            );
        }
        let e0 = pos("void_ratio", self.void_ratio)?;
        if e0 >= 2.97 {
            return fail(
                "void_ratio",
                format!("the void ratio must be < 2.97 (elastic law of DM04), found {e0}"),
            );
        }
        pos("h0", self.h0)?;
        let c_h = non_negative("c_h", self.c_h)?;
        if c_h * e0 >= 1.0 {
            return fail(
                "c_h",
                format!("c_h · e0 must be < 1 (the hardening is ∝ 1 − c_h e), found {c_h} · {e0}"),
            );
        }
        non_negative("n_b", self.n_b)?;
        non_negative("a0", self.a0)?;
        non_negative("n_d", self.n_d)?;
        non_negative("z_max", self.z_max)?;
        non_negative("c_z", self.c_z)?;
        rules::positive(self.p_at, "Pa").map_err(ParamError::at("p_at"))?;
        self.numerics.validate()
    }
}

impl SanisandNumerics {
    /// Checks the integration settings.
    pub fn validate(&self) -> Result<(), ParamError> {
        let fraction = |key, v: f64| {
            let v = rules::finite(v).map_err(ParamError::at(key))?;
            if v > 0.0 && v <= 1.0 {
                Ok(v)
            } else {
                Err(ParamError {
                    key,
                    reason: format!("must lie in (0, 1], found {v}"),
                })
            }
        };
        fraction("stol", self.stol)?;
        fraction("ftol", self.ftol)?;
        fraction("dt_min", self.dt_min)?;
        if self.max_substeps == 0 {
            return Err(ParamError {
                key: "max_substeps",
                reason: "must be at least 1, found 0".into(),
            });
        }
        rules::positive(self.p_min_ratio, "").map_err(ParamError::at("p_min_ratio"))?;
        rules::non_negative(self.p_r_ratio).map_err(ParamError::at("p_r_ratio"))?;
        Ok(())
    }
}

/// The semifluidised-state constants of SANISAND-Sf (theory.md 5c).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SemifluidParams {
    /// Exponent constant x (–).
    pub x: f64,
    /// Growth constant c_l of l (–).
    pub c_l: f64,
    /// Threshold mean effective stress p_th, Pa (the seed's p_inr; decision log 16).
    pub p_th: f64,
    /// Residual fraction f_l (–, default 0.01).
    pub f_l: f64,
    /// Growth exponent n_l (–, default 8).
    pub n_l: f64,
    /// Recovery constant c_r (–, default 0; decision log 17).
    pub c_r: f64,
    /// Divide the Sf factor by (1 + f_l) so that it is 1 outside the semifluidised state
    /// (option `sf_normalise`, default off; decision log 15).
    pub normalise: bool,
}

impl SemifluidParams {
    /// Checks the semifluidised-state constants.
    pub fn validate(&self) -> Result<(), ParamError> {
        let non_negative = |key, v: f64| rules::non_negative(v).map_err(ParamError::at(key));
        non_negative("x", self.x)?;
        non_negative("c_l", self.c_l)?;
        rules::positive(self.p_th, "Pa").map_err(ParamError::at("p_th"))?;
        rules::within(self.f_l, 0.0, 1.0, "f_l").map_err(ParamError::at("f_l"))?;
        non_negative("n_l", self.n_l)?;
        non_negative("c_r", self.c_r)?;
        Ok(())
    }
}

/// State of a SANISAND point (all tensors compression positive, deviatoric).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SanisandState {
    /// Back-stress ratio α.
    pub alpha: Sym3,
    /// α at the last load reversal.
    pub alpha_in: Sym3,
    /// Fabric-dilatancy tensor z.
    pub z: Sym3,
    /// Void ratio e.
    pub e: f64,
    /// Strain liquefaction factor l ∈ [0, 1] (SANISAND-Sf; 0 for SANISAND).
    pub l: f64,
}

/// Exact checkpoint encoding: α, α_in, z, e, l.
impl Persist for SanisandState {
    fn encode(&self, e: &mut Encoder) {
        e.put(&self.alpha);
        e.put(&self.alpha_in);
        e.put(&self.z);
        e.f64(self.e);
        e.f64(self.l);
    }

    fn decode(d: &mut Decoder<'_>) -> Result<Self, DecodeError> {
        Ok(SanisandState {
            alpha: d.get()?,
            alpha_in: d.get()?,
            z: d.get()?,
            e: d.f64()?,
            l: d.f64()?,
        })
    }
}

/// At-rest ratio `K0 = 1 − sin φ_cs` with `sin φ_cs = 3M/(6+M)` of a SANISAND material of
/// critical stress ratio `m_c` (theory.md 7.2).
pub fn sanisand_k0(m_c: f64) -> f64 {
    1.0 - 3.0 * m_c / (6.0 + m_c)
}

/// SANISAND, or SANISAND-Sf when `sf` is set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sanisand {
    /// DM04 constants.
    pub params: SanisandParams,
    /// Semifluidised-state constants (SANISAND-Sf); `None` is the original DM04 model.
    pub sf: Option<SemifluidParams>,
}

const SQRT_2_3: f64 = 0.816_496_580_927_726;
const SQRT_6: f64 = 2.449_489_742_783_178;
/// Largest number of drift-correction iterations (theory.md 5b.9, step 4).
const DRIFT_ITERATIONS: usize = 50;
/// Guard of the plastic modulus right after a load reversal (theory.md 5b.8).
const H_MAX: f64 = 1e10;
/// Strain norm of one elastic integration piece.
const ELASTIC_PIECE: f64 = 1e-4;

/// The variables integrated within a call: stress and the evolving internal variables
/// (α_in is fixed during a call).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Point {
    sigma: Sym3,
    alpha: Sym3,
    z: Sym3,
    e: f64,
    l: f64,
}

impl Add for Point {
    type Output = Point;
    fn add(self, o: Point) -> Point {
        Point {
            sigma: self.sigma + o.sigma,
            alpha: self.alpha + o.alpha,
            z: self.z + o.z,
            e: self.e + o.e,
            l: self.l + o.l,
        }
    }
}

impl Mul<f64> for Point {
    type Output = Point;
    fn mul(self, k: f64) -> Point {
        Point {
            sigma: self.sigma * k,
            alpha: self.alpha * k,
            z: self.z * k,
            e: self.e * k,
            l: self.l * k,
        }
    }
}

/// Everything the rate equations need at one state.
struct Local {
    g: f64,
    k: f64,
    n: Sym3,
    /// ∂f/∂p̃ with a minus sign: n:α + √(2/3) m.
    nr: f64,
    /// Deviatoric flow direction R' = B n − C (n² − I/3).
    r_dev: Sym3,
    /// Dilatancy D.
    d: f64,
    /// Hardening direction ᾱ = (2/3) h b.
    alpha_bar: Sym3,
    /// Fabric direction per unit plastic multiplier.
    z_bar: Sym3,
    /// Growth of l per unit plastic multiplier.
    l_bar: f64,
    /// Denominator H of the loading index.
    h_denominator: f64,
}

/// The substeps the sub-increment fallback may spend per attempt, in units of `max_substeps`.
const SUBINCREMENT_BUDGET: usize = 4;

impl Sanisand {
    /// Elastic shear modulus G of theory.md eq. 31 at mean stress `p` and void ratio `e`, Pa.
    pub fn shear_modulus(&self, p: f64, e: f64) -> f64 {
        let pr = &self.params;
        let p = p.max(self.p_min());
        pr.g0 * pr.p_at * (2.97 - e).powi(2) / (1.0 + e) * (p / pr.p_at).sqrt()
    }

    /// Bulk modulus K = 2(1+ν)/(3(1−2ν)) G, Pa.
    pub fn bulk_modulus(&self, p: f64, e: f64) -> f64 {
        let nu = self.params.nu;
        2.0 * (1.0 + nu) / (3.0 * (1.0 - 2.0 * nu)) * self.shear_modulus(p, e)
    }

    /// Critical-state void ratio e_c(p) of theory.md eq. 33.
    pub fn critical_void_ratio(&self, p: f64) -> f64 {
        let pr = &self.params;
        pr.e_c_ref - pr.lambda_c * (p.max(0.0) / pr.p_at).powf(pr.xi)
    }

    /// Floor of the mean stress (tension cut-off), Pa.
    pub fn p_min(&self) -> f64 {
        self.params.numerics.p_min_ratio * self.params.p_at
    }

    fn p_r(&self) -> f64 {
        self.params.numerics.p_r_ratio * self.params.p_at
    }

    fn shifted(&self, p: f64) -> f64 {
        (p + self.p_r()).max(self.p_min())
    }

    /// Yield function f of eq. 34 with the apex shift (Pa); ≤ 0 inside the cone.
    pub fn yield_function(&self, sigma: &Sym3, alpha: &Sym3) -> f64 {
        let pt = self.shifted(sigma.mean());
        (sigma.dev() - *alpha * pt).norm() - SQRT_2_3 * self.params.m * pt
    }

    /// Semifluidised factor F_sf of eq. 50 (1 for the original model).
    fn sf_factor(&self, p: f64, l: f64) -> f64 {
        match &self.sf {
            None => 1.0,
            Some(sf) => {
                let ratio = (p / sf.p_th).clamp(0.0, 1.0);
                let f = ratio.powf(sf.x * l) + sf.f_l;
                if sf.normalise { f / (1.0 + sf.f_l) } else { f }
            }
        }
    }

    /// Bounding image α^b_θ of eq. 37 for the state `pt`: used by the initial state.
    fn bounding_norm(&self, n: &Sym3, p: f64, e: f64) -> f64 {
        let pr = &self.params;
        let cos3 = (SQRT_6 * n.trace_cube()).clamp(-1.0, 1.0);
        let g = 2.0 * pr.c / ((1.0 + pr.c) - (1.0 - pr.c) * cos3);
        let psi = e - self.critical_void_ratio(p);
        SQRT_2_3 * (g * pr.m_c * (-pr.n_b * psi).exp() - pr.m)
    }

    fn local(&self, pt_: &Point, alpha_in: &Sym3) -> Local {
        let pr = &self.params;
        let sigma = pt_.sigma;
        let p = sigma.mean();
        let pm = p.max(self.p_min());
        let pt = self.shifted(p);
        let g_mod = self.shear_modulus(pm, pt_.e);
        let k_mod = self.bulk_modulus(pm, pt_.e);
        let diff = sigma.dev() - pt_.alpha * pt;
        let norm = diff.norm();
        let n = if norm > 0.0 {
            diff * (1.0 / norm)
        } else {
            // On the cone axis (only reachable with m = 0): any deviatoric unit direction.
            Sym3::new(-1.0, 2.0, -1.0, 0.0) * (1.0 / SQRT_6)
        };
        let tr_n3 = n.trace_cube();
        let cos3 = (SQRT_6 * tr_n3).clamp(-1.0, 1.0);
        let c = pr.c;
        let g = 2.0 * c / ((1.0 + c) - (1.0 - c) * cos3);
        let psi = pt_.e - self.critical_void_ratio(p);
        let alpha_b = n * (SQRT_2_3 * (g * pr.m_c * (-pr.n_b * psi).exp() - pr.m));
        let alpha_d = n * (SQRT_2_3 * (g * pr.m_c * (pr.n_d * psi).exp() - pr.m));
        let b = alpha_b - pt_.alpha;
        let dd = alpha_d - pt_.alpha;
        let f_sf = self.sf_factor(p, pt_.l);
        let a_d = pr.a0 * f_sf * (1.0 + pt_.z.ddot(n).max(0.0));
        let d = a_d * dd.ddot(n);
        let big_b = 1.0 + 1.5 * (1.0 - c) / c * g * cos3;
        let big_c = 3.0 * (1.5f64).sqrt() * (1.0 - c) / c * g;
        let r_dev = n * big_b - (n.square() - Sym3::iso(1.0 / 3.0)) * big_c;
        let b0 = pr.g0 * pr.h0 * f_sf * (1.0 - pr.c_h * pt_.e) * (pt / pr.p_at).powf(-0.5);
        let an = (pt_.alpha - *alpha_in).ddot(n);
        let h = if an < 1e-10 {
            H_MAX
        } else {
            (b0 / an).min(H_MAX)
        };
        let kp = 2.0 / 3.0 * pt * h * b.ddot(n);
        let nr = pt_.alpha.ddot(n) + SQRT_2_3 * pr.m;
        let h_denominator = kp + 2.0 * g_mod * (big_b - big_c * tr_n3) - k_mod * d * nr;
        let z_bar = (n * pr.z_max + pt_.z) * (-pr.c_z * (-d).max(0.0));
        let l_bar = match &self.sf {
            Some(sf) => sf.c_l * (1.0 - p / sf.p_th).max(0.0) * (1.0 - pt_.l).max(0.0).powf(sf.n_l),
            None => 0.0,
        };
        Local {
            g: g_mod,
            k: k_mod,
            n,
            nr,
            r_dev,
            d,
            alpha_bar: b * (2.0 / 3.0 * h),
            z_bar,
            l_bar,
            h_denominator,
        }
    }

    /// Elastic increment of the state for a strain increment (forward Euler at `pt_`).
    fn elastic_rate(&self, pt_: &Point, de: &Sym3) -> Point {
        let p = pt_.sigma.mean();
        let g = self.shear_modulus(p, pt_.e);
        let k = self.bulk_modulus(p, pt_.e);
        let ev = de.trace();
        Point {
            sigma: de.dev() * (2.0 * g) + Sym3::iso(k * ev),
            alpha: Sym3::ZERO,
            z: Sym3::ZERO,
            e: -(1.0 + pt_.e) * ev,
            l: self.recovery(pt_.l, ev),
        }
    }

    fn recovery(&self, l: f64, ev: f64) -> f64 {
        match &self.sf {
            Some(sf) => -sf.c_r * l * ev.abs(),
            None => 0.0,
        }
    }

    /// Elastoplastic increment (forward Euler at `pt_`) and the plastic multiplier; falls back to
    /// the elastic increment when the loading index is not positive.
    fn plastic_rate(&self, pt_: &Point, alpha_in: &Sym3, de: &Sym3) -> (Point, f64) {
        let loc = self.local(pt_, alpha_in);
        let ev = de.trace();
        let de_dev = de.dev();
        let numerator = 2.0 * loc.g * loc.n.ddot(de_dev) - loc.k * loc.nr * ev;
        if loc.h_denominator <= 1e-10 * loc.g || numerator <= 0.0 {
            return (self.elastic_rate(pt_, de), 0.0);
        }
        let lam = numerator / loc.h_denominator;
        let sigma = de_dev * (2.0 * loc.g) + Sym3::iso(loc.k * ev)
            - (loc.r_dev * (2.0 * loc.g) + Sym3::iso(loc.k * loc.d)) * lam;
        let out = Point {
            sigma,
            alpha: loc.alpha_bar * lam,
            z: loc.z_bar * lam,
            e: -(1.0 + pt_.e) * ev,
            l: loc.l_bar * lam + self.recovery(pt_.l, ev),
        };
        (out, lam)
    }

    /// Integrates the hypoelastic law over `de` with modified Euler in pieces of at most
    /// `ELASTIC_PIECE` strain.
    fn elastic_advance(&self, start: &Point, de: &Sym3) -> Point {
        let pieces = ((de.norm() / ELASTIC_PIECE).ceil() as usize).clamp(1, 1000);
        let d = *de * (1.0 / pieces as f64);
        let mut x = *start;
        for _ in 0..pieces {
            let k1 = self.elastic_rate(&x, &d);
            let k2 = self.elastic_rate(&(x + k1), &d);
            x = x + (k1 + k2) * 0.5;
        }
        x
    }

    /// Returns the state to the yield surface by cutting-plane iterations (eq. 48), with a
    /// normal-projection fallback. Returns false if it could not reach the tolerance.
    fn correct_drift(&self, x: &mut Point, alpha_in: &Sym3) -> bool {
        let ftol = self.params.numerics.ftol;
        let mut f = self.yield_function(&x.sigma, &x.alpha);
        for _ in 0..DRIFT_ITERATIONS {
            let pt = self.shifted(x.sigma.mean());
            if f.abs() <= ftol * pt {
                return true;
            }
            let loc = self.local(x, alpha_in);
            let mut trial = *x;
            if loc.h_denominator > 1e-10 * loc.g {
                let dl = f / loc.h_denominator;
                trial.sigma -= (loc.r_dev * (2.0 * loc.g) + Sym3::iso(loc.k * loc.d)) * dl;
                trial.alpha += loc.alpha_bar * dl;
                trial.z += loc.z_bar * dl;
                trial.l = (trial.l + loc.l_bar * dl).clamp(0.0, 1.0);
            }
            let mut f_new = self.yield_function(&trial.sigma, &trial.alpha);
            let improved = f_new.abs() < f.abs();
            if !improved || !trial.sigma.is_finite() {
                // Normal projection with α fixed: ∂f/∂σ = n − (n:r)/3 I.
                trial = *x;
                let grad = loc.n - Sym3::iso(loc.nr / 3.0);
                let g2 = grad.ddot(grad);
                trial.sigma -= grad * (f / g2);
                f_new = self.yield_function(&trial.sigma, &trial.alpha);
                let improved = f_new.abs() < f.abs();
                if !improved {
                    return false;
                }
            }
            *x = trial;
            f = f_new;
        }
        f.abs() <= ftol * self.shifted(x.sigma.mean())
    }

    /// Tension cut-off of theory.md 5b.10: returns true if it was applied.
    fn cut_off(&self, x: &mut Point) -> bool {
        let p = x.sigma.mean();
        if p >= self.p_min() && x.sigma.is_finite() {
            return false;
        }
        match self.params.numerics.cut_off {
            CutOff::KeepDeviator if x.sigma.is_finite() => {
                x.sigma += Sym3::iso(self.p_min() - p);
            }
            _ => {
                x.sigma = Sym3::iso(self.p_min());
                x.alpha = Sym3::ZERO;
            }
        }
        true
    }

    /// Fraction `a ∈ (lo, hi]` of the remaining increment `de` at which the elastic path from
    /// `x` reaches the yield surface, by the Pegasus method; `g_lo < 0 < g_hi`.
    fn crossing(
        &self,
        x: &Point,
        de: &Sym3,
        mut lo: f64,
        mut hi: f64,
        mut g_lo: f64,
        mut g_hi: f64,
    ) -> f64 {
        let ftol = self.params.numerics.ftol;
        for _ in 0..60 {
            let a = hi - g_hi * (hi - lo) / (g_hi - g_lo);
            let y = self.elastic_advance(x, &(*de * a));
            let g = self.yield_function(&y.sigma, &y.alpha);
            if g.abs() <= ftol * self.shifted(y.sigma.mean()) {
                return a;
            }
            if (g > 0.0) == (g_hi > 0.0) {
                // The new point replaces the end of the same sign; Pegasus scaling of the other.
                g_lo *= g_hi / (g_hi + g);
            } else {
                lo = hi;
                g_lo = g_hi;
            }
            hi = a;
            g_hi = g;
            if (hi - lo).abs() < 1e-12 {
                break;
            }
        }
        hi
    }

    /// Advances `x` elastically along `de_rem` (the rest of the increment) until the path
    /// leaves the cone; returns the fraction of `de_rem` covered (1 if it stays inside).
    fn elastic_phase(&self, x: &mut Point, de_rem: &Sym3, on_surface: bool) -> f64 {
        let ftol = self.params.numerics.ftol;
        let end = self.elastic_advance(x, de_rem);
        let g_end = self.yield_function(&end.sigma, &end.alpha);
        if g_end <= ftol * self.shifted(end.sigma.mean()) {
            *x = end;
            return 1.0;
        }
        let g0 = self.yield_function(&x.sigma, &x.alpha);
        let a = if !on_surface && g0 < 0.0 {
            self.crossing(x, de_rem, 0.0, 1.0, g0, g_end)
        } else {
            // Elastic unloading from the surface, then reloading on the far side of the cone:
            // bracket the re-entry by sampling.
            let samples = 16;
            let mut bracket = None;
            let mut seen_inside = false;
            let mut prev = (0.0, g0);
            for k in 1..=samples {
                let a = k as f64 / samples as f64;
                let y = self.elastic_advance(x, &(*de_rem * a));
                let g = self.yield_function(&y.sigma, &y.alpha);
                if g < 0.0 {
                    seen_inside = true;
                } else if seen_inside {
                    bracket = Some((prev.0, a, prev.1, g));
                    break;
                }
                prev = (a, g);
            }
            match bracket {
                Some((lo, hi, glo, ghi)) => self.crossing(x, de_rem, lo, hi, glo, ghi),
                // The path never went inside: treat the whole rest as plastic.
                None => 0.0,
            }
        };
        *x = self.elastic_advance(x, &(*de_rem * a));
        a
    }
}

impl ConstitutiveModel for Sanisand {
    type State = SanisandState;

    fn name(&self) -> &'static str {
        if self.sf.is_some() {
            "sanisand-sf"
        } else {
            "sanisand"
        }
    }

    fn validate(&self) -> Result<(), ParamError> {
        self.params.validate()?;
        match &self.sf {
            Some(sf) => sf.validate(),
            None => Ok(()),
        }
    }

    fn state_names(&self) -> &'static [&'static str] {
        &[
            "e", "alpha_xx", "alpha_yy", "alpha_zz", "alpha_xy", "z_xx", "z_yy", "z_zz", "z_xy",
            "l",
        ]
    }

    fn state_values(&self, s: &SanisandState, out: &mut [f64]) {
        out[0] = s.e;
        out[1..5].copy_from_slice(&s.alpha.to_array());
        out[5..9].copy_from_slice(&s.z.to_array());
        out[9] = s.l;
    }

    /// Theory.md 7.3: the yield cone is centred on the current stress ratio (so f < 0), scaled
    /// back to 0.9 of the bounding image if it lies beyond it; α_in = 0, z = 0, l = 0.
    fn initial_state(&self, stress: &Sym3) -> SanisandState {
        let e = self.params.void_ratio;
        let p = stress.mean();
        let mut alpha = Sym3::ZERO;
        if p > self.p_min() {
            alpha = stress.dev() * (1.0 / self.shifted(p));
            let norm = alpha.norm();
            if norm > 0.0 {
                let n = alpha * (1.0 / norm);
                let limit = self.bounding_norm(&n, p, e);
                if norm > limit {
                    alpha = n * (0.9 * limit.max(0.0));
                }
            }
        }
        SanisandState {
            alpha,
            alpha_in: Sym3::ZERO,
            z: Sym3::ZERO,
            e,
            l: 0.0,
        }
    }

    fn update(
        &self,
        stress: &mut Sym3,
        state: &mut SanisandState,
        de: &Sym3,
    ) -> Result<(), MaterialError> {
        // The only variable written before the end is α_in (at a load reversal): put it back
        // on an error, so that a failed update leaves the point as it was.
        let alpha_in = state.alpha_in;
        let result = self
            .integrate(stress, state, de, self.params.numerics.max_substeps)
            .map(|_| ());
        let result = match result {
            Err(MaterialError::TooManySubsteps { .. }) if self.params.numerics.subincrements => {
                state.alpha_in = alpha_in;
                self.integrate_in_parts(stress, state, de).or(result)
            }
            other => other,
        };
        if result.is_err() {
            state.alpha_in = alpha_in;
        }
        result
    }

    fn elastic_moduli(&self, stress: &Sym3, state: &SanisandState) -> ElasticModuli {
        let p = stress.mean();
        ElasticModuli {
            bulk: self.bulk_modulus(p, state.e),
            shear: self.shear_modulus(p, state.e),
        }
    }

    fn void_ratio(&self, state: &SanisandState) -> Option<f64> {
        Some(state.e)
    }

    fn with_void_ratio(&self, e0: f64) -> Self {
        let mut m = *self;
        m.params.void_ratio = e0;
        m
    }

    /// `1 − sin φ_cs` with `sin φ_cs = 3M/(6+M)` (theory.md 7.2: 0.483 for M = 1.25).
    fn at_rest_k0(&self) -> f64 {
        sanisand_k0(self.params.m_c)
    }

    fn critical_stress_ratio(&self) -> Option<f64> {
        Some(self.params.m_c)
    }

    /// The stand-in: G of eq. 31 at the current p and void ratio with the fictitious
    /// `ν0 = K0/(1+K0)` of the at-rest ratio (the model's own ν, 0.05 for Toyoura sand, would
    /// load a layer to K0 = 0.053, far outside the bounding surface; theory.md 7.2).
    fn stand_in_moduli(&self, stress: &Sym3, state: &SanisandState) -> ElasticModuli {
        let shear = self.shear_modulus(stress.mean(), state.e);
        let nu0 = poisson_for_k0(sanisand_k0(self.params.m_c));
        ElasticModuli {
            bulk: bulk_from_shear(shear, nu0),
            shear,
        }
    }

    /// Below `p_min` the mean stress is lifted to `p_min` (or the stress reset to `p_min I`
    /// with [`CutOff::Reset`]), as in the stress update.
    fn tension_cut_off(&self, stress: &mut Sym3) {
        let p = stress.mean();
        if p < self.p_min() {
            match self.params.numerics.cut_off {
                CutOff::KeepDeviator => *stress += Sym3::iso(self.p_min() - p),
                CutOff::Reset => *stress = Sym3::iso(self.p_min()),
            }
        }
    }
}

impl Sanisand {
    /// The increment `de` again from the start as 1,024, then 16,384, equal sub-increments,
    /// sharing a budget of [`SUBINCREMENT_BUDGET`] × `max_substeps` substeps per attempt: the
    /// fallback of [`ConstitutiveModel::update`] when one call exhausts its substeps. A liquefied
    /// point at a few hundred pascals under a shear increment of a sixth of its strength (found
    /// at the toe of the 1.25 m lateral spread) makes the substep error estimate jump with the
    /// loading/unloading test at every step, so the substeps shrink to ΔT_min and 10,000 of them
    /// cover 0.73 of the increment. Split into parts it integrates, but such a point is
    /// path-sensitive: the load-reversal test (eq. 47) runs once per call, and 16, 64, 256, 1,000
    /// and 10,000 parts give p' = 208, 193, 252, 257 and 257 Pa. Hence the fine split, which
    /// agrees with the converged answer. The budget bounds what a hopeless increment costs
    /// (at most 1 + 2 × 4 times a normal failure). On success `stress` and `state` hold the
    /// result; on an error they are left as they were.
    fn integrate_in_parts(
        &self,
        stress: &mut Sym3,
        state: &mut SanisandState,
        de: &Sym3,
    ) -> Result<(), MaterialError> {
        let budget = SUBINCREMENT_BUDGET * self.params.numerics.max_substeps;
        let mut last = Err(MaterialError::TooManySubsteps {
            model: self.name(),
            substeps: self.params.numerics.max_substeps,
        });
        for parts in [1024usize, 16384] {
            if parts > budget {
                break;
            }
            let (mut s, mut st) = (*stress, *state);
            let piece = *de * (1.0 / parts as f64);
            let mut left = budget;
            last = (0..parts).try_for_each(|_| {
                let used = self.integrate(&mut s, &mut st, &piece, left)?;
                left -= used;
                Ok(())
            });
            if last.is_ok() {
                *stress = s;
                *state = st;
                return Ok(());
            }
        }
        last
    }

    /// The stress update of [`ConstitutiveModel::update`] within `budget` substeps; it returns
    /// the substeps used, and may leave α_in changed on an error.
    fn integrate(
        &self,
        stress: &mut Sym3,
        state: &mut SanisandState,
        de: &Sym3,
        budget: usize,
    ) -> Result<usize, MaterialError> {
        let model = self.name();
        if !de.is_finite() || !stress.is_finite() {
            return Err(MaterialError::NonFinite {
                model,
                what: "input",
            });
        }
        let num = &self.params.numerics;
        let mut x = Point {
            sigma: *stress,
            alpha: state.alpha,
            z: state.z,
            e: state.e,
            l: state.l,
        };
        self.cut_off(&mut x);
        // Load reversal (eq. 47), once per call on the committed state.
        {
            let trial = x + self.elastic_rate(&x, de);
            let pt = self.shifted(trial.sigma.mean());
            let diff = trial.sigma.dev() - x.alpha * pt;
            let norm = diff.norm();
            if norm > 0.0 && (x.alpha - state.alpha_in).ddot(diff) < 0.0 {
                state.alpha_in = x.alpha;
            }
        }
        let alpha_in = state.alpha_in;
        let de_norm = de.norm();
        let mut t = 0.0f64;
        let mut dt = if de_norm > 0.0 {
            (1e-4 / de_norm).min(1.0)
        } else {
            1.0
        };
        let mut substeps = 0usize;
        while t < 1.0 - 1e-12 {
            substeps += 1;
            if substeps > budget {
                return Err(MaterialError::TooManySubsteps {
                    model,
                    substeps: num.max_substeps,
                });
            }
            let f = self.yield_function(&x.sigma, &x.alpha);
            let pt = self.shifted(x.sigma.mean());
            let rest = *de * (1.0 - t);
            let on_surface = f.abs() <= num.ftol * pt;
            let inside = f < -num.ftol * pt;
            if f > num.ftol * pt {
                // Outside (left by the previous call or a cut-off): back to the surface first.
                self.correct_drift(&mut x, &alpha_in);
            }
            if inside {
                let a = self.elastic_phase(&mut x, &rest, false);
                t += a * (1.0 - t);
                continue;
            }
            if on_surface {
                // Loading test on the surface: sign of the numerator of L (eq. 44).
                let loc = self.local(&x, &alpha_in);
                let numerator =
                    2.0 * loc.g * loc.n.ddot(rest.dev()) - loc.k * loc.nr * rest.trace();
                if numerator <= 0.0 {
                    let a = self.elastic_phase(&mut x, &rest, true);
                    if a > 0.0 {
                        t += a * (1.0 - t);
                        continue;
                    }
                }
            }
            // Plastic substep of pseudo-time length dt (modified Euler with error control).
            let h = dt.min(1.0 - t);
            let d = *de * h;
            let (k1, _) = self.plastic_rate(&x, &alpha_in, &d);
            // The Euler predictor of a point at the p floor (liquefied) may dip below it; the
            // corrector rate is taken at the floored predictor, as every accepted state is
            // floored. Evaluated below the floor, the two rates differ by the kink of the cut-off
            // rather than by the truncation error: the error test then rejects every substep
            // longer than the tiny one that keeps p above the floor (found by replaying the
            // point that stopped the 1.25 m liquefaction slope: 10,253 substeps for one
            // increment, 10,000 allowed).
            let mut predictor = x + k1;
            if predictor.sigma.mean() < self.p_min() {
                self.cut_off(&mut predictor);
            }
            let (k2, _) = self.plastic_rate(&predictor, &alpha_in, &d);
            let mut y = x + (k1 + k2) * 0.5;
            let scale = y.sigma.norm().max(500.0);
            let err = (k2.sigma - k1.sigma).norm() / (2.0 * scale);
            if !err.is_finite() {
                return Err(MaterialError::NonFinite {
                    model,
                    what: "stress",
                });
            }
            let at_min = h <= num.dt_min;
            if err > num.stol && !at_min {
                dt = (0.9 * (num.stol / err).sqrt()).max(0.1) * h;
                dt = dt.max(num.dt_min);
                continue;
            }
            if y.sigma.mean() < self.p_min()
                && x.sigma.mean() > 2.0 * self.p_min()
                && h > num.dt_min * 1024.0
            {
                // A substep that would drive p below the floor from above it: shorten it
                // first, so the floor is approached rather than overshot. A point already at
                // the floor (liquefied and pulled apart) goes straight to the cut-off: halving
                // there would only crawl through the increment in tiny substeps (measured on
                // the coarse liquefaction slope: constitutive update 501 s -> 45 s).
                dt = 0.5 * h;
                continue;
            }
            y.l = y.l.clamp(0.0, 1.0);
            self.cut_off(&mut y);
            self.correct_drift(&mut y, &alpha_in);
            if y.sigma.mean() < self.p_min() {
                self.cut_off(&mut y);
            }
            x = y;
            t += h;
            let q = if err > 0.0 {
                (0.9 * (num.stol / err).sqrt()).clamp(0.5, 1.1)
            } else {
                1.1
            };
            dt = (q * h).max(num.dt_min);
        }
        // An elastic phase may end inside the shifted cone yet below the floor (the apex is at
        // p = −p_r): the floor holds for every returned state.
        if x.sigma.mean() < self.p_min() {
            self.cut_off(&mut x);
        }
        if !x.sigma.is_finite() || !x.alpha.is_finite() || !x.e.is_finite() {
            return Err(MaterialError::NonFinite {
                model,
                what: "state",
            });
        }
        *stress = x.sigma;
        state.alpha = x.alpha;
        state.z = x.z;
        state.e = x.e;
        state.l = x.l;
        Ok(substeps)
    }
}
