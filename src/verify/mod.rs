//! Verification support shared by the tests, the convergence suites and `dewsph report`: analytic
//! solutions of the diffusion equation, and static-particle diffusion problems that run one heat
//! (or humidity) operator alone on regular or jittered lattices.

pub mod analytic;
pub mod cavity;
pub mod composite_slab;
pub mod diffusion;
