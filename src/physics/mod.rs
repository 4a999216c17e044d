//! The particle passes of the paper's Part A, each a free function over slices that a test can call
//! alone. A pass reads the fields it needs, writes one output slice, and sums over the neighbours of
//! each particle in the fixed order of the [`NeighborList`], one particle per rayon task, so the result
//! is bit-for-bit the same with any number of threads.

pub mod brookshaw;
pub mod condensation_flux;
pub mod convection;
pub mod fluid;
pub mod heat;
pub mod humidity;
pub mod iisph;
pub mod phase;
pub mod shifting;
pub mod substitution;
pub mod transport;

use crate::domain::Domain;
use crate::kernel::Kernel;
use crate::neighbor::{NeighborList, Row};
use crate::particles::Vector;

/// Pairs per batch of [`Neighborhood::for_each_with`].
pub const BATCH: usize = 16;

/// Neighbours a row can have before [`Neighborhood::for_each`] widens it on the heap (a 3D
/// particle at `h = 1.3 Δx` has about 80).
const ROW_BUFFER: usize = 128;

/// What a pair's distance alone gives the force and transport sums, computed a batch at a time
/// ([`Neighborhood::for_each_kernel`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PairKernel {
    /// Brookshaw's weight `F_ij = r W'(r)/(r² + η²)` ([`brookshaw::weight`]).
    pub weight: f64,
    /// `W'(r)/r`, so that `∇_i W_ij` is `r_ij` times it ([`Kernel::gradient`]); 0 at `r = 0`.
    pub grad: f64,
}

impl PairKernel {
    /// The pairs' kernels at distances `r`.
    #[inline]
    pub fn fill<const D: usize>(kernel: &Kernel<D>, r: &[f64; BATCH], out: &mut [Self; BATCH]) {
        let h = kernel.smoothing_length();
        let mut dw = [0.0; BATCH];
        kernel.dw_dr_each(r, &mut dw);
        for ((k, &r), &dw) in out.iter_mut().zip(r).zip(&dw) {
            *k = PairKernel {
                weight: brookshaw::weight(r, dw, h),
                grad: Kernel::<D>::gradient_factor(r, dw),
            };
        }
    }
}

/// What every pair sum needs: positions, their neighbours, the kernel and the box.
#[derive(Clone, Copy)]
pub struct Neighborhood<'a, const D: usize> {
    /// Particle positions, m.
    pub position: &'a [Vector<D>],
    /// The neighbours of each particle, in the fixed order every sum follows.
    pub neighbors: &'a NeighborList,
    /// Smoothing kernel of the pair sums.
    pub kernel: &'a Kernel<D>,
    /// Box whose minimum image gives `r_ij` across periodic axes.
    pub domain: &'a Domain<D>,
}

impl<'a, const D: usize> Neighborhood<'a, D> {
    /// The same neighbourhood with its positions cut to the first `n` particles, as
    /// [`heat::ThermalFields::prefix`], for a walk that cuts every array it indexes alike
    /// ([`transport`]) so that its neighbours' indices are compared with one length.
    ///
    /// # Panics
    /// If there are fewer than `n` positions.
    #[inline]
    pub fn prefix(&self, n: usize) -> Self {
        Neighborhood {
            position: &self.position[..n],
            ..*self
        }
    }

    /// Calls `f(j, r_ij, |r_ij|)` for every neighbour `j` of `i`, in list order, one pair at a
    /// time: for the sums that need no kernel of the distance, or not all of it. A pass that
    /// reads only `j` iterates the row itself (`neighbors.of(i)`): the phase pass took 17–19 ms a
    /// step of Part A's 100k scene through [`Neighborhood::for_each_with`], 5–6 ms through this,
    /// and over the row alone 0.18–0.19 times the density pass against 0.21–0.23 through this
    /// (three runs of each build interleaved), the distances it never read no longer found.
    #[inline]
    pub fn for_each(&self, i: usize, mut f: impl FnMut(usize, Vector<D>, f64)) {
        let xi = &self.position[i];
        // A narrow row is widened into a buffer first, so that the body below is compiled once.
        let mut buf: [u32; ROW_BUFFER];
        let heap: Vec<u32>;
        let row: &[u32] = match self.neighbors.of(i) {
            Row::Wide(j) => j.as_slice(),
            Row::Narrow(base, d) => {
                let d = d.as_slice();
                if d.len() <= ROW_BUFFER {
                    buf = [0; ROW_BUFFER];
                    for (b, &d) in buf.iter_mut().zip(d) {
                        *b = base + u32::from(d);
                    }
                    &buf[..d.len()]
                } else {
                    heap = d.iter().map(|&d| base + u32::from(d)).collect();
                    &heap
                }
            }
        };
        for &j in row {
            let j = j as usize;
            let r_ij = self.domain.displacement(xi, &self.position[j]);
            f(j, r_ij, r_ij.norm());
        }
    }

    /// Calls `f(j, r_ij, |r_ij|, k_j)` for every neighbour `j` of `i`, in list order, with the
    /// pair's [`PairKernel`].
    #[inline]
    pub fn for_each_kernel(&self, i: usize, f: impl FnMut(usize, Vector<D>, f64, PairKernel)) {
        self.for_each_with(i, |r, k| PairKernel::fill(self.kernel, r, k), f);
    }

    /// Calls `f(j, r_ij, |r_ij|, W(|r_ij|))` for every neighbour `j` of `i`, in list order.
    #[inline]
    pub fn for_each_w(&self, i: usize, f: impl FnMut(usize, Vector<D>, f64, f64)) {
        self.for_each_with(i, |r, w| self.kernel.w_each(r, w), f);
    }

    /// Calls `f(j, r_ij, |r_ij|, p_j)` for every neighbour `j` of `i`, in list order, where
    /// `pre(r, p)` has set each `p` from its pair's distance (the kernel and what follows from it).
    ///
    /// The pairs go in batches of [`BATCH`]: first every pair's displacement, then their
    /// distances and `pre` over the batch's arrays, then `f` on each pair. A distance's square
    /// root and a kernel's divisions, one pair at a time, bound the force pass by the divider's
    /// throughput; over arrays they run in vector registers, several pairs an instruction. The
    /// same operations on the same operands, summed in the same order: the same bits as one pair
    /// at a time. `pre` is given whole batches, its unused tail holding the distance 0.
    ///
    /// Measured on Part A's 100k scene (`dewsph run`, 20 steps, two cores, two runs of each
    /// build interleaved): the density pass 31–33 ms → 22–24 ms, the force pass with the heat and
    /// vapour beside it 88–91 → 68–71 ms. The gain is the vector units': the same per-pair work
    /// in a loop of its own but one pair at a time (the square root and kernel per pair, not over
    /// arrays) left the force pass where it was (93 and 95 ms against 93 and 99 ms before, one
    /// session). Tried on top of this and not kept, each against this build in the same minutes:
    /// each pair's conduction coefficient computed in the batch as well (the neighbours' fields
    /// gathered into arrays first), the force pass 76 ms against 72; each neighbour's volume
    /// `m/ρ` and specific humidity divided out in the batch, 73 ms against 65: the gathers cost
    /// more than the divisions they put in vector registers. Divided out once per particle
    /// instead, before the walk, they do pay ([`transport`]). Also tried and not kept, against
    /// this loop in the same minutes (20 steps, three or four runs of each build): the row
    /// widened to full indices once and walked in slices of the batch (the force pass 51.0–55.2
    /// ms against 49.7–60.2); the minimum image picked by selects instead of branches (the force
    /// pass 53.1–57.3 ms against 53.4–60.7, the phase pass 1 ms slower); the batch's plain
    /// differences checked once for a pair past half a period, the image found only then (the
    /// force pass 64.8–67.6 ms against 53.5–70.2).
    #[inline]
    pub fn for_each_with<P: Copy + Default>(
        &self,
        i: usize,
        pre: impl Fn(&[f64; BATCH], &mut [P; BATCH]),
        mut f: impl FnMut(usize, Vector<D>, f64, P),
    ) {
        let xi = &self.position[i];
        let mut row = self.neighbors.of(i);
        let mut js = [0u32; BATCH];
        let mut rs = [Vector::<D>::zeros(); BATCH];
        let mut ds = [0.0f64; BATCH];
        let mut ps = [P::default(); BATCH];
        loop {
            let mut n = 0;
            for (k, j) in (&mut row).take(BATCH).enumerate() {
                let r_ij = self.domain.displacement(xi, &self.position[j as usize]);
                js[k] = j;
                rs[k] = r_ij;
                ds[k] = r_ij.norm_squared();
                n = k + 1;
            }
            if n == 0 {
                return;
            }
            ds[n..].fill(0.0);
            for d in &mut ds {
                *d = d.sqrt();
            }
            pre(&ds, &mut ps);
            for k in 0..n {
                f(js[k] as usize, rs[k], ds[k], ps[k]);
            }
            if n < BATCH {
                return;
            }
        }
    }
}
