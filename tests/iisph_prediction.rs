//! The implicit solve's prediction at the moved positions ([`DensityPrediction::AtMovedPositions`])
//! against the summation density found anew where the step moves the particles, with its observed
//! order, and its limit on each particle's predicted error ([`IisphParams::max_particle_error`]).
//! The solver's other checks are in `tests/iisph.rs`.

use dewsph::particles::{Kind, Vector};
use dewsph::physics::fluid::neighbour_masses;
use dewsph::physics::iisph::{
    DensityCorrection, DensityPrediction, IisphParams, PairGradients, divergence, gradient,
    kernel_sum_change, solve,
};

mod common;
use common::iisph::{Block, DX, RHO, block, block_of, periodic_box, with_fields};

/// The solve's settings these tests start from: walls, a tolerance of 1e-12 (round-off), 5000
/// iterations, the whole error corrected each step, the linear prediction, no particle limit.
fn base_params() -> IisphParams {
    IisphParams {
        tolerance: 1e-12,
        max_iterations: 5000,
        courant: 0.25,
        free_level: false,
        correction: DensityCorrection::PerStep,
        correction_flow_steps: 1.0,
        prediction: DensityPrediction::Linear,
        max_particle_error: None,
    }
}

/// The non-uniform part of each air particle's density error at the positions a solve's step
/// moves the particles to (`x + Δt v`, the summation density found anew there, with its own
/// neighbour search): the largest `|e_i − ē|`, `e_i = ρ_i/ρ_rest − 1`, and their mean `ē`. The
/// uniform part is no pressure's to change in a box of fixed volume (`DensityPrediction`), so
/// the prediction at the moved positions leaves it.
fn moved_spread(b: &Block, prediction: DensityPrediction, dt: f64) -> (f64, f64) {
    let n = b.position.len();
    // The target is the density the block has, less a wave along the block of `Δt` times 1/s
    // in amplitude, so that the velocities the solve adds stay the same whatever the step and
    // the step moves each particle by a distance in proportion to `Δt`; the wave asks for a
    // density rate `D(v)` of its own, which a correction that counted it twice would show.
    let width = 12.0 * DX;
    let rest: Vec<f64> = b
        .density(&b.position)
        .iter()
        .zip(&b.position)
        .map(|(r, x)| r * (1.0 + dt * (std::f64::consts::TAU * x[0] / width).cos()))
        .collect();
    let params = IisphParams {
        prediction,
        ..base_params()
    };
    let v_new = with_fields(b, &rest, |nb, f| {
        let (mut p, mut ap) = (vec![0.0; n], vec![Vector::zeros(); n]);
        let report = solve(nb, f, dt, f64::INFINITY, &params, &mut p, &mut ap);
        assert!(report.converged, "{prediction:?} at {dt}: {report:?}");
        (0..n)
            .map(|i| b.velocity[i] + ap[i] * dt)
            .collect::<Vec<_>>()
    });
    let found = b.density(&b.moved(&v_new, dt));
    let air: Vec<usize> = (0..n).filter(|&i| b.kind[i] == Kind::Air).collect();
    let e: Vec<f64> = air.iter().map(|&i| found[i] / rest[i] - 1.0).collect();
    let mean = e.iter().sum::<f64>() / e.len() as f64;
    (e.iter().fold(0.0, |m, x| m.max((x - mean).abs())), mean)
}

/// [`DensityPrediction::AtMovedPositions`]: the density the moved particles read, found by a
/// neighbour search of its own at the moved positions, is the density the solve held them to
/// (up to its uniform part), to third order in the step. The linear prediction misses it at
/// second order. On the jittered block at up to 0.5 m/s, steps of 2, 1 and 0.5 ms: the linear
/// solve's spread 3.02e-3, 7.66e-4 and 1.93e-4 (orders 1.98 and 1.99, asserted within 0.3 of 2),
/// the moved solve's 7.37e-4, 9.29e-5 and 1.23e-5 (orders 2.99 and 2.91, asserted above 2.7: the
/// correction is made once, at the linear solve's velocities), at 0.5 ms 0.064 of the linear
/// one's (asserted under 0.2). The mean error found, which no pressure changes in a closed box,
/// is left: 3.34e-4, 8.46e-5 and 2.13e-5 against 3.59e-4, 9.13e-5 and 2.30e-5 linearly (asserted
/// within 15 %).
#[test]
fn a_solve_at_moved_positions_holds_the_density_the_moved_particles_read() {
    let b = block(21, 0.5);
    let dts = [2e-3, 1e-3, 5e-4];
    let study = |p| dts.map(|dt| moved_spread(&b, p, dt));
    let (linear, moved) = (
        study(DensityPrediction::Linear),
        study(DensityPrediction::AtMovedPositions),
    );
    for k in 0..3 {
        let (l, m) = (linear[k].1, moved[k].1);
        assert!(
            l > 0.0 && (m / l - 1.0).abs() < 0.15,
            "at {} s the mean error found {m}, linearly {l}",
            dts[k]
        );
    }
    let (linear, moved) = (linear.map(|s| s.0), moved.map(|s| s.0));
    let order = |s: [f64; 3], k: usize| (s[k] / s[k + 1]).log2();
    for k in 0..2 {
        assert!(
            (order(linear, k) - 2.0).abs() < 0.3,
            "the linear prediction's order {} ({linear:?})",
            order(linear, k)
        );
        assert!(
            order(moved, k) > 2.7,
            "the moved positions' order {} ({moved:?}, linear {linear:?})",
            order(moved, k)
        );
    }
    assert!(moved[2] < 0.2 * linear[2], "{moved:?} against {linear:?}");
}

/// [`IisphParams::max_particle_error`] `L`: a solve goes on past the mean tolerance until every
/// air particle's predicted density error is within `L`, and under the correction per flow step
/// carries at most `L/2` of a particle's error into the next step. On the jittered block (its
/// open top reads up to 36 % below the rest density), a quarter of the error corrected a step, a
/// mean tolerance of 1e-3: without `L` the solve stops with particles 27 % off after the step
/// (4.4 % in the mean); with `L` = 0.4 %, every particle's error after the step (`ρ + Δt D(v + Δt
/// a^p)`, from the returned acceleration) is within `L` (0.21 % at most) and the report's largest
/// is that, after more iterations (65 against 51).
#[test]
fn a_solve_with_a_particle_limit_holds_every_particle_within_it() {
    let b = block(23, 0.05);
    let n = b.position.len();
    let density = b.density(&b.position);
    let rest = vec![RHO; n];
    let air: Vec<usize> = (0..n).filter(|&i| b.kind[i] == Kind::Air).collect();
    let dt = 2e-3;
    let limit = 4e-3;
    let run = |max_particle_error| {
        let params = IisphParams {
            tolerance: 1e-3,
            correction: DensityCorrection::PerFlowStep,
            max_particle_error,
            ..base_params()
        };
        with_fields(&b, &rest, |nb, f| {
            let (mut p, mut ap) = (vec![0.0; n], vec![Vector::zeros(); n]);
            let report = solve(nb, f, dt, 4.0 * dt, &params, &mut p, &mut ap);
            let v_new: Vec<Vector<2>> = (0..n).map(|i| b.velocity[i] + ap[i] * dt).collect();
            let mut rate = vec![0.0; n];
            divergence(&PairGradients::new(nb), f, &v_new, &mut rate);
            let worst = air
                .iter()
                .map(|&i| ((density[i] + dt * rate[i]) / rest[i] - 1.0).abs())
                .fold(0.0, f64::max);
            (report, worst)
        })
    };
    let (free, free_worst) = run(None);
    let (held, held_worst) = run(Some(limit));
    assert!(
        free.converged && free_worst > limit,
        "{free:?}: {free_worst}"
    );
    assert!(
        held.converged
            && held_worst <= limit
            && (held_worst - held.max_density_error).abs() < 1e-12
            && held.iterations > free.iterations,
        "{held:?}: {held_worst} (without the limit {free:?})"
    );
}

/// [`kernel_sum_change`], the summation density's change as a step moves the particles, which the
/// solve at the moved positions adds to its linear prediction, found from the moved kernel sums
/// less the density pass's: zero to the bit where nothing moves, and against the summation density
/// found anew at the moved positions (its own neighbour search) short only by the pairs that come
/// within the support during the step. Those are a share of the pairs in proportion to `Δt`, each
/// adding `O(Δt³)` (the cubic spline vanishes at its edge with two derivatives), so the gap falls
/// at order 4. On the jittered block at up to 0.5 m/s over steps of 2, 1 and 0.5 ms: the change
/// up to 0.102, 0.052 and 0.026 kg/m³ (first order), the gap 1.78e-4, 9.67e-6 and 3.70e-7 (orders
/// 4.2 and 4.7, asserted above 3.5), at 0.5 ms 1.4e-5 of the change (asserted under 1e-4).
#[test]
fn the_moved_sum_is_the_change_of_the_summation_density() {
    let b = block(21, 0.5);
    let n = b.position.len();
    let air: Vec<usize> = (0..n).filter(|&i| b.kind[i] == Kind::Air).collect();
    let rest = vec![RHO; n];
    let change = |v: &[Vector<2>], dt: f64| {
        with_fields(&b, &rest, |nb, f| {
            let w = neighbour_masses(f.kind, f.mass, f.wall_rest, f.lattice_volume);
            (kernel_sum_change(nb, f, &w, v, dt), f.density.to_vec())
        })
    };
    let (still, _) = change(&vec![Vector::zeros(); n], 1e-3);
    assert!(air.iter().all(|&i| still[i] == 0.0), "at rest: {still:?}");
    let dts = [2e-3, 1e-3, 5e-4];
    let study = dts.map(|dt| {
        let (c, density) = change(&b.velocity, dt);
        let found = b.density(&b.moved(&b.velocity, dt));
        air.iter().fold((0.0f64, 0.0f64), |(gap, size), &i| {
            let d = found[i] - density[i];
            (gap.max((c[i] - d).abs()), size.max(d.abs()))
        })
    });
    for k in 0..2 {
        let order = (study[k].0 / study[k + 1].0).log2();
        assert!(order > 3.5, "the gap's order {order} ({study:?})");
    }
    assert!(study[2].0 < 1e-4 * study[2].1, "{study:?}");
}

/// At the moved positions a solve carries `G(y)` and `K y` through its iterations rather than
/// sweeping for them again (`Krylov::iterate`): the acceleration it returns is `−G(p/ρ²)` of the
/// pressures it returns, found afresh, on the jittered block on its walls and on the periodic box
/// without walls (the projected solve), stopped by the iteration limit after one iteration and
/// converged. Each iteration's carried update rounds at about 1e-16 of the sums, over at most a
/// few hundred iterations here: asserted within 1e-12 of the largest acceleration.
#[test]
fn the_moved_solves_acceleration_is_the_gradient_of_its_pressures() {
    for b in [block(21, 0.5), periodic_box(12, 9, 0.5)] {
        let n = b.position.len();
        let free_level = b.kind.iter().all(|k| *k == Kind::Air);
        let width = 12.0 * DX;
        let rest: Vec<f64> = b
            .density(&b.position)
            .iter()
            .zip(&b.position)
            .map(|(r, x)| r * (1.0 + 2e-3 * (std::f64::consts::TAU * x[0] / width).cos()))
            .collect();
        for max_iterations in [1, 5000] {
            let params = IisphParams {
                tolerance: 1e-9,
                max_iterations,
                free_level,
                prediction: DensityPrediction::AtMovedPositions,
                ..base_params()
            };
            with_fields(&b, &rest, |nb, f| {
                let (mut p, mut ap) = (vec![0.0; n], vec![Vector::zeros(); n]);
                let report = solve(nb, f, 2e-3, f64::INFINITY, &params, &mut p, &mut ap);
                assert!(report.iterations >= 1, "{report:?}");
                let y: Vec<f64> = (0..n)
                    .map(|i| p[i] / (f.density[i] * f.density[i]))
                    .collect();
                let mut g = vec![Vector::zeros(); n];
                gradient(&PairGradients::new(nb), f, &y, &mut g);
                let scale = g.iter().fold(0.0f64, |m, g| m.max(g.norm()));
                let worst = (0..n).fold(0.0f64, |m, i| m.max((ap[i] + g[i]).norm()));
                assert!(
                    scale > 0.0 && worst <= 1e-12 * scale,
                    "free level {free_level}, limit {max_iterations}: {worst} of {scale} ({report:?})"
                );
            });
        }
    }
}

/// The particle limit is tested on the air a pressure reaches: an air particle with no neighbour
/// (here one set well above the block, at 27 % of the rest density) keeps its error whatever the
/// pressures. The solve still stops with every other particle within `L` and reports the lone
/// one's error as the largest; with the lone particle in the test it ran to the iteration limit.
/// The block is 40 × 40 and the mean tolerance the largest allowed, so that the lone particle's
/// share of the mean error (about 4.6e-4) is within the step's tolerance and only the limit binds.
#[test]
fn a_particle_no_pressure_reaches_does_not_hold_the_particle_limit_back() {
    let mut b = block_of(40, 23, 0.05);
    b.position.push(Vector::<2>::new(6.0 * DX, 0.8));
    b.kind.push(Kind::Air);
    b.velocity.push(Vector::zeros());
    let n = b.position.len();
    let rest = vec![RHO; n];
    let params = IisphParams {
        tolerance: 0.05,
        max_iterations: 2000,
        correction: DensityCorrection::PerFlowStep,
        max_particle_error: Some(4e-3),
        ..base_params()
    };
    let report = with_fields(&b, &rest, |nb, f| {
        let (mut p, mut ap) = (vec![0.0; n], vec![Vector::zeros(); n]);
        solve(nb, f, 2e-3, 8e-3, &params, &mut p, &mut ap)
    });
    assert!(
        report.converged && report.iterations < 2000 && report.max_density_error > 0.5,
        "{report:?}"
    );
}

/// Under the correction per flow step the particle limit `L` also caps what a particle carries
/// into the next step at `L/2`: a solve held to its targets to round-off (tolerance 1e-12) then
/// predicts each particle's error as what its target carries, so the largest is `L/2` exactly
/// where the cap binds. On the jittered block (up to 36 % below the rest density, a quarter of
/// the error corrected a step, so 27 % would be carried), `L` = 2 %: the largest predicted error
/// is 1 % to 1e-9.
#[test]
fn the_particle_limit_caps_what_a_particle_carries_at_half_of_it() {
    let b = block(23, 0.05);
    let n = b.position.len();
    let rest = vec![RHO; n];
    let limit = 0.02;
    let params = IisphParams {
        correction: DensityCorrection::PerFlowStep,
        max_particle_error: Some(limit),
        ..base_params()
    };
    let report = with_fields(&b, &rest, |nb, f| {
        let (mut p, mut ap) = (vec![0.0; n], vec![Vector::zeros(); n]);
        solve(nb, f, 2e-3, 8e-3, &params, &mut p, &mut ap)
    });
    assert!(
        (report.max_density_error - 0.5 * limit).abs() < 1e-9,
        "{report:?}"
    );
}
