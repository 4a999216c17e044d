//! A solid slab cooled through its outer face, in contact with a layer of still fluid: the 1D model
//! of the Fig. 4 window, solved exactly by its eigenfunction series (separation of variables for a
//! composite medium, Carslaw & Jaeger, *Conduction of Heat in Solids*, 2nd ed., 1959, §12.8).
//!
//! The solid occupies `-L < x < 0` and is held at `T_cold` at `x = -L`; the fluid occupies
//! `0 < x < A` and is insulated at `x = A`; both start at `T_init`; temperature and heat flux are
//! continuous at `x = 0`. With `u = T - T_cold`, each mode decays as `e^{-β t}` with
//! `X = sin(p (x + L))` in the solid and `X = B cos(q (A - x))` in the fluid, `p = √(β/α_s)`,
//! `q = √(β/α_f)`, where continuity of `X` and `k X'` at `x = 0` gives
//! `k_s p cos(pL) cos(qA) = k_f q sin(pL) sin(qA)`, and the modes are orthogonal with weight `ρc`.

use super::analytic::Material;

/// One mode of the series.
#[derive(Clone, Copy, Debug)]
struct Mode {
    /// Decay rate `β`, 1/s.
    beta: f64,
    p: f64,
    q: f64,
    /// The fluid side's amplitude `B`.
    b: f64,
    /// The coefficient of the initial condition.
    c: f64,
}

/// The exact temperature of the two-layer problem.
#[derive(Clone, Debug)]
pub struct CompositeSlab {
    solid_thickness: f64,
    fluid_thickness: f64,
    t_cold: f64,
    modes: Vec<Mode>,
}

impl CompositeSlab {
    /// The series for `solid` (`L` thick) against `fluid` (`A` thick), both initially at `t_init`,
    /// the solid's outer face held at `t_cold`; modes up to `β_max = (s_max/L)² α_s`, found by a
    /// scan of `s = pL` in steps of 1e-3 and bisection (`s_max = 80` keeps every mode that matters
    /// after 0.1 s: the first left out decays by `e^{-2000}` there).
    pub fn new(
        solid: &Material,
        fluid: &Material,
        solid_thickness: f64,
        fluid_thickness: f64,
        t_init: f64,
        t_cold: f64,
    ) -> CompositeSlab {
        let (l, a) = (solid_thickness, fluid_thickness);
        let (ks, kf) = (solid.conductivity, fluid.conductivity);
        let ratio = (solid.diffusivity() / fluid.diffusivity()).sqrt();
        let f = |s: f64| {
            let (p, q) = (s / l, s / l * ratio);
            ks * p * (s).cos() * (q * a).cos() - kf * q * s.sin() * (q * a).sin()
        };
        let (cs, cf) = (
            solid.density * solid.heat_capacity,
            fluid.density * fluid.heat_capacity,
        );
        let u0 = t_init - t_cold;
        let mut modes = Vec::new();
        let ds = 1e-3;
        let mut s0 = ds;
        let mut f0 = f(s0);
        while s0 < 80.0 {
            let s1 = s0 + ds;
            let f1 = f(s1);
            if f0 == 0.0 || f0.signum() != f1.signum() {
                let (mut lo, mut hi) = (s0, s1);
                for _ in 0..100 {
                    let mid = 0.5 * (lo + hi);
                    if f(lo).signum() == f(mid).signum() {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                let s = 0.5 * (lo + hi);
                let (p, q) = (s / l, s / l * ratio);
                // X continuous at x = 0: sin(pL) = B cos(qA), or, where cos(qA) vanishes, the flux
                // condition k_s p cos(pL) = k_f q B sin(qA).
                let b = if (q * a).cos().abs() > 0.1 {
                    s.sin() / (q * a).cos()
                } else {
                    ks * p * s.cos() / (kf * q * (q * a).sin())
                };
                let num = cs * (1.0 - s.cos()) / p + cf * b * (q * a).sin() / q;
                let den = cs * (l / 2.0 - (2.0 * s).sin() / (4.0 * p))
                    + cf * b * b * (a / 2.0 + (2.0 * q * a).sin() / (4.0 * q));
                modes.push(Mode {
                    beta: p * p * solid.diffusivity(),
                    p,
                    q,
                    b,
                    c: u0 * num / den,
                });
            }
            s0 = s1;
            f0 = f1;
        }
        CompositeSlab {
            solid_thickness: l,
            fluid_thickness: a,
            t_cold,
            modes,
        }
    }

    /// The temperature at `x` (solid `x < 0`, fluid `x > 0`) at time `t > 0`, °C.
    pub fn temperature(&self, x: f64, t: f64) -> f64 {
        let l = self.solid_thickness;
        self.t_cold
            + self
                .modes
                .iter()
                .map(|m| {
                    let shape = if x <= 0.0 {
                        (m.p * (x + l)).sin()
                    } else {
                        m.b * (m.q * (self.fluid_thickness - x)).cos()
                    };
                    m.c * shape * (-m.beta * t).exp()
                })
                .sum::<f64>()
    }

    /// The first time after `after` at which the temperature at `x` falls to `level`, found to
    /// 1e-6 s by bisection on a scan in steps of `step`; `None` if it does not within `until`.
    pub fn crossing(&self, x: f64, level: f64, after: f64, until: f64, step: f64) -> Option<f64> {
        let mut t0 = after;
        while t0 < until {
            let t1 = t0 + step;
            if self.temperature(x, t1) <= level {
                let (mut lo, mut hi) = (t0, t1);
                while hi - lo > 1e-6 {
                    let mid = 0.5 * (lo + hi);
                    if self.temperature(x, mid) <= level {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                return Some(hi);
            }
            t0 = t1;
        }
        None
    }
}
