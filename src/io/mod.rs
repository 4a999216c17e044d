//! Everything the program writes: VTK frames, the diagnostics CSV, all through atomic writes.

pub mod diagnostics;
pub mod vtk;

use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes a file atomically: the bytes go to `NAME.tmp` beside it, are flushed to disk, and the
/// temporary file is renamed over `path`. An interrupted run therefore leaves either the old file or
/// the new one, never a torn one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut tmp: PathBuf = path.to_path_buf();
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    tmp.set_file_name(format!(".{name}.tmp"));
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}
