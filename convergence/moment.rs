//! The lattice moment of a Laplacian form, from the kernel alone.
//!
//! On a regular lattice at fixed `h/Δx` a Laplacian form is `m α ∇² + O(h²)`, with the moment
//! `m = Σ_j V_j w(r_j) x_{j,1}²` of its pair weight `w`: `-F = -r W'/(r² + η²)` for the
//! first-derivative forms (Eq. 10, Cleary–Monaghan, Brookshaw; `η² = 0.01 h²` as Eq. 10 prints it),
//! `∇²W/2` for the kernel-Laplacian forms. Here `m` is summed from the kernel's own functions
//! (`Kernel::dw_dr`, `Kernel::laplacian`), never through an operator, so an operator that is off
//! by a constant factor cannot hide in it: the suites assert that each operator's moment, measured
//! by applying it to `x₁²/2`, equals this sum to round-off, and compare errors against `m α` and
//! against the true `α`.
//!
//! Its continuum limit (the sum replaced by the integral, which Poisson summation makes the leading
//! term) is exact: `∫ ∇²W x₁²/2 dV = ∫ W dV = 1` by parts, and for the first-derivative form
//! `(S_D/D) ∫ (-W') r^{D+2}/(r² + η²) dr = 1 - δ_η` with
//! `0 ≤ δ_η = (S_D/D) ∫ (-W') r^D η²/(r² + η²) dr ≤ η² (S_D/D) ∫ (-W') r^{D-2} dr` (for `D ≥ 2`; in
//! 1D the same with `r^D/(r²+η²) ≤ r^D/η²·…` bounded by `∫ (-W') dr = W(0)`). The lattice sum
//! differs from the integral by the aliased terms of Poisson summation, which the test measures
//! and bounds per dimension at the suites' `h/Δx = 1.3` (in 2D they nearly cancel `δ_η`:
//! `m = 0.99984`).

use dewsph::kernel::{Kernel, KernelKind};
use dewsph::particles::Vector;

use crate::report::write_rows;

/// `η²/h²` of the first-derivative forms, as Eq. 10 prints it (written here rather than taken
/// from the crate, so that a fault in the crate's constant is not copied into the reference).
const ETA2_OVER_H2: f64 = 0.01;

/// The pair weight a Laplacian form sums.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Form {
    /// `∇²f ≈ 2 Σ V (f_i - f_j) F_ij` (Eq. 10, Cleary–Monaghan, Brookshaw).
    FirstDerivative,
    /// `∇²f ≈ Σ V (f_j - f_i) ∇²W_ij` of this kernel (the second-order heat form, Eq. 12).
    KernelLaplacian(KernelKind),
}

/// The weight `w(r)` with `m = Σ V w(r) x₁²`.
fn weight<const D: usize>(form: Form, kernel: &Kernel<D>, r: f64) -> f64 {
    let h = kernel.smoothing_length();
    match form {
        Form::FirstDerivative => -r * kernel.dw_dr(r) / (r * r + ETA2_OVER_H2 * h * h),
        Form::KernelLaplacian(kind) => 0.5 * Kernel::<D>::new(kind, h).laplacian(r),
    }
}

/// `m` on the unit lattice `Z^D` (`Δx = 1`, so `h = h/Δx`): the sum over every site within the
/// support but the centre.
pub fn lattice<const D: usize>(form: Form, h_over_dx: f64) -> f64 {
    let kernel = Kernel::<D>::new(KernelKind::CubicSpline, h_over_dx);
    let reach = (2.0 * h_over_dx).ceil() as i64;
    let side = (2 * reach + 1) as usize;
    let mut m = 0.0;
    for lin in 0..side.pow(D as u32) {
        let (mut x, mut rest) = (Vector::<D>::zeros(), lin);
        for k in 0..D {
            x[k] = (rest % side) as f64 - reach as f64;
            rest /= side;
        }
        let r = x.norm();
        if r > 0.0 {
            m += weight(form, &kernel, r) * x[0] * x[0];
        }
    }
    m
}

/// The area of the unit sphere in `D` dimensions (2, 2π, 4π).
fn sphere<const D: usize>() -> f64 {
    match D {
        1 => 2.0,
        2 => std::f64::consts::TAU,
        _ => 2.0 * std::f64::consts::TAU,
    }
}

/// `∫_0^{2h} f(r) dr` by composite Simpson, split at `h` where the cubic spline changes piece.
fn radial(h: f64, f: impl Fn(f64) -> f64) -> f64 {
    let simpson = |a: f64, b: f64| {
        let n = 20_000;
        let dr = (b - a) / n as f64;
        // The integrands vanish at r = 0 (a factor r^{D+1}); evaluate just off it, where the
        // 1D `∇²W` has its removable 0/0.
        let g = |r: f64| if r == 0.0 { f(1e-12 * h) } else { f(r) };
        let mut s = g(a) + g(b);
        for k in 1..n {
            s += g(a + k as f64 * dr) * if k % 2 == 1 { 4.0 } else { 2.0 };
        }
        s * dr / 3.0
    };
    simpson(0.0, h) + simpson(h, 2.0 * h)
}

/// The continuum limit of `m` (the sum replaced by the integral over `R^D`).
pub fn continuum<const D: usize>(form: Form, h_over_dx: f64) -> f64 {
    let kernel = Kernel::<D>::new(KernelKind::CubicSpline, h_over_dx);
    // x₁² averages to r²/D over a sphere.
    let d = D as f64;
    sphere::<D>() / d
        * radial(h_over_dx, |r| {
            weight(form, &kernel, r) * r.powi(D as i32 + 1)
        })
}

/// The bound on `1 - m_continuum` of the first-derivative form that `η` alone makes (0 for the
/// kernel-Laplacian forms): `η² (S_D/D) ∫ (-W') r^{D-2} dr` (for `D = 1` the integrand
/// `r/(r²+η²) ≤ 1/(2η)` gives `η (S_1/2) ∫ (-W') dr`).
pub fn eta_bound<const D: usize>(form: Form, h_over_dx: f64) -> f64 {
    if form != Form::FirstDerivative {
        return 0.0;
    }
    let kernel = Kernel::<D>::new(KernelKind::CubicSpline, h_over_dx);
    let eta2 = ETA2_OVER_H2 * h_over_dx * h_over_dx;
    let d = D as f64;
    let s = sphere::<D>();
    if D == 1 {
        eta2.sqrt() * s / 2.0 * radial(h_over_dx, |r| -kernel.dw_dr(r))
    } else {
        eta2 * s / d * radial(h_over_dx, |r| -kernel.dw_dr(r) * r.powi(D as i32 - 2))
    }
}

/// The normalisation `∫ W dV` through the kernel's own derivative, `(S_D/D) ∫ (-W') r^D dr`: 1 for
/// a kernel whose `W` and `W'` agree and integrate to one.
pub fn normalisation_by_parts<const D: usize>(h_over_dx: f64) -> f64 {
    let kernel = Kernel::<D>::new(KernelKind::CubicSpline, h_over_dx);
    sphere::<D>() / D as f64 * radial(h_over_dx, |r| -kernel.dw_dr(r) * r.powi(D as i32))
}

/// How far the lattice sum at `h/Δx = 1.3` may lie from its continuum limit, per dimension and
/// form: 1.5 times the aliasing measured when these bounds were set (first-derivative form: 1D
/// 3.10e-2, 2D 1.34e-2, 3D 5.37e-3; the `∇²W` form, whose kinks alias more: 1D 1.96e-2, 2D 0.113,
/// 3D 0.173). A regression bound: what catches a kernel or a constant off by a few per cent is the
/// normalisation by parts and the `η` bound, which are exact.
pub fn lattice_tolerance(dim: usize, form: Form) -> f64 {
    match (form, dim) {
        (Form::FirstDerivative, 1) => 4.7e-2,
        (Form::FirstDerivative, 2) => 2.0e-2,
        (Form::FirstDerivative, _) => 8.1e-3,
        (_, 1) => 3.0e-2,
        (_, 2) => 1.7e-1,
        (_, _) => 2.6e-1,
    }
}

#[derive(serde::Serialize)]
struct MomentRow {
    dim: usize,
    form: &'static str,
    h_over_dx: f64,
    m_lattice: f64,
    m_continuum: f64,
    eta_bound: f64,
    normalisation_by_parts: f64,
}

fn check<const D: usize>(form: Form, name: &'static str, rows: &mut Vec<MomentRow>) {
    let ratio = 1.3;
    let (m, mc, eta, norm) = (
        lattice::<D>(form, ratio),
        continuum::<D>(form, ratio),
        eta_bound::<D>(form, ratio),
        normalisation_by_parts::<D>(ratio),
    );
    eprintln!(
        "{D}D {name}: m = {m:.8}, continuum {mc:.8}, 1 - continuum {:.2e} (η bound {eta:.2e}), |m - continuum| {:.2e}",
        1.0 - mc,
        (m - mc).abs()
    );
    assert!((norm - 1.0).abs() < 1e-9, "{D}D: ∫ W dV by parts = {norm}");
    assert!(
        1.0 - mc >= -1e-9 && 1.0 - mc <= eta + 1e-9,
        "{D}D {name}: 1 - m_continuum = {} outside [0, {eta}]",
        1.0 - mc
    );
    let tol = lattice_tolerance(D, form);
    assert!(
        (m - mc).abs() <= tol,
        "{D}D {name}: lattice sum {m} is {} from its continuum limit {mc} (bound {tol})",
        (m - mc).abs()
    );
    rows.push(MomentRow {
        dim: D,
        form: name,
        h_over_dx: ratio,
        m_lattice: m,
        m_continuum: mc,
        eta_bound: eta,
        normalisation_by_parts: norm,
    });
}

#[test]
fn the_lattice_moment_from_the_kernel_lies_within_its_bound_of_one() {
    let mut rows = Vec::new();
    let lap = Form::KernelLaplacian(KernelKind::CubicSpline);
    check::<1>(Form::FirstDerivative, "first_derivative", &mut rows);
    check::<2>(Form::FirstDerivative, "first_derivative", &mut rows);
    check::<3>(Form::FirstDerivative, "first_derivative", &mut rows);
    check::<1>(lap, "kernel_laplacian", &mut rows);
    check::<2>(lap, "kernel_laplacian", &mut rows);
    check::<3>(lap, "kernel_laplacian", &mut rows);
    write_rows("kernel", "lattice_moment.csv", &rows);
}
