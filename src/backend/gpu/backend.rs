//! The GPU back end: the particle state lives on the device for the whole run. Every pass of the
//! paper's Part A runs there — neighbour search (`grid.wgsl`), density and the equation of state,
//! forces, heat with the Eq. 11 ambient (`ambient.wgsl`), humidity, the integration
//! (`resident.wgsl`) — and condensation (`phase.wgsl`). Per step only small reads come back: the
//! four maxima the time-step limiter reads, a health flag, the neighbour list's length, and the
//! number of condensation events and the events themselves (for the drops, the latent-heat total
//! and the surface). The particles are copied back for output ([`Backend::particles`]).
//!
//! Not on the device, and rejected at construction with a message naming them: kernels other than
//! the cubic spline, the second-order heat form, the Wendland and Müller humidity kernels, and a
//! non-integer Tait exponent. Particles are not reordered by cell on the device (the CPU reference
//! reorders every few steps for its caches; the device gathers anyway).

use std::cell::Cell;
use std::sync::Arc;

use super::ambient::LayerPart;
use super::state::DeviceState;
use super::supported::Supported;
use super::{GpuContext, GpuError, Precision, Transfers};
use crate::backend::cpu::{CpuBackend, CpuConfig};
use crate::backend::{Backend, HeatBooks, Rates};
use crate::health::RunError;
use crate::particles::{CondensationEvent, Drop, Particles};
use crate::physics::convection::ConvectionModel;

/// The GPU back end.
pub struct GpuBackend<const D: usize> {
    /// Configuration, the host copy of the particles (valid when `host_current`), the phase pass
    /// and the drops.
    cpu: CpuBackend<D>,
    pub(super) ctx: Arc<GpuContext>,
    pub(super) dev: DeviceState,
    host_current: bool,
    /// Tait exponent (an integer) and Eq. 1–2 constants for `resident.wgsl`.
    gamma: u32,
    /// The limiter's maxima, reduced on demand once per step.
    rates: Cell<Option<Rates>>,
    /// The largest air expansion and compression `∓(ρ/ρ_rest − 1)` at the last check.
    density_variation: Cell<[f64; 2]>,
    /// The time of the last density pass: the Eq. 11 layer's state in the force and humidity
    /// passes is the one it had then (as on the CPU).
    layer_time: f64,
    transfers: Cell<Transfers>,
    humidity: Option<(u32, f64)>,
    /// The uniforms that do not change during a run: `resident.wgsl`'s `Step` for the EOS and
    /// the rates reduction (mode 0) and for the health check (mode 1), and `phase.wgsl`'s flags.
    constant_step: Vec<wgpu::Buffer>,
    phase_flags: Option<wgpu::Buffer>,
}

impl<const D: usize> GpuBackend<D> {
    /// A back end with f32 shaders on the default adapter, the particle state held on the device;
    /// fails without an adapter or where the configuration needs what the device passes lack.
    pub fn new(cfg: CpuConfig<D>, particles: Particles<D>) -> Result<Self, GpuError> {
        Self::with_precision(cfg, particles, Precision::F32)
    }

    /// As [`GpuBackend::new`], in the given precision; f64 needs the adapter's `SHADER_F64`
    /// (refused with [`GpuError::Unsupported`] without it, never silently run in f32).
    pub fn with_precision(
        cfg: CpuConfig<D>,
        particles: Particles<D>,
        precision: Precision,
    ) -> Result<Self, GpuError> {
        Self::check_supported(&cfg)?;
        let ctx = Arc::new(GpuContext::with_precision(precision)?);
        Self::with_context(ctx, cfg, particles)
    }

    /// A back end on an opened device (tests open one per precision and run many states on it,
    /// instead of compiling every shader again for each).
    pub fn with_context(
        ctx: Arc<GpuContext>,
        cfg: CpuConfig<D>,
        particles: Particles<D>,
    ) -> Result<Self, GpuError> {
        let Supported {
            heat_scheme,
            humidity,
            gamma,
        } = Self::check_supported(&cfg)?;
        let n = particles.len();
        // The largest buffers: positions and velocities (4 reals a particle) and the neighbour
        // list, estimated at 64 neighbours a particle (3D, h/Δx up to 1.3).
        ctx.check_size((n * 4 * ctx.precision.bytes()) as u64, n)?;
        ctx.check_size((n * 64 * 4) as u64, n)?;
        let cpu = CpuBackend::new(cfg, particles);
        let dev = DeviceState::upload(&ctx, &cpu, heat_scheme, humidity);
        let mut b = GpuBackend {
            cpu,
            ctx,
            dev,
            host_current: true,
            gamma,
            rates: Cell::new(None),
            density_variation: Cell::new([0.0; 2]),
            layer_time: 0.0,
            transfers: Cell::new(Transfers {
                uploads: 1,
                ..Transfers::default()
            }),
            humidity,
            constant_step: Vec::new(),
            phase_flags: None,
        };
        b.constant_step = vec![b.step_uniform(0.0, 0), b.step_uniform(0.0, 1)];
        let mut flags = Vec::new();
        for v in [b.cpu.cfg.condensation as u32, 0, 0, 0] {
            flags.extend_from_slice(&v.to_le_bytes());
        }
        b.phase_flags = Some(b.ctx.uniform(&flags));
        Ok(b)
    }

    /// The adapter's name.
    pub fn adapter(&self) -> &str {
        &self.ctx.adapter_name
    }

    /// Waits until the device has finished everything submitted (for timings).
    pub fn synchronise(&self) {
        self.ctx
            .device
            .poll(wgpu::PollType::wait_indefinitely())
            .expect("device poll");
    }

    /// Host–device traffic so far.
    pub fn transfers(&self) -> Transfers {
        self.transfers.get()
    }

    fn count(&self, f: impl FnOnce(&mut Transfers)) {
        let mut t = self.transfers.get();
        f(&mut t);
        self.transfers.set(t);
    }

    fn step_uniform(&self, dt: f64, mode: u32) -> wgpu::Buffer {
        let c = &self.cpu.cfg;
        let conv: &ConvectionModel = &c.momentum.convection;
        let p = self.ctx.precision;
        let finite_max = match p {
            Precision::F32 => f32::MAX as f64,
            Precision::F64 => f64::MAX,
        };
        let mut b = p.pack([
            dt,
            c.eos.sound_speed * c.eos.sound_speed / c.eos.exponent,
            conv.density_coefficient,
            conv.buoyancy_coefficient,
            conv.max_temperature,
            finite_max,
            match c.momentum.body_force {
                crate::physics::fluid::BodyForce::FullGravity => 0.0,
                crate::physics::fluid::BodyForce::Boussinesq { reference_density } => {
                    reference_density
                }
            },
            if c.eos.clamp_negative { 1.0 } else { 0.0 },
            c.eos.background,
        ]);
        // `vec4<u32>` aligns to 16 bytes.
        b.resize(b.len().div_ceil(16) * 16, 0);
        let blocks = self.dev.n.div_ceil(256).max(1) as u32;
        for v in [
            self.gamma,
            c.moving as u32,
            self.humidity.is_some() as u32,
            blocks,
            mode,
            0,
            0,
            0,
        ] {
            b.extend_from_slice(&v.to_le_bytes());
        }
        self.ctx.uniform(&b)
    }

    /// Runs the two-pass reduction in `mode` (0: the limiter's maxima, 1: the health flag) and
    /// reads the result.
    fn reduce(&self, mode: u32) -> [f64; 4] {
        let d = &self.dev;
        let step = &self.constant_step[mode as usize];
        let blocks = d.n.div_ceil(256).max(1) as u32;
        let r = &self.ctx.resident;
        let mut enc = self.ctx.device.create_command_encoder(&Default::default());
        // Both modes' code is in the entry point, so its layout holds every buffer either reads.
        let entries = [
            (0, &d.uniform),
            (3, &d.kind),
            (4, &d.density),
            (20, &d.pos),
            (21, &d.vel_p),
            (22, &d.acc),
            (23, &d.thermal),
            (24, &d.heat_rate),
            (26, &d.vapour_rate),
            (28, step),
            (29, &d.partial),
        ];
        self.ctx
            .dispatch(&mut enc, &r.reduce_blocks, &entries, blocks);
        self.ctx.dispatch(
            &mut enc,
            &r.reduce_final,
            &[(28, step), (29, &d.partial)],
            1,
        );
        self.ctx.queue.submit([enc.finish()]);
        self.count(|t| t.small_reads += 1);
        let v = self.ctx.read_reals(&d.partial, 4);
        [v[0], v[1], v[2], v[3]]
    }

    /// Copies the device state into the host particles (if the device is ahead).
    fn download(&mut self) {
        if self.host_current {
            return;
        }
        let d = &self.dev;
        let ctx = &self.ctx;
        let n = d.n;
        let read = |b: &wgpu::Buffer, width: usize| ctx.read_reals(b, n * width);
        let (pos, vel_p, density, thermal, vapour) = (
            read(&d.pos, 4),
            read(&d.vel_p, 4),
            read(&d.density, 1),
            read(&d.thermal, 4),
            read(&d.vapour, 4),
        );
        let p = &mut self.cpu.p;
        let min = self.cpu.cfg.domain.min;
        for i in 0..n {
            for k in 0..D {
                p.position[i][k] = pos[4 * i + k] + min[k];
                p.velocity[i][k] = vel_p[4 * i + k];
            }
            p.pressure[i] = vel_p[4 * i + 3];
            p.density[i] = density[i];
            p.temperature[i] = thermal[4 * i];
            if self.humidity.is_some() {
                p.vapour[i] = vapour[4 * i + 2];
                if p.kind[i] == crate::particles::Kind::Air {
                    p.humidity[i] = crate::physics::phase::relative_humidity_of(
                        p.temperature[i],
                        p.vapour[i] / p.mass[i],
                    );
                }
            }
        }
        self.host_current = true;
        self.count(|t| t.downloads += 1);
    }
}

impl<const D: usize> GpuBackend<D> {
    fn groups(&self) -> u32 {
        (self.dev.n as u32).div_ceil(64).max(1)
    }

    fn submit(&self, record: impl FnOnce(&mut wgpu::CommandEncoder)) {
        let mut enc = self.ctx.device.create_command_encoder(&Default::default());
        record(&mut enc);
        self.ctx.queue.submit([enc.finish()]);
    }
}

impl<const D: usize> Backend<D> for GpuBackend<D> {
    fn name(&self) -> &'static str {
        "gpu"
    }

    fn neighbors(&mut self, _reorder: bool) {
        let d = &mut self.dev;
        let found = self
            .ctx
            .search(&d.params, &d.shape, &d.pos, d.n)
            .expect("sizes checked at construction");
        d.list = Some(found);
        self.count(|t| t.small_reads += 1);
    }

    fn density(&mut self, time_s: f64) {
        self.layer_time = time_s;
        let d = &self.dev;
        let step = &self.constant_step[0];
        let g = self.groups();
        let list = d.list.as_ref().expect("a neighbour pass runs first");
        let walls = [
            (0, &d.uniform),
            (1, &d.pos),
            (2, &d.mass),
            (3, &d.kind),
            (5, &list.offsets),
            (6, &list.nbr),
            (8, &d.vel_p),
            (9, &d.temperature),
            (10, &d.flow),
            (11, &d.wall),
            (12, &d.wall_vel),
            (13, &d.face),
        ];
        let inputs = d.shared(&[
            (0, &d.uniform),
            (7, &d.density_out),
            (10, &d.flow),
            (11, &d.wall),
        ]);
        self.submit(|enc| {
            self.ctx.dispatch(enc, &self.ctx.density_walls, &walls, g);
            self.ctx.dispatch(enc, &self.ctx.density, &inputs, g);
            if let Some(layer) = &d.layer {
                layer.record(
                    &self.ctx,
                    enc,
                    LayerPart::Density,
                    &[
                        (0, &d.uniform),
                        (1, &d.pos),
                        (3, &d.kind),
                        (13, &d.density_out),
                    ],
                    time_s,
                    d.n,
                );
            }
            enc.copy_buffer_to_buffer(&d.density_out, 0, &d.density, 0, d.density.size());
            self.ctx.dispatch(
                enc,
                &self.ctx.resident.eos,
                &[
                    (0, &d.uniform),
                    (3, &d.kind),
                    (4, &d.density),
                    (21, &d.vel_p),
                    (27, &d.temperature),
                    (28, step),
                ],
                g,
            );
        });
        self.host_current = false;
    }

    fn forces(&mut self) {
        let d = &self.dev;
        let inputs = d.shared(&[
            (0, &d.uniform),
            (7, &d.acc),
            (8, &d.vel_p),
            (9, &d.temperature),
            (10, &d.flow),
            (11, &d.wall),
            (12, &d.wall_vel),
        ]);
        self.submit(|enc| {
            self.ctx
                .dispatch(enc, &self.ctx.forces, &inputs, self.groups());
            if let Some(layer) = &d.layer
                && self.cpu.cfg.moving
            {
                layer.record(
                    &self.ctx,
                    enc,
                    LayerPart::Force,
                    &[
                        (0, &d.uniform),
                        (1, &d.pos),
                        (3, &d.kind),
                        (4, &d.density),
                        (14, &d.acc),
                        (15, &d.vel_p),
                    ],
                    self.layer_time,
                    d.n,
                );
            }
        });
        self.rates.set(None);
    }

    fn heat(&mut self, time_s: f64) {
        let d = &self.dev;
        let inputs = d.shared(&[(0, &d.uniform_heat), (7, &d.heat_rate), (8, &d.thermal)]);
        self.submit(|enc| {
            self.ctx
                .dispatch(enc, &self.ctx.heat, &inputs, self.groups());
            if let Some(layer) = &d.layer {
                layer.record(
                    &self.ctx,
                    enc,
                    LayerPart::Heat,
                    &[
                        (0, &d.uniform_heat),
                        (1, &d.pos),
                        (3, &d.kind),
                        (4, &d.density),
                        (7, &d.heat_rate),
                        (8, &d.thermal),
                    ],
                    time_s,
                    d.n,
                );
            }
        });
        self.rates.set(None);
    }

    fn pressure(&mut self, _dt: f64, _flow_step: f64) -> crate::physics::iisph::SolveReport {
        unreachable!("check_supported refuses an implicit pressure solve when the back end is made")
    }

    fn humidity(&mut self) {
        if self.humidity.is_none() {
            return;
        }
        let d = &self.dev;
        let inputs = d.shared(&[
            (0, &d.uniform_humidity),
            (7, &d.vapour_rate),
            (8, &d.vapour),
        ]);
        self.submit(|enc| {
            self.ctx
                .dispatch(enc, &self.ctx.humidity, &inputs, self.groups());
            if let Some(layer) = d.layer.as_ref().filter(|l| l.has_humidity()) {
                layer.record(
                    &self.ctx,
                    enc,
                    LayerPart::Vapour,
                    &[
                        (0, &d.uniform_humidity),
                        (1, &d.pos),
                        (2, &d.mass),
                        (3, &d.kind),
                        (4, &d.density),
                        (16, &d.vapour_rate),
                        (17, &d.vapour),
                    ],
                    self.layer_time,
                    d.n,
                );
            }
        });
        self.rates.set(None);
    }

    // Refused when the back end is made (`check_supported`).
    fn advance_motion(&mut self, _dt: f64) {
        unreachable!("a GPU back end refuses scenes that sub-step their diffusion")
    }

    fn diffuse(&mut self, _dt: f64) {
        unreachable!("a GPU back end refuses scenes that sub-step their diffusion")
    }

    fn integrate(&mut self, dt: f64) {
        let d = &self.dev;
        let step = self.step_uniform(dt, 0);
        let entries = [
            (0, &d.uniform),
            (2, &d.mass),
            (3, &d.kind),
            (20, &d.pos),
            (21, &d.vel_p),
            (22, &d.acc),
            (23, &d.thermal),
            (24, &d.heat_rate),
            (25, &d.vapour),
            (26, &d.vapour_rate),
            (27, &d.temperature),
            (28, &step),
            (30, &d.open_faces),
        ];
        self.submit(|enc| {
            self.ctx
                .dispatch(enc, &self.ctx.resident.integrate, &entries, self.groups())
        });
        self.host_current = false;
    }

    fn phase(&mut self, time_s: f64) {
        let d = &self.dev;
        let n = d.n;
        let list = d.list.as_ref().expect("a neighbour pass runs first");
        let phase = self.phase_flags.as_ref().expect("made at construction");
        let shared = [
            (0, &d.uniform),
            (2, &d.mass),
            (3, &d.kind),
            (5, &list.offsets),
            (6, &list.nbr),
            (8, &d.thermal),
        ];
        let condense: Vec<(u32, &wgpu::Buffer)> = shared
            .iter()
            .copied()
            .chain([
                (9, &d.vapour),
                (10, &d.event),
                (11, &d.event_solid),
                (12, &d.flag),
                (15, phase),
            ])
            .collect();
        let latent: Vec<(u32, &wgpu::Buffer)> = shared
            .iter()
            .copied()
            .chain([(10, &d.event), (11, &d.event_solid), (16, &d.temperature)])
            .collect();
        let g = self.groups();
        self.submit(|enc| {
            let p = &self.ctx.phase;
            self.ctx.dispatch(enc, &p.condense, &condense, g);
            self.ctx.dispatch(enc, &p.latent, &latent, g);
            self.ctx.record_scan(enc, &d.flag, n as u32 + 1, &d.totals);
        });
        self.host_current = false;
        // How many condensed: one number back; then, if any, the events themselves.
        let count = self.ctx.read_u32(&d.flag, n, 1)[0] as usize;
        self.count(|t| t.small_reads += 1);
        if count == 0 {
            return;
        }
        self.submit(|enc| {
            self.ctx.dispatch(
                enc,
                &self.ctx.phase.compact,
                &[
                    (0, &d.uniform),
                    (10, &d.event),
                    (11, &d.event_solid),
                    (12, &d.flag),
                    (13, &d.out_event),
                    (14, &d.out_index),
                ],
                g,
            )
        });
        let events = self.ctx.read_reals(&d.out_event, 2 * count);
        let index = self.ctx.read_u32(&d.out_index, 0, 2 * count);
        self.count(|t| t.small_reads += 1);
        for k in 0..count {
            let (air, solid) = (index[2 * k] as usize, index[2 * k + 1] as usize);
            let (mass, t_solid) = (events[2 * k], events[2 * k + 1]);
            let latent = crate::physics::phase::latent_heat(t_solid) * mass;
            self.cpu.book_condensation(air, solid, mass, latent, time_s);
        }
    }

    fn drops(&self) -> &[Drop<D>] {
        self.cpu.drops()
    }

    fn drain_events(&mut self) -> Vec<CondensationEvent<D>> {
        self.cpu.drain_events()
    }

    fn latent_heat_released_j(&self) -> f64 {
        self.cpu.latent_heat_released_j()
    }

    fn restore_books(&mut self, drops: Vec<Drop<D>>, latent_heat_j: f64, heat: HeatBooks) {
        self.cpu.restore_books(drops, latent_heat_j, heat)
    }

    fn rates(&self) -> Rates {
        if let Some(r) = self.rates.get() {
            return r;
        }
        let [
            max_speed,
            max_acceleration,
            conduction_stiffness,
            diffusion_stiffness,
        ] = self.reduce(0);
        let r = Rates {
            max_speed,
            max_acceleration,
            conduction_stiffness,
            diffusion_stiffness,
        };
        self.rates.set(Some(r));
        r
    }

    fn particles(&mut self) -> &Particles<D> {
        self.download();
        self.cpu.particles()
    }

    fn pairs(&self) -> usize {
        self.dev.list.as_ref().map_or(0, |l| l.pairs)
    }

    fn max_density_variation(&mut self, compression_only: bool) -> f64 {
        let [expansion, compression] = self.density_variation.get();
        if compression_only {
            compression
        } else {
            expansion.max(compression)
        }
    }

    fn check(&mut self, conv: &ConvectionModel, step: u64) -> Result<(), RunError> {
        let [unhealthy, expansion, compression, _] = self.reduce(1);
        self.density_variation.set([expansion, compression]);
        if unhealthy == 0.0 {
            return Ok(());
        }
        // Something is wrong: the CPU check names the particle and the quantity.
        crate::health::check_state(self.particles(), conv, step)
    }
}
