//! Uniform-grid neighbour search with a counting sort by cell (Green 2008, "Particle simulation using
//! CUDA"; Ihmsen et al. 2011 compare it with hashing). Cells are at least `support / split` wide, so
//! the neighbours of a particle lie within `split` cells of its own along each axis, and the search
//! visits only the cells whose box comes within the support of the particle: a cell that cannot
//! hold a neighbour is skipped, one that can is swept whole, so the list is the same, in the same
//! order, as a sweep of every cell within `split`.
//!
//! [`UniformGrid::new`] builds one cell per support ([`SPLIT`]). Finer cells test fewer
//! candidates: at `split = 2` the cells that meet a ball of two cells' radius fill on average
//! `1 + 12 + 12π + 32π/3 ≈ 84` cells' volume (Steiner's formula for a cube and a ball), where the
//! `3^3` cells of a one-support grid fill `27 · 8 = 216`, 2.6 times more. They list the same
//! neighbours in another order, though, and the order is the order of every pair sum: a finer
//! default would change the last bits of every committed result (the cavity's included, whose
//! sweep takes an hour), so it waits for those to be recomputed (measured on Part A's 100k scene,
//! two cores: the pass took about 48 ms at `split = 1`, 49 ms before the skipping, 46 at 2).
//!
//! The candidate test, one candidate at a time, was a branch. Two forms that kept the list were
//! measured on the same scene, two runs each interleaved with it, on a later two-core machine
//! where this pass took 32–34 ms: every candidate written and the row's length advanced by the
//! test (no branch), 35 ms;
//! the kept candidates gathered in a stack buffer of 64 and appended to the row at once, no faster.
//! The candidates' distances computed 16 at a time over an array gathered from the positions,
//! then the kept ones appended without a branch, took 47–49 ms against 41 ms (two runs each,
//! interleaved). What the vector units need is the positions laid out by axis: read from one
//! plane of coordinates per axis in cell order, 16 candidates' distances at a time, and the kept
//! ones appended from a bit mask ([`UniformGrid::bin`] lays the planes out), the pass took
//! 49–66 ms against 64–74 ms (`dewsph run`, 20 steps, three runs of each build interleaved on a
//! two-core machine whose speed varied; against the density pass of the same runs, 1.35–1.47
//! times it against 1.61–1.72). Eight at a time was slower (1.74–1.76 times the density pass).
//! Appending the kept candidates with one compress store of their 16 indices to memory (AVX-512)
//! instead of the mask's loop was no faster (37.0–37.7 ms against 34.0–47.5, three runs each
//! interleaved): the compiler still assembled the mask lane by lane from the compares, and a
//! compress to memory is slow on this machine's cores. Written for AVX-512 with its intrinsics,
//! the compare's mask read from its mask register and the kept indices compressed within a
//! register and stored whole ([`UniformGrid::candidates`]), the pass took 0.81–0.85 times the
//! density pass against 1.38–1.51 for the portable loop (three runs of each build interleaved). A
//! Verlet list with a skin, kept to this very list and order, saved about 8 % of the pass for
//! 20 bytes a particle more and was not kept (`docs/performance.md`).

use rayon::prelude::*;

use super::NeighborList;
use crate::domain::Domain;
use crate::particles::Vector;

/// Particles per parallel work item when listing neighbours: each writes one block of the list,
/// the same block whatever the thread count.
const CHUNK: usize = super::BLOCK;

/// Cells per support radius of the grid the search uses ([`UniformGrid::new`]); the device's
/// search and the drop buckets ask for one cell per support by name, as they rely on it.
pub const SPLIT: usize = 1;

/// The most cells per support a grid may have (finer grids visit more rows than they save).
pub const MAX_SPLIT: usize = 3;

/// A grid over a [`Domain`], rebuilt each step from the particle positions.
#[derive(Clone, Debug)]
pub struct UniformGrid<const D: usize> {
    domain: Domain<D>,
    support: f64,
    /// Cells per support: neighbours lie within this many cells of each other along an axis.
    split: usize,
    cells: [usize; D],
    cell_width: Vector<D>,
    /// Particle indices sorted by cell, stable in particle index within a cell, then [`LANES`]
    /// zeros, so that the search's batch of 16 indices from any particle's place is in bounds.
    pub(super) sorted: Vec<u32>,
    /// `sorted[cell_start[c]..cell_start[c+1]]` are the particles in cell `c`.
    pub(super) cell_start: Vec<usize>,
    cell_of: Vec<u32>,
    /// Positions in cell order, wrapped into the box on periodic axes, one plane per axis
    /// ([`UniformGrid::plane`]), each [`LANES`] entries longer than the particles: the candidates
    /// of a cell are one contiguous run of memory along each axis, which the search reads
    /// [`LANES`] at a time.
    planes: Vec<f64>,
}

/// Candidates whose distances the search computes at once, in vector registers (at most 32: one
/// bit of a `u32` mask each).
pub(super) const LANES: usize = 16;
const _: () = assert!(LANES <= 32);

impl<const D: usize> UniformGrid<D> {
    /// A grid for neighbours closer than `support`, [`SPLIT`] cells per support.
    ///
    /// # Panics
    /// If `support` is not positive, or a periodic axis is shorter than `2 · support` (the minimum
    /// image is then ambiguous). Scene validation rejects both before a grid is built.
    pub fn new(domain: Domain<D>, support: f64) -> Self {
        Self::with_split(domain, support, SPLIT)
    }

    /// A grid for neighbours closer than `support` with cells at least `support / split` wide
    /// (`split = 1`: cells one support wide, whose `3^D` block around a point holds all its
    /// neighbours, as the device's search and the drop buckets expect).
    ///
    /// # Panics
    /// As [`UniformGrid::new`], and if `split` is not in `1..=MAX_SPLIT`.
    pub fn with_split(domain: Domain<D>, support: f64, split: usize) -> Self {
        assert!(
            support > 0.0 && support.is_finite(),
            "support radius must be positive"
        );
        assert!(
            (1..=MAX_SPLIT).contains(&split),
            "a grid has 1 to {MAX_SPLIT} cells per support, not {split}"
        );
        let width = support / split as f64;
        let extent = domain.extent();
        let mut cells = [1usize; D];
        let mut cell_width = Vector::<D>::zeros();
        for k in 0..D {
            let l = extent[k];
            if domain.periodic[k] {
                assert!(
                    l >= 2.0 * support,
                    "periodic axis {k} of length {l} is shorter than twice the support {support}"
                );
                // Periodic cells must tile the period exactly and be at least `width` wide.
                cells[k] = ((l / width).floor() as usize).max(1);
                cell_width[k] = l / cells[k] as f64;
            } else {
                cells[k] = ((l / width).ceil() as usize).clamp(1, 1 << 20);
                cell_width[k] = (l / cells[k] as f64).max(width);
            }
        }
        UniformGrid {
            domain,
            support,
            split,
            cells,
            cell_width,
            sorted: Vec::new(),
            cell_start: Vec::new(),
            cell_of: Vec::new(),
            planes: Vec::new(),
        }
    }

    /// The search radius: particles closer than this are neighbours (the kernel support `2h`), m.
    pub fn support(&self) -> f64 {
        self.support
    }

    /// Cells along each axis.
    pub fn cells(&self) -> [usize; D] {
        self.cells
    }

    /// Width of the cells along each axis (at least the support over the split).
    pub fn cell_width(&self) -> Vector<D> {
        self.cell_width
    }

    /// Integer cell coordinates of a position: positions outside an open axis are clamped to the
    /// border cell, which keeps the search exact (clamping never separates two close points by more
    /// than one cell).
    #[inline]
    pub(super) fn coords(&self, x: &Vector<D>) -> [usize; D] {
        let mut c = [0usize; D];
        for k in 0..D {
            let t = ((x[k] - self.domain.min[k]) / self.cell_width[k]).floor();
            let n = self.cells[k] as f64;
            c[k] = if self.domain.periodic[k] {
                (t.rem_euclid(n) as usize).min(self.cells[k] - 1)
            } else {
                t.clamp(0.0, n - 1.0) as usize
            };
        }
        c
    }

    #[inline]
    fn linear(&self, c: &[usize; D]) -> usize {
        let mut idx = 0;
        for k in (0..D).rev() {
            idx = idx * self.cells[k] + c[k];
        }
        idx
    }

    /// Sorts the particles into cells (a counting sort, stable by particle index).
    /// Its arrays are refilled in place, so that a run's binning allocates nothing after its first
    /// step (freed and reallocated every step, they fragmented the heap of each worker thread).
    pub fn bin(&mut self, positions: &[Vector<D>]) {
        let n_cells: usize = self.cells.iter().product();
        assert!(
            u32::try_from(n_cells).is_ok(),
            "{n_cells} cells: more than a 32-bit cell index holds"
        );
        let mut cell_of = std::mem::take(&mut self.cell_of);
        cell_of.resize(positions.len(), 0);
        cell_of
            .par_iter_mut()
            .zip(positions.par_iter())
            .for_each(|(c, x)| *c = self.linear(&self.coords(x)) as u32);
        self.cell_of = cell_of;
        self.cell_start.clear();
        self.cell_start.resize(n_cells + 1, 0);
        for &c in &self.cell_of {
            self.cell_start[c as usize + 1] += 1;
        }
        for c in 0..n_cells {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        let mut fill = self.cell_start.clone();
        self.sorted.clear();
        self.sorted.resize(positions.len() + LANES, 0);
        for (i, &c) in self.cell_of.iter().enumerate() {
            self.sorted[fill[c as usize]] = i as u32;
            fill[c as usize] += 1;
        }
        let domain = self.domain;
        let stride = positions.len() + LANES;
        self.planes.clear();
        self.planes.resize(D * stride, f64::INFINITY);
        let n = positions.len();
        let sorted = &self.sorted[..n];
        for (axis, plane) in self.planes.chunks_mut(stride).enumerate() {
            plane[..n]
                .par_chunks_mut(CHUNK)
                .zip(sorted.par_chunks(CHUNK))
                .for_each(|(plane, sorted)| {
                    for (c, &i) in plane.iter_mut().zip(sorted) {
                        let mut x = positions[i as usize];
                        domain.wrap(&mut x);
                        *c = x[axis];
                    }
                });
        }
    }

    /// The coordinates along `axis` in cell order, [`LANES`] entries past the particles.
    #[inline]
    pub(super) fn plane(&self, axis: usize) -> &[f64] {
        let stride = self.cell_of.len() + LANES;
        &self.planes[axis * stride..(axis + 1) * stride]
    }

    /// Where each cell's run starts in [`UniformGrid::cell_order`] (`cells + 1` entries).
    pub fn cell_starts(&self) -> &[usize] {
        &self.cell_start
    }

    /// Particle indices in cell order (after [`UniformGrid::bin`]): a permutation that puts
    /// particles close in space close in memory.
    pub fn cell_order(&self) -> Vec<usize> {
        self.sorted[..self.cell_of.len()]
            .iter()
            .map(|&i| i as usize)
            .collect()
    }

    /// The bounds of cell `v` along axis `k` (`v` may lie one period outside `0..cells[k]` on a
    /// periodic axis: its image there). The border cells of an open axis reach to infinity, since
    /// positions beyond the domain are clamped into them.
    #[inline]
    fn bounds(&self, k: usize, v: isize) -> (f64, f64) {
        let (lo, hi) = (
            self.domain.min[k] + v as f64 * self.cell_width[k],
            self.domain.min[k] + (v + 1) as f64 * self.cell_width[k],
        );
        if self.domain.periodic[k] {
            (lo, hi)
        } else {
            let last = self.cells[k] as isize - 1;
            (
                if v == 0 { f64::NEG_INFINITY } else { lo },
                if v == last { f64::INFINITY } else { hi },
            )
        }
    }

    /// The squared distance from `x` to cell `v` along axis `k`, less a margin of a millionth of a
    /// cell, so that rounding in the bounds never drops a cell holding a neighbour (the exact test
    /// on the positions decides).
    #[inline]
    fn gap2(&self, k: usize, v: isize, x: f64) -> f64 {
        let (lo, hi) = self.bounds(k, v);
        let d = (lo - x).max(x - hi) - 1e-6 * self.cell_width[k];
        if d > 0.0 { d * d } else { 0.0 }
    }

    /// The cell that cell index `v` along axis `k` stands for, and the shift of its image: `v` is
    /// at most one period outside `0..cells[k]`, and outside only on a periodic axis.
    #[inline]
    fn image(&self, k: usize, v: isize) -> (usize, f64) {
        let n = self.cells[k] as isize;
        if v < 0 {
            ((v + n) as usize, -self.domain.extent()[k])
        } else if v >= n {
            ((v - n) as usize, self.domain.extent()[k])
        } else {
            (v as usize, 0.0)
        }
    }

    /// Calls `visit(first, last, shift)` for runs of the cells within `split` cells of `c` (itself
    /// included) whose box comes within the support of `x` (the point `c` holds): the particles
    /// `sorted[cell_start[first]..cell_start[last + 1]]` are candidates, seen at their position
    /// plus `shift` (a period, on periodic axes whose neighbour cell wrapped). Cells along axis 0
    /// are adjacent in memory, so the cells of a row are one run unless the row wraps. Each (cell,
    /// image) is visited once; on a periodic axis of fewer than `2 · split + 1` cells the same cell
    /// may be visited as two images, of which at most one can lie within the support
    /// (`L ≥ 2 · support`).
    pub(super) fn runs(
        &self,
        c: &[usize; D],
        x: &Vector<D>,
        mut visit: impl FnMut(usize, usize, &Vector<D>),
    ) {
        let s2 = self.support * self.support;
        let span = 2 * self.split + 1;
        let reach = self.split as isize;
        // The squared gap to each cell offset along each axis, once per point (the rows share them).
        let mut gaps = [[0.0f64; 2 * MAX_SPLIT + 1]; D];
        for k in 0..D {
            for (o, g) in gaps[k][..span].iter_mut().enumerate() {
                *g = self.gap2(k, c[k] as isize + o as isize - reach, x[k]);
            }
        }
        let rows = span.pow(D as u32 - 1);
        'rows: for o in 0..rows {
            let mut shift = Vector::<D>::zeros();
            let mut base = [0usize; D];
            let mut gap = 0.0;
            let mut rest = o;
            for k in 1..D {
                let step = rest % span;
                rest /= span;
                let n = self.cells[k] as isize;
                let v = c[k] as isize + step as isize - reach;
                if !self.domain.periodic[k] && (v < 0 || v >= n) {
                    continue 'rows;
                }
                gap += gaps[k][step];
                if gap >= s2 {
                    continue 'rows;
                }
                (base[k], shift[k]) = self.image(k, v);
            }
            // The row's cells along axis 0 that come within the support: a contiguous range.
            let n0 = self.cells[0] as isize;
            let periodic = self.domain.periodic[0];
            let c0 = c[0] as isize;
            let (mut lo, mut hi) = (0usize, span - 1);
            if !periodic {
                lo = lo.max((reach - c0).max(0) as usize);
                hi = hi.min((n0 - 1 - c0 + reach) as usize);
            }
            while lo < self.split && gap + gaps[0][lo] >= s2 {
                lo += 1;
            }
            while hi > self.split && gap + gaps[0][hi] >= s2 {
                hi -= 1;
            }
            let (lo, hi) = (c0 + lo as isize - reach, c0 + hi as isize - reach);
            let row = self.linear(&base);
            if !periodic || (lo >= 0 && hi < n0) {
                visit(row + lo as usize, row + hi as usize, &shift);
            } else {
                for v in lo..=hi {
                    let mut sh = shift;
                    let w;
                    (w, sh[0]) = self.image(0, v);
                    visit(row + w, row + w, &sh);
                }
            }
        }
    }

    /// The neighbour list of `positions` in `domain` within `support`, in one call (a grid built,
    /// binned and listed): for set-up and tests, where no grid is kept between steps.
    pub fn list(domain: Domain<D>, support: f64, positions: &[Vector<D>]) -> NeighborList {
        let mut grid = Self::new(domain, support);
        grid.bin(positions);
        grid.neighbors(positions)
    }

    /// Lists the neighbours of every particle. Call [`UniformGrid::bin`] with the same positions first.
    pub fn neighbors(&self, positions: &[Vector<D>]) -> NeighborList {
        let mut list = NeighborList::default();
        self.neighbors_into(positions, &mut list);
        list
    }

    /// As [`UniformGrid::neighbors`], into `list`, reusing its storage: each block is refilled
    /// where it was, through one scratch row buffer per worker thread, so that a run's neighbour
    /// pass allocates nothing once its blocks have reached their size (a new list each step, freed
    /// and allocated on whichever thread's heap, held about 60 B a particle of Part A's 100k scene
    /// in freed memory). The contents and order are those of a fresh list.
    pub fn neighbors_into(&self, positions: &[Vector<D>], list: &mut NeighborList) {
        assert_eq!(
            positions.len(),
            self.cell_of.len(),
            "bin() the same positions before neighbors()"
        );
        thread_local! {
            static SCRATCH: std::cell::RefCell<Vec<u32>> = const { std::cell::RefCell::new(Vec::new()) };
        }
        let n = positions.len();
        let s2 = self.support * self.support;
        list.offsets.resize(n + 1, 0);
        list.offsets[0] = 0;
        list.blocks
            .resize_with(n.div_ceil(CHUNK), super::Rows::default);
        // Each row's length into `offsets[i + 1]`, then their running sum.
        list.offsets[1..]
            .par_chunks_mut(CHUNK)
            .zip(list.blocks.par_iter_mut())
            .enumerate()
            .for_each(|(chunk, (counts, rows))| {
                SCRATCH.with(|scratch| {
                    let mut scratch = scratch.borrow_mut();
                    scratch.clear();
                    for (k, count) in counts.iter_mut().enumerate() {
                        let i = chunk * CHUNK + k;
                        let mut xi = positions[i];
                        self.domain.wrap(&mut xi);
                        let before = scratch.len();
                        self.runs(&self.coords(&xi), &xi, |first, last, shift| {
                            let span = self.cell_start[first]..self.cell_start[last + 1];
                            self.candidates(span, &(xi - shift), s2, i, &mut scratch);
                        });
                        *count = scratch.len() - before;
                    }
                    // The block, narrowed where it can be, refilled in its own storage.
                    rows.refill(&scratch);
                });
            });
        for i in 0..n {
            list.offsets[i + 1] += list.offsets[i];
        }
    }
}
