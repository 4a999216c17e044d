//! Neighbour search: which particles lie within the kernel support of each particle.
//!
//! [`UniformGrid`] is the production search (a counting sort of particles by cell, then a sweep of the
//! `3^D` cells around each particle). [`brute_force`] is the `O(N²)` oracle the grid is tested against.
//! Both decide neighbours by the same strict test `|r_ij|² < support²` and list, for each particle, its
//! neighbours other than itself in a fixed order, so every pass that sums over them is deterministic.

mod candidates;
mod grid;

pub use grid::{MAX_SPLIT, SPLIT, UniformGrid};

use crate::domain::Domain;
use crate::particles::Vector;

/// Particles per block of a [`NeighborList`] (and per parallel work item of the grid's search).
pub const BLOCK: usize = 2048;

/// Neighbours of every particle, in compressed sparse rows kept in blocks of [`BLOCK`] particles:
/// the neighbours of `i` are row `offsets[i] - base .. offsets[i + 1] - base` of block `i / BLOCK`,
/// with `base = offsets[(i / BLOCK) * BLOCK]`, never including `i` itself. Each block is the rows
/// its parallel work item wrote, refilled in its own storage at the next search
/// ([`UniformGrid::neighbors_into`]): one list's worth of memory, never two. A block
/// whose indices span fewer than 65,536 particles keeps them in 16 bits, less its smallest
/// ([`Row::Narrow`]): in the cell order the runs reorder the particles into, a block's neighbours
/// lie within about two layers of cells of it, 14,000 particles in Part A's 100k scene.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct NeighborList {
    /// Row starts over all particles, one per particle plus a final end (length `N + 1`).
    pub offsets: Vec<usize>,
    /// The rows of particles `k·BLOCK ..` in block `k`.
    blocks: Vec<Rows>,
}

/// One block's rows, narrow or wide.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Rows {
    /// Indices less `base`, in 16 bits.
    Narrow { base: u32, rows: Vec<u16> },
    /// Indices as they are.
    Wide(Vec<u32>),
}

impl Default for Rows {
    fn default() -> Self {
        Rows::Narrow {
            base: 0,
            rows: Vec::new(),
        }
    }
}

impl Rows {
    /// The narrow form where the indices' span allows it, else the wide.
    fn new(list: &[u32]) -> Self {
        let mut rows = Rows::default();
        rows.refill(list);
        rows
    }

    /// Makes these rows `list`, narrow where its span allows it, in the storage they have where
    /// the form is unchanged.
    fn refill(&mut self, list: &[u32]) {
        let lo = list.iter().copied().min().unwrap_or(0);
        let hi = list.iter().copied().max().unwrap_or(0);
        if hi - lo <= u32::from(u16::MAX) {
            if !matches!(self, Rows::Narrow { .. }) {
                *self = Rows::default();
            }
            if let Rows::Narrow { base, rows } = self {
                *base = lo;
                rows.clear();
                reserve(rows, list.len());
                rows.extend(list.iter().map(|&j| (j - lo) as u16));
            }
        } else {
            if !matches!(self, Rows::Wide(_)) {
                *self = Rows::Wide(Vec::new());
            }
            if let Rows::Wide(rows) = self {
                rows.clear();
                reserve(rows, list.len());
                rows.extend_from_slice(list);
            }
        }
    }
}

/// Room for `len` entries in the empty `rows`: exactly, the first time, and 5 % over when a block
/// outgrows its storage (not the doubling of an amortised push, which over a run would leave a
/// block that grew once holding twice its rows). Storage kept per pair beside the list grows the
/// same way (`physics::iisph::GradientStorage`).
pub(crate) fn reserve<T>(rows: &mut Vec<T>, len: usize) {
    if rows.capacity() < len {
        let extra = if rows.capacity() == 0 { 0 } else { len / 20 };
        rows.reserve_exact(len + extra);
    }
}

/// The neighbours of one particle: an iterator over their indices, whose two forms a hot loop
/// can match once and then iterate as plain slices.
#[derive(Clone, Debug)]
pub enum Row<'a> {
    /// `base + d` for each `d`.
    Narrow(u32, std::slice::Iter<'a, u16>),
    /// The indices themselves.
    Wide(std::slice::Iter<'a, u32>),
}

impl Iterator for Row<'_> {
    type Item = u32;

    #[inline]
    fn next(&mut self) -> Option<u32> {
        match self {
            Row::Narrow(base, d) => d.next().map(|&d| *base + u32::from(d)),
            Row::Wide(j) => j.next().copied(),
        }
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        match self {
            Row::Narrow(_, d) => d.size_hint(),
            Row::Wide(j) => j.size_hint(),
        }
    }
}

impl ExactSizeIterator for Row<'_> {}

impl NeighborList {
    /// The list of rows `indices[offsets[i]..offsets[i + 1]]` (one array of all rows).
    pub fn from_rows(offsets: Vec<usize>, indices: &[u32]) -> Self {
        let n = offsets.len().saturating_sub(1);
        let blocks = (0..n.div_ceil(BLOCK))
            .map(|k| Rows::new(&indices[offsets[k * BLOCK]..offsets[((k + 1) * BLOCK).min(n)]]))
            .collect();
        NeighborList { offsets, blocks }
    }

    /// Where particle `i`'s row lies: its block `k = i / BLOCK` and its entries within the
    /// block's rows. Storage kept per pair beside the list (one `Vec` a block, filled row by row)
    /// finds `i`'s entries at the same place.
    #[inline]
    pub fn span(&self, i: usize) -> (usize, std::ops::Range<usize>) {
        let k = i / BLOCK;
        let start = self.offsets[k * BLOCK];
        (k, self.offsets[i] - start..self.offsets[i + 1] - start)
    }

    /// Neighbours of particle `i`, in their fixed order.
    #[inline]
    pub fn of(&self, i: usize) -> Row<'_> {
        let (k, span) = self.span(i);
        match &self.blocks[k] {
            Rows::Narrow { base, rows } => Row::Narrow(*base, rows[span].iter()),
            Rows::Wide(rows) => Row::Wide(rows[span].iter()),
        }
    }

    /// Every row, one after the other (as [`NeighborList::from_rows`] takes them).
    pub fn indices(&self) -> Vec<u32> {
        (0..self.particles()).flat_map(|i| self.of(i)).collect()
    }

    /// Number of particles the list covers.
    pub fn particles(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// Total number of (ordered) neighbour pairs.
    pub fn pairs(&self) -> usize {
        self.offsets.last().copied().unwrap_or(0)
    }

    /// How many blocks keep their rows in 16 bits, of how many.
    pub fn narrow_blocks(&self) -> (usize, usize) {
        let narrow = self
            .blocks
            .iter()
            .filter(|b| matches!(b, Rows::Narrow { .. }))
            .count();
        (narrow, self.blocks.len())
    }
}

/// The `O(N²)` oracle: every pair tested directly, neighbours listed in increasing index.
pub fn brute_force<const D: usize>(
    positions: &[Vector<D>],
    domain: &Domain<D>,
    support: f64,
) -> NeighborList {
    let mut offsets = Vec::with_capacity(positions.len() + 1);
    let mut indices = Vec::new();
    offsets.push(0);
    let s2 = support * support;
    for (i, xi) in positions.iter().enumerate() {
        for (j, xj) in positions.iter().enumerate() {
            if i != j && domain.displacement(xi, xj).norm_squared() < s2 {
                indices.push(j as u32);
            }
        }
        offsets.push(indices.len());
    }
    NeighborList::from_rows(offsets, &indices)
}
