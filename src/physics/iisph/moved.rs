//! The density a step's pressures give at the positions the step moves the particles to, against
//! the solve's prediction, which is linear in the velocities ([`super::DensityPrediction`]).
//!
//! The solve predicts the density after a step of `Δt` as `ρ + Δt D(v)`, the first term of the
//! summation density's change as the step moves every particle by `Δt v`. The next step's
//! density pass reads the whole change. Where a pair's relative motion over the step is a sizeable
//! fraction of `h` the second-order term is not small: the kernel is convex past `q = 2/3`, so
//! particles pressed toward one another, or toward a wall's fixed lattice, read denser than
//! predicted. On Part A's bench scene under the implicit solver the density found beside the cold
//! floor was up to 2.2 times the error predicted a step before (`docs/flow.md`).

use rayon::prelude::*;

use super::IisphFields;
use crate::particles::{Kind, Vector};
use crate::physics::{BATCH, Neighborhood};

/// The change of each air particle's summation density as the step moves the particles,
/// `m_i W(0) + Σ_j w_j W(|r_ij + Δt (v_i − v_j)|) − ρ_i`, over the pairs the neighbour list holds
/// (`w_j` the neighbour's weight in the summation density, `operator.rs`'s `weights`;
/// solids at rest, whatever `v` gives them; zero for solids). `f.density` is the summation density
/// over the same list ([`super::IisphFields::density`]), so only the moved kernel is found: one
/// distance and one kernel a pair. Summed as the change of each pair's kernel, both distances
/// and both kernels found, the correction took 55–81 ms a solve of Part A's bench scene against
/// 22–41 ms now (with `G(y)` and `K y` carried through the iterations, [`super::solve_reusing`];
/// `docs/flow.md`); the difference of the two sums loses about 1e-16 of the density to rounding,
/// against changes of 1e-4 to 1e-2 of it.
/// Pairs that come within the support during the step are not listed and add nothing: the kernel
/// at the support's edge vanishes with its first two derivatives (the cubic spline's `(2 − q)³`),
/// so what they miss is of third order in the distance they enter by.
pub fn kernel_sum_change<const D: usize>(
    nb: &Neighborhood<D>,
    f: &IisphFields<D>,
    w: &[f64],
    v: &[Vector<D>],
    dt: f64,
) -> Vec<f64> {
    let kind = f.kind;
    let velocity = |j: usize| {
        if kind[j] == Kind::Air {
            v[j]
        } else {
            Vector::zeros()
        }
    };
    let w0 = nb.kernel.w(0.0);
    (0..kind.len())
        .into_par_iter()
        .map(|i| {
            if kind[i] != Kind::Air {
                return 0.0;
            }
            // The pairs go in batches of `BATCH`, their moved distances first and the kernel
            // over the arrays (in vector registers), then summed in list order from the
            // particle's own term, as the summation density is.
            let vi = v[i];
            let mut sum = f.mass[i] * w0;
            let (mut moved, mut weight, mut kernel) = ([0.0; BATCH], [0.0; BATCH], [0.0; BATCH]);
            let mut len = 0;
            let mut flush = |len: usize, moved: &[f64], weight: &[f64]| {
                nb.kernel.w_each(&moved[..len], &mut kernel[..len]);
                for k in 0..len {
                    sum += weight[k] * kernel[k];
                }
            };
            nb.for_each(i, |j, r_ij, _| {
                moved[len] = (r_ij + (vi - velocity(j)) * dt).norm();
                weight[len] = w[j];
                len += 1;
                if len == BATCH {
                    flush(len, &moved, &weight);
                    len = 0;
                }
            });
            flush(len, &moved, &weight);
            sum - f.density[i]
        })
        .collect()
}
