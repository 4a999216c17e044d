//! Cubic B-spline kernel (Monaghan & Lattanzio 1985), `q = r/h`, support `2h`:
//! `f = 1 - 1.5q² + 0.75q³` for `q < 1`, `0.25(2-q)³` for `1 ≤ q < 2`.
//!
//! Measured and not kept: `f` and `df` computing both pieces and then selecting one, so that a
//! neighbour's piece (the inner one about one time in eight, at random) is not a branch to
//! mispredict. Each piece is the same expression, so the bits would not change. On Part A's 100k
//! scene, two runs of each build interleaved on two cores, the density pass took 32.9 and 34.9 ms
//! against 35.4 and 34.9 ms. The fused force, heat and vapour walk took 98.1 and 97.9 ms against
//! 91.1 and 92.6 ms. That walk is where the kernel's time goes, so the pieces stay branches.

pub(super) fn sigma(dim: usize, h: f64) -> f64 {
    match dim {
        1 => 2.0 / (3.0 * h),
        2 => 10.0 / (7.0 * std::f64::consts::PI * h * h),
        _ => 1.0 / (std::f64::consts::PI * h * h * h),
    }
}

#[inline]
pub(super) fn f(q: f64) -> f64 {
    if q < 1.0 {
        1.0 - 1.5 * q * q + 0.75 * q * q * q
    } else if q < 2.0 {
        0.25 * (2.0 - q).powi(3)
    } else {
        0.0
    }
}

#[inline]
pub(super) fn df(q: f64) -> f64 {
    if q < 1.0 {
        -3.0 * q + 2.25 * q * q
    } else if q < 2.0 {
        -0.75 * (2.0 - q).powi(2)
    } else {
        0.0
    }
}

#[inline]
pub(super) fn d2f(q: f64) -> f64 {
    if q < 1.0 {
        -3.0 + 4.5 * q
    } else if q < 2.0 {
        1.5 * (2.0 - q)
    } else {
        0.0
    }
}
