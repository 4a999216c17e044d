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
    #![proptest_config(ProptestConfig { cases: 200, failure_persistence: None, ..ProptestConfig::default() })]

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

/// Lattice sums at a point offset from a lattice site by `offset · dx`: `Σ V W = 1`, `Σ V ∇W = 0`
/// and `Σ V (x_j - x) ⊗ ∇_x W(x - x_j) = I`. (With `x_i - x_j` in place of `x_j - x` the
/// moment is `-I`; `docs/numerics.md`, "Kernel moments", states both.) Tolerances: the worst case over ratios 1.5–2 and offsets,
/// which the 1D cubic spline sets (about 1.3 % at h/Δx = 1.5).
fn moments<const D: usize>(kind: KernelKind, ratio: f64, offset: [f64; 3]) {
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
    let tol0 = 0.03;
    let tol1 = 0.03;
    assert!(
        (m0 - 1.0).abs() < tol0,
        "{kind:?} {D}D ratio {ratio}: Σ V W = {m0}"
    );
    assert!(
        m1.norm() < tol1 / dx,
        "{kind:?} {D}D ratio {ratio}: |Σ V ∇W| = {}",
        m1.norm()
    );
    let err = (m2 - SMatrix::<f64, D, D>::identity()).abs().max();
    assert!(
        err < 0.03,
        "{kind:?} {D}D ratio {ratio}: Σ V (x_j-x)⊗∇W = {m2} (want I)"
    );
}

/// The gradient of a linear field `f = a·x + b`, with the first-order correction matrix
/// `L = (Σ V (x_j - x_i) ⊗ ∇W)^-1` (Bonet & Lok 1999), is exact on any particles; the plain SPH
/// gradient `Σ V (f_j - f_i) ∇W` is exact to the lattice moment on a regular lattice.
fn linear_gradient<const D: usize>(kind: KernelKind, jitter: f64, seed: u64) {
    let dx = 0.1;
    let k = Kernel::<D>::new(kind, 1.6 * dx);
    let n = 12;
    let mut rng = SplitMix(seed);
    let mut pts = lattice::<D>(n, dx, 0.0);
    for p in pts.iter_mut() {
        for d in 0..D {
            p[d] += jitter * dx * rng.symmetric();
        }
    }
    let mut a = Vector::<D>::zeros();
    for d in 0..D {
        a[d] = 0.7 - 0.4 * d as f64;
    }
    let f = |x: &Vector<D>| a.dot(x) + 3.0;
    // A particle far from the lattice edge.
    let centre = Vector::<D>::repeat(0.5 * n as f64 * dx);
    let i = (0..pts.len())
        .min_by(|&p, &q| {
            (pts[p] - centre)
                .norm()
                .total_cmp(&(pts[q] - centre).norm())
        })
        .unwrap();
    let vol = dx.powi(D as i32);
    let (mut grad, mut m) = (Vector::<D>::zeros(), SMatrix::<f64, D, D>::zeros());
    for (j, xj) in pts.iter().enumerate() {
        if j == i {
            continue;
        }
        let rij = pts[i] - xj;
        let g = k.gradient(&rij, rij.norm());
        grad += g * (vol * (f(xj) - f(&pts[i])));
        m += (xj - pts[i]) * g.transpose() * vol;
    }
    let corrected = m
        .try_inverse()
        .expect("moment matrix invertible")
        .transpose()
        * grad;
    assert!(
        (corrected - a).norm() < 1e-12 * a.norm() * 100.0,
        "{kind:?} {D}D jitter {jitter}: corrected gradient {corrected} vs {a}"
    );
    let smooth = matches!(
        kind,
        KernelKind::CubicSpline | KernelKind::WendlandC2 | KernelKind::MullerPoly6
    );
    // Spiky and viscosity have poor lattice moments (spiky's 1D moment is about 0.9 at h/Δx = 1.6):
    // only their corrected gradient is exact.
    if jitter == 0.0 && smooth {
        assert!(
            (grad - a).norm() < 0.03 * a.norm(),
            "{kind:?} {D}D: plain gradient {grad} vs {a}"
        );
    }
}

#[test]
fn linear_field_gradient_is_reproduced() {
    for kind in KernelKind::ALL {
        for (jitter, seed) in [(0.0, 1), (0.25, 7)] {
            linear_gradient::<1>(kind, jitter, seed);
            linear_gradient::<2>(kind, jitter, seed);
            linear_gradient::<3>(kind, jitter, seed);
        }
    }
}
