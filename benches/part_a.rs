//! Part A of the paper's Table 1 on the CPU back end: the full step of a flowing, conducting,
//! humid scene, and each of its passes alone, at the paper's sizes. The scene is
//! `benches/part_a_100k.toml` (a 0.47 m cube of air at 1 cm spacing, 103,823 air and 13,254 wall
//! particles, h = 1.3 Δx, flow + Cleary–Monaghan heat + Brookshaw humidity + phase); the 200k case
//! doubles its extent along x. Run with `cargo bench --bench part_a`; criterion prints the median
//! of each (10 samples). The paper's Part A takes 36 ms (100k) and 72 ms (200k) on a GTX 960.

use criterion::{Criterion, SamplingMode, criterion_group, criterion_main};
use dewsph::backend::Backend;
use dewsph::backend::cpu::CpuBackend;
use dewsph::pipeline::Simulation;
use dewsph::run::cpu_config;
use dewsph::scene::Scene;

const SCENE: &str = include_str!("part_a_100k.toml");

/// The scene's text under the implicit solver at a density tolerance.
fn implicit(text: &str, tolerance: f64) -> String {
    text.replace(
        "body_force = \"boussinesq\"",
        &format!(
            "body_force = \"boussinesq\"\npressure_solver = \"iisph\"\ndensity_tolerance = {tolerance}"
        ),
    )
}

/// The scene's text with its 5 ms cap on the step lifted, so that the implicit solver runs at the
/// step the flow and its diffusion allow (about 11.7 ms, bound by the diffusion).
fn at_flow_step(text: &str) -> String {
    assert!(text.contains("max_time_step_s = 0.005"));
    text.replace("max_time_step_s = 0.005", "max_time_step_s = 1.0")
}

/// The implicit scene's text with the density error corrected per flow step
/// (`fluid.density_correction`), spread over `k` of them: at `k` = 1 it changes only steps
/// shorter than the flow's.
fn per_flow_step(text: &str, k: u32) -> String {
    assert!(text.contains("pressure_solver = \"iisph\"\n"));
    text.replace(
        "pressure_solver = \"iisph\"\n",
        &format!(
            "pressure_solver = \"iisph\"\ndensity_correction = \"per_flow_step\"\ndensity_correction_flow_steps = {k}\n"
        ),
    )
}

/// The scene's text with each step's conduction and vapour diffusion in up to `k` sub-steps
/// (`time.max_diffusion_substeps`), so that at the flow's step the diffusion no longer bounds it.
fn in_substeps(text: &str, k: u32) -> String {
    assert!(text.contains("output_every_steps = 1000\n"));
    text.replace(
        "output_every_steps = 1000\n",
        &format!("output_every_steps = 1000\nmax_diffusion_substeps = {k}\n"),
    )
}

/// The scene's text with each solve's density held at the moved positions
/// (`fluid.density_prediction`) and every air particle's predicted error within `limit`
/// (`fluid.max_particle_density_error`).
fn at_moved_positions(text: &str, limit: f64) -> String {
    assert!(text.contains("pressure_solver = \"iisph\"\n"));
    text.replace(
        "pressure_solver = \"iisph\"\n",
        &format!(
            "pressure_solver = \"iisph\"\ndensity_prediction = \"at_moved_positions\"\nmax_particle_density_error = {limit}\n"
        ),
    )
}

/// The 100k scene, or the 200k one (the box and its blocks twice as long along x).
fn scene(double: bool) -> Scene {
    let text = if double {
        SCENE
            .replace("max_m = [0.47, 0.47, 0.47]", "max_m = [0.94, 0.47, 0.47]")
            .replace("max_m = [0.47, 0.47, 0.0]", "max_m = [0.94, 0.47, 0.0]")
            .replace(
                "min_m = [0.0, 0.0, 0.47]\nmax_m = [0.47, 0.47, 0.50]",
                "min_m = [0.0, 0.0, 0.47]\nmax_m = [0.94, 0.47, 0.50]",
            )
            .replace("name = \"part_a_100k\"", "name = \"part_a_200k\"")
    } else {
        SCENE.to_string()
    };
    Scene::from_str(&text, "part_a").unwrap_or_else(|e| panic!("{e}"))
}

fn bench(c: &mut Criterion) {
    for double in [false, true] {
        let sc = scene(double);
        let (air, solid) = sc.particle_counts();
        let label = if double { "200k" } else { "100k" };
        eprintln!("part A {label}: {air} air + {solid} wall particles");
        let mut sim = Simulation::new(&sc, CpuBackend::new(cpu_config::<3>(&sc), sc.build::<3>()));
        // A few steps first, so the particles have moved off the lattice as in a run.
        for _ in 0..3 {
            sim.advance().unwrap();
        }
        if !double {
            // The process's peak resident memory so far: the 100k scene built and stepped, no
            // frame written (the 200k scene comes after, so only the first reading is its own).
            let (narrow, blocks) = sim.backend.neighbor_list().narrow_blocks();
            eprintln!("part A {label}: {narrow} of {blocks} neighbour-list blocks in 16 bits");
            if let Some(kb) = peak_resident_kb() {
                eprintln!(
                    "part A {label}: peak resident memory {:.1} MB, {:.0} B per particle",
                    kb as f64 / 1024.0,
                    kb as f64 * 1024.0 / (air + solid) as f64
                );
            }
        }
        let mut g = c.benchmark_group(format!("part_a_{label}"));
        g.sample_size(10);
        g.bench_function("step", |b| b.iter(|| sim.advance().unwrap()));
        // The step's median over this step is the wall time per simulated second.
        eprintln!(
            "part A {label}: weakly compressible step {:.3e} s",
            sim.last.map_or(0.0, |l| l.dt_s)
        );
        let t = sim.time_s;
        // The force pass alone: a back end of the same particles whose force pass does not walk
        // the transport too.
        let mut cfg = cpu_config::<3>(&sc);
        cfg.fuse_forces = false;
        let mut apart = CpuBackend::new(cfg, sim.backend.particles().clone());
        apart.neighbors(false);
        apart.density(t);
        g.bench_function("forces", |bn| bn.iter(|| apart.forces()));
        drop(apart);
        let b = &mut sim.backend;
        g.bench_function("neighbors", |bn| bn.iter(|| b.neighbors(false)));
        g.bench_function("density", |bn| bn.iter(|| b.density(0.0)));
        // As a step runs them: the force pass walks the pairs for the heat and vapour rates too
        // (`physics::transport`), the heat pass then adds only the boundary powers and the
        // humidity pass takes its rates.
        g.bench_function("forces_heat_humidity", |bn| {
            bn.iter(|| {
                b.forces();
                b.heat(t);
                b.humidity();
            })
        });
        // The heat pass alone, as it runs without the force pass's walk (pure conduction
        // scenes, or beside an ambient): its own walk of the conduction and the vapour.
        g.bench_function("heat", |bn| bn.iter(|| b.heat(t)));
        g.bench_function("humidity", |bn| bn.iter(|| b.humidity()));
        // The heat pass alone walks the pairs for the vapour rates too, the humidity pass then
        // only takes them (as a step runs them without a force pass); called alone, as above,
        // each pass computes its own.
        g.bench_function("heat_then_humidity", |bn| {
            bn.iter(|| {
                b.heat(t);
                b.humidity();
            })
        });
        g.bench_function("phase", |bn| bn.iter(|| b.phase(t)));
        g.bench_function("integrate", |bn| bn.iter(|| b.integrate(1e-9)));
        if !double {
            // The whole step under the implicit solver (tolerance 1e-3), from its fourth step on:
            // the start of the flow, its conjugate-gradient iterations still growing. Flat
            // sampling runs more steps of a faster build, so two builds' medians are compared
            // with the iterations a solve printed below.
            let sc = Scene::from_str(&implicit(SCENE, 1e-3), "part_a").unwrap();
            let mut sim =
                Simulation::new(&sc, CpuBackend::new(cpu_config::<3>(&sc), sc.build::<3>()));
            for _ in 0..3 {
                sim.advance().unwrap();
            }
            g.sampling_mode(SamplingMode::Flat);
            g.bench_function("step_iisph", |b| b.iter(|| sim.advance().unwrap()));
            report_solves(&format!("part A {label} under IISPH"), &sim);
            // The same at the step the flow allows (the scene's cap lifted): fewer, longer steps,
            // whose solves the wall's error stalls less often (`docs/flow.md`). Its median over
            // the step it prints is its wall time per simulated second over the steps sampled:
            // criterion takes about the first twenty, which at this step reach the solves'
            // stalling and at the cap do not, so the two medians compare only those steps.
            let sc = Scene::from_str(&at_flow_step(&implicit(SCENE, 1e-3)), "part_a").unwrap();
            let mut sim =
                Simulation::new(&sc, CpuBackend::new(cpu_config::<3>(&sc), sc.build::<3>()));
            for _ in 0..3 {
                sim.advance().unwrap();
            }
            g.bench_function("step_iisph_flow_step", |b| {
                b.iter(|| sim.advance().unwrap())
            });
            report_solves(
                &format!("part A {label} under IISPH at the flow's step"),
                &sim,
            );
            // At the cap again with the density error corrected per flow step, at the flow's
            // step with it spread over three flow steps, that with the diffusion in up to
            // eight sub-steps (the step then bound by the flow's forces), and that with each
            // solve's density held at the moved positions and every particle within 0.8 %.
            for (name, text) in [
                (
                    "step_iisph_per_flow_step",
                    per_flow_step(&implicit(SCENE, 1e-3), 1),
                ),
                (
                    "step_iisph_flow_step_over_3",
                    per_flow_step(&at_flow_step(&implicit(SCENE, 1e-3)), 3),
                ),
                (
                    "step_iisph_flow_step_over_3_substeps_8",
                    in_substeps(&per_flow_step(&at_flow_step(&implicit(SCENE, 1e-3)), 3), 8),
                ),
                (
                    "step_iisph_flow_step_over_3_substeps_8_moved",
                    at_moved_positions(
                        &in_substeps(&per_flow_step(&at_flow_step(&implicit(SCENE, 1e-3)), 3), 8),
                        0.008,
                    ),
                ),
            ] {
                let sc = Scene::from_str(&text, "part_a").unwrap();
                let mut sim =
                    Simulation::new(&sc, CpuBackend::new(cpu_config::<3>(&sc), sc.build::<3>()));
                for _ in 0..3 {
                    sim.advance().unwrap();
                }
                g.bench_function(name, |b| b.iter(|| sim.advance().unwrap()));
                report_solves(&format!("part A {label} {name}"), &sim);
            }
        }
        g.finish();
    }
}

/// Prints what the implicit solves of `sim` did so far and its last step.
fn report_solves(what: &str, sim: &Simulation<3, CpuBackend<3>>) {
    let s = sim.pressure_solves();
    eprintln!(
        "{what}: {:.1} iterations a solve over {} solves, {} at the limit, step {:.3e} s",
        s.iterations as f64 / s.solves as f64,
        s.solves,
        s.unconverged,
        sim.last.map_or(0.0, |l| l.dt_s)
    );
}

/// Simulated time each sample of the work–precision view advances, s.
const SPAN_S: f64 = 0.05;

/// The work–precision view of the flow: Part A's scene at 20³ air particles (a 0.2 m cube, 8000
/// air and 2400 wall particles) advanced by [`SPAN_S`] of simulated time, weakly compressible at
/// the scene's sound speed (6.6 m/s, its CFL step 0.49 ms) and implicit at the tolerances 3e-3
/// and 1e-3 (at the scene's 5 ms cap; at 1e-2 the guard stopped the flow at step 138, a particle
/// 6.2 % compressed), and at 1e-3 with the cap lifted (the flow's own step), at the cap with the
/// density error corrected per flow step (`fluid.density_correction`), at the flow's step
/// with it spread over three flow steps, and that with the diffusion in up to eight sub-steps
/// (`time.max_diffusion_substeps`). Each case prints the
/// worst density variation `|ρ/ρ_rest − 1|` over its measured steps, its steps and the simulated
/// time they advanced; the median over that time is its wall time per simulated second. The flow
/// first runs 0.05 s from rest.
fn work_precision(c: &mut Criterion) {
    let small = SCENE
        .replace("0.47", "0.20")
        .replace("max_m = [0.20, 0.20, 0.50]", "max_m = [0.20, 0.20, 0.23]");
    let mut g = c.benchmark_group("part_a_work_precision");
    g.sample_size(10);
    g.sampling_mode(SamplingMode::Flat);
    for (name, text) in [
        ("wcsph", small.clone()),
        ("iisph_3e-3", implicit(&small, 3e-3)),
        ("iisph_1e-3", implicit(&small, 1e-3)),
        (
            "iisph_1e-3_flow_step",
            at_flow_step(&implicit(&small, 1e-3)),
        ),
        (
            "iisph_1e-3_per_flow_step",
            per_flow_step(&implicit(&small, 1e-3), 1),
        ),
        (
            "iisph_1e-3_flow_step_over_3",
            per_flow_step(&at_flow_step(&implicit(&small, 1e-3)), 3),
        ),
        (
            "iisph_1e-3_flow_step_over_3_substeps_8",
            in_substeps(&per_flow_step(&at_flow_step(&implicit(&small, 1e-3)), 3), 8),
        ),
        (
            "iisph_1e-3_flow_step_over_3_substeps_8_moved",
            at_moved_positions(
                &in_substeps(&per_flow_step(&at_flow_step(&implicit(&small, 1e-3)), 3), 8),
                0.008,
            ),
        ),
    ] {
        let sc = Scene::from_str(&text, "part_a_small").unwrap_or_else(|e| panic!("{e}"));
        let mut sim = Simulation::new(&sc, CpuBackend::new(cpu_config::<3>(&sc), sc.build::<3>()));
        // A span ends at the first step past `SPAN_S`, so it may run a little longer: it returns
        // the simulated time it advanced too.
        let span = |sim: &mut Simulation<3, CpuBackend<3>>| {
            let (start, mut worst, mut steps) = (sim.time_s, 0.0f64, 0u64);
            while sim.time_s < start + SPAN_S - 1e-12 {
                sim.advance().unwrap();
                worst = worst.max(sim.backend.max_density_variation(false));
                steps += 1;
            }
            (worst, steps, sim.time_s - start)
        };
        span(&mut sim);
        let (worst, steps, advanced) = span(&mut sim);
        eprintln!(
            "part A 20^3 {name}: {steps} steps per {advanced:.4} s, worst density variation {worst:.2e}"
        );
        g.bench_function(name, |b| b.iter(|| span(&mut sim)));
    }
    g.finish();
}

/// `VmHWM` of `/proc/self/status`, kB (Linux; `None` elsewhere).
fn peak_resident_kb() -> Option<u64> {
    std::fs::read_to_string("/proc/self/status")
        .ok()?
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))?
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()
}

criterion_group!(benches, bench, work_precision);
criterion_main!(benches);
