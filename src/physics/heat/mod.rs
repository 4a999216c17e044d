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

impl ThermalFields<'_> {
    /// The same fields cut to their first `n` particles (each field is `n` long where a pass
    /// reads them). A walk that indexes only cut fields, and the positions and its own arrays
    /// cut alike, has every neighbour index checked against the one length `n`, once a pair
    /// rather than once a field read (`physics::transport` measures it).
    ///
    /// # Panics
    /// If a field has fewer than `n` entries.
    #[inline]
    pub fn prefix(&self, n: usize) -> Self {
        ThermalFields {
            kind: &self.kind[..n],
            mass: &self.mass[..n],
            density: &self.density[..n],
            heat_capacity: &self.heat_capacity[..n],
            conductivity: &self.conductivity[..n],
            temperature: &self.temperature[..n],
        }
    }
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
    RowConstants::of(f, i).pair(scheme, nb, f, j, r)
}

/// `V_j = m_j/ρ_j`, the volume a neighbour's term weighs by. A walk that reads it from several
/// rows divides it out once per particle ([`crate::physics::transport`]).
#[inline]
pub fn volume(f: &ThermalFields, j: usize) -> f64 {
    f.mass[j] / f.density[j]
}

/// The harmonic mean `4 k_i k_j/(k_i + k_j)` of Cleary & Monaghan's exchange (0 where both
/// conductivities vanish).
#[inline]
fn harmonic_conductivity(k_i: f64, k_j: f64) -> f64 {
    if k_i + k_j > 0.0 {
        4.0 * k_i * k_j / (k_i + k_j)
    } else {
        0.0
    }
}

/// What the coefficients of a row read of its own particle `i`, found once per row: the
/// divisions that depend on `i` alone, and the harmonic mean with a neighbour of the same
/// conductivity (air's, in most pairs). A pair then divides only by what depends on `j`: on Part
/// A's scene the force pass, whose walk carries the conduction, was bound by the divider.
/// The same operations on the same operands as dividing pair by pair: the same bits.
#[derive(Clone, Copy, Debug)]
pub struct RowConstants {
    air: bool,
    /// `ρ_i`.
    rho: f64,
    /// `ρ_i c_i`.
    rho_c: f64,
    /// `α_i = k_i/(ρ_i c_i)`.
    alpha: f64,
    /// `k_i`.
    k: f64,
    /// [`harmonic_conductivity`]`(k_i, k_i)`.
    k_same: f64,
}

impl RowConstants {
    /// The row constants of particle `i`.
    #[inline]
    pub fn of(f: &ThermalFields, i: usize) -> Self {
        let (rho, k) = (f.density[i], f.conductivity[i]);
        let rho_c = rho * f.heat_capacity[i];
        RowConstants {
            air: f.kind[i] == Kind::Air,
            rho,
            rho_c,
            alpha: k / rho_c,
            k,
            k_same: harmonic_conductivity(k, k),
        }
    }

    /// [`pair_coefficient`] of `i` and `j` at distance `r`: for a caller that walks one row's
    /// pairs (the row's constants found once).
    #[inline]
    pub fn pair<const D: usize>(
        &self,
        scheme: HeatScheme,
        nb: &Neighborhood<D>,
        f: &ThermalFields,
        j: usize,
        r: f64,
    ) -> f64 {
        self.coefficient(scheme, nb, f, j, volume(f, j), r, pair_weight(nb.kernel, r))
    }

    /// [`pair_coefficient`] of `i` and `j` at distance `r`, with the neighbour's volume `v_j`
    /// ([`volume`]) and the pair's Brookshaw weight `w = F_ij` given (a walk that shares them
    /// with other rows computes each once; the second-order form does not use `w`).
    // Always inlined: the fused walk of the pairs (`physics::transport`) is bound by its pairs'
    // arithmetic, and a call a pair there cost more than the rest of the change that added the
    // second caller (measured with the kept coefficients' pass).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn coefficient<const D: usize>(
        &self,
        scheme: HeatScheme,
        nb: &Neighborhood<D>,
        f: &ThermalFields,
        j: usize,
        v_j: f64,
        r: f64,
        w: f64,
    ) -> f64 {
        let scheme = if self.air && f.kind[j] == Kind::Air {
            scheme
        } else {
            HeatScheme::ClearyMonaghan
        };
        match scheme {
            // (T_i - T_j) F_ij = c_ij (T_j - T_i) with c_ij = -F_ij (...).
            HeatScheme::Eq10 => -self.alpha * v_j * 4.0 * self.rho / (self.rho + f.density[j]) * w,
            HeatScheme::ClearyMonaghan => {
                let k_j = f.conductivity[j];
                // A function of (k_i, k_j) alone: equal conductivities give the same bits.
                let k_mean = if k_j == self.k {
                    self.k_same
                } else {
                    harmonic_conductivity(self.k, k_j)
                };
                -v_j * k_mean * w / self.rho_c
            }
            HeatScheme::SecondOrder => {
                if r > 0.0 {
                    self.alpha * v_j * nb.kernel.laplacian(r)
                } else {
                    0.0
                }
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
                acc.add(scheme, nb, fields, j, volume(fields, j), r, k.weight);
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
    own: RowConstants,
    t_i: f64,
    sum: f64,
    row: f64,
}

impl Row {
    /// An empty row of particle `i`.
    #[inline]
    pub fn start(f: &ThermalFields, i: usize) -> Self {
        Row {
            own: RowConstants::of(f, i),
            t_i: f.temperature[i],
            sum: 0.0,
            row: 0.0,
        }
    }

    /// Adds neighbour `j` at distance `r`, with its volume `v_j` ([`volume`]) and the pair's
    /// Brookshaw weight `w`.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn add<const D: usize>(
        &mut self,
        scheme: HeatScheme,
        nb: &Neighborhood<D>,
        f: &ThermalFields,
        j: usize,
        v_j: f64,
        r: f64,
        w: f64,
    ) {
        let c = self.own.coefficient(scheme, nb, f, j, v_j, r, w);
        self.add_coefficient(c, f.temperature[j]);
    }

    /// Adds a neighbour whose pair coefficient `c_ij` ([`RowConstants::coefficient`]) is known,
    /// at temperature `t_j`: what [`Row::add`] adds once it has found `c_ij`, so that a sweep over
    /// coefficients kept from an earlier walk (`physics::transport::KeptCoefficients`) gives the
    /// same bits.
    #[inline]
    pub fn add_coefficient(&mut self, c: f64, t_j: f64) {
        self.sum += c * (t_j - self.t_i);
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
                let c_bar = amb.model.conductivity / self.own.rho_c;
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
