//! Particle shifting (Lind, Xu, Stansby & Rogers 2012, J. Comput. Phys. 231, 1499; Fickian form
//! after Xu, Stansby & Laurence 2009): after each step every air particle moves down the gradient
//! of the particle concentration `C_i = Σ_j V_j W_ij`,
//!
//! `δr_i = −A h² ∇C_i`, `∇C_i = Σ_j V_j ∇W_ij` (walls included, at the lattice volume),
//!
//! limited to `0.1 h`, and its temperature, velocity and vapour are carried to the new position by
//! a first-order Taylor step, `φ_i += δr_i · ∇φ_i`, `∇φ_i = Σ_air V_j (φ_j − φ_i) ∇W_ij`.
//!
//! Why: at low Mach and Reynolds numbers weakly compressible particles settle into a lattice-like
//! arrangement whose layers resist shear, an artificial stiffness that grows with the sound speed
//! (the cavity's velocity maxima fell from 3.2 to 2.2 α/L as `c` went from 0.26 to 4.2 times the
//! rule's minimum). Shifting keeps the distribution near-uniform and isotropic.

use rayon::prelude::*;

use super::Neighborhood;
use crate::particles::{Kind, Vector};

/// Largest shift per step, in units of `h`.
pub const MAX_SHIFT_OVER_H: f64 = 0.1;

/// Shifts the air particles in place (see the module documentation). `volume` is each particle's
/// `m/ρ` (the walls count at `lattice_volume`), `strength` the coefficient `A`; `fraction` scales
/// the whole shift, its limit included (1 for a full step's; under the implicit solver the step
/// over the flow's, [`super::iisph::step_fraction`]).
#[allow(clippy::too_many_arguments)]
pub fn shift<const D: usize>(
    nb: &Neighborhood<D>,
    kind: &[Kind],
    volume: &[f64],
    lattice_volume: f64,
    strength: f64,
    fraction: f64,
    position: &mut [Vector<D>],
    velocity: &mut [Vector<D>],
    temperature: &mut [f64],
    specific_vapour: &mut [f64],
) {
    let h = nb.kernel.smoothing_length();
    let limit = MAX_SHIFT_OVER_H * h * fraction;
    let strength = strength * fraction;
    // Each particle's shift and its corrections, gathered from the state before any moves.
    let moves: Vec<(Vector<D>, Vector<D>, f64, f64)> = (0..kind.len())
        .into_par_iter()
        .map(|i| {
            if kind[i] != Kind::Air {
                return (Vector::zeros(), Vector::zeros(), 0.0, 0.0);
            }
            let mut grad_c = Vector::<D>::zeros();
            let (mut gt, mut gq) = (Vector::<D>::zeros(), Vector::<D>::zeros());
            let mut gv = nalgebra::SMatrix::<f64, D, D>::zeros();
            nb.for_each_kernel(i, |j, r_ij, r, k| {
                if r <= 0.0 {
                    return;
                }
                let g = r_ij * k.grad;
                if kind[j] == Kind::Air {
                    let v = volume[j];
                    grad_c += g * v;
                    gt += g * (v * (temperature[j] - temperature[i]));
                    gq += g * (v * (specific_vapour[j] - specific_vapour[i]));
                    gv += (velocity[j] - velocity[i]) * (g * v).transpose();
                } else {
                    grad_c += g * lattice_volume;
                }
            });
            let mut d = -grad_c * (strength * h * h);
            let n = d.norm();
            if n > limit {
                d *= limit / n;
            }
            (d, gv * d, gt.dot(&d), gq.dot(&d))
        })
        .collect();
    position
        .par_iter_mut()
        .zip(velocity.par_iter_mut())
        .zip(temperature.par_iter_mut())
        .zip(specific_vapour.par_iter_mut())
        .zip(moves.par_iter())
        .for_each(|((((x, v), t), q), (d, dv, dt, dq))| {
            *x += d;
            *v += dv;
            *t += dt;
            *q += dq;
        });
}
