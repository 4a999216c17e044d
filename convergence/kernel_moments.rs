//! Kernel moments and SPH interpolation at three or more spacings.
//!
//! (a) At a fixed smoothing length, the lattice sums `Σ V W - 1` and `Σ V (x_j - x_i) ⊗ ∇W - I`
//! vanish as `Δx → 0`. By Poisson summation the error is the sum of the kernel's Fourier transform
//! over the reciprocal lattice, which oscillates with `Δx` (it is exactly 0 for the cubic spline at
//! integer `h/Δx`), so no order can be asserted; the 1D cubic spline, the B-spline `B₄(x/h)/h`
//! with transform `(sin(kh/2)/(kh/2))⁴`, has the rigorous bound
//! `|Σ V W - 1| ≤ 2 Σ_{m≥1} (Δx/(π m h))⁴ = (Δx/h)⁴/45`, asserted at every spacing. The other
//! kernels and dimensions are recorded.
//! (b) At fixed `h/Δx = 1.3`, the plain SPH interpolant does not converge on a lattice (its zeroth
//! moment is off by a constant), but the Shepard-normalised interpolant and the first-order corrected
//! gradient (Bonet & Lok 1999) converge at second order in `h` for a periodic sine mode: asserted
//! at least 1.8.

use std::time::Instant;

use dewsph::domain::Domain;
use dewsph::kernel::{Kernel, KernelKind};
use dewsph::neighbor::UniformGrid;
use dewsph::particles::Vector;
use nalgebra::SMatrix;

use crate::report::{Row, with_orders, write};

fn lattice<const D: usize>(n: usize, dx: f64) -> Vec<Vector<D>> {
    (0..n.pow(D as u32))
        .map(|lin| {
            let mut rest = lin;
            Vector::<D>::from_fn(|_, _| {
                let k = rest % n;
                rest /= n;
                (k as f64 + 0.5) * dx
            })
        })
        .collect()
}

/// Worst moment errors over particles of a periodic unit box of `n^D` particles.
fn moment_errors<const D: usize>(kind: KernelKind, h: f64, n: usize) -> (f64, f64) {
    let dx = 1.0 / n as f64;
    let pts = lattice::<D>(n, dx);
    let dom = Domain::periodic(Vector::<D>::zeros(), Vector::<D>::repeat(1.0));
    let k = Kernel::<D>::new(kind, h);
    let mut grid = UniformGrid::new(dom, k.support_radius());
    grid.bin(&pts);
    let nb = grid.neighbors(&pts);
    let vol = dx.powi(D as i32);
    // Every particle of a periodic lattice sees the same neighbourhood: particle 0 suffices.
    let i = 0;
    let mut m0 = vol * k.w(0.0);
    let mut m2 = SMatrix::<f64, D, D>::zeros();
    for j in nb.of(i) {
        let rij = dom.displacement(&pts[i], &pts[j as usize]);
        let r = rij.norm();
        m0 += vol * k.w(r);
        m2 += -rij * k.gradient(&rij, r).transpose() * vol;
    }
    (
        (m0 - 1.0).abs(),
        (m2 - SMatrix::<f64, D, D>::identity()).abs().max(),
    )
}

fn moments_suite<const D: usize>(rows: &mut Vec<Row>) {
    // Non-integer h/Δx (integer ratios make the cubic spline's lattice sums exact).
    let h = 0.0837;
    let ns: &[usize] = match D {
        1 => &[20, 30, 40, 60],
        2 => &[20, 30, 40],
        _ => &[20, 26, 32],
    };
    for kind in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
        for (case, pick) in [("zeroth_moment", 0usize), ("gradient_moment", 1)] {
            let mut seq = Vec::new();
            for &n in ns {
                let start = Instant::now();
                let (e0, e2) = moment_errors::<D>(kind, h, n);
                let e = if pick == 0 { e0 } else { e2 };
                seq.push(Row {
                    suite: "kernel".into(),
                    case: case.into(),
                    scheme: kind.name().into(),
                    layout: "regular".into(),
                    dim: D,
                    n,
                    h_over_dx: h * n as f64,
                    dt_s: 0.0,
                    t_end_s: 0.0,
                    error_l2: e,
                    error_linf: e,
                    observed_order: None,
                    wall_s: start.elapsed().as_secs_f64(),
                    outcome: String::new(),
                    overshoot: 0.0,
                });
            }
            let seq = with_orders(seq);
            if D == 1 && kind == KernelKind::CubicSpline && pick == 0 {
                for r in &seq {
                    let bound = (1.0 / (r.n as f64 * h)).powi(4) / 45.0;
                    assert!(
                        r.error_l2 <= bound * (1.0 + 1e-9) + 1e-15,
                        "cubic spline 1D at n = {}: |Σ V W - 1| = {:e} above the Poisson bound {bound:e}",
                        r.n,
                        r.error_l2
                    );
                }
            }
            rows.extend(seq);
        }
    }
}

/// Shepard interpolation and corrected gradient of `f = Π sin(2π x_k)` at fixed `h/Δx`.
fn interpolation_errors<const D: usize>(
    kind: KernelKind,
    ratio: f64,
    n: usize,
) -> (f64, f64, f64, f64) {
    let dx = 1.0 / n as f64;
    let pts = lattice::<D>(n, dx);
    let dom = Domain::periodic(Vector::<D>::zeros(), Vector::<D>::repeat(1.0));
    let k = Kernel::<D>::new(kind, ratio * dx);
    let mut grid = UniformGrid::new(dom, k.support_radius());
    grid.bin(&pts);
    let nb = grid.neighbors(&pts);
    let tau = std::f64::consts::TAU;
    let f = |x: &Vector<D>| (0..D).map(|d| (tau * x[d]).sin()).product::<f64>();
    let grad = |x: &Vector<D>| {
        Vector::<D>::from_fn(|d, _| {
            (0..D)
                .map(|e| {
                    if e == d {
                        tau * (tau * x[e]).cos()
                    } else {
                        (tau * x[e]).sin()
                    }
                })
                .product::<f64>()
        })
    };
    let vol = dx.powi(D as i32);
    let (mut l2f, mut lif, mut l2g, mut lig) = (0.0, 0.0f64, 0.0, 0.0f64);
    for i in 0..pts.len() {
        let (mut num, mut den) = (vol * k.w(0.0) * f(&pts[i]), vol * k.w(0.0));
        let (mut g, mut m) = (Vector::<D>::zeros(), SMatrix::<f64, D, D>::zeros());
        for j in nb.of(i) {
            let j = j as usize;
            let rij = dom.displacement(&pts[i], &pts[j]);
            let r = rij.norm();
            let w = vol * k.w(r);
            num += w * f(&pts[j]);
            den += w;
            let gw = k.gradient(&rij, r) * vol;
            g += gw * (f(&pts[j]) - f(&pts[i]));
            m += -rij * gw.transpose();
        }
        let ef = num / den - f(&pts[i]);
        let eg = (m.try_inverse().unwrap().transpose() * g - grad(&pts[i])).norm();
        l2f += ef * ef;
        lif = lif.max(ef.abs());
        l2g += eg * eg;
        lig = lig.max(eg);
    }
    let np = pts.len() as f64;
    ((l2f / np).sqrt(), lif, (l2g / np).sqrt() / tau, lig / tau)
}

fn interpolation_suite<const D: usize>(rows: &mut Vec<Row>) {
    let ns: &[usize] = match D {
        1 => &[16, 32, 64, 128],
        2 => &[16, 32, 64],
        _ => {
            if crate::report::full() {
                &[12, 16, 24, 32]
            } else {
                &[12, 16, 24]
            }
        }
    };
    for kind in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
        let mut seqs = [Vec::new(), Vec::new()];
        for &n in ns {
            let start = Instant::now();
            let (l2f, lif, l2g, lig) = interpolation_errors::<D>(kind, 1.3, n);
            let wall = start.elapsed().as_secs_f64();
            for (s, (case, l2, li)) in [
                ("shepard_interpolation", l2f, lif),
                ("corrected_gradient", l2g, lig),
            ]
            .into_iter()
            .enumerate()
            {
                seqs[s].push(Row {
                    suite: "kernel".into(),
                    case: case.into(),
                    scheme: kind.name().into(),
                    layout: "regular".into(),
                    dim: D,
                    n,
                    h_over_dx: 1.3,
                    dt_s: 0.0,
                    t_end_s: 0.0,
                    error_l2: l2,
                    error_linf: li,
                    observed_order: None,
                    wall_s: wall,
                    outcome: String::new(),
                    overshoot: 0.0,
                });
            }
        }
        for seq in seqs {
            let seq = with_orders(seq);
            for r in &seq[1..] {
                let p = r.observed_order.unwrap();
                assert!(
                    p >= 1.8,
                    "{} {} {D}D: observed order {p:.2} < 1.8 at n = {}",
                    kind.name(),
                    r.case,
                    r.n
                );
            }
            rows.extend(seq);
        }
    }
}

#[test]
fn kernel_moments_and_interpolation_converge() {
    crate::report::in_pool(kernel_moments_and_interpolation_converge_body);
}

fn kernel_moments_and_interpolation_converge_body() {
    let mut rows = Vec::new();
    moments_suite::<1>(&mut rows);
    moments_suite::<2>(&mut rows);
    moments_suite::<3>(&mut rows);
    interpolation_suite::<1>(&mut rows);
    interpolation_suite::<2>(&mut rows);
    interpolation_suite::<3>(&mut rows);
    for r in &rows {
        eprintln!(
            "{} {} {}D n={} e={:.3e} p={:?}",
            r.case,
            r.scheme,
            r.dim,
            r.n,
            r.error_l2,
            r.observed_order.map(|p| (p * 100.0).round() / 100.0)
        );
    }
    write(
        "kernel",
        if crate::report::full() {
            "convergence_full.csv"
        } else {
            "convergence.csv"
        },
        &rows,
    );
}
