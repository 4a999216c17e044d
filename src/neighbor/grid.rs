//! Uniform-grid neighbour search with a counting sort by cell (Green 2008, "Particle simulation using
//! CUDA"; Ihmsen et al. 2011 compare it with hashing). Cells are at least one support radius wide, so
//! the neighbours of a particle lie in its own cell and the `3^D - 1` around it.

use rayon::prelude::*;

use super::NeighborList;
use crate::domain::Domain;
use crate::particles::Vector;

/// Particles per parallel work item when listing neighbours. Each chunk writes its own list and the
/// lists are concatenated in chunk order, so the result does not depend on the thread count.
const CHUNK: usize = 2048;

/// A grid over a [`Domain`], rebuilt each step from the particle positions.
#[derive(Clone, Debug)]
pub struct UniformGrid<const D: usize> {
    domain: Domain<D>,
    support: f64,
    cells: [usize; D],
    cell_width: Vector<D>,
    /// Particle indices sorted by cell, stable in particle index within a cell.
    sorted: Vec<u32>,
    /// `sorted[cell_start[c]..cell_start[c+1]]` are the particles in cell `c`.
    cell_start: Vec<usize>,
    cell_of: Vec<usize>,
}

impl<const D: usize> UniformGrid<D> {
    /// A grid for neighbours closer than `support`.
    ///
    /// # Panics
    /// If `support` is not positive, or a periodic axis is shorter than `2 · support` (the minimum
    /// image is then ambiguous). Scene validation rejects both before a grid is built.
    pub fn new(domain: Domain<D>, support: f64) -> Self {
        assert!(support > 0.0 && support.is_finite(), "support radius must be positive");
        let extent = domain.extent();
        let mut cells = [1usize; D];
        let mut cell_width = Vector::<D>::zeros();
        for k in 0..D {
            let l = extent[k];
            if domain.periodic[k] {
                assert!(l >= 2.0 * support, "periodic axis {k} of length {l} is shorter than twice the support {support}");
                // Periodic cells must tile the period exactly and be at least `support` wide.
                cells[k] = ((l / support).floor() as usize).max(1);
                cell_width[k] = l / cells[k] as f64;
            } else {
                cells[k] = ((l / support).ceil() as usize).clamp(1, 1 << 20);
                cell_width[k] = (l / cells[k] as f64).max(support);
            }
        }
        UniformGrid {
            domain,
            support,
            cells,
            cell_width,
            sorted: Vec::new(),
            cell_start: Vec::new(),
            cell_of: Vec::new(),
        }
    }

    pub fn support(&self) -> f64 {
        self.support
    }

    /// Cells along each axis.
    pub fn cells(&self) -> [usize; D] {
        self.cells
    }

    /// Integer cell coordinates of a position: positions outside an open axis are clamped to the
    /// border cell, which keeps the search exact (clamping never separates two close points by more
    /// than one cell).
    #[inline]
    fn coords(&self, x: &Vector<D>) -> [usize; D] {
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
    pub fn bin(&mut self, positions: &[Vector<D>]) {
        let n_cells: usize = self.cells.iter().product();
        self.cell_of = positions.par_iter().map(|x| self.linear(&self.coords(x))).collect();
        self.cell_start.clear();
        self.cell_start.resize(n_cells + 1, 0);
        for &c in &self.cell_of {
            self.cell_start[c + 1] += 1;
        }
        for c in 0..n_cells {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        let mut fill = self.cell_start.clone();
        self.sorted.clear();
        self.sorted.resize(positions.len(), 0);
        for (i, &c) in self.cell_of.iter().enumerate() {
            self.sorted[fill[c]] = i as u32;
            fill[c] += 1;
        }
    }

    /// Particle indices in cell order (after [`UniformGrid::bin`]): a permutation that puts
    /// particles close in space close in memory.
    pub fn cell_order(&self) -> Vec<usize> {
        self.sorted.iter().map(|&i| i as usize).collect()
    }

    /// The cells around cell coordinates `c` (itself included), each once, in a fixed order.
    fn around(&self, c: &[usize; D], out: &mut Vec<usize>) {
        out.clear();
        let total = 3usize.pow(D as u32);
        'offsets: for o in 0..total {
            let mut nc = [0usize; D];
            let mut rest = o;
            for k in 0..D {
                let step = (rest % 3) as isize - 1;
                rest /= 3;
                let n = self.cells[k] as isize;
                let mut v = c[k] as isize + step;
                if self.domain.periodic[k] {
                    v = v.rem_euclid(n);
                } else if v < 0 || v >= n {
                    continue 'offsets;
                }
                nc[k] = v as usize;
            }
            let lin = self.linear(&nc);
            // Periodic axes with fewer than three cells reach the same cell twice.
            if !out.contains(&lin) {
                out.push(lin);
            }
        }
    }

    /// Lists the neighbours of every particle. Call [`UniformGrid::bin`] with the same positions first.
    pub fn neighbors(&self, positions: &[Vector<D>]) -> NeighborList {
        assert_eq!(positions.len(), self.cell_of.len(), "bin() the same positions before neighbors()");
        let s2 = self.support * self.support;
        let chunks: Vec<(Vec<usize>, Vec<u32>)> = (0..positions.len())
            .collect::<Vec<_>>()
            .par_chunks(CHUNK)
            .map(|chunk| {
                let mut counts = Vec::with_capacity(chunk.len());
                let mut list = Vec::with_capacity(chunk.len() * 48);
                let mut cells = Vec::with_capacity(27);
                for &i in chunk {
                    let xi = &positions[i];
                    self.around(&self.coords(xi), &mut cells);
                    let before = list.len();
                    for &c in &cells {
                        for &j in &self.sorted[self.cell_start[c]..self.cell_start[c + 1]] {
                            if j as usize != i
                                && self.domain.displacement(xi, &positions[j as usize]).norm_squared() < s2
                            {
                                list.push(j);
                            }
                        }
                    }
                    counts.push(list.len() - before);
                }
                (counts, list)
            })
            .collect();
        let total: usize = chunks.iter().map(|(_, l)| l.len()).sum();
        let mut offsets = Vec::with_capacity(positions.len() + 1);
        let mut indices = Vec::with_capacity(total);
        offsets.push(0);
        for (counts, list) in chunks {
            for c in counts {
                offsets.push(offsets.last().unwrap() + c);
            }
            indices.extend_from_slice(&list);
        }
        NeighborList { offsets, indices }
    }
}
