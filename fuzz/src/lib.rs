//! Helpers shared by the fuzz targets in `fuzz_targets/`.
//!
//! The dump readers take paths (`FrameReader::open`, `DumpSeries::open`, `sniff_header`), so
//! each input is written to a scratch file first: in `$RCA_FUZZ_TMP`, else `/dev/shm`, else
//! the system temporary directory. The file name carries the process id, so parallel fuzzing
//! processes (`-fork`, `-jobs`) do not share files.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use rca_dump::{DumpError, DumpSeries, RawFrame};

/// Most frames read from one input (each frame is parsed, so this bounds the time per input).
pub const MAX_FRAMES: usize = 64;

fn scratch_dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        if let Some(d) = std::env::var_os("RCA_FUZZ_TMP") {
            return PathBuf::from(d);
        }
        let shm = Path::new("/dev/shm");
        if shm.is_dir() {
            shm.to_path_buf()
        } else {
            std::env::temp_dir()
        }
    })
}

/// Writes `bytes` to this process's scratch file `name` and returns its path.
pub fn scratch_file(name: &str, bytes: &[u8]) -> PathBuf {
    let path = scratch_dir().join(format!("rca-fuzz-{}-{name}", std::process::id()));
    std::fs::write(&path, bytes).expect("cannot write the fuzz scratch file");
    path
}

/// Renders an error, as the CLI would (exercises every `Display` arm).
pub fn render(e: &DumpError) {
    let msg = e.to_string();
    assert!(!msg.is_empty());
    let _ = e.is_truncated();
}

/// Reads the frames of `files` through `DumpSeries` (at most [`MAX_FRAMES`]) and calls `f` on
/// each, with whether the series says it is the last. Errors are rendered and end the series.
pub fn for_frames(files: Vec<PathBuf>, mut f: impl FnMut(&RawFrame, bool)) {
    let mut series = match DumpSeries::open(files) {
        Ok(s) => s,
        Err(e) => return render(&e),
    };
    let mut prev = None;
    for _ in 0..MAX_FRAMES {
        match series.next_frame() {
            Ok(Some((raw, last))) => {
                // DumpSeries promises strictly increasing timesteps.
                if let Some(p) = prev {
                    assert!(raw.timestep > p, "timesteps {p} then {}", raw.timestep);
                }
                prev = Some(raw.timestep);
                // A text frame starts at its marker; a VTK frame is its whole file.
                assert!(
                    raw.format == rca_dump::FrameFormat::Vtk
                        || raw.bytes.starts_with(b"ITEM: TIMESTEP")
                );
                f(&raw, last);
                if last {
                    assert!(matches!(series.next_frame(), Ok(None)));
                    return;
                }
            }
            Ok(None) => return,
            Err(e) => return render(&e),
        }
    }
}
