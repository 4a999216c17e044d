//! Scene files: the TOML schema, its validation, and the particles a scene builds.
//!
//! Every key carries its unit (`spacing_m`, `temperature_c`, ...). Unknown keys are rejected, and every
//! value is checked against its allowed range; a [`SceneError`] names the file, the key, the value and
//! the range in one line. See `scenes/` for examples; `tests/scenes/bad/` holds one fixture per error.

mod build;
mod check;
mod default;
mod error;
mod flow;
mod limits;
mod schema;
mod solid_shape;
mod surface_table;
mod validate;

pub use default::{DEFAULT_SCENE, DEFAULT_SCENE_NAME};
pub use error::SceneError;
pub use flow::FlowNumbers;
pub use limits::{ABSOLUTE_ZERO_C, MAX_PARTICLES, MAX_SCENE_TEMPERATURE_C, MAX_SPEED_M_PER_S};

use std::path::Path;

use crate::kernel::KernelKind;
use crate::physics::convection::ConvectionModel;
use crate::physics::heat::HeatScheme;
use crate::physics::heat::ambient::AmbientModel;
use crate::physics::humidity::HumidityScheme;

use schema::{File, key_on_line, line_of};

// ---------------------------------------------------------------------------------------------
// The validated scene.

/// A box of air particles.
#[derive(Clone, Debug, PartialEq)]
pub struct AirBlock {
    /// Lower corner of the block, m.
    pub min: Vec<f64>,
    /// Upper corner of the block, m.
    pub max: Vec<f64>,
    /// Initial temperature, °C.
    pub temperature_c: f64,
    /// Initial relative humidity, percent (0 is dry air, allowed only without humidity transport).
    pub relative_humidity_percent: f64,
    /// Initial velocity, m/s.
    pub velocity: Vec<f64>,
}

/// A box of solid particles (wall, mirror, window).
#[derive(Clone, Debug, PartialEq)]
pub struct SolidBlock {
    /// Name in summaries (`solid<n>` when the file gives none).
    pub name: String,
    /// Its form: a box, or a cylinder or sphere carved from the air lattice.
    pub shape: SolidShape,
    /// Lower corner of the block (of its bounding box, for a curved one), m.
    pub min: Vec<f64>,
    /// Upper corner of the block (of its bounding box), m.
    pub max: Vec<f64>,
    /// Initial temperature (or the held one, for a thermostat), °C.
    pub temperature_c: f64,
    /// Material density, kg/m³.
    pub density: f64,
    /// Thermal conductivity, W/(m K).
    pub conductivity: f64,
    /// Specific heat capacity, J/(kg K).
    pub heat_capacity: f64,
    /// Held at its temperature (a thermostat) instead of conducting.
    pub fixed_temperature: bool,
    /// Where a thermostat holds its temperature: at its particles or at its face.
    pub held_at: HeldAt,
    /// Conducting, or an insulating mirror.
    pub thermal: SolidThermal,
}

/// `solid_block.shape`: a box on its own lattice, or a curved solid (Fig. 6) whose particles are
/// the air lattice points it covers, so that air and solid share one lattice and the curved face
/// is as smooth as the spacing allows, with no gap and no overlap.
#[derive(Clone, Debug, PartialEq)]
pub enum SolidShape {
    /// The box `min..max`.
    Box,
    /// A solid cylinder (3D): its axis through `center` along the unit `axis`, `length` long.
    Cylinder {
        /// Midpoint of the axis, m.
        center: Vec<f64>,
        /// Unit direction of the axis.
        axis: Vec<f64>,
        /// m.
        radius: f64,
        /// m.
        length: f64,
    },
    /// A ball (a disc in 2D).
    Sphere {
        /// m.
        center: Vec<f64>,
        /// m.
        radius: f64,
    },
}

impl SolidShape {
    /// Whether the lattice point `x` is the solid's: inside or on its face (a point on the face,
    /// to a billionth of `spacing`, is solid, so the partition of the lattice is exact).
    pub fn contains(&self, x: &[f64], spacing: f64) -> bool {
        let tol = 1e-9 * spacing;
        match self {
            SolidShape::Box => true,
            SolidShape::Sphere { center, radius } => {
                let r2: f64 = x.iter().zip(center).map(|(a, c)| (a - c) * (a - c)).sum();
                r2.sqrt() <= radius + tol
            }
            SolidShape::Cylinder {
                center,
                axis,
                radius,
                length,
            } => {
                let d: Vec<f64> = x.iter().zip(center).map(|(a, c)| a - c).collect();
                let along: f64 = d.iter().zip(axis).map(|(a, b)| a * b).sum();
                let r2 = d.iter().map(|a| a * a).sum::<f64>() - along * along;
                along.abs() <= 0.5 * length + tol && r2.max(0.0).sqrt() <= radius + tol
            }
        }
    }

    /// Whether the block is carved from the air lattice (a cylinder or a sphere).
    pub fn is_curved(&self) -> bool {
        !matches!(self, SolidShape::Box)
    }
}

/// `solid_block.held_at`: where a fixed-temperature solid holds its temperature.
#[derive(serde::Deserialize, serde::Serialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum HeldAt {
    /// Every particle at the temperature (the condition sits about a spacing inside the solid).
    Particles,
    /// At the face the block shares with an air block (`physics::heat::face`).
    Face,
}

/// `solid_block.thermal`: how a solid takes part in the heat pass.
#[derive(serde::Deserialize, serde::Serialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum SolidThermal {
    /// It conducts (or, with `fixed_temperature`, holds its temperature).
    Conducting,
    /// No heat crosses its face: its particles mirror the air's temperature (`physics::heat::face`).
    Insulating,
}

/// `fluid.body_force`: how gravity enters the momentum equation.
#[derive(serde::Deserialize, serde::Serialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum BodyForceKind {
    /// Gravity in full, Eq. 1's `ρ0(T)` in the equation of state (the paper's form).
    FullGravity,
    /// The hydrostatic part removed: `g (ρ0(T)/ρ_ref − 1)`, one rest density `ρ_ref`.
    Boussinesq,
}

/// `fluid.pressure_solver`: how the air's pressure is found.
#[derive(serde::Deserialize, serde::Serialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum PressureSolverKind {
    /// Weakly compressible: the Tait equation of state at the numerical sound speed.
    Wcsph,
    /// Implicit incompressible SPH (Ihmsen et al. 2014): the pressures that hold the density at
    /// rest, solved each step ([`crate::physics::iisph`]).
    Iisph,
}

/// `fluid.negative_pressure`: whether the equation of state may give tension.
#[derive(serde::Deserialize, serde::Serialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum NegativePressure {
    /// Air filling a closed box: pressure below the rest density is negative.
    Allow,
    /// A free surface: pressure clamped at 0.
    Clamp,
}

/// `humidity.condensation_rate`: how much vapour a cold face takes up.
#[derive(serde::Deserialize, serde::Serialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum CondensationRate {
    /// The paper's: every air particle within reach of a solid below its dew point gives up, at
    /// once, its excess over saturation at the coldest solid neighbour's temperature.
    Excess,
    /// The vapour that diffuses into a saturating face (`physics::condensation_flux`).
    DiffusionLimited,
}

/// `fluid.walls`: the tangential condition walls put on the air.
#[derive(serde::Deserialize, serde::Serialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum WallCondition {
    /// The viscous term holds the air at the wall (zero velocity at the face).
    NoSlip,
    /// No viscous term with the wall.
    FreeSlip,
}

/// `fluid.on_compressibility_violation`: what a run does when the Mach number or the density
/// variation passes its threshold.
#[derive(serde::Deserialize, serde::Serialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum OnViolation {
    /// Stop, naming the step, the particle and the quantity.
    Stop,
    /// Log a warning (once per quantity) and go on.
    Warn,
}

/// Flow parameters; absent in pure-diffusion scenes, whose particles never move.
#[derive(Clone, Debug, PartialEq)]
pub struct Fluid {
    /// Numerical sound speed `c` of the Tait equation of state, m/s.
    pub sound_speed: f64,
    /// Tait exponent `γ` (dimensionless, 7 when the file gives none).
    pub tait_exponent: f64,
    /// Kinematic viscosity `ν` of the laminar (Morris) term, m²/s.
    pub kinematic_viscosity: f64,
    /// Monaghan's `α` (dimensionless).
    pub artificial_viscosity: f64,
    /// Gravitational acceleration, m/s².
    pub gravity: Vec<f64>,
    /// Gravity in full or in the Boussinesq form.
    pub body_force: BodyForceKind,
    /// `T_ref` of the Boussinesq form, °C (the mean initial air temperature when the file gives
    /// none; unused in the full-gravity form).
    pub reference_temperature_c: f64,
    /// Whether the equation of state may give tension.
    pub negative_pressure: NegativePressure,
    /// Background pressure `p_bg` added to the equation of state, Pa (0 when the file gives
    /// none: it keeps air in compression but stiffens a disordered flow, `docs/flow.md`).
    pub background_pressure: f64,
    /// No-slip or free-slip walls.
    pub walls: WallCondition,
    /// Largest Mach number `|v|/c` a run accepts (0.3 when the file gives none).
    pub max_mach_number: f64,
    /// Largest `|ρ/ρ_rest − 1|` of an air particle a run accepts (0.05 when the file gives none).
    pub max_density_variation: f64,
    /// Stop or warn when a threshold is passed.
    pub on_compressibility_violation: OnViolation,
    /// Why the scene may break the sound-speed rule (`None`: it must keep it).
    pub waive_sound_speed_rule: Option<String>,
    /// The particle-shifting coefficient `A` (0: none), `physics::shifting`.
    pub particle_shifting: f64,
    /// Weakly compressible or implicit incompressible.
    pub pressure_solver: PressureSolverKind,
    /// IISPH: the mean density error a solve stops at per CFL time of the flow (a fraction; 1e-3
    /// when the file gives none), `physics::iisph::step_tolerance`.
    pub density_tolerance: f64,
    /// IISPH: the iteration limit of a solve (100 when the file gives none).
    pub max_pressure_iterations: usize,
    /// IISPH: over what time a solve takes the density error back to rest (per step when the
    /// file gives none), `physics::iisph::DensityCorrection`.
    pub density_correction: crate::physics::iisph::DensityCorrection,
    /// IISPH, corrected per flow step: the flow's steps the correction is spread over (1 when the
    /// file gives none).
    pub density_correction_flow_steps: f64,
    /// IISPH: the density a solve holds to its target (the linear prediction when the file gives
    /// none), `physics::iisph::DensityPrediction`.
    pub density_prediction: crate::physics::iisph::DensityPrediction,
    /// IISPH: the largest predicted density error of one air particle a solve may stop at (none:
    /// only the mean is tested), `physics::iisph::IisphParams::max_particle_error`.
    pub max_particle_density_error: Option<f64>,
}

/// Eq. 11: the simulated (high-participation) box and the ambient standing in for the rest.
#[derive(Clone, Debug, PartialEq)]
pub struct Ambient {
    /// `T_env(t)` and the conductivity `k̄` of the boundary.
    pub model: AmbientModel,
    /// Lower corner of the simulated box, m.
    pub high_min: Vec<f64>,
    /// Upper corner of the simulated box, m.
    pub high_max: Vec<f64>,
}

/// Humidity transport and the phase transition.
#[derive(Clone, Debug, PartialEq)]
pub struct Humidity {
    /// Which operator transports vapour (Eq. 12 with one of five kernels, or Brookshaw).
    pub scheme: HumidityScheme,
    /// Vapour diffusivity `D`, m²/s.
    pub diffusivity: f64,
    /// Whether vapour condenses on cold surfaces.
    pub condensation: bool,
    /// How fast it condenses.
    pub condensation_rate: CondensationRate,
}

/// A validated scene. Lengths in m, times in s, temperatures in °C.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// Name in outputs and summaries (`unnamed` when the file gives none).
    pub name: String,
    /// Spatial dimension, 1 to 3.
    pub dimension: usize,
    /// Smoothing kernel of the passes (the cubic spline when the file gives none); an Eq. 12
    /// humidity scheme takes its `∇²W` from its own kernel.
    pub kernel: KernelKind,
    /// Lower corner of the simulation box, m.
    pub domain_min: Vec<f64>,
    /// Upper corner of the simulation box, m.
    pub domain_max: Vec<f64>,
    /// Per axis, whether it is periodic.
    pub periodic: Vec<bool>,
    /// Lattice spacing `Δx` of the initial particles, m.
    pub spacing: f64,
    /// Smoothing length `h`, m (support `2h`; between 0.5 and 4 times `Δx`).
    pub smoothing_length: f64,
    /// Number of steps to run.
    pub steps: usize,
    /// Steps between output frames.
    pub output_every: usize,
    /// Upper bound on the adaptive time step, s.
    pub max_time_step: f64,
    /// Steps between reorders of the particles by grid cell (0 never reorders; 25 by default).
    pub reorder_every: usize,
    /// The most sub-steps a step's conduction and vapour diffusion may be split into, so that
    /// the step is bound by the flow rather than by their explicit limit (1: not split;
    /// [`crate::pipeline::timestep`]).
    pub max_diffusion_substeps: usize,
    /// Rest density `ρ0` of the air at 0 °C, kg/m³.
    pub air_density: f64,
    /// Thermal conductivity of the air, W/(m K).
    pub air_conductivity: f64,
    /// Specific heat capacity of the air, J/(kg K).
    pub air_heat_capacity: f64,
    /// Flow parameters; `None` keeps every particle in place.
    pub fluid: Option<Fluid>,
    /// Eq. 1–2 constants (zero coefficients, so neither acts, without a `[convection]` table).
    pub convection: ConvectionModel,
    /// Air–air conduction operator; `None` runs no heat pass.
    pub heat: Option<HeatScheme>,
    /// Eq. 11's ambient substitution, which needs `heat`.
    pub ambient: Option<Ambient>,
    /// Vapour transport and condensation; `None` runs neither.
    pub humidity: Option<Humidity>,
    /// The surface condensation lands on (Section 6), in 3D scenes.
    pub surface: Option<crate::surface::SurfaceParams>,
    /// Index into `solid_blocks` of the block the surface lies on (`surface.solid_block`, or the
    /// block nearest the surface's centre); condensation on other solids stays off its height map.
    /// `None` without a surface or without solid blocks.
    pub surface_block: Option<usize>,
    /// The air blocks, in file order (their particles come first).
    pub air_blocks: Vec<AirBlock>,
    /// The solid blocks, in file order (their particles follow the air's).
    pub solid_blocks: Vec<SolidBlock>,
    /// FNV-1a (64-bit) of the scene's text: which scene a run's outputs came from (`run.json`).
    pub source_hash: u64,
    /// The scene's text, kept so that a checkpoint carries the scene it continues.
    pub source: String,
    /// How frames are written (`[output]`).
    pub output: crate::io::vtk::FrameFormat,
    /// How the surface's frames are rendered (`[render]`).
    pub render: crate::surface::render::RenderParams,
}

/// The 64-bit FNV-1a hash: short, stable across platforms and versions, enough to tell scenes
/// apart (not a defence against anyone).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

impl Scene {
    /// Reads and validates a scene file.
    pub fn from_path(path: &Path) -> Result<Scene, SceneError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| SceneError::Io {
            file: file.clone(),
            message: e.to_string(),
        })?;
        Scene::from_str(&text, &file)
    }

    /// The embedded default scene.
    pub fn default_scene() -> Scene {
        Scene::from_str(DEFAULT_SCENE, DEFAULT_SCENE_NAME)
            .expect("the embedded default scene is valid")
    }

    /// Parses and validates scene text; `file` names it in errors.
    pub fn from_str(text: &str, file: &str) -> Result<Scene, SceneError> {
        let raw: File = toml::from_str(text).map_err(|e| {
            let offset = e.span().map_or(0, |s| s.start);
            SceneError::Parse {
                file: file.to_string(),
                line: line_of(text, offset),
                key: key_on_line(text, offset),
                message: e.message().replace('\n', " ").trim().to_string(),
            }
        })?;
        let mut scene = Scene::validate(raw, file)?;
        scene.source_hash = fnv1a(text.as_bytes());
        scene.source = text.to_string();
        Ok(scene)
    }

    /// [`Scene::source_hash`] as the 16 hex digits `run.json` records.
    pub fn hash_hex(&self) -> String {
        format!("{:016x}", self.source_hash)
    }
}
