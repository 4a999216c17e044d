//! The CPU reference back end: f64, rayon, and the same bits with any number of threads (every pass
//! gathers over a fixed neighbour order; no atomics, no order-dependent reductions).

mod config;
mod state;
mod transport;

pub use config::CpuConfig;

use rayon::prelude::*;

use super::{Backend, HeatBooks, Rates};
use crate::neighbor::{NeighborList, UniformGrid};
use crate::particles::{CondensationEvent, Drop, Kind, Particles, Vector};
use crate::physics::fluid::{self, WallState};
use crate::physics::heat;
use crate::physics::humidity;
use crate::physics::phase;

/// The CPU back end and the state it owns.
pub struct CpuBackend<const D: usize> {
    // Fields are crate-visible so the GPU back end can reuse the CPU passes it does not replace.
    pub(crate) cfg: CpuConfig<D>,
    pub(crate) p: Particles<D>,
    pub(crate) grid: UniformGrid<D>,
    pub(crate) nbrs: NeighborList,
    pub(crate) acceleration: Vec<Vector<D>>,
    /// The walls' fluid state of the last density pass.
    pub(crate) wall: WallState<D>,
    pub(crate) heat_rate: Vec<f64>,
    pub(crate) vapour_rate: Vec<f64>,
    /// The vapour rates and their bound the heat pass (or the force pass, where it walks the
    /// transport too) computed in its walk of the pairs ([`crate::physics::transport`]), kept
    /// apart until the humidity pass takes them, so that no other pass sees them early.
    pub(crate) fused_vapour: (Vec<f64>, f64),
    /// Whether `fused_vapour` holds the current state's rates: set by the heat pass (or the force
    /// pass, where it walks the transport too), used once by the humidity pass, and cleared by
    /// the passes that change what they read (the neighbour and density passes, the integration,
    /// condensation).
    pub(crate) vapour_fresh: bool,
    /// The heat rates and their bound the force pass computed in its walk of the pairs, kept apart
    /// until the heat pass takes them, and whether they hold the current state's (as
    /// `vapour_fresh`).
    pub(crate) fused_heat: (Vec<f64>, f64),
    pub(crate) heat_fresh: bool,
    /// Diffusion-limited condensation: the faces' vapour states, and each air particle's rate
    /// into them (kg/s) with the solid it lands on, from the last humidity pass.
    pub(crate) face_vapour: Vec<crate::physics::condensation_flux::FaceVapour>,
    pub(crate) condensing: Vec<f64>,
    pub(crate) condensing_onto: Vec<usize>,
    /// The step of the last integration, s (the diffusion-limited condensation's).
    pub(crate) last_dt: f64,
    /// Under the implicit solver, the particle shift's scale for this step's integration: the
    /// step over the flow's step, set by the pressure pass before it.
    pub(crate) shift_fraction: f64,
    /// Reused output buffer of the density pass.
    pub(crate) scratch: Vec<f64>,
    /// Reused buffer of the face-held thermostats' exchange temperatures.
    pub(crate) face_scratch: Vec<f64>,
    /// The implicit solve's pair gradients, their storage kept from one solve to the next
    /// ([`crate::physics::iisph::solve_reusing`]).
    pub(crate) pair_gradients: crate::physics::iisph::GradientStorage<D>,
    /// The pairs' conduction and vapour coefficients of a scene whose diffusion takes sub-steps,
    /// found by the first sub-step that needs them and forgotten by every pass that moves what
    /// they read ([`CpuBackend::moved`]), so that the sub-steps after the first sum them instead
    /// of walking the pairs again.
    pub(crate) kept: crate::physics::transport::KeptCoefficients,
    /// Eq. 11: each particle's coupling to the layer and its share of the kernel sum, from the
    /// last neighbour pass.
    pub(crate) layer_sums: heat::ambient::LayerSums<D>,
    /// The layer's rest density at `T_env` of the last density pass, kg/m³.
    pub(crate) layer_rest: f64,
    /// Vapour the ambient gives the air per second at the last humidity pass, kg/s.
    pub(crate) ambient_vapour_rate: f64,
    pub(crate) dew_point: Vec<f64>,
    pub(crate) drops: Vec<Drop<D>>,
    /// Index into `drops` by solid particle id.
    pub(crate) drop_of_solid: std::collections::HashMap<u32, usize>,
    pub(crate) events: Vec<CondensationEvent<D>>,
    pub(crate) latent_heat: f64,
    pub(crate) rates: Rates,
    /// The boundary heat so far, and the powers of the last heat pass (W) it grows by each step.
    pub(crate) books: HeatBooks,
    pub(crate) boundary_power: HeatBooks,
}

impl<const D: usize> Backend<D> for CpuBackend<D> {
    fn name(&self) -> &'static str {
        "cpu"
    }

    fn neighbors(&mut self, reorder: bool) {
        self.moved();
        self.grid.bin(&self.p.position);
        if reorder {
            let order = self.grid.cell_order();
            self.p.permute(&order);
            self.dew_point = order.iter().map(|&k| self.dew_point[k]).collect();
            self.grid.bin(&self.p.position);
        }
        // Refilled in place: one list in memory, and no allocation once its blocks have grown.
        self.grid.neighbors_into(&self.p.position, &mut self.nbrs);
        if let Some((_, layer)) = &self.cfg.ambient {
            self.layer_sums = heat::ambient::layer_sums(
                layer,
                &self.cfg.kernel,
                &self.p.kind,
                &self.p.position,
                self.cfg.moving,
            );
        }
    }

    fn density(&mut self, time_s: f64) {
        self.moved();
        let mut wall = std::mem::take(&mut self.wall);
        fluid::wall_state(
            &self.neighborhood(),
            &self.p.kind,
            &self.p.id,
            &self.cfg.face_planes,
            &self.cfg.wall_deficit,
            &self.p.mass,
            &self.p.temperature,
            &self.p.velocity,
            &self.cfg.momentum,
            &self.cfg.eos,
            &mut wall,
        );
        self.wall = wall;
        let mut out = std::mem::take(&mut self.scratch);
        out.resize(self.p.len(), 0.0);
        fluid::summation_density(
            &self.neighborhood(),
            &self.p.kind,
            &self.p.mass,
            &self.wall.rest_density,
            self.cfg.momentum.lattice_volume,
            &self.p.density,
            &mut out,
        );
        if let Some((model, _)) = &self.cfg.ambient {
            let rest = self
                .cfg
                .momentum
                .rest_density_at(model.temperature_at(time_s));
            heat::ambient::add_layer_density(&self.layer_sums, rest, &mut out);
            self.layer_rest = rest;
        }
        self.scratch = std::mem::replace(&mut self.p.density, out);
        if self.cfg.incompressible.is_some() {
            // The pressures are the last solve's: the next solve's warm start.
            return;
        }
        let mut pressure = std::mem::take(&mut self.p.pressure);
        fluid::equation_of_state(
            &self.p.kind,
            &self.p.density,
            &self.p.temperature,
            &self.cfg.eos,
            &self.cfg.momentum,
            &mut pressure,
        );
        self.p.pressure = pressure;
    }

    fn forces(&mut self) {
        // Walked with the heat and vapour transport where the step runs the heat pass next.
        if self.cfg.fuse_forces && self.cfg.ambient.is_none() {
            self.forces_and_transport();
        } else {
            self.momentum();
        }
        let (mut vmax, mut amax) = (0.0f64, 0.0f64);
        for i in 0..self.p.len() {
            if self.p.kind[i] == Kind::Air {
                vmax = vmax.max(self.p.velocity[i].norm());
                amax = amax.max(self.acceleration[i].norm());
            }
        }
        self.rates.max_speed = vmax;
        self.rates.max_acceleration = amax;
    }

    fn heat(&mut self, time_s: f64) {
        self.heat_pass(time_s);
    }

    fn pressure(&mut self, dt: f64, flow_step: f64) -> crate::physics::iisph::SolveReport {
        let params = self
            .cfg
            .incompressible
            .expect("the plan runs the pressure pass only for an implicit solve");
        self.shift_fraction = crate::physics::iisph::step_fraction(dt, flow_step);
        let mut pressure = std::mem::take(&mut self.p.pressure);
        let m = &self.cfg.momentum;
        let p = &self.p;
        let rest: Vec<f64> = (0..p.len())
            .into_par_iter()
            .map(|i| {
                if p.kind[i] == Kind::Air {
                    m.rest_density_at(p.temperature[i])
                } else {
                    0.0
                }
            })
            .collect();
        let fields = crate::physics::iisph::IisphFields {
            kind: &p.kind,
            mass: &p.mass,
            density: &p.density,
            velocity: &p.velocity,
            acceleration: &self.acceleration,
            wall_rest: &self.wall.rest_density,
            rest: &rest,
            lattice_volume: m.lattice_volume,
        };
        let mut pressure_acc = vec![Vector::zeros(); pressure.len()];
        let mut storage = std::mem::take(&mut self.pair_gradients);
        let report = crate::physics::iisph::solve_reusing(
            &self.neighborhood(),
            &fields,
            dt,
            flow_step,
            &params,
            &mut storage,
            &mut pressure,
            &mut pressure_acc,
        );
        self.pair_gradients = storage;
        self.p.pressure = pressure;
        log::debug!("pressure solve: {report:?}");
        for (a, ap) in self.acceleration.iter_mut().zip(&pressure_acc) {
            *a += ap;
        }
        report
    }

    fn max_density_variation(&mut self, compression_only: bool) -> f64 {
        let m = &self.cfg.momentum;
        let p = &self.p;
        (0..p.len())
            .filter(|&i| p.kind[i] == Kind::Air)
            .map(|i| {
                fluid::density_variation(
                    p.density[i],
                    m.rest_density_at(p.temperature[i]),
                    compression_only,
                )
            })
            .fold(0.0, f64::max)
    }

    fn integrate(&mut self, dt: f64) {
        self.advance_motion(dt);
        self.diffuse(dt);
    }

    fn advance_motion(&mut self, dt: f64) {
        self.moved();
        self.last_dt = dt;
        let domain = self.cfg.domain;
        let acc = &self.acceleration;
        let kind = &self.p.kind;
        let moving = self.cfg.moving;
        let open = self
            .cfg
            .ambient
            .as_ref()
            .map_or(&[][..], |(_, layer)| layer.open_faces());
        self.p
            .velocity
            .par_iter_mut()
            .zip(self.p.position.par_iter_mut())
            .enumerate()
            .for_each(|(i, (v, x))| {
                if moving && kind[i] == Kind::Air {
                    *v += acc[i] * dt;
                    *x += *v * dt;
                    crate::physics::substitution::reflect(open, x, v);
                    domain.wrap(x);
                }
            });
        if moving && self.cfg.shifting > 0.0 {
            self.shift();
        }
    }

    fn diffuse(&mut self, dt: f64) {
        self.stale();
        let rate = &self.heat_rate;
        self.p
            .temperature
            .par_iter_mut()
            .enumerate()
            .for_each(|(i, t)| *t += rate[i] * dt);
        self.books.thermostat_j += self.boundary_power.thermostat_j * dt;
        self.books.ambient_j += self.boundary_power.ambient_j * dt;
        self.books.ambient_vapour_kg += self.ambient_vapour_rate * dt;
        if self.cfg.humidity.is_some() {
            // The pair exchanges of dm_v/dt cancel in the sum: vapour mass is conserved.
            let vr = &self.vapour_rate;
            self.p
                .vapour
                .par_iter_mut()
                .enumerate()
                .for_each(|(i, m)| *m += dt * vr[i]);
        }
    }

    fn humidity(&mut self) {
        let Some((scheme, diffusivity)) = self.cfg.humidity else {
            return;
        };
        let mut rate = std::mem::take(&mut self.vapour_rate);
        // The ambient's vapour exchange (where it has a humidity): its rates, and its row
        // coefficients, which add to each particle's row of the bound.
        let exchange = match self
            .cfg
            .ambient
            .as_ref()
            .and_then(|a| a.0.specific_humidity)
        {
            Some(q_env) => crate::physics::substitution::vapour_exchanges(
                &self.layer_sums.coupling,
                &self.p.kind,
                &self.p.mass,
                &self.p.density,
                &self.p.vapour,
                diffusivity,
                self.layer_rest,
                q_env,
            ),
            None => Vec::new(),
        };
        let rows: Vec<f64> = exchange.iter().map(|e| e.1).collect();
        // The heat or force pass may have computed them already, in its walk of the pairs.
        if std::mem::take(&mut self.vapour_fresh) {
            debug_assert!(
                exchange.is_empty(),
                "fused only without the ambient's vapour"
            );
            std::mem::swap(&mut rate, &mut self.fused_vapour.0);
            self.rates.diffusion_stiffness = self.fused_vapour.1;
        } else {
            self.rates.diffusion_stiffness = humidity::vapour_rate(
                scheme,
                &self.neighborhood(),
                &self.p.kind,
                &self.p.mass,
                &self.p.density,
                &self.p.vapour,
                diffusivity,
                &rows,
                &mut rate,
            );
        }
        if !exchange.is_empty() {
            for (r, e) in rate.iter_mut().zip(&exchange) {
                *r += e.0;
            }
            // Summed in particle order: the same bits with any thread count.
            self.ambient_vapour_rate = exchange.iter().map(|e| e.0).sum();
        }
        self.vapour_rate = rate;
        if self.cfg.condensation && self.cfg.diffusion_limited {
            use crate::physics::condensation_flux as flux;
            let (mut faces, mut rate, mut onto) = (
                std::mem::take(&mut self.face_vapour),
                std::mem::take(&mut self.condensing),
                std::mem::take(&mut self.condensing_onto),
            );
            let nb = self.neighborhood();
            flux::face_vapour(
                &nb,
                &self.p.kind,
                &self.p.id,
                &self.cfg.face_planes,
                &self.cfg.faces,
                &self.p.mass,
                &self.p.temperature,
                &self.p.vapour,
                &mut faces,
            );
            // The faces' terms add to each row: a bound on the sum is the sum of the bounds.
            self.rates.diffusion_stiffness += flux::condensation_rates(
                scheme,
                &nb,
                &self.p.kind,
                &self.p.mass,
                &self.p.vapour,
                &faces,
                diffusivity,
                self.cfg.momentum.lattice_volume,
                &mut rate,
                &mut onto,
            );
            (self.face_vapour, self.condensing, self.condensing_onto) = (faces, rate, onto);
        }
    }

    fn phase(&mut self, time_s: f64) {
        self.moved();
        let mut rh = std::mem::take(&mut self.p.humidity);
        let mut dp = std::mem::take(&mut self.dew_point);
        let events = phase::phase_pass(
            &self.neighborhood(),
            &self.p.kind,
            &self.p.mass,
            &self.p.temperature,
            &self.p.vapour,
            self.cfg.condensation && !self.cfg.diffusion_limited,
            &mut rh,
            &mut dp,
        );
        self.p.humidity = rh;
        self.dew_point = dp;
        let events = if self.cfg.condensation && self.cfg.diffusion_limited {
            // What the faces took up over the last step, in particle order, never more vapour
            // than the particle holds.
            let dt = self.last_dt;
            (0..self.condensing.len())
                .filter(|&i| self.condensing[i] > 0.0)
                .map(|i| phase::Condensation {
                    air: i,
                    solid: self.condensing_onto[i],
                    mass: (self.condensing[i] * dt).min(self.p.vapour[i]),
                })
                .collect()
        } else {
            events
        };
        // Applied serially in particle order: vapour to liquid exactly (the same Δm leaves one and
        // enters the other), latent heat into the solid (or its thermostat, if it is held fixed).
        for e in events {
            let (air, solid) = (e.air, e.solid);
            self.p.vapour[air] -= e.mass;
            let q = self.p.vapour[air] / self.p.mass[air];
            self.p.humidity[air] = phase::relative_humidity_of(self.p.temperature[air], q);
            self.dew_point[air] = phase::dew_point_of(q);
            let q = phase::latent_heat(self.p.temperature[solid]) * e.mass;
            let sid = self.p.id[solid];
            if self.cfg.fixed_temperature[sid as usize] {
                self.books.thermostat_j += q;
            } else {
                self.p.temperature[solid] += q / (self.p.mass[solid] * self.p.heat_capacity[solid]);
            }
            self.book_condensation(air, solid, e.mass, q, time_s);
        }
    }

    fn drops(&self) -> &[Drop<D>] {
        &self.drops
    }

    fn drain_events(&mut self) -> Vec<CondensationEvent<D>> {
        std::mem::take(&mut self.events)
    }

    fn latent_heat_released_j(&self) -> f64 {
        self.latent_heat
    }

    fn heat_books(&self) -> Option<HeatBooks> {
        Some(self.books)
    }

    fn restore_books(&mut self, drops: Vec<Drop<D>>, latent_heat_j: f64, heat: HeatBooks) {
        self.books = heat;
        self.drop_of_solid = drops
            .iter()
            .enumerate()
            .map(|(k, d)| (d.on_solid, k))
            .collect();
        self.drops = drops;
        self.latent_heat = latent_heat_j;
    }

    fn rates(&self) -> Rates {
        self.rates
    }

    fn particles(&mut self) -> &Particles<D> {
        &self.p
    }

    fn pairs(&self) -> usize {
        self.nbrs.pairs()
    }
}
