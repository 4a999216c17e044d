//! `run.json`: what made a run's outputs — the version, the scene (its hash), the threads, the back
//! end and precision, when it started and ended, and where its time went (per pass) and which
//! limit bound its steps. Written at the start (with no end) and again at the end.

use serde::Serialize;

/// The record of one run.
#[derive(Clone, Debug, Serialize)]
pub struct RunRecord {
    /// `dewsph` version that ran it.
    pub dewsph_version: String,
    /// The scene's name.
    pub scene: String,
    /// FNV-1a hash of the scene's text (16 hex digits).
    pub scene_hash: String,
    /// Worker threads.
    pub threads: usize,
    /// `cpu` or `gpu`.
    pub backend: String,
    /// `f64` (the CPU back end, or the GPU in f64) or `f32`.
    pub precision: String,
    /// Steps asked for.
    pub steps: u64,
    /// Start, seconds since the Unix epoch.
    pub start_unix_s: f64,
    /// End, seconds since the Unix epoch (absent while the run goes on, or if it stopped early).
    pub end_unix_s: Option<f64>,
    /// Steps taken.
    pub steps_taken: u64,
    /// Simulated time reached, s.
    pub simulated_s: f64,
    /// Calls and wall time of each pass.
    pub passes: Vec<PassRecord>,
    /// Steps each time-step limit bound.
    pub limits: Vec<LimitRecord>,
}

/// One pass's calls and wall time.
#[derive(Clone, Debug, Serialize)]
pub struct PassRecord {
    /// The pass (`neighbors`, `density`, ...).
    pub pass: String,
    /// Times it ran.
    pub calls: u64,
    /// Wall time spent in it, s.
    pub wall_s: f64,
}

/// How many steps one time-step limit bound.
#[derive(Clone, Debug, Serialize)]
pub struct LimitRecord {
    /// The limit (`cfl`, `force`, ...).
    pub limit: String,
    /// Steps it bound.
    pub steps: u64,
}

/// Seconds since the Unix epoch, now.
pub fn now_unix_s() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

impl RunRecord {
    /// The JSON text, pretty-printed.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a run record serialises") + "\n"
    }
}
