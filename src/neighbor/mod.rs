//! Neighbour search: which particles lie within the kernel support of each particle.
//!
//! [`UniformGrid`] is the production search (a counting sort of particles by cell, then a sweep of the
//! `3^D` cells around each particle). [`brute_force`] is the `O(N²)` oracle the grid is tested against.
//! Both decide neighbours by the same strict test `|r_ij|² < support²` and list, for each particle, its
//! neighbours other than itself in a fixed order, so every pass that sums over them is deterministic.

mod grid;

pub use grid::UniformGrid;

use crate::domain::Domain;
use crate::particles::Vector;

/// Neighbours of every particle, in compressed sparse rows: the neighbours of `i` are
/// `indices[offsets[i]..offsets[i+1]]`, never including `i` itself.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct NeighborList {
    /// Row starts into `indices`, one per particle plus a final end (length `N + 1`).
    pub offsets: Vec<usize>,
    /// Neighbour indices of all particles, row after row.
    pub indices: Vec<u32>,
}

impl NeighborList {
    /// Neighbours of particle `i`.
    #[inline]
    pub fn of(&self, i: usize) -> &[u32] {
        &self.indices[self.offsets[i]..self.offsets[i + 1]]
    }

    /// Number of particles the list covers.
    pub fn particles(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// Total number of (ordered) neighbour pairs.
    pub fn pairs(&self) -> usize {
        self.indices.len()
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
    NeighborList { offsets, indices }
}
