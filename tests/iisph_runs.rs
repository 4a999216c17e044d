//! Runs under the implicit incompressible solver ([`dewsph::physics::iisph`]): a heated box (every
//! solve converged, the density held, the same bits with 1 and 2 threads), the same box with the
//! density error corrected per flow step, the force pass leaving the pressure to the solve, a
//! run's totals of its solves, the guard's remedies when a run passes its density threshold, and
//! the box at the moved positions with every particle held within a limit.

mod common;

use common::*;
use dewsph::backend::Backend;
use dewsph::physics::iisph::SolveReport;
use dewsph::pipeline::{RunError, SolveTotals};

/// The text of a 2D box of air heated from below under the implicit solver, 10 steps: the
/// `iisph_*` bad fixtures' base, made valid by dropping its out-of-range tolerance.
fn heated_box() -> String {
    std::fs::read_to_string("tests/scenes/bad/iisph_tolerance_out_of_range.toml")
        .unwrap()
        .replace("density_tolerance = 0.2\n", "")
}

/// A box of air heated from below (the `iisph_*` bad fixtures' base, valid): 60 steps. Every solve
/// reaches its tolerance within the limit, the largest density variation stays within ten
/// tolerances, the step is not bound by the (unused) sound speed, and the particles are the same
/// bits with 1 and 2 threads.
#[test]
fn a_heated_box_under_the_implicit_solver_holds_its_density_with_any_thread_count() {
    let text = heated_box().replace("steps = 10", "steps = 60");
    let sc = scene(&text);
    let run = |threads: usize| {
        with_threads(threads, || {
            let mut sim = simulation::<2>(&sc, sc.build::<2>());
            let mut worst: f64 = 0.0;
            let mut dt_min = f64::INFINITY;
            for _ in 0..60 {
                let info = sim.advance().unwrap();
                dt_min = dt_min.min(info.dt_s);
                worst = worst.max(sim.backend.max_density_variation(false));
            }
            (
                sim.backend.particles().clone(),
                sim.pressure_solves(),
                worst,
                dt_min,
            )
        })
    };
    let (one, solves, worst, dt_min) = run(1);
    let (two, ..) = run(2);
    assert!(one == two, "1 and 2 threads differ");
    assert_eq!(solves.solves, 60);
    assert_eq!(solves.unconverged, 0, "{solves:?}");
    assert_eq!(solves.above_scene_tolerance, 0, "{solves:?}");
    assert!(solves.worst_mean_density_error <= 1e-3, "{solves:?}");
    assert!(worst <= 1e-2, "largest density variation {worst}");
    // The weakly compressible CFL limit at c = 1 m/s would be 0.25 h / c = 1.6 ms.
    assert!(dt_min > 0.25 * 0.0065 / 1.0, "smallest step {dt_min} s");
    let kinetic: f64 = (0..one.len())
        .map(|i| 0.5 * one.mass[i] * one.velocity[i].norm_squared())
        .sum();
    assert!(kinetic > 0.0, "the heated box must move");
}

/// `text` (an implicit scene) with the density error corrected per flow step.
fn per_flow_step(text: &str) -> String {
    let spread = text.replace(
        "pressure_solver = \"iisph\"\n",
        "pressure_solver = \"iisph\"\ndensity_correction = \"per_flow_step\"\n",
    );
    assert_ne!(spread, text, "an implicit scene");
    spread
}

/// The correction per flow step reaches the run: the heated box's steps are held to 5 ms, shorter
/// than its flow's step, so under `density_correction = "per_flow_step"` each solve takes away
/// only part of the density error the step starts with. Over 200 steps (1 s) every solve
/// converges, the air stays within the scene's tolerance of its rest density and within 1 % particle by
/// particle, and the solves take fewer than a third of the iterations of the correction per step
/// (measured: 713 against 3,598; the warm start, the last step's pressure, then stands nearer each
/// solve's answer). Spread over three flow steps (`density_correction_flow_steps = 3`) the same
/// holds in fewer iterations still (measured: 560).
#[test]
fn the_correction_per_flow_step_holds_the_heated_box_in_fewer_iterations() {
    let totals = |text: &str| {
        let sc = scene(text);
        let mut sim = simulation::<2>(&sc, sc.build::<2>());
        let mut worst: f64 = 0.0;
        for _ in 0..200 {
            let info = sim.advance().unwrap();
            assert_eq!(info.dt_s, 0.005, "the step is the scene's largest");
            worst = worst.max(sim.backend.max_density_variation(false));
        }
        (sim.pressure_solves(), worst)
    };
    let text = heated_box().replace("steps = 10", "steps = 200");
    let (per_step, _) = totals(&text);
    let spread = per_flow_step(&text);
    let (per_flow, worst) = totals(&spread);
    assert_eq!(per_flow.unconverged, 0, "{per_flow:?}");
    assert_eq!(per_flow.above_scene_tolerance, 0, "{per_flow:?}");
    assert!(worst <= 1e-2, "largest density variation {worst}");
    assert!(
        3 * per_flow.iterations < per_step.iterations,
        "{} iterations per flow step against {} per step",
        per_flow.iterations,
        per_step.iterations
    );
    let over_three = spread.replace(
        "density_correction = \"per_flow_step\"\n",
        "density_correction = \"per_flow_step\"\ndensity_correction_flow_steps = 3\n",
    );
    let (three, worst) = totals(&over_three);
    assert_eq!(three.unconverged, 0, "{three:?}");
    assert_eq!(three.above_scene_tolerance, 0, "{three:?}");
    assert!(worst <= 1e-2, "largest density variation {worst}");
    assert!(
        three.iterations < per_flow.iterations,
        "{} iterations over three flow steps against {} over one",
        three.iterations,
        per_flow.iterations
    );
}

/// Under the implicit solver the force pass leaves the pressure terms out (the pressure pass adds
/// its own acceleration): 20 steps into the heated box, whose pressures are then the last solve's
/// (the density pass keeps them as the next solve's warm start), the force pass's accelerations
/// are the same bits with every pressure zeroed or doubled. Both force passes are tried: alone,
/// and walking the conduction too.
#[test]
fn the_force_pass_under_the_implicit_solver_leaves_the_pressure_out() {
    use dewsph::backend::cpu::CpuBackend;
    use dewsph::run::cpu_config;
    let sc = scene(&heated_box());
    let mut sim = simulation::<2>(&sc, sc.build::<2>());
    for _ in 0..20 {
        sim.advance().unwrap();
    }
    let (start, t) = (sim.backend.particles().clone(), sim.time_s);
    assert!(
        start.pressure.iter().any(|&p| p != 0.0),
        "no pressure to leave out"
    );
    assert!(
        cpu_config::<2>(&sc).fuse_forces,
        "the step walks the forces and the heat once"
    );
    for fuse_forces in [true, false] {
        let accelerations = |scale: f64| {
            let mut p = start.clone();
            p.pressure.iter_mut().for_each(|x| *x *= scale);
            let mut cfg = cpu_config::<2>(&sc);
            cfg.fuse_forces = fuse_forces;
            let mut b = CpuBackend::new(cfg, p);
            b.neighbors(false);
            b.density(t);
            b.forces();
            b.accelerations().to_vec()
        };
        let own = accelerations(1.0);
        assert!(
            own == accelerations(0.0),
            "fused {fuse_forces}: the pressures entered"
        );
        assert!(
            own == accelerations(2.0),
            "fused {fuse_forces}: the pressures entered"
        );
    }
}

/// A run's totals count a solve at the iteration limit whose error is still within the scene's
/// tolerance (a slow flow, whose step's tolerance is scaled down) apart from one that ended above
/// it: of a converged solve, one that missed only the step's tolerance and one above the scene's,
/// two are unconverged and one is above the scene's tolerance.
#[test]
fn the_totals_count_apart_the_solves_that_end_above_the_scenes_tolerance() {
    let report = |mean: f64, step: f64| SolveReport {
        iterations: 100,
        mean_density_error: mean,
        max_density_error: 2.0 * mean,
        converged: mean <= step,
        tolerance: step,
        scene_tolerance: 1e-3,
    };
    let mut totals = SolveTotals::default();
    for r in [report(1e-5, 2e-5), report(5e-4, 1e-4), report(2e-3, 1e-3)] {
        totals.add(&r);
    }
    assert_eq!(
        (
            totals.solves,
            totals.unconverged,
            totals.above_scene_tolerance
        ),
        (3, 2, 1),
        "{totals:?}"
    );
    assert_eq!(totals.iterations, 300);
    assert_eq!(totals.worst_mean_density_error, 2e-3);
}

/// Past the guard's density threshold an implicit run stops naming the implicit solve's remedies
/// (its tolerance, its step, its iteration limit), not the sound speed, which does not bound it;
/// with the correction spread over the flow's steps, the spread comes first and the step, which
/// no longer sets how fast the error is taken away, is not named.
#[test]
fn an_implicit_run_past_the_density_threshold_names_the_solves_remedies() {
    let text = heated_box().replace("[fluid]\n", "[fluid]\nmax_density_variation = 1e-9\n");
    let stop = |text: &str| {
        let sc = scene(text);
        let mut sim = simulation::<2>(&sc, sc.build::<2>());
        let e = (0..10)
            .find_map(|_| sim.advance().err())
            .expect("the guard stops the run");
        let message = e.to_string();
        (e, message)
    };
    let (e, message) = stop(&text);
    assert!(
        matches!(
            e,
            RunError::Compressibility {
                implicit: true,
                key: "fluid.max_density_variation",
                ..
            }
        ),
        "{e:?}"
    );
    assert!(
        message.contains("implicit solve")
            && message.contains("fluid.max_pressure_iterations")
            && message.contains("time.max_time_step_s")
            && !message.contains("density_correction_flow_steps")
            && !message.contains("sound_speed"),
        "{message}"
    );
    let (e, message) = stop(&per_flow_step(&text));
    assert!(
        matches!(
            e,
            RunError::Compressibility {
                implicit: true,
                spread: true,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(
        message.contains("lower fluid.density_correction_flow_steps")
            && message.contains("fluid.max_pressure_iterations")
            && !message.contains("time.max_time_step_s"),
        "{message}"
    );
}

/// A run that only warns past its density threshold still says how far past it went: the
/// guard keeps the largest `|ρ/ρ_rest − 1|` of one air particle over the steps, with its step
/// (found here from the particles after each step; the Boussinesq form's rest density is Eq. 1's
/// at the air's mean initial temperature, 20 °C: 1.2/(1 + 20 · 0.005) kg/m³), and the run's
/// summary carries it beside the threshold. Over these steps the
/// largest is neither the first step's nor the last's, so keeping either would fail.
#[test]
fn a_run_that_only_warns_keeps_its_largest_density_variation() {
    let text = heated_box().replace("steps = 10", "steps = 30").replace(
        "[fluid]\n",
        "[fluid]\nmax_density_variation = 1e-9\non_compressibility_violation = \"warn\"\n",
    );
    let sc = scene(&text);
    let mut sim = simulation::<2>(&sc, sc.build::<2>());
    let rest = 1.2 / (1.0 + 20.0 * 0.005);
    let mut each = Vec::new();
    for _ in 0..30 {
        let info = sim.advance().unwrap();
        let p = sim.backend.particles();
        let worst = (0..p.len())
            .filter(|&i| p.kind[i] == dewsph::particles::Kind::Air)
            .map(|i| (p.density[i] / rest - 1.0).abs())
            .fold(0.0, f64::max);
        each.push((worst, info.step));
    }
    let largest = each
        .iter()
        .copied()
        .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a });
    assert!(
        largest.1 > 1 && largest.1 < 30,
        "the largest in step {} of {each:?}",
        largest.1
    );
    let guard = sim.guard().expect("a flow scene has a guard");
    assert_eq!(guard.largest_density_variation(), Some(largest));
    let tmp = tempfile::tempdir_in(env!("CARGO_TARGET_TMPDIR")).unwrap();
    let opts = dewsph::run::RunOptions {
        out_dir: tmp.path().to_path_buf(),
        ..Default::default()
    };
    let summary = dewsph::run::run_scene(&sc, &opts, &mut |_, _| {}).unwrap();
    assert_eq!(
        summary.density_variation,
        Some(dewsph::run::DensityVariation {
            largest: largest.0,
            step: largest.1,
            first_step: 1,
            last_step: 30,
            limit: 1e-9
        })
    );
}

/// The heated box (60 steps, the density error corrected per flow step) with each solve's
/// density held at the moved positions (`fluid.density_prediction`), with and without every air
/// particle held within `L` = 1e-5 (`fluid.max_particle_density_error`): the same bits with 1 and
/// 2 threads, every solve converged, with the limit each solve's largest predicted error and the
/// largest variation the density pass finds within it (9.90e-6 at step 48), and without it the
/// largest found past it (1.60e-5), so the limit is what holds it. The box moves slowly enough
/// that the moved positions add no measurable correction here; `tests/iisph_prediction.rs` holds
/// that part.
#[test]
fn the_heated_box_at_the_moved_positions_holds_every_particle_within_its_limit() {
    let limit = 1e-5;
    let run = |limit: Option<f64>, threads: usize| {
        let keys = match limit {
            Some(l) => format!(
                "density_prediction = \"at_moved_positions\"\nmax_particle_density_error = {l}\n"
            ),
            None => "density_prediction = \"at_moved_positions\"\n".to_string(),
        };
        let text = per_flow_step(&heated_box().replace("steps = 10", "steps = 60")).replace(
            "density_correction = \"per_flow_step\"\n",
            &format!("density_correction = \"per_flow_step\"\n{keys}"),
        );
        let sc = scene(&text);
        with_threads(threads, || {
            let mut sim = simulation::<2>(&sc, sc.build::<2>());
            for _ in 0..60 {
                sim.advance().unwrap();
            }
            let (found, _) = sim
                .guard()
                .and_then(|g| g.largest_density_variation())
                .unwrap();
            (
                sim.backend.particles().clone(),
                sim.pressure_solves(),
                found,
            )
        })
    };
    let (one, solves, found) = run(Some(limit), 1);
    let (two, ..) = run(Some(limit), 2);
    assert!(one == two, "1 and 2 threads differ");
    assert_eq!(solves.unconverged, 0, "{solves:?}");
    assert!(
        solves.worst_max_density_error <= limit && found <= limit,
        "{solves:?}, found {found}"
    );
    let (_, free, free_found) = run(None, 1);
    assert!(
        free.unconverged == 0 && free_found > limit,
        "{free:?}, found {free_found}"
    );
}
