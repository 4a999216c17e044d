//! # dewsph
//!
//! A verification-first SPH code for vapour condensing on cold surfaces, after Zhang et al., "Robust
//! Gas Condensation Simulation with SPH based on Heat Transfer" (Pacific Graphics 2017).
//!
//! ## Paper equation → module → test
//!
//! | paper | module | verified by |
//! |---|---|---|
//! | kernels (§5, `W`, `∇W`, `∇²W`) | [`kernel`] | `tests/kernel_properties.rs` (moments, quadrature, finite differences), `tests/pair_batches.rs` (the batch forms and the pair walk, bit for bit), `convergence/kernel_moments.rs` (observed order) |
//! | neighbour search | [`neighbor`] | `tests/neighbor_search.rs` (brute-force oracle, proptest) |
//! | WCSPH flow, solid boundaries | [`physics::fluid`] | `tests/fluid.rs` (hydrostatic column, momentum in a periodic box), `convergence/dam_break.rs` (a water column's collapse against Martin & Moyce 1952 and Koshizuka & Oka 1996) |
//! | implicit pressure (IISPH), particle shifting | [`physics::iisph`], [`physics::shifting`] | `tests/iisph.rs` (divergence, adjoint, solve, correction per flow step, no walls), `tests/iisph_runs.rs` (heated box, threads, totals, guard), `tests/shifting.rs` (evens out a jittered lattice, carry), `convergence/taylor_green.rs` (Taylor–Green vortex: viscous decay order, both solvers against the exact field), `convergence/cavity.rs` |
//! | Eq. 1 rest density, Eq. 2 buoyancy | [`physics::convection`] | `tests/fluid.rs` (warm blob rises, cold sinks), `tests/scenes.rs` (singularities rejected) |
//! | Eq. 10 heat, Cleary–Monaghan, `∇²W` form | [`physics::heat`] | `tests/heat.rs` (diffusive sign, matrix = rate pass, energy), `convergence/heat.rs` (analytic cases, orders), `convergence/heat_stability.rs` (spectra, Euler blow-up at 2/λ, robustness) |
//! | implicit conduction (θ-method) | [`physics::heat::implicit`] | `convergence/heat_work_precision.rs` (temporal orders against the exact semi-discrete solution) |
//! | Eq. 11 ambient substitution | [`physics::heat::ambient`] | `tests/heat.rs` (exponential relaxation), `convergence/heat_substitution.rs` (Robin/Dirichlet half-space, full-domain runs) |
//! | Eq. 12 humidity (three kernels, Brookshaw form) | [`physics::humidity`] | `convergence/humidity.rs` (Fick solutions, mass, maximum principle) |
//! | Eq. 7 Clausius–Clapeyron, Eq. 8–9 Magnus, dew point | [`physics::phase`] | `tests/phase.rs` (IAPWS-95 table, RK4 integration, round trips), `convergence/phase.rs` (error table) |
//! | condensation, vapour/liquid bookkeeping, Fig. 4 | [`physics::phase::phase_pass`], [`backend::cpu`] | `tests/phase.rs` (conservation over a run), `convergence/phase.rs` (onset against RH) |
//! | Section 6 height map, drops, Eq. 13 | [`surface`] | `tests/surface.rs` (mass over a long run, seed, threshold, merging, run-off, PNGs), `tests/pipeline.rs` (default scene accounting) |
//! | Eq. 14 Rodrigues | [`surface::rodrigues`] | `tests/rodrigues.rs` (proptest against nalgebra, θ near 0 and π, nearly parallel axes) |
//! | GPU back end, every pass, f32 and f64 | `backend::gpu` (feature `gpu`) | `tests/gpu/` (`*_should_match_reference`, stated tolerance, whole-run invariants, lavapipe in CI) |
//! | adaptive time step | [`pipeline::timestep`] | `tests/pipeline.rs` |
//!
//! ## Conventions
//! SI units, temperatures in °C as the paper uses them; `h` is the smoothing length and every kernel
//! has support `2h` ([`kernel`]). `r_ij = x_i - x_j`.

pub mod backend;
pub mod checkpoint;
pub mod domain;
pub mod health;
pub mod io;
pub mod kernel;
pub mod neighbor;
pub mod paper;
pub mod particles;
pub mod physics;
pub mod pipeline;
pub mod report;
pub mod rng;
pub mod run;
pub mod scene;
pub mod surface;
pub mod verify;
