//! Saturation vapour pressure, dew point and the vapour content of moist air (paper Eq. 7–9).
//!
//! * Magnus (Eq. 8–9) with Bolton 1980's constants `b = 17.67`, `c = 243.5 °C`,
//!   `e_s = 611.2 Pa · exp(b T/(T + c))`, and its inverse, the dew point.
//! * Clausius–Clapeyron (Eq. 7), `d ln P_s/dT = L_v(T)/(R_v T²)` with
//!   `L_v = 2.501e6 - 2370 (T - 273.15) J/kg`, integrated in closed form from the triple point
//!   (611.657 Pa at 273.16 K): with `L_v = A - B T`, `ln(P/P_t) = A/R_v (1/T_t - 1/T) - B/R_v ln(T/T_t)`.
//! * References: the IAPWS-95 saturation line over liquid water (Wagner & Pruß 2002, J. Phys. Chem.
//!   Ref. Data 31, 387, Eq. 2.5) for T ≥ 0.01 °C, and Murphy & Koop 2005 (Q. J. R. Meteorol. Soc.
//!   131, 1539, Eq. 10) for supercooled water below.
//!
//! Temperatures in °C unless a name says kelvin; pressures in Pa.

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
/// Triple point of water: temperature (K) and pressure (Pa).
pub const TRIPLE_POINT_K: f64 = 273.16;
/// Triple point of water: pressure, Pa.
pub const TRIPLE_POINT_PA: f64 = 611.657;

/// Latent heat of vaporisation, J/kg, at `t` °C: `2.501e6 - 2370 t`.
pub fn latent_heat(t: f64) -> f64 {
    2.501e6 - 2370.0 * t
}

/// Saturation vapour pressure over water by Magnus (Eq. 8–9), Pa.
pub fn saturation_pressure_magnus(t: f64) -> f64 {
    MAGNUS_E0_PA * (MAGNUS_B * t / (t + MAGNUS_C)).exp()
}

/// Why a dew point cannot be computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PhaseError {
    /// `RH` must lie in `(0, 100]`: `ln(RH/100)` is `-∞` at 0.
    Humidity(f64),
    /// The temperature is at or below absolute zero, or at or below Magnus' pole `-c`.
    Temperature(f64),
}

impl std::fmt::Display for PhaseError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PhaseError::Humidity(rh) => write!(f, "relative humidity {rh} %: allowed (0, 100]"),
            PhaseError::Temperature(t) => write!(
                f,
                "temperature {t} °C: allowed above {} °C (Magnus' pole) and finite",
                -MAGNUS_C
            ),
        }
    }
}

fn check(t: f64, rh: f64) -> Result<(), PhaseError> {
    if !(t.is_finite() && t > -MAGNUS_C && t > -KELVIN) {
        return Err(PhaseError::Temperature(t));
    }
    if !(rh.is_finite() && rh > 0.0 && rh <= 100.0) {
        return Err(PhaseError::Humidity(rh));
    }
    Ok(())
}

/// Eq. 9: `γ(T, RH) = ln(RH/100) + b T/(c + T)`.
pub fn magnus_gamma(t: f64, rh: f64) -> f64 {
    (rh / 100.0).ln() + MAGNUS_B * t / (MAGNUS_C + t)
}

/// Eq. 8: the dew point `T_dp = c γ/(b - γ)`, °C.
pub fn dew_point_magnus(t: f64, rh: f64) -> Result<f64, PhaseError> {
    check(t, rh)?;
    let g = magnus_gamma(t, rh);
    Ok(MAGNUS_C * g / (MAGNUS_B - g))
}

/// The other way: RH (%) of air at `t` whose dew point is `t_dp` (≤ t), by Magnus.
pub fn relative_humidity_magnus(t: f64, t_dp: f64) -> Result<f64, PhaseError> {
    check(t, 50.0)?;
    check(t_dp, 50.0)?;
    Ok(100.0 * saturation_pressure_magnus(t_dp) / saturation_pressure_magnus(t))
}

/// Saturation pressure by Clausius–Clapeyron (Eq. 7) with `L_v(T)`, integrated in closed form.
pub fn saturation_pressure_clausius_clapeyron(t: f64) -> f64 {
    let tk = t + KELVIN;
    // L_v = A - B T_K with T_K in kelvin.
    let b = 2370.0;
    let a = 2.501e6 + b * KELVIN;
    TRIPLE_POINT_PA
        * ((a / R_VAPOUR) * (1.0 / TRIPLE_POINT_K - 1.0 / tk)
            - (b / R_VAPOUR) * (tk / TRIPLE_POINT_K).ln())
        .exp()
}

/// The IAPWS-95 saturation line over liquid water (Wagner & Pruß 2002, Eq. 2.5), Pa; valid from the
/// triple point to the critical point.
pub fn saturation_pressure_wagner_pruss(t: f64) -> f64 {
    const TC: f64 = 647.096;
    const PC: f64 = 22.064e6;
    const A: [f64; 6] = [
        -7.85951783,
        1.84408259,
        -11.7866497,
        22.6807411,
        -15.9618719,
        1.80122502,
    ];
    let tk = t + KELVIN;
    let tau = 1.0 - tk / TC;
    let s = A[0] * tau
        + A[1] * tau.powf(1.5)
        + A[2] * tau.powi(3)
        + A[3] * tau.powf(3.5)
        + A[4] * tau.powi(4)
        + A[5] * tau.powf(7.5);
    PC * (TC / tk * s).exp()
}

/// Murphy & Koop 2005 (Eq. 10), vapour pressure over (supercooled) liquid water, Pa; valid
/// 123 K < T < 332 K.
pub fn saturation_pressure_murphy_koop(t: f64) -> f64 {
    let tk = t + KELVIN;
    (54.842763 - 6763.22 / tk - 4.210 * tk.ln()
        + 0.000367 * tk
        + (0.0415 * (tk - 218.8)).tanh()
            * (53.878 - 1331.22 / tk - 9.44523 * tk.ln() + 0.014025 * tk))
        .exp()
}

/// The accurate reference: Wagner & Pruß at and above the triple point, Murphy & Koop below.
pub fn saturation_pressure_reference(t: f64) -> f64 {
    if t + KELVIN >= TRIPLE_POINT_K {
        saturation_pressure_wagner_pruss(t)
    } else {
        saturation_pressure_murphy_koop(t)
    }
}

/// Inverts a monotone saturation curve: the temperature (°C) at which it equals `e` Pa, by
/// bisection on [-100, 150] °C to 1e-12 K.
pub fn invert_saturation(curve: impl Fn(f64) -> f64, e: f64) -> f64 {
    let (mut lo, mut hi) = (-100.0, 150.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if curve(mid) < e {
            lo = mid
        } else {
            hi = mid
        }
        if hi - lo < 1e-12 {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// Ambient (total) pressure, Pa: air parcels cool and warm at this constant pressure.
pub const AMBIENT_PRESSURE_PA: f64 = 101_325.0;
/// `ε = R_d/R_v`, the ratio of the molar masses of water and dry air.
pub const EPSILON: f64 = 0.622;

/// Vapour partial pressure (Pa) of moist air of specific humidity `q` (kg vapour per kg air) at
/// ambient pressure: `e = q p / (ε + (1 - ε) q)`.
pub fn vapour_pressure_of(q: f64) -> f64 {
    q * AMBIENT_PRESSURE_PA / (EPSILON + (1.0 - EPSILON) * q)
}

/// Specific humidity of air whose vapour partial pressure is `e` Pa: `q = ε e / (p - (1 - ε) e)`.
pub fn specific_humidity_of(e: f64) -> f64 {
    EPSILON * e / (AMBIENT_PRESSURE_PA - (1.0 - EPSILON) * e)
}

/// Specific humidity of air at `t` °C and `rh` % (Magnus `e_s`, as the paper).
pub fn specific_humidity(t: f64, rh: f64) -> f64 {
    specific_humidity_of(rh / 100.0 * saturation_pressure_magnus(t))
}

/// Saturation specific humidity at `t` °C.
pub fn saturation_specific_humidity(t: f64) -> f64 {
    specific_humidity(t, 100.0)
}

/// Relative humidity (%) of air at `t` °C with specific humidity `q`.
pub fn relative_humidity_of(t: f64, q: f64) -> f64 {
    100.0 * vapour_pressure_of(q) / saturation_pressure_magnus(t)
}

/// Dew point (°C) of air with specific humidity `q`: the temperature at which its vapour pressure
/// saturates when cooled at constant pressure and moisture (Eq. 8–9 inverted for `e`). Independent of
/// the air's own temperature. `-∞` for dry air.
pub fn dew_point_of(q: f64) -> f64 {
    if q <= 0.0 {
        return f64::NEG_INFINITY;
    }
    let g = (vapour_pressure_of(q) / MAGNUS_E0_PA).ln();
    MAGNUS_C * g / (MAGNUS_B - g)
}

/// Mass of water vapour per unit volume, kg/m³, of air at `t` °C and `rh` %:
/// `ρ_v = (RH/100) e_s(T) / (R_v T)` with `T` in kelvin.
pub fn vapour_density(t: f64, rh: f64) -> f64 {
    rh / 100.0 * saturation_pressure_magnus(t) / (R_VAPOUR * (t + KELVIN))
}

/// Condensation of one air particle on one solid neighbour in a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Condensation {
    /// Index of the air particle.
    pub air: usize,
    /// Index of the solid neighbour it condenses on (the coldest one).
    pub solid: usize,
    /// Condensed mass, kg.
    pub mass: f64,
}

/// The dynamic phase transition (paper Section 4.3): every air particle's RH and dew point from its
/// specific humidity `q = m_v/m` and temperature; where its coldest solid neighbour is below its dew
/// point, the vapour in excess of saturation at that surface temperature condenses: the parcel
/// cooled to the surface at constant pressure holds at most `q_s(T_s)`, so `Δm = m (q - q_s(T_s))`.
/// Writes `humidity` and `dew_point` (°C, `-∞` for dry air and solids) of every particle and returns
/// the condensations in particle order. Nothing is applied here: the caller moves `Δm` from vapour
/// to liquid and deposits the latent heat, so the bookkeeping is in one place.
#[allow(clippy::too_many_arguments)]
pub fn phase_pass<const D: usize>(
    nb: &crate::physics::Neighborhood<D>,
    kind: &[crate::particles::Kind],
    mass: &[f64],
    temperature: &[f64],
    vapour: &[f64],
    condense: bool,
    humidity: &mut [f64],
    dew_point: &mut [f64],
) -> Vec<Condensation> {
    use crate::particles::Kind;
    use rayon::prelude::*;
    // RH and dew point in place; the events gathered per work item and joined in particle order
    // (no per-particle buffer of the pass's results: the 100k bench's peak memory was this pass).
    humidity
        .par_iter_mut()
        .zip(dew_point.par_iter_mut())
        .enumerate()
        .fold(Vec::new, |mut events, (i, (rh, dp))| {
            if kind[i] != Kind::Air {
                (*rh, *dp) = (0.0, f64::NEG_INFINITY);
                return events;
            }
            let q = vapour[i] / mass[i];
            (*rh, *dp) = (relative_humidity_of(temperature[i], q), dew_point_of(q));
            if !condense || vapour[i] <= 0.0 {
                return events;
            }
            // The neighbours' indices alone: their distances are not needed.
            let mut coldest: Option<usize> = None;
            for j in nb.neighbors.of(i) {
                let j = j as usize;
                if kind[j] == Kind::Solid && coldest.is_none_or(|c| temperature[j] < temperature[c])
                {
                    coldest = Some(j);
                }
            }
            if let Some(j) = coldest.filter(|&j| temperature[j] < *dp) {
                let excess = vapour[i] - mass[i] * saturation_specific_humidity(temperature[j]);
                if excess > 0.0 {
                    events.push(Condensation {
                        air: i,
                        solid: j,
                        mass: excess,
                    });
                }
            }
            events
        })
        .reduce(Vec::new, |mut a, mut b| {
            a.append(&mut b);
            a
        })
}
