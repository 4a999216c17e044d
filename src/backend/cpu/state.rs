//! The CPU back end's construction, its accessors, the shifting step and the condensation books.

use super::{CpuBackend, CpuConfig};
use crate::backend::{HeatBooks, Rates};
use crate::neighbor::{NeighborList, UniformGrid};
use crate::particles::{CondensationEvent, Drop, Kind, Particles, Vector};
use crate::physics::Neighborhood;
use crate::physics::fluid::WallState;

impl<const D: usize> CpuBackend<D> {
    /// A back end owning `particles`, with no neighbours listed yet (the first neighbour pass bins
    /// them).
    pub fn new(cfg: CpuConfig<D>, particles: Particles<D>) -> Self {
        let n = particles.len();
        CpuBackend {
            grid: UniformGrid::new(cfg.domain, cfg.kernel.support_radius()),
            cfg,
            p: particles,
            nbrs: NeighborList::default(),
            acceleration: vec![Vector::zeros(); n],
            wall: WallState::default(),
            heat_rate: vec![0.0; n],
            vapour_rate: vec![0.0; n],
            fused_vapour: (Vec::new(), 0.0),
            vapour_fresh: false,
            fused_heat: (Vec::new(), 0.0),
            heat_fresh: false,
            face_vapour: Vec::new(),
            condensing: Vec::new(),
            condensing_onto: Vec::new(),
            last_dt: 0.0,
            shift_fraction: 1.0,
            scratch: Vec::new(),
            face_scratch: Vec::new(),
            pair_gradients: Default::default(),
            kept: Default::default(),
            layer_sums: Default::default(),
            layer_rest: 0.0,
            ambient_vapour_rate: 0.0,
            dew_point: vec![f64::NEG_INFINITY; n],
            drops: Vec::new(),
            drop_of_solid: std::collections::HashMap::new(),
            events: Vec::new(),
            latent_heat: 0.0,
            books: HeatBooks::default(),
            boundary_power: HeatBooks::default(),
            rates: Rates::default(),
        }
    }

    pub(super) fn neighborhood(&self) -> Neighborhood<'_, D> {
        Neighborhood {
            position: &self.p.position,
            neighbors: &self.nbrs,
            kernel: &self.cfg.kernel,
            domain: &self.cfg.domain,
        }
    }

    /// The neighbour list of the last neighbour pass.
    pub fn neighbor_list(&self) -> &NeighborList {
        &self.nbrs
    }

    /// Accelerations of the last force pass.
    pub fn accelerations(&self) -> &[Vector<D>] {
        &self.acceleration
    }

    /// Particle shifting after the positions moved (with the neighbour list and densities of this
    /// step's start). Under the implicit solver the shift is scaled by the step over the flow's
    /// step, as the pressure pass found it ([`crate::physics::iisph::step_fraction`]): the solver
    /// undoes within the next step whatever density change a shift makes, so the full shift at
    /// every one of many shorter steps drives the air at `δρ h/Δt` (see `docs/flow.md`).
    pub(super) fn shift(&mut self) {
        let fraction = if self.cfg.incompressible.is_some() {
            self.shift_fraction
        } else {
            1.0
        };
        let p = &mut self.p;
        let volume: Vec<f64> = (0..p.len()).map(|i| p.mass[i] / p.density[i]).collect();
        let mut q: Vec<f64> = (0..p.len()).map(|i| p.vapour[i] / p.mass[i]).collect();
        let positions = p.position.clone();
        let nb = Neighborhood {
            position: &positions,
            neighbors: &self.nbrs,
            kernel: &self.cfg.kernel,
            domain: &self.cfg.domain,
        };
        crate::physics::shifting::shift(
            &nb,
            &p.kind,
            &volume,
            self.cfg.momentum.lattice_volume,
            self.cfg.shifting,
            fraction,
            &mut p.position,
            &mut p.velocity,
            &mut p.temperature,
            &mut q,
        );
        // (A scene with an [ambient] has no shifting: its open faces need no reflection here.)
        for i in 0..p.len() {
            if p.kind[i] == Kind::Air {
                self.cfg.domain.wrap(&mut p.position[i]);
                p.vapour[i] = q[i] * p.mass[i];
            }
        }
    }

    /// The walls' fluid state of the last density pass.
    pub fn wall_state(&self) -> &WallState<D> {
        &self.wall
    }

    /// Heat rates of the last heat pass, K/s.
    pub fn heat_rates(&self) -> &[f64] {
        &self.heat_rate
    }

    /// Books a condensation of `mass` kg from particle `air` onto solid particle `solid` whose
    /// latent heat was `latent_j` (applied to the particles by the caller): the total, the drop on
    /// that solid, and the event for the surface.
    pub(crate) fn book_condensation(
        &mut self,
        air: usize,
        solid: usize,
        mass: f64,
        latent_j: f64,
        time_s: f64,
    ) {
        self.latent_heat += latent_j;
        let sid = self.p.id[solid];
        let position = self.p.position[solid];
        let k = *self.drop_of_solid.entry(sid).or_insert_with(|| {
            self.drops.push(Drop {
                position,
                mass: 0.0,
                born_s: time_s,
                on_solid: sid,
            });
            self.drops.len() - 1
        });
        self.drops[k].mass += mass;
        self.events.push(CondensationEvent {
            position,
            mass,
            time_s,
            air: self.p.id[air],
            solid: sid,
        });
    }

    /// Vapour mass rates `dm_v/dt` of the last humidity pass, kg/s.
    pub fn vapour_rates(&self) -> &[f64] {
        &self.vapour_rate
    }

    /// Dew points of the last phase pass, °C (`-∞` for solids and dry air).
    pub fn dew_points(&self) -> &[f64] {
        &self.dew_point
    }
}
