//! Scene files: the TOML schema, its validation, and the particles a scene builds.
//!
//! Every key carries its unit (`spacing_m`, `temperature_c`, ...). Unknown keys are rejected, and every
//! value is checked against its allowed range; a [`SceneError`] names the file, the key, the value and
//! the range in one line. See `scenes/` for examples; `tests/scenes/bad/` holds one fixture per error.

mod build;
mod check;
mod default;
mod error;
mod limits;
mod schema;
mod validate;

pub use default::{DEFAULT_SCENE, DEFAULT_SCENE_NAME};
pub use error::SceneError;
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
    pub min: Vec<f64>,
    pub max: Vec<f64>,
    pub temperature_c: f64,
    pub relative_humidity_percent: f64,
    pub velocity: Vec<f64>,
}

/// A box of solid particles (wall, mirror, window).
#[derive(Clone, Debug, PartialEq)]
pub struct SolidBlock {
    pub name: String,
    pub min: Vec<f64>,
    pub max: Vec<f64>,
    pub temperature_c: f64,
    pub density: f64,
    pub conductivity: f64,
    pub heat_capacity: f64,
    /// Held at its temperature (a thermostat) instead of conducting.
    pub fixed_temperature: bool,
}

/// Flow parameters; absent in pure-diffusion scenes, whose particles never move.
#[derive(Clone, Debug, PartialEq)]
pub struct Fluid {
    pub sound_speed: f64,
    pub tait_exponent: f64,
    pub kinematic_viscosity: f64,
    /// Monaghan's `α` (dimensionless).
    pub artificial_viscosity: f64,
    pub gravity: Vec<f64>,
}

/// Eq. 11: the simulated (high-participation) box and the ambient standing in for the rest.
#[derive(Clone, Debug, PartialEq)]
pub struct Ambient {
    pub model: AmbientModel,
    pub high_min: Vec<f64>,
    pub high_max: Vec<f64>,
}

/// Humidity transport and the phase transition.
#[derive(Clone, Debug, PartialEq)]
pub struct Humidity {
    pub scheme: HumidityScheme,
    /// Vapour diffusivity `D`, m²/s.
    pub diffusivity: f64,
    /// Whether vapour condenses on cold surfaces.
    pub condensation: bool,
}

/// A validated scene. Lengths in m, times in s, temperatures in °C.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    pub name: String,
    pub dimension: usize,
    pub kernel: KernelKind,
    pub domain_min: Vec<f64>,
    pub domain_max: Vec<f64>,
    pub periodic: Vec<bool>,
    pub spacing: f64,
    pub smoothing_length: f64,
    pub steps: usize,
    pub output_every: usize,
    pub max_time_step: f64,
    pub reorder_every: usize,
    pub air_density: f64,
    pub air_conductivity: f64,
    pub air_heat_capacity: f64,
    pub fluid: Option<Fluid>,
    pub convection: ConvectionModel,
    pub heat: Option<HeatScheme>,
    pub ambient: Option<Ambient>,
    pub humidity: Option<Humidity>,
    /// The surface condensation lands on (Section 6), in 3D scenes.
    pub surface: Option<crate::surface::SurfaceParams>,
    pub air_blocks: Vec<AirBlock>,
    pub solid_blocks: Vec<SolidBlock>,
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
        Scene::validate(raw, file)
    }
}
