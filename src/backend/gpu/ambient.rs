//! Eq. 11 on the device (`ambient.wgsl`): the low region's ideal lattice points, binned once on the
//! host into the particle grid's cells, and the pass that adds the ambient coupling to the heat
//! pass's output.

use super::{GpuContext, GridShape};
use crate::domain::Domain;
use crate::neighbor::UniformGrid;
use crate::physics::heat::ambient::{AmbientLayer, AmbientModel};

/// The layer on the device.
pub struct DeviceLayer {
    model: AmbientModel,
    volume: f64,
    high_min: [f64; 4],
    high_max: [f64; 4],
    pos: wgpu::Buffer,
    start: wgpu::Buffer,
    grid: wgpu::Buffer,
}

impl DeviceLayer {
    /// Bins `layer`'s points into the cells of `grid` (the particle grid) and uploads them,
    /// relative to the domain like the particles.
    pub fn upload<const D: usize>(
        ctx: &GpuContext,
        domain: &Domain<D>,
        grid: &UniformGrid<D>,
        model: AmbientModel,
        layer: &AmbientLayer<D>,
    ) -> DeviceLayer {
        let (points, volume) = layer.points();
        let mut cells = grid.clone();
        cells.bin(points);
        let order = cells.cell_order();
        let rel = |x: &crate::particles::Vector<D>| {
            let mut v = [0.0; 4];
            for k in 0..D {
                v[k] = x[k] - domain.min[k];
            }
            v
        };
        let pos = ctx.reals("layer", order.iter().flat_map(|&k| rel(&points[k])));
        let start: Vec<u32> = cells.cell_starts().iter().map(|&s| s as u32).collect();
        let (lo, hi) = layer.high_region();
        DeviceLayer {
            model,
            volume,
            high_min: rel(&lo),
            high_max: rel(&hi),
            pos,
            start: ctx.storage("layer_start", &start),
            grid: ctx.uniform(&ctx.grid_bytes(&GridShape::of(grid))),
        }
    }

    /// Records the Eq. 11 pass at time `time_s` over `n` particles: adds to `rate` (the heat
    /// pass's `(dT/dt, row)` output), reading `thermal` (`heat.wgsl`'s layout).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn record(
        &self,
        ctx: &GpuContext,
        enc: &mut wgpu::CommandEncoder,
        params: &wgpu::Buffer,
        shared: [&wgpu::Buffer; 3],
        rate: &wgpu::Buffer,
        thermal: &wgpu::Buffer,
        time_s: f64,
        n: usize,
    ) {
        let p = ctx.precision;
        let mut bytes = p.pack([
            self.model.temperature_at(time_s),
            self.model.conductivity,
            self.volume,
            0.0,
        ]);
        bytes.extend(p.pack(self.high_min));
        bytes.extend(p.pack(self.high_max));
        let uniform = ctx.uniform(&bytes);
        let [pos, kind, density] = shared;
        ctx.dispatch(
            enc,
            &ctx.ambient,
            &[
                (0, params),
                (1, pos),
                (3, kind),
                (4, density),
                (7, rate),
                (8, thermal),
                (9, &uniform),
                (10, &self.pos),
                (11, &self.start),
                (12, &self.grid),
            ],
            (n as u32).div_ceil(64).max(1),
        );
    }
}
