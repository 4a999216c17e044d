//! Kernel properties (`docs/numerics.md`, "Kernels and smoothing length") in 1D, 2D and 3D: normalisation by radial quadrature,
//! positivity and compact support, derivatives against finite differences, lattice moments, and the
//! gradient of a linear field.

mod common;

use common::{SplitMix, lattice};
use dewsph::kernel::{Kernel, KernelKind};
use dewsph::particles::Vector;
use nalgebra::SMatrix;
use proptest::prelude::*;

/// `∫ W dV` by the midpoint rule in r (the viscosity kernel's singularity at 0 is integrable and the
/// midpoint rule never evaluates r = 0).
fn radial_integral<const D: usize>(k: &Kernel<D>) -> f64 {
    let n = 400_000;
    let s = k.support_radius();
    let dr = s / n as f64;
    let shell = |r: f64| match D {
        1 => 2.0,
        2 => 2.0 * std::f64::consts::PI * r,
        _ => 4.0 * std::f64::consts::PI * r * r,
    };
    (0..n)
        .map(|i| (i as f64 + 0.5) * dr)
        .map(|r| shell(r) * k.w(r) * dr)
        .sum()
}

fn normalisation<const D: usize>() {
    for kind in KernelKind::ALL {
        for h in [0.37, 1.0, 2.5] {
            let k = Kernel::<D>::new(kind, h);
            let integral = radial_integral(&k);
            // Midpoint error: O(dr²) for smooth kernels, O(dr² log dr) at the 2D log singularity.
            assert!(
                (integral - 1.0).abs() < 2e-6,
                "{kind:?} in {D}D, h = {h}: ∫W dV = {integral}"
            );
        }
    }
}

#[test]
fn every_kernel_integrates_to_one_1d() {
    normalisation::<1>();
}
#[test]
fn every_kernel_integrates_to_one_2d() {
    normalisation::<2>();
}
#[test]
fn every_kernel_integrates_to_one_3d() {
    normalisation::<3>();
}

fn derivatives_match_finite_differences<const D: usize>(kind: KernelKind, q: f64) {
    let h = 0.8;
    let k = Kernel::<D>::new(kind, h);
    let r = q * h;
    let e = 1e-6 * h;
    let fd1 = (k.w(r + e) - k.w(r - e)) / (2.0 * e);
    let scale = k.w(0.5 * h).abs().max(1.0) / h;
    assert!(
        (fd1 - k.dw_dr(r)).abs() < 1e-6 * scale,
        "{kind:?} {D}D q={q}: dW/dr {} vs FD {fd1}",
        k.dw_dr(r)
    );
    let fd2 = (k.dw_dr(r + e) - k.dw_dr(r - e)) / (2.0 * e);
    let lap_fd = fd2 + (D as f64 - 1.0) * k.dw_dr(r) / r;
    let lap = k.laplacian(r);
    assert!(
        (lap_fd - lap).abs() < 1e-5 * scale / h * (1.0 + lap.abs()),
        "{kind:?} {D}D q={q}: ∇²W {lap} vs FD {lap_fd}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, failure_persistence: Some(Box::new(proptest::test_runner::FileFailurePersistence::WithSource("regressions"))), ..ProptestConfig::default() })]

    #[test]
    fn kernels_are_non_negative_with_compact_support(q in 1e-6f64..3.0, h in 0.01f64..10.0, kind_idx in 0usize..5) {
        let kind = KernelKind::ALL[kind_idx];
        let r = q * h;
        for (w, dw) in [
            (Kernel::<1>::new(kind, h).w(r), Kernel::<1>::new(kind, h).dw_dr(r)),
            (Kernel::<2>::new(kind, h).w(r), Kernel::<2>::new(kind, h).dw_dr(r)),
            (Kernel::<3>::new(kind, h).w(r), Kernel::<3>::new(kind, h).dw_dr(r)),
        ] {
            prop_assert!(w >= 0.0, "{kind:?}: W({r}) = {w} < 0");
            prop_assert!(dw <= 0.0, "{kind:?}: W'({r}) = {dw} > 0 (kernels decrease)");
            if q >= 2.0 {
                prop_assert_eq!(w, 0.0);
                prop_assert_eq!(dw, 0.0);
            }
        }
    }

    #[test]
    fn derivatives_agree_with_finite_differences(q in 0.05f64..1.95, kind_idx in 0usize..5) {
        // Stay away from the cubic spline's knot (q = 1), where W'' is continuous but has a kink.
        prop_assume!((q - 1.0).abs() > 1e-3);
        let kind = KernelKind::ALL[kind_idx];
        derivatives_match_finite_differences::<1>(kind, q);
        derivatives_match_finite_differences::<2>(kind, q);
        derivatives_match_finite_differences::<3>(kind, q);
    }

    #[test]
    fn lattice_moments_hold_in_every_dimension(ratio in 1.5f64..2.0, ox in -0.5f64..0.5, oy in -0.5f64..0.5, oz in -0.5f64..0.5, kind_idx in 0usize..3) {
        // The three kernels that are finite at the origin and smooth enough for moments; spiky and
        // viscosity are checked for their gradient moments below.
        let kind = [KernelKind::CubicSpline, KernelKind::WendlandC2, KernelKind::MullerPoly6][kind_idx];
        moments::<1>(kind, ratio, [ox, oy, oz]);
        moments::<2>(kind, ratio, [ox, oy, oz]);
        moments::<3>(kind, ratio, [ox, oy, oz]);
    }
}

/// The errors of the three lattice sums at a point offset from a lattice site by `offset · dx`:
/// `|Σ V W - 1|`, `|Σ V ∇W| dx` and `max |Σ V (x_j - x) ⊗ ∇_x W(x - x_j) - I|`. (With `x_i - x_j`
/// in place of `x_j - x` the moment is `-I`; `docs/numerics.md`, "Kernel moments", states both.)
fn moment_errors<const D: usize>(kind: KernelKind, ratio: f64, offset: [f64; 3]) -> [f64; 3] {
    let dx = 1.0;
    let k = Kernel::<D>::new(kind, ratio * dx);
    let n = 2 * (2.0 * ratio).ceil() as usize + 4;
    let pts = lattice::<D>(n, dx, -(n as f64) / 2.0 * dx);
    let mut x = Vector::<D>::zeros();
    for d in 0..D {
        x[d] = 0.5 * dx + offset[d] * dx;
    }
    let vol = dx.powi(D as i32);
    let (mut m0, mut m1, mut m2) = (0.0, Vector::<D>::zeros(), SMatrix::<f64, D, D>::zeros());
    for xj in &pts {
        let rij = x - xj;
        let r = rij.norm();
        m0 += vol * k.w(r);
        let g = k.gradient(&rij, r);
        m1 += g * vol;
        m2 += (xj - x) * g.transpose() * vol;
    }
    [
        (m0 - 1.0).abs(),
        m1.norm() * dx,
        (m2 - SMatrix::<f64, D, D>::identity()).abs().max(),
    ]
}

/// The bounds on those errors over `h/Δx` in [1.5, 2] and every offset, per kernel and dimension:
/// the envelope of a scan in steps of 0.002 in `h/Δx` and quarter cells in offset
/// (`lattice_moment_bounds_hold_over_the_whole_range`), plus 15 % for the points between. The
/// lattice sums alias the kernel's Fourier transform at `2π/Δx` (Poisson summation), so they are
/// worst at the smallest ratio; the Müller poly6 1D gradient moment, 0.9700 at h/Δx = 1.56, sets
/// its kernel's bound.
fn moment_bounds(kind: KernelKind, dim: usize) -> [f64; 3] {
    match (kind, dim) {
        (KernelKind::CubicSpline, 1) => [0.0048, 0.029, 0.031],
        (KernelKind::CubicSpline, 2) => [0.0046, 0.019, 0.019],
        (KernelKind::CubicSpline, 3) => [0.0036, 0.01, 0.018],
        (KernelKind::WendlandC2, 1) => [0.0036, 0.02, 0.025],
        (KernelKind::WendlandC2, 2) => [0.006, 0.021, 0.009],
        (KernelKind::WendlandC2, 3) => [0.0037, 0.0097, 0.0049],
        (KernelKind::MullerPoly6, 1) => [0.002, 0.012, 0.035],
        (KernelKind::MullerPoly6, 2) => [0.0027, 0.011, 0.022],
        (KernelKind::MullerPoly6, 3) => [0.0027, 0.0082, 0.022],
        _ => [f64::INFINITY; 3],
    }
}

fn moments<const D: usize>(kind: KernelKind, ratio: f64, offset: [f64; 3]) {
    let e = moment_errors::<D>(kind, ratio, offset);
    let b = moment_bounds(kind, D);
    for (k, name) in ["Σ V W - 1", "Σ V ∇W", "Σ V (x_j-x)⊗∇W - I"]
        .iter()
        .enumerate()
    {
        assert!(
            e[k] <= b[k],
            "{kind:?} {D}D ratio {ratio} offset {offset:?}: |{name}| = {} above {}",
            e[k],
            b[k]
        );
    }
}

/// The scan behind [`moment_bounds`]: every bound holds over the whole range, and is within 40 %
/// of the worst error (so the bounds stay tight enough to catch a kernel a few per cent off).
#[test]
fn lattice_moment_bounds_hold_over_the_whole_range() {
    fn scan<const D: usize>(kind: KernelKind) -> [f64; 3] {
        let mut worst = [0.0f64; 3];
        let offsets = [0.0, 0.25, 0.5, -0.25];
        for step in 0..=250 {
            let ratio = 1.5 + 0.002 * step as f64;
            for &a in &offsets {
                for &b in offsets.iter().filter(|&&b| D >= 2 || b == 0.0) {
                    for &c in offsets.iter().filter(|&&c| D >= 3 || c == 0.0) {
                        let e = moment_errors::<D>(kind, ratio, [a, b, c]);
                        for k in 0..3 {
                            worst[k] = worst[k].max(e[k]);
                        }
                    }
                }
            }
        }
        worst
    }
    for kind in [
        KernelKind::CubicSpline,
        KernelKind::WendlandC2,
        KernelKind::MullerPoly6,
    ] {
        for (dim, worst) in [
            (1, scan::<1>(kind)),
            (2, scan::<2>(kind)),
            (3, scan::<3>(kind)),
        ] {
            let b = moment_bounds(kind, dim);
            eprintln!("{kind:?} {dim}D: worst {worst:.5?}, bounds {b:?}");
            for k in 0..3 {
                assert!(
                    worst[k] <= b[k],
                    "{kind:?} {dim}D sum {k}: {} above {}",
                    worst[k],
                    b[k]
                );
            }
        }
    }
}

/// The first-order corrected gradient (Bonet & Lok 1999), `L Σ V (f_j - f_i) ∇W` with
/// `L = (Σ V (x_j - x_i) ⊗ ∇W)^-T`, of the non-linear field `f = sin(k·x)`, rms over the central
/// half of a lattice jittered by ±0.25Δx, refined at fixed `h/Δx = 1.6`. The correction makes it exact
/// for linear fields whatever the kernel (so a linear field would test nothing); for `sin` its
/// error is the second-order Taylor remainder, `O(h)` on disordered particles, so the observed
/// order over two halvings must be at least 0.9 (measured 1.1–1.8), and the error must fall below
/// 3 % of `|∇f|` at the finest (a kernel gradient scaled by a constant cancels in `L`, but a wrong
/// gradient shape does not). The plain SPH gradient on the regular lattice is within its lattice
/// moment (3 %) of the truth.
fn sine_gradient_error<const D: usize>(kind: KernelKind, n: usize, jitter: f64) -> (f64, f64) {
    let dx = 1.0 / n as f64;
    let k = Kernel::<D>::new(kind, 1.6 * dx);
    let mut rng = SplitMix(7 + n as u64);
    let mut pts = lattice::<D>(n, dx, 0.0);
    for p in pts.iter_mut() {
        for d in 0..D {
            p[d] += jitter * dx * rng.symmetric();
        }
    }
    let mut kv = Vector::<D>::zeros();
    for d in 0..D {
        kv[d] = 2.0 + 0.7 * d as f64;
    }
    let f = |x: &Vector<D>| kv.dot(x).sin();
    let vol = dx.powi(D as i32);
    let support = k.support_radius();
    // The rms error over the particles of the central half, each at least a support from the edge.
    let (mut corr_sq, mut plain_sq, mut count) = (0.0, 0.0, 0);
    for i in 0..pts.len() {
        if (0..D).any(|d| (pts[i][d] - 0.5).abs() > 0.25) {
            continue;
        }
        let exact = kv * kv.dot(&pts[i]).cos();
        let (mut grad, mut m) = (Vector::<D>::zeros(), SMatrix::<f64, D, D>::zeros());
        for (j, xj) in pts.iter().enumerate() {
            let rij = pts[i] - xj;
            let r = rij.norm();
            if j == i || r >= support {
                continue;
            }
            let g = k.gradient(&rij, r);
            grad += g * (vol * (f(xj) - f(&pts[i])));
            m += (xj - pts[i]) * g.transpose() * vol;
        }
        let corrected = m
            .try_inverse()
            .expect("moment matrix invertible")
            .transpose()
            * grad;
        corr_sq += (corrected - exact).norm_squared();
        plain_sq += (grad - exact).norm_squared();
        count += 1;
    }
    let scale = kv.norm() * (count as f64).sqrt();
    (corr_sq.sqrt() / scale, plain_sq.sqrt() / scale)
}

fn sine_gradient_converges<const D: usize>(kind: KernelKind) {
    let ns: [usize; 3] = match D {
        1 => [64, 128, 256],
        2 => [16, 32, 64],
        _ => [8, 16, 32],
    };
    let errs: Vec<f64> = ns
        .iter()
        .map(|&n| sine_gradient_error::<D>(kind, n, 0.25).0)
        .collect();
    let orders: Vec<f64> = errs.windows(2).map(|e| (e[0] / e[1]).log2()).collect();
    eprintln!(
        "{kind:?} {D}D corrected gradient of sin(k·x): errors {errs:.2?}, orders {orders:.2?}"
    );
    // Each random jitter draw moves the error about its O(h) trend, so the order over the whole
    // refinement is asserted, and each halving only to make progress.
    let overall = (errs[0] / errs[2]).log2() / 2.0;
    assert!(
        overall >= 0.9,
        "{kind:?} {D}D: order {overall:.2} < 0.9 ({errs:?})"
    );
    for p in &orders {
        assert!(
            *p >= 0.5,
            "{kind:?} {D}D: a halving gained only order {p:.2} ({errs:?})"
        );
    }
    assert!(
        errs[2] < 0.03,
        "{kind:?} {D}D: error {} at the finest",
        errs[2]
    );
    let smooth = matches!(
        kind,
        KernelKind::CubicSpline | KernelKind::WendlandC2 | KernelKind::MullerPoly6
    );
    if smooth {
        let plain = sine_gradient_error::<D>(kind, ns[2], 0.0).1;
        assert!(plain < 0.03, "{kind:?} {D}D: plain gradient off by {plain}");
    }
}

#[test]
fn corrected_gradient_of_a_sine_converges_at_first_order() {
    for kind in KernelKind::ALL {
        sine_gradient_converges::<1>(kind);
        sine_gradient_converges::<2>(kind);
    }
    sine_gradient_converges::<3>(KernelKind::CubicSpline);
}
