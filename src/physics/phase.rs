//! Saturation vapour pressure and dew point (paper Eq. 8–9, the Magnus form with Bolton 1980's
//! constants), and the vapour density of moist air.

/// Magnus `b` (Bolton 1980).
pub const MAGNUS_B: f64 = 17.67;
/// Magnus `c`, °C (Bolton 1980).
pub const MAGNUS_C: f64 = 243.5;
/// Saturation pressure at 0 °C in the Magnus form, Pa (Bolton 1980: 6.112 hPa).
pub const MAGNUS_E0_PA: f64 = 611.2;
/// Specific gas constant of water vapour, J/(kg K).
pub const R_VAPOUR: f64 = 461.5;
/// 0 °C in kelvin.
pub const KELVIN: f64 = 273.15;

/// Saturation vapour pressure over water, Pa, at `t` °C: `e_s = 611.2 exp(b t / (t + c))`.
pub fn saturation_pressure_magnus(t: f64) -> f64 {
    MAGNUS_E0_PA * (MAGNUS_B * t / (t + MAGNUS_C)).exp()
}

/// Mass of water vapour per unit volume, kg/m³, of air at `t` °C and relative humidity `rh` %:
/// `ρ_v = (RH/100) e_s(T) / (R_v T)` with `T` in kelvin.
pub fn vapour_density(t: f64, rh: f64) -> f64 {
    rh / 100.0 * saturation_pressure_magnus(t) / (R_VAPOUR * (t + KELVIN))
}
