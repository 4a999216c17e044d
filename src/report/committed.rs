//! The committed raw results (`reports/**/*.csv`) against what the suites compute now.
//!
//! A suite writes its rows under `target/` and then calls [`check_or_refresh`]: by default the
//! committed file must hold the same rows — every text cell equal, every number within
//! [`RELATIVE_TOLERANCE`], every wall-clock column (a name starting with `wall`) and the GPU
//! adapter's name skipped — or the test fails naming the file, the line, the column and both
//! values. With `DEWSPH_REFRESH_REPORTS=1` (what `.ci/refresh-reports` sets) the committed file is
//! replaced instead. So `cargo test` never writes the source tree, and a committed report is never
//! stale.

use std::path::Path;

/// How far a committed number may lie from the recomputed one, relative to the larger magnitude
/// (with `1e-300` absolute below). The CPU results are the same bits on every run with any thread
/// count; this only absorbs a last-place difference in a system maths library's `exp` or `sin`,
/// and is nine orders below the smallest fault the suites guard against (a few per cent).
pub const RELATIVE_TOLERANCE: f64 = 1e-9;

/// The environment variable that turns the check into a refresh.
pub const REFRESH_VAR: &str = "DEWSPH_REFRESH_REPORTS";

/// Whether this run refreshes the committed reports.
pub fn refreshing() -> bool {
    std::env::var(REFRESH_VAR).is_ok_and(|v| v == "1")
}

/// Columns left out of the comparison: wall-clock times, and the adapter a GPU row ran on.
pub fn skipped(column: &str) -> bool {
    column.starts_with("wall") || column == "adapter"
}

/// Writes `rows` as CSV (header first) to `path` under `target/`, making its folder, and returns the
/// bytes, for [`check_or_refresh`] to hold the committed file to.
pub fn write_fresh<R: serde::Serialize>(rows: &[R], path: &Path) -> Result<Vec<u8>, String> {
    let err = |e: String| format!("{}: {e}", path.display());
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).map_err(|e| err(e.to_string()))?;
    }
    let bytes = w.into_inner().map_err(|e| err(e.to_string()))?;
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| err(e.to_string()))?;
    }
    crate::io::write_atomic(path, &bytes).map_err(|e| err(e.to_string()))?;
    Ok(bytes)
}

/// Compares `fresh` (CSV bytes, header first) with the committed file at `committed`, or, when
/// [`refreshing`], writes `fresh` there. Errors say what differs and how to refresh.
pub fn check_or_refresh(committed: &Path, fresh: &[u8]) -> Result<(), String> {
    if refreshing() {
        if let Some(dir) = committed.parent() {
            std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        }
        return crate::io::write_atomic(committed, fresh)
            .map_err(|e| format!("{}: {e}", committed.display()));
    }
    let stale = |what: String| {
        format!(
            "{}: stale committed report: {what}; if the change is intended, refresh the reports \
             with `.ci/refresh-reports` and commit them",
            committed.display()
        )
    };
    let old = std::fs::read(committed).map_err(|e| stale(format!("cannot read it ({e})")))?;
    let read = |bytes: &[u8]| -> Result<Vec<Vec<String>>, String> {
        csv::ReaderBuilder::new()
            .has_headers(false)
            .from_reader(bytes)
            .records()
            .map(|r| {
                r.map(|r| r.iter().map(String::from).collect())
                    .map_err(|e| e.to_string())
            })
            .collect()
    };
    let (old, new) = (read(&old).map_err(&stale)?, read(fresh).map_err(&stale)?);
    if old.first() != new.first() {
        return Err(stale(format!(
            "columns {:?}, now {:?}",
            old.first(),
            new.first()
        )));
    }
    if old.len() != new.len() {
        return Err(stale(format!(
            "{} rows, now {}",
            old.len().saturating_sub(1),
            new.len().saturating_sub(1)
        )));
    }
    let Some(header) = new.first() else {
        return Ok(());
    };
    for (line, (a, b)) in old.iter().zip(&new).enumerate().skip(1) {
        for (c, name) in header.iter().enumerate() {
            let (x, y) = (&a[c], &b[c]);
            if skipped(name) || x == y || same_number(x, y) {
                continue;
            }
            return Err(stale(format!(
                "line {}: column `{name}`: committed `{x}`, now `{y}`",
                line + 1
            )));
        }
    }
    Ok(())
}

/// Two cells that parse as numbers within [`RELATIVE_TOLERANCE`] (NaN equals NaN: a run that
/// blew up is recorded as such).
fn same_number(x: &str, y: &str) -> bool {
    match (x.parse::<f64>(), y.parse::<f64>()) {
        (Ok(a), Ok(b)) if a.is_nan() && b.is_nan() => true,
        (Ok(a), Ok(b)) => (a - b).abs() <= RELATIVE_TOLERANCE * a.abs().max(b.abs()).max(1e-300),
        _ => false,
    }
}
