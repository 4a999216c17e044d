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

/// The surface model's state.
pub struct SurfaceSim {
    pub params: SurfaceParams,
    pub map: HeightMap,
    pub drops: Vec<SurfaceDrop>,
    next_id: u32,
    rng: SplitMix,
    deposited: f64,
    run_off: f64,
    missed: f64,
    scratch: Vec<(usize, f64)>,
    pub counters: StepCounters,
}

impl SurfaceSim {
    pub fn new(params: SurfaceParams) -> Self {
        let (nu, nv) = params.resolution;
        let map = HeightMap::new(
            nu,
            nv,
            params.surface.extent(),
            params.surface.periodic_u(),
            params.mu_range,
            params.seed,
        );
        let rng = SplitMix(params.seed ^ 0xD1B5_4A32_D192_ED03);
        SurfaceSim {
            params,
            map,
            drops: Vec::new(),
            next_id: 0,
            rng,
            deposited: 0.0,
            run_off: 0.0,
            missed: 0.0,
            scratch: Vec::new(),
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

    fn radius_cells(&self, mass: f64) -> f64 {
        radius(mass, self.params.hemispheres) / self.map.du.min(self.map.dv)
    }

    /// One step of Algorithm 1 over `dt` seconds.
    pub fn step(&mut self, dt: f64) {
        self.counters = StepCounters::default();
        self.cluster();
        self.absorb_film();
        self.move_drops(dt);
        self.paint_and_merge();
        self.draw_height();
    }

    /// Lines 3–4: where the film is thicker than the threshold, the film around clusters into a drop.
    fn cluster(&mut self) {
        let threshold_mass = self.params.film_threshold * WATER_DENSITY * self.map.cell_area();
        for c in 0..self.map.film.len() {
            if self.map.film[c] <= threshold_mass {
                continue;
            }
            let (iu, iv) = (c % self.map.nu, c / self.map.nu);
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

    /// Drops keep taking up the film under them (the paper's continuing humidity uptake).
    fn absorb_film(&mut self) {
        for k in 0..self.drops.len() {
            let r = radius(self.drops[k].mass, self.params.hemispheres);
            let (u, v) = (self.drops[k].u, self.drops[k].v);
            self.map.disc(u, v, r, &mut self.scratch);
            let mut gained = 0.0;
            for &(c, _) in &self.scratch {
                gained += self.map.film[c];
                self.map.film[c] = 0.0;
            }
            self.drops[k].mass += gained;
        }
    }

    /// The baseline's move (Chen, Chen & Wong 2013): one cell towards the wettest of the three cells
    /// below, then the highest affinity. Returns the displacement `(du, dv)` in metres.
    fn affinity_step(&self, u: f64, v: f64, gu: f64, gv: f64) -> (f64, f64) {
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
            let (su, sv) = (
                (du * c - dv * s) * self.map.du,
                (du * s + dv * c) * self.map.dv,
            );
            let water_affinity = self.map.cell_of(u + su, v + sv).map(|(iu, iv)| {
                let cidx = self.map.index(iu, iv);
                (self.map.height[cidx], self.map.mu[cidx])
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
        let p = self.params.clone();
        let area = self.map.cell_area();
        let mut residuals = Vec::new();
        let mut k = 0;
        while k < self.drops.len() {
            if self.drops[k].residual {
                k += 1;
                continue;
            }
            let (u, v, m) = (self.drops[k].u, self.drops[k].v, self.drops[k].mass);
            let (gu, gv) = p.surface.tangential_gravity(u, v, &p.gravity);
            let moving = match p.motion {
                MotionModel::Affinity { static_mass } => {
                    let heavy = m > static_mass;
                    let (su, sv) = if heavy {
                        self.affinity_step(u, v, gu, gv)
                    } else {
                        (0.0, 0.0)
                    };
                    let d = &mut self.drops[k];
                    d.u += su;
                    d.v += sv;
                    (d.vel_u, d.vel_v) = (su / dt, sv / dt);
                    heavy
                }
                MotionModel::Resistance => {
                    let weight = m * (gu * gu + gv * gv).sqrt();
                    let r = radius(m, p.hemispheres);
                    self.map.disc(
                        u,
                        v,
                        r.max(0.5 * self.map.du.min(self.map.dv)),
                        &mut self.scratch,
                    );
                    let f_resist = resistance(
                        self.scratch.iter().map(|&(c, _)| self.map.mu[c]),
                        p.resistance_pressure,
                        area,
                    );
                    let d = &mut self.drops[k];
                    if weight > f_resist {
                        // Moving: the resistance acts against the motion (along gravity's direction).
                        let a = (weight - f_resist) / m;
                        let g = (gu * gu + gv * gv).sqrt();
                        d.vel_u += a * gu / g * dt;
                        d.vel_v += a * gv / g * dt;
                        d.u += d.vel_u * dt;
                        d.v += d.vel_v * dt;
                        true
                    } else {
                        d.vel_u = 0.0;
                        d.vel_v = 0.0;
                        false
                    }
                }
            };
            let d = &mut self.drops[k];
            if moving {
                d.since_residual_s += dt;
                if p.residual_fraction > 0.0
                    && self.rng.uniform()
                        < residual_probability(d.since_residual_s, dt, p.residual_max_interval)
                {
                    let left = d.mass * p.residual_fraction;
                    d.mass -= left;
                    d.since_residual_s = 0.0;
                    residuals.push(SurfaceDrop {
                        id: 0,
                        u,
                        v,
                        vel_u: 0.0,
                        vel_v: 0.0,
                        mass: left,
                        residual: true,
                        since_residual_s: 0.0,
                    });
                }
            }
            // A drop never leaves the map silently: its mass becomes run-off.
            if self.map.cell_of(d.u, d.v).is_none() {
                self.run_off += d.mass;
                self.drops.remove(k);
                self.counters.left_map += 1;
                continue;
            }
            if p.surface.periodic_u() {
                let (ul, _) = p.surface.extent();
                d.u = d.u.rem_euclid(ul);
            }
            k += 1;
        }
        for mut r in residuals {
            r.id = self.next_id;
            self.next_id += 1;
            self.counters.residuals += 1;
            self.drops.push(r);
        }
    }

    /// Lines 10–12: paint the id map in id order; a drop that lands on cells another drop already
    /// holds merges with it at once (masses add, momentum is kept, the lower drop survives: lower
    /// along gravity), and the survivor, now larger, is painted again, merging whatever its new
    /// footprint reaches. Cells of merged drops resolve to their survivor through a union-find, so
    /// one pass over the drops suffices.
    fn paint_and_merge(&mut self) {
        self.drops.sort_by_key(|d| d.id);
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
        self.map.id.iter_mut().for_each(|c| *c = NO_DROP);
        let cell = 0.5 * self.map.du.min(self.map.dv);
        let g = self.params.gravity;
        for start in 0..n {
            if !alive[start] {
                continue;
            }
            let mut k = start;
            loop {
                let r = radius(self.drops[k].mass, self.params.hemispheres).max(cell);
                let (u, v) = (self.drops[k].u, self.drops[k].v);
                self.map.disc(u, v, r, &mut self.scratch);
                let mut hit = None;
                for &(c, _) in &self.scratch {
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
                    for &(c, _) in &self.scratch {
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
                // A residual hit by a running drop joins it and runs.
                kd.residual = kd.residual && gone_drop.residual;
                alive[gone] = false;
                parent[gone] = keep as u32;
                self.counters.merges += 1;
                k = keep;
            }
        }
        let mut idx = 0;
        self.drops.retain(|_| {
            idx += 1;
            alive[idx - 1]
        });
        // The id map now holds indices of the pass; store drop ids for readers.
        let ids: Vec<u32> = (0..n)
            .map(|k| {
                let r = find(&mut parent, k as u32) as usize;
                r as u32
            })
            .collect();
        let survivors: std::collections::HashMap<u32, u32> = {
            let mut m = std::collections::HashMap::new();
            let mut next = 0u32;
            for (k, &a) in alive.iter().enumerate() {
                if a {
                    m.insert(k as u32, next);
                    next += 1;
                }
            }
            m
        };
        for c in self.map.id.iter_mut() {
            if *c != NO_DROP {
                let root = ids[*c as usize];
                *c = survivors
                    .get(&root)
                    .map_or(NO_DROP, |&pos| self.drops[pos as usize].id);
            }
        }
    }

    /// Height field: the film plus each drop drawn as `⌊√r⌋` hemispherical segments scattered along
    /// its motion (seeded), then smoothed and eroded.
    fn draw_height(&mut self) {
        for c in 0..self.map.height.len() {
            self.map.height[c] = self.map.film_height(c);
        }
        let cell = self.map.du.min(self.map.dv);
        for k in 0..self.drops.len() {
            let d = self.drops[k].clone();
            let r = radius(d.mass, self.params.hemispheres);
            let n = segments(self.radius_cells(d.mass));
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
                self.map.disc(cu, cv, rs.max(0.5 * cell), &mut self.scratch);
                for &(c, dist) in &self.scratch {
                    let h = (rs * rs - dist * dist).max(0.0).sqrt();
                    if h > self.map.height[c] {
                        self.map.height[c] = h;
                    }
                }
            }
        }
        self.map.smooth_and_erode(1e-9);
    }
}
