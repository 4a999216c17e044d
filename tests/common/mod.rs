//! Helpers shared by the integration tests: lattices, scenes and simulations from text, and the
//! surface tests' set-up (`surface`) and the implicit solver's (`iisph`).
#![allow(dead_code)]

pub mod iisph;
pub mod surface;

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

#[allow(unused_imports)]
pub use dewsph::rng::SplitMix;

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
pub fn simulation<const D: usize>(
    scene: &Scene,
    particles: Particles<D>,
) -> Simulation<D, CpuBackend<D>> {
    Simulation::new(scene, CpuBackend::new(cpu_config::<D>(scene), particles))
}

/// `f` run on a thread pool of its own with `threads` workers.
pub fn with_threads<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

/// Every file under `dir`, as (path relative to `dir`, bytes), sorted by path.
pub fn files_under(dir: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push((
                    p.strip_prefix(dir).unwrap().display().to_string(),
                    std::fs::read(&p).unwrap(),
                ));
            }
        }
    }
    out.sort();
    out
}
