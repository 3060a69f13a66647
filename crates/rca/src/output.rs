//! Where a run's rows go, and what becomes of the file when the run ends: one path for one
//! process and for every MPI rank, so that nothing finished is lost either way.
//!
//! A regular file is written as `FILE.partial` and renamed over `FILE` when the run ends,
//! also after an error or Ctrl-C (the finished rows are a valid CSV); a failed run that wrote
//! no row leaves an earlier `FILE` alone. A device, a pipe or a symlink is written as it is
//! (renaming over it would replace it), and so is a file being followed (`--follow` writes
//! rows as frames finish) or resumed (`--resume` appends to it).

use std::io::{BufRead, Seek, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

/// An open output.
pub(crate) struct Output {
    /// Where the rows are written.
    pub writer: Box<dyn Write + Send>,
    /// `(FILE.partial, FILE)` to rename at the end.
    rename: Option<(PathBuf, PathBuf)>,
}

impl Output {
    /// Nothing kept (the MPI ranks other than 0).
    #[cfg_attr(not(feature = "mpi"), allow(dead_code))]
    pub fn sink() -> Output {
        Output {
            writer: Box::new(std::io::sink()),
            rename: None,
        }
    }

    /// Stdout when `path` is `None`; else `path`, through `FILE.partial` unless `direct` (rows
    /// must reach the file as they are written) or `path` is not a regular file.
    pub fn create(path: Option<&Path>, direct: bool) -> Result<Output> {
        let Some(path) = path else {
            return Ok(Output {
                writer: Box::new(std::io::stdout()),
                rename: None,
            });
        };
        if direct || !is_regular(path) {
            let f = std::fs::File::create(path)
                .with_context(|| format!("creating {}", path.display()))?;
            return Ok(Output {
                writer: Box::new(f),
                rename: None,
            });
        }
        let tmp = partial_path(path);
        let f =
            std::fs::File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        Ok(Output {
            writer: Box::new(f),
            rename: Some((tmp, path.to_path_buf())),
        })
    }

    /// `path` kept up to `len_bytes` and appended to (`--resume`), or emptied when
    /// `len_bytes` is `None` (nothing usable in it).
    pub fn append(path: &Path, len_bytes: Option<u64>) -> Result<Output> {
        let mut file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .open(path)
            .with_context(|| format!("opening {}", path.display()))?;
        file.set_len(len_bytes.unwrap_or(0))
            .with_context(|| format!("truncating {}", path.display()))?;
        file.seek(std::io::SeekFrom::End(0))
            .with_context(|| format!("seeking in {}", path.display()))?;
        Ok(Output {
            writer: Box::new(file),
            rename: None,
        })
    }

    /// Closes the output; renames `FILE.partial` over `FILE` (`ok`: the run succeeded).
    pub fn finish(self, ok: bool) -> Result<()> {
        drop(self.writer);
        match self.rename {
            Some((tmp, path)) => finish_partial(&tmp, &path, ok),
            None => Ok(()),
        }
    }
}

/// `FILE.partial`.
pub(crate) fn partial_path(path: &Path) -> PathBuf {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".partial");
    PathBuf::from(tmp)
}

/// Whether `path` is a regular file or does not exist (not a device, pipe or symlink).
pub(crate) fn is_regular(path: &Path) -> bool {
    std::fs::symlink_metadata(path).map_or(true, |m| m.file_type().is_file())
}

/// A run killed before it could rename left its rows in `FILE.partial`: they are the latest,
/// so `--resume` takes them up first. Returns whether it did.
pub(crate) fn take_up_partial(path: &Path) -> Result<bool> {
    let tmp = partial_path(path);
    if is_regular(&tmp) && std::fs::metadata(&tmp).is_ok_and(|m| m.len() > 0) {
        std::fs::rename(&tmp, path)
            .with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))?;
        return Ok(true);
    }
    Ok(false)
}

/// Moves the finished rows of `tmp` to `path`: a valid CSV of the finished frames, whatever
/// happened — except when a failed run wrote no row, which leaves an earlier `path` alone.
fn finish_partial(tmp: &Path, path: &Path, ok: bool) -> Result<()> {
    if !ok {
        let rows = std::fs::File::open(tmp)
            .map(|f| std::io::BufReader::new(f).lines().take(2).count())
            .unwrap_or(0);
        if rows <= 1 {
            let _ = std::fs::remove_file(tmp);
            return Ok(());
        }
    }
    std::fs::rename(tmp, path)
        .with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))
}
