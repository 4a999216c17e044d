//! Heat conduction (paper Section 5): three SPH operators for `ρ c ∂T/∂t = ∇·(k ∇T)`.
//!
//! All three write `dT_i/dt = Σ_j c_ij (T_j - T_i)` and differ in `c_ij`. With `r_ij = x_i - x_j`,
//! `V_j = m_j/ρ_j`, `α_i = k_i/(ρ_i c_i)` and the Brookshaw weight `F_ij = r_ij·∇_iW/(r²+η²) ≤ 0`:
//!
//! * [`HeatScheme::Eq10`], the paper's Eq. 10 with the **diffusive sign**:
//!   `dT_i/dt = α_i Σ_j V_j (T_i - T_j) · 4ρ_i/(ρ_i+ρ_j) · F_ij`.
//!   The paper prints `(T_j - T_i)`; since `F_ij ≤ 0` that would move heat from cold to hot and blow
//!   up, so dewsph uses `(T_i - T_j)` (Brookshaw 1985; Cleary & Monaghan 1999), which is what the
//!   paper's cited source writes. The weight `4ρ_i/(ρ_i+ρ_j)` is not symmetric, so `Σ m c T` drifts
//!   where densities differ; the heat convergence suite measures that drift.
//! * [`HeatScheme::ClearyMonaghan`], Cleary & Monaghan 1999 (J. Comput. Phys. 148, 227), Eq. 26:
//!   `dT_i/dt = 1/(ρ_i c_i) Σ_j V_j · 4 k_i k_j/(k_i+k_j) · (T_i - T_j) · F_ij`.
//!   Pair exchanges `m_i c_i dT_i` cancel exactly, and the harmonic mean keeps the flux continuous
//!   across an air/glass interface.
//! * [`HeatScheme::SecondOrder`], the direct kernel Laplacian (e.g. Monaghan 2005, Eq. 4.41 family):
//!   `dT_i/dt = α_i Σ_j V_j (T_j - T_i) ∇²W_ij`. `∇²W` changes sign inside the support of the cubic
//!   spline and Wendland kernels, so some `c_ij < 0`: noisy and not robust to disorder.
//!
//! Pairs that involve a solid particle always use the Cleary–Monaghan form (per-material `k` and `c`);
//! the scheme chooses the air–air operator.
//!
//! Each pass also returns the largest Gershgorin row sum `S = max_i Σ_j |c_ij|`. Every eigenvalue of
//! the operator lies in a disc of centre `-Σ_j c_ij` and radius `Σ_j |c_ij|`; for non-negative
//! weights forward Euler is therefore stable when `dt ≤ 1/S`. The time-step limiter uses that bound,
//! computed from the operator itself on the current particles, so no constant from a paper is needed.

use rayon::prelude::*;
use serde::Deserialize;

use super::Neighborhood;
use super::brookshaw::pair_weight;
use crate::particles::Kind;

/// Which air–air heat operator a pass uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum HeatScheme {
    /// The paper's Eq. 10 with the diffusive sign and the weight `4ρ_i/(ρ_i+ρ_j)`.
    Eq10,
    /// Cleary & Monaghan 1999: harmonic mean of the conductivities, conserving `Σ m c T`.
    ClearyMonaghan,
    /// The direct kernel Laplacian `∇²W`: some `c_ij < 0`, so not robust (kept for comparison).
    SecondOrder,
}

impl HeatScheme {
    /// Every scheme, for tests and sweeps.
    pub const ALL: [HeatScheme; 3] = [
        HeatScheme::Eq10,
        HeatScheme::ClearyMonaghan,
        HeatScheme::SecondOrder,
    ];

    /// Name as used in scene files and the `scheme` column of reports.
    pub fn name(self) -> &'static str {
        match self {
            HeatScheme::Eq10 => "eq10",
            HeatScheme::ClearyMonaghan => "cleary_monaghan",
            HeatScheme::SecondOrder => "second_order",
        }
    }
}

/// The per-particle fields a heat pass reads.
#[derive(Clone, Copy)]
pub struct ThermalFields<'a> {
    /// Air or solid: pairs with a solid use the Cleary–Monaghan form.
    pub kind: &'a [Kind],
    /// Mass, kg.
    pub mass: &'a [f64],
    /// Density, kg/m³.
    pub density: &'a [f64],
    /// Specific heat capacity `c`, J/(kg K).
    pub heat_capacity: &'a [f64],
    /// Thermal conductivity `k`, W/(m K).
    pub conductivity: &'a [f64],
    /// Temperature, °C.
    pub temperature: &'a [f64],
}

/// The coefficient `c_ij` of `dT_i/dt = Σ_j c_ij (T_j - T_i)` for one pair.
#[inline]
pub fn pair_coefficient<const D: usize>(
    scheme: HeatScheme,
    nb: &Neighborhood<D>,
    f: &ThermalFields,
    i: usize,
    j: usize,
    r: f64,
) -> f64 {
    pair_coefficient_weighted(scheme, nb, f, i, j, r, pair_weight(nb.kernel, r))
}

/// [`pair_coefficient`] with the pair's Brookshaw weight `w = F_ij` given (a pass that shares it
/// with another operator computes it once; the second-order form does not use it).
#[inline]
pub fn pair_coefficient_weighted<const D: usize>(
    scheme: HeatScheme,
    nb: &Neighborhood<D>,
    f: &ThermalFields,
    i: usize,
    j: usize,
    r: f64,
    w: f64,
) -> f64 {
    let (rho_i, rho_j) = (f.density[i], f.density[j]);
    let v_j = f.mass[j] / rho_j;
    let air_pair = f.kind[i] == Kind::Air && f.kind[j] == Kind::Air;
    let scheme = if air_pair {
        scheme
    } else {
        HeatScheme::ClearyMonaghan
    };
    match scheme {
        HeatScheme::Eq10 => {
            let alpha_i = f.conductivity[i] / (rho_i * f.heat_capacity[i]);
            // (T_i - T_j) F_ij = c_ij (T_j - T_i) with c_ij = -F_ij (...).
            -alpha_i * v_j * 4.0 * rho_i / (rho_i + rho_j) * w
        }
        HeatScheme::ClearyMonaghan => {
            let (k_i, k_j) = (f.conductivity[i], f.conductivity[j]);
            let k_mean = if k_i + k_j > 0.0 {
                4.0 * k_i * k_j / (k_i + k_j)
            } else {
                0.0
            };
            -v_j * k_mean * w / (rho_i * f.heat_capacity[i])
        }
        HeatScheme::SecondOrder => {
            let alpha_i = f.conductivity[i] / (rho_i * f.heat_capacity[i]);
            if r > 0.0 {
                alpha_i * v_j * nb.kernel.laplacian(r)
            } else {
                0.0
            }
        }
    }
}

/// `dT/dt` of every particle into `rate`; returns the Gershgorin bound `max_i Σ_j |c_ij|` (1/s),
/// with the Eq. 11 ambient coupling `c̄_d g_i` of air particles added to their row when `ambient`
/// is given. Particles for which `active(i)` is false get rate 0 (fixed-temperature particles).
pub fn conduction_rate<const D: usize>(
    scheme: HeatScheme,
    nb: &Neighborhood<D>,
    fields: &ThermalFields,
    active: impl Fn(usize) -> bool + Sync,
    ambient: Option<&ambient::AmbientTerm>,
    rate: &mut [f64],
) -> f64 {
    rate.par_iter_mut()
        .enumerate()
        .map(|(i, out)| {
            if !active(i) {
                *out = 0.0;
                return 0.0;
            }
            let mut acc = Row::start(fields, i);
            nb.for_each_kernel(i, |j, _, r, k| {
                acc.add(scheme, nb, fields, i, j, r, k.weight)
            });
            let (sum, row) = acc.finish(fields, i, ambient);
            *out = sum;
            row
        })
        .reduce(|| 0.0, f64::max)
}

/// One particle's row of the conduction sum, accumulated pair by pair in the list's order: the
/// rate `Σ_j c_ij (T_j − T_i)` and the row's bound `Σ_j |c_ij|` (what [`conduction_rate`] and the
/// fused transport pass, `physics::transport`, both accumulate, so that both give the same bits).
#[derive(Clone, Copy, Debug)]
pub struct Row {
    t_i: f64,
    sum: f64,
    row: f64,
}

impl Row {
    /// An empty row of particle `i`.
    #[inline]
    pub fn start(f: &ThermalFields, i: usize) -> Self {
        Row {
            t_i: f.temperature[i],
            sum: 0.0,
            row: 0.0,
        }
    }

    /// Adds pair `(i, j)` at distance `r` with Brookshaw weight `w`.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn add<const D: usize>(
        &mut self,
        scheme: HeatScheme,
        nb: &Neighborhood<D>,
        f: &ThermalFields,
        i: usize,
        j: usize,
        r: f64,
        w: f64,
    ) {
        let c = pair_coefficient_weighted(scheme, nb, f, i, j, r, w);
        self.sum += c * (f.temperature[j] - self.t_i);
        self.row += c.abs();
    }

    /// The rate and the row's bound, with the Eq. 11 ambient coupling `c̄_d g_i` of an air
    /// particle added where `ambient` is given.
    #[inline]
    pub fn finish(
        mut self,
        f: &ThermalFields,
        i: usize,
        ambient: Option<&ambient::AmbientTerm>,
    ) -> (f64, f64) {
        if let Some(amb) = ambient
            && f.kind[i] == Kind::Air
        {
            let g = amb.coupling[i];
            if g > 0.0 {
                let c_bar = amb.model.conductivity / (f.density[i] * f.heat_capacity[i]);
                self.sum += c_bar * g * (amb.model.temperature_at(amb.time_s) - self.t_i);
                self.row += c_bar * g;
            }
        }
        (self.sum, self.row)
    }
}

pub mod ambient;
pub mod face;
pub mod implicit;
pub mod matrix;
