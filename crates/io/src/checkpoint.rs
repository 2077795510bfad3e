//! Checkpoint files: the whole evolving state of a run, so that `geosph resume` continues it
//! bit for bit.
//!
//! Layout of `OUTDIR/checkpoints/step_NNNNNNNNNNNN.gsck` (all integers little-endian):
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic `GEOSPHCK` |
//! | 4 | format version ([`FORMAT_VERSION`]) |
//! | 8 + n | header ([`Header`]: geosph version, case fingerprint, step, time, stage, wall time) |
//! | 8 + m | payload: the model ([`Simulation::save_state`]), the stage loop ([`RunProgress`]) and every observer's state, in that order |
//! | 4 | CRC-32 of everything before it |
//!
//! A file is written to a temporary name, synced, renamed into place and the folder synced;
//! only then is the older of the two previous checkpoints removed, so that a complete
//! checkpoint exists at every instant. Reading verifies magic, version, length and checksum
//! before decoding anything, and a damaged file is skipped for the previous one.

use crate::plan::Plan;
use geosph_core::persist::{DecodeError, Decoder, Encoder, Persist};
use geosph_sph::RunProgress;
use geosph_sph::Simulation;
use geosph_sph::observer::Observer;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Version of the checkpoint layout; a file of another version is refused.
pub const FORMAT_VERSION: u32 = 7;
const MAGIC: &[u8; 8] = b"GEOSPHCK";
/// Checkpoints kept in the folder (the newest and the one before it).
pub const KEPT: usize = 2;

/// What a checkpoint says about itself (readable without decoding the payload).
#[derive(Debug, Clone, PartialEq)]
pub struct Header {
    /// Version of geosph that wrote it.
    pub geosph_version: String,
    /// Fingerprint of the case it belongs to ([`fingerprint`]).
    pub case_fingerprint: u64,
    /// Step counter at the checkpoint.
    pub step: u64,
    /// Simulated time at the checkpoint, s.
    pub time: f64,
    /// Stage index at the checkpoint.
    pub stage: usize,
    /// Wall-clock time the run had taken up to the checkpoint, s.
    pub wall_time: f64,
}

impl Persist for Header {
    fn encode(&self, e: &mut Encoder) {
        e.put(&self.geosph_version);
        e.put(&self.case_fingerprint);
        e.put(&self.step);
        e.f64(self.time);
        e.put(&self.stage);
        e.f64(self.wall_time);
    }

    fn decode(d: &mut Decoder<'_>) -> Result<Self, DecodeError> {
        Ok(Header {
            geosph_version: d.get()?,
            case_fingerprint: d.get()?,
            step: d.get()?,
            time: d.get()?,
            stage: d.get()?,
            wall_time: d.get()?,
        })
    }
}

/// Why a checkpoint could not be written or used.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// Reading or writing the file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// The file is not a complete, undamaged checkpoint.
    #[error("{path}: damaged checkpoint: {what}")]
    Damaged {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        what: String,
    },
    /// The checkpoint is sound but belongs to another version or case.
    #[error("{path}: {what}")]
    Incompatible {
        /// The file.
        path: PathBuf,
        /// What does not match.
        what: String,
    },
    /// An output file of the run could not be flushed for the checkpoint, or continued from it.
    #[error("{0}")]
    Output(String),
    /// No usable checkpoint in the folder.
    #[error("no usable checkpoint in {dir}{detail}")]
    None {
        /// The checkpoint folder.
        dir: PathBuf,
        /// Why the candidates were refused.
        detail: String,
    },
}

/// A fingerprint of everything in the case that decides the run: name, model, stages, probes
/// and output schedule (not the output folder, not the guards). FNV-1a over the full-precision `Debug` text, which
/// prints every number exactly.
pub fn fingerprint(plan: &Plan) -> u64 {
    let o = &plan.output;
    let text = format!(
        "{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}",
        plan.name,
        plan.model,
        plan.stages,
        plan.probes,
        o.interval,
        o.probe_interval,
        o.fields,
        o.boundary_particles,
        o.geostatic_snapshots,
        o.plot_times
    );
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// The checkpoint folder of an output folder.
pub fn folder(outdir: &Path) -> PathBuf {
    outdir.join("checkpoints")
}

fn file_name(step: u64) -> String {
    format!("step_{step:012}.gsck")
}

/// Size and duration of a checkpoint write.
#[derive(Debug, Clone)]
pub struct Written {
    /// The file.
    pub path: PathBuf,
    /// Its size, bytes.
    pub bytes: usize,
    /// Time to encode, write, sync and rename it, s.
    pub seconds: f64,
}

/// Writes a checkpoint of `sim`, `progress` and `observer` into `outdir/checkpoints`
/// atomically and keeps the newest [`KEPT`] checkpoints.
pub fn write(
    outdir: &Path,
    header: &Header,
    sim: &Simulation,
    progress: &RunProgress,
    observer: &mut dyn Observer,
) -> Result<Written, CheckpointError> {
    let start = Instant::now();
    let dir = folder(outdir);
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| CheckpointError::Io { path, source }
    };
    std::fs::create_dir_all(&dir).map_err(io(&dir))?;
    let mut payload = Encoder::new();
    sim.save_state(&mut payload);
    payload.put(progress);
    observer
        .save_state(&mut payload)
        .map_err(|e| CheckpointError::Output(e.to_string()))?;
    let bytes = file_bytes(header, &payload.into_bytes());
    let path = dir.join(file_name(header.step));
    let tmp = dir.join(format!(".{}.tmp", file_name(header.step)));
    let written = std::fs::File::create(&tmp)
        .and_then(|mut f| {
            f.write_all(&bytes)?;
            f.sync_all()
        })
        .and_then(|_| std::fs::rename(&tmp, &path));
    if let Err(source) = written {
        // A full disk must not leave a half-written temporary file behind.
        let _ = std::fs::remove_file(&tmp);
        return Err(CheckpointError::Io { path, source });
    }
    // The rename is durable only once the folder is synced.
    if let Ok(d) = std::fs::File::open(&dir) {
        let _ = d.sync_all();
    }
    // Only now may the oldest go: of the checkpoints up to this one, the newest KEPT stay
    // (a newer file, from a run this one was not resumed from, is never counted as a
    // usable copy).
    let mut all: Vec<(u64, PathBuf)> = list(&dir)
        .into_iter()
        .filter(|(step, _)| *step <= header.step)
        .collect();
    all.sort_by_key(|(step, _)| std::cmp::Reverse(*step));
    for (_, old) in all.iter().skip(KEPT) {
        let _ = std::fs::remove_file(old);
    }
    Ok(Written {
        path,
        bytes: bytes.len(),
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// The bytes of a checkpoint file holding `header` and `payload` (layout in the module
/// documentation).
fn file_bytes(header: &Header, payload: &[u8]) -> Vec<u8> {
    let mut head = Encoder::new();
    head.put(header);
    let head = head.into_bytes();
    let mut bytes = Vec::with_capacity(payload.len() + head.len() + 40);
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    bytes.extend_from_slice(&(head.len() as u64).to_le_bytes());
    bytes.extend_from_slice(&head);
    bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    bytes.extend_from_slice(payload);
    let crc = crc32fast::hash(&bytes);
    bytes.extend_from_slice(&crc.to_le_bytes());
    bytes
}

/// The checkpoint files of `dir` with their step numbers (any order).
fn list(dir: &Path) -> Vec<(u64, PathBuf)> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    entries
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let step = name.strip_prefix("step_")?.strip_suffix(".gsck")?;
            Some((step.parse().ok()?, e.path()))
        })
        .collect()
}

/// A verified checkpoint: its header and the payload bytes.
#[derive(Debug)]
pub struct Loaded {
    /// The file.
    pub path: PathBuf,
    /// Its header.
    pub header: Header,
    /// The payload (decode with [`restore`]).
    pub payload: Vec<u8>,
}

/// Reads and verifies one checkpoint file (magic, version, lengths, checksum).
pub fn read(path: &Path) -> Result<Loaded, CheckpointError> {
    let bytes = std::fs::read(path).map_err(|source| CheckpointError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let damaged = |what: String| CheckpointError::Damaged {
        path: path.to_path_buf(),
        what,
    };
    if bytes.len() < 8 || &bytes[..8] != MAGIC {
        return Err(damaged(
            "not a geosph checkpoint (wrong magic number)".into(),
        ));
    }
    if bytes.len() < 12 + 4 {
        return Err(damaged(format!("only {} bytes", bytes.len())));
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    if version != FORMAT_VERSION {
        return Err(CheckpointError::Incompatible {
            path: path.to_path_buf(),
            what: format!("checkpoint format {version}, this geosph reads format {FORMAT_VERSION}"),
        });
    }
    let (body, tail) = bytes.split_at(bytes.len() - 4);
    let stored = u32::from_le_bytes(tail.try_into().expect("4 bytes"));
    let mut d = Decoder::new(&body[12..]);
    let head_len = d.len(1).map_err(|e| damaged(format!("truncated ({e})")))?;
    let head = d
        .raw(head_len)
        .map_err(|e| damaged(format!("truncated ({e})")))?;
    let payload_len = d.len(1).map_err(|e| damaged(format!("truncated ({e})")))?;
    let payload = d
        .raw(payload_len)
        .map_err(|e| damaged(format!("truncated ({e})")))?;
    if d.remaining() != 0 {
        return Err(damaged(format!("{} unexpected bytes", d.remaining())));
    }
    if crc32fast::hash(body) != stored {
        return Err(damaged("checksum mismatch".into()));
    }
    let header: Header = Decoder::new(head)
        .get()
        .map_err(|e| damaged(format!("header: {e}")))?;
    Ok(Loaded {
        path: path.to_path_buf(),
        header,
        payload: payload.to_vec(),
    })
}

/// Sets aside a checkpoint that `resume` refused (renamed `*.refused`), so that it is neither
/// tried again nor counted as one of the kept copies.
pub fn set_aside(path: &Path) {
    let mut to = path.as_os_str().to_owned();
    to.push(".refused");
    let _ = std::fs::rename(path, PathBuf::from(to));
}

/// Removes temporary files left by a checkpoint write that was killed.
pub fn remove_temporaries(outdir: &Path) {
    let Ok(entries) = std::fs::read_dir(folder(outdir)) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if name.starts_with(".step_") && name.ends_with(".gsck.tmp") {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// The checkpoint files of `outdir`, newest first.
pub fn candidates(outdir: &Path) -> Vec<PathBuf> {
    let mut all = list(&folder(outdir));
    all.sort_by_key(|(step, _)| std::cmp::Reverse(*step));
    all.into_iter().map(|(_, p)| p).collect()
}

/// Refuses a checkpoint of another geosph version or another case.
pub fn check(c: Loaded, fingerprint: u64) -> Result<Loaded, CheckpointError> {
    let version = env!("CARGO_PKG_VERSION");
    if c.header.geosph_version != version {
        return Err(CheckpointError::Incompatible {
            path: c.path,
            what: format!(
                "written by geosph {}, this is geosph {version}: a restart is exact only with the same version",
                c.header.geosph_version
            ),
        });
    }
    if c.header.case_fingerprint != fingerprint {
        return Err(CheckpointError::Incompatible {
            path: c.path,
            what: "written for another case (the case file, or a file it reads, has changed since the run started)".into(),
        });
    }
    Ok(c)
}

/// Restores `sim`, the stage loop (of a run of `stages` stages) and `observer` from a verified
/// checkpoint, into a model and observers freshly built from the same case.
pub fn restore(
    loaded: &Loaded,
    sim: &mut Simulation,
    stages: usize,
    observer: &mut dyn Observer,
) -> Result<RunProgress, CheckpointError> {
    let damaged = |what: String| CheckpointError::Damaged {
        path: loaded.path.clone(),
        what,
    };
    let mut d = Decoder::new(&loaded.payload);
    sim.restore_state(&mut d)
        .map_err(|e| damaged(format!("model: {e}")))?;
    let progress: RunProgress = d.get().map_err(|e| damaged(format!("stage loop: {e}")))?;
    progress
        .validate(sim, stages)
        .map_err(|e| damaged(e.to_string()))?;
    observer
        .restore_state(&mut d)
        .map_err(|e| CheckpointError::Output(format!("cannot continue the output files: {e}")))?;
    d.finish().map_err(|e| damaged(e.to_string()))?;
    Ok(progress)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header() -> Header {
        Header {
            geosph_version: env!("CARGO_PKG_VERSION").into(),
            case_fingerprint: 42,
            step: 7,
            time: 0.125,
            stage: 1,
            wall_time: 3.0,
        }
    }

    #[test]
    fn every_truncation_and_every_flipped_byte_is_detected() {
        let dir = tempfile_dir("damage");
        let path = dir.join("c.gsck");
        let payload: Vec<u8> = (0..300u32).map(|i| (i * 7 % 251) as u8).collect();
        let good = file_bytes(&header(), &payload);
        std::fs::write(&path, &good).unwrap();
        let back = read(&path).unwrap();
        assert_eq!(back.header, header());
        assert_eq!(back.payload, payload);
        for n in 0..good.len() {
            std::fs::write(&path, &good[..n]).unwrap();
            assert!(read(&path).is_err(), "a file cut at {n} bytes was accepted");
        }
        for k in 0..good.len() {
            let mut bad = good.clone();
            bad[k] ^= 0x01;
            std::fs::write(&path, &bad).unwrap();
            assert!(read(&path).is_err(), "a flip at byte {k} was accepted");
        }
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn another_version_or_case_is_refused_by_name() {
        let dir = tempfile_dir("foreign");
        let path = dir.join("c.gsck");
        let mut h = header();
        h.geosph_version = "0.0.1".into();
        std::fs::write(&path, file_bytes(&h, b"x")).unwrap();
        let e = read(&path).and_then(|c| check(c, 42)).unwrap_err();
        assert!(e.to_string().contains("geosph 0.0.1"), "{e}");
        std::fs::write(&path, file_bytes(&header(), b"x")).unwrap();
        let e = read(&path).and_then(|c| check(c, 43)).unwrap_err();
        assert!(e.to_string().contains("another case"), "{e}");
        let mut future = file_bytes(&header(), b"x");
        future[8] = 9;
        std::fs::write(&path, future).unwrap();
        let e = read(&path).unwrap_err();
        assert!(e.to_string().contains("format 9"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }

    fn tempfile_dir(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("geosph-ck-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }
}
