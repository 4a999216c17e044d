//! Scene files: the TOML schema, its validation, and the particles a scene builds.
//!
//! Every key carries its unit (`spacing_m`, `temperature_c`, ...). Unknown keys are rejected, and every
//! value is checked against its allowed range; a [`SceneError`] names the file, the key, the value and
//! the range in one line. See `scenes/` for examples; `tests/scenes/bad/` holds one fixture per error.

use std::fmt;
use std::path::Path;

use serde::Deserialize;

use crate::domain::Domain;
use crate::kernel::KernelKind;
use crate::particles::{Kind, Particles, Vector};
use crate::physics::convection::ConvectionModel;
use crate::physics::heat::HeatScheme;
use crate::physics::heat::ambient::{AmbientLayer, AmbientModel};
use crate::physics::humidity::HumidityScheme;

/// The default scene: warm humid air in front of a cold vertical mirror, embedded in the binary.
pub const DEFAULT_SCENE: &str = include_str!("../scenes/mirror.toml");
/// The name the default scene is reported under.
pub const DEFAULT_SCENE_NAME: &str = "<default scene: scenes/mirror.toml>";

/// Highest temperature any scene may state, °C (Magnus' fit and the air properties stop being
/// meaningful well before; this only guards against typos such as 2500).
pub const MAX_SCENE_TEMPERATURE_C: f64 = 200.0;
/// Absolute zero, °C.
pub const ABSOLUTE_ZERO_C: f64 = -273.15;
/// Largest initial speed a scene may give, m/s (weakly compressible SPH needs `|v| ≪ c`; this only
/// guards against typos).
pub const MAX_SPEED_M_PER_S: f64 = 1000.0;
/// Largest particle count a scene may build (memory guard).
pub const MAX_PARTICLES: usize = 20_000_000;

/// A scene file that cannot be used, with the file and the key that say why.
#[derive(Clone, Debug, PartialEq)]
pub enum SceneError {
    /// The file could not be read.
    Io { file: String, message: String },
    /// TOML syntax, a wrong type, an unknown or a missing key.
    Parse {
        file: String,
        line: usize,
        key: Option<String>,
        message: String,
    },
    /// A value outside its allowed range.
    Invalid {
        file: String,
        key: String,
        value: String,
        allowed: String,
    },
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SceneError::Io { file, message } => write!(f, "{file}: cannot read scene: {message}"),
            SceneError::Parse {
                file,
                line,
                key: Some(key),
                message,
            } => {
                write!(f, "{file}:{line}: key `{key}`: {message}")
            }
            SceneError::Parse {
                file,
                line,
                key: None,
                message,
            } => write!(f, "{file}:{line}: {message}"),
            SceneError::Invalid {
                file,
                key,
                value,
                allowed,
            } => {
                write!(f, "{file}: key `{key}` = {value}: allowed {allowed}")
            }
        }
    }
}

impl std::error::Error for SceneError {}

// ---------------------------------------------------------------------------------------------
// The file as written (serde). Field names are the TOML keys.

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
struct File {
    version: i64,
    name: Option<String>,
    dimension: i64,
    kernel: Option<KernelKind>,
    domain: DomainFile,
    particles: ParticlesFile,
    time: TimeFile,
    air: AirFile,
    fluid: Option<FluidFile>,
    convection: Option<ConvectionFile>,
    heat: Option<HeatFile>,
    ambient: Option<AmbientFile>,
    humidity: Option<HumidityFile>,
    surface: Option<SurfaceTableFile>,
    #[serde(default)]
    air_block: Vec<AirBlockFile>,
    #[serde(default)]
    solid_block: Vec<SolidBlockFile>,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
struct DomainFile {
    min_m: Vec<f64>,
    max_m: Vec<f64>,
    periodic: Option<Vec<bool>>,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
struct ParticlesFile {
    spacing_m: f64,
    smoothing_length_m: f64,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
struct TimeFile {
    steps: i64,
    output_every_steps: i64,
    max_time_step_s: f64,
    reorder_every_steps: Option<i64>,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
struct AirFile {
    density_kg_per_m3: f64,
    thermal_conductivity_w_per_m_k: f64,
    heat_capacity_j_per_kg_k: f64,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
struct FluidFile {
    sound_speed_m_per_s: f64,
    tait_exponent: Option<f64>,
    kinematic_viscosity_m2_per_s: f64,
    artificial_viscosity: Option<f64>,
    gravity_m_per_s2: Vec<f64>,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
struct ConvectionFile {
    density_coefficient_per_c: f64,
    buoyancy_coefficient_m_c_per_s2: f64,
    max_temperature_c: f64,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
struct HeatFile {
    scheme: HeatScheme,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
struct SurfaceTableFile {
    geometry: crate::surface::geometry::SurfaceFile,
    resolution_u: i64,
    resolution_v: i64,
    film_threshold_m: f64,
    spread_radius_m: f64,
    cluster_radius_m: f64,
    resistance_pressure_pa: f64,
    mu_min: Option<f64>,
    mu_max: Option<f64>,
    residual_max_interval_s: f64,
    residual_fraction: f64,
    hemispheres: Option<f64>,
    seed: Option<i64>,
    /// `resistance` (the paper's Eq. 13) or `affinity` (Chen, Chen & Wong 2013).
    model: Option<String>,
    static_mass_kg: Option<f64>,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
struct HumidityFile {
    scheme: String,
    diffusivity_m2_per_s: f64,
    condensation: Option<bool>,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
struct AmbientFile {
    temperature_c: f64,
    amplitude_c: Option<f64>,
    period_s: Option<f64>,
    conductivity_w_per_m_k: f64,
    high_region_min_m: Vec<f64>,
    high_region_max_m: Vec<f64>,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
struct AirBlockFile {
    min_m: Vec<f64>,
    max_m: Vec<f64>,
    temperature_c: f64,
    relative_humidity_percent: f64,
    velocity_m_per_s: Option<Vec<f64>>,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
struct SolidBlockFile {
    name: Option<String>,
    min_m: Vec<f64>,
    max_m: Vec<f64>,
    temperature_c: f64,
    density_kg_per_m3: f64,
    thermal_conductivity_w_per_m_k: f64,
    heat_capacity_j_per_kg_k: f64,
    fixed_temperature: Option<bool>,
}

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

/// Byte offset to 1-based line number.
fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// The key written on the line of `offset`, if the line reads `key = value`.
fn key_on_line(text: &str, offset: usize) -> Option<String> {
    let start = text[..offset.min(text.len())]
        .rfind('\n')
        .map_or(0, |p| p + 1);
    let line = text[start..].lines().next()?;
    let (key, _) = line.split_once('=')?;
    let key = key.trim();
    (!key.is_empty() && !key.starts_with('[') && !key.starts_with('#')).then(|| key.to_string())
}

struct Checker<'a> {
    file: &'a str,
}

impl Checker<'_> {
    fn invalid(
        &self,
        key: &str,
        value: impl fmt::Display,
        allowed: impl fmt::Display,
    ) -> SceneError {
        SceneError::Invalid {
            file: self.file.to_string(),
            key: key.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }
    }

    /// `lo < v < hi` (open) or `lo <= v <= hi` per flags; always finite.
    fn range(
        &self,
        key: &str,
        v: f64,
        lo: f64,
        lo_open: bool,
        hi: f64,
        hi_open: bool,
    ) -> Result<f64, SceneError> {
        let ok_lo = if lo_open { v > lo } else { v >= lo };
        let ok_hi = if hi_open { v < hi } else { v <= hi };
        if v.is_finite() && ok_lo && ok_hi {
            Ok(v)
        } else {
            let l = if lo_open { "(" } else { "[" };
            let r = if hi_open { ")" } else { "]" };
            let show = |x: f64| {
                if x >= f64::MAX {
                    "∞".to_string()
                } else {
                    x.to_string()
                }
            };
            Err(self.invalid(key, v, format!("{l}{}, {}{r}", show(lo), show(hi))))
        }
    }

    fn positive(&self, key: &str, v: f64) -> Result<f64, SceneError> {
        self.range(key, v, 0.0, true, f64::MAX, true)
    }

    fn count(&self, key: &str, v: i64, lo: i64, hi: i64) -> Result<usize, SceneError> {
        if v < lo || v > hi {
            Err(self.invalid(key, v, format!("integers in [{lo}, {hi}]")))
        } else {
            Ok(v as usize)
        }
    }

    fn vector(&self, key: &str, v: &[f64], dim: usize) -> Result<Vec<f64>, SceneError> {
        if v.len() != dim {
            return Err(self.invalid(
                key,
                format!("{v:?}"),
                format!("a list of {dim} numbers (the scene's dimension)"),
            ));
        }
        if let Some(x) = v.iter().find(|x| !x.is_finite()) {
            return Err(self.invalid(key, x, "finite numbers"));
        }
        Ok(v.to_vec())
    }

    fn boxed(
        &self,
        prefix: &str,
        min: &[f64],
        max: &[f64],
        dim: usize,
    ) -> Result<(Vec<f64>, Vec<f64>), SceneError> {
        let lo = self.vector(&format!("{prefix}.min_m"), min, dim)?;
        let hi = self.vector(&format!("{prefix}.max_m"), max, dim)?;
        for k in 0..dim {
            if hi[k] <= lo[k] {
                return Err(self.invalid(
                    &format!("{prefix}.max_m"),
                    format!("{hi:?}"),
                    format!("every component greater than min_m = {lo:?}"),
                ));
            }
        }
        Ok((lo, hi))
    }

    fn temperature(&self, key: &str, t: f64, conv: &ConvectionModel) -> Result<f64, SceneError> {
        self.range(
            key,
            t,
            ABSOLUTE_ZERO_C,
            true,
            MAX_SCENE_TEMPERATURE_C,
            false,
        )?;
        match conv.check(t) {
            Ok(()) => Ok(t),
            Err(crate::physics::convection::Singularity::RestDensity { limit }) => Err(self.invalid(
                key,
                t,
                format!("above {limit} °C, the singularity of Eq. 1 (-1/convection.density_coefficient_per_c)"),
            )),
            Err(crate::physics::convection::Singularity::Buoyancy { limit }) => Err(self.invalid(
                key,
                t,
                format!("below {limit} °C, the singularity of Eq. 2 (convection.max_temperature_c)"),
            )),
        }
    }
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

    fn validate(raw: File, file: &str) -> Result<Scene, SceneError> {
        let c = Checker { file };
        if raw.version != 1 {
            return Err(c.invalid("version", raw.version, "1 (the only scene format so far)"));
        }
        let dim = c.count("dimension", raw.dimension, 1, 3)?;
        let (domain_min, domain_max) =
            c.boxed("domain", &raw.domain.min_m, &raw.domain.max_m, dim)?;
        let periodic = match &raw.domain.periodic {
            Some(p) if p.len() != dim => {
                return Err(c.invalid(
                    "domain.periodic",
                    format!("{p:?}"),
                    format!("a list of {dim} booleans"),
                ));
            }
            Some(p) => p.clone(),
            None => vec![false; dim],
        };
        let spacing = c.positive("particles.spacing_m", raw.particles.spacing_m)?;
        let smoothing_length = c.positive(
            "particles.smoothing_length_m",
            raw.particles.smoothing_length_m,
        )?;
        let ratio = smoothing_length / spacing;
        if !(0.5..=4.0).contains(&ratio) {
            return Err(c.invalid(
                "particles.smoothing_length_m",
                smoothing_length,
                format!(
                    "between 0.5 and 4 times particles.spacing_m = {spacing} (ratio {ratio:.3})"
                ),
            ));
        }
        for k in 0..dim {
            let l = domain_max[k] - domain_min[k];
            if periodic[k] && l < 4.0 * smoothing_length {
                return Err(c.invalid(
                    "domain.max_m",
                    format!("{domain_max:?}"),
                    format!(
                        "periodic axis {k} at least twice the support 2h = {} long (it is {l})",
                        2.0 * smoothing_length
                    ),
                ));
            }
        }
        let steps = c.count("time.steps", raw.time.steps, 1, 1_000_000_000)?;
        let output_every = c.count(
            "time.output_every_steps",
            raw.time.output_every_steps,
            1,
            1_000_000_000,
        )?;
        let max_time_step = c.positive("time.max_time_step_s", raw.time.max_time_step_s)?;
        let reorder_every = c.count(
            "time.reorder_every_steps",
            raw.time.reorder_every_steps.unwrap_or(25),
            0,
            1_000_000_000,
        )?;
        let air_density = c.positive("air.density_kg_per_m3", raw.air.density_kg_per_m3)?;
        let air_conductivity = c.positive(
            "air.thermal_conductivity_w_per_m_k",
            raw.air.thermal_conductivity_w_per_m_k,
        )?;
        let air_heat_capacity = c.positive(
            "air.heat_capacity_j_per_kg_k",
            raw.air.heat_capacity_j_per_kg_k,
        )?;
        let fluid = match &raw.fluid {
            None => None,
            Some(f) => Some(Fluid {
                sound_speed: c.positive("fluid.sound_speed_m_per_s", f.sound_speed_m_per_s)?,
                tait_exponent: c.range(
                    "fluid.tait_exponent",
                    f.tait_exponent.unwrap_or(7.0),
                    1.0,
                    false,
                    10.0,
                    false,
                )?,
                kinematic_viscosity: c.range(
                    "fluid.kinematic_viscosity_m2_per_s",
                    f.kinematic_viscosity_m2_per_s,
                    0.0,
                    false,
                    1e3,
                    false,
                )?,
                artificial_viscosity: c.range(
                    "fluid.artificial_viscosity",
                    f.artificial_viscosity.unwrap_or(0.0),
                    0.0,
                    false,
                    2.0,
                    false,
                )?,
                gravity: c.vector("fluid.gravity_m_per_s2", &f.gravity_m_per_s2, dim)?,
            }),
        };
        let convection = match &raw.convection {
            None => ConvectionModel {
                rest_density: air_density,
                density_coefficient: 0.0,
                buoyancy_coefficient: 0.0,
                max_temperature: f64::INFINITY,
            },
            Some(cv) => {
                if fluid.is_none() {
                    return Err(c.invalid(
                        "convection",
                        "a [convection] table",
                        "only together with a [fluid] table (convection moves particles)",
                    ));
                }
                ConvectionModel {
                    rest_density: air_density,
                    density_coefficient: c.range(
                        "convection.density_coefficient_per_c",
                        cv.density_coefficient_per_c,
                        0.0,
                        false,
                        0.1,
                        false,
                    )?,
                    buoyancy_coefficient: c.range(
                        "convection.buoyancy_coefficient_m_c_per_s2",
                        cv.buoyancy_coefficient_m_c_per_s2,
                        -1e4,
                        false,
                        1e4,
                        false,
                    )?,
                    max_temperature: c.range(
                        "convection.max_temperature_c",
                        cv.max_temperature_c,
                        ABSOLUTE_ZERO_C,
                        true,
                        1e4,
                        false,
                    )?,
                }
            }
        };
        let heat = raw.heat.as_ref().map(|h| h.scheme);
        let ambient = match &raw.ambient {
            None => None,
            Some(a) => {
                if heat.is_none() {
                    return Err(c.invalid(
                        "ambient",
                        "an [ambient] table",
                        "only together with a [heat] table (Eq. 11 is a heat term)",
                    ));
                }
                let (high_min, high_max) = c.boxed(
                    "ambient.high_region",
                    &a.high_region_min_m,
                    &a.high_region_max_m,
                    dim,
                )?;
                let amplitude = c.range(
                    "ambient.amplitude_c",
                    a.amplitude_c.unwrap_or(0.0),
                    0.0,
                    false,
                    50.0,
                    false,
                )?;
                let temperature =
                    c.temperature("ambient.temperature_c", a.temperature_c, &convection)?;
                c.temperature("ambient.temperature_c", temperature - amplitude, &convection)
                    .and_then(|_| c.temperature("ambient.temperature_c", temperature + amplitude, &convection))
                    .map_err(|_| c.invalid("ambient.amplitude_c", amplitude, format!("an amplitude that keeps ambient.temperature_c = {temperature} ± amplitude inside the valid temperature range")))?;
                Some(Ambient {
                    model: AmbientModel {
                        temperature,
                        amplitude,
                        period_s: c.positive("ambient.period_s", a.period_s.unwrap_or(1.0))?,
                        conductivity: c.range(
                            "ambient.conductivity_w_per_m_k",
                            a.conductivity_w_per_m_k,
                            0.0,
                            true,
                            1e4,
                            false,
                        )?,
                    },
                    high_min,
                    high_max,
                })
            }
        };
        let humidity = match &raw.humidity {
            None => None,
            Some(h) => Some(Humidity {
                scheme: HumidityScheme::from_name(&h.scheme).ok_or_else(|| {
                    c.invalid("humidity.scheme", format!("\"{}\"", h.scheme), "one of \"brookshaw\", \"eq12_cubic\", \"eq12_wendland_c2\", \"eq12_muller_viscosity\", \"eq12_muller_poly6\", \"eq12_muller_spiky\"")
                })?,
                diffusivity: c.range("humidity.diffusivity_m2_per_s", h.diffusivity_m2_per_s, 0.0, false, 1e3, false)?,
                condensation: h.condensation.unwrap_or(true),
            }),
        };
        let surface = match &raw.surface {
            None => None,
            Some(sf) => Some(Scene::validate_surface(&c, sf, dim, fluid.as_ref())?),
        };
        if raw.air_block.is_empty() {
            return Err(c.invalid("air_block", "none", "at least one [[air_block]]"));
        }
        let mut air_blocks = Vec::new();
        for (n, b) in raw.air_block.iter().enumerate() {
            let p = format!("air_block[{n}]");
            let (min, max) = c.boxed(&p, &b.min_m, &b.max_m, dim)?;
            for k in 0..dim {
                if min[k] < domain_min[k] || max[k] > domain_max[k] {
                    return Err(c.invalid(
                        &format!("{p}.min_m/max_m"),
                        format!("{min:?}..{max:?}"),
                        format!("inside the domain {domain_min:?}..{domain_max:?}"),
                    ));
                }
            }
            let temperature_c =
                c.temperature(&format!("{p}.temperature_c"), b.temperature_c, &convection)?;
            // Policy: RH = 0 means dry air and is allowed only without a [humidity] table (whose
            // dew point needs ln(RH/100)); supersaturated air (> 100 %) is rejected.
            let rh_open = raw.humidity.is_some();
            let relative_humidity_percent = c.range(
                &format!("{p}.relative_humidity_percent"),
                b.relative_humidity_percent,
                0.0,
                rh_open,
                100.0,
                false,
            )?;
            let velocity = match &b.velocity_m_per_s {
                Some(v) => {
                    let v = c.vector(&format!("{p}.velocity_m_per_s"), v, dim)?;
                    let speed = v.iter().map(|x| x * x).sum::<f64>().sqrt();
                    if speed > MAX_SPEED_M_PER_S {
                        return Err(c.invalid(
                            &format!("{p}.velocity_m_per_s"),
                            format!("{v:?}"),
                            format!("speeds up to {MAX_SPEED_M_PER_S} m/s"),
                        ));
                    }
                    v
                }
                None => vec![0.0; dim],
            };
            air_blocks.push(AirBlock {
                min,
                max,
                temperature_c,
                relative_humidity_percent,
                velocity,
            });
        }
        let mut solid_blocks = Vec::new();
        for (n, b) in raw.solid_block.iter().enumerate() {
            let p = format!("solid_block[{n}]");
            let (min, max) = c.boxed(&p, &b.min_m, &b.max_m, dim)?;
            solid_blocks.push(SolidBlock {
                name: b.name.clone().unwrap_or_else(|| format!("solid{n}")),
                min,
                max,
                temperature_c: c.temperature(
                    &format!("{p}.temperature_c"),
                    b.temperature_c,
                    &convection,
                )?,
                density: c.positive(&format!("{p}.density_kg_per_m3"), b.density_kg_per_m3)?,
                conductivity: c.range(
                    &format!("{p}.thermal_conductivity_w_per_m_k"),
                    b.thermal_conductivity_w_per_m_k,
                    0.0,
                    true,
                    1e4,
                    false,
                )?,
                heat_capacity: c.positive(
                    &format!("{p}.heat_capacity_j_per_kg_k"),
                    b.heat_capacity_j_per_kg_k,
                )?,
                fixed_temperature: b.fixed_temperature.unwrap_or(false),
            });
        }
        let scene = Scene {
            name: raw.name.clone().unwrap_or_else(|| "unnamed".to_string()),
            dimension: dim,
            kernel: raw.kernel.unwrap_or(KernelKind::CubicSpline),
            domain_min,
            domain_max,
            periodic,
            spacing,
            smoothing_length,
            steps,
            output_every,
            max_time_step,
            reorder_every,
            air_density,
            air_conductivity,
            air_heat_capacity,
            fluid,
            convection,
            heat,
            ambient,
            humidity,
            surface,
            air_blocks,
            solid_blocks,
        };
        if !scene.kernel.finite_at_origin(dim) {
            return Err(c.invalid(
                "kernel",
                scene.kernel.name(),
                "a kernel finite at r = 0 (the viscosity kernel serves Laplacians only)",
            ));
        }
        let counts = scene.particle_counts();
        let total = counts.0 + counts.1;
        if counts.0 == 0 {
            return Err(c.invalid(
                "air_block",
                "blocks that hold no particle at particles.spacing_m",
                "blocks at least one spacing wide",
            ));
        }
        if total > MAX_PARTICLES {
            return Err(c.invalid("particles.spacing_m", spacing, format!("a spacing that builds at most {MAX_PARTICLES} particles (this one builds {total})")));
        }
        Ok(scene)
    }

    fn validate_surface(
        c: &Checker,
        sf: &SurfaceTableFile,
        dim: usize,
        fluid: Option<&Fluid>,
    ) -> Result<crate::surface::SurfaceParams, SceneError> {
        use crate::surface::geometry::{Surface, SurfaceFile};
        use nalgebra::Vector3;
        if dim != 3 {
            return Err(c.invalid(
                "surface",
                format!("a surface in a {dim}D scene"),
                "surfaces only in 3D scenes",
            ));
        }
        let unit = |key: &str, v: [f64; 3]| -> Result<Vector3<f64>, SceneError> {
            let x = Vector3::from(v);
            if !x.iter().all(|a| a.is_finite()) || x.norm() < 1e-12 {
                return Err(c.invalid(key, format!("{v:?}"), "a non-zero finite vector"));
            }
            Ok(x.normalize())
        };
        let point = |key: &str, v: [f64; 3]| -> Result<Vector3<f64>, SceneError> {
            if v.iter().all(|a| a.is_finite()) {
                Ok(Vector3::from(v))
            } else {
                Err(c.invalid(key, format!("{v:?}"), "finite numbers"))
            }
        };
        let surface = match sf.geometry {
            SurfaceFile::Plane {
                origin_m,
                u_axis,
                v_axis,
                width_m,
                height_m,
            } => {
                let (t_u, v0) = (
                    unit("surface.geometry.u_axis", u_axis)?,
                    unit("surface.geometry.v_axis", v_axis)?,
                );
                let t_v = v0 - t_u * t_u.dot(&v0);
                if t_v.norm() < 1e-6 {
                    return Err(c.invalid(
                        "surface.geometry.v_axis",
                        format!("{v_axis:?}"),
                        "a direction not parallel to u_axis",
                    ));
                }
                Surface::Plane {
                    origin: point("surface.geometry.origin_m", origin_m)?,
                    t_u,
                    t_v: t_v.normalize(),
                    width: c.positive("surface.geometry.width_m", width_m)?,
                    height: c.positive("surface.geometry.height_m", height_m)?,
                }
            }
            SurfaceFile::Cylinder {
                base_m,
                axis,
                reference,
                radius_m,
                length_m,
            } => {
                let a = unit("surface.geometry.axis", axis)?;
                let r0 = unit("surface.geometry.reference", reference)?;
                let r = r0 - a * a.dot(&r0);
                if r.norm() < 1e-6 {
                    return Err(c.invalid(
                        "surface.geometry.reference",
                        format!("{reference:?}"),
                        "a direction not parallel to the axis",
                    ));
                }
                Surface::Cylinder {
                    base: point("surface.geometry.base_m", base_m)?,
                    axis: a,
                    reference: r.normalize(),
                    radius: c.positive("surface.geometry.radius_m", radius_m)?,
                    length: c.positive("surface.geometry.length_m", length_m)?,
                }
            }
            SurfaceFile::Sphere { center_m, radius_m } => Surface::Sphere {
                center: point("surface.geometry.center_m", center_m)?,
                radius: c.positive("surface.geometry.radius_m", radius_m)?,
            },
        };
        // Memory guard: each cell holds four 8-byte fields and an id; 2²⁴ cells (4096²) is ~600 MB.
        let nu = c.count("surface.resolution_u", sf.resolution_u, 1, 4096)?;
        let nv = c.count("surface.resolution_v", sf.resolution_v, 1, 4096)?;
        let mu_min = c.range(
            "surface.mu_min",
            sf.mu_min.unwrap_or(0.0),
            0.0,
            false,
            1.0,
            false,
        )?;
        let mu_max = c.range(
            "surface.mu_max",
            sf.mu_max.unwrap_or(1.0),
            mu_min,
            false,
            1.0,
            false,
        )?;
        let gravity = fluid
            .map(|f| Vector3::new(f.gravity[0], f.gravity[1], f.gravity[2]))
            .unwrap_or(Vector3::new(0.0, 0.0, -9.81));
        let motion = match sf.model.as_deref().unwrap_or("resistance") {
            "resistance" => crate::surface::MotionModel::Resistance,
            "affinity" => crate::surface::MotionModel::Affinity {
                static_mass: c
                    .positive("surface.static_mass_kg", sf.static_mass_kg.unwrap_or(1e-6))?,
            },
            other => {
                return Err(c.invalid(
                    "surface.model",
                    format!("\"{other}\""),
                    "\"resistance\" (Eq. 13) or \"affinity\" (Chen, Chen & Wong 2013)",
                ));
            }
        };
        Ok(crate::surface::SurfaceParams {
            surface,
            motion,
            resolution: (nu, nv),
            film_threshold: c.positive("surface.film_threshold_m", sf.film_threshold_m)?,
            spread_radius: c.positive("surface.spread_radius_m", sf.spread_radius_m)?,
            cluster_radius: c.positive("surface.cluster_radius_m", sf.cluster_radius_m)?,
            resistance_pressure: c.range(
                "surface.resistance_pressure_pa",
                sf.resistance_pressure_pa,
                0.0,
                false,
                1e6,
                false,
            )?,
            mu_range: (mu_min, mu_max),
            residual_max_interval: c.positive(
                "surface.residual_max_interval_s",
                sf.residual_max_interval_s,
            )?,
            residual_fraction: c.range(
                "surface.residual_fraction",
                sf.residual_fraction,
                0.0,
                false,
                0.5,
                false,
            )?,
            hemispheres: c.range(
                "surface.hemispheres",
                sf.hemispheres.unwrap_or(1.0),
                1.0,
                false,
                100.0,
                false,
            )?,
            gravity,
            seed: sf.seed.unwrap_or(1) as u64,
        })
    }

    /// Lattice points `min + (k + ½) Δx` inside a box, per axis.
    fn lattice_axis(&self, lo: f64, hi: f64) -> usize {
        (((hi - lo) / self.spacing) + 1e-9).floor().max(0.0) as usize
    }

    fn block_count(&self, min: &[f64], max: &[f64]) -> usize {
        (0..self.dimension)
            .map(|k| self.lattice_axis(min[k], max[k]))
            .product()
    }

    /// Whether an air lattice point is simulated: inside the high region when Eq. 11 splits the scene.
    fn simulated(&self, x: &[f64]) -> bool {
        self.ambient.as_ref().is_none_or(|a| {
            (0..self.dimension).all(|k| x[k] >= a.high_min[k] && x[k] <= a.high_max[k])
        })
    }

    /// Air lattice points of a block, each as a coordinate list.
    fn block_points(&self, min: &[f64], max: &[f64]) -> Vec<Vec<f64>> {
        let n: Vec<usize> = (0..self.dimension)
            .map(|k| self.lattice_axis(min[k], max[k]))
            .collect();
        let total: usize = n.iter().product();
        (0..total)
            .map(|lin| {
                let mut rest = lin;
                (0..self.dimension)
                    .map(|k| {
                        let idx = rest % n[k];
                        rest /= n[k];
                        min[k] + (idx as f64 + 0.5) * self.spacing
                    })
                    .collect()
            })
            .collect()
    }

    /// (air, solid) particle counts the scene builds.
    pub fn particle_counts(&self) -> (usize, usize) {
        let air = self
            .air_blocks
            .iter()
            .map(|b| {
                if self.ambient.is_some() {
                    self.block_points(&b.min, &b.max)
                        .iter()
                        .filter(|x| self.simulated(x))
                        .count()
                } else {
                    self.block_count(&b.min, &b.max)
                }
            })
            .sum();
        let solid = self
            .solid_blocks
            .iter()
            .map(|b| self.block_count(&b.min, &b.max))
            .sum();
        (air, solid)
    }

    /// Whether any air holds vapour (else humidity transport and condensation have nothing to do).
    pub fn has_vapour(&self) -> bool {
        self.air_blocks
            .iter()
            .any(|b| b.relative_humidity_percent > 0.0)
    }

    /// Whether any two particles start at different temperatures (else conduction has nothing to do).
    pub fn has_temperature_differences(&self) -> bool {
        let mut temps = self
            .air_blocks
            .iter()
            .map(|b| b.temperature_c)
            .chain(self.solid_blocks.iter().map(|b| b.temperature_c));
        let first = temps.next().unwrap_or(0.0);
        let ambient_differs = self
            .ambient
            .as_ref()
            .is_some_and(|a| a.model.amplitude > 0.0 || a.model.temperature != first);
        ambient_differs || temps.any(|t| t != first)
    }

    pub fn domain<const D: usize>(&self) -> Domain<D> {
        assert_eq!(D, self.dimension, "scene dimension");
        let mut periodic = [false; D];
        periodic.copy_from_slice(&self.periodic);
        Domain::new(
            Vector::<D>::from_column_slice(&self.domain_min),
            Vector::<D>::from_column_slice(&self.domain_max),
            periodic,
        )
    }

    /// The initial particles: air blocks then solid blocks, each on a lattice of spacing `Δx`.
    /// Air mass is `ρ0(T) Δx^D` (Eq. 1 at the block temperature), so air starts at its rest density.
    /// Solid mass is `ρ_solid Δx^D`: a wall particle stands for its lattice volume `Δx^D`.
    pub fn build<const D: usize>(&self) -> Particles<D> {
        assert_eq!(D, self.dimension, "scene dimension");
        let vol = self.spacing.powi(D as i32);
        let mut p = Particles::<D>::default();
        for b in &self.air_blocks {
            let rho = self.convection.rest_density_at(b.temperature_c);
            let v = Vector::<D>::from_column_slice(&b.velocity);
            // Vapour from RH at the block temperature, as a specific humidity of the particle's mass.
            let vapour = crate::physics::phase::specific_humidity(
                b.temperature_c,
                b.relative_humidity_percent,
            ) * rho
                * vol;
            for x in self
                .block_points(&b.min, &b.max)
                .iter()
                .filter(|x| self.simulated(x))
            {
                let x = Vector::<D>::from_column_slice(x);
                p.push(
                    Kind::Air,
                    x,
                    v,
                    rho * vol,
                    rho,
                    b.temperature_c,
                    b.relative_humidity_percent,
                    self.air_heat_capacity,
                    self.air_conductivity,
                );
                *p.vapour.last_mut().unwrap() = vapour;
            }
        }
        for b in &self.solid_blocks {
            for x in self.block_points(&b.min, &b.max) {
                let x = Vector::<D>::from_column_slice(&x);
                p.push(
                    Kind::Solid,
                    x,
                    Vector::zeros(),
                    b.density * vol,
                    b.density,
                    b.temperature_c,
                    0.0,
                    b.heat_capacity,
                    b.conductivity,
                );
            }
        }
        p
    }

    /// Eq. 11's ideal low-region lattice: the air lattice points outside the high region within one
    /// support `2h` of it (`None` without an `[ambient]` table).
    pub fn ambient_layer<const D: usize>(&self) -> Option<(AmbientModel, AmbientLayer<D>)> {
        let a = self.ambient.as_ref()?;
        let s = 2.0 * self.smoothing_length;
        let near = |x: &[f64]| {
            (0..self.dimension).all(|k| x[k] > a.high_min[k] - s && x[k] < a.high_max[k] + s)
        };
        let points: Vec<Vector<D>> = self
            .air_blocks
            .iter()
            .flat_map(|b| self.block_points(&b.min, &b.max))
            .filter(|x| !self.simulated(x) && near(x))
            .map(|x| Vector::<D>::from_column_slice(&x))
            .collect();
        let layer = AmbientLayer::new(
            Vector::<D>::from_column_slice(&a.high_min),
            Vector::<D>::from_column_slice(&a.high_max),
            points,
            self.spacing.powi(D as i32),
            s,
        );
        Some((a.model, layer))
    }

    /// Whether solid particle block `k` holds its temperature fixed; indexed by particle.
    pub fn fixed_temperature_mask(&self) -> Vec<bool> {
        let (air, _) = self.particle_counts();
        let mut mask = vec![false; air];
        for b in &self.solid_blocks {
            mask.extend(std::iter::repeat_n(
                b.fixed_temperature,
                self.block_count(&b.min, &b.max),
            ));
        }
        mask
    }
}
