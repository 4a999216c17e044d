//! Implicit incompressible SPH (Ihmsen et al. 2014, "Implicit Incompressible SPH", IEEE TVCG
//! 20(3)): the pressures that make the density after the step equal the rest density, so that the
//! time step is bound by the flow (CFL, forces, diffusion) and not by a numerical sound speed.
//!
//! The step, with `a⁰` the non-pressure acceleration (viscosity, body forces, Eq. 2) of the force
//! pass and `v* = v + Δt a⁰`:
//!
//! * the density the advection alone would give, from the continuity equation with the kernel sums
//!   of the summation density: `ρ*_i = ρ_i + Δt D(v*)_i`, `D(v)_i = Σ_air m_j (v_i − v_j)·∇W_ij +
//!   Σ_wall Ψ_b v_i·∇W_ib` ([`divergence`]), walls at rest and standing for `Ψ_b = ρ_w,b V`, their
//!   share of the summation density ([`super::fluid::summation_density`]);
//! * the pressure acceleration `a^p = −G(y)`, `y = p/ρ²`, `G(y)_i = Σ_air m_j (y_i + y_j)∇W_ij +
//!   Σ_wall Ψ_b y_i ∇W_ib` ([`gradient`]): the weakly compressible scheme's air–air pair force and,
//!   at walls, Akinci et al. 2012's boundary term (the air's own pressure, once);
//! * the pressure equation `Δt² D(a^p) = ρ_rest − ρ*`, that is `K y = −(ρ_rest − ρ*)/Δt²` with
//!   `K = D∘G`. With equal air masses `G` is the transpose of `D`, so `K` is symmetric and positive
//!   semi-definite and the system is solved by conjugate gradients with a Jacobi preconditioner,
//!   from the last step's pressures. Ihmsen et al. iterate it by relaxed Jacobi (`ω = 0.5`); here
//!   that diverged in the bulk of a 3D lattice at `h = 1.3 Δx`, and pressure mirroring at walls
//!   (`p_b = p_i`, which would make a uniform pressure exert no net force there) breaks the symmetry
//!   and made the system indefinite;
//! * without walls (a periodic box of air), a uniform `y` exerts a force only through the particles'
//!   disorder (`G(1)_i = 2 ∇ρ_i`), so `K` is nearly singular along it, while the mean of the
//!   density error is a property of the particles' arrangement in a box of fixed volume that no
//!   pressure can undo: the conjugate gradients then grew a uniform pressure hundreds of times the
//!   flow's dynamic pressure in three steps of the Taylor–Green vortex, which, through the
//!   disorder, pulled the particles together. There ([`IisphParams::free_level`]) the solve is
//!   the projected one on `y` of zero mean over the air: the residual and the preconditioned
//!   residual are held at zero mean, so the right-hand side's mean (the mean density error) is
//!   left and every iterate keeps the warm start's mean, taken out first;
//! * stopped when the mean predicted density error `|ρ*_i + Δt² D(a^p)_i − ρ_rest,i|/ρ_rest,i` over
//!   the air is at most the step's tolerance ([`step_tolerance`]), or at the iteration limit;
//! * under [`DensityCorrection::PerFlowStep`], `ρ_rest` in the pressure equation and the stopping
//!   test is replaced by `ρ_i + s (ρ_rest,i − ρ_i)`: a step of `Δt` corrects the share
//!   `s = min(1, Δt/(k Δt_flow))` of the density error it starts with ([`correction_share`]), while
//!   the divergence of `v*` is still removed whole;
//! * under [`DensityPrediction::AtMovedPositions`], once the linear system is solved, the density
//!   the kernel sums give at the positions the step moves the particles to replaces the linear
//!   prediction (less its mean over the air, which in a box of fixed volume no pressure changes),
//!   and the solve goes on from its pressures to hold that (`moved.rs`);
//! * with [`IisphParams::max_particle_error`] `L`, a solve also goes on while any air particle's
//!   predicted error passes `L`, and the correction per flow step carries at most `L/2` of a
//!   particle's error into the next step.
//!
//! The scene's tolerance holds per CFL time of the flow, `t_c = C h/|v*|max` (`C` the Courant
//! number of the time step's CFL limit), not per step ([`step_tolerance`]): a density error `r`
//! left by a step is a divergence error `r/Δt`, a velocity error of order `r h/Δt`, which at a
//! fixed `r` grows without bound as the step shrinks, and the solve's corrections of it then drive
//! the flow. Scaled by `Δt/t_c`, it stays under `tolerance · |v*|max/C` whatever the step; at the
//! CFL step itself the tolerance is Ihmsen et al.'s, per step (`docs/flow.md`).
//!
//! Every sum is a gather over the neighbour list in its order and every dot product is summed in
//! particle order, so the pressures are the same bits with any number of threads. The operator
//! `K` and its pieces are in `operator.rs`, the conjugate gradients in `krylov.rs`.

mod krylov;
mod moved;
mod operator;

use rayon::prelude::*;

use super::Neighborhood;
use crate::particles::{Kind, Vector};
use krylov::Krylov;
pub use moved::kernel_sum_change;
pub use operator::{GradientStorage, PairGradients, divergence, gradient};
use operator::{diagonal_at, divergence_at, divergence_with, gradient_at, gradient_with, weights};

/// The settings of a solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IisphParams {
    /// Largest mean density error the solve stops at (a fraction): `|ρ/ρ_rest − 1|`, or the
    /// distance from the density it holds the air to under [`DensityCorrection::PerFlowStep`]
    /// (`|ρ − ρ_target|/ρ_rest`).
    pub tolerance: f64,
    /// Iteration limit; a solve that reaches it reports `converged = false`.
    pub max_iterations: usize,
    /// Courant number `C` of the time step's CFL limit: the flow's CFL time is `C h/|v|max`
    /// ([`step_tolerance`]).
    pub courant: f64,
    /// Whether no wall holds the pressure's level (a scene without solids): the solve then works
    /// on `y = p/ρ²` of zero mean over the air and holds each density to its target (the rest
    /// density, or part way to it) less the air's mean error, which no pressure can change
    /// ([`solve`]).
    pub free_level: bool,
    /// Over what time a solve takes the air's density error back to the rest density.
    pub correction: DensityCorrection,
    /// Under [`DensityCorrection::PerFlowStep`], the number `k ≥ 1` of the flow's steps the
    /// correction is spread over ([`correction_share`]).
    pub correction_flow_steps: f64,
    /// The density the solve holds to its target: the linear prediction, or the kernel sums at
    /// the moved positions.
    pub prediction: DensityPrediction,
    /// Largest predicted density error `|ρ/ρ_rest − 1|` of one air particle a solve may stop at
    /// (`None`: only the mean is tested), among the air particles a pressure reaches (an air
    /// particle with no neighbour keeps its error whatever the pressures). Under
    /// [`DensityCorrection::PerFlowStep`] it also caps the error a particle carries into the next
    /// step at half of it, which the solve could otherwise never bring under it.
    pub max_particle_error: Option<f64>,
}

/// `fluid.density_prediction`: the density after the step a solve holds to its target.
///
/// Ihmsen et al.'s prediction `ρ + Δt D(v)` is linear in the velocities; the density the next
/// step reads is the summation density at the moved positions, whose second-order part is the
/// kernel's curvature times the pairs' relative motion. Where that motion is a sizeable fraction
/// of `h` over a step, as at the implicit solver's long steps, the two part: on Part A's bench
/// scene under the implicit solver, beside the cold floor, the density found was up to 2.2 times
/// the error predicted a step before (`docs/flow.md`).
#[derive(serde::Deserialize, serde::Serialize, Clone, Copy, Debug, Default, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum DensityPrediction {
    /// `ρ + Δt D(v)`, Ihmsen et al.'s.
    #[default]
    Linear,
    /// Once the linear system is solved, its prediction is corrected to the kernel sums at the
    /// positions the step moves the particles to, `x + Δt v` with the solved `v`, over the
    /// step's neighbour list ([`kernel_sum_change`]), less the correction's mean over the air,
    /// and the solve goes on from its pressures to hold that. The mean is left out because no
    /// pressure can change it in a box of fixed volume (the disorder of the particles' relative
    /// motion reads as a nearly uniform compression there): with it, conjugate gradients
    /// diverged on the bench scene's first step, where the mean was 8.7e-4 of the rest density.
    /// One correction; the velocities it gives are not corrected again.
    AtMovedPositions,
}

/// `fluid.density_correction`: over what time the solve takes the density error the air carries
/// into a step back to the rest density. The solve always removes the whole divergence of the
/// predicted velocity `v*`; what differs is the density it holds the air to after the step.
///
/// A density error `e` corrected within one step `Δt` asks for a velocity of order `e h/Δt`. At
/// the flow's own step that is the flow's own scale; a step cut shorter (by `time.max_time_step_s`)
/// makes the same error drive a faster spurious flow, which then leaves a larger error for the
/// next step. Spread over `k` of the flow's steps `Δt_flow`, the correction asks for at most the
/// velocity of the flow's step whatever the step (the constraint stabilisation of Baumgarte 1972,
/// "Stabilization of constraints and integrals of motion in dynamical systems", Comput. Methods
/// Appl. Mech. Eng. 1(1), with `k Δt_flow` as its time; `docs/flow.md`).
#[derive(serde::Deserialize, serde::Serialize, Clone, Copy, Debug, Default, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum DensityCorrection {
    /// Ihmsen et al.'s: the density after each step is the rest density.
    #[default]
    PerStep,
    /// A step of `Δt` takes the share `min(1, Δt/(k Δt_flow))` of each particle's density error
    /// away ([`correction_share`]): the density after the step is `ρ + s (ρ_rest − ρ)`.
    PerFlowStep,
}

/// The share `s` of each air particle's density error a step of `dt` corrects: 1 per step, and
/// `min(1, dt/(k flow_step))` per flow step (`k` = [`IisphParams::correction_flow_steps`],
/// `flow_step` as in [`step_fraction`]), which is 1 where nothing bounds the flow (the step is then
/// the scene's largest, and the flow gives no time to spread the correction over).
pub fn correction_share(params: &IisphParams, dt: f64, flow_step: f64) -> f64 {
    match params.correction {
        DensityCorrection::PerStep => 1.0,
        DensityCorrection::PerFlowStep if flow_step.is_finite() => {
            (dt / (params.correction_flow_steps * flow_step)).min(1.0)
        }
        DensityCorrection::PerFlowStep => 1.0,
    }
}

/// What one solve did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveReport {
    /// Conjugate-gradient iterations taken.
    pub iterations: usize,
    /// Mean predicted density error `|ρ/ρ_rest − 1|` over the air after the step, at the
    /// pressures returned (a fraction).
    pub mean_density_error: f64,
    /// Largest predicted density error of one air particle at those pressures (a fraction). At
    /// the moved positions the prediction is the linear one corrected by the kernel sums' change
    /// less its mean over the air ([`DensityPrediction::AtMovedPositions`]), so a uniform part of
    /// the change is in neither figure.
    pub max_density_error: f64,
    /// Whether the predicted densities' mean distance from the densities the air is held to (the
    /// rest densities, or part way to them under [`DensityCorrection::PerFlowStep`]) reached the
    /// step's tolerance within the iteration limit, and, with [`IisphParams::max_particle_error`]
    /// `L`, every air particle that a pressure reaches was predicted within `L`.
    pub converged: bool,
    /// The step's tolerance ([`step_tolerance`]) the solve stopped at (a fraction).
    pub tolerance: f64,
    /// The scene's tolerance ([`IisphParams::tolerance`]) the step's is scaled down from (a
    /// fraction). A solve that ended above it left the air further from its rest density than the
    /// scene allows; one at the iteration limit but within it only missed the step's tolerance.
    pub scene_tolerance: f64,
}

/// Smallest tolerance a step is given: the round-off of the kernel sums of a summation density,
/// below which a solve could not tell its error from noise. A still or nearly still flow brings
/// the step's tolerance down to it, and its solves then run to the iteration limit and are
/// counted as unconverged: a slow flow, not a failing solve. `dewsph run` counts apart the solves
/// that ended above the scene's tolerance ([`SolveReport::scene_tolerance`]).
pub const TOLERANCE_FLOOR: f64 = 1e-12;

/// The tolerance of a step of `dt`: the scene's `params.tolerance`, which holds per CFL time of
/// the flow `t_c = C h/max_speed` (`max_speed` the largest predicted air speed `|v*|`, `h` the
/// smoothing length), times `Δt/t_c` where the step is shorter, and never below
/// [`TOLERANCE_FLOOR`]. A density error `r` left by a step is a divergence error `r/Δt`, a
/// velocity error of order `r h/Δt`; so scaled it stays under `tolerance · max_speed/C` whatever
/// the step.
pub fn step_tolerance(params: &IisphParams, dt: f64, max_speed: f64, h: f64) -> f64 {
    let fraction = (dt * max_speed / (params.courant * h)).min(1.0);
    (params.tolerance * fraction).max(TOLERANCE_FLOOR)
}

/// The step `dt` over the step the flow and its diffusion allow, `flow_step`
/// ([`crate::pipeline::timestep::flow_step`]), at most 1 and 0 where nothing bounds the flow.
/// The particle shift of a step under the implicit solver is scaled by it, so that per unit time
/// it is what it is at the flow's step, however far `time.max_time_step_s` cuts the step (the
/// shift's per-step limit is scaled with it, [`super::shifting::shift`]).
pub fn step_fraction(dt: f64, flow_step: f64) -> f64 {
    (dt / flow_step).min(1.0)
}

/// The fields the solve reads; `wall_rest` is the walls' `ρ_w,b` of the density pass, `rest` each
/// air particle's rest density.
pub struct IisphFields<'a, const D: usize> {
    /// Air or solid, per particle.
    pub kind: &'a [Kind],
    /// Mass, kg (every air particle the same: the equation is symmetric only then).
    pub mass: &'a [f64],
    /// Summation density of this step's density pass, kg/m³.
    pub density: &'a [f64],
    /// Velocity at the step's start, m/s.
    pub velocity: &'a [Vector<D>],
    /// Non-pressure acceleration of the force pass, m/s².
    pub acceleration: &'a [Vector<D>],
    /// The walls' rest density `ρ_w,b`, kg/m³.
    pub wall_rest: &'a [f64],
    /// The rest density each air particle is held to, kg/m³.
    pub rest: &'a [f64],
    /// The lattice volume `V` a wall particle stands for, m^D.
    pub lattice_volume: f64,
}

/// Solves for the pressures of a step of length `dt` (`pressure` holds the warm start on entry,
/// the solution on return; solids get 0) and writes the pressure acceleration of each air
/// particle into `pressure_acceleration` (zero for solids). `flow_step` is the step the flow
/// allows, which a correction per flow step spreads the density error over
/// ([`correction_share`]).
pub fn solve<const D: usize>(
    nb: &Neighborhood<D>,
    f: &IisphFields<D>,
    dt: f64,
    flow_step: f64,
    params: &IisphParams,
    pressure: &mut [f64],
    pressure_acceleration: &mut [Vector<D>],
) -> SolveReport {
    let mut storage = GradientStorage::default();
    solve_reusing(
        nb,
        f,
        dt,
        flow_step,
        params,
        &mut storage,
        pressure,
        pressure_acceleration,
    )
}

/// [`solve`] with the pair gradients' storage kept in `storage` between solves
/// ([`PairGradients::reusing`]): the same pressures, for the memory the gradients take (24 bytes
/// a pair in 3D) held between steps. On Part A's 100k scene under the implicit solver at the
/// flow's step, a solve then took about 66 ms before its first iteration (26 of them finding the
/// gradients) and 12–13 ms an iteration, 12 of them applying `K` (`operator.rs`), on a quiet
/// stretch. On a later one, summing the row sums below as the gradients are found took the time
/// before the first iteration from 70–75 ms to 62–68 ms.
#[allow(clippy::too_many_arguments)]
pub fn solve_reusing<const D: usize>(
    nb: &Neighborhood<D>,
    f: &IisphFields<D>,
    dt: f64,
    flow_step: f64,
    params: &IisphParams,
    storage: &mut GradientStorage<D>,
    pressure: &mut [f64],
    pressure_acceleration: &mut [Vector<D>],
) -> SolveReport {
    let n = f.kind.len();
    let air = |j: usize| f.kind[j] == Kind::Air;
    let v_star: Vec<Vector<D>> = (0..n)
        .into_par_iter()
        .map(|i| {
            if air(i) {
                f.velocity[i] + f.acceleration[i] * dt
            } else {
                Vector::zeros()
            }
        })
        .collect();
    let max_speed = (0..n)
        .filter(|&i| air(i))
        .fold(0.0f64, |m, i| m.max(v_star[i].norm()));
    let tolerance = step_tolerance(params, dt, max_speed, nb.kernel.smoothing_length());
    // The density each air particle is held to after the step, `ρ + s (ρ_rest − ρ)`: the rest
    // density itself at a share of 1, taken as it is so that the correction per step is what it
    // was, bit for bit, at any density.
    let share = correction_share(params, dt, flow_step);
    let target: std::borrow::Cow<[f64]> = if share == 1.0 {
        std::borrow::Cow::Borrowed(f.rest)
    } else {
        (0..n)
            .map(|i| {
                f.density[i]
                    + particle_share(params, share, f.density[i], f.rest[i])
                        * (f.rest[i] - f.density[i])
            })
            .collect()
    };
    // Without walls the air's mean density error is no pressure's to change (`free_level`): the
    // reported error leaves out the uniform part of what the target carries on, as the solve
    // leaves out the uniform part of the right-hand side (0 at a share of 1).
    let carried = if params.free_level && share < 1.0 {
        let (sum, count) = (0..n).filter(|&i| air(i)).fold((0.0, 0usize), |(s, c), i| {
            (s + (target[i] - f.rest[i]), c + 1)
        });
        sum / count.max(1) as f64
    } else {
        0.0
    };
    // y = p/ρ², from the warm start.
    let mut y: Vec<f64> = (0..n)
        .map(|i| {
            if air(i) {
                pressure[i] / (f.density[i] * f.density[i])
            } else {
                0.0
            }
        })
        .collect();
    let project = |x: &mut [f64]| {
        if params.free_level {
            remove_air_mean(f.kind, x);
        }
    };
    project(&mut y);
    // What the solve sums over each row once, summed as the row's gradients are found: `D(v*)`
    // for the right-hand side, the warm start's `G(y)`, and `K`'s inverse diagonal (whether or
    // not the warm start holds: the row is in the cache). The same row sums as the sweeps'.
    let w = weights(f);
    let (pairs, rows) = PairGradients::reusing_with(nb, std::mem::take(storage), |i, row| {
        (
            divergence_at(row.clone(), f, &w, &v_star, i),
            gradient_at(row.clone(), f, &w, &y, i),
            diagonal_at(row, f, &w, i),
        )
    });
    let (mut rhs, (mut g, precondition)): (Vec<f64>, (Vec<Vector<D>>, Vec<f64>)) =
        rows.into_iter().map(|(d, g, k)| (d, (g, k))).unzip();
    let moved = params.prediction == DensityPrediction::AtMovedPositions;
    let advected_rate = if moved { rhs.clone() } else { Vec::new() };
    // b = −(ρ_target − ρ*)/Δt², the right-hand side of K y = b.
    let dt2 = dt * dt;
    rhs.par_iter_mut().enumerate().for_each(|(i, b)| {
        *b = if air(i) {
            -(target[i] - (f.density[i] + dt * *b)) / dt2
        } else {
            0.0
        };
    });
    let mut ky = vec![0.0; n];
    divergence_with(&pairs, f, &w, &g, &mut ky);
    let mut r: Vec<f64> = (0..n).map(|i| rhs[i] - ky[i]).collect();
    project(&mut r);
    let stop = |r: &[f64]| {
        measure(
            f,
            dt2,
            r,
            &target,
            carried,
            tolerance,
            params,
            &precondition,
        )
    };
    let krylov = Krylov {
        pairs: &pairs,
        f,
        w: &w,
        precondition: &precondition,
        project: &project,
    };
    // `g` holds `G(y)` of the warm start; it is found again wherever the iterations move `y`.
    // At the moved positions `G(y)` and `K y` are carried along instead (`Krylov::iterate`),
    // each `y += α d` adding `α G(d)` and `α K d`, so that no sweep finds them again.
    let mut carried_sums = moved.then(|| (g.clone(), ky.clone()));
    let mut report = stop(&r);
    if !report.converged && params.max_iterations > 0 {
        report = krylov.iterate(
            &mut y,
            &mut r,
            params.max_iterations,
            &mut g,
            &mut ky,
            carried_sums.as_mut(),
            &stop,
        );
        if !moved {
            gradient_with(&pairs, f, &w, &y, &mut g);
        }
    }
    if let Some(sums) = carried_sums.as_mut() {
        // The velocities after the step, and the summation density's change as they move the
        // particles, beyond the linear prediction `Δt D(v) = Δt (D(v*) − Δt K y)` the residual
        // holds.
        let v_new: Vec<Vector<D>> = (0..n).map(|i| v_star[i] - sums.0[i] * dt).collect();
        let mut excess = kernel_sum_change(nb, f, &w, &v_new, dt);
        for i in (0..n).filter(|&i| air(i)) {
            excess[i] -= dt * (advected_rate[i] - dt * sums.1[i]);
        }
        remove_air_mean(f.kind, &mut excess);
        for i in (0..n).filter(|&i| air(i)) {
            r[i] += excess[i] / dt2;
        }
        project(&mut r);
        let done = report.iterations;
        report = stop(&r);
        if !report.converged && done < params.max_iterations {
            report = krylov.iterate(
                &mut y,
                &mut r,
                params.max_iterations - done,
                &mut g,
                &mut ky,
                Some(sums),
                &stop,
            );
        }
        report.iterations += done;
        g.copy_from_slice(&sums.0);
    }
    for (a, gi) in pressure_acceleration.iter_mut().zip(&g) {
        *a = -*gi;
    }
    for i in 0..n {
        pressure[i] = if air(i) {
            y[i] * f.density[i] * f.density[i]
        } else {
            0.0
        };
    }
    *storage = pairs.into_storage();
    report
}

/// The report of residual `r` (no iterations counted). Air particle `i`'s predicted density
/// after the step is `ρ_target,i + Δt² r_i`: the solve has converged when the mean of
/// `|Δt² r_i|/ρ_rest,i` (its distance from the density it is held to) is within `tolerance`, and
/// the density error it reports is the predicted density's own, `|ρ_target,i − ρ_rest,i −
/// carried + Δt² r_i|/ρ_rest,i` (the two are the same where the whole error is corrected);
/// `carried` is the uniform part of `ρ_target − ρ_rest` no pressure can change, 0 but without
/// walls. The particle limit is tested on the air particles a pressure reaches (`K_ii > 0`, a
/// non-zero `inverse_diagonal`): an air particle with no neighbour keeps its error whatever the
/// pressures, and with it in the test every solve would run to the iteration limit. The reported
/// largest error is every air particle's.
#[allow(clippy::too_many_arguments)]
fn measure<const D: usize>(
    f: &IisphFields<D>,
    dt2: f64,
    r: &[f64],
    target: &[f64],
    carried: f64,
    tolerance: f64,
    params: &IisphParams,
    inverse_diagonal: &[f64],
) -> SolveReport {
    let (mut residual, mut sum, mut max, mut count) = (0.0, 0.0, 0.0f64, 0usize);
    let mut reached = 0.0f64;
    for i in (0..r.len()).filter(|&i| f.kind[i] == Kind::Air) {
        residual += (dt2 * r[i] / f.rest[i]).abs();
        let e = ((target[i] - f.rest[i] - carried + dt2 * r[i]) / f.rest[i]).abs();
        sum += e;
        max = max.max(e);
        if inverse_diagonal[i] > 0.0 {
            reached = reached.max(e);
        }
        count += 1;
    }
    let mean = |s: f64| if count > 0 { s / count as f64 } else { 0.0 };
    SolveReport {
        iterations: 0,
        mean_density_error: mean(sum),
        max_density_error: max,
        converged: mean(residual) <= tolerance
            && params
                .max_particle_error
                .is_none_or(|limit| reached <= limit),
        tolerance,
        scene_tolerance: params.tolerance,
    }
}

/// The share of air particle `i`'s density error a step corrects: the step's `share`, raised
/// where [`IisphParams::max_particle_error`] `L` is set so that at most `L/2` of it is carried
/// into the next step (for a solid, whose `rest` is 0, the step's share, unread). Without walls
/// the error a solve tests against `L` is measured less the uniform part carried on ([`measure`]),
/// so there the headroom the cap leaves is `L/2` less that part's size: a box whose mean error
/// carried on neared `L/2` would leave the solve little room, and its solves would run long.
fn particle_share(params: &IisphParams, share: f64, density: f64, rest: f64) -> f64 {
    match params.max_particle_error {
        Some(limit) if rest > 0.0 => {
            let error = ((rest - density) / rest).abs();
            if error > 0.5 * limit {
                share.max(1.0 - 0.5 * limit / error)
            } else {
                share
            }
        }
        _ => share,
    }
}

/// Subtracts the mean over the air particles from their entries (in particle order).
fn remove_air_mean(kind: &[Kind], x: &mut [f64]) {
    let (sum, count) = x
        .iter()
        .zip(kind)
        .filter(|(_, k)| **k == Kind::Air)
        .fold((0.0, 0usize), |(s, c), (v, _)| (s + v, c + 1));
    if count == 0 {
        return;
    }
    let mean = sum / count as f64;
    for (v, k) in x.iter_mut().zip(kind) {
        if *k == Kind::Air {
            *v -= mean;
        }
    }
}
