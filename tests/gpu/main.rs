//! The wgpu back end against the CPU reference, pass by pass, on identical inputs (a jittered 3D
//! lattice of air with a solid wall, and a random periodic cloud), within the tolerance stated in
//! `backend::gpu`: `|g - c| ≤ 8 u (n_i + 4 L/h) B_i`, `u` the unit roundoff.
//!
//! Every pass runs through the one GPU back end, `GpuBackend`, built on a chosen state and stepped
//! one pass at a time; its read-backs give the pass's output. Without any adapter these tests say
//! that they were skipped and why; with `DEWSPH_REQUIRE_GPU=1` (set by `.ci/run`, which installs
//! Mesa's lavapipe) a missing adapter, or a missing f64 one, fails them. They run one at a time (a
//! lock), as GPU tests should. Their agreement rows go under `target/tmp/reports/gpu/`, and the
//! committed `reports/gpu/agreement_*.csv` are held to them (`harness::write`).

#![cfg(feature = "gpu")]

mod harness;
mod passes;
mod runs;
mod scene_passes;
