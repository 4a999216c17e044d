//! Helpers shared by the integration tests: lattices, jitter, a tiny deterministic generator.
#![allow(dead_code)]

use dewsph::particles::Vector;

/// Points `origin + (k + ½) dx` of an `n^D` lattice.
pub fn lattice<const D: usize>(n: usize, dx: f64, origin: f64) -> Vec<Vector<D>> {
    let total = n.pow(D as u32);
    (0..total)
        .map(|lin| {
            let mut rest = lin;
            let mut x = Vector::<D>::zeros();
            for k in 0..D {
                x[k] = origin + ((rest % n) as f64 + 0.5) * dx;
                rest /= n;
            }
            x
        })
        .collect()
}

/// SplitMix64: a small, fixed, well-mixed generator so tests need no RNG crate.
pub struct SplitMix(pub u64);

impl SplitMix {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [-1, 1).
    pub fn symmetric(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

use dewsph::backend::cpu::CpuBackend;
use dewsph::particles::Particles;
use dewsph::pipeline::Simulation;
use dewsph::run::cpu_config;
use dewsph::scene::Scene;

/// Parses a scene given as TOML text (panics with the error: test scenes are valid).
pub fn scene(text: &str) -> Scene {
    Scene::from_str(text, "test scene").unwrap_or_else(|e| panic!("{e}"))
}

/// A CPU simulation of `scene` starting from `particles`.
pub fn simulation<const D: usize>(scene: &Scene, particles: Particles<D>) -> Simulation<D, CpuBackend<D>> {
    Simulation::new(scene, CpuBackend::new(cpu_config::<D>(scene), particles))
}
