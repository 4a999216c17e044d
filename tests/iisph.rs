//! The implicit incompressible solver ([`dewsph::physics::iisph`]): its divergence against the
//! summation density it stands for, its gradient as the divergence's adjoint (which makes the
//! pressure equation symmetric), a solve's predicted density against the divergence of the
//! velocities it returns, the same part way to rest under the correction per flow step, and the
//! projected solve of a box without walls. Runs under the solver are in `tests/iisph_runs.rs`.

use dewsph::domain::Domain;
use dewsph::kernel::{Kernel, KernelKind};
use dewsph::neighbor::UniformGrid;
use dewsph::particles::{Kind, Vector};
use dewsph::physics::Neighborhood;
use dewsph::physics::iisph::{
    DensityCorrection, DensityPrediction, IisphParams, PairGradients, divergence, gradient, solve,
    solve_reusing,
};
use dewsph::rng::SplitMix;

mod common;
use common::iisph::{Block, DX, RHO, block, block_of, periodic_box, with_fields};

/// The gradients a solve computes once ([`PairGradients`]) are, pair for pair and bit for bit,
/// `r_ij (dW/dr)/r` of the neighbour list's pairs in its order (zero for two particles at one
/// place): on 70,000 points of a periodic square listed unordered (every block's rows wide) and
/// in cell order (narrow, but for the blocks that reach across the periodic seam), across every
/// block's boundary.
#[test]
fn the_pair_gradients_are_each_pairs_own_in_list_order() {
    let kernel = Kernel::<2>::new(KernelKind::CubicSpline, 1.3 * DX);
    let side = 265.0 * DX;
    let domain = Domain::new(
        Vector::<2>::zeros(),
        Vector::<2>::new(side, side),
        [true, true],
    );
    let mut rng = SplitMix(11);
    let mut position: Vec<Vector<2>> = (0..70_000)
        .map(|_| Vector::<2>::new(side * rng.uniform(), side * rng.uniform()))
        .collect();
    position[1] = position[0];
    let mut forms = Vec::new();
    for sorted in [false, true] {
        if sorted {
            // Row-major by cell of a support's width: neighbours a few rows of cells apart.
            let cell = |x: &Vector<2>| {
                let c = (x / kernel.support_radius()).map(|v| v.floor() as i64);
                (c[1], c[0])
            };
            position.sort_by_key(|x| cell(x));
        }
        let list = UniformGrid::list(domain, kernel.support_radius(), &position);
        forms.push(list.narrow_blocks());
        let nb = Neighborhood {
            position: &position,
            neighbors: &list,
            kernel: &kernel,
            domain: &domain,
        };
        let pairs = PairGradients::new(&nb);
        let mut zero = 0;
        for i in 0..position.len() {
            let mut own = Vec::new();
            nb.for_each(i, |j, r_ij, r| {
                let g = if r > 0.0 {
                    r_ij * (kernel.dw_dr(r) / r)
                } else {
                    zero += 1;
                    Vector::zeros()
                };
                own.push((j, g));
            });
            let mut cached = Vec::new();
            pairs.for_each(i, |j, g| cached.push((j, *g)));
            assert_eq!(cached, own, "sorted {sorted}, particle {i}");
        }
        assert_eq!(zero, 2, "the two particles at one place see each other");
    }
    let blocks = forms[0].1;
    assert!(blocks > 30, "{blocks} blocks");
    assert_eq!(forms[0], (0, blocks), "unordered: every block wide");
    assert!(
        forms[1].0 > blocks / 2 && forms[1].0 < blocks,
        "in cell order: narrow but for the blocks across the periodic seam, {:?}",
        forms[1]
    );
}

/// `D(v)` is the rate of the summation density under `v`, walls included: against the central
/// difference of the summation density itself, `(ρ(x + ε v) − ρ(x − ε v))/2ε`, whose error is
/// `O(ε²)` (here about 1e-9 of the rate).
#[test]
fn the_divergence_is_the_rate_of_the_summation_density() {
    for seed in [1, 2, 3] {
        let b = block(seed, 0.1);
        let n = b.position.len();
        let rate = with_fields(&b, &vec![RHO; n], |nb, f| {
            let mut out = vec![0.0; n];
            divergence(&PairGradients::new(nb), f, &b.velocity, &mut out);
            out
        });
        let eps = 1e-5;
        let (up, down) = (
            b.density(&b.moved(&b.velocity, eps)),
            b.density(&b.moved(&b.velocity, -eps)),
        );
        let scale = rate.iter().fold(0.0f64, |m, r| m.max(r.abs()));
        let mut near_wall = 0;
        for i in (0..n).filter(|&i| b.kind[i] == Kind::Air) {
            let fd = (up[i] - down[i]) / (2.0 * eps);
            assert!(
                (rate[i] - fd).abs() < 1e-6 * scale,
                "seed {seed}, particle {i} at {:?}: D = {}, the summation density's rate {fd}",
                b.position[i],
                rate[i]
            );
            near_wall += usize::from(b.position[i][1] < 2.6 * DX);
        }
        assert!(near_wall >= 24, "{near_wall} air particles see the wall");
    }
}

/// `⟨y, D v⟩ = ⟨v, G y⟩` for any `v` and `y`: the pressure gradient is the divergence's adjoint
/// (equal air masses), so `K = D∘G` is symmetric and conjugate gradients apply. Round-off only.
#[test]
fn the_gradient_is_the_adjoint_of_the_divergence() {
    for seed in [4, 5, 6] {
        let b = block(seed, 0.1);
        let n = b.position.len();
        let y = b.random_on_air(&mut SplitMix(seed + 100));
        let (dv, gy) = with_fields(&b, &vec![RHO; n], |nb, f| {
            let mut dv = vec![0.0; n];
            divergence(&PairGradients::new(nb), f, &b.velocity, &mut dv);
            let mut gy = vec![Vector::zeros(); n];
            gradient(&PairGradients::new(nb), f, &y, &mut gy);
            (dv, gy)
        });
        let lhs: f64 = (0..n).map(|i| y[i] * dv[i]).sum();
        let rhs: f64 = (0..n).map(|i| b.velocity[i].dot(&gy[i])).sum();
        let scale: f64 = (0..n).map(|i| (y[i] * dv[i]).abs()).sum();
        assert!(
            (lhs - rhs).abs() < 1e-12 * scale,
            "seed {seed}: ⟨y, Dv⟩ = {lhs}, ⟨v, Gy⟩ = {rhs}"
        );
    }
}

/// A solve at the tolerance 1e-9 per CFL time (the step's tolerance about 4e-11, scaled by the
/// step over the block's CFL time, `step_tolerance`) from zero pressures on the jittered block
/// with its walls, the target the current density less 0.1 %: the density its returned
/// acceleration predicts, `ρ + Δt D(v + Δt a^p)`, computed here from `divergence`, meets the
/// target to the step's tolerance, and the report says so; one iteration fewer would not have
/// met it; solved again from its own pressures it takes no iteration and returns the same
/// acceleration. Without the pressure the prediction misses by the compression it must undo.
#[test]
fn a_solve_returns_pressures_that_hold_the_predicted_density() {
    let b = block(7, 0.05);
    let n = b.position.len();
    let density = b.density(&b.position);
    let rest: Vec<f64> = density.iter().map(|r| r * 0.999).collect();
    let dt = 2e-3;
    let params = IisphParams {
        tolerance: 1e-9,
        max_iterations: 5000,
        courant: 0.25,
        free_level: false,
        correction: DensityCorrection::PerStep,
        correction_flow_steps: 1.0,
        prediction: DensityPrediction::Linear,
        max_particle_error: None,
    };
    let (report, predicted, unpressured) = with_fields(&b, &rest, |nb, f| {
        let mut p = vec![0.0; n];
        let mut ap = vec![Vector::zeros(); n];
        let report = solve(nb, f, dt, f64::INFINITY, &params, &mut p, &mut ap);
        // Warm-started from its own answer, a second solve takes no iteration and returns the
        // same acceleration.
        let mut again = vec![Vector::zeros(); n];
        let second = solve(
            nb,
            f,
            dt,
            f64::INFINITY,
            &params,
            &mut p.clone(),
            &mut again,
        );
        let scale = ap.iter().fold(0.0f64, |m, a| m.max(a.norm()));
        assert!(second.converged && second.iterations == 0, "{second:?}");
        for i in 0..n {
            assert!(
                (again[i] - ap[i]).norm() <= 1e-9 * scale,
                "particle {i}: {:?} against {:?}",
                again[i],
                ap[i]
            );
        }
        let v_new: Vec<Vector<2>> = (0..n).map(|i| b.velocity[i] + ap[i] * dt).collect();
        let (mut with, mut without) = (vec![0.0; n], vec![0.0; n]);
        divergence(&PairGradients::new(nb), f, &v_new, &mut with);
        divergence(&PairGradients::new(nb), f, &b.velocity, &mut without);
        (report, with, without)
    });
    assert!(report.converged && report.iterations > 0, "{report:?}");
    assert_eq!(report.scene_tolerance, params.tolerance, "{report:?}");
    let mean = |rate: &[f64]| {
        let air: Vec<usize> = (0..n).filter(|&i| b.kind[i] == Kind::Air).collect();
        air.iter()
            .map(|&i| ((density[i] + dt * rate[i]) / rest[i] - 1.0).abs())
            .sum::<f64>()
            / air.len() as f64
    };
    let (held, free) = (mean(&predicted), mean(&unpressured));
    assert!(
        report.tolerance < 1e-10
            && held <= report.tolerance * (1.0 + 1e-6)
            && (held - report.mean_density_error).abs() < 1e-12,
        "mean predicted error {held}, the report's {}",
        report.mean_density_error
    );
    assert!(free > 5e-4, "without pressure the error is {free}");
    // The solve stops at the first iterate within the tolerance: one iteration fewer leaves the
    // mean error above it.
    let short = IisphParams {
        max_iterations: report.iterations - 1,
        ..params
    };
    let fewer = with_fields(&b, &rest, |nb, f| {
        let (mut p, mut ap) = (vec![0.0; n], vec![Vector::zeros(); n]);
        solve(nb, f, dt, f64::INFINITY, &short, &mut p, &mut ap)
    });
    assert!(
        !fewer.converged && fewer.mean_density_error > fewer.tolerance,
        "{fewer:?}"
    );
}

/// Under the correction per flow step ([`DensityCorrection::PerFlowStep`]) a solve holds each
/// air particle part way to its rest density: a 2 ms step of an 8 ms flow step corrects a
/// quarter of the error, so the density after the step, `ρ + Δt D(v + Δt a^p)` from the returned
/// acceleration, is `ρ + (ρ_rest − ρ)/4` (the jittered block's errors are of order 1 %), and the
/// report's errors are those densities' own against the rest density. With the step at the flow's
/// (a share of 1) the solve is the correction per step's, to the bit.
#[test]
fn a_solve_per_flow_step_holds_the_density_part_way_to_rest() {
    let b = block(11, 0.05);
    let n = b.position.len();
    let density = b.density(&b.position);
    let rest = vec![RHO; n];
    let air: Vec<usize> = (0..n).filter(|&i| b.kind[i] == Kind::Air).collect();
    let dt = 2e-3;
    let params = |correction| IisphParams {
        tolerance: 1e-9,
        max_iterations: 5000,
        courant: 0.25,
        free_level: false,
        correction,
        correction_flow_steps: 1.0,
        prediction: DensityPrediction::Linear,
        max_particle_error: None,
    };
    let run = |correction, flow_step: f64| {
        with_fields(&b, &rest, |nb, f| {
            let mut p = vec![0.0; n];
            let mut ap = vec![Vector::zeros(); n];
            let report = solve(nb, f, dt, flow_step, &params(correction), &mut p, &mut ap);
            let v_new: Vec<Vector<2>> = (0..n).map(|i| b.velocity[i] + ap[i] * dt).collect();
            let mut rate = vec![0.0; n];
            divergence(&PairGradients::new(nb), f, &v_new, &mut rate);
            let after: Vec<f64> = (0..n).map(|i| density[i] + dt * rate[i]).collect();
            (report, p, after)
        })
    };
    let (report, _, after) = run(DensityCorrection::PerFlowStep, 4.0 * dt);
    assert!(report.converged && report.iterations > 0, "{report:?}");
    let mean = |e: &dyn Fn(usize) -> f64| air.iter().map(|&i| e(i)).sum::<f64>() / air.len() as f64;
    let start = mean(&|i| (density[i] / rest[i] - 1.0).abs());
    assert!(start > 3e-3, "the block's mean density error {start}");
    let off_target =
        mean(&|i| (after[i] - (density[i] + 0.25 * (rest[i] - density[i]))).abs() / rest[i]);
    assert!(
        off_target <= report.tolerance * (1.0 + 1e-6),
        "mean distance from a quarter way to rest {off_target}, tolerance {}",
        report.tolerance
    );
    let left = mean(&|i| (after[i] / rest[i] - 1.0).abs());
    let worst = air
        .iter()
        .map(|&i| (after[i] / rest[i] - 1.0).abs())
        .fold(0.0, f64::max);
    assert!(
        (left - report.mean_density_error).abs() < 1e-12
            && (worst - report.max_density_error).abs() < 1e-12,
        "errors after the step {left} (largest {worst}), the report's {report:?}"
    );
    assert!(
        (left / start - 0.75).abs() < 0.01,
        "three quarters of the error left: {left} of {start}"
    );
    // A share of 1: the solve per step's.
    let (whole, p_whole, _) = run(DensityCorrection::PerFlowStep, dt);
    let (per_step, p_step, _) = run(DensityCorrection::PerStep, 4.0 * dt);
    assert!(
        whole == per_step && p_whole == p_step,
        "{whole:?} against {per_step:?}"
    );
}

/// Without walls nothing holds the pressure's level, and the mean of a density error is not the
/// solver's to remove (the box's volume is fixed): with `free_level` a solve on a jittered
/// periodic block returns pressures whose `p/ρ²` has zero mean, and a uniform compression (the same
/// density taken off every particle's target) added to the target
/// leaves them as they were (to 1e-6 of their size), the target's shape alone setting them.
/// Without it, the same uniform part drives a pressure level tens of times the shape's pressures
/// (the conjugate gradients follow the near-null uniform mode), which pulled the particles of the
/// Taylor–Green vortex together within three steps (`verify::taylor_green`). Corrected per flow
/// step (a quarter of the error a step), the uniform part still leaves the pressures as they
/// were, and the error the solve reports leaves out the uniform part it carries into the next
/// step (the reports with and without it within 1 % of each other).
#[test]
fn a_solve_without_walls_leaves_the_uniform_density_error_alone() {
    let b = periodic_box(12, 9, 0.0);
    let n = b.position.len();
    let side = 12.0 * DX;
    let density = b.density(&b.position);
    let shape = |i: usize| 1e-3 * (2.0 * std::f64::consts::PI * b.position[i][0] / side).sin();
    let target = |uniform: f64| -> Vec<f64> {
        (0..n)
            .map(|i| density[i] * (1.0 - shape(i)) - uniform * RHO)
            .collect()
    };
    // A flow step of 8 ms under the correction per flow step: a 2 ms step takes away a quarter.
    let solve_from = |rest: &[f64], free_level: bool, correction, start: f64| {
        let params = IisphParams {
            tolerance: 1e-9,
            max_iterations: 5000,
            courant: 0.25,
            free_level,
            correction,
            correction_flow_steps: 1.0,
            prediction: DensityPrediction::Linear,
            max_particle_error: None,
        };
        with_fields(&b, rest, |nb, f| {
            let mut p = vec![start; n];
            let mut ap = vec![Vector::zeros(); n];
            let report = solve(nb, f, 2e-3, 8e-3, &params, &mut p, &mut ap);
            (report, p)
        })
    };
    let solve_with =
        |rest: &[f64], free_level: bool, correction| solve_from(rest, free_level, correction, 0.0);
    let solve_for =
        |rest: &[f64], free_level: bool| solve_with(rest, free_level, DensityCorrection::PerStep);
    let size = |p: &[f64]| p.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let (shaped, p_shape) = solve_for(&target(0.0), true);
    let (uniform, p_both) = solve_for(&target(1e-3), true);
    assert!(
        shaped.converged && uniform.converged,
        "{shaped:?} {uniform:?}"
    );
    // The unknown is `y = p/ρ²`: its mean is 0.
    let y: Vec<f64> = (0..n)
        .map(|i| p_both[i] / (density[i] * density[i]))
        .collect();
    let mean = y.iter().sum::<f64>() / n as f64;
    assert!(mean.abs() < 1e-9 * size(&y), "mean p/ρ² {mean}");
    let moved = (0..n).fold(0.0f64, |m, i| m.max((p_both[i] - p_shape[i]).abs()));
    assert!(
        moved < 1e-6 * size(&p_shape),
        "the uniform part moved the pressures by {moved}"
    );
    // From a warm start with a mean of its own (a uniform pressure ten times the solution's
    // largest), which the solve takes out before it sums anything: the same pressures.
    let (warm, p_warm) = solve_from(
        &target(1e-3),
        true,
        DensityCorrection::PerStep,
        10.0 * size(&p_both),
    );
    assert!(warm.converged, "{warm:?}");
    let moved = (0..n).fold(0.0f64, |m, i| m.max((p_warm[i] - p_both[i]).abs()));
    assert!(
        moved < 1e-6 * size(&p_both),
        "a uniform warm start moved the pressures by {moved}"
    );
    let (_, p_fixed) = solve_for(&target(1e-3), false);
    eprintln!(
        "largest pressure: shape {:.3e}, with a uniform part {:.3e}, that without the free level {:.3e}",
        size(&p_shape),
        size(&p_both),
        size(&p_fixed)
    );
    assert!(size(&p_fixed) > 10.0 * size(&p_shape));
    // Corrected per flow step, the uniform part still leaves the pressures alone, and the error
    // the solve reports leaves out the uniform part it carries on: it is the shape's alone.
    let per_flow = DensityCorrection::PerFlowStep;
    let (shaped, p_shape) = solve_with(&target(0.0), true, per_flow);
    let (uniform, p_both) = solve_with(&target(1e-3), true, per_flow);
    assert!(
        shaped.converged && uniform.converged,
        "{shaped:?} {uniform:?}"
    );
    let moved = (0..n).fold(0.0f64, |m, i| m.max((p_both[i] - p_shape[i]).abs()));
    assert!(
        moved < 1e-6 * size(&p_shape),
        "per flow step the uniform part moved the pressures by {moved}"
    );
    assert!(
        (uniform.mean_density_error - shaped.mean_density_error).abs()
            < 0.01 * shaped.mean_density_error,
        "reported errors {} with the uniform part, {} without",
        uniform.mean_density_error,
        shaped.mean_density_error
    );
}

/// A solve in storage kept from earlier solves ([`solve_reusing`], as the CPU back end keeps it
/// from step to step) returns the pressures, accelerations and report of a solve in fresh
/// storage, bit for bit: after the particles have moved, so that every pair's gradient is
/// another, and when the storage passes through a larger system of two blocks of the neighbour
/// list (2,650 particles) and back.
#[test]
fn a_solve_in_kept_storage_is_a_fresh_solves_bit_for_bit() {
    let params = IisphParams {
        tolerance: 1e-8,
        max_iterations: 500,
        courant: 0.25,
        free_level: false,
        correction: DensityCorrection::PerStep,
        correction_flow_steps: 1.0,
        prediction: DensityPrediction::Linear,
        max_particle_error: None,
    };
    let dt = 2e-3;
    type Solved = (
        dewsph::physics::iisph::SolveReport,
        Vec<f64>,
        Vec<Vector<2>>,
    );
    let solve_on = |b: &Block, storage: Option<&mut dewsph::physics::iisph::GradientStorage<2>>| {
        let n = b.position.len();
        with_fields(b, &vec![RHO; n], |nb, f| {
            let (mut p, mut ap) = (vec![0.0; n], vec![Vector::zeros(); n]);
            let report = match storage {
                Some(s) => solve_reusing(nb, f, dt, f64::INFINITY, &params, s, &mut p, &mut ap),
                None => solve(nb, f, dt, f64::INFINITY, &params, &mut p, &mut ap),
            };
            (report, p, ap)
        })
    };
    let bits = |(r, p, a): &Solved| {
        let mut v: Vec<u64> = p.iter().map(|x| x.to_bits()).collect();
        v.extend(a.iter().flat_map(|x| x.iter().map(|c| c.to_bits())));
        (r.iterations, r.mean_density_error.to_bits(), v)
    };
    let mut storage = dewsph::physics::iisph::GradientStorage::default();
    let mut b = block(5, 0.05);
    let first = solve_on(&b, Some(&mut storage));
    assert!(first.0.iterations > 0, "{:?}", first.0);
    let large = block_of(50, 6, 0.05);
    assert!(large.position.len() > 2048, "two blocks of the list");
    let kept_large = solve_on(&large, Some(&mut storage));
    assert!(kept_large.0.iterations > 0, "{:?}", kept_large.0);
    assert_eq!(
        bits(&kept_large),
        bits(&solve_on(&large, None)),
        "the larger system"
    );
    // Moved by up to a fifth of a spacing.
    let v = b.velocity.clone();
    b.position = b.moved(&v, 0.2 * DX / 0.05);
    let again = solve_on(&b, Some(&mut storage));
    assert!(again.0.iterations > 0, "{:?}", again.0);
    assert_eq!(
        bits(&again),
        bits(&solve_on(&b, None)),
        "kept storage against fresh"
    );
    assert_ne!(bits(&again), bits(&first), "the particles did not move");
}

/// `gradient` and `divergence` read nothing of a solid's own `y` or `v`: the walls stand at rest
/// and carry no `y` of their own (their term is the air particle's `Ψ_b y_i`), whatever the caller
/// gives them.
#[test]
fn the_sweeps_ignore_what_a_caller_gives_the_solids() {
    let b = block(9, 0.05);
    let n = b.position.len();
    let mut rng = SplitMix(13);
    let y = b.random_on_air(&mut rng);
    let (y_junk, v_junk): (Vec<f64>, Vec<Vector<2>>) = (0..n)
        .map(|i| {
            if b.kind[i] == Kind::Air {
                (y[i], b.velocity[i])
            } else {
                let s = rng.symmetric();
                (s, Vector::<2>::new(s, -s))
            }
        })
        .unzip();
    with_fields(&b, &vec![RHO; n], |nb, f| {
        let pairs = PairGradients::new(nb);
        let (mut d0, mut d1) = (vec![0.0; n], vec![0.0; n]);
        divergence(&pairs, f, &b.velocity, &mut d0);
        divergence(&pairs, f, &v_junk, &mut d1);
        assert_eq!(d0, d1, "the divergence read a solid's velocity");
        let (mut g0, mut g1) = (vec![Vector::zeros(); n], vec![Vector::zeros(); n]);
        gradient(&pairs, f, &y, &mut g0);
        gradient(&pairs, f, &y_junk, &mut g1);
        assert_eq!(g0, g1, "the gradient read a solid's y");
    });
}
