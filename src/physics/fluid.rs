//! Weakly compressible SPH (Monaghan 1994; Becker & Teschner 2007): summation density, the Tait
//! equation of state, symmetric pressure forces, Morris et al. 1997 laminar viscosity, gravity and the
//! buoyancy of Eq. 2.
//!
//! Solid walls are several layers of fixed particles on the fluid's lattice (dummy particles, as in
//! Adami, Hu & Adams 2012, J. Comput. Phys. 231, 7057), so a wall particle `b` stands for its lattice
//! volume `V_b = m_b/ρ_b`. It contributes `ρ0 V_b W_ib` to the density of an air neighbour (the
//! fluid that would fill the wall, Akinci et al. 2012's `Ψ_b = ρ0 V_b`) and the pressure force of a
//! mirrored particle, `p_b/ρ_b² = p_i/ρ_i²`: `-ρ0 V_b · 2 p_i/ρ_i² · ∇W_ib`. Akinci's
//! `V_b = 1/Σ_b W` is meant for a single layer; on a multi-layer lattice it over-counts the surface
//! layer and compresses the fluid against the wall (the hydrostatic test caught this).

use rayon::prelude::*;

use super::Neighborhood;
use super::convection::ConvectionModel;
use crate::particles::{Kind, Vector};

/// Summation density of the air particles into `out`:
/// `ρ_i = Σ_{air j, i included} m_j W_ij + Σ_{solid b} ρ0 V_b W_ib`, `V_b = m_b/ρ_b` with the solid
/// densities read from `density` (the current state); solids copy their density to `out`.
pub fn summation_density<const D: usize>(
    nb: &Neighborhood<D>,
    kind: &[Kind],
    mass: &[f64],
    rest_density: f64,
    density: &[f64],
    out: &mut [f64],
) {
    let w0 = nb.kernel.w(0.0);
    out.par_iter_mut().enumerate().for_each(|(i, rho)| {
        if kind[i] != Kind::Air {
            *rho = density[i];
            return;
        }
        let mut sum = mass[i] * w0;
        nb.for_each(i, |j, _, r| {
            let m = if kind[j] == Kind::Air {
                mass[j]
            } else {
                rest_density * mass[j] / density[j]
            };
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
    /// Numerical sound speed `c` of the weakly compressible air, m/s, setting the stiffness
    /// `B = ρ0 c²/γ` (a model parameter, not the physical speed of sound).
    pub sound_speed: f64,
    /// Tait exponent `γ` (dimensionless).
    pub exponent: f64,
}

impl TaitEos {
    /// Pressure `B ((ρ/ρ0)^γ - 1)`, clamped at 0, of air at `density` with rest density
    /// `rest_density` (both kg/m³), Pa.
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
    /// Gravitational acceleration, m/s².
    pub gravity: Vector<D>,
    /// Unit vector "up" for Eq. 2.
    pub up: Vector<D>,
    /// Kinematic viscosity ν, m²/s.
    pub viscosity: f64,
    /// Monaghan 1992 artificial viscosity `α` (0 disables it), which damps the acoustic waves of a
    /// weakly compressible fluid; with it go `c` and `h`.
    pub artificial_viscosity: f64,
    /// Sound speed `c` of the artificial viscosity, m/s (the equation of state's).
    pub sound_speed: f64,
    /// Smoothing length `h` of the artificial viscosity and the regulariser `η² = 0.01 h²`, m.
    pub smoothing_length: f64,
    /// Eq. 1–2: the rest density `ρ0` (also the walls' density contribution) and the buoyancy.
    pub convection: ConvectionModel,
}

/// Acceleration of every air particle (solids: zero):
/// `a_i = -Σ_air m_j (p_i/ρ_i² + p_j/ρ_j²) ∇W_ij - Σ_solid ρ0 V_b (p_i/ρ_i²) ∇W_ib`
///       `+ Σ_air m_j ν (ρ_i+ρ_j)/(ρ_i ρ_j) F_ij v_ij - Σ_air m_j Π_ij ∇W_ij + g + σ_f/(T_max - T_i) up`,
/// with Monaghan 1992 (Annu. Rev. Astron. Astrophys. 30, 543) artificial viscosity
/// `Π_ij = -α c h (v_ij·r_ij) / (ρ̄_ij (r² + η²))` for approaching pairs (`v_ij·r_ij < 0`), else 0.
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
    params: &MomentumParams<D>,
    acceleration: &mut [Vector<D>],
) {
    let rho0 = params.convection.rest_density;
    let h = params.smoothing_length;
    let av = params.artificial_viscosity * params.sound_speed * h;
    let eta2 = super::brookshaw::ETA2_OVER_H2 * h * h;
    acceleration.par_iter_mut().enumerate().for_each(|(i, a)| {
        if kind[i] != Kind::Air {
            *a = Vector::zeros();
            return;
        }
        let pi = pressure[i] / (density[i] * density[i]);
        let mut acc = Vector::<D>::zeros();
        nb.for_each(i, |j, r_ij, r| {
            // One kernel derivative serves the gradient and the Brookshaw weight.
            let dw = nb.kernel.dw_dr(r);
            let grad = if r > 0.0 {
                r_ij * (dw / r)
            } else {
                Vector::<D>::zeros()
            };
            if kind[j] == Kind::Air {
                let pj = pressure[j] / (density[j] * density[j]);
                acc -= grad * (mass[j] * (pi + pj));
                let v_ij = velocity[i] - velocity[j];
                if params.viscosity > 0.0 {
                    let f = r * dw / (r * r + eta2);
                    let coef = mass[j] * params.viscosity * (density[i] + density[j])
                        / (density[i] * density[j]);
                    acc += v_ij * (coef * f);
                }
                if av > 0.0 {
                    let vr = v_ij.dot(&r_ij);
                    if vr < 0.0 {
                        let pi_ij = -av * vr / (0.5 * (density[i] + density[j]) * (r * r + eta2));
                        acc -= grad * (mass[j] * pi_ij);
                    }
                }
            } else {
                acc -= grad * (2.0 * rho0 * mass[j] / density[j] * pi);
            }
        });
        acc += params.gravity;
        acc += params.up * params.convection.buoyancy_at(temperature[i]);
        *a = acc;
    });
}
