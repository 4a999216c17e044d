//! Weakly compressible SPH (Monaghan 1994; Becker & Teschner 2007): summation density, the Tait
//! equation of state, symmetric pressure forces, Morris et al. 1997 laminar viscosity, gravity (in
//! full or in the Boussinesq form) and the buoyancy of Eq. 2.
//!
//! **Walls** are several layers of fixed particles on the fluid's lattice. Each wall particle `b`
//! near air is a fixed *fluid* particle (the dynamic boundary particles of Crespo et al. 2007, with
//! summation density): it carries the fluid mass `M_b = ρ_w,b V` (`V` the lattice volume the kernel
//! sees, [`crate::kernel::Kernel::lattice_volume`]), has its own summation density `ρ_b` and the
//! pressure of the equation of state, and the pressure force between air `i` and wall `b` is the
//! same symmetric pair force as between two air particles. The whole scheme is then the gradient
//! of one energy `Σ m u(ρ)` (`du/dρ = p/ρ²`, walls included), so it conserves energy, and it is
//! consistent: a uniform pressure exerts no net force next to a wall. The mirrored-pressure wall
//! used before (`p_b = p_i`, Adami et al. 2012's idea without its extrapolation) is consistent but
//! not the gradient of any energy, and it pumped energy into air at rest (`docs/numerics.md`,
//! "Walls").
//!
//! The wall's rest density `ρ_w,b` is the Shepard average of the rest density of the air around it
//! (Eq. 1 at each air particle's temperature, or the Boussinesq reference), so warm air at rest
//! against a cold wall is at rest density on both sides and feels no wall-normal force. Its velocity
//! for the viscous term is the no-slip extrapolation through the wall's face (a wall at rest):
//! `v_b = −ṽ_b d_b / d̄_b`, `ṽ_b` and `d̄_b` the Shepard averages of the air velocities around it
//! and of their heights above the face, `d_b` its depth below the face. That continues any linear
//! profile with zero velocity at the face exactly; Adami et al. 2012's `v_b = −ṽ_b` mirrors about
//! the air's mean position instead, which moves the no-slip point into the air (the cavity's
//! velocities were 22 % low with it at 20 particles across). Without a face (a solid no air block
//! touches), `v_b = −ṽ_b`.
//!
//! **Deficient wall layers.** A wall is a few layers thick, so the kernel of a particle in its
//! outer layers reaches past the last layer and its summation density is low (0.7 % in the second
//! of three layers at `h = 1.3 Δx` in 3D, where air next to the wall still sees it; more at
//! corners), and with its pressure clamped at zero such a layer did not push back when air pressed
//! on it (the default scene lost a particle into the mirror's corner that way). Each wall particle
//! carries the fraction of the initial lattice's kernel sum it lacks, [`wall_deficit`], and counts
//! it at its own rest density: every wall particle next to air at rest then reads exactly its rest
//! density and responds to compression like the first layer. The optional background pressure
//! ([`TaitEos::background`]) needs it too: a deficient layer at `p_bg` less its deficit would pull
//! air at rest.

use std::borrow::Cow;

use rayon::prelude::*;

use super::convection::ConvectionModel;
use super::heat::face::FacePlane;
use super::{Neighborhood, PairKernel};
use crate::particles::{Kind, Vector};

/// How gravity enters the momentum equation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BodyForce {
    /// The paper's form: gravity `g` in full, and Eq. 1's `ρ0(T)` as each particle's rest density
    /// in the equation of state, so buoyancy arises from the pressure field. Air at rest is
    /// stratified by `g H / c²`, which the sound-speed rule must keep small.
    FullGravity,
    /// The hydrostatic part removed (Boussinesq): every air particle's rest density is the
    /// reference `ρ_ref = ρ0(T_ref)` and the body force is `g (ρ0(T)/ρ_ref − 1)`, Eq. 1's density
    /// contrast, `≈ −g β (T − T_ref)` with `β = σ_ρ/(1 + σ_ρ T_ref)`. Air at rest is not
    /// stratified, so `c` need only exceed the flow speed.
    Boussinesq {
        /// `ρ_ref`, kg/m³.
        reference_density: f64,
    },
}

/// Body forces, material constants and wall treatment of the flow passes.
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
    /// Smoothing length `h` of the artificial viscosity and the regulariser `η² = 0.01 h²`, m:
    /// the kernel's, whose `h` the viscous term's Brookshaw weight takes (the passes assert it).
    pub smoothing_length: f64,
    /// Eq. 1–2: the rest density `ρ0(T)` and the buoyancy.
    pub convection: ConvectionModel,
    /// Gravity in full or in the Boussinesq form.
    pub body_force: BodyForce,
    /// The volume `V` a lattice particle stands for (the walls' fluid mass is `ρ_w V`), m^D.
    pub lattice_volume: f64,
    /// Whether walls hold the air by the no-slip viscous term (else they are free-slip).
    pub no_slip: bool,
}

/// The rest density the equation of state compares air at `t` °C with: Eq. 1's `ρ0(T)` in the
/// full-gravity form, the reference in the Boussinesq form.
#[inline]
pub fn rest_density(body_force: &BodyForce, convection: &ConvectionModel, t: f64) -> f64 {
    match *body_force {
        BodyForce::FullGravity => convection.rest_density_at(t),
        BodyForce::Boussinesq { reference_density } => reference_density,
    }
}

/// The density variation the compressibility guard measures: `|ρ/ρ_rest − 1|`, or with
/// `compression_only` (a free surface, deficient by construction) `max(ρ/ρ_rest − 1, 0)`.
#[inline]
pub fn density_variation(density: f64, rest: f64, compression_only: bool) -> f64 {
    let d = density / rest - 1.0;
    if compression_only {
        d.max(0.0)
    } else {
        d.abs()
    }
}

impl<const D: usize> MomentumParams<D> {
    /// [`rest_density`] of this flow at `t` °C.
    #[inline]
    pub fn rest_density_at(&self, t: f64) -> f64 {
        rest_density(&self.body_force, &self.convection, t)
    }

    /// The body acceleration of air at `t` °C: gravity (or its Boussinesq part) and Eq. 2.
    #[inline]
    pub fn body_acceleration(&self, t: f64) -> Vector<D> {
        let g = match self.body_force {
            BodyForce::FullGravity => self.gravity,
            BodyForce::Boussinesq { reference_density } => {
                self.gravity * (self.convection.rest_density_at(t) / reference_density - 1.0)
            }
        };
        g + self.up * self.convection.buoyancy_at(t)
    }
}

/// The floor of the air's mean height above a face in the no-slip extrapolation, in `h`. Air at
/// rest stands about `h` above the face on this average; the weakly compressible runs of the
/// shipped scenes never come below a tenth of it, the implicit solver's (whose walls push with the
/// air's own pressure only) do, and without the floor the mirror blew up at step 765.
pub const MIN_MEAN_HEIGHT_OVER_H: f64 = 0.1;

/// The state of the wall particles the flow passes read, recomputed by every density pass (indexed
/// by particle; entries of air particles are unused).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WallState<const D: usize> {
    /// `ρ_w`, the Shepard average of the surrounding air's rest density, kg/m³.
    pub rest_density: Vec<f64>,
    /// `ρ_b`, the wall particle's summation density as a fluid particle, kg/m³.
    pub density: Vec<f64>,
    /// `p_b`, the equation of state at `ρ_b` against `ρ_w`, clamped at 0 (a wall that air has
    /// left reads a low density and must not pull), Pa.
    pub pressure: Vec<f64>,
    /// `v_b = −ṽ_b d_b/d̄_b`, the no-slip extrapolation of the surrounding air's velocity, m/s.
    pub velocity: Vec<Vector<D>>,
}

/// The fraction of the initial lattice's kernel sum `1 − V Σ_j W_bj` (`j` over every particle,
/// `b` included) each solid particle lacks in `nb`, indexed by particle id (0 for air and for
/// solids with full support). Computed once from the scene's initial lattice (walls never move),
/// it is what the outer layers of a finite wall miss (see the module documentation).
pub fn wall_deficit<const D: usize>(
    nb: &Neighborhood<D>,
    kind: &[Kind],
    id: &[u32],
    lattice_volume: f64,
) -> Vec<f64> {
    let per_particle: Vec<f64> = (0..kind.len())
        .into_par_iter()
        .map(|b| {
            if kind[b] == Kind::Air {
                return 0.0;
            }
            let mut sum = nb.kernel.w(0.0);
            nb.for_each_w(b, |_, _, _, w| sum += w);
            (1.0 - lattice_volume * sum).max(0.0)
        })
        .collect();
    let mut out = vec![0.0; kind.len()];
    for (b, d) in per_particle.into_iter().enumerate() {
        out[id[b] as usize] = d;
    }
    out
}

/// The wall particles' fluid state from the air around them (see the module documentation). A
/// wall particle with no air in reach gets its own temperature's rest density, zero pressure and
/// zero velocity; no air particle reads it.
#[allow(clippy::too_many_arguments)]
pub fn wall_state<const D: usize>(
    nb: &Neighborhood<D>,
    kind: &[Kind],
    id: &[u32],
    faces: &crate::particles::PerSolid<FacePlane>,
    deficit: &[f64],
    mass: &[f64],
    temperature: &[f64],
    velocity: &[Vector<D>],
    params: &MomentumParams<D>,
    eos: &TaitEos,
    out: &mut WallState<D>,
) {
    let n = kind.len();
    out.rest_density.resize(n, 0.0);
    out.density.resize(n, 0.0);
    out.pressure.resize(n, 0.0);
    out.velocity.resize(n, Vector::zeros());
    let v = params.lattice_volume;
    let w0 = nb.kernel.w(0.0);
    let h = params.smoothing_length;
    (
        &mut out.rest_density,
        &mut out.density,
        &mut out.pressure,
        &mut out.velocity,
    )
        .into_par_iter()
        .enumerate()
        .for_each(|(b, (rest, rho, p, vel))| {
            if kind[b] == Kind::Air {
                (*rest, *rho, *p, *vel) = (0.0, 0.0, 0.0, Vector::zeros());
                return;
            }
            let (mut w_air, mut rest_sum, mut m_air, mut w_wall) = (0.0, 0.0, 0.0, w0);
            let mut v_sum = Vector::<D>::zeros();
            let face = faces.get(id[b]);
            let mut h_sum = 0.0;
            nb.for_each_w(b, |j, r_bj, _, w| {
                if kind[j] == Kind::Air {
                    w_air += w;
                    rest_sum += w * params.rest_density_at(temperature[j]);
                    m_air += w * mass[j];
                    v_sum += velocity[j] * w;
                    if let Some(f) = face {
                        h_sum += w * f.height(nb.position[b][f.axis] - r_bj[f.axis]);
                    }
                } else {
                    w_wall += w;
                }
            });
            if w_air > 0.0 {
                *rest = rest_sum / w_air;
                // Wall neighbours, and the lattice this particle's kernel misses past the wall's
                // last layer, count at its own rest density: walls do not move, so their part of
                // ρ_b is a constant and any choice keeps the energy structure; this one makes a wall
                // next to air at rest read exactly its rest density.
                let missing = deficit.get(id[b] as usize).copied().unwrap_or(0.0);
                *rho = m_air + *rest * (v * w_wall + missing);
                *p = eos.pressure(*rho, *rest).max(0.0);
                // Through the face when there is one (and the air's mean lies above it). The
                // air's mean height is floored at `MIN_MEAN_HEIGHT_OVER_H · h`: air pressed onto
                // the face would otherwise make the extrapolation, and the viscous force, grow
                // without bound (the implicit solver's walls let air that close).
                let scale = match face {
                    Some(f) if h_sum > 0.0 => {
                        let mean_height = (h_sum / w_air).max(MIN_MEAN_HEIGHT_OVER_H * h);
                        (-f.height(nb.position[b][f.axis])).max(0.0) / mean_height
                    }
                    _ => 1.0,
                };
                *vel = -v_sum * (scale / w_air);
            } else {
                *rest = params.rest_density_at(temperature[b]);
                (*rho, *p, *vel) = (*rest, 0.0, Vector::zeros());
            }
        });
}

/// Each particle's mass as a neighbour in the summation density: its own for air, `Ψ_b = ρ_w,b V`
/// (its share of the air's density) for a wall. Found once per particle, so that a walk of the
/// pairs reads one array and not the kind and one of two others at each pair (the summation
/// density, and the implicit solve's sweeps, `super::iisph`).
pub fn neighbour_masses(
    kind: &[Kind],
    mass: &[f64],
    wall_rest: &[f64],
    lattice_volume: f64,
) -> Vec<f64> {
    (0..kind.len())
        .into_par_iter()
        .map(|j| {
            if kind[j] == Kind::Air {
                mass[j]
            } else {
                wall_rest[j] * lattice_volume
            }
        })
        .collect()
}

/// Summation density of the air particles into `out`:
/// `ρ_i = Σ_{air j, i included} m_j W_ij + Σ_{wall b} ρ_w,b V W_ib`, with the walls' rest densities
/// `wall_rest` (from [`wall_state`]) and the lattice volume `lattice_volume`; solids copy their
/// (material) density from `density` to `out`.
pub fn summation_density<const D: usize>(
    nb: &Neighborhood<D>,
    kind: &[Kind],
    mass: &[f64],
    wall_rest: &[f64],
    lattice_volume: f64,
    density: &[f64],
    out: &mut [f64],
) {
    let w0 = nb.kernel.w(0.0);
    let neighbour_mass = neighbour_masses(kind, mass, wall_rest, lattice_volume);
    out.par_iter_mut().enumerate().for_each(|(i, rho)| {
        if kind[i] != Kind::Air {
            *rho = density[i];
            return;
        }
        let mut sum = mass[i] * w0;
        nb.for_each_w(i, |j, _, _, w| sum += neighbour_mass[j] * w);
        *rho = sum;
    });
}

/// The Tait equation of state with a temperature-dependent rest density (Eq. 1) and a background
/// pressure, `p = B ((ρ / ρ0(T))^γ - 1) + p_bg`, `B = ρ0 c² / γ`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaitEos {
    /// Numerical sound speed `c` of the weakly compressible air, m/s, setting the stiffness
    /// `B = ρ0 c²/γ` (a model parameter, not the physical speed of sound).
    pub sound_speed: f64,
    /// Tait exponent `γ` (dimensionless).
    pub exponent: f64,
    /// Whether pressure is clamped at 0. A free surface needs it (summation density is deficient
    /// there, and tension would make particles clump, as in SPlisHSPlasH's WCSPH); air filling a
    /// closed box does not, and there the clamp would leave expanded air with no restoring force.
    pub clamp_negative: bool,
    /// Background pressure `p_bg`, Pa, added to every pressure. It keeps air in compression and
    /// keeps the energy structure, but on a disordered particle set it stiffens the flow
    /// (`docs/flow.md`), so scenes default to 0.
    pub background: f64,
}

impl TaitEos {
    /// Pressure `B ((ρ/ρ0)^γ - 1) + p_bg` (clamped at 0 when the state says so) of air at
    /// `density` with rest density `rest_density` (both kg/m³), Pa.
    #[inline]
    pub fn pressure(&self, density: f64, rest_density: f64) -> f64 {
        let b = rest_density * self.sound_speed * self.sound_speed / self.exponent;
        let p = b * ((density / rest_density).powf(self.exponent) - 1.0) + self.background;
        if self.clamp_negative { p.max(0.0) } else { p }
    }
}

/// Pressure of every air particle from its density and temperature (solids: 0; the walls' own
/// pressure is in [`WallState`]).
pub fn equation_of_state<const D: usize>(
    kind: &[Kind],
    density: &[f64],
    temperature: &[f64],
    eos: &TaitEos,
    params: &MomentumParams<D>,
    pressure: &mut [f64],
) {
    pressure.par_iter_mut().enumerate().for_each(|(i, p)| {
        *p = if kind[i] == Kind::Air {
            eos.pressure(density[i], params.rest_density_at(temperature[i]))
        } else {
            0.0
        };
    });
}

/// Acceleration of every air particle (solids: zero):
/// `a_i = -Σ_air m_j (p_i/ρ_i² + p_j/ρ_j²) ∇W_ij - Σ_wall M_b (p_i/ρ_i² + p_b/ρ_b²) ∇W_ib`
///       `+ Σ_{air, wall} m_j ν (ρ_i+ρ_j)/(ρ_i ρ_j) F_ij v_ij - Σ_air m_j Π_ij ∇W_ij + b(T_i)`,
/// with `M_b = ρ_w,b V`, the walls' density, pressure and velocity from [`wall_state`] (the wall
/// viscous term only when `no_slip`), `F_ij = r W'/(r² + η²)`, Monaghan 1992 (Annu. Rev. Astron.
/// Astrophys. 30, 543) artificial viscosity `Π_ij = -α c h (v_ij·r_ij) / (ρ̄_ij (r² + η²))` for
/// approaching air pairs (`v_ij·r_ij < 0`), else 0, and `b` the body acceleration
/// ([`MomentumParams::body_acceleration`]). The air–air terms are antisymmetric in (i, j), so
/// momentum is conserved to round-off without walls. `pressure: None` leaves the pressure terms
/// out: the viscous, artificial-viscosity and body accelerations an implicit pressure solver
/// starts from ([`super::iisph`]).
#[allow(clippy::too_many_arguments)]
pub fn momentum<const D: usize>(
    nb: &Neighborhood<D>,
    kind: &[Kind],
    mass: &[f64],
    density: &[f64],
    pressure: Option<&[f64]>,
    velocity: &[Vector<D>],
    temperature: &[f64],
    wall: &WallState<D>,
    params: &MomentumParams<D>,
    acceleration: &mut [Vector<D>],
) {
    let sum = MomentumSum::new(
        (kind, mass, density, velocity, temperature),
        pressure,
        wall,
        params,
    );
    let h = nb.kernel.smoothing_length();
    assert_eq!(h, params.smoothing_length, "the flow's h is the kernel's");
    acceleration.par_iter_mut().enumerate().for_each(|(i, a)| {
        let Some(mut row) = sum.start(i) else {
            *a = Vector::zeros();
            return;
        };
        nb.for_each_kernel(i, |j, r_ij, r, k| sum.add(&mut row, j, r_ij, r, k));
        *a = sum.finish(row, i);
    });
}

/// The kind, mass, density, velocity and temperature the momentum sums read.
pub type MomentumFields<'a, const D: usize> =
    (&'a [Kind], &'a [f64], &'a [f64], &'a [Vector<D>], &'a [f64]);

/// The sum of [`momentum`], pair by pair: what it reads and its constants. [`momentum`] walks the
/// pairs with it, and so does the walk that fuses the flow with the heat and vapour transport
/// ([`super::transport::forces_and_transport_rates`]), which hands it the same pair kernel
/// ([`PairKernel`]: the gradient's factor and the Brookshaw weight the transport rows take).
pub struct MomentumSum<'a, const D: usize> {
    fields: MomentumFields<'a, D>,
    /// The walls' `ρ_w`, `ρ_b` and `v_b` ([`WallState`]), held as slices (and the pressure terms
    /// below as a `Cow`) so that [`MomentumSum::prefix`] can cut or borrow them.
    wall: (&'a [f64], &'a [f64], &'a [Vector<D>]),
    params: &'a MomentumParams<D>,
    /// `α c h` of the artificial viscosity.
    av: f64,
    /// `η² = 0.01 h²`.
    eta2: f64,
    /// Each particle's [`MomentumSum::pressure_term`], found once for all its pairs (`None`
    /// without the pressure terms): on Part A's 100k scene the force pass alone took 41–50 ms
    /// against 52–58 ms dividing at each pair (criterion, three runs of each build interleaved on
    /// two cores; 1.19–1.39 times the density pass against 1.64–2.02).
    pressure_terms: Option<Cow<'a, [f64]>>,
}

/// One air particle's momentum sum so far.
pub struct MomentumRow<const D: usize> {
    /// `p_i/ρ_i²` (0 without the pressure terms).
    pi: f64,
    /// The density and velocity of `i`.
    rho_i: f64,
    v_i: Vector<D>,
    acc: Vector<D>,
}

impl<'a, const D: usize> MomentumSum<'a, D> {
    /// The sum over `fields`, with the pressure terms where `pressure` is given.
    pub fn new(
        fields: MomentumFields<'a, D>,
        pressure: Option<&'a [f64]>,
        wall: &'a WallState<D>,
        params: &'a MomentumParams<D>,
    ) -> Self {
        let h = params.smoothing_length;
        let pressure_terms = pressure.map(|p| {
            (0..fields.0.len())
                .into_par_iter()
                .map(|j| Self::pressure_term(fields, p, wall, j))
                .collect::<Vec<_>>()
                .into()
        });
        MomentumSum {
            fields,
            pressure_terms,
            wall: (&wall.rest_density, &wall.density, &wall.velocity),
            params,
            av: params.artificial_viscosity * params.sound_speed * h,
            eta2: super::brookshaw::ETA2_OVER_H2 * h * h,
        }
    }

    /// The same sum with every field cut to its first `n` particles, as
    /// [`super::heat::ThermalFields::prefix`].
    ///
    /// # Panics
    /// If a particle field or the pressure terms have fewer than `n` entries.
    #[inline]
    pub fn prefix(&self, n: usize) -> MomentumSum<'_, D> {
        let (kind, mass, density, velocity, temperature) = self.fields;
        // The walls' arrays are read for solid neighbours alone, and a caller without walls may
        // give them empty: they are cut only where they reach `n`.
        fn cut<T>(x: &[T], n: usize) -> &[T] {
            x.get(..n).unwrap_or(x)
        }
        let (rest, rho_b, v_b) = self.wall;
        MomentumSum {
            fields: (
                &kind[..n],
                &mass[..n],
                &density[..n],
                &velocity[..n],
                &temperature[..n],
            ),
            wall: (cut(rest, n), cut(rho_b, n), cut(v_b, n)),
            params: self.params,
            av: self.av,
            eta2: self.eta2,
            pressure_terms: self.pressure_terms.as_ref().map(|t| Cow::Borrowed(&t[..n])),
        }
    }

    /// The smoothing length of the artificial viscosity's `η²` (the kernel's, which the
    /// Brookshaw weight a caller hands [`MomentumSum::add`] takes).
    pub fn smoothing_length(&self) -> f64 {
        self.params.smoothing_length
    }

    /// An empty row for air particle `i`; `None` for a solid, which does not move.
    #[inline]
    pub fn start(&self, i: usize) -> Option<MomentumRow<D>> {
        let (kind, _, density, velocity, _) = self.fields;
        (kind[i] == Kind::Air).then(|| MomentumRow {
            pi: self.pressure_terms.as_ref().map_or(0.0, |t| t[i]),
            rho_i: density[i],
            v_i: velocity[i],
            acc: Vector::zeros(),
        })
    }

    /// `p_j/ρ_j²` of particle `j`, air (its pressure `p`) or wall, in the pressure term.
    fn pressure_term(fields: MomentumFields<D>, p: &[f64], wall: &WallState<D>, j: usize) -> f64 {
        let (kind, _, density, _, _) = fields;
        let (p_j, rho_j) = if kind[j] == Kind::Air {
            (p[j], density[j])
        } else {
            (wall.pressure[j], wall.density[j])
        };
        p_j / (rho_j * rho_j)
    }

    /// Adds neighbour `j` at `r_ij = x_i − x_j`, `r = |r_ij|`, with the pair's kernel `k` (its
    /// gradient's factor and Brookshaw weight).
    #[inline]
    pub fn add(&self, row: &mut MomentumRow<D>, j: usize, r_ij: Vector<D>, r: f64, k: PairKernel) {
        let (kind, mass, density, velocity, _) = self.fields;
        let ((wall_rest, wall_density, wall_velocity), params) = (self.wall, self.params);
        let (grad, w) = (r_ij * k.grad, k.weight);
        let air = kind[j] == Kind::Air;
        let (m_j, rho_j, v_j) = if air {
            (mass[j], density[j], velocity[j])
        } else {
            (
                wall_rest[j] * params.lattice_volume,
                wall_density[j],
                wall_velocity[j],
            )
        };
        if let Some(terms) = &self.pressure_terms {
            row.acc -= grad * (m_j * (row.pi + terms[j]));
        }
        let v_ij = row.v_i - v_j;
        if params.viscosity > 0.0 && (air || params.no_slip) {
            let coef = m_j * params.viscosity * (row.rho_i + rho_j) / (row.rho_i * rho_j);
            row.acc += v_ij * (coef * w);
        }
        if self.av > 0.0 && air {
            let vr = v_ij.dot(&r_ij);
            if vr < 0.0 {
                let pi_ij = -self.av * vr / (0.5 * (row.rho_i + rho_j) * (r * r + self.eta2));
                row.acc -= grad * (m_j * pi_ij);
            }
        }
    }

    /// The acceleration of `i`: the pair sum and the body acceleration.
    #[inline]
    pub fn finish(&self, row: MomentumRow<D>, i: usize) -> Vector<D> {
        row.acc + self.params.body_acceleration(self.fields.4[i])
    }
}
