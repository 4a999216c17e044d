//! The three kernels of Müller, Charypar & Gross 2003, "Particle-based fluid simulation for
//! interactive applications" (SCA 2003), written in terms of their support `H` (dewsph passes
//! `H = 2h`). Each returns the kernel without its normalisation `σ`, which the caller multiplies.
//!
//! The viscosity kernel is defined in every dimension by the property Müller et al. chose it for:
//! `∇²W = σ_L (H - r)` for `0 < r < H` with `W(H) = W'(H) = 0`, normalised to unit integral. In 3D
//! this is the published kernel (`σ_L = 45/(πH⁶)`); in 2D it has a logarithmic singularity at the
//! origin (`σ_L = 40/(πH⁵)`); in 1D the same property gives the shape `(H - r)³` (`σ_L = 12/H⁴`).
//! Both normalisations were derived by hand from these conditions and are checked by quadrature.

use std::f64::consts::PI;

pub(super) fn poly6_sigma(dim: usize, big_h: f64) -> f64 {
    match dim {
        1 => 35.0 / (32.0 * big_h.powi(7)),
        2 => 4.0 / (PI * big_h.powi(8)),
        _ => 315.0 / (64.0 * PI * big_h.powi(9)),
    }
}

#[inline]
pub(super) fn poly6_f(r: f64, big_h: f64) -> f64 {
    let s = big_h * big_h - r * r;
    s * s * s
}

#[inline]
pub(super) fn poly6_df(r: f64, big_h: f64) -> f64 {
    let s = big_h * big_h - r * r;
    -6.0 * r * s * s
}

#[inline]
pub(super) fn poly6_lap(dim: usize, r: f64, big_h: f64) -> f64 {
    let s = big_h * big_h - r * r;
    s * (-6.0 * dim as f64 * s + 24.0 * r * r)
}

pub(super) fn spiky_sigma(dim: usize, big_h: f64) -> f64 {
    match dim {
        1 => 2.0 / big_h.powi(4),
        2 => 10.0 / (PI * big_h.powi(5)),
        _ => 15.0 / (PI * big_h.powi(6)),
    }
}

#[inline]
pub(super) fn spiky_f(r: f64, big_h: f64) -> f64 {
    (big_h - r).powi(3)
}

#[inline]
pub(super) fn spiky_df(r: f64, big_h: f64) -> f64 {
    -3.0 * (big_h - r).powi(2)
}

#[inline]
pub(super) fn spiky_lap(dim: usize, r: f64, big_h: f64) -> f64 {
    let s = big_h - r;
    6.0 * s - 3.0 * (dim as f64 - 1.0) * s * s / r
}

/// Normalisation of `W`; the Laplacian constant `σ_L` is related to it per dimension (see
/// [`viscosity_lap`]).
pub(super) fn viscosity_sigma(dim: usize, big_h: f64) -> f64 {
    match dim {
        1 => 2.0 / big_h.powi(4),
        2 => 40.0 / (PI * big_h.powi(5)),
        _ => 15.0 / (2.0 * PI * big_h.powi(3)),
    }
}

#[inline]
pub(super) fn viscosity_f(dim: usize, r: f64, big_h: f64) -> f64 {
    let hh = big_h;
    match dim {
        1 => (hh - r).powi(3),
        2 => {
            hh * (r * r - hh * hh) / 4.0
                - (r.powi(3) - hh.powi(3)) / 9.0
                - hh.powi(3) / 6.0 * (r / hh).ln()
        }
        _ => -r.powi(3) / (2.0 * hh.powi(3)) + r * r / (hh * hh) + hh / (2.0 * r) - 1.0,
    }
}

#[inline]
pub(super) fn viscosity_df(dim: usize, r: f64, big_h: f64) -> f64 {
    let hh = big_h;
    match dim {
        1 => -3.0 * (hh - r).powi(2),
        2 => hh * r / 2.0 - r * r / 3.0 - hh.powi(3) / (6.0 * r),
        _ => -1.5 * r * r / hh.powi(3) + 2.0 * r / (hh * hh) - hh / (2.0 * r * r),
    }
}

/// `∇²W / σ`: in 1D `6(H - r)`, in 2D `(H - r)`, in 3D `6(H - r)/H³`, so that with `σ` the Laplacian
/// is `12/H⁴ (H-r)`, `40/(πH⁵) (H-r)` and `45/(πH⁶) (H-r)`.
#[inline]
pub(super) fn viscosity_lap(dim: usize, r: f64, big_h: f64) -> f64 {
    let s = big_h - r;
    match dim {
        1 => 6.0 * s,
        2 => s,
        _ => 6.0 * s / big_h.powi(3),
    }
}
