//! Humidity transport (paper Section 5.2, Eq. 12) as Fick diffusion of water vapour.
//!
//! Eq. 12 diffuses relative humidity with the kernel Laplacian,
//! `dRH_i/dt = k_diff Σ_j V_j (RH_j - RH_i) ∇²W_ij`. At one temperature RH is proportional to the
//! vapour density `ρ_v`, but where temperatures differ diffusing RH creates or destroys vapour, so
//! dewsph applies the same operator to `ρ_v` (Fick's law proper) and derives RH from it
//! ([`crate::physics::phase::relative_humidity`]). Each pair exchange `V_i V_j (ρ_v,j - ρ_v,i) L_ij`
//! is antisymmetric, so the vapour mass `Σ V ρ_v` is conserved to round-off.
//!
//! Forms ([`HumidityScheme`]): Eq. 12 as printed with `∇²W` of a chosen kernel — the cubic spline and
//! Wendland C2 (whose `∇²W` changes sign inside the support) or Müller et al.'s viscosity kernel
//! (`∇²W ∝ (H - r) ≥ 0`) — and the first-derivative Brookshaw form `L_ij = -2 F_ij ≥ 0`.
//! Only air–air pairs exchange vapour.

use rayon::prelude::*;

use super::Neighborhood;
use super::brookshaw::pair_weight;
use crate::kernel::{Kernel, KernelKind};
use crate::particles::Kind;

/// A humidity operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HumidityScheme {
    /// Eq. 12 with `∇²W` of this kernel (support `2h`, as every kernel here).
    Eq12(KernelKind),
    /// Brookshaw's first-derivative Laplacian with the simulation kernel.
    Brookshaw,
}

/// The schemes of the humidity suite.
pub const HUMIDITY_SCHEMES: [HumidityScheme; 4] = [
    HumidityScheme::Eq12(KernelKind::CubicSpline),
    HumidityScheme::Eq12(KernelKind::WendlandC2),
    HumidityScheme::Eq12(KernelKind::MullerViscosity),
    HumidityScheme::Brookshaw,
];

impl HumidityScheme {
    /// Name in scenes and reports: `eq12_cubic`, `eq12_wendland_c2`, `eq12_muller_viscosity`, `brookshaw`.
    pub fn name(self) -> &'static str {
        match self {
            HumidityScheme::Eq12(KernelKind::CubicSpline) => "eq12_cubic",
            HumidityScheme::Eq12(KernelKind::WendlandC2) => "eq12_wendland_c2",
            HumidityScheme::Eq12(KernelKind::MullerViscosity) => "eq12_muller_viscosity",
            HumidityScheme::Eq12(KernelKind::MullerPoly6) => "eq12_muller_poly6",
            HumidityScheme::Eq12(KernelKind::MullerSpiky) => "eq12_muller_spiky",
            HumidityScheme::Brookshaw => "brookshaw",
        }
    }

    /// Parses a scene value.
    pub fn from_name(name: &str) -> Option<HumidityScheme> {
        [HUMIDITY_SCHEMES.as_slice(), &[HumidityScheme::Eq12(KernelKind::MullerPoly6), HumidityScheme::Eq12(KernelKind::MullerSpiky)]]
            .concat()
            .into_iter()
            .find(|s| s.name() == name)
    }
}

/// The coefficient `c_ij` of `dρ_v,i/dt = Σ_j c_ij (ρ_v,j - ρ_v,i)`.
#[inline]
pub fn pair_coefficient<const D: usize>(scheme: HumidityScheme, kernel: &Kernel<D>, laplacian_kernel: &Kernel<D>, diffusivity: f64, volume_j: f64, r: f64) -> f64 {
    match scheme {
        HumidityScheme::Eq12(_) => {
            if r > 0.0 {
                diffusivity * volume_j * laplacian_kernel.laplacian(r)
            } else {
                0.0
            }
        }
        HumidityScheme::Brookshaw => -2.0 * diffusivity * volume_j * pair_weight(kernel, r),
    }
}

/// The kernel whose Laplacian a scheme uses (the simulation kernel for Brookshaw).
pub fn laplacian_kernel<const D: usize>(scheme: HumidityScheme, kernel: &Kernel<D>) -> Kernel<D> {
    match scheme {
        HumidityScheme::Eq12(kind) => Kernel::new(kind, kernel.smoothing_length()),
        HumidityScheme::Brookshaw => *kernel,
    }
}

/// `dρ_v/dt` of every air particle into `rate` (0 for others); returns the Gershgorin bound
/// `max_i Σ_j |c_ij|` (1/s) for the time-step limiter.
#[allow(clippy::too_many_arguments)]
pub fn vapour_rate<const D: usize>(
    scheme: HumidityScheme,
    nb: &Neighborhood<D>,
    kind: &[Kind],
    mass: &[f64],
    density: &[f64],
    vapour_density: &[f64],
    diffusivity: f64,
    rate: &mut [f64],
) -> f64 {
    let lap = laplacian_kernel(scheme, nb.kernel);
    rate.par_iter_mut()
        .enumerate()
        .map(|(i, out)| {
            if kind[i] != Kind::Air {
                *out = 0.0;
                return 0.0;
            }
            let (mut sum, mut row) = (0.0, 0.0);
            nb.for_each(i, |j, _, r| {
                if kind[j] == Kind::Air {
                    let c = pair_coefficient(scheme, nb.kernel, &lap, diffusivity, mass[j] / density[j], r);
                    sum += c * (vapour_density[j] - vapour_density[i]);
                    row += c.abs();
                }
            });
            *out = sum;
            row
        })
        .reduce(|| 0.0, f64::max)
}
