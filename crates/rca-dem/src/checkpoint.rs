//! Checkpoints: a run's whole state at the end of a step, so that a run stopped (killed, out
//! of time) goes on from its last checkpoint with `--resume` and writes the same bytes an
//! uninterrupted run would, or a finished run is continued to a longer `--time`.
//!
//! The file `OUT/dem_checkpoint.bin`: a magic line, the format number (u32, little endian),
//! the state in postcard's encoding of [`Checkpoint`], and the CRC-32 of that encoding
//! (u32, little endian). It is written to a temporary file, synced and renamed over the old
//! one, so a run killed while writing leaves the previous checkpoint whole.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::engine::EngineState;
use crate::error::DemError;
use crate::sim::{DemConfig, Summary};

/// The checkpoint's file name in the output directory.
pub const FILE: &str = "dem_checkpoint.bin";
const MAGIC: &[u8] = b"rca dem checkpoint\n";
/// Bumped whenever [`Checkpoint`] or what it holds changes shape.
const FORMAT: u32 = 4;

/// The build that writes and reads checkpoints: the crate version and a digest of the
/// sources that shape a trajectory (see `build.rs`). Another build may sum forces in another
/// order (a new cell order did, in f3b4ffe), so its continuation would not be the
/// uninterrupted run's bytes.
pub(crate) fn build_id() -> String {
    format!(
        "rca-dem {} (sources {})",
        env!("CARGO_PKG_VERSION"),
        env!("RCA_DEM_SOURCE_DIGEST")
    )
}

/// What the schedule and the logs have done so far (the rest of a run is rebuilt from GEN
/// and the options).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(crate) struct RunState {
    /// Prefill batches done.
    pub batches_done: u64,
    /// Id of the next inserted particle.
    pub next_id: u32,
    /// Counts so far.
    pub sum: Summary,
    /// `log.furnace` and `dem_log.csv` so far.
    pub thermo: String,
    pub csv: String,
    /// Σ particles over the steps done.
    pub particle_steps: u64,
    /// Wall-clock time of the stepping loops so far, s.
    pub wall_s: f64,
}

/// A run's state (see the module docs).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(crate) struct Checkpoint {
    /// [`build_id`] of the build that wrote it.
    pub build: String,
    /// What the run read of GEN: (file relative to GEN, bytes, CRC-32), see [`gen_digest`].
    pub gen_files: Vec<(String, u64, u32)>,
    /// The options that shape the trajectory, as (name, value) (see [`options`]).
    pub options: Vec<(String, String)>,
    /// The run's `--time`, s: its schedule (prefill end, consumption start) follows from it
    /// and the options, and a run cut short inside the prefill had another schedule than its
    /// continuation.
    pub time_s: f64,
    pub engine: EngineState,
    pub run: RunState,
}

/// The options of `cfg` a continuation must share, named as on the command line (the rest
/// of [`DemConfig`]'s fields by their names); `--time`, `--threads`, `--checkpoint-every`
/// and the progress display may change.
pub(crate) fn options(cfg: &DemConfig) -> Vec<(String, String)> {
    let f = |x: f64| format!("{x:?}");
    [
        ("--seed", cfg.seed.to_string()),
        ("--no-dumps", cfg.no_dumps.to_string()),
        ("--dump-every", f(cfg.dump_every)),
        ("--prefill", f(cfg.prefill)),
        ("--consume-start", f(cfg.consume_start)),
        (
            "--rolling-friction",
            cfg.rolling_friction.map_or("off".into(), f),
        ),
        ("prefill_dt", f(cfg.prefill_dt)),
        ("consume_every", cfg.consume_every.to_string()),
        ("feed_dt", f(cfg.feed_dt)),
        ("feed_h", f(cfg.feed_h)),
        ("feed_fraction", f(cfg.feed_fraction)),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect()
}

fn damaged(path: &Path, why: impl std::fmt::Display) -> DemError {
    DemError::Checkpoint {
        path: path.to_path_buf(),
        why: why.to_string(),
    }
}

/// The files of `gen_dir` a run reads (`case.toml`, `scene.toml`, `materials.liggghts`,
/// `meshes/*`), each as (path relative to GEN, bytes, CRC-32): a continuation must read the
/// same.
pub(crate) fn gen_digest(gen_dir: &Path) -> Result<Vec<(String, u64, u32)>, DemError> {
    let mut files: Vec<PathBuf> = ["case.toml", "scene.toml", "materials.liggghts"]
        .iter()
        .map(|f| gen_dir.join(f))
        .collect();
    let meshes = gen_dir.join("meshes");
    if meshes.is_dir() {
        let mut m: Vec<PathBuf> = std::fs::read_dir(&meshes)
            .map_err(DemError::io(&meshes))?
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.is_file())
            .collect();
        m.sort();
        files.extend(m);
    }
    files
        .iter()
        .filter(|p| p.is_file())
        .map(|p| {
            let bytes = std::fs::read(p).map_err(DemError::io(p))?;
            let name = p
                .strip_prefix(gen_dir)
                .unwrap_or(p)
                .to_string_lossy()
                .into_owned();
            Ok((name, bytes.len() as u64, crc32fast::hash(&bytes)))
        })
        .collect()
}

/// The first file of GEN that differs between the checkpoint's digest `was` and `now`.
pub(crate) fn gen_change(was: &[(String, u64, u32)], now: &[(String, u64, u32)]) -> Option<String> {
    now.iter()
        .find(|f| !was.contains(f))
        .or_else(|| was.iter().find(|f| !now.contains(f)))
        .map(|f| f.0.clone())
}

/// Writes `ck` to `dir/FILE` (through a temporary file renamed over it, then the directory
/// synced, so the rename is on disk; a failed write leaves no temporary file).
pub(crate) fn save(dir: &Path, ck: &Checkpoint) -> Result<PathBuf, DemError> {
    let path = dir.join(FILE);
    let tmp = dir.join(format!("{FILE}.tmp"));
    let body = postcard::to_stdvec(ck).map_err(|e| damaged(&path, e))?;
    let write = || -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(MAGIC)?;
        f.write_all(&FORMAT.to_le_bytes())?;
        f.write_all(&body)?;
        f.write_all(&crc32fast::hash(&body).to_le_bytes())?;
        f.sync_all()?;
        std::fs::rename(&tmp, &path)?;
        std::fs::File::open(dir)?.sync_all()
    };
    write().map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        DemError::Io {
            path: path.clone(),
            source: e,
        }
    })?;
    Ok(path)
}

/// Reads `dir/FILE`: refused if it is not a checkpoint, of another format, damaged
/// (checksum) or cut short.
pub(crate) fn load(dir: &Path) -> Result<Checkpoint, DemError> {
    let path = dir.join(FILE);
    let bytes = std::fs::read(&path).map_err(DemError::io(&path))?;
    let Some(rest) = bytes.strip_prefix(MAGIC) else {
        return Err(damaged(&path, "not an rca dem checkpoint"));
    };
    if rest.len() < 8 {
        return Err(damaged(&path, "cut short"));
    }
    let (head, rest) = rest.split_at(4);
    let format = u32::from_le_bytes([head[0], head[1], head[2], head[3]]);
    if format != FORMAT {
        return Err(damaged(
            &path,
            format!(
                "checkpoint format {format}; this build reads format {FORMAT} (resume with the build that wrote it)"
            ),
        ));
    }
    let (body, crc) = rest.split_at(rest.len() - 4);
    if crc32fast::hash(body).to_le_bytes() != crc {
        return Err(damaged(
            &path,
            "damaged (its checksum does not match; cut short or changed)",
        ));
    }
    postcard::from_bytes(body).map_err(|e| damaged(&path, format!("unreadable: {e}")))
}

/// What differs between the checkpoint's options and `now`'s, as "name: was → now" items.
pub(crate) fn option_changes(was: &[(String, String)], now: &[(String, String)]) -> Vec<String> {
    now.iter()
        .map(|(k, v)| {
            let old = was
                .iter()
                .find(|(kk, _)| kk == k)
                .map(|(_, vv)| vv.as_str());
            (k, old, v)
        })
        .filter(|(_, old, v)| *old != Some(v.as_str()))
        .map(|(k, old, v)| format!("{k} {} → {v}", old.unwrap_or("(absent)")))
        .collect()
}
