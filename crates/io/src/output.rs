//! Observers that write a run's results: ParaView snapshots with their `.pvd` index and probe
//! time histories as CSV.

use crate::case::Field;
use crate::plan::ProbePlan;
use crate::vtu::{DataArray, Pvd, Values, write_vtu};
use geosph_core::Vec2;
use geosph_core::persist::{Decoder, Encoder};
use geosph_sph::Model;
use geosph_sph::observer::{Observer, ObserverError, StepView};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The initial vertical effective stress below which r_u is not reported, Pa. Near a drained
/// surface σ'_v0 tends to zero and Δp_w / σ'_v0 grows without meaning (r_u in the thousands
/// where σ'_v0 is a few hundred pascals), so r_u is given only where σ'_v0 ≥ 5 kPa (about 0.5 m
/// of buoyant soil), as the liquefaction literature reads it; `summary.json` states the floor.
pub const RU_FLOOR: f64 = 5e3;

/// Excess pore pressure ratio r_u = (p_w − p_w0) / σ'_v0 of particle `i` (theory.md 2.6);
/// `None` for a particle that is not saturated or whose σ'_v0 is below [`RU_FLOOR`].
pub fn excess_ratio(p: &geosph_sph::particles::Particles, i: usize) -> Option<f64> {
    let sv0 = p.vertical_stress_ref[i];
    (p.hydraulic[i] == geosph_sph::particles::Hydraulic::Saturated && sv0 >= RU_FLOOR)
        .then(|| (p.pore_pressure[i] - p.pore_pressure_ref[i]) / sv0)
}

/// Opens an existing output file of an interrupted run and cuts it back to `len` bytes, its
/// length at the checkpoint, ready to append (what was written after the checkpoint is
/// written again by the resumed run).
pub fn reopen_at(
    path: &Path,
    len: u64,
) -> Result<std::io::BufWriter<std::fs::File>, ObserverError> {
    use std::io::Seek;
    let mut file = std::fs::OpenOptions::new()
        .write(true)
        .open(path)
        .map_err(|e| format!("cannot reopen {} to continue it: {e}", path.display()))?;
    let now = file
        .metadata()
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?
        .len();
    if now < len {
        return Err(format!(
            "{} has {now} bytes, fewer than the {len} it had at the checkpoint: it was changed or truncated since, so the run cannot continue it",
            path.display()
        )
        .into());
    }
    file.set_len(len)
        .and_then(|_| file.seek(std::io::SeekFrom::End(0)).map(|_| ()))
        .map_err(|e| format!("cannot cut {} back to the checkpoint: {e}", path.display()))?;
    Ok(std::io::BufWriter::new(file))
}

/// Flushes `writer` to the file system and returns the file's length (for a checkpoint).
pub fn flushed_len(
    writer: &mut std::io::BufWriter<std::fs::File>,
    path: &Path,
) -> Result<u64, ObserverError> {
    writer
        .flush()
        .and_then(|_| writer.get_ref().sync_data())
        .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    Ok(writer
        .get_ref()
        .metadata()
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?
        .len())
}

/// Writes `snapshots/snap_NNNNNN.vtu` at a fixed simulated-time interval and keeps
/// `<name>.pvd` up to date after every snapshot.
pub struct SnapshotWriter {
    dir: PathBuf,
    pvd_path: PathBuf,
    pvd: Pvd,
    interval: f64,
    next_time: f64,
    fields: Vec<Field>,
    boundary_particles: bool,
    geostatic_snapshots: bool,
}

impl SnapshotWriter {
    /// A writer into `dir` (created if needed) for the case `name`; `geostatic_snapshots`
    /// false skips the snapshots of geostatic stages.
    pub fn new(
        dir: &Path,
        name: &str,
        interval: f64,
        fields: Vec<Field>,
        boundary_particles: bool,
        geostatic_snapshots: bool,
    ) -> std::io::Result<Self> {
        std::fs::create_dir_all(dir.join("snapshots"))?;
        Ok(SnapshotWriter {
            dir: dir.to_path_buf(),
            pvd_path: dir.join(format!("{name}.pvd")),
            pvd: Pvd::default(),
            interval,
            next_time: 0.0,
            fields,
            boundary_particles,
            geostatic_snapshots,
        })
    }

    /// Number of snapshots written.
    pub fn count(&self) -> usize {
        self.pvd.len()
    }

    /// Path of the `.pvd` index.
    pub fn pvd_path(&self) -> &Path {
        &self.pvd_path
    }

    fn write(&mut self, model: &Model, time: f64) -> Result<(), ObserverError> {
        let p = &model.particles;
        let n = if self.boundary_particles {
            p.len()
        } else {
            p.n_real
        };
        let points: Vec<[f64; 3]> = p.position[..n].iter().map(|x| [x.x, x.y, 0.0]).collect();
        let vec3 = |v: &[Vec2]| Values::F64(v[..n].iter().flat_map(|a| [a.x, a.y, 0.0]).collect());
        let scalar = |f: &dyn Fn(usize) -> f64| Values::F64((0..n).map(f).collect());
        let mut arrays: Vec<DataArray<'_>> = Vec::new();
        for field in &self.fields {
            match field {
                Field::Displacement => arrays.push(DataArray {
                    name: "displacement",
                    components: 3,
                    values: vec3(&p.displacement),
                }),
                Field::Velocity => arrays.push(DataArray {
                    name: "velocity",
                    components: 3,
                    values: vec3(&p.velocity),
                }),
                Field::Acceleration => {
                    let mut a = p.acceleration.clone();
                    a.resize(p.len(), Vec2::ZERO);
                    arrays.push(DataArray {
                        name: "acceleration",
                        components: 3,
                        values: vec3(&a),
                    })
                }
                Field::Stress => {
                    for (name, f) in [
                        ("sigma_xx", 0usize),
                        ("sigma_yy", 1),
                        ("sigma_zz", 2),
                        ("sigma_xy", 3),
                    ] {
                        arrays.push(DataArray {
                            name,
                            components: 1,
                            values: scalar(&|i| p.stress[i].to_array()[f]),
                        });
                    }
                }
                Field::MeanStress => arrays.push(DataArray {
                    name: "mean_stress",
                    components: 1,
                    values: scalar(&|i| -p.stress[i].mean()),
                }),
                Field::DeviatoricStress => arrays.push(DataArray {
                    name: "q",
                    components: 1,
                    values: scalar(&|i| p.stress[i].von_mises()),
                }),
                Field::PorePressure => {
                    arrays.push(DataArray {
                        name: "pore_pressure",
                        components: 1,
                        values: scalar(&|i| p.pore_pressure[i]),
                    });
                    arrays.push(DataArray {
                        name: "excess_pore_pressure",
                        components: 1,
                        values: scalar(&|i| p.pore_pressure[i] - p.pore_pressure_ref[i]),
                    });
                    arrays.push(DataArray {
                        name: "ru",
                        components: 1,
                        values: scalar(&|i| excess_ratio(p, i).unwrap_or(f64::NAN)),
                    });
                }
                Field::Porosity => arrays.push(DataArray {
                    name: "porosity",
                    components: 1,
                    values: scalar(&|i| p.porosity[i]),
                }),
                Field::Density => arrays.push(DataArray {
                    name: "density",
                    components: 1,
                    values: scalar(&|i| p.density[i]),
                }),
                Field::Strain => {
                    for (name, f) in [("eps_xx", 0usize), ("eps_yy", 1), ("eps_xy", 3)] {
                        arrays.push(DataArray {
                            name,
                            components: 1,
                            values: scalar(&|i| p.strain[i].to_array()[f]),
                        });
                    }
                }
                Field::Material => arrays.push(DataArray {
                    name: "material",
                    components: 1,
                    values: Values::I32(p.material[..n].iter().map(|&m| m as i32).collect()),
                }),
                Field::Id => arrays.push(DataArray {
                    name: "id",
                    components: 1,
                    values: Values::I32(p.id[..n].iter().map(|&m| m as i32).collect()),
                }),
            }
        }
        if self.boundary_particles {
            arrays.push(DataArray {
                name: "boundary",
                components: 1,
                values: Values::I32((0..n).map(|i| p.is_boundary(i) as i32).collect()),
            });
        }
        let file = format!("snapshots/snap_{:06}.vtu", self.pvd.len());
        write_vtu(&self.dir.join(&file), &points, &arrays)
            .map_err(|e| format!("cannot write {}: {e}", self.dir.join(&file).display()))?;
        self.pvd.push(time, file);
        self.pvd
            .write(&self.pvd_path)
            .map_err(|e| format!("cannot write {}: {e}", self.pvd_path.display()))?;
        Ok(())
    }
}

impl Observer for SnapshotWriter {
    fn save_state(&mut self, e: &mut Encoder) -> Result<(), ObserverError> {
        e.put(&self.pvd.entries().to_vec());
        e.f64(self.next_time);
        Ok(())
    }

    fn restore_state(&mut self, d: &mut Decoder<'_>) -> Result<(), ObserverError> {
        let entries: Vec<(f64, String)> = d.get()?;
        self.next_time = d.get()?;
        // Snapshots written after the checkpoint are written again; stale ones go.
        let dir = self.dir.join("snapshots");
        for k in entries.len().. {
            let path = dir.join(format!("snap_{k:06}.vtu"));
            if std::fs::remove_file(&path).is_err() {
                break;
            }
        }
        self.pvd = Pvd::from_entries(entries);
        self.pvd
            .write(&self.pvd_path)
            .map_err(|e| format!("cannot write {}: {e}", self.pvd_path.display()))?;
        Ok(())
    }

    fn observe(&mut self, view: &StepView<'_>) -> Result<(), ObserverError> {
        let skip = view.stage.kind.is_geostatic() && !self.geostatic_snapshots;
        let first = self.pvd.is_empty() && !skip;
        let due = view.time >= self.next_time - 0.5 * view.dt;
        if first || (!skip && (due || view.last_in_stage)) {
            self.write(view.model, view.time)?;
            while self.next_time <= view.time + 0.5 * view.dt {
                self.next_time += self.interval;
            }
        }
        Ok(())
    }
}

/// Records probe histories during dynamic stages into `probes/<name>.csv`.
///
/// A probe starts at its position at the beginning of shaking and then moves with the material
/// (its position is advanced with the interpolated velocity every step), so surface probes stay
/// on the surface. Values are Shepard-normalised SPH interpolations (see
/// `geosph_sph::interpolation`). Time is counted from the start of the first dynamic stage.
pub struct ProbeWriter {
    probes: Vec<ProbeState>,
    interval: f64,
    next_time: f64,
    rows: usize,
}

struct ProbeState {
    name: String,
    position: Vec2,
    writer: std::io::BufWriter<std::fs::File>,
    path: PathBuf,
    lost: bool,
}

/// CSV header of a probe file.
pub const PROBE_HEADER: &str = "time,x,y,ux,uy,vx,vy,ax,ay,sigma_xx,sigma_yy,sigma_zz,sigma_xy,mean_stress,pore_pressure,excess_pore_pressure,ru,porosity";

impl ProbeWriter {
    /// Creates one CSV per probe in `dir/probes`.
    pub fn new(dir: &Path, probes: &[ProbePlan], interval: f64) -> std::io::Result<Self> {
        Self::open(dir, probes, interval, false)
    }

    /// The probes of an interrupted run in `dir/probes`, to be continued from a checkpoint by
    /// [`Observer::restore_state`] (the files are not truncated here).
    pub fn resume(dir: &Path, probes: &[ProbePlan], interval: f64) -> std::io::Result<Self> {
        Self::open(dir, probes, interval, true)
    }

    /// Creates the probe files (with their header), or reopens them for appending when
    /// `resuming`.
    fn open(
        dir: &Path,
        probes: &[ProbePlan],
        interval: f64,
        resuming: bool,
    ) -> std::io::Result<Self> {
        let pdir = dir.join("probes");
        if !probes.is_empty() && !resuming {
            std::fs::create_dir_all(&pdir)?;
        }
        let mut states = Vec::new();
        for p in probes {
            let path = pdir.join(format!("{}.csv", p.name));
            let named = |what: &str, e: std::io::Error| {
                std::io::Error::new(e.kind(), format!("cannot {what} {}: {e}", path.display()))
            };
            let writer = if resuming {
                let file = std::fs::OpenOptions::new()
                    .append(true)
                    .open(&path)
                    .map_err(|e| named("reopen", e))?;
                std::io::BufWriter::new(file)
            } else {
                let file = std::fs::File::create(&path).map_err(|e| named("write", e))?;
                let mut w = std::io::BufWriter::new(file);
                writeln!(w, "{PROBE_HEADER}").map_err(|e| named("write", e))?;
                w
            };
            states.push(ProbeState {
                name: p.name.clone(),
                position: p.position,
                writer,
                path,
                lost: false,
            });
        }
        Ok(ProbeWriter {
            probes: states,
            interval,
            next_time: 0.0,
            rows: 0,
        })
    }

    /// Rows written per probe.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Flushes every file.
    pub fn flush(&mut self) -> Result<(), ObserverError> {
        for p in &mut self.probes {
            p.writer
                .flush()
                .map_err(|e| format!("cannot write {}: {e}", p.path.display()))?;
        }
        Ok(())
    }
}

impl Observer for ProbeWriter {
    fn save_state(&mut self, e: &mut Encoder) -> Result<(), ObserverError> {
        e.f64(self.next_time);
        e.put(&self.rows);
        e.put(&self.probes.len());
        for p in &mut self.probes {
            e.put(&p.position);
            e.put(&p.lost);
            e.put(&flushed_len(&mut p.writer, &p.path)?);
        }
        Ok(())
    }

    fn restore_state(&mut self, d: &mut Decoder<'_>) -> Result<(), ObserverError> {
        self.next_time = d.get()?;
        self.rows = d.get()?;
        let n: usize = d.get()?;
        if n != self.probes.len() {
            return Err(format!(
                "{n} probes in the checkpoint, {} in the case",
                self.probes.len()
            )
            .into());
        }
        for p in &mut self.probes {
            p.position = d.get()?;
            p.lost = d.get()?;
            let len: u64 = d.get()?;
            p.writer = reopen_at(&p.path, len)?;
        }
        Ok(())
    }

    fn observe(&mut self, view: &StepView<'_>) -> Result<(), ObserverError> {
        if !view.stage.kind.is_dynamic() || self.probes.is_empty() {
            return Ok(());
        }
        let Some(t) = view.shaking_time else {
            return Ok(());
        };
        let due = t >= self.next_time - 0.5 * view.dt || view.last_in_stage;
        for p in &mut self.probes {
            let Some(s) = view.model.sample(p.position) else {
                // The material has moved away from the probe (a detached surface point): record
                // empty values and keep the probe where it is rather than stopping the run.
                if due {
                    writeln!(
                        p.writer,
                        "{t:.6},{:.6},{:.6},nan,nan,nan,nan,nan,nan,nan,nan,nan,nan,nan,nan,nan,nan,nan",
                        p.position.x, p.position.y
                    )
                    .map_err(|e| format!("cannot write {}: {e}", p.path.display()))?;
                }
                if !p.lost {
                    p.lost = true;
                    eprintln!(
                        "warning: probe `{}` at ({:.3}, {:.3}) m has no particle within 2h at t = {t:.4} s; its values are NaN from now on",
                        p.name, p.position.x, p.position.y
                    );
                }
                continue;
            };
            if due {
                let st = s.stress;
                writeln!(
                    p.writer,
                    "{t:.6},{:.6},{:.6},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e}",
                    p.position.x,
                    p.position.y,
                    s.displacement.x,
                    s.displacement.y,
                    s.velocity.x,
                    s.velocity.y,
                    s.acceleration.x,
                    s.acceleration.y,
                    st.xx,
                    st.yy,
                    st.zz,
                    st.xy,
                    -st.mean(),
                    s.pore_pressure,
                    s.excess_pore_pressure,
                    // Not reported below the floor (`RU_FLOOR`), nor where no saturated soil is.
                    if s.vertical_stress_ref >= RU_FLOOR {
                        s.ru
                    } else {
                        f64::NAN
                    },
                    s.porosity
                )
                .map_err(|e| format!("cannot write {}: {e}", p.path.display()))?;
            }
            // Move with the material over the coming step.
            p.position += s.velocity * view.dt;
        }
        if due {
            self.rows += 1;
            while self.next_time <= t + 0.5 * view.dt {
                self.next_time += self.interval;
            }
        }
        if view.last_in_stage {
            self.flush()?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use geosph_core::Sym3;
    use geosph_materials::AnyState;
    use geosph_sph::particles::{Hydraulic, Particles};

    /// r_u is reported only for saturated particles with σ'_v0 at or above the floor: the
    /// drained-surface particle with σ'_v0 = 200 Pa and 50 kPa of excess pressure (r_u 250, the
    /// artefact of the 1.25 m lateral spread) is left out, the one at 50 kPa is not.
    #[test]
    fn ru_is_reported_only_above_the_floor() {
        let mut p = Particles::default();
        for (sv0, saturated) in [(200.0, true), (RU_FLOOR, true), (50e3, true), (50e3, false)] {
            let i = p.push(
                Vec2::ZERO,
                1.0,
                2000.0,
                0,
                Sym3::ZERO,
                AnyState::LinearElastic(()),
            );
            p.vertical_stress_ref[i] = sv0;
            p.pore_pressure[i] = 50e3;
            if saturated {
                p.hydraulic[i] = Hydraulic::Saturated;
            }
        }
        p.n_real = p.len();
        assert_eq!(excess_ratio(&p, 0), None);
        assert_eq!(excess_ratio(&p, 1), Some(50e3 / RU_FLOOR));
        assert_eq!(excess_ratio(&p, 2), Some(1.0));
        assert_eq!(excess_ratio(&p, 3), None);
    }
}
