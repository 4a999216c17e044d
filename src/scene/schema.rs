//! The scene file as written: serde types whose field names are the TOML keys, and the helpers
//! that turn a parse error's byte offset into a line and a key.

use serde::Deserialize;

use crate::kernel::KernelKind;
use crate::physics::heat::HeatScheme;

// ---------------------------------------------------------------------------------------------
// The file as written (serde). Field names are the TOML keys.

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub(super) struct File {
    pub(super) version: i64,
    pub(super) name: Option<String>,
    pub(super) dimension: i64,
    pub(super) kernel: Option<KernelKind>,
    pub(super) domain: DomainFile,
    pub(super) particles: ParticlesFile,
    pub(super) time: TimeFile,
    pub(super) air: AirFile,
    pub(super) fluid: Option<FluidFile>,
    pub(super) convection: Option<ConvectionFile>,
    pub(super) heat: Option<HeatFile>,
    pub(super) ambient: Option<AmbientFile>,
    pub(super) humidity: Option<HumidityFile>,
    pub(super) surface: Option<SurfaceTableFile>,
    pub(super) output: Option<OutputFile>,
    pub(super) render: Option<RenderFile>,
    #[serde(default)]
    pub(super) air_block: Vec<AirBlockFile>,
    #[serde(default)]
    pub(super) solid_block: Vec<SolidBlockFile>,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub(super) struct DomainFile {
    pub(super) min_m: Vec<f64>,
    pub(super) max_m: Vec<f64>,
    pub(super) periodic: Option<Vec<bool>>,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub(super) struct ParticlesFile {
    pub(super) spacing_m: f64,
    pub(super) smoothing_length_m: f64,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub(super) struct TimeFile {
    pub(super) steps: i64,
    pub(super) output_every_steps: i64,
    pub(super) max_time_step_s: f64,
    pub(super) reorder_every_steps: Option<i64>,
    pub(super) max_diffusion_substeps: Option<i64>,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub(super) struct AirFile {
    pub(super) density_kg_per_m3: f64,
    pub(super) thermal_conductivity_w_per_m_k: f64,
    pub(super) heat_capacity_j_per_kg_k: f64,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub(super) struct FluidFile {
    pub(super) sound_speed_m_per_s: f64,
    pub(super) tait_exponent: Option<f64>,
    pub(super) kinematic_viscosity_m2_per_s: f64,
    pub(super) artificial_viscosity: Option<f64>,
    pub(super) gravity_m_per_s2: Vec<f64>,
    pub(super) body_force: Option<super::BodyForceKind>,
    pub(super) reference_temperature_c: Option<f64>,
    pub(super) negative_pressure: Option<super::NegativePressure>,
    pub(super) background_pressure_pa: Option<f64>,
    pub(super) walls: Option<super::WallCondition>,
    pub(super) max_mach_number: Option<f64>,
    pub(super) max_density_variation: Option<f64>,
    pub(super) on_compressibility_violation: Option<super::OnViolation>,
    pub(super) waive_sound_speed_rule: Option<String>,
    pub(super) particle_shifting: Option<f64>,
    pub(super) pressure_solver: Option<super::PressureSolverKind>,
    pub(super) density_tolerance: Option<f64>,
    pub(super) max_pressure_iterations: Option<i64>,
    pub(super) density_correction: Option<crate::physics::iisph::DensityCorrection>,
    pub(super) density_correction_flow_steps: Option<f64>,
    pub(super) density_prediction: Option<crate::physics::iisph::DensityPrediction>,
    pub(super) max_particle_density_error: Option<f64>,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub(super) struct ConvectionFile {
    pub(super) density_coefficient_per_c: f64,
    pub(super) buoyancy_coefficient_m_c_per_s2: f64,
    pub(super) max_temperature_c: f64,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub(super) struct HeatFile {
    pub(super) scheme: HeatScheme,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub(super) struct SurfaceTableFile {
    pub(super) geometry: crate::surface::geometry::SurfaceFile,
    pub(super) resolution_u: i64,
    pub(super) resolution_v: i64,
    pub(super) film_threshold_m: f64,
    pub(super) vapour_film: Option<bool>,
    /// `footprint` (Algorithm 1) or `nearest_drop` (the breath-figure limit).
    pub(super) film_uptake: Option<String>,
    pub(super) spread_radius_m: f64,
    pub(super) cluster_radius_m: f64,
    pub(super) resistance_pressure_pa: f64,
    pub(super) mu_min: Option<f64>,
    pub(super) mu_max: Option<f64>,
    pub(super) residual_max_interval_s: f64,
    pub(super) residual_fraction: f64,
    pub(super) hemispheres: Option<f64>,
    pub(super) seed: Option<i64>,
    /// `resistance` (the paper's Eq. 13) or `affinity` (Chen, Chen & Wong 2013).
    pub(super) model: Option<String>,
    pub(super) static_mass_kg: Option<f64>,
    pub(super) advancing_angle_deg: Option<f64>,
    pub(super) receding_angle_deg: Option<f64>,
    pub(super) retention_factor: Option<f64>,
    pub(super) friction_coefficient: Option<f64>,
    /// The `[[solid_block]]` the surface lies on.
    pub(super) solid_block: Option<String>,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub(super) struct RenderFile {
    pub(super) long_side_px: Option<i64>,
    pub(super) supersampling: Option<i64>,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub(super) struct HumidityFile {
    pub(super) scheme: String,
    pub(super) diffusivity_m2_per_s: f64,
    pub(super) condensation: Option<bool>,
    pub(super) condensation_rate: Option<super::CondensationRate>,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub(super) struct AmbientFile {
    pub(super) temperature_c: f64,
    pub(super) amplitude_c: Option<f64>,
    pub(super) period_s: Option<f64>,
    pub(super) conductivity_w_per_m_k: f64,
    pub(super) relative_humidity_percent: Option<f64>,
    pub(super) high_region_min_m: Vec<f64>,
    pub(super) high_region_max_m: Vec<f64>,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub(super) struct AirBlockFile {
    pub(super) min_m: Vec<f64>,
    pub(super) max_m: Vec<f64>,
    pub(super) temperature_c: f64,
    pub(super) relative_humidity_percent: f64,
    pub(super) velocity_m_per_s: Option<Vec<f64>>,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub(super) struct SolidBlockFile {
    pub(super) name: Option<String>,
    /// `box` (the default), `cylinder` or `sphere`.
    pub(super) shape: Option<String>,
    pub(super) min_m: Option<Vec<f64>>,
    pub(super) max_m: Option<Vec<f64>>,
    pub(super) center_m: Option<Vec<f64>>,
    pub(super) radius_m: Option<f64>,
    pub(super) axis: Option<Vec<f64>>,
    pub(super) length_m: Option<f64>,
    pub(super) temperature_c: f64,
    pub(super) density_kg_per_m3: f64,
    pub(super) thermal_conductivity_w_per_m_k: f64,
    pub(super) heat_capacity_j_per_kg_k: f64,
    pub(super) fixed_temperature: Option<bool>,
    pub(super) held_at: Option<super::HeldAt>,
    pub(super) thermal: Option<super::SolidThermal>,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub(super) struct OutputFile {
    pub(super) format: Option<crate::io::vtk::Encoding>,
    pub(super) precision: Option<crate::io::vtk::Real>,
    pub(super) fields: Option<Vec<crate::io::vtk::Field>>,
}

/// Byte offset to 1-based line number.
pub(super) fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// The key written on the line of `offset`, if the line reads `key = value`.
pub(super) fn key_on_line(text: &str, offset: usize) -> Option<String> {
    let start = text[..offset.min(text.len())]
        .rfind('\n')
        .map_or(0, |p| p + 1);
    let line = text[start..].lines().next()?;
    let (key, _) = line.split_once('=')?;
    let key = key.trim();
    (!key.is_empty() && !key.starts_with('[') && !key.starts_with('#')).then(|| key.to_string())
}
