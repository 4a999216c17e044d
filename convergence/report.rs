//! Rows of the convergence CSV files and the observed order.

use std::path::Path;

use serde::Serialize;

/// One run of one case at one resolution; the columns of every `reports/*/convergence.csv`.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    pub suite: String,
    pub case: String,
    pub scheme: String,
    pub layout: String,
    pub dim: usize,
    /// Particles per side (per unit length of the case's domain).
    pub n: usize,
    pub h_over_dx: f64,
    pub dt_s: f64,
    pub t_end_s: f64,
    pub error_l2: f64,
    pub error_linf: f64,
    /// Order observed against the previous (coarser) row of the same case; empty for the first.
    pub observed_order: Option<f64>,
    pub wall_s: f64,
    /// How the sequence behaves: `converges`, `converges_slowly`, `stalls`, `max_principle_violated`,
    /// `blew_up` (see [`classify`]); empty where not classified.
    pub outcome: String,
    /// Largest excursion outside the initial range of values, over that range's width (0 for a
    /// scheme that keeps the maximum principle).
    pub overshoot: f64,
}

/// Classifies a sequence of runs of one case: blow-up first, then the maximum principle (an
/// overshoot above 1e-6 of the range), then the last observed order.
pub fn classify(rows: &[Row], blew_up: bool) -> &'static str {
    if blew_up {
        return "blew_up";
    }
    if rows.iter().any(|r| r.overshoot > 1e-6) {
        return "max_principle_violated";
    }
    match rows.last().and_then(|r| r.observed_order) {
        Some(p) if p >= 1.5 => "converges",
        Some(p) if p >= 0.5 => "converges_slowly",
        _ => "stalls",
    }
}

/// Observed orders between successive resolutions: `log(e_i/e_{i+1}) / log(n_{i+1}/n_i)`.
pub fn observed_orders(n: &[usize], err: &[f64]) -> Vec<f64> {
    n.windows(2)
        .zip(err.windows(2))
        .map(|(n, e)| (e[0] / e[1]).ln() / (n[1] as f64 / n[0] as f64).ln())
        .collect()
}

/// Fills `observed_order` of rows that form one sequence of resolutions.
pub fn with_orders(mut rows: Vec<Row>) -> Vec<Row> {
    let n: Vec<usize> = rows.iter().map(|r| r.n).collect();
    let e: Vec<f64> = rows.iter().map(|r| r.error_l2).collect();
    for (k, p) in observed_orders(&n, &e).into_iter().enumerate() {
        rows[k + 1].observed_order = Some(p);
    }
    rows
}

/// Whether the full sweep was asked for.
pub fn full() -> bool {
    std::env::var("DEWSPH_FULL").is_ok_and(|v| v == "1")
}

/// Records `rows` as `reports/<suite>/<file>` (see [`write_rows`]).
pub fn write(suite_dir: &str, file: &str, rows: &[Row]) {
    write_rows(suite_dir, file, rows)
}

/// Writes any serialisable rows to `target/.../reports/<suite>/<file>`, then holds the committed
/// `reports/<suite>/<file>` to them (`dewsph::report::committed`): the test fails if the committed
/// file is stale, and `DEWSPH_REFRESH_REPORTS=1` replaces it instead. The full sweep
/// (`DEWSPH_FULL=1`) is too long for CI: only its `*_full.csv` files are checked or refreshed (by
/// `.ci/check-full-sweep`, outside CI), and a refresh records the command and commit that made
/// them beside them (`*_full.provenance`).
pub fn write_rows<R: Serialize>(suite_dir: &str, file: &str, rows: &[R]) {
    record(suite_dir, file, rows, file.ends_with("_full.csv"))
}

/// As [`write_rows`] for a table only the full sweep computes whole, whatever its name (the CI
/// run of its suite checks the rows it computes itself).
pub fn write_full<R: Serialize>(suite_dir: &str, file: &str, rows: &[R]) {
    record(suite_dir, file, rows, true)
}

fn record<R: Serialize>(suite_dir: &str, file: &str, rows: &[R], is_full_file: bool) {
    let fresh = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("reports")
        .join(suite_dir)
        .join(file);
    let bytes =
        dewsph::report::committed::write_fresh(rows, &fresh).unwrap_or_else(|e| panic!("{e}"));
    if full() != is_full_file {
        return;
    }
    let committed = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("reports")
        .join(suite_dir)
        .join(file);
    if let Err(e) = dewsph::report::committed::check_or_refresh(&committed, &bytes) {
        panic!("{e}");
    }
    if is_full_file && dewsph::report::committed::refreshing() {
        let commit = std::process::Command::new("git")
            .args(["rev-parse", "HEAD"])
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .ok()
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
            .unwrap_or_default();
        let note = format!(
            "command = \"DEWSPH_FULL=1 DEWSPH_REFRESH_REPORTS=1 cargo test --release --test convergence\"\n\
             commit = \"{commit}\"\n\
             check = \".ci/check-full-sweep\"\n"
        );
        let path = committed.with_extension("provenance");
        dewsph::io::write_atomic(&path, note.as_bytes()).unwrap();
    }
}

/// Runs `f` on the worker threads of a rayon pool, so that the passes' parallel loops run inline
/// instead of being injected into the global pool from the test thread, which costs a wake-up per
/// loop (it dominated small scenes: 3× slower).
pub fn in_pool<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    rayon::ThreadPoolBuilder::new()
        .build()
        .expect("a rayon pool")
        .install(f)
}
