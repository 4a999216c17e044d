//! Everything the program writes: VTK frames, the diagnostics CSV, all through atomic writes.

pub mod diagnostics;
pub mod run_record;
pub mod vtk;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Counts temporary files, so that their names are unique within a process.
static TEMPORARIES: AtomicU64 = AtomicU64::new(0);

/// Writes a file atomically: the bytes go to a temporary file beside it (`.NAME.PID-N.tmp`, unique
/// to this process and write, so two runs into one folder cannot clobber each other's), are flushed
/// to disk, and the temporary file is renamed over `path`. An interrupted run therefore leaves
/// either the old file or the new one, never a torn one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut tmp: PathBuf = path.to_path_buf();
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let n = TEMPORARIES.fetch_add(1, Ordering::Relaxed);
    tmp.set_file_name(format!(".{name}.{}-{n}.tmp", std::process::id()));
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}
