//! The operator of the implicit pressure equation, `K = D∘G` ([`super`]): the pairs' kernel
//! gradients computed once a solve, the pressure gradient `G`, the summation density's rate `D`
//! (its adjoint), their product and `K`'s diagonal. Each sweep is a gather over the neighbour list
//! in its order, so the results are the same bits with any number of threads. Each sweep's row is
//! a function of its own ([`gradient_at`], [`divergence_at`], [`diagonal_at`]), which a solve also
//! calls on each row as its gradients are found ([`PairGradients::reusing_with`]).

use rayon::prelude::*;

use super::IisphFields;
use crate::neighbor::{BLOCK, NeighborList, Row};
use crate::particles::{Kind, Vector};
use crate::physics::Neighborhood;

/// The kernel gradient `∇W_ij` of every listed pair, in the neighbour list's order, in blocks of
/// [`BLOCK`] particles as the list keeps its rows. A solve computes them once, and each
/// conjugate-gradient iteration then reads them twice (`G`, then `D`) instead of finding every
/// pair's minimum image, distance and kernel derivative again, which was most of a sweep's cost.
/// Each is `r_ij` times the pair's [`crate::physics::PairKernel::grad`], the expression
/// [`crate::kernel::Kernel::gradient`] and the sweeps computed, of the same operands, so the
/// pressures are the same bits. They take `8 D` bytes a pair while
/// the solve runs; keeping only `(dW/dr)/r` (8 bytes) and the displacement recomputed was
/// measured slower (`docs/flow.md`).
pub struct PairGradients<'a, const D: usize> {
    neighbors: &'a NeighborList,
    blocks: Vec<Vec<Vector<D>>>,
}

/// The storage of a solve's pair gradients, kept from one solve to the next
/// ([`super::solve_reusing`]): one allocation a block of the neighbour list, refilled in place.
#[derive(Debug, Default)]
pub struct GradientStorage<const D: usize>(Vec<Vec<Vector<D>>>);

impl<'a, const D: usize> PairGradients<'a, D> {
    /// The gradients of `nb`'s pairs at its positions.
    pub fn new(nb: &Neighborhood<'a, D>) -> Self {
        Self::reusing(nb, GradientStorage::default())
    }

    /// [`PairGradients::new`] in the storage of earlier gradients
    /// ([`PairGradients::into_storage`]), each block's allocation filled again where it is large
    /// enough and grown as the neighbour list's blocks grow (5 % over) where it is not: the same
    /// gradients. On Part A's 100k scene (220 MB of them) finding them took 26–38 ms a solve in
    /// kept storage against 61–78 ms in fresh, whose pages the system faulted in anew at every
    /// step ([`super::solve_reusing`]).
    pub fn reusing(nb: &Neighborhood<'a, D>, storage: GradientStorage<D>) -> Self {
        Self::reusing_with(nb, storage, |_, _| ()).0
    }

    /// [`PairGradients::reusing`], and `at(i, row)` of each row as soon as its gradients are
    /// found (rows of a block in order, blocks in parallel), returned in particle order: what a
    /// solve sums over each row once (its right-hand side, the warm start's `G`, the
    /// preconditioner) is then summed while the row is in the cache, not in a sweep of its own
    /// over the 220 MB of Part A's 100k scene.
    pub(crate) fn reusing_with<R: Send>(
        nb: &Neighborhood<'a, D>,
        storage: GradientStorage<D>,
        at: impl Fn(usize, PairRow<'_, D>) -> R + Sync,
    ) -> (Self, Vec<R>) {
        let n = nb.neighbors.particles();
        let mut blocks = storage.0;
        blocks.resize_with(n.div_ceil(BLOCK), Vec::new);
        let sums: Vec<Vec<R>> = blocks
            .par_iter_mut()
            .enumerate()
            .map(|(k, grads)| {
                let particles = k * BLOCK..((k + 1) * BLOCK).min(n);
                let o = &nb.neighbors.offsets;
                grads.clear();
                crate::neighbor::reserve(grads, o[particles.end] - o[particles.start]);
                let mut out = Vec::with_capacity(particles.len());
                for i in particles {
                    let start = grads.len();
                    nb.for_each_kernel(i, |_, r_ij, _, k| grads.push(r_ij * k.grad));
                    let row = PairRow {
                        neighbours: nb.neighbors.of(i),
                        grads: &grads[start..],
                    };
                    out.push(at(i, row));
                }
                out
            })
            .collect();
        let pairs = PairGradients {
            neighbors: nb.neighbors,
            blocks,
        };
        (pairs, sums.into_iter().flatten().collect())
    }

    /// The gradients' storage, for the next [`PairGradients::reusing`].
    pub fn into_storage(self) -> GradientStorage<D> {
        GradientStorage(self.blocks)
    }

    /// Calls `f(j, ∇W_ij)` for every neighbour `j` of `i`, in list order.
    #[inline]
    pub fn for_each(&self, i: usize, f: impl FnMut(usize, &Vector<D>)) {
        self.row(i).for_each(f)
    }

    /// Particle `i`'s neighbours and their gradients.
    #[inline]
    pub(crate) fn row(&self, i: usize) -> PairRow<'_, D> {
        let (k, span) = self.neighbors.span(i);
        PairRow {
            neighbours: self.neighbors.of(i),
            grads: &self.blocks[k][span],
        }
    }
}

/// One particle's neighbours and the gradients of its pairs with them, in list order.
#[derive(Clone)]
pub(crate) struct PairRow<'r, const D: usize> {
    neighbours: Row<'r>,
    grads: &'r [Vector<D>],
}

impl<const D: usize> PairRow<'_, D> {
    /// Calls `f(j, ∇W_ij)` for every neighbour `j`, in list order.
    #[inline]
    pub(crate) fn for_each(self, mut f: impl FnMut(usize, &Vector<D>)) {
        let grads = self.grads;
        // The row's form matched once, each form a loop of its own: one loop over the row's
        // iterator, which asks the form at every pair, was slower ([`apply`]).
        debug_assert_eq!(self.neighbours.len(), grads.len());
        match self.neighbours {
            Row::Narrow(base, d) => {
                for (&d, g) in d.zip(grads) {
                    f((base + u32::from(d)) as usize, g);
                }
            }
            Row::Wide(j) => {
                for (&j, g) in j.zip(grads) {
                    f(j as usize, g);
                }
            }
        }
    }
}

/// Each particle's weight in the sweeps, its mass as a neighbour in the summation density
/// ([`crate::physics::fluid::neighbour_masses`]): `m_j` for air, `Ψ_b = ρ_w,b V` for walls. A
/// wall's `y` and `G(y)` are 0, so `w_b (y_i + y_b)` is the wall term's `Ψ_b y_i` and
/// `w_b (v_i − v_b)` its `Ψ_b v_i`, to the bit (a sum that starts at +0 is never −0, so a term of
/// −0 where the form with the wall apart gave +0 adds the same), and the sweeps need not ask
/// each neighbour's kind ([`apply`]).
pub(super) fn weights<const D: usize>(f: &IisphFields<D>) -> Vec<f64> {
    crate::physics::fluid::neighbour_masses(f.kind, f.mass, f.wall_rest, f.lattice_volume)
}

/// `G(y)_i = Σ_air m_j (y_i + y_j) ∇W_ij + Σ_wall Ψ_b y_i ∇W_ib`: minus the pressure
/// acceleration of `y = p/ρ²` (zero for solids; a solid's `y` is not read).
pub fn gradient<const D: usize>(
    pairs: &PairGradients<D>,
    f: &IisphFields<D>,
    y: &[f64],
    out: &mut [Vector<D>],
) {
    let y = on_air(f.kind, y, 0.0);
    gradient_with(pairs, f, &weights(f), &y, out);
}

/// [`gradient`] with the [`weights`] given; a solid's `y` must be 0 (the solve's are).
pub(super) fn gradient_with<const D: usize>(
    pairs: &PairGradients<D>,
    f: &IisphFields<D>,
    w: &[f64],
    y: &[f64],
    out: &mut [Vector<D>],
) {
    out.par_iter_mut().enumerate().for_each(|(i, a)| {
        *a = gradient_at(pairs.row(i), f, w, y, i);
    });
}

/// Row `i` of [`gradient_with`].
#[inline]
pub(super) fn gradient_at<const D: usize>(
    row: PairRow<D>,
    f: &IisphFields<D>,
    w: &[f64],
    y: &[f64],
    i: usize,
) -> Vector<D> {
    let mut sum = Vector::zeros();
    if f.kind[i] == Kind::Air {
        let yi = y[i];
        row.for_each(|j, g| sum += g * (w[j] * (yi + y[j])));
    }
    sum
}

/// `D(v)_i = Σ_air m_j (v_i − v_j)·∇W_ij + Σ_wall Ψ_b v_i·∇W_ib`: the rate of the summation
/// density of air particle `i` under velocities `v` (walls at rest, whatever `v` gives them; zero
/// for solids).
pub fn divergence<const D: usize>(
    pairs: &PairGradients<D>,
    f: &IisphFields<D>,
    v: &[Vector<D>],
    out: &mut [f64],
) {
    let v = on_air(f.kind, v, Vector::zeros());
    divergence_with(pairs, f, &weights(f), &v, out);
}

/// `x` with every solid's entry set to `zero`: what [`gradient_with`] and [`divergence_with`]
/// assume of a solid's entry, for the public forms' callers.
fn on_air<T: Copy>(kind: &[Kind], x: &[T], zero: T) -> Vec<T> {
    x.iter()
        .zip(kind)
        .map(|(&v, k)| if *k == Kind::Air { v } else { zero })
        .collect()
}

/// [`divergence`] with the [`weights`] given; a solid's `v` must be 0 (the solve's `v*` and
/// `G(y)` are).
pub(super) fn divergence_with<const D: usize>(
    pairs: &PairGradients<D>,
    f: &IisphFields<D>,
    w: &[f64],
    v: &[Vector<D>],
    out: &mut [f64],
) {
    out.par_iter_mut().enumerate().for_each(|(i, d)| {
        *d = divergence_at(pairs.row(i), f, w, v, i);
    });
}

/// Row `i` of [`divergence_with`].
#[inline]
pub(super) fn divergence_at<const D: usize>(
    row: PairRow<D>,
    f: &IisphFields<D>,
    w: &[f64],
    v: &[Vector<D>],
    i: usize,
) -> f64 {
    let mut sum = 0.0;
    if f.kind[i] == Kind::Air {
        let vi = v[i];
        row.for_each(|j, g| sum += w[j] * (vi - v[j]).dot(g));
    }
    sum
}

/// `K y = D(G(y))` (with `G(y)` left in `g`).
///
/// Each conjugate-gradient iteration is one of these: two sweeps over the cached gradients. On Part
/// A's 100k scene (9.19 million pairs) one takes 12–20 ms on two cores, bound mostly by reading the
/// gradients from memory: 220 MB twice, 20 ms at the 22 GB/s a plain sum read on the two cores the
/// figures below come from, whose iterations took 16–20 ms (the 12–16 ms were measured on a faster
/// stretch). Builds measured only, each against this one in the same minutes (`dewsph run`, 6 steps
/// of the bench scene under the implicit solver, three runs of each interleaved, the pressure pass
/// against the density pass of the same run; `docs/flow.md`):
/// - the gradients stored in single precision (wrong bits): 17.1–18.3 times against 20.9–21.4;
/// - four partial sums a row, so that a row's chain of additions no longer bounds it (other bits):
///   21.8–24.4 times, no faster;
/// - each pair's gradient kept once, in the row of the smaller index, the other row reading it
///   negated (the same bits, 260 MB at peak against 320): 54–70 times. The row that kept it lies a
///   layer of cells, some 5,700 rows and 7 MB of the sweep's stream, earlier, and the read misses
///   the cache; reading each pair through its place costs more than the shared half saves even
///   with no pair shared. `D` found chunk by chunk just behind `G`, so that it would read the
///   gradients `G` had just read, took as long as the two apart (18.2, 24.4, 15.9 and 16.1 ms
///   against 18.3, 23.1, 16.4 and 15.9 ms in four solves, before the weights below).
///
/// The arithmetic counts as well: summing a solve's right-hand side, warm start and
/// preconditioner as each row's gradients are found, instead of in three sweeps of their own,
/// saved about 7 ms ([`PairGradients::reusing_with`]), not the 30 ms their reads take at that
/// rate.
///
/// Measured in one process, ten applications of each form alternated in each of the scene's
/// first solves under the implicit solver at the flow's step:
/// - reading each neighbour's [`weights`] instead of asking its kind took 0.80–0.86 times as long
///   as before, and with the row's form matched once as well ([`PairRow::for_each`])
///   0.73–0.83 times, the same bits;
/// - two rows walked at once, their pairs alternated so that their sums' chains overlap, took
///   1.6–1.9 times as long.
pub(super) fn apply<const D: usize>(
    pairs: &PairGradients<D>,
    f: &IisphFields<D>,
    w: &[f64],
    y: &[f64],
    g: &mut [Vector<D>],
    out: &mut [f64],
) {
    gradient_with(pairs, f, w, y, g);
    divergence_with(pairs, f, w, g, out);
}

/// The inverse of `K`'s diagonal, the Jacobi preconditioner (0 for solids and isolated air):
/// `K_ii = Σ_air m_j (c_i + m_i ∇W_ij)·∇W_ij + Σ_wall Ψ_b c_i·∇W_ib` with
/// `c_i = Σ_air m_j ∇W_ij + Σ_wall Ψ_b ∇W_ib`, `y_i`'s part of `G(y)_i`.
#[inline]
pub(super) fn diagonal_at<const D: usize>(
    row: PairRow<D>,
    f: &IisphFields<D>,
    w: &[f64],
    i: usize,
) -> f64 {
    if f.kind[i] != Kind::Air {
        return 0.0;
    }
    let mut c = Vector::<D>::zeros();
    let mut own = 0.0;
    row.clone().for_each(|j, g| {
        c += g * w[j];
        if f.kind[j] == Kind::Air {
            own += f.mass[j] * f.mass[i] * g.norm_squared();
        }
    });
    let mut k = own;
    row.for_each(|j, g| k += w[j] * c.dot(g));
    if k > 0.0 { 1.0 / k } else { 0.0 }
}
