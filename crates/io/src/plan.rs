//! From a case file to a ready-to-run plan: parse (once), validate every value against what is
//! physical and consistent, and build the solver's typed inputs. Every failure is an
//! [`InputError`] that names the file, line, column and key.

use crate::case::*;
use crate::error::{InputError, KeyPath, line_column, locate};
use crate::geometry;
use geosph_core::Vec2;
use geosph_materials::{AnyModel, LinearElastic};
use geosph_motion::{Component, Motion, Ricker, SinePulse};
use geosph_sph::boundary::walls::WallKind;
use geosph_sph::lattice::Lattice;
use geosph_sph::material::Material;
use geosph_sph::stabilisation::StabilisationParams;
use geosph_sph::stage::{Equilibrium, Stage, StageKind};
use geosph_sph::{InitialStress, ModelSpec, Settings, SideCondition};
use std::path::{Path, PathBuf};

/// A probe ready to record.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbePlan {
    /// Name (file stem of its CSV).
    pub name: String,
    /// Initial position, m.
    pub position: Vec2,
}

/// Everything needed to run a case.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Case name.
    pub name: String,
    /// The case file (or a label for built-in cases).
    pub source: PathBuf,
    /// Folder against which relative paths resolve.
    pub base_dir: PathBuf,
    /// The model.
    pub model: ModelSpec,
    /// Stages in order.
    pub stages: Vec<Stage>,
    /// Probes.
    pub probes: Vec<ProbePlan>,
    /// Output settings from the case.
    pub output: Output,
    /// The parsed case (for reference and the summary).
    pub case: Case,
}

impl Plan {
    /// Output folder: `override_dir` if given, else `[output] directory` resolved against the
    /// case folder, else `<case stem>_out` beside the case file.
    pub fn output_dir(&self, override_dir: Option<&Path>) -> PathBuf {
        if let Some(d) = override_dir {
            return d.to_path_buf();
        }
        match &self.output.directory {
            Some(d) => self.base_dir.join(d),
            None => self.base_dir.join(format!("{}_out", self.name)),
        }
    }
}

/// Reads, parses, validates and builds a case file.
pub fn load(path: &Path) -> Result<Plan, InputError> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        InputError::file(
            path,
            match e.kind() {
                std::io::ErrorKind::NotFound => "case file not found".to_string(),
                _ => format!("cannot read the case file: {e}"),
            },
        )
    })?;
    let base_dir = path
        .parent()
        .map(|p| {
            if p.as_os_str().is_empty() {
                Path::new(".")
            } else {
                p
            }
        })
        .unwrap_or(Path::new("."))
        .to_path_buf();
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "case".into());
    from_text(&text, path, &base_dir, &stem)
}

/// Parses and builds a case from its text; `source` names it in messages.
pub fn from_text(
    text: &str,
    source: &Path,
    base_dir: &Path,
    stem: &str,
) -> Result<Plan, InputError> {
    let case: Case = toml::from_str(text).map_err(|e| {
        let message = e.message().trim().to_string();
        let offset = e
            .span()
            .map(|s| refine_unknown_field(text, s.start, &message));
        InputError {
            file: source.to_path_buf(),
            location: offset.map(|o| line_column(text, o)),
            key: offset.and_then(|o| key_on_line(text, o)),
            message,
        }
    })?;
    let ctx = Ctx { text, source };
    build(&ctx, case, base_dir, stem)
}

/// The key assigned on the line of `offset`, when `offset` points into its value (so that a
/// type error names the key it concerns).
fn key_on_line(text: &str, offset: usize) -> Option<String> {
    let start = text[..offset].rfind('\n').map_or(0, |k| k + 1);
    let line = &text[start..];
    let eq = line.find('=')?;
    if start + eq >= offset || line[..eq].contains('[') {
        return None;
    }
    let key = line[..eq].trim();
    (!key.is_empty() && !key.contains(char::is_whitespace)).then(|| key.to_string())
}

/// For tables parsed through a tagged enum the parser reports an unknown field at the start of
/// the table; move the location to the offending key itself (the first line of that table that
/// assigns it).
fn refine_unknown_field(text: &str, start: usize, message: &str) -> usize {
    let Some(name) = message
        .strip_prefix("unknown field `")
        .and_then(|r| r.split('`').next())
    else {
        return start;
    };
    let mut offset = start;
    for (k, line) in text[start..].split_inclusive('\n').enumerate() {
        let t = line.trim_start();
        if k > 0 && t.starts_with('[') {
            break;
        }
        if let Some(rest) = t.strip_prefix(name) {
            if rest.trim_start().starts_with('=') {
                return offset + (line.len() - t.len());
            }
        }
        offset += line.len();
    }
    start
}

struct Ctx<'a> {
    text: &'a str,
    source: &'a Path,
}

impl Ctx<'_> {
    fn err(&self, path: KeyPath, message: impl Into<String>) -> InputError {
        let location = locate(self.text, &path).map(|o| line_column(self.text, o));
        InputError {
            file: self.source.to_path_buf(),
            location,
            key: Some(path.to_string()),
            message: message.into(),
        }
    }

    fn finite(&self, path: &KeyPath, v: f64) -> Result<f64, InputError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(path.clone(), format!("expected a finite number, found {v}")))
        }
    }

    fn positive(&self, path: KeyPath, v: f64, unit: &str) -> Result<f64, InputError> {
        self.finite(&path, v)?;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(self.err(path, format!("must be > 0 {unit}, found {v}")))
        }
    }

    fn non_negative(&self, path: KeyPath, v: f64) -> Result<f64, InputError> {
        self.finite(&path, v)?;
        if v >= 0.0 {
            Ok(v)
        } else {
            Err(self.err(path, format!("must be >= 0, found {v}")))
        }
    }

    fn range(
        &self,
        path: KeyPath,
        v: f64,
        lo: f64,
        hi: f64,
        what: &str,
    ) -> Result<f64, InputError> {
        self.finite(&path, v)?;
        if v >= lo && v <= hi {
            Ok(v)
        } else {
            Err(self.err(path, format!("{what} must lie in [{lo}, {hi}], found {v}")))
        }
    }
}

fn material(ctx: &Ctx<'_>, k: usize, spec: &MaterialSpec) -> Result<Material, InputError> {
    let at = |key: &str| KeyPath::root("material").idx(k).key(key);
    match spec {
        MaterialSpec::LinearElastic(m) => {
            let density = ctx.positive(at("density"), m.density, "kg/m³")?;
            let e = ctx.positive(at("young_modulus"), m.young_modulus, "Pa")?;
            let nu = ctx.finite(&at("poisson_ratio"), m.poisson_ratio)?;
            if !(nu > -1.0 && nu < 0.5) {
                return Err(ctx.err(
                    at("poisson_ratio"),
                    format!("Poisson's ratio must lie in (-1, 0.5), found {nu}"),
                ));
            }
            let k0 = match m.k0 {
                Some(v) => ctx.positive(at("k0"), v, "")?,
                None => nu / (1.0 - nu),
            };
            Ok(Material {
                name: m.name.clone(),
                model: AnyModel::LinearElastic(LinearElastic {
                    young_modulus: e,
                    poisson_ratio: nu,
                }),
                density,
                k0,
            })
        }
    }
}

fn build(ctx: &Ctx<'_>, case: Case, base_dir: &Path, stem: &str) -> Result<Plan, InputError> {
    // Domain.
    let d = &case.domain;
    let dk = |k: &str| KeyPath::root("domain").key(k);
    let dx = ctx.positive(dk("spacing"), d.spacing, "m")?;
    for (name, ext) in [("x", d.x), ("y", d.y)] {
        ctx.finite(&dk(name), ext[0])?;
        ctx.finite(&dk(name), ext[1])?;
        if ext[1] <= ext[0] {
            return Err(ctx.err(
                dk(name),
                format!(
                    "expected [min, max] with max > min, found [{}, {}]",
                    ext[0], ext[1]
                ),
            ));
        }
    }
    let cells = |name: &str, ext: [f64; 2]| -> Result<usize, InputError> {
        let n = (ext[1] - ext[0]) / dx;
        let r = n.round();
        if (n - r).abs() > 1e-6 * n.max(1.0) || r < 1.0 {
            return Err(ctx.err(
                dk(name),
                format!(
                    "the extent {} m is not a whole multiple of the spacing {dx} m",
                    ext[1] - ext[0]
                ),
            ));
        }
        Ok(r as usize)
    };
    let nx = cells("x", d.x)?;
    let ny = cells("y", d.y)?;
    const MAX_CELLS: usize = 200_000_000;
    if nx.saturating_mul(ny) > MAX_CELLS {
        return Err(ctx.err(
            dk("spacing"),
            format!("{nx} × {ny} lattice cells exceed the limit of {MAX_CELLS}"),
        ));
    }
    let ratio = ctx.range(
        dk("smoothing_ratio"),
        d.smoothing_ratio,
        1.0,
        2.0,
        "h / spacing",
    )?;
    let gravity = ctx.non_negative(dk("gravity"), d.gravity)?;

    // Solver.
    let sk = |k: &str| KeyPath::root("solver").key(k);
    let s = &case.solver;
    let cfl = ctx.range(sk("cfl"), s.cfl, 1e-3, 0.5, "the Courant number")?;
    if let Some(t) = s.time_step {
        ctx.positive(sk("time_step"), t, "s")?;
    }
    let default_stab = StabilisationParams {
        alpha: ctx.non_negative(sk("artificial_viscosity"), s.artificial_viscosity)?,
        beta: ctx.non_negative(
            sk("artificial_viscosity_quadratic"),
            s.artificial_viscosity_quadratic,
        )?,
        artificial_stress: ctx.non_negative(sk("artificial_stress"), s.artificial_stress)?,
    };

    // Materials.
    if case.materials.is_empty() {
        return Err(ctx.err(KeyPath::default(), "the case defines no [[material]]"));
    }
    let mut materials = Vec::new();
    for (k, m) in case.materials.iter().enumerate() {
        if case.materials[..k].iter().any(|o| o.name() == m.name()) {
            return Err(ctx.err(
                KeyPath::root("material").idx(k).key("name"),
                format!("material name `{}` is used twice", m.name()),
            ));
        }
        materials.push(material(ctx, k, m)?);
    }
    if materials.len() > u16::MAX as usize {
        return Err(ctx.err(KeyPath::root("material"), "too many materials"));
    }

    // Regions.
    if case.regions.is_empty() {
        return Err(ctx.err(KeyPath::default(), "the case defines no [[region]]"));
    }
    let origin = Vec2::new(d.x[0], d.y[0]);
    let mut lattice = Lattice::new(origin, dx, nx, ny);
    let tol = 1e-9 * (d.x[1] - d.x[0]).max(d.y[1] - d.y[0]);
    for (k, r) in case.regions.iter().enumerate() {
        let rk = |key: &str| KeyPath::root("region").idx(k).key(key);
        let Some(mat) = materials.iter().position(|m| m.name == r.material) else {
            let known: Vec<&str> = materials.iter().map(|m| m.name.as_str()).collect();
            return Err(ctx.err(
                rk("material"),
                format!(
                    "unknown material `{}` (defined: {})",
                    r.material,
                    known.join(", ")
                ),
            ));
        };
        let (poly, key) = match (&r.rectangle, &r.polygon) {
            (Some(rect), None) => {
                let [[x0, y0], [x1, y1]] = *rect;
                for v in [x0, y0, x1, y1] {
                    ctx.finite(&rk("rectangle"), v)?;
                }
                if x1 <= x0 || y1 <= y0 {
                    return Err(ctx.err(
                        rk("rectangle"),
                        "expected [[x_min, y_min], [x_max, y_max]] with max > min",
                    ));
                }
                (
                    vec![
                        Vec2::new(x0, y0),
                        Vec2::new(x1, y0),
                        Vec2::new(x1, y1),
                        Vec2::new(x0, y1),
                    ],
                    "rectangle",
                )
            }
            (None, Some(p)) => {
                if p.len() < 3 {
                    return Err(ctx.err(
                        rk("polygon"),
                        format!("a polygon needs at least 3 vertices, found {}", p.len()),
                    ));
                }
                for (i, v) in p.iter().enumerate() {
                    ctx.finite(&rk("polygon").idx(i), v[0])?;
                    ctx.finite(&rk("polygon").idx(i), v[1])?;
                }
                let poly: Vec<Vec2> = p.iter().map(|v| Vec2::new(v[0], v[1])).collect();
                if let Some((a, b)) = geometry::self_intersection(&poly) {
                    return Err(ctx.err(
                        rk("polygon"),
                        format!(
                            "the polygon intersects itself (edge {} crosses edge {})",
                            a + 1,
                            b + 1
                        ),
                    ));
                }
                if geometry::signed_area(&poly).abs() <= 1e-12 * (d.x[1] - d.x[0]).powi(2) {
                    return Err(ctx.err(rk("polygon"), "the polygon is empty (zero area)"));
                }
                (poly, "polygon")
            }
            _ => {
                return Err(ctx.err(
                    KeyPath::root("region").idx(k),
                    "give exactly one of `rectangle` or `polygon`",
                ));
            }
        };
        for v in &poly {
            if v.x < d.x[0] - tol || v.x > d.x[1] + tol || v.y < d.y[0] - tol || v.y > d.y[1] + tol
            {
                return Err(ctx.err(
                    rk(key),
                    format!(
                        "vertex ({}, {}) lies outside the domain x = [{}, {}], y = [{}, {}]",
                        v.x, v.y, d.x[0], d.x[1], d.y[0], d.y[1]
                    ),
                ));
            }
        }
        if geometry::fill(&mut lattice, &poly, mat as u16) == 0 {
            return Err(ctx.err(
                rk(key),
                format!("the region contains no particle centre at spacing {dx} m"),
            ));
        }
    }

    // Boundaries.
    let b = &case.boundaries;
    let bk = |k: &str| KeyPath::root("boundaries").key(k);
    let side = |k: &str, s: SideKind| -> Result<SideCondition, InputError> {
        Ok(match s {
            SideKind::Fixed => SideCondition::Wall(WallKind::Fixed),
            SideKind::FreeSlip => SideCondition::Wall(WallKind::FreeSlip),
            SideKind::Free => SideCondition::Free,
            SideKind::Periodic => {
                if k == "base" {
                    return Err(ctx.err(bk(k), "the base cannot be periodic"));
                }
                SideCondition::Periodic
            }
        })
    };
    let left = side("left", b.left)?;
    let right = side("right", b.right)?;
    let base = side("base", b.base)?;
    if (left == SideCondition::Periodic) != (right == SideCondition::Periodic) {
        let k = if left == SideCondition::Periodic {
            "right"
        } else {
            "left"
        };
        return Err(ctx.err(
            bk(k),
            "periodic sides must be periodic on both left and right",
        ));
    }
    let h = ratio * dx;
    if left == SideCondition::Periodic && (nx as f64 * dx) < 2.0 * h + dx {
        return Err(ctx.err(
            dk("x"),
            format!(
                "a periodic domain must be at least 2h + spacing = {:.4} m wide",
                2.0 * h + dx
            ),
        ));
    }

    // Motion.
    let mk = |k: &str| KeyPath::root("motion").key(k);
    let base_motion = match &case.motion {
        None => None,
        Some(MotionSpec::Ricker(r)) => {
            let amplitude = ctx.finite(&mk("amplitude"), r.amplitude)?;
            let f = ctx.positive(mk("peak_frequency"), r.peak_frequency, "Hz")?;
            let mut w = Ricker::new(amplitude, f);
            if let Some(t0) = r.t0 {
                w.t0 = ctx.non_negative(mk("t0"), t0)?;
            }
            Some((Motion::Ricker(w), component(r.component)))
        }
        Some(MotionSpec::Sine(s)) => {
            let amplitude = ctx.finite(&mk("amplitude"), s.amplitude)?;
            let frequency = ctx.positive(mk("frequency"), s.frequency, "Hz")?;
            let cycles = ctx.positive(mk("cycles"), s.cycles, "")?;
            let t_start = ctx.non_negative(mk("start"), s.start)?;
            Some((
                Motion::Sine(SinePulse {
                    amplitude,
                    frequency,
                    cycles,
                    t_start,
                    taper: s.taper,
                }),
                component(s.component),
            ))
        }
    };
    if base_motion.is_some() && !matches!(base, SideCondition::Wall(_)) {
        return Err(ctx.err(
            bk("base"),
            "a [motion] needs a `fixed` or `free-slip` base wall to drive the model",
        ));
    }

    // Stages.
    if case.stages.is_empty() {
        return Err(ctx.err(KeyPath::default(), "the case defines no [[stage]]"));
    }
    let model_height = {
        let mut top = 0usize;
        let mut bottom = usize::MAX;
        for j in 0..ny {
            if (0..nx).any(|i| lattice.cells[j * nx + i].is_some()) {
                top = top.max(j + 1);
                bottom = bottom.min(j);
            }
        }
        (top - bottom) as f64 * dx
    };
    let vs_min = materials
        .iter()
        .enumerate()
        .filter(|(k, _)| lattice.cells.contains(&Some(*k as u16)))
        .map(|(_, m)| {
            let state = m.model.initial_state(&geosph_core::Sym3::ZERO);
            m.s_wave_speed(&geosph_core::Sym3::ZERO, &state, m.density)
        })
        .fold(f64::INFINITY, f64::min);
    let mut stages = Vec::new();
    for (k, st) in case.stages.iter().enumerate() {
        let sk = |key: &str| KeyPath::root("stage").idx(k).key(key);
        let duration = ctx.positive(sk("duration"), st.duration, "s")?;
        let stabilisation = StabilisationParams {
            alpha: match st.artificial_viscosity {
                Some(a) => ctx.non_negative(sk("artificial_viscosity"), a)?,
                None => default_stab.alpha,
            },
            artificial_stress: match st.artificial_stress {
                Some(a) => ctx.non_negative(sk("artificial_stress"), a)?,
                None => default_stab.artificial_stress,
            },
            beta: default_stab.beta,
        };
        let kind = match st.kind {
            StageKindSpec::Geostatic => {
                let damping = match st.damping {
                    None | Some(Damping::Keyword(AutoKeyword::Auto)) => {
                        std::f64::consts::PI * vs_min / model_height
                    }
                    Some(Damping::Value(v)) => ctx.non_negative(sk("damping"), v)?,
                };
                let mut e = Equilibrium::default();
                if let Some(r) = st.kinetic_energy_ratio {
                    e.kinetic_energy_ratio =
                        ctx.range(sk("kinetic_energy_ratio"), r, 0.0, 1.0, "the ratio")?;
                }
                if let Some(v) = st.max_speed {
                    e.max_speed = ctx.non_negative(sk("max_speed"), v)?;
                }
                StageKind::Geostatic {
                    damping,
                    equilibrium: match st.until.unwrap_or(Until::Equilibrium) {
                        Until::Equilibrium => Some(e),
                        Until::Duration => None,
                    },
                }
            }
            StageKindSpec::Dynamic => {
                for (key, present) in [
                    ("damping", st.damping.is_some()),
                    ("until", st.until.is_some()),
                    ("kinetic_energy_ratio", st.kinetic_energy_ratio.is_some()),
                    ("max_speed", st.max_speed.is_some()),
                ] {
                    if present {
                        return Err(ctx.err(sk(key), "only a geostatic stage takes this key"));
                    }
                }
                StageKind::Dynamic
            }
        };
        let name = st.name.clone().unwrap_or_else(|| match st.kind {
            StageKindSpec::Geostatic => "geostatic".into(),
            StageKindSpec::Dynamic => "dynamic".into(),
        });
        stages.push(geosph_sph::stage::Stage {
            name,
            kind,
            duration,
            stabilisation,
        });
    }

    // Probes.
    let mut probes = Vec::new();
    for (k, p) in case.probes.iter().enumerate() {
        let pk = |key: &str| KeyPath::root("probe").idx(k).key(key);
        if p.name.is_empty()
            || !p
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            return Err(ctx.err(
                pk("name"),
                format!(
                    "probe names may hold letters, digits, `-` and `_` only, found `{}`",
                    p.name
                ),
            ));
        }
        if case.probes[..k].iter().any(|o| o.name == p.name) {
            return Err(ctx.err(pk("name"), format!("probe name `{}` is used twice", p.name)));
        }
        ctx.finite(&pk("position"), p.position[0])?;
        ctx.finite(&pk("position"), p.position[1])?;
        let pos = Vec2::new(p.position[0], p.position[1]);
        let (ci, cj) = (
            ((pos.x - origin.x) / dx).floor() as isize,
            ((pos.y - origin.y) / dx).floor() as isize,
        );
        let mut nearest = f64::INFINITY;
        for j in cj - 2..=cj + 2 {
            for i in ci - 2..=ci + 2 {
                if lattice.get(i, j).is_some() {
                    nearest = nearest.min((lattice.centre(i, j) - pos).norm());
                }
            }
        }
        if nearest > dx {
            return Err(ctx.err(
                pk("position"),
                format!(
                    "probe ({}, {}) lies in empty space: no particle within one spacing ({dx} m)",
                    pos.x, pos.y
                ),
            ));
        }
        probes.push(ProbePlan {
            name: p.name.clone(),
            position: pos,
        });
    }

    // Output.
    let ok = |k: &str| KeyPath::root("output").key(k);
    ctx.positive(ok("interval"), case.output.interval, "s")?;
    ctx.positive(ok("probe_interval"), case.output.probe_interval, "s")?;

    let model = ModelSpec {
        lattice,
        materials,
        left,
        right,
        base,
        base_motion,
        initial_stress: match d.initial_stress {
            InitialStressSpec::Zero => InitialStress::Zero,
            InitialStressSpec::K0 => InitialStress::K0,
        },
        settings: Settings {
            smoothing_length: h,
            spacing: dx,
            gravity,
            cfl,
            fixed_time_step: s.time_step,
        },
    };
    Ok(Plan {
        name: case.case.name.clone().unwrap_or_else(|| stem.to_string()),
        source: ctx.source.to_path_buf(),
        base_dir: base_dir.to_path_buf(),
        model,
        stages,
        probes,
        output: case.output.clone(),
        case,
    })
}

fn component(c: ComponentSpec) -> Component {
    match c {
        ComponentSpec::Horizontal => Component::Horizontal,
        ComponentSpec::Vertical => Component::Vertical,
    }
}
