//! A back end that runs the density, forces, heat and humidity passes on the GPU and the rest
//! (neighbour search, integration, the phase transition) with the CPU reference, so that a scene runs
//! end to end with `--backend gpu`. Particles are uploaded once per neighbour pass (the density pass
//! then updates its buffer in place) and each GPU pass reads its result back; keeping them on the
//! device across steps needs the GPU neighbour search and integration, which are not written yet. Eq. 11 ambient terms are not on the GPU: scenes with an `[ambient]` table are
//! rejected.

use super::{GpuContext, GpuError, GpuInputs, Precision};
use crate::backend::cpu::{CpuBackend, CpuConfig};
use crate::backend::{Backend, Rates};
use crate::particles::{CondensationEvent, Drop, Kind, Particles, Vector};
use crate::physics::fluid;

/// The hybrid GPU back end.
pub struct GpuBackend<const D: usize> {
    cpu: CpuBackend<D>,
    ctx: GpuContext,
    /// The device copy of the particles, valid until the next neighbour pass (positions and the
    /// neighbour list change there; the density pass updates its buffer in place).
    inputs: Option<GpuInputs>,
}

impl<const D: usize> GpuBackend<D> {
    pub fn new(cfg: CpuConfig<D>, particles: Particles<D>) -> Result<Self, GpuError> {
        Self::with_precision(cfg, particles, Precision::F32)
    }

    /// As [`GpuBackend::new`], with f64 shaders where the adapter offers them.
    pub fn with_precision(
        cfg: CpuConfig<D>,
        particles: Particles<D>,
        precision: Precision,
    ) -> Result<Self, GpuError> {
        if cfg.ambient.is_some() {
            return Err(GpuError::Unsupported(
                "Eq. 11 ambient substitution ([ambient]); use --backend cpu".into(),
            ));
        }
        if cfg.kernel.kind() != crate::kernel::KernelKind::CubicSpline {
            return Err(GpuError::Unsupported(format!(
                "kernel {}; use --backend cpu",
                cfg.kernel.kind().name()
            )));
        }
        let ctx = GpuContext::with_precision(precision)?;
        // Buffers must fit the adapter: positions (16 bytes a particle) and the neighbour list,
        // estimated at 64 neighbours a particle (3D, h/Δx up to 1.3).
        let n = particles.len();
        ctx.check_size((n * 16) as u64, n)?;
        ctx.check_size((n * 64 * 4) as u64, n)?;
        Ok(GpuBackend {
            cpu: CpuBackend::new(cfg, particles),
            ctx,
            inputs: None,
        })
    }

    /// The adapter's name.
    pub fn adapter(&self) -> &str {
        &self.ctx.adapter_name
    }

    /// Uploads the particles if the device copy is stale (once per neighbour pass).
    fn ensure_inputs(&mut self) {
        if self.inputs.is_none() {
            self.inputs = Some(upload(&self.cpu, &self.ctx));
        }
    }
}

fn upload<const D: usize>(c: &CpuBackend<D>, ctx: &GpuContext) -> GpuInputs {
    GpuInputs::upload(
        ctx,
        &c.cfg.domain,
        &c.cfg.kernel,
        &c.p.position,
        &c.p.mass,
        &c.p.kind,
        &c.p.density,
        &c.nbrs,
        c.cfg.momentum.convection.rest_density,
    )
    .expect("checked at construction: cubic spline, sizes within the adapter's limits")
}

impl<const D: usize> Backend<D> for GpuBackend<D> {
    fn name(&self) -> &'static str {
        "gpu"
    }

    fn neighbors(&mut self, reorder: bool) {
        self.cpu.neighbors(reorder);
        self.inputs = None;
    }

    fn density(&mut self) {
        self.ensure_inputs();
        let inputs = self.inputs.as_ref().expect("just uploaded");
        let gpu = inputs.density(&self.ctx);
        inputs.set_density(&self.ctx, &gpu);
        self.cpu.p.density.copy_from_slice(&gpu);
        let c = &mut self.cpu;
        let mut pressure = std::mem::take(&mut c.p.pressure);
        fluid::equation_of_state(
            &c.p.kind,
            &c.p.density,
            &c.p.temperature,
            &c.cfg.eos,
            &c.cfg.momentum.convection,
            &mut pressure,
        );
        c.p.pressure = pressure;
    }

    fn forces(&mut self) {
        self.ensure_inputs();
        let acc = self
            .inputs
            .as_ref()
            .expect("just uploaded")
            .forces(
                &self.ctx,
                &self.cpu.p.velocity,
                &self.cpu.p.pressure,
                &self.cpu.p.temperature,
                &self.cpu.cfg.momentum,
            )
            .expect("same rest density as uploaded");
        let c = &mut self.cpu;
        let (mut vmax, mut amax) = (0.0f64, 0.0f64);
        for i in 0..c.p.len() {
            let mut a = Vector::<D>::zeros();
            for k in 0..D {
                a[k] = acc[i][k];
            }
            c.acceleration[i] = a;
            if c.p.kind[i] == Kind::Air {
                vmax = vmax.max(c.p.velocity[i].norm());
                amax = amax.max(a.norm());
            }
        }
        c.rates.max_speed = vmax;
        c.rates.max_acceleration = amax;
    }

    fn heat(&mut self, time_s: f64) {
        self.ensure_inputs();
        let c = &self.cpu;
        let active: Vec<bool> =
            c.p.id
                .iter()
                .map(|&id| !c.cfg.fixed_temperature[id as usize])
                .collect();
        let (rate, row) = match self.inputs.as_ref().expect("just uploaded").heat(
            &self.ctx,
            c.cfg.heat,
            &c.p.temperature,
            &c.p.heat_capacity,
            &c.p.conductivity,
            &active,
        ) {
            Ok(r) => r,
            // The second-order form is not on the GPU: the CPU pass stands in.
            Err(_) => return self.cpu.heat(time_s),
        };
        let c = &mut self.cpu;
        c.heat_rate.copy_from_slice(&rate);
        c.rates.conduction_stiffness = row;
    }

    fn humidity(&mut self) {
        let Some((scheme, diffusivity)) = self.cpu.cfg.humidity else {
            return;
        };
        self.ensure_inputs();
        let c = &self.cpu;
        match self.inputs.as_ref().expect("just uploaded").humidity(
            &self.ctx,
            scheme,
            &c.p.vapour,
            &c.p.mass,
            diffusivity,
        ) {
            Ok((rate, row)) => {
                let c = &mut self.cpu;
                c.vapour_rate.copy_from_slice(&rate);
                c.rates.diffusion_stiffness = row;
            }
            Err(_) => self.cpu.humidity(),
        }
    }

    fn integrate(&mut self, dt: f64) {
        self.cpu.integrate(dt);
    }

    fn phase(&mut self, time_s: f64) {
        self.cpu.phase(time_s);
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

    fn rates(&self) -> Rates {
        self.cpu.rates()
    }

    fn particles(&mut self) -> &Particles<D> {
        self.cpu.particles()
    }

    fn pairs(&self) -> usize {
        self.cpu.pairs()
    }
}
