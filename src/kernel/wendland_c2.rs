//! Wendland C2 kernel (Wendland 1995; normalisation of Dehnen & Aly 2012), `q = r/h`, support `2h`.
//! 2D/3D: `f = (1 - q/2)⁴ (2q + 1)`; 1D (the C2 function of that dimension): `f = (1 - q/2)³ (1.5q + 1)`.

pub(super) fn sigma(dim: usize, h: f64) -> f64 {
    use std::f64::consts::PI;
    match dim {
        1 => 5.0 / (8.0 * h),
        2 => 7.0 / (4.0 * PI * h * h),
        _ => 21.0 / (16.0 * PI * h * h * h),
    }
}

#[inline]
pub(super) fn f(dim: usize, q: f64) -> f64 {
    if q >= 2.0 {
        return 0.0;
    }
    let s = 1.0 - 0.5 * q;
    if dim == 1 {
        s * s * s * (1.5 * q + 1.0)
    } else {
        s.powi(4) * (2.0 * q + 1.0)
    }
}

#[inline]
pub(super) fn df(dim: usize, q: f64) -> f64 {
    if q >= 2.0 {
        return 0.0;
    }
    let s = 1.0 - 0.5 * q;
    if dim == 1 {
        -3.0 * q * s * s
    } else {
        -5.0 * q * s * s * s
    }
}

#[inline]
pub(super) fn d2f(dim: usize, q: f64) -> f64 {
    if q >= 2.0 {
        return 0.0;
    }
    let s = 1.0 - 0.5 * q;
    if dim == 1 {
        s * (4.5 * q - 3.0)
    } else {
        s * s * (10.0 * q - 5.0)
    }
}
