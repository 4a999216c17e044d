//! The augmented height map (paper Section 6.1): a grid over the surface's `(u, v)` holding the
//! condensed vapour film (kg per cell), the per-cell resistance `μ ∈ [0, 1]` of Eq. 13, the drop
//! id map, and the height field drawn from film and drops for rendering.

use crate::rng::SplitMix;

/// Id-map value of a cell no drop covers.
pub const NO_DROP: u32 = u32::MAX;

/// A grid of `nu × nv` cells of `du × dv` metres; `u` wraps when `periodic_u`.
#[derive(Clone, Debug)]
pub struct HeightMap {
    pub nu: usize,
    pub nv: usize,
    pub du: f64,
    pub dv: f64,
    pub periodic_u: bool,
    /// Film mass per cell, kg.
    pub film: Vec<f64>,
    /// Resistance per cell, from a seeded generator.
    pub mu: Vec<f64>,
    /// Drop id per cell (`NO_DROP` if none).
    pub id: Vec<u32>,
    /// Rendered height, m (film + drops, smoothed and eroded).
    pub height: Vec<f64>,
}

impl HeightMap {
    pub fn new(
        nu: usize,
        nv: usize,
        extent: (f64, f64),
        periodic_u: bool,
        mu_range: (f64, f64),
        seed: u64,
    ) -> Self {
        let mut rng = SplitMix(seed);
        let n = nu * nv;
        let mu = (0..n)
            .map(|_| mu_range.0 + (mu_range.1 - mu_range.0) * rng.uniform())
            .collect();
        HeightMap {
            nu,
            nv,
            du: extent.0 / nu as f64,
            dv: extent.1 / nv as f64,
            periodic_u,
            film: vec![0.0; n],
            mu,
            id: vec![NO_DROP; n],
            height: vec![0.0; n],
        }
    }

    pub fn cell_area(&self) -> f64 {
        self.du * self.dv
    }

    #[inline]
    pub fn index(&self, iu: usize, iv: usize) -> usize {
        iv * self.nu + iu
    }

    /// The cell of `(u, v)`, or `None` outside the map (in `v`, or in `u` when not periodic).
    pub fn cell_of(&self, u: f64, v: f64) -> Option<(usize, usize)> {
        let fu = (u / self.du).floor();
        let fv = (v / self.dv).floor();
        if fv < 0.0 || fv >= self.nv as f64 {
            return None;
        }
        let iu = if self.periodic_u {
            fu.rem_euclid(self.nu as f64) as usize
        } else if fu < 0.0 || fu >= self.nu as f64 {
            return None;
        } else {
            fu as usize
        };
        Some((iu.min(self.nu - 1), fv as usize))
    }

    /// Cells within `radius` metres of `(u, v)`, with their distance, in a fixed order.
    pub fn disc(&self, u: f64, v: f64, radius: f64, out: &mut Vec<(usize, f64)>) {
        out.clear();
        let ru = (radius / self.du).ceil() as isize + 1;
        let rv = (radius / self.dv).ceil() as isize + 1;
        let cu = (u / self.du).floor() as isize;
        let cv = (v / self.dv).floor() as isize;
        for jv in (cv - rv)..=(cv + rv) {
            if jv < 0 || jv >= self.nv as isize {
                continue;
            }
            for ju in (cu - ru)..=(cu + ru) {
                let iu = if self.periodic_u {
                    ju.rem_euclid(self.nu as isize)
                } else if ju < 0 || ju >= self.nu as isize {
                    continue;
                } else {
                    ju
                };
                let (x, y) = (
                    (ju as f64 + 0.5) * self.du - u,
                    (jv as f64 + 0.5) * self.dv - v,
                );
                let d = (x * x + y * y).sqrt();
                if d <= radius {
                    out.push((self.index(iu as usize, jv as usize), d));
                }
            }
        }
    }

    /// Adds `mass` of condensate at `(u, v)`, spread over the cells within `radius` by a 2D cubic
    /// spline kernel whose weights are normalised over the cells reached, so exactly `mass` is added.
    /// Returns false (adding nothing) if `(u, v)` is off the map.
    pub fn deposit(
        &mut self,
        u: f64,
        v: f64,
        mass: f64,
        radius: f64,
        scratch: &mut Vec<(usize, f64)>,
    ) -> bool {
        let Some((iu, iv)) = self.cell_of(u, v) else {
            return false;
        };
        self.disc(u, v, radius, scratch);
        let h = 0.5 * radius.max(1e-300);
        let w = |d: f64| {
            let q = d / h;
            if q < 1.0 {
                1.0 - 1.5 * q * q + 0.75 * q * q * q
            } else if q < 2.0 {
                0.25 * (2.0 - q).powi(3)
            } else {
                0.0
            }
        };
        let total: f64 = scratch.iter().map(|&(_, d)| w(d)).sum();
        if total <= 0.0 {
            let c = self.index(iu, iv);
            self.film[c] += mass;
            return true;
        }
        for &(c, d) in scratch.iter() {
            self.film[c] += mass * w(d) / total;
        }
        true
    }

    /// Film height of cell `c`, m.
    pub fn film_height(&self, c: usize) -> f64 {
        self.film[c] / (super::drops::WATER_DENSITY * self.cell_area())
    }

    /// Box smoothing of the height field (one 3×3 pass, as two separable 3-point passes; at the
    /// map's edges the box is cut) and erosion of heights below `floor`. Both act on the rendered
    /// height only; masses live in the film and the drops.
    pub fn smooth_and_erode(&mut self, floor: f64) {
        let (nu, nv) = (self.nu, self.nv);
        // Along u: sums of up to three cells and how many there were.
        let mut row_sum = vec![0.0; nu * nv];
        let mut row_n = vec![0.0; nu];
        for iu in 0..nu {
            row_n[iu] = if self.periodic_u || (iu > 0 && iu + 1 < nu) {
                3.0
            } else if nu == 1 {
                1.0
            } else {
                2.0
            };
        }
        for iv in 0..nv {
            let r = &self.height[iv * nu..(iv + 1) * nu];
            let out = &mut row_sum[iv * nu..(iv + 1) * nu];
            for iu in 0..nu {
                let left = if iu > 0 {
                    r[iu - 1]
                } else if self.periodic_u {
                    r[nu - 1]
                } else {
                    0.0
                };
                let right = if iu + 1 < nu {
                    r[iu + 1]
                } else if self.periodic_u {
                    r[0]
                } else {
                    0.0
                };
                out[iu] = left + r[iu] + right;
            }
        }
        // Along v, then normalise by the box's cell count.
        for iv in 0..nv {
            let (v0, v1) = (iv.saturating_sub(1), (iv + 1).min(nv - 1));
            let nvc = (v1 - v0 + 1) as f64;
            for iu in 0..nu {
                let mut s = 0.0;
                for jv in v0..=v1 {
                    s += row_sum[jv * nu + iu];
                }
                let v = s / (nvc * row_n[iu]);
                self.height[iv * nu + iu] = if v < floor { 0.0 } else { v };
            }
        }
    }
}
