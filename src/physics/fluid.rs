//! Weakly compressible SPH (Monaghan 1994; Becker & Teschner 2007): summation density, the Tait
//! equation of state, symmetric pressure forces, Morris et al. 1997 laminar viscosity, gravity and the
//! buoyancy of Eq. 2, with solid boundaries after Akinci et al. 2012, "Versatile rigid-fluid coupling
//! for incompressible SPH" (ACM TOG 31(4)): each solid particle `b` stands for the volume
//! `V_b = 1 / Σ_{k solid} W_bk` and contributes `ρ0 V_b W_ib` to the density of a neighbouring air
//! particle and the force `-ρ0 V_b (p_i/ρ_i²) ∇W_ib` to its acceleration.

use rayon::prelude::*;

use super::Neighborhood;
use super::brookshaw::pair_weight;
use super::convection::ConvectionModel;
use crate::particles::{Kind, Vector};

/// Solid volumes `V_b = 1 / Σ_{k solid} W_bk` (self included); 0 for air particles.
pub fn solid_volumes<const D: usize>(nb: &Neighborhood<D>, kind: &[Kind], out: &mut [f64]) {
    let w0 = nb.kernel.w(0.0);
    out.par_iter_mut().enumerate().for_each(|(i, v)| {
        *v = if kind[i] == Kind::Solid {
            let mut sum = w0;
            nb.for_each(i, |j, _, r| {
                if kind[j] == Kind::Solid {
                    sum += nb.kernel.w(r);
                }
            });
            1.0 / sum
        } else {
            0.0
        };
    });
}

/// Summation density of the air particles:
/// `ρ_i = Σ_{air j, i included} m_j W_ij + Σ_{solid b} ρ0 V_b W_ib`. Solid densities are left alone.
pub fn summation_density<const D: usize>(
    nb: &Neighborhood<D>,
    kind: &[Kind],
    mass: &[f64],
    solid_volume: &[f64],
    rest_density: f64,
    density: &mut [f64],
) {
    let w0 = nb.kernel.w(0.0);
    density.par_iter_mut().enumerate().for_each(|(i, rho)| {
        if kind[i] != Kind::Air {
            return;
        }
        let mut sum = mass[i] * w0;
        nb.for_each(i, |j, _, r| {
            let m = if kind[j] == Kind::Air { mass[j] } else { rest_density * solid_volume[j] };
            sum += m * nb.kernel.w(r);
        });
        *rho = sum;
    });
}

/// The Tait equation of state with a temperature-dependent rest density (Eq. 1),
/// `p = B ((ρ / ρ0(T))^γ - 1)`, `B = ρ0 c² / γ`, clamped at zero: summation density is deficient at
/// free surfaces and walls, and tension there makes particles clump (as in SPlisHSPlasH's WCSPH).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaitEos {
    pub sound_speed: f64,
    pub exponent: f64,
}

impl TaitEos {
    #[inline]
    pub fn pressure(&self, density: f64, rest_density: f64) -> f64 {
        let b = rest_density * self.sound_speed * self.sound_speed / self.exponent;
        (b * ((density / rest_density).powf(self.exponent) - 1.0)).max(0.0)
    }
}

/// Pressure of every air particle from its density and temperature (solids: 0, unused).
pub fn equation_of_state(
    kind: &[Kind],
    density: &[f64],
    temperature: &[f64],
    eos: &TaitEos,
    convection: &ConvectionModel,
    pressure: &mut [f64],
) {
    pressure.par_iter_mut().enumerate().for_each(|(i, p)| {
        *p = if kind[i] == Kind::Air {
            eos.pressure(density[i], convection.rest_density_at(temperature[i]))
        } else {
            0.0
        };
    });
}

/// Body forces and material constants the momentum pass needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MomentumParams<const D: usize> {
    pub gravity: Vector<D>,
    /// Unit vector "up" for Eq. 2.
    pub up: Vector<D>,
    /// Kinematic viscosity ν, m²/s.
    pub viscosity: f64,
    pub convection: ConvectionModel,
}

/// Acceleration of every air particle (solids: zero):
/// `a_i = -Σ_air m_j (p_i/ρ_i² + p_j/ρ_j²) ∇W_ij - Σ_solid ρ0 V_b (p_i/ρ_i²) ∇W_ib`
///       `+ Σ_air m_j ν (ρ_i+ρ_j)/(ρ_i ρ_j) F_ij v_ij + g + σ_f/(T_max - T_i) up`.
/// The air–air terms are antisymmetric in (i, j), so momentum is conserved to round-off without walls.
#[allow(clippy::too_many_arguments)]
pub fn momentum<const D: usize>(
    nb: &Neighborhood<D>,
    kind: &[Kind],
    mass: &[f64],
    density: &[f64],
    pressure: &[f64],
    velocity: &[Vector<D>],
    temperature: &[f64],
    solid_volume: &[f64],
    params: &MomentumParams<D>,
    acceleration: &mut [Vector<D>],
) {
    let rho0 = params.convection.rest_density;
    acceleration.par_iter_mut().enumerate().for_each(|(i, a)| {
        if kind[i] != Kind::Air {
            *a = Vector::zeros();
            return;
        }
        let pi = pressure[i] / (density[i] * density[i]);
        let mut acc = Vector::<D>::zeros();
        nb.for_each(i, |j, r_ij, r| {
            let grad = nb.kernel.gradient(&r_ij, r);
            if kind[j] == Kind::Air {
                let pj = pressure[j] / (density[j] * density[j]);
                acc -= grad * (mass[j] * (pi + pj));
                if params.viscosity > 0.0 {
                    let f = pair_weight(nb.kernel, r);
                    let coef = mass[j] * params.viscosity * (density[i] + density[j])
                        / (density[i] * density[j]);
                    acc += (velocity[i] - velocity[j]) * (coef * f);
                }
            } else {
                acc -= grad * (rho0 * solid_volume[j] * pi);
            }
        });
        acc += params.gravity;
        acc += params.up * params.convection.buoyancy_at(temperature[i]);
        *a = acc;
    });
}
