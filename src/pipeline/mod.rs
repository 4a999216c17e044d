//! The step: which passes a scene needs, in which order, the time step, and counters and timers per
//! pass.
//!
//! A [`Plan`] is made from the scene once. A pass the scene does not need is not in the plan, so it
//! never runs (its counter stays 0, which `tests/pipeline.rs` checks):
//! * no `[fluid]` table: particles never move, so neighbours and density are computed only once, at
//!   set-up, and there is no force pass (pure-diffusion verification scenes);
//! * no `[heat]` table, or every particle at one temperature: no heat pass;
//! * no `[humidity]` table, or no vapour: no humidity, phase or surface pass;
//! * no `[surface]` table: no surface pass (condensed water stays as drops at the contact points).
//!
//! Per step: neighbours → density + EOS → forces → heat → humidity → choose `dt` → (implicit
//! pressure solve) → integrate → phase (RH, dew point, condensation) → check the state.

pub mod guard;
pub mod timestep;

use std::time::{Duration, Instant};

use crate::backend::Backend;
pub use crate::health::{RunError, check_state};
use crate::physics::convection::ConvectionModel;
use crate::scene::Scene;
use timestep::{DtLimit, Limits};

/// A particle pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Pass {
    /// Binning and neighbour lists (with the periodic reorder by cell).
    Neighbors,
    /// Summation density and the equation of state.
    Density,
    /// Pressure, viscosity, gravity and buoyancy accelerations (without the pressure under an
    /// implicit solve).
    Forces,
    /// Conduction rates (the scene's heat operator, plus the Eq. 11 ambient where it has one).
    Heat,
    /// Vapour transport rates (Eq. 12 or the Brookshaw form).
    Humidity,
    /// The implicit incompressible pressure solve for the chosen `dt` (IISPH scenes only), its
    /// acceleration added to the force pass's.
    Pressure,
    /// Advances velocities, positions, temperatures and vapour by `dt`.
    Integrate,
    /// RH, dew points and condensation onto cold solids.
    Phase,
    /// The height-map surface: deposits condensation events, then one step of Algorithm 1.
    Surface,
}

impl Pass {
    /// Every pass, in step order (also the order of the per-pass statistics).
    pub const ALL: [Pass; 9] = [
        Pass::Neighbors,
        Pass::Density,
        Pass::Forces,
        Pass::Heat,
        Pass::Humidity,
        Pass::Pressure,
        Pass::Integrate,
        Pass::Phase,
        Pass::Surface,
    ];

    /// Name in summaries and timing tables.
    pub fn name(self) -> &'static str {
        match self {
            Pass::Neighbors => "neighbors",
            Pass::Density => "density",
            Pass::Forces => "forces",
            Pass::Heat => "heat",
            Pass::Humidity => "humidity",
            Pass::Pressure => "pressure",
            Pass::Integrate => "integrate",
            Pass::Phase => "phase",
            Pass::Surface => "surface",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// Which passes run once at set-up and which every step.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Plan {
    /// Passes run once by `Simulation::new`, before the first step.
    pub setup: Vec<Pass>,
    /// Passes of every step, in order.
    pub step: Vec<Pass>,
}

impl Plan {
    /// The passes `scene` needs (see the module documentation for which are left out).
    pub fn for_scene(scene: &Scene) -> Plan {
        let moving = scene.fluid.is_some();
        let heat = scene.heat.is_some() && scene.has_temperature_differences();
        let humidity = scene.humidity.is_some() && scene.has_vapour();
        // Set-up always bins particles and computes density, so the first frame is complete, and
        // (with humidity) the phase pass, so it starts with RH and dew points.
        let mut setup = vec![Pass::Neighbors, Pass::Density];
        if humidity {
            setup.push(Pass::Phase);
        }
        let mut step = Vec::new();
        if moving {
            step.extend([Pass::Neighbors, Pass::Density, Pass::Forces]);
        }
        if heat {
            step.push(Pass::Heat);
        }
        if humidity {
            step.push(Pass::Humidity);
        }
        if scene
            .fluid
            .as_ref()
            .is_some_and(|f| f.pressure_solver == crate::scene::PressureSolverKind::Iisph)
        {
            step.push(Pass::Pressure);
        }
        step.push(Pass::Integrate);
        if humidity {
            step.push(Pass::Phase);
            if scene.surface.is_some() {
                step.push(Pass::Surface);
            }
        }
        Plan { setup, step }
    }

    /// Whether the pass runs at set-up or every step.
    pub fn contains(&self, pass: Pass) -> bool {
        self.setup.contains(&pass) || self.step.contains(&pass)
    }
}

/// Calls and wall time of one pass.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PassStats {
    /// Number of times the pass ran.
    pub calls: u64,
    /// Total wall-clock time spent in it.
    pub wall: Duration,
}

/// The state of a record of one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepInfo {
    /// Number of steps taken when this one ended (1 for the first step).
    pub step: u64,
    /// Simulated time at the end of the step, s.
    pub time_s: f64,
    /// The step's length, s.
    pub dt_s: f64,
    /// Which limit chose `dt_s`.
    pub limit: DtLimit,
}

/// A scene being stepped on a back end.
pub struct Simulation<const D: usize, B: Backend<D>> {
    /// The back end that owns and advances the particles.
    pub backend: B,
    /// Which passes run at set-up and every step.
    pub plan: Plan,
    limits: Limits,
    convection: ConvectionModel,
    guard: Option<guard::Guard>,
    reorder_every: usize,
    stats: [PassStats; 9],
    solves: SolveTotals,
    limit_counts: [u64; 6],
    /// This step's flow step ([`timestep::flow_step`]), chosen with the step.
    flow_step: f64,
    /// Steps taken so far.
    pub step: u64,
    /// Simulated time, s.
    pub time_s: f64,
    /// The last step's record (`None` before the first step).
    pub last: Option<StepInfo>,
    /// The surface model (height map and drops), when the scene has one.
    pub surface: Option<crate::surface::SurfaceSim>,
    /// Condensation events not yet written out; the first `deposited` of them are on the surface.
    events: Vec<crate::particles::CondensationEvent<D>>,
    deposited: usize,
    /// Indexed by solid particle id: whether it belongs to the block the surface lies on (empty:
    /// every solid does).
    surface_solids: Vec<bool>,
}

impl<const D: usize, B: Backend<D>> Simulation<D, B> {
    /// Runs the set-up passes of `plan`.
    pub fn new(scene: &Scene, backend: B) -> Self {
        let mut sim = Self::unstarted(scene, backend);
        for pass in sim.plan.setup.clone() {
            sim.run_pass(pass, 0.0);
        }
        // What condensed at set-up is on the surface from step 0, so that its books close there too.
        sim.deposit_pending();
        sim
    }

    /// Continues a run from a checkpoint's step, time, limit counts (as [`Simulation::limit_counts`]
    /// gives them) and surface, on a back end
    /// built from its particles (with its books restored). The set-up passes rebuild what a
    /// checkpoint does not keep — the neighbour list (without reordering: the checkpoint's order is
    /// the run's) and the density — and the set-up condensation, which already happened, does not
    /// run again.
    pub fn resume(
        scene: &Scene,
        backend: B,
        step: u64,
        time_s: f64,
        limit_counts: &[u64],
        surface: Option<crate::surface::SurfaceState>,
    ) -> Result<Self, String> {
        let mut sim = Self::unstarted(scene, backend);
        (sim.step, sim.time_s) = (step, time_s);
        if limit_counts.len() != sim.limit_counts.len() {
            return Err(format!(
                "{} time-step limits, expected {}",
                limit_counts.len(),
                sim.limit_counts.len()
            ));
        }
        // In the order of `limit_counts()`, which is `DtLimit::ALL`'s.
        for (l, &n) in DtLimit::ALL.iter().zip(limit_counts) {
            sim.limit_counts[*l as usize] = n;
        }
        match (sim.surface.as_mut(), surface) {
            (Some(s), Some(state)) => s.restore(state)?,
            (None, None) => {}
            _ => return Err("the checkpoint and the scene disagree on having a surface".into()),
        }
        for pass in sim.plan.setup.clone() {
            match pass {
                Pass::Neighbors => sim.backend.neighbors(false),
                Pass::Phase => {}
                other => sim.run_pass(other, 0.0),
            }
        }
        Ok(sim)
    }

    /// The simulation before its set-up passes.
    fn unstarted(scene: &Scene, backend: B) -> Self {
        let plan = Plan::for_scene(scene);
        let limits = Limits {
            smoothing_length: scene.smoothing_length,
            max_step: scene.max_time_step,
            // An incompressible solve has no acoustic limit: its CFL limit is the flow's speed.
            sound_speed: scene.fluid.as_ref().map(|f| match f.pressure_solver {
                crate::scene::PressureSolverKind::Wcsph => f.sound_speed,
                crate::scene::PressureSolverKind::Iisph => 0.0,
            }),
            viscosity: scene.fluid.as_ref().map(|f| f.kinematic_viscosity),
            conduction: plan.contains(Pass::Heat),
            diffusion: plan.contains(Pass::Humidity),
            diffusion_substeps: scene.max_diffusion_substeps,
        };
        Simulation {
            backend,
            plan,
            limits,
            convection: scene.convection,
            guard: guard::Guard::for_scene(scene),
            reorder_every: scene.reorder_every,
            stats: Default::default(),
            solves: SolveTotals::default(),
            flow_step: f64::INFINITY,
            limit_counts: [0; 6],
            step: 0,
            time_s: 0.0,
            last: None,
            surface: scene.surface.clone().map(crate::surface::SurfaceSim::new),
            events: Vec::new(),
            deposited: 0,
            surface_solids: match scene.surface_block {
                Some(k) => scene
                    .solid_block_of()
                    .into_iter()
                    .map(|b| b == Some(k))
                    .collect(),
                None => Vec::new(),
            },
        }
    }

    /// Whether the solid particle `id` belongs to the block the surface lies on (condensation on
    /// others stays off its height map, as drops at the contact points).
    pub fn on_surface_solid(&self, id: u32) -> bool {
        on_surface_solid(&self.surface_solids, id)
    }

    /// Puts the condensation events the surface has not yet received onto it (those on the
    /// surface's own solid).
    fn deposit_pending(&mut self) {
        if let Some(surface) = self.surface.as_mut() {
            // Scenes allow a surface only in 3D.
            for e in &self.events[self.deposited..] {
                if !on_surface_solid(&self.surface_solids, e.solid) {
                    continue;
                }
                surface.deposit_world(
                    &nalgebra::Vector3::new(e.position[0], e.position[1], e.position[2]),
                    e.mass,
                );
            }
            self.deposited = self.events.len();
        }
    }

    fn run_pass(&mut self, pass: Pass, dt: f64) {
        self.run_pass_at(pass, dt, self.time_s);
    }

    /// [`Simulation::run_pass`] with the heat pass's ambient read at `time_s` (a diffusion
    /// sub-step's time within the step).
    fn run_pass_at(&mut self, pass: Pass, dt: f64, time_s: f64) {
        let start = Instant::now();
        match pass {
            Pass::Neighbors => {
                let reorder =
                    self.reorder_every > 0 && self.step.is_multiple_of(self.reorder_every as u64);
                self.backend.neighbors(reorder)
            }
            Pass::Density => self.backend.density(self.time_s),
            Pass::Forces => self.backend.forces(),
            Pass::Heat => self.backend.heat(time_s),
            Pass::Humidity => self.backend.humidity(),
            Pass::Pressure => {
                let r = self.backend.pressure(dt, self.flow_step);
                self.solves.add(&r);
            }
            Pass::Integrate => self.backend.integrate(dt),
            Pass::Phase => {
                self.backend.phase(self.time_s + dt);
                let new = self.backend.drain_events();
                self.events.extend(new);
            }
            Pass::Surface => {
                self.deposit_pending();
                if let Some(surface) = self.surface.as_mut() {
                    surface.step(dt);
                }
            }
        }
        let s = &mut self.stats[pass.index()];
        s.calls += 1;
        s.wall += start.elapsed();
    }

    /// Advances one step.
    pub fn advance(&mut self) -> Result<StepInfo, RunError> {
        let passes = self.plan.step.clone();
        let mut dt = 0.0;
        let mut limit = DtLimit::MaxStep;
        let mut substeps = 1;
        let mut chosen = false;
        for pass in passes {
            // The step is chosen before the first pass that needs it.
            if (pass == Pass::Pressure || pass == Pass::Integrate) && !chosen {
                let rates = self.backend.rates();
                (dt, limit) = timestep::choose(&self.limits, &rates);
                self.flow_step = timestep::flow_step(&self.limits, &rates);
                substeps = timestep::diffusion_substeps(&self.limits, &rates, dt);
                chosen = true;
            }
            if pass == Pass::Integrate && substeps > 1 {
                self.integrate_in_substeps(dt, substeps);
            } else {
                self.run_pass(pass, dt);
            }
        }
        self.step += 1;
        self.time_s += dt;
        self.limit_counts[limit as usize] += 1;
        let info = StepInfo {
            step: self.step,
            time_s: self.time_s,
            dt_s: dt,
            limit,
        };
        self.last = Some(info);
        self.backend.check(&self.convection, self.step)?;
        if let Some(g) = self.guard.as_mut() {
            g.check(&mut self.backend, self.step)?;
        }
        Ok(info)
    }

    /// The integration of a step of `dt` whose conduction and vapour diffusion take `n`
    /// sub-steps of `dt/n` ([`timestep::diffusion_substeps`]): the temperatures and the vapour
    /// advanced by the step's rates, then `n − 1` times the heat and humidity passes run again on
    /// the step's positions and their rates advance them, and only then the particles moved by
    /// `dt`. The sub-steps' passes count as calls of their own; the integration, as one.
    fn integrate_in_substeps(&mut self, dt: f64, n: usize) {
        let h = dt / n as f64;
        let start = Instant::now();
        self.backend.diffuse(h);
        let mut spent = start.elapsed();
        for s in 1..n {
            let t = self.time_s + s as f64 * h;
            for pass in [Pass::Heat, Pass::Humidity] {
                if self.plan.step.contains(&pass) {
                    self.run_pass_at(pass, h, t);
                }
            }
            let start = Instant::now();
            self.backend.diffuse(h);
            spent += start.elapsed();
        }
        let start = Instant::now();
        self.backend.advance_motion(dt);
        let s = &mut self.stats[Pass::Integrate.index()];
        s.calls += 1;
        s.wall += spent + start.elapsed();
    }

    /// Condensation events ready to be written out (with a surface: those it has received).
    pub fn take_events(&mut self) -> Vec<crate::particles::CondensationEvent<D>> {
        let upto = if self.surface.is_some() {
            self.deposited
        } else {
            self.events.len()
        };
        self.deposited -= upto.min(self.deposited);
        self.events.drain(..upto).collect()
    }

    /// Calls and wall time of every pass (zero calls for a pass the plan left out).
    pub fn stats(&self) -> Vec<(Pass, PassStats)> {
        Pass::ALL
            .iter()
            .map(|&p| (p, self.stats[p.index()]))
            .collect()
    }

    /// The compressibility guard of a flow scene (`None` without a `[fluid]` table): the
    /// largest density variation its checks found over this process's steps, from the first
    /// step or the resume ([`guard::Guard::largest_density_variation`]).
    pub fn guard(&self) -> Option<&guard::Guard> {
        self.guard.as_ref()
    }

    /// The pressure solves so far (all zero without an implicit solve).
    pub fn pressure_solves(&self) -> SolveTotals {
        self.solves
    }

    /// How many steps each limit bound.
    pub fn limit_counts(&self) -> Vec<(DtLimit, u64)> {
        DtLimit::ALL
            .iter()
            .map(|&l| (l, self.limit_counts[l as usize]))
            .collect()
    }
}

/// What the implicit pressure solves of a run did, summed over its steps.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveTotals {
    /// Solves run (one a step).
    pub solves: u64,
    /// Conjugate-gradient iterations over all of them.
    pub iterations: u64,
    /// Solves that stopped at the iteration limit before the tolerance (and, with
    /// `fluid.max_particle_density_error`, before every particle a pressure reaches was within it).
    pub unconverged: u64,
    /// Solves whose mean density error ended above the scene's tolerance, not only the step's.
    /// With the density error corrected per step these are at most `unconverged` (the step's
    /// tolerance is at most the scene's); corrected per flow step, a converged solve may still
    /// carry part of a larger error into the next step and be counted here.
    pub above_scene_tolerance: u64,
    /// The largest mean density error a solve ended at (a fraction).
    pub worst_mean_density_error: f64,
    /// The largest density error of one particle at the end of a solve (a fraction).
    pub worst_max_density_error: f64,
}

impl SolveTotals {
    /// Counts one solve's report in.
    pub fn add(&mut self, r: &crate::physics::iisph::SolveReport) {
        self.solves += 1;
        self.iterations += r.iterations as u64;
        self.unconverged += u64::from(!r.converged);
        self.above_scene_tolerance += u64::from(r.mean_density_error > r.scene_tolerance);
        self.worst_mean_density_error = self.worst_mean_density_error.max(r.mean_density_error);
        self.worst_max_density_error = self.worst_max_density_error.max(r.max_density_error);
    }
}

/// [`Simulation::on_surface_solid`] over the mask (a free function, so that the deposit loop can
/// read it while it holds the surface).
fn on_surface_solid(mask: &[bool], id: u32) -> bool {
    mask.get(id as usize).copied().unwrap_or(true)
}
