//! Heat and vapour transport in one pass over the pairs, and with them the flow's momentum sum:
//! each particle's conduction row ([`heat::Row`]), vapour row ([`humidity::VapourRow`]) and,
//! where the walk carries the flow, momentum row ([`MomentumSum`]) accumulated in the same
//! walk of its neighbours, the pair's distance, kernel gradient and Brookshaw weight `F_ij`
//! computed once for all ([`super::PairKernel`]). Each row is the one [`heat::conduction_rate`],
//! [`humidity::vapour_rate`] or [`super::fluid::momentum`] accumulates, pair by pair in the same order,
//! so the rates, the accelerations and the bounds are the same bits as the passes run apart
//! (`tests/transport.rs`). On Part A's 100k scene the walk costs about 13 ms and the weight 20 ms
//! of each pass's 50 (measured on two cores), which the fused pass spends once; walking the flow
//! too, the force, heat and humidity passes of a step took 149–161 ms against 208–209 ms apart
//! (`benches/part_a.rs`, three runs of each build on two cores, interleaved); on a later, faster
//! two-core machine 73–76 ms against 104–122 ms (the force pass alone plus the heat and humidity
//! passes, three runs of each build, interleaved). Finding the geometry of 16 pairs first and
//! then adding their terms, so that the divisions of several pairs could overlap, was no faster
//! there: 72.5 and 79.7 ms for the three passes against 71.1 and 71.0 ms (two runs of each,
//! interleaved). What did pay is computing a batch's square roots and kernels over arrays, in
//! vector registers ([`super::Neighborhood::for_each_with`]), and then dividing out once what
//! depends on one particle alone ([`heat::RowConstants`] per row, the neighbour terms per particle):
//! the three passes 77–110 ms → 66–82 ms on the same scene (`dewsph run`, 20 steps, four runs of
//! each build interleaved on a two-core machine whose speed varied; against the density pass of
//! the same runs, which that change left alone, 3.1–3.4 times it → 2.3–2.4 times). The four
//! divisions a pair has left (the vapour's harmonic-mean density and its `/ρ_i`, the viscous
//! `ρ_i ρ_j`, the conduction's `/ρ_i c_i`) are not what bounds the walk: a build that multiplied
//! instead, wrong but with the same memory traffic, ran the three passes no faster (2.48–2.72
//! times the density pass against 2.48–2.65); once each row read its arrays cut to one length
//! (`Walk::particle`), such a build took the force pass 2.19–2.22 times against 2.34–2.42 (three
//! runs of each, interleaved), about 7 % of that pass, and it changes every result, so it was
//! not made. Each neighbour's mass, density and velocity as the momentum reads them (a wall's or
//! the air's) packed once per particle, so that a pair reads one record and asks no kind, was no
//! faster either (2.37–2.51 against 2.34–2.62).

use rayon::prelude::*;

use super::Neighborhood;
use super::fluid::MomentumSum;
use super::heat::{self, HeatScheme, ThermalFields, ambient::AmbientTerm};
use super::humidity::{self, VapourFields};
use crate::neighbor::BLOCK;
use crate::particles::{Kind, Vector};

/// `dT/dt` of every particle into `heat_rate` (0 where `active(i)` is false) and `dm_v/dt` of
/// every air particle into `vapour_rate` (0 for solids); returns the two Gershgorin bounds,
/// conduction's and the vapour's (1/s), as [`heat::conduction_rate`] and
/// [`humidity::vapour_rate`] (without another term's rows) return them.
///
/// # Panics
/// If `vapour` reads another mass or density than `fields` (the walk divides each neighbour's
/// volume out once for both rows).
#[allow(clippy::too_many_arguments)]
pub fn conduction_and_vapour_rates<const D: usize>(
    scheme: HeatScheme,
    nb: &Neighborhood<D>,
    fields: &ThermalFields,
    active: impl Fn(usize) -> bool + Sync,
    ambient: Option<&AmbientTerm>,
    vapour: &VapourFields<D>,
    heat_rate: &mut [f64],
    vapour_rate: &mut [f64],
) -> (f64, f64) {
    let walk = Walk::new(scheme, nb, fields, ambient, Some(vapour), None);
    heat_rate
        .par_iter_mut()
        .zip(vapour_rate.par_iter_mut())
        .enumerate()
        .map(|(i, (h, v))| {
            let (rates, bounds, _) = walk.particle(i, active(i));
            (*h, *v) = rates;
            bounds
        })
        .reduce(|| (0.0, 0.0), |a, b| (a.0.max(b.0), a.1.max(b.1)))
}

/// Each listed pair's conduction and vapour coefficients `c_ij` as a walk finds them, in the
/// neighbour list's order and blocks. While nothing moves (between the
/// sub-steps of a step's diffusion, `time.max_diffusion_substeps`) the coefficients stay what they
/// were, and the rates of the temperatures and vapour they reach are sums of them over the pairs
/// ([`conduction_and_vapour_rates_kept`]): a sweep that reads 16 bytes a pair instead of finding
/// each pair's image, distance, kernel and coefficients again.
#[derive(Debug, Default)]
pub struct KeptCoefficients {
    blocks: Vec<Vec<[f64; 2]>>,
    /// Whether `blocks` holds the current state's coefficients.
    current: bool,
}

impl KeptCoefficients {
    /// Marks the coefficients stale: the next [`conduction_and_vapour_rates_kept`] finds them
    /// again (the storage is kept).
    pub fn forget(&mut self) {
        self.current = false;
    }

    /// Each pair's coefficients at the current positions, as the walk finds them
    /// ([`heat::RowConstants::coefficient`], [`humidity::VapourRow::coefficient`], each
    /// neighbour's volume divided out once; 0 for a sum a row does not take). Not a second copy
    /// of the walk: the walk's pairs compiled twice, once keeping, slowed the fused force walk by
    /// 3 to 46 % as the compiler inlined its per-pair functions differently
    /// (`docs/performance.md`).
    fn find<const D: usize>(
        &mut self,
        scheme: HeatScheme,
        nb: &Neighborhood<D>,
        fields: &ThermalFields,
        active: &(impl Fn(usize) -> bool + Sync),
        vapour: Option<&VapourFields<D>>,
    ) {
        if let Some(v) = vapour {
            // The vapour rows weigh by the conduction's volumes, as the walk's do.
            assert!(std::ptr::eq(v.mass, fields.mass) && std::ptr::eq(v.density, fields.density));
        }
        let n = fields.kind.len();
        let o = &nb.neighbors.offsets;
        let volume: Vec<f64> = (0..n)
            .into_par_iter()
            .map(|j| heat::volume(fields, j))
            .collect();
        self.blocks.resize_with(n.div_ceil(BLOCK), Vec::new);
        self.blocks
            .par_iter_mut()
            .enumerate()
            .for_each(|(k, coefficients)| {
                let particles = k * BLOCK..((k + 1) * BLOCK).min(n);
                let len = o[particles.end] - o[particles.start];
                coefficients.clear();
                crate::neighbor::reserve(coefficients, len);
                coefficients.resize(len, [0.0; 2]);
                for i in particles {
                    let conducts = active(i);
                    let own = heat::RowConstants::of(fields, i);
                    let row_q = vapour
                        .filter(|v| v.kind[i] == Kind::Air)
                        .map(|v| humidity::VapourRow::start(v, i));
                    if !conducts && row_q.is_none() {
                        continue;
                    }
                    let mut slots = coefficients[nb.neighbors.span(i).1].iter_mut();
                    nb.for_each_kernel(i, |j, _, r, k| {
                        let heat = if conducts {
                            own.coefficient(scheme, nb, fields, j, volume[j], r, k.weight)
                        } else {
                            0.0
                        };
                        let vapour = match (vapour, row_q.as_ref()) {
                            (Some(v), Some(q)) if v.kind[j] == Kind::Air => {
                                q.coefficient(v, j, volume[j], r, k.weight)
                            }
                            _ => 0.0,
                        };
                        if let Some(slot) = slots.next() {
                            *slot = [heat, vapour];
                        }
                    });
                }
            });
        self.current = true;
    }
}

/// [`conduction_and_vapour_rates`] (its vapour where `vapour` is given, else only the conduction,
/// as [`heat::conduction_rate`] gives it) from the pair coefficients in `kept`, found first where
/// they are not the current state's ([`KeptCoefficients::forget`]): each row's sums added in list
/// order from the coefficients the walk would find, so the same bits as the walk
/// (`tests/diffusion_substeps.rs`); returns the two bounds as the walk does.
#[allow(clippy::too_many_arguments)]
pub fn conduction_and_vapour_rates_kept<const D: usize>(
    kept: &mut KeptCoefficients,
    scheme: HeatScheme,
    nb: &Neighborhood<D>,
    fields: &ThermalFields,
    active: impl Fn(usize) -> bool + Sync,
    ambient: Option<&AmbientTerm>,
    vapour: Option<&VapourFields<D>>,
    heat_rate: &mut [f64],
    vapour_rate: &mut [f64],
) -> (f64, f64) {
    if !kept.current {
        kept.find(scheme, nb, fields, &active, vapour);
    }
    let n = fields.kind.len();
    // Each neighbour's specific humidity divided out once, as the walk does.
    let q: Vec<f64> = vapour.map_or_else(Vec::new, |v| {
        (0..n)
            .into_par_iter()
            .map(|j| v.specific_humidity(j))
            .collect()
    });
    let blocks: Vec<Vec<_>> = kept
        .blocks
        .par_iter()
        .enumerate()
        .map(|(k, coefficients)| {
            let particles = k * BLOCK..((k + 1) * BLOCK).min(n);
            particles
                .map(|i| {
                    let conducts = active(i);
                    let mut t = heat::Row::start(fields, i);
                    let mut row_q = vapour
                        .filter(|v| v.kind[i] == Kind::Air)
                        .map(|v| humidity::VapourRow::start(v, i));
                    if conducts || row_q.is_some() {
                        let pairs = nb
                            .neighbors
                            .of(i)
                            .zip(&coefficients[nb.neighbors.span(i).1]);
                        for (j, &[c_heat, c_vapour]) in pairs {
                            let j = j as usize;
                            if conducts {
                                t.add_coefficient(c_heat, fields.temperature[j]);
                            }
                            if let Some(row) = row_q.as_mut() {
                                row.add_coefficient(c_vapour, q[j]);
                            }
                        }
                    }
                    let heat = if conducts {
                        t.finish(fields, i, ambient)
                    } else {
                        (0.0, 0.0)
                    };
                    (heat, row_q.map_or((0.0, 0.0), humidity::VapourRow::finish))
                })
                .collect::<Vec<_>>()
        })
        .collect();
    write_rates(blocks, vapour.is_some(), heat_rate, vapour_rate)
}

/// A row's `(rate, bound)` of the conduction and of the vapour.
type RowRates = ((f64, f64), (f64, f64));

/// The blocks' rates into `heat_rate` (and `vapour_rate` where `vapour`), in particle order;
/// returns the largest of their rows' bounds, conduction's and the vapour's.
fn write_rates(
    blocks: Vec<Vec<RowRates>>,
    vapour: bool,
    heat_rate: &mut [f64],
    vapour_rate: &mut [f64],
) -> (f64, f64) {
    let mut bounds = (0.0f64, 0.0f64);
    for (i, (heat, q)) in blocks.into_iter().flatten().enumerate() {
        heat_rate[i] = heat.0;
        if vapour {
            vapour_rate[i] = q.0;
        }
        bounds = (bounds.0.max(heat.1), bounds.1.max(q.1));
    }
    bounds
}

/// [`conduction_and_vapour_rates`] and the accelerations of [`super::fluid::momentum`] (the sum
/// `momentum` gives) into `acceleration`, in one walk of the pairs; the vapour only where
/// `vapour` is given (else `vapour_rate` is left as it is and its bound is 0).
///
/// # Panics
/// As [`conduction_and_vapour_rates`].
#[allow(clippy::too_many_arguments)]
pub fn forces_and_transport_rates<const D: usize>(
    scheme: HeatScheme,
    nb: &Neighborhood<D>,
    fields: &ThermalFields,
    active: impl Fn(usize) -> bool + Sync,
    ambient: Option<&AmbientTerm>,
    vapour: Option<&VapourFields<D>>,
    momentum: &MomentumSum<D>,
    acceleration: &mut [Vector<D>],
    heat_rate: &mut [f64],
    vapour_rate: &mut [f64],
) -> (f64, f64) {
    assert_eq!(
        nb.kernel.smoothing_length(),
        momentum.smoothing_length(),
        "the flow's h is the kernel's"
    );
    let walk = Walk::new(scheme, nb, fields, ambient, vapour, Some(momentum));
    let fill = |i: usize, a: &mut Vector<D>, h: &mut f64| {
        let (rates, bounds, acc) = walk.particle(i, active(i));
        (*a, *h) = (acc, rates.0);
        (rates.1, bounds)
    };
    let max = |a: (f64, f64), b: (f64, f64)| (a.0.max(b.0), a.1.max(b.1));
    if vapour.is_some() {
        (acceleration, heat_rate, vapour_rate)
            .into_par_iter()
            .enumerate()
            .map(|(i, (a, h, v))| {
                let (q, bounds) = fill(i, a, h);
                *v = q;
                bounds
            })
            .reduce(|| (0.0, 0.0), max)
    } else {
        (acceleration, heat_rate)
            .into_par_iter()
            .enumerate()
            .map(|(i, (a, h))| fill(i, a, h).1)
            .reduce(|| (0.0, 0.0), max)
    }
}

/// What one walk of a particle's neighbours accumulates: its conduction row always (where it
/// conducts), its vapour row where `vapour` is given, its momentum row where `momentum` is.
struct Walk<'a, const D: usize> {
    scheme: HeatScheme,
    nb: &'a Neighborhood<'a, D>,
    fields: &'a ThermalFields<'a>,
    ambient: Option<&'a AmbientTerm<'a>>,
    vapour: Option<&'a VapourFields<'a, D>>,
    momentum: Option<&'a MomentumSum<'a, D>>,
    /// Each particle's terms as a neighbour, divided out once.
    divided: Vec<NeighbourTerms>,
}

/// What the rows' pair terms read of a neighbour `j` that depends on `j` alone and costs a
/// division: found once per particle, not once per pair. On Part A's 100k scene the walk was
/// bound by the divider (about nine divisions a pair, three of them these and a fourth the
/// pressure term, which [`MomentumSum`] keeps per particle itself); each is the expression its
/// row would evaluate, so the sums are the same bits.
#[derive(Clone, Copy, Debug, Default)]
struct NeighbourTerms {
    /// [`heat::volume`].
    volume: f64,
    /// [`VapourFields::specific_humidity`] (0 without the vapour).
    specific_humidity: f64,
}

impl<'a, const D: usize> Walk<'a, D> {
    fn new(
        scheme: HeatScheme,
        nb: &'a Neighborhood<'a, D>,
        fields: &'a ThermalFields<'a>,
        ambient: Option<&'a AmbientTerm<'a>>,
        vapour: Option<&'a VapourFields<'a, D>>,
        momentum: Option<&'a MomentumSum<'a, D>>,
    ) -> Self {
        // The vapour rows weigh by the conduction's volumes: both read the particles' own.
        assert!(
            vapour.is_none_or(|v| {
                std::ptr::eq(v.mass, fields.mass) && std::ptr::eq(v.density, fields.density)
            }),
            "the vapour's mass and density are the conduction's"
        );
        let divided = (0..fields.kind.len())
            .into_par_iter()
            .map(|j| NeighbourTerms {
                volume: heat::volume(fields, j),
                specific_humidity: vapour.map_or(0.0, |v| v.specific_humidity(j)),
            })
            .collect();
        Walk {
            scheme,
            nb,
            fields,
            ambient,
            vapour,
            momentum,
            divided,
        }
    }

    /// Particle `i`'s `(dT/dt, dm_v/dt)`, its two rows' bounds and its acceleration (zero where
    /// the walk carries no flow, or `i` is a solid).
    #[inline]
    fn particle(&self, i: usize, conducts: bool) -> ((f64, f64), (f64, f64), Vector<D>) {
        // Every array the pairs index, cut to the one length `n`: the compiler then checks
        // each neighbour's index against `n` once, not at each of the dozen fields a pair reads
        // (the walls' arrays, read for solid neighbours alone, keep their own checks). The cut
        // is made here, per particle, because the compiler relates only lengths it sees made
        // from the one `n`; slices cut once in `Walk::new` and read back from memory would not
        // be. Part A's 100k scene, `dewsph run`, 20 steps, five runs of each build
        // interleaved: the force pass 2.28–2.61 times the density pass of the same run against
        // 2.51–2.85 (medians 2.35 and 2.73), the same bits. A build that read the fields
        // unchecked was no faster than this (2.42–2.56 against 2.42–2.64, three runs of each).
        // The stand-alone passes are not cut: their conduction pass on the heat-only Fig. 6
        // scenes, 3–5 ms, showed no difference through the machine's noise.
        let divided: &[NeighbourTerms] = &self.divided;
        let n = divided.len();
        let nb = &self.nb.prefix(n);
        let fields = &self.fields.prefix(n);
        let vapour = self
            .vapour
            .filter(|v| v.kind[i] == Kind::Air)
            .map(|v| v.prefix(n));
        let momentum = self.momentum.map(|m| m.prefix(n));
        let mut t = heat::Row::start(fields, i);
        let mut q = vapour.as_ref().map(|v| humidity::VapourRow::start(v, i));
        let mut a = momentum.as_ref().and_then(|m| m.start(i));
        if conducts || q.is_some() || a.is_some() {
            nb.for_each_kernel(i, |j, r_ij, r, k| {
                let d = divided[j];
                if conducts {
                    t.add(self.scheme, nb, fields, j, d.volume, r, k.weight);
                }
                if let (Some(v), Some(q)) = (vapour.as_ref(), q.as_mut()) {
                    q.add(v, j, d.volume, d.specific_humidity, r, k.weight);
                }
                if let (Some(m), Some(a)) = (momentum.as_ref(), a.as_mut()) {
                    m.add(a, j, r_ij, r, k);
                }
            });
        }
        let (heat_rate, heat_row) = if conducts {
            t.finish(fields, i, self.ambient)
        } else {
            (0.0, 0.0)
        };
        let (vapour_rate, vapour_row) = q.map_or((0.0, 0.0), humidity::VapourRow::finish);
        let acc = match (momentum.as_ref(), a) {
            (Some(m), Some(a)) => m.finish(a, i),
            _ => Vector::zeros(),
        };
        ((heat_rate, vapour_rate), (heat_row, vapour_row), acc)
    }
}
