//! What the device passes support of a configuration, and the refusal, by name, of what they do
//! not (the features only the CPU reference has).

use super::GpuError;
use super::backend::GpuBackend;
use crate::backend::cpu::CpuConfig;
use crate::kernel::KernelKind;
use crate::physics::heat::HeatScheme;
use crate::physics::humidity::HumidityScheme;

/// What the device passes take of a configuration they support.
pub(super) struct Supported {
    /// The heat pass's scheme code (0 Eq. 10, 1 Cleary–Monaghan).
    pub(super) heat_scheme: u32,
    /// The humidity pass's scheme code (0 Brookshaw, 1 Eq. 12) and the diffusivity, m²/s.
    pub(super) humidity: Option<(u32, f64)>,
    /// The Tait exponent, an integer.
    pub(super) gamma: u32,
}

impl<const D: usize> GpuBackend<D> {
    /// What the device passes cannot do, refused with a message naming it: the scheme codes of
    /// the heat and humidity passes, and the Tait exponent as an integer.
    pub(super) fn check_supported(cfg: &CpuConfig<D>) -> Result<Supported, GpuError> {
        if cfg.diffusion_limited && cfg.condensation {
            return Err(GpuError::Unsupported(
                "diffusion-limited condensation (humidity.condensation_rate); use --backend cpu"
                    .into(),
            ));
        }
        if cfg.incompressible.is_some() {
            return Err(GpuError::Unsupported(
                "the implicit incompressible solver (fluid.pressure_solver = \"iisph\"); use --backend cpu"
                    .into(),
            ));
        }
        if cfg.diffusion_substeps > 1 {
            return Err(GpuError::Unsupported(
                "diffusion in sub-steps (time.max_diffusion_substeps); use --backend cpu".into(),
            ));
        }
        if cfg.shifting > 0.0 {
            return Err(GpuError::Unsupported(
                "particle shifting (fluid.particle_shifting); use --backend cpu".into(),
            ));
        }
        use crate::physics::heat::face::FaceCondition;
        if cfg
            .faces
            .values()
            .any(|f| matches!(f, FaceCondition::Held(_)))
        {
            return Err(GpuError::Unsupported(
                "a thermostat held at its face (solid_block.held_at = \"face\"); use --backend cpu"
                    .into(),
            ));
        }
        if cfg.faces.values().any(|f| f == FaceCondition::Insulating) {
            return Err(GpuError::Unsupported(
                "an insulating solid (solid_block.thermal = \"insulating\"); use --backend cpu"
                    .into(),
            ));
        }
        if cfg.kernel.kind() != KernelKind::CubicSpline {
            return Err(GpuError::Unsupported(format!(
                "kernel {}; use --backend cpu",
                cfg.kernel.kind().name()
            )));
        }
        let heat_scheme = match cfg.heat {
            HeatScheme::Eq10 => 0,
            HeatScheme::ClearyMonaghan => 1,
            HeatScheme::SecondOrder => {
                return Err(GpuError::Unsupported(
                    "the second-order heat form; use --backend cpu".into(),
                ));
            }
        };
        let humidity = match cfg.humidity {
            None => None,
            Some((HumidityScheme::Brookshaw, d)) => Some((0, d)),
            Some((HumidityScheme::Eq12(KernelKind::CubicSpline), d)) => Some((1, d)),
            Some((other, _)) => {
                return Err(GpuError::Unsupported(format!(
                    "humidity scheme {}; use --backend cpu",
                    other.name()
                )));
            }
        };
        let gamma = cfg.eos.exponent;
        if !((1.0..=64.0).contains(&gamma) && gamma.fract() == 0.0) {
            return Err(GpuError::Unsupported(format!(
                "a Tait exponent of {gamma} (the GPU takes integers 1 to 64); use --backend cpu"
            )));
        }
        Ok(Supported {
            heat_scheme,
            humidity,
            gamma: gamma as u32,
        })
    }
}
