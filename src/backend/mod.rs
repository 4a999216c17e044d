//! The interface every back end implements: one method per particle pass of the paper's Part A.
//!
//! The [`crate::pipeline`] decides which passes run and in which order; a back end only carries them
//! out on the state it owns (on the host for [`cpu::CpuBackend`], on a device for a GPU back end, which
//! then only copies particles back in [`Backend::particles`]). The CPU back end is the reference the
//! others are tested against.

pub mod cpu;
#[cfg(feature = "gpu")]
pub mod gpu;

use crate::health::RunError;
use crate::particles::{CondensationEvent, Drop, Particles};
use crate::physics::convection::ConvectionModel;

/// Rates the time-step limiter reads after the force and heat passes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Rates {
    /// Largest air speed, m/s.
    pub max_speed: f64,
    /// Largest air acceleration, m/s².
    pub max_acceleration: f64,
    /// Gershgorin bound `max_i Σ_j |c_ij|` of the conduction operator, 1/s (0 without heat).
    pub conduction_stiffness: f64,
    /// The same bound for the humidity operator, 1/s (0 without humidity).
    pub diffusion_stiffness: f64,
}

/// Heat that crossed the model's boundaries so far, J: what makes the thermal energy's books close,
/// `Σ m c T (t) - Σ m c T (0) = latent - thermostats + ambient`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HeatBooks {
    /// Taken by fixed-temperature solids (thermostats): the conduction into them, and the latent
    /// heat released onto them.
    pub thermostat_j: f64,
    /// Supplied by the Eq. 11 ambient.
    pub ambient_j: f64,
    /// Vapour supplied by the ambient (where it has a humidity), kg.
    pub ambient_vapour_kg: f64,
}

/// One implementation of the particle passes.
pub trait Backend<const D: usize> {
    /// Name for summaries (`cpu`, `gpu`).
    fn name(&self) -> &'static str;
    /// Bins particles and lists neighbours; when `reorder` is set, first sorts particles by cell.
    fn neighbors(&mut self, reorder: bool);
    /// Summation density (with the Eq. 11 layer's share at the ambient's rest density at
    /// `T_env(time_s)` where the scene has an ambient) and the equation of state.
    fn density(&mut self, time_s: f64);
    /// Accelerations: pressure, viscosity, gravity, Eq. 1 (through the EOS) and Eq. 2.
    fn forces(&mut self);
    /// Conduction rates `dT/dt` (with the Eq. 11 ambient at `T_env(time_s)` where the scene has one).
    fn heat(&mut self, time_s: f64);
    /// Vapour transport rates (Eq. 12 or the Brookshaw form, applied to the vapour density).
    fn humidity(&mut self);
    /// The implicit incompressible pressure solve for a step of `dt` ([`crate::physics::iisph`]):
    /// the pressures, and their acceleration added to the force pass's. `flow_step` is the step
    /// the flow alone would allow ([`crate::pipeline::timestep::flow_step`]): the particle shift of
    /// the integration that follows is scaled by `dt` over it, and a correction per flow step
    /// takes away a share of the density error set by it
    /// ([`crate::physics::iisph::correction_share`]). Only scenes with
    /// `fluid.pressure_solver = "iisph"` run it; a back end without it refuses them when it is
    /// made.
    fn pressure(&mut self, dt: f64, flow_step: f64) -> crate::physics::iisph::SolveReport;
    /// Advances velocities, positions, temperatures and vapour by `dt` (symplectic Euler for
    /// motion, forward Euler for temperature and vapour).
    fn integrate(&mut self, dt: f64);
    /// Advances velocities and positions alone by `dt`, as [`Backend::integrate`] moves them:
    /// the motion of a step whose diffusion [`Backend::diffuse`] took in sub-steps.
    fn advance_motion(&mut self, dt: f64);
    /// Advances temperatures and vapour alone by `dt` with the last heat and humidity passes'
    /// rates, as [`Backend::integrate`] advances them (with the heat and vapour that crossed the
    /// boundaries), the particles left where they are: one sub-step of a step's diffusion
    /// (`time.max_diffusion_substeps`, [`crate::pipeline::timestep::diffusion_substeps`]). A
    /// back end without the two refuses scenes that sub-step when it is made.
    fn diffuse(&mut self, dt: f64);
    /// RH and dew point of every air particle, and condensation on cold surfaces (Eq. 7–9): moves
    /// the condensed vapour into drops and releases its latent heat.
    fn phase(&mut self, time_s: f64);
    /// The liquid on surfaces.
    fn drops(&self) -> &[Drop<D>];
    /// Condensation events since the last call.
    fn drain_events(&mut self) -> Vec<CondensationEvent<D>>;
    /// Latent heat released so far, J.
    fn latent_heat_released_j(&self) -> f64;
    /// The heat that crossed the boundaries so far (`None` where a back end does not keep it).
    fn heat_books(&self) -> Option<HeatBooks> {
        None
    }
    /// Puts back the books of a checkpoint: the contact-point drops, the latent heat released so
    /// far and the boundary heat (the particles come with the back end's construction).
    fn restore_books(&mut self, drops: Vec<Drop<D>>, latent_heat_j: f64, heat: HeatBooks);
    /// What the time-step limiter needs, from the last force and heat passes.
    fn rates(&self) -> Rates;
    /// The current particles (a GPU back end copies them back first).
    fn particles(&mut self) -> &Particles<D>;
    /// Number of neighbour pairs in the last neighbour pass.
    fn pairs(&self) -> usize;
    /// The largest density variation `|ρ/ρ_rest − 1|` of an air particle in the current state
    /// (with `compression_only`, the largest `ρ/ρ_rest − 1`, at least 0); a device back end answers
    /// from its last [`Backend::check`]; 0 without air.
    fn max_density_variation(&mut self, compression_only: bool) -> f64;
    /// Stops the run where the state went non-finite or reached a singularity of Eq. 1–2
    /// ([`crate::health::check_state`]); a device back end checks on the device and copies the
    /// particles back only to name what went wrong.
    fn check(&mut self, conv: &ConvectionModel, step: u64) -> Result<(), RunError> {
        crate::health::check_state(self.particles(), conv, step)
    }
}
