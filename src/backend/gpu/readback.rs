//! The GPU back end's read-backs for tests: one pass's output copied to the host, so a test can
//! hold a single device pass to the CPU's on a chosen state.

use super::backend::GpuBackend;
use crate::neighbor::NeighborList;

impl<const D: usize> GpuBackend<D> {
    /// The last force pass's accelerations, copied back (for tests: the integration pass alone is
    /// compared against the CPU formula on the device's own inputs).
    pub fn accelerations(&self) -> Vec<[f64; 3]> {
        let v = self.ctx.read_reals(&self.dev.acc, 4 * self.dev.n);
        v.chunks_exact(4).map(|c| [c[0], c[1], c[2]]).collect()
    }

    /// The last heat pass's `dT/dt`, K/s, copied back (for tests).
    pub fn heat_rates(&self) -> Vec<f64> {
        let v = self.ctx.read_reals(&self.dev.heat_rate, 2 * self.dev.n);
        v.chunks_exact(2).map(|c| c[0]).collect()
    }

    /// The last neighbour pass's list, copied back (for tests: the device's own search against the
    /// CPU grid).
    pub fn neighbor_list(&self) -> NeighborList {
        let list = self.dev.list.as_ref().expect("a neighbour pass runs first");
        self.ctx.read_list(&list.offsets, &list.nbr, self.dev.n)
    }

    /// Where the last neighbour pass put the particles: their indices in cell order and each
    /// cell's start in that order (for tests).
    pub fn cell_order(&self) -> (Vec<u32>, Vec<u32>) {
        let s = self.dev.list.as_ref().expect("a neighbour pass runs first");
        (
            self.ctx.read_u32(&s.sorted, 0, self.dev.n),
            self.ctx.read_u32(&s.cell_start, 0, s.cells + 1),
        )
    }

    /// The last humidity pass's vapour mass rates `dm_v/dt`, kg/s, copied back (for tests).
    pub fn vapour_rates(&self) -> Vec<f64> {
        let v = self.ctx.read_reals(&self.dev.vapour_rate, 2 * self.dev.n);
        v.chunks_exact(2).map(|c| c[0]).collect()
    }

    /// The walls' fluid state of the last density pass, `(ρ_w, ρ_b, p_b)` per particle, and their
    /// no-slip velocity, copied back (for tests).
    pub fn wall_state(&self) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
        let w = self.ctx.read_reals(&self.dev.wall, 4 * self.dev.n);
        let v = self.ctx.read_reals(&self.dev.wall_vel, 4 * self.dev.n);
        (
            w.chunks_exact(4).map(|c| [c[0], c[1], c[2]]).collect(),
            v.chunks_exact(4).map(|c| [c[0], c[1], c[2]]).collect(),
        )
    }
}
