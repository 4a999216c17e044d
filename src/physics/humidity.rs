//! Humidity transport (paper Section 5.2, Eq. 12) as Fick diffusion of water vapour.
//!
//! Eq. 12 diffuses relative humidity with the kernel Laplacian,
//! `dRH_i/dt = k_diff Σ_j V_j (RH_j - RH_i) ∇²W_ij`. At one temperature RH is proportional to the
//! vapour content, but where temperatures differ diffusing RH creates or destroys vapour, so dewsph
//! applies the same operator to the specific humidity `q = m_v/m` (Fick's law for a mass fraction,
//! `∂(ρq)/∂t = ∇·(ρ D ∇q)`) and derives RH and the dew point from `q` at ambient pressure
//! ([`crate::physics::phase`]). Per particle,
//! `dm_v,i/dt = D Σ_j ρ̄_ij V_i V_j L_ij (q_j - q_i)`, `ρ̄_ij = 2ρ_iρ_j/(ρ_i+ρ_j)`:
//! each pair exchange is antisymmetric, so the vapour mass `Σ m_v` is conserved to round-off.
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
        [
            HUMIDITY_SCHEMES.as_slice(),
            &[
                HumidityScheme::Eq12(KernelKind::MullerPoly6),
                HumidityScheme::Eq12(KernelKind::MullerSpiky),
            ],
        ]
        .concat()
        .into_iter()
        .find(|s| s.name() == name)
    }
}

/// The coefficient `c_ij` of `dρ_v,i/dt = Σ_j c_ij (ρ_v,j - ρ_v,i)`.
#[inline]
pub fn pair_coefficient<const D: usize>(
    scheme: HumidityScheme,
    kernel: &Kernel<D>,
    laplacian_kernel: &Kernel<D>,
    diffusivity: f64,
    volume_j: f64,
    r: f64,
) -> f64 {
    pair_coefficient_weighted(
        scheme,
        laplacian_kernel,
        diffusivity,
        volume_j,
        r,
        pair_weight(kernel, r),
    )
}

/// [`pair_coefficient`] with the pair's Brookshaw weight `w = F_ij` of the simulation kernel
/// given (the Eq. 12 forms do not use it).
#[inline]
pub fn pair_coefficient_weighted<const D: usize>(
    scheme: HumidityScheme,
    laplacian_kernel: &Kernel<D>,
    diffusivity: f64,
    volume_j: f64,
    r: f64,
    w: f64,
) -> f64 {
    match scheme {
        HumidityScheme::Eq12(_) => {
            if r > 0.0 {
                diffusivity * volume_j * laplacian_kernel.laplacian(r)
            } else {
                0.0
            }
        }
        HumidityScheme::Brookshaw => -2.0 * diffusivity * volume_j * w,
    }
}

/// The kernel whose Laplacian a scheme uses (the simulation kernel for Brookshaw).
pub fn laplacian_kernel<const D: usize>(scheme: HumidityScheme, kernel: &Kernel<D>) -> Kernel<D> {
    match scheme {
        HumidityScheme::Eq12(kind) => Kernel::new(kind, kernel.smoothing_length()),
        HumidityScheme::Brookshaw => *kernel,
    }
}

/// `dm_v/dt` (kg/s) of every air particle into `rate` (0 for others), from the vapour masses
/// `vapour` and particle masses `mass`; returns the Gershgorin bound `max_i Σ_j |c_ij|` (1/s) of
/// `dq_i/dt = Σ_j c_ij (q_j - q_i)` for the time-step limiter, each row with `extra_row[i]` added
/// where given (another term's coefficients on the same particle; empty for none).
#[allow(clippy::too_many_arguments)]
pub fn vapour_rate<const D: usize>(
    scheme: HumidityScheme,
    nb: &Neighborhood<D>,
    kind: &[Kind],
    mass: &[f64],
    density: &[f64],
    vapour: &[f64],
    diffusivity: f64,
    extra_row: &[f64],
    rate: &mut [f64],
) -> f64 {
    let lap = laplacian_kernel(scheme, nb.kernel);
    let f = VapourFields {
        scheme,
        laplacian: &lap,
        diffusivity,
        kind,
        mass,
        density,
        vapour,
    };
    rate.par_iter_mut()
        .enumerate()
        .map(|(i, out)| {
            if kind[i] != Kind::Air {
                *out = 0.0;
                return 0.0;
            }
            let mut acc = VapourRow::start(&f, i);
            nb.for_each_kernel(i, |j, _, r, k| {
                acc.add(&f, j, f.volume(j), f.specific_humidity(j), r, k.weight);
            });
            let (sum, row) = acc.finish();
            *out = sum;
            row + extra_row.get(i).copied().unwrap_or(0.0)
        })
        .reduce(|| 0.0, f64::max)
}

/// What a vapour row reads: the scheme, its Laplacian's kernel, `D`, and the particles' fields.
pub struct VapourFields<'a, const D: usize> {
    /// The operator.
    pub scheme: HumidityScheme,
    /// The kernel of its `∇²W` ([`laplacian_kernel`]).
    pub laplacian: &'a Kernel<D>,
    /// `D`, m²/s.
    pub diffusivity: f64,
    /// Air or solid.
    pub kind: &'a [Kind],
    /// Mass, kg.
    pub mass: &'a [f64],
    /// Density, kg/m³.
    pub density: &'a [f64],
    /// Vapour mass, kg.
    pub vapour: &'a [f64],
}

impl<const D: usize> VapourFields<'_, D> {
    /// The same fields cut to their first `n` particles, as
    /// [`super::heat::ThermalFields::prefix`].
    ///
    /// # Panics
    /// If a field has fewer than `n` entries.
    #[inline]
    pub fn prefix(&self, n: usize) -> Self {
        VapourFields {
            scheme: self.scheme,
            laplacian: self.laplacian,
            diffusivity: self.diffusivity,
            kind: &self.kind[..n],
            mass: &self.mass[..n],
            density: &self.density[..n],
            vapour: &self.vapour[..n],
        }
    }

    /// `V_j = m_j/ρ_j`.
    #[inline]
    pub fn volume(&self, j: usize) -> f64 {
        self.mass[j] / self.density[j]
    }

    /// `q_j = m_v,j/m_j`, the vapour's share of the particle's mass.
    #[inline]
    pub fn specific_humidity(&self, j: usize) -> f64 {
        self.vapour[j] / self.mass[j]
    }
}

/// One air particle's row of the vapour sum, pair by pair in the list's order: the mass rate
/// `Σ_j m_i c_ij (q_j − q_i)` and the row's bound `Σ_j |c_ij|` of `dq_i/dt` (what
/// [`vapour_rate`] and the fused transport pass, `physics::transport`, both accumulate).
#[derive(Clone, Copy, Debug)]
pub struct VapourRow {
    q_i: f64,
    /// `ρ_i` and `m_i`, read once a row rather than at every pair.
    rho_i: f64,
    m_i: f64,
    sum: f64,
    row: f64,
}

impl VapourRow {
    /// An empty row of air particle `i`.
    #[inline]
    pub fn start<const D: usize>(f: &VapourFields<D>, i: usize) -> Self {
        VapourRow {
            q_i: f.specific_humidity(i),
            rho_i: f.density[i],
            m_i: f.mass[i],
            sum: 0.0,
            row: 0.0,
        }
    }

    /// Adds neighbour `j` of the row's particle at distance `r` with Brookshaw weight `w`
    /// (nothing where `j` is solid), with the neighbour's volume `v_j` and specific humidity
    /// `q_j` given
    /// ([`VapourFields::volume`], [`VapourFields::specific_humidity`]: a walk that shares them
    /// with other rows divides each out once per particle).
    #[inline]
    pub fn add<const D: usize>(
        &mut self,
        f: &VapourFields<D>,
        j: usize,
        v_j: f64,
        q_j: f64,
        r: f64,
        w: f64,
    ) {
        if f.kind[j] != Kind::Air {
            return;
        }
        let c = self.coefficient(f, j, v_j, r, w);
        self.add_coefficient(c, q_j);
    }

    /// The pair's `c_ij` of `dq_i/dt` with air neighbour `j` (its volume `v_j`, at distance `r`
    /// with Brookshaw weight `w`). Always inlined, as [`crate::physics::heat::RowConstants::coefficient`].
    #[inline(always)]
    pub fn coefficient<const D: usize>(
        &self,
        f: &VapourFields<D>,
        j: usize,
        v_j: f64,
        r: f64,
        w: f64,
    ) -> f64 {
        let (rho_i, rho_j) = (self.rho_i, f.density[j]);
        let rho_bar = 2.0 * rho_i * rho_j / (rho_i + rho_j);
        // The mass rate is m_i c_ij (q_j - q_i) = ρ̄ V_i V_j L (q_j - q_i) D.
        pair_coefficient_weighted(f.scheme, f.laplacian, f.diffusivity, v_j, r, w) * rho_bar / rho_i
    }

    /// Adds a neighbour whose `c_ij` is known, at specific humidity `q_j`: what
    /// [`VapourRow::add`] adds once it has found `c_ij`. A solid neighbour's 0 adds a signed
    /// zero to sums that are never `−0`, so a sweep over kept coefficients that adds it gives
    /// the bits of the walk that skipped it (with `q_j` finite, which the state check holds).
    #[inline]
    pub fn add_coefficient(&mut self, c: f64, q_j: f64) {
        self.sum += self.m_i * c * (q_j - self.q_i);
        self.row += c.abs();
    }

    /// The mass rate and the row's bound.
    #[inline]
    pub fn finish(self) -> (f64, f64) {
        (self.sum, self.row)
    }
}
