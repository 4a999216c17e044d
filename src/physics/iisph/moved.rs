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

use crate::particles::{Kind, Vector};
use crate::physics::{BATCH, Neighborhood};

/// The change of each air particle's kernel sums, `Σ_j w_j [W(|r_ij + Δt (v_i − v_j)|) − W(|r_ij|)]`,
/// over the pairs the neighbour list holds (`w_j` the neighbour's weight in the summation density,
/// [`super::operator`]'s `weights`; solids at rest, whatever `v` gives them; zero for solids).
/// Pairs that come within the support during the step are not listed and add nothing: the kernel
/// at the support's edge vanishes with its first two derivatives (the cubic spline's `(2 − q)³`),
/// so what they miss is of third order in the distance they enter by.
pub fn kernel_sum_change<const D: usize>(
    nb: &Neighborhood<D>,
    kind: &[Kind],
    w: &[f64],
    v: &[Vector<D>],
    dt: f64,
) -> Vec<f64> {
    let velocity = |j: usize| {
        if kind[j] == Kind::Air {
            v[j]
        } else {
            Vector::zeros()
        }
    };
    (0..kind.len())
        .into_par_iter()
        .map(|i| {
            if kind[i] != Kind::Air {
                return 0.0;
            }
            // The pairs go in batches of `BATCH`, their two distances first and both kernels
            // over arrays (in vector registers), then summed in list order.
            let vi = v[i];
            let mut sum = 0.0;
            let (mut at, mut moved, mut weight) = ([0.0; BATCH], [0.0; BATCH], [0.0; BATCH]);
            let (mut w_at, mut w_moved) = ([0.0; BATCH], [0.0; BATCH]);
            let mut len = 0;
            let mut flush = |len: usize, at: &[f64], moved: &[f64], weight: &[f64]| {
                nb.kernel.w_each(&at[..len], &mut w_at[..len]);
                nb.kernel.w_each(&moved[..len], &mut w_moved[..len]);
                for k in 0..len {
                    sum += weight[k] * (w_moved[k] - w_at[k]);
                }
            };
            nb.for_each(i, |j, r_ij, r| {
                at[len] = r;
                moved[len] = (r_ij + (vi - velocity(j)) * dt).norm();
                weight[len] = w[j];
                len += 1;
                if len == BATCH {
                    flush(len, &at, &moved, &weight);
                    len = 0;
                }
            });
            flush(len, &at, &moved, &weight);
            sum
        })
        .collect()
}
