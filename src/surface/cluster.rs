//! Algorithm 1, lines 3–4: where the film is thicker than the threshold, it clusters into a drop.

use super::*;

impl SurfaceSim {
    /// Lines 3–4: where the film is thicker than the threshold, the film around clusters into a drop.
    pub(super) fn cluster(&mut self) {
        let threshold = self.params.film_threshold * WATER_DENSITY;
        let nu = self.map.nu;
        let mut ids_checked = false;
        // Cells in index order, row by row, with each row's threshold mass worked out once.
        for iv in 0..self.map.nv {
            let cap = threshold * self.map.du * self.map.dv * self.map.row_scale[iv];
            for iu in 0..nu {
                let c = iv * nu + iu;
                if self.map.film[c] <= cap {
                    continue;
                }
                let (u, v) = (
                    (iu as f64 + 0.5) * self.map.du,
                    (iv as f64 + 0.5) * self.map.dv,
                );
                self.map
                    .disc(u, v, self.params.cluster_radius, &mut self.scratch);
                let mut mass = 0.0;
                for &(k, _) in &self.scratch {
                    mass += self.map.film[k];
                    self.map.film[k] = 0.0;
                }
                if !ids_checked {
                    // Drops placed by hand do not move `next_id`: new ids must still be new.
                    let max = self.drops.iter().map(|d| d.id).max();
                    self.next_id = self.next_id.max(max.map_or(0, |m| m + 1));
                    ids_checked = true;
                }
                self.drops.push(SurfaceDrop {
                    id: self.next_id,
                    u,
                    v,
                    vel_u: 0.0,
                    vel_v: 0.0,
                    mass,
                    residual: false,
                    since_residual_s: 0.0,
                });
                self.next_id += 1;
                self.counters.new_drops += 1;
            }
        }
    }
}
