//! What the CPU passes need that does not change during a run.

use crate::domain::Domain;
use crate::kernel::Kernel;
use crate::physics::fluid::{MomentumParams, TaitEos};
use crate::physics::heat::HeatScheme;
use crate::physics::heat::ambient::{AmbientLayer, AmbientModel};
use crate::physics::humidity::HumidityScheme;
use crate::physics::iisph::IisphParams;

/// Everything the passes need that does not change during a run.
#[derive(Clone, Debug)]
pub struct CpuConfig<const D: usize> {
    /// The simulation box: bounds and periodic axes for the neighbour search and the minimum image.
    pub domain: Domain<D>,
    /// Smoothing kernel of the pair sums (smoothing length `h`; its support `2h` sizes the grid).
    pub kernel: Kernel<D>,
    /// Tait equation of state giving the air's pressure from its density and temperature.
    pub eos: TaitEos,
    /// The implicit incompressible solve that replaces the equation of state (`None`: weakly
    /// compressible).
    pub incompressible: Option<IisphParams>,
    /// Gravity, viscosities and the Eq. 1–2 convection constants of the momentum pass.
    pub momentum: MomentumParams<D>,
    /// Which air–air conduction operator the heat pass uses.
    pub heat: HeatScheme,
    /// Whether air particles move (false in pure-diffusion scenes).
    pub moving: bool,
    /// The particle-shifting coefficient `A` (0: no shifting), [`crate::physics::shifting`].
    pub shifting: f64,
    /// Indexed by particle id: temperature held fixed (thermostat solids).
    pub fixed_temperature: Vec<bool>,
    /// Indexed by particle id: the face a thermostat holds its temperature at (`None`: at its
    /// particles), [`crate::physics::heat::face`].
    pub faces: crate::particles::PerSolid<crate::physics::heat::face::FaceCondition>,
    /// Indexed by particle id: the face of each solid particle's block that air touches (the
    /// walls' no-slip velocity is extrapolated through it).
    pub face_planes: crate::particles::PerSolid<crate::physics::heat::face::FacePlane>,
    /// Indexed by particle id: the fraction of the initial lattice's kernel sum each wall
    /// particle lacks ([`crate::physics::fluid::wall_deficit`]; empty: none).
    pub wall_deficit: Vec<f64>,
    /// Eq. 11: the ambient and the ideal low-region lattice around the high region.
    pub ambient: Option<(AmbientModel, AmbientLayer<D>)>,
    /// Humidity operator and vapour diffusivity (m²/s).
    pub humidity: Option<(HumidityScheme, f64)>,
    /// The most sub-steps the pipeline may split a step's diffusion into
    /// (`time.max_diffusion_substeps`; 1: none), read by a back end that cannot
    /// ([`crate::backend::Backend::diffuse`]).
    pub diffusion_substeps: usize,
    /// Whether the phase pass condenses vapour onto cold solids (else it only computes RH and dew
    /// points).
    pub condensation: bool,
    /// Whether condensation is diffusion-limited at the faces
    /// ([`crate::physics::condensation_flux`]) rather than the paper's excess at once.
    pub diffusion_limited: bool,
    /// Whether the walk of the pairs that computes the conduction (the heat pass's, or the force
    /// pass's under `fuse_forces`) computes the vapour rates too ([`crate::physics::transport`])
    /// where both run and no ambient exchanges vapour; the same bits either way (off only to
    /// test that).
    pub fuse_transport: bool,
    /// Whether the force pass walks the pairs once for the momentum, the conduction and (as
    /// `fuse_transport` allows) the vapour, leaving the heat pass only the boundary powers: set
    /// where every step runs the heat pass after the force pass and there is no ambient; the
    /// same bits either way (off to test that, and where a step has no heat pass, which would
    /// waste the walk's conduction).
    pub fuse_forces: bool,
    /// Whether, where the diffusion takes sub-steps, the walk that finds a sub-step's conduction
    /// (and vapour) keeps each pair's coefficients for the next sub-steps to sum
    /// ([`crate::physics::transport::KeptCoefficients`]); the same bits either way (off only to
    /// test that).
    pub keep_coefficients: bool,
}
