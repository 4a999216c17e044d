//! Cubic B-spline kernel (Monaghan & Lattanzio 1985), `q = r/h`, support `2h`:
//! `f = 1 - 1.5q² + 0.75q³` for `q < 1`, `0.25(2-q)³` for `1 ≤ q < 2`.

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
