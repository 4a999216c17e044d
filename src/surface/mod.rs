//! The surface: condensation events become a vapour film on an augmented height map, the film
//! clusters into drops, drops run under gravity against Eq. 13's resistance, leave residuals, merge,
//! and are rendered (paper Section 6, Algorithm 1). The module runs alone from a stream of events, so
//! it is tested and benchmarked without particles.
//!
//! Mass is kept in four places only — the film (per cell), running drops, residual drops, and
//! run-off (drops that left the map) — and every transfer moves one `f64` from one to another, so
//! `film + drops + residuals + run-off` equals everything deposited, to round-off
//! ([`SurfaceSim::accounting`]). The rendered height field is derived from them and never feeds
//! back.

pub mod drops;
pub mod fig5;
pub mod geometry;
pub mod height_map;
pub mod render;
pub mod rodrigues;

use nalgebra::Vector3;

use crate::rng::SplitMix;
use drops::{SurfaceDrop, WATER_DENSITY, radius, residual_probability, resistance, segments};
use geometry::Surface;
use height_map::{HeightMap, NO_DROP};

/// How drops decide to move.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MotionModel {
    /// The paper's: weight along the surface against the resistance of Eq. 13.
    Resistance,
    /// The baseline of Chen, Chen & Wong 2013: a drop heavier than `static_mass` kg moves one cell
    /// per step to the one of the three cells below it holding the most water, ties broken by the
    /// cell's affinity (the μ map serves as the affinity map).
    Affinity { static_mass: f64 },
}

/// Parameters of the surface model.
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceParams {
    pub surface: Surface,
    pub motion: MotionModel,
    /// Cells along `u` and `v`.
    pub resolution: (usize, usize),
    /// Film height above which the film around a cell clusters into a drop, m.
    pub film_threshold: f64,
    /// Radius over which an event's mass is spread into the film, m.
    pub spread_radius: f64,
    /// Radius of film gathered into a new drop, m.
    pub cluster_radius: f64,
    /// `P` of Eq. 13, Pa. The paper's atmospheric pressure (101 325 Pa) pins every drop smaller than
    /// about 8 m; an effective pinning pressure of tens of Pa lets millimetre drops run.
    pub resistance_pressure: f64,
    /// Range of the per-cell `μ` (inside [0, 1]).
    pub mu_range: (f64, f64),
    /// `τ_max` of the residual probability, s.
    pub residual_max_interval: f64,
    /// Fraction of a running drop's mass left as a residual.
    pub residual_fraction: f64,
    /// Hemispheres per drop in the radius formula.
    pub hemispheres: f64,
    /// Gravity, m/s² (world frame).
    pub gravity: Vector3<f64>,
    pub seed: u64,
}

/// Where the condensed water is, kg.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Accounting {
    pub deposited: f64,
    pub film: f64,
    pub drops: f64,
    pub residuals: f64,
    pub run_off: f64,
    /// Events that fell off the map (their mass is counted as run-off too).
    pub missed: f64,
}

/// Work counters of the last step, for benches and summaries.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepCounters {
    pub new_drops: usize,
    pub merges: usize,
    pub residuals: usize,
    pub left_map: usize,
    /// Painting passes of the id map (1 when nothing merged).
    pub paint_passes: usize,
}

/// Drops per block of the parallel footprint pass.
const FOOTPRINT_BLOCK: usize = 2048;

/// Eq. 13's resistance of a drop of radius `r` over the `cells` it covers.
fn covered_resistance(map: &HeightMap, cells: &[(usize, f64)], r: f64, pressure: f64) -> f64 {
    let contact = std::f64::consts::PI * r * r;
    resistance(
        cells.iter().map(|&(c, _)| (map.mu[c], map.cell_area(c))),
        pressure,
        contact,
    )
}

/// What a step knows of one drop, so that no pass repeats another's work.
#[derive(Clone, Copy, Debug)]
struct DropCache {
    /// Its footprint: `footprint_cells[block][start..end]`.
    block: u32,
    cells: (u32, u32),
    /// Whether it still has that footprint (it has neither moved nor changed mass).
    fresh: bool,
    /// `radius(mass)`, kept equal to it whenever the mass changes, and the mass it is of (so the
    /// next step reuses it where the mass is the same: most drops, most steps).
    radius: f64,
    mass: f64,
    /// Eq. 13's resistance.
    resist: f64,
}

/// The surface model's state.
#[derive(Clone)]
pub struct SurfaceSim {
    pub params: SurfaceParams,
    pub map: HeightMap,
    pub drops: Vec<SurfaceDrop>,
    next_id: u32,
    /// Steps taken: with the seed and a drop's id it seeds that drop's residual draw, so drops
    /// move in parallel and the same seed still gives the same drops.
    steps: u64,
    deposited: f64,
    run_off: f64,
    missed: f64,
    scratch: Vec<(usize, f64)>,
    /// The footprints found at the start of the step (cells and distances), one buffer per block
    /// of drops, kept between steps.
    footprint_cells: Vec<Vec<(usize, f64)>>,
    /// Per drop, in the order of `drops` (kept in step with it through the step).
    cache: Vec<DropCache>,
    /// Whether `drops` were in id order at the footprint pass.
    in_id_order: bool,
    pub counters: StepCounters,
}

impl SurfaceSim {
    pub fn new(params: SurfaceParams) -> Self {
        let (nu, nv) = params.resolution;
        let mut map = HeightMap::new(
            nu,
            nv,
            params.surface.extent(),
            params.surface.periodic_u(),
            params.mu_range,
            params.seed,
        );
        if let Surface::Sphere { radius, .. } = params.surface {
            map.set_sphere(radius);
        }
        SurfaceSim {
            params,
            map,
            drops: Vec::new(),
            next_id: 0,
            steps: 0,
            deposited: 0.0,
            run_off: 0.0,
            missed: 0.0,
            scratch: Vec::new(),
            footprint_cells: Vec::new(),
            cache: Vec::new(),
            in_id_order: true,
            counters: StepCounters::default(),
        }
    }

    /// Adds condensed `mass` at the world point `x` (projected onto the surface).
    pub fn deposit_world(&mut self, x: &Vector3<f64>, mass: f64) {
        let (u, v) = self.params.surface.project(x);
        self.deposit(u, v, mass);
    }

    /// Adds condensed `mass` at `(u, v)` into the film (Section 6.1).
    pub fn deposit(&mut self, u: f64, v: f64, mass: f64) {
        self.deposited += mass;
        let r = self.params.spread_radius;
        if !self.map.deposit(u, v, mass, r, &mut self.scratch) {
            self.missed += mass;
        }
    }

    /// Where the water is.
    pub fn accounting(&self) -> Accounting {
        let film = self.map.film.iter().sum();
        let (mut drops, mut residuals) = (0.0, 0.0);
        for d in &self.drops {
            if d.residual {
                residuals += d.mass
            } else {
                drops += d.mass
            }
        }
        Accounting {
            deposited: self.deposited,
            film,
            drops,
            residuals,
            run_off: self.run_off + self.missed,
            missed: self.missed,
        }
    }

    /// One step of Algorithm 1 over `dt` seconds.
    pub fn step(&mut self, dt: f64) {
        // The whole step runs on one of the pool's threads, so its parallel passes start there
        // instead of each being handed over from outside the pool (tens of microseconds apiece,
        // which a 256² map notices). From inside the pool this runs in place.
        rayon::scope(|_| {
            self.counters = StepCounters::default();
            self.cluster();
            self.find_footprints();
            self.absorb_film();
            self.move_drops(dt);
            self.paint_and_merge();
            self.draw_height();
        })
    }

    /// Lines 3–4: where the film is thicker than the threshold, the film around clusters into a drop.
    fn cluster(&mut self) {
        let threshold = self.params.film_threshold * WATER_DENSITY;
        let nu = self.map.nu;
        let mut ids_checked = false;
        // Cells in index order, row by row, with each row's threshold mass worked out once.
        for iv in 0..self.map.nv {
            let cap = threshold * self.map.du * self.map.dv * self.map.row_scale[iv];
            for iu in 0..nu {
                let c = iv * nu + iu;
                if self.map.film[c] <= cap {
                    continue;
                }
                let (u, v) = (
                    (iu as f64 + 0.5) * self.map.du,
                    (iv as f64 + 0.5) * self.map.dv,
                );
                self.map
                    .disc(u, v, self.params.cluster_radius, &mut self.scratch);
                let mut mass = 0.0;
                for &(k, _) in &self.scratch {
                    mass += self.map.film[k];
                    self.map.film[k] = 0.0;
                }
                if !ids_checked {
                    // Drops placed by hand do not move `next_id`: new ids must still be new.
                    let max = self.drops.iter().map(|d| d.id).max();
                    self.next_id = self.next_id.max(max.map_or(0, |m| m + 1));
                    ids_checked = true;
                }
                self.drops.push(SurfaceDrop {
                    id: self.next_id,
                    u,
                    v,
                    vel_u: 0.0,
                    vel_v: 0.0,
                    mass,
                    residual: false,
                    since_residual_s: 0.0,
                });
                self.next_id += 1;
                self.counters.new_drops += 1;
            }
        }
    }

    /// The cells every drop covers now, found in parallel over blocks of drops and joined in drop
    /// order, so the result does not depend on the number of threads. Absorption, Eq. 13 and the
    /// id map of a drop that neither moved nor grew all use these.
    fn find_footprints(&mut self) {
        use rayon::prelude::*;
        let n = self.drops.len();
        // The last step's cache is in step with the drops it ended with; drops added since (new
        // ones, residuals) come after them and have no entry yet.
        self.cache.truncate(n);
        self.cache.resize(
            n,
            DropCache {
                block: 0,
                cells: (0, 0),
                fresh: false,
                radius: f64::NAN,
                mass: f64::NAN,
                resist: 0.0,
            },
        );
        self.footprint_cells
            .resize_with(n.div_ceil(FOOTPRINT_BLOCK), Vec::new);
        let (map, p) = (&self.map, &self.params);
        // Whether the drops are in id order is found on the way (the paint needs it; drops added
        // after this pass get ever larger ids, so only drops placed by hand can break it), and
        // the largest id, so that ids given from here on are new even after drops placed by hand.
        let (in_order, max_id) = self
            .drops
            .par_chunks(FOOTPRINT_BLOCK)
            .zip(self.cache.par_chunks_mut(FOOTPRINT_BLOCK))
            .zip(self.footprint_cells.par_iter_mut())
            .enumerate()
            .map(|(block, ((drops, cache), cells))| {
                cells.clear();
                let mut scratch = Vec::new();
                for (d, e) in drops.iter().zip(cache.iter_mut()) {
                    let r = if e.mass == d.mass {
                        e.radius
                    } else {
                        radius(d.mass, p.hemispheres)
                    };
                    map.footprint(d.u, d.v, r, &mut scratch);
                    let start = cells.len() as u32;
                    cells.extend_from_slice(&scratch);
                    *e = DropCache {
                        block: block as u32,
                        cells: (start, cells.len() as u32),
                        fresh: true,
                        radius: r,
                        mass: d.mass,
                        resist: covered_resistance(map, &scratch, r, p.resistance_pressure),
                    };
                }
                (
                    drops.windows(2).all(|w| w[0].id < w[1].id),
                    drops.iter().map(|d| d.id).max(),
                )
            })
            .reduce(|| (true, None), |a, b| (a.0 && b.0, a.1.max(b.1)));
        if let Some(m) = max_id {
            self.next_id = self.next_id.max(m + 1);
        }
        self.in_id_order = in_order
            && (FOOTPRINT_BLOCK..n)
                .step_by(FOOTPRINT_BLOCK)
                .all(|k| self.drops[k - 1].id < self.drops[k].id);
    }

    /// Drops keep taking up the film under them (the paper's continuing humidity uptake); then
    /// each drop's Eq. 13 resistance over the cells it covers, with the footprint of its new size
    /// where it grew.
    fn absorb_film(&mut self) {
        for k in 0..self.drops.len() {
            let e = &mut self.cache[k];
            let (a, b) = e.cells;
            let mut gained = 0.0;
            for &(c, _) in &self.footprint_cells[e.block as usize][a as usize..b as usize] {
                gained += self.map.film[c];
                self.map.film[c] = 0.0;
            }
            if gained > 0.0 {
                let d = &mut self.drops[k];
                d.mass += gained;
                e.fresh = false;
                (e.radius, e.mass) = (radius(d.mass, self.params.hemispheres), d.mass);
                self.map.footprint(d.u, d.v, e.radius, &mut self.scratch);
                e.resist = covered_resistance(
                    &self.map,
                    &self.scratch,
                    e.radius,
                    self.params.resistance_pressure,
                );
            }
        }
    }

    /// The baseline's move (Chen, Chen & Wong 2013): one cell towards the wettest of the three cells
    /// below, then the highest affinity. Returns the displacement `(du, dv)` in metres.
    fn affinity_step(map: &HeightMap, u: f64, v: f64, gu: f64, gv: f64) -> (f64, f64) {
        let g = (gu * gu + gv * gv).sqrt();
        if g == 0.0 {
            return (0.0, 0.0);
        }
        let (du, dv) = (gu / g, gv / g);
        let mut best: Option<((f64, f64), f64, f64)> = None;
        for angle in [
            -std::f64::consts::FRAC_PI_4,
            0.0,
            std::f64::consts::FRAC_PI_4,
        ] {
            let (s, c) = angle.sin_cos();
            let (su, sv) = ((du * c - dv * s) * map.du, (du * s + dv * c) * map.dv);
            let water_affinity = map.cell_of(u + su, v + sv).map(|(iu, iv)| {
                let cidx = map.index(iu, iv);
                (map.height[cidx], map.mu[cidx])
            });
            // Off the map counts as the driest, least affine choice (the drop may still leave).
            let (w, a) = water_affinity.unwrap_or((-1.0, -1.0));
            if best.is_none_or(|(_, bw, ba)| w > bw || (w == bw && a > ba)) {
                best = Some(((su, sv), w, a));
            }
        }
        best.map_or((0.0, 0.0), |(d, _, _)| d)
    }

    /// Lines 5–9: weight along the surface against Eq. 13's resistance (or the baseline's rule),
    /// residuals, leaving the map.
    fn move_drops(&mut self, dt: f64) {
        use rayon::prelude::*;
        let (p, map) = (&self.params, &self.map);
        let step = self.steps;
        self.steps += 1;
        // On a plane gravity's tangential part is the same everywhere.
        let flat_g = matches!(p.surface, Surface::Plane { .. })
            .then(|| p.surface.tangential_gravity(0.0, 0.0, &p.gravity));
        // Each drop moves on its own (in parallel); what it leaves behind and whether it left the
        // map are applied after, in drop order.
        let outcomes: Vec<(Option<[f64; 3]>, bool)> = self
            .drops
            .par_iter_mut()
            .zip(self.cache.par_iter_mut())
            .map(|(d, e)| {
                if d.residual {
                    return (None, false);
                }
                let (u, v, m) = (d.u, d.v, d.mass);
                let (gu, gv) =
                    flat_g.unwrap_or_else(|| p.surface.tangential_gravity(u, v, &p.gravity));
                let moving = match p.motion {
                    MotionModel::Affinity { static_mass } => {
                        let heavy = m > static_mass;
                        let (su, sv) = if heavy {
                            Self::affinity_step(map, u, v, gu, gv)
                        } else {
                            (0.0, 0.0)
                        };
                        d.u += su;
                        d.v += sv;
                        (d.vel_u, d.vel_v) = (su / dt, sv / dt);
                        heavy
                    }
                    MotionModel::Resistance => {
                        let g = (gu * gu + gv * gv).sqrt();
                        if m * g > e.resist {
                            // Moving: the resistance acts against the motion (along gravity).
                            let a = (m * g - e.resist) / m;
                            let (vu, vv) = (d.vel_u + a * gu / g * dt, d.vel_v + a * gv / g * dt);
                            (d.u, d.v, d.vel_u, d.vel_v) = p.surface.advance(u, v, vu, vv, dt);
                            true
                        } else {
                            d.vel_u = 0.0;
                            d.vel_v = 0.0;
                            false
                        }
                    }
                };
                let mut left = None;
                if moving {
                    e.fresh = false;
                    d.since_residual_s += dt;
                    let draw = SplitMix(
                        p.seed
                            ^ 0xD1B5_4A32_D192_ED03
                            ^ (d.id as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
                            ^ step.wrapping_mul(0xE703_7ED1_A0B4_28DB),
                    )
                    .uniform();
                    if p.residual_fraction > 0.0
                        && draw
                            < residual_probability(d.since_residual_s, dt, p.residual_max_interval)
                    {
                        // Left where the drop was before this step's move.
                        let l = d.mass * p.residual_fraction;
                        d.mass -= l;
                        (e.radius, e.mass) = (radius(d.mass, p.hemispheres), d.mass);
                        d.since_residual_s = 0.0;
                        left = Some([u, v, l]);
                    }
                }
                // A drop never leaves the map silently: its mass becomes run-off.
                let gone = map.cell_of(d.u, d.v).is_none();
                if !gone && p.surface.periodic_u() {
                    d.u = d.u.rem_euclid(p.surface.extent().0);
                }
                (left, gone)
            })
            .collect();
        let mut residuals = Vec::new();
        for (k, &(left, gone)) in outcomes.iter().enumerate() {
            if let Some([u, v, mass]) = left {
                residuals.push(SurfaceDrop {
                    id: 0,
                    u,
                    v,
                    vel_u: 0.0,
                    vel_v: 0.0,
                    mass,
                    residual: true,
                    since_residual_s: 0.0,
                });
            }
            if gone {
                self.run_off += self.drops[k].mass;
                self.counters.left_map += 1;
            }
        }
        if self.counters.left_map > 0 {
            let mut k = 0;
            self.drops.retain(|_| {
                k += 1;
                !outcomes[k - 1].1
            });
            let mut k = 0;
            self.cache.retain(|_| {
                k += 1;
                !outcomes[k - 1].1
            });
        }
        for mut r in residuals {
            r.id = self.next_id;
            self.next_id += 1;
            self.counters.residuals += 1;
            self.cache.push(DropCache {
                block: 0,
                cells: (0, 0),
                fresh: false,
                radius: radius(r.mass, self.params.hemispheres),
                mass: r.mass,
                resist: 0.0,
            });
            self.drops.push(r);
        }
    }

    /// Lines 10–12: paint the id map in id order; a drop that lands on cells another drop already
    /// holds merges with it at once (masses add, momentum is kept, the lower drop survives: lower
    /// along gravity), and the survivor, now larger, is painted again, merging whatever its new
    /// footprint reaches. Cells of merged drops resolve to their survivor through a union-find, so
    /// one pass over the drops suffices.
    fn paint_and_merge(&mut self) {
        if !self.in_id_order {
            // Only drops placed by hand arrive out of order; their cached footprints are dropped.
            let mut order: Vec<usize> = (0..self.drops.len()).collect();
            order.sort_by_key(|&k| self.drops[k].id);
            self.drops = order.iter().map(|&k| self.drops[k].clone()).collect();
            self.cache = order
                .iter()
                .map(|&k| DropCache {
                    fresh: false,
                    ..self.cache[k]
                })
                .collect();
        }
        self.counters.paint_passes = 1;
        let n = self.drops.len();
        let mut parent: Vec<u32> = (0..n as u32).collect();
        let mut alive = vec![true; n];
        fn find(parent: &mut [u32], mut k: u32) -> u32 {
            while parent[k as usize] != k {
                let p = parent[parent[k as usize] as usize];
                parent[k as usize] = p;
                k = p;
            }
            k
        }
        self.map.id.fill(NO_DROP);
        let g = self.params.gravity;
        let mut cells = std::mem::take(&mut self.scratch);
        for start in 0..n {
            if !alive[start] {
                continue;
            }
            let mut k = start;
            let mut cached = self.cache[k].fresh;
            loop {
                let footprint: &[(usize, f64)] = if cached {
                    let e = &self.cache[k];
                    &self.footprint_cells[e.block as usize][e.cells.0 as usize..e.cells.1 as usize]
                } else {
                    let d = &self.drops[k];
                    self.map
                        .footprint(d.u, d.v, self.cache[k].radius, &mut cells);
                    &cells
                };
                let mut hit = None;
                for &(c, _) in footprint {
                    let other = self.map.id[c];
                    if other != NO_DROP {
                        let j = find(&mut parent, other) as usize;
                        if j != k && alive[j] {
                            hit = Some(j);
                            break;
                        }
                    }
                }
                let Some(j) = hit else {
                    for &(c, _) in footprint {
                        self.map.id[c] = k as u32;
                    }
                    break;
                };
                let height = |d: &SurfaceDrop| -self.params.surface.point(d.u, d.v).dot(&g);
                let (keep, gone) = if height(&self.drops[j]) <= height(&self.drops[k]) {
                    (j, k)
                } else {
                    (k, j)
                };
                let gone_drop = self.drops[gone].clone();
                let kd = &mut self.drops[keep];
                let m = kd.mass + gone_drop.mass;
                kd.vel_u = (kd.mass * kd.vel_u + gone_drop.mass * gone_drop.vel_u) / m;
                kd.vel_v = (kd.mass * kd.vel_v + gone_drop.mass * gone_drop.vel_v) / m;
                kd.mass = m;
                self.cache[keep].radius = radius(m, self.params.hemispheres);
                self.cache[keep].mass = m;
                // A residual hit by a running drop joins it and runs.
                kd.residual = kd.residual && gone_drop.residual;
                alive[gone] = false;
                parent[gone] = keep as u32;
                self.counters.merges += 1;
                k = keep;
                cached = false;
            }
        }
        self.scratch = cells;
        if self.counters.merges > 0 {
            let mut idx = 0;
            self.drops.retain(|_| {
                idx += 1;
                alive[idx - 1]
            });
            let mut idx = 0;
            self.cache.retain(|_| {
                idx += 1;
                alive[idx - 1]
            });
        }
        // The id map holds indices of this pass; store the surviving drops' ids for readers: each
        // index's survivor first (serially, through the union-find), then the map in parallel.
        let mut survivor_id = vec![NO_DROP; n];
        let mut next = 0;
        for k in 0..n {
            if alive[k] {
                survivor_id[k] = self.drops[next].id;
                next += 1;
            }
        }
        let id_of: Vec<u32> = (0..n as u32)
            .map(|k| survivor_id[find(&mut parent, k) as usize])
            .collect();
        use rayon::prelude::*;
        self.map.id.par_iter_mut().for_each(|c| {
            if *c != NO_DROP {
                *c = id_of[*c as usize];
            }
        });
    }

    /// The heights of drop `d`'s `⌊√r⌋` hemispherical segments, appended to `out` (cells where
    /// the height is positive).
    fn stamp(
        &self,
        d: &SurfaceDrop,
        r: f64,
        scratch: &mut Vec<(usize, f64)>,
        out: &mut Vec<(usize, f64)>,
    ) {
        let n = segments(r / self.map.du.min(self.map.dv));
        let rs = r / (n as f64).sqrt();
        let mut seg_rng =
            SplitMix(self.params.seed ^ (d.id as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        for s in 0..n {
            let (ou, ov) = if s == 0 {
                (0.0, 0.0)
            } else {
                (seg_rng.symmetric() * r, seg_rng.symmetric() * r)
            };
            let (cu, cv) = (d.u + ou, d.v + ov);
            // Only cells within the segment's own radius get height.
            self.map.disc(cu, cv, rs, scratch);
            for &(c, dist) in scratch.iter() {
                let h = (rs * rs - dist * dist).max(0.0).sqrt();
                if h > 0.0 {
                    out.push((c, h));
                }
            }
        }
    }

    /// Height field: the film plus each drop drawn as `⌊√r⌋` hemispherical segments scattered along
    /// its motion (seeded), then smoothed and eroded.
    fn draw_height(&mut self) {
        use rayon::prelude::*;
        self.map.film_heights();
        // Each drop's stamp (cell, height) is drawn in parallel over blocks of drops; the stamps
        // are then applied by maximum, which is exact and does not depend on the order.
        // The footprints are spent by now: their buffers take the stamps.
        let mut stamps = std::mem::take(&mut self.footprint_cells);
        stamps.resize_with(self.drops.len().div_ceil(FOOTPRINT_BLOCK), Vec::new);
        let this = &*self;
        self.drops
            .par_chunks(FOOTPRINT_BLOCK)
            .zip(self.cache.par_chunks(FOOTPRINT_BLOCK))
            .zip(stamps.par_iter_mut())
            .for_each(|((block, cache), stamp)| {
                stamp.clear();
                let mut scratch = Vec::new();
                for (d, e) in block.iter().zip(cache) {
                    debug_assert_eq!(e.radius, radius(d.mass, this.params.hemispheres));
                    this.stamp(d, e.radius, &mut scratch, stamp);
                }
            });
        for stamp in &stamps {
            for &(c, h) in stamp {
                if h > self.map.height[c] {
                    self.map.height[c] = h;
                }
            }
        }
        self.footprint_cells = stamps;
        self.map.smooth_and_erode(1e-9);
    }
}
