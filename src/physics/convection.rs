//! Air convection from temperature differences (paper Section 4.1).
//!
//! Eq. 1 (after Domaradzki & Martyn 2014, whom the paper follows): the rest density falls as the
//! air warms, `ρ0(T) = ρ0 / (1 + σ_ρ T)`, with `T` in °C as the paper uses it and `σ_ρ = 0.005 /°C`;
//! singular at `T = -1/σ_ρ` (-200 °C).
//!
//! Eq. 2: a buoyancy force per unit mass `f = σ_f / (T_max - T) · up`, singular at `T = T_max` and
//! pointing down above it. dewsph treats `f` as an acceleration (m/s²), with `σ_f` in m s⁻² °C.
//!
//! Both singularities are states a run must never reach: scenes are validated so that initial
//! temperatures lie strictly inside `(-1/σ_ρ, T_max)`, and [`ConvectionModel::check`] stops a run whose
//! temperature leaves that range.

/// The parameters of Eq. 1 and Eq. 2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConvectionModel {
    /// `ρ0`, kg/m³: the rest density at 0 °C.
    pub rest_density: f64,
    /// `σ_ρ`, 1/°C (0 disables Eq. 1).
    pub density_coefficient: f64,
    /// `σ_f`, m s⁻² °C (0 disables Eq. 2).
    pub buoyancy_coefficient: f64,
    /// `T_max`, °C.
    pub max_temperature: f64,
}

/// Why a temperature cannot be used by Eq. 1 or Eq. 2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Singularity {
    /// At or below `-1/σ_ρ`, where Eq. 1 divides by zero or turns negative.
    RestDensity {
        /// The singular temperature `-1/σ_ρ`, °C.
        limit: f64,
    },
    /// At or above `T_max`, where Eq. 2 divides by zero or reverses.
    Buoyancy {
        /// The singular temperature `T_max`, °C.
        limit: f64,
    },
}

impl ConvectionModel {
    /// Eq. 1: rest density at temperature `t` (°C).
    #[inline]
    pub fn rest_density_at(&self, t: f64) -> f64 {
        self.rest_density / (1.0 + t * self.density_coefficient)
    }

    /// Eq. 2: magnitude of the upward acceleration at temperature `t` (°C).
    #[inline]
    pub fn buoyancy_at(&self, t: f64) -> f64 {
        if self.buoyancy_coefficient == 0.0 {
            0.0
        } else {
            self.buoyancy_coefficient / (self.max_temperature - t)
        }
    }

    /// `Ok` when `t` lies strictly inside the range where both equations are defined and positive.
    pub fn check(&self, t: f64) -> Result<(), Singularity> {
        if self.density_coefficient > 0.0 {
            let limit = -1.0 / self.density_coefficient;
            if t <= limit {
                return Err(Singularity::RestDensity { limit });
            }
        }
        if self.buoyancy_coefficient != 0.0 && t >= self.max_temperature {
            return Err(Singularity::Buoyancy {
                limit: self.max_temperature,
            });
        }
        Ok(())
    }
}
