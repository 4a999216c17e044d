//! SPH smoothing kernels, generic over the dimension `D` (1, 2 or 3).
//!
//! # The one convention for `h`
//!
//! Throughout dewsph `h` is the **smoothing length** of numerical SPH (Monaghan 1992), and every
//! kernel here has compact **support radius `2h`**. The Müller et al. 2003 kernels are published in
//! terms of their support `H`; dewsph sets `H = 2h`, so all kernels interact with the same neighbours
//! and the regulariser `η² = 0.01 h²` of Eq. 10 keeps one meaning. Scenes state
//! `smoothing_length_m`; nothing converts implicitly.
//!
//! Each kernel is a radial function `W(r) = σ_D f(r)`; this module gives `W`, `dW/dr` and the radial
//! Laplacian `∇²W = W'' + (D-1)/r W'`, from closed forms (no finite differences). The normalisation
//! constants are those of `docs/numerics.md` ("Kernel normalisation"); they are checked by radial quadrature and lattice sums in
//! `tests/kernel_properties.rs`.

mod cubic_spline;
mod muller2003;
mod wendland_c2;

use nalgebra::SVector;
use serde::Deserialize;

/// Which kernel a [`Kernel`] evaluates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum KernelKind {
    /// Monaghan & Lattanzio 1985 cubic B-spline.
    CubicSpline,
    /// Wendland 1995 C2 (Dehnen & Aly 2012 normalisation).
    WendlandC2,
    /// Müller, Charypar & Gross 2003, "poly6".
    MullerPoly6,
    /// Müller et al. 2003, "spiky" (non-vanishing gradient at the origin).
    MullerSpiky,
    /// Müller et al. 2003, "viscosity": its Laplacian is `σ_L (H - r) ≥ 0`. `W(0)` is infinite in
    /// 2D and 3D, so it is used for Laplacians only.
    MullerViscosity,
}

impl KernelKind {
    /// Every kernel, for tests and sweeps.
    pub const ALL: [KernelKind; 5] = [
        KernelKind::CubicSpline,
        KernelKind::WendlandC2,
        KernelKind::MullerPoly6,
        KernelKind::MullerSpiky,
        KernelKind::MullerViscosity,
    ];

    /// Name as written in scene files and reports.
    pub fn name(self) -> &'static str {
        match self {
            KernelKind::CubicSpline => "cubic_spline",
            KernelKind::WendlandC2 => "wendland_c2",
            KernelKind::MullerPoly6 => "muller_poly6",
            KernelKind::MullerSpiky => "muller_spiky",
            KernelKind::MullerViscosity => "muller_viscosity",
        }
    }

    /// Whether `W(0)` is finite (false only for the viscosity kernel in 2D and 3D).
    pub fn finite_at_origin(self, dim: usize) -> bool {
        !(self == KernelKind::MullerViscosity && dim > 1)
    }
}

/// A kernel of a given kind and smoothing length in `D` dimensions, with its normalisation
/// precomputed. Cheap to copy; evaluation is a `match` and a polynomial.
#[derive(Clone, Copy, Debug)]
pub struct Kernel<const D: usize> {
    kind: KernelKind,
    smoothing_length: f64,
    sigma: f64,
}

impl<const D: usize> Kernel<D> {
    /// A kernel with smoothing length `h > 0` (support `2h`).
    ///
    /// # Panics
    /// If `D` is not 1, 2 or 3 or `h` is not positive and finite; scenes validate both before.
    pub fn new(kind: KernelKind, smoothing_length: f64) -> Self {
        assert!(
            (1..=3).contains(&D),
            "kernels exist in 1, 2 and 3 dimensions, not {D}"
        );
        assert!(
            smoothing_length > 0.0 && smoothing_length.is_finite(),
            "smoothing length must be positive and finite, got {smoothing_length}"
        );
        let h = smoothing_length;
        let sigma = match kind {
            KernelKind::CubicSpline => cubic_spline::sigma(D, h),
            KernelKind::WendlandC2 => wendland_c2::sigma(D, h),
            KernelKind::MullerPoly6 => muller2003::poly6_sigma(D, 2.0 * h),
            KernelKind::MullerSpiky => muller2003::spiky_sigma(D, 2.0 * h),
            KernelKind::MullerViscosity => muller2003::viscosity_sigma(D, 2.0 * h),
        };
        Kernel {
            kind,
            smoothing_length,
            sigma,
        }
    }

    /// Which kernel this is.
    pub fn kind(&self) -> KernelKind {
        self.kind
    }

    /// The smoothing length `h`.
    pub fn smoothing_length(&self) -> f64 {
        self.smoothing_length
    }

    /// The support radius `2h`: `W(r) = 0` for `r ≥ 2h`.
    pub fn support_radius(&self) -> f64 {
        2.0 * self.smoothing_length
    }

    /// The volume a particle of a full cubic lattice of spacing `dx` stands for as the kernel sees
    /// it: `1 / Σ_k W(|k| dx)` over every lattice offset `k ∈ ℤ^D` (itself included). It differs
    /// from `dx^D` by the lattice sum's error (−0.27 % for the cubic spline at `h = 1.3 dx` in 3D,
    /// for instance), so particles of mass `ρ V` on the lattice read exactly `ρ` by summation, and
    /// a fluid at rest starts at its rest density with zero pressure.
    pub fn lattice_volume(&self, dx: f64) -> f64 {
        let reach = (self.support_radius() / dx).ceil() as i64;
        let mut sum = 0.0;
        let mut k = [-reach; D];
        loop {
            let r2: f64 = k.iter().map(|&c| (c as f64 * dx).powi(2)).sum();
            sum += self.w(r2.sqrt());
            // The next offset, odometer style.
            let mut axis = 0;
            while axis < D {
                k[axis] += 1;
                if k[axis] <= reach {
                    break;
                }
                k[axis] = -reach;
                axis += 1;
            }
            if axis == D {
                return 1.0 / sum;
            }
        }
    }

    /// `W(r)`.
    #[inline]
    pub fn w(&self, r: f64) -> f64 {
        self.w_as(self.kind, r)
    }

    /// `dW/dr` at `r`.
    #[inline]
    pub fn dw_dr(&self, r: f64) -> f64 {
        self.dw_dr_as(self.kind, r)
    }

    /// [`Kernel::w`] of each of `r`, into `out`.
    #[inline]
    pub fn w_each(&self, r: &[f64], out: &mut [f64]) {
        self.each(r, out, Self::w_as);
    }

    /// [`Kernel::dw_dr`] of each of `r`, into `out`.
    #[inline]
    pub fn dw_dr_each(&self, r: &[f64], out: &mut [f64]) {
        self.each(r, out, Self::dw_dr_as);
    }

    /// `g(kind, r)` of each of `r` into `out`, the kind matched once outside the loop: each arm's
    /// loop sees a constant kind, so the match inside `g` folds away and the loop vectorises
    /// (the same operations element by element: the same bits as one call at a time).
    #[inline(always)]
    fn each(&self, r: &[f64], out: &mut [f64], g: impl Fn(&Self, KernelKind, f64) -> f64) {
        debug_assert_eq!(r.len(), out.len(), "one value for each distance");
        macro_rules! fill {
            ($kind:expr) => {
                for (o, &r) in out.iter_mut().zip(r) {
                    *o = g(self, $kind, r);
                }
            };
        }
        match self.kind {
            KernelKind::CubicSpline => fill!(KernelKind::CubicSpline),
            KernelKind::WendlandC2 => fill!(KernelKind::WendlandC2),
            KernelKind::MullerPoly6 => fill!(KernelKind::MullerPoly6),
            KernelKind::MullerSpiky => fill!(KernelKind::MullerSpiky),
            KernelKind::MullerViscosity => fill!(KernelKind::MullerViscosity),
        }
    }

    /// `W(r)` of a kernel of this support but of kind `kind` (always `self.kind`: it is an
    /// argument so that [`Kernel::each`] can make it a constant).
    #[inline(always)]
    fn w_as(&self, kind: KernelKind, r: f64) -> f64 {
        let h = self.smoothing_length;
        if r >= 2.0 * h {
            return 0.0;
        }
        self.sigma
            * match kind {
                KernelKind::CubicSpline => cubic_spline::f(r / h),
                KernelKind::WendlandC2 => wendland_c2::f(D, r / h),
                KernelKind::MullerPoly6 => muller2003::poly6_f(r, 2.0 * h),
                KernelKind::MullerSpiky => muller2003::spiky_f(r, 2.0 * h),
                KernelKind::MullerViscosity => muller2003::viscosity_f(D, r, 2.0 * h),
            }
    }

    /// `dW/dr` as [`Kernel::w_as`] gives `W`.
    #[inline(always)]
    fn dw_dr_as(&self, kind: KernelKind, r: f64) -> f64 {
        let h = self.smoothing_length;
        if r >= 2.0 * h {
            return 0.0;
        }
        self.sigma
            * match kind {
                KernelKind::CubicSpline => cubic_spline::df(r / h) / h,
                KernelKind::WendlandC2 => wendland_c2::df(D, r / h) / h,
                KernelKind::MullerPoly6 => muller2003::poly6_df(r, 2.0 * h),
                KernelKind::MullerSpiky => muller2003::spiky_df(r, 2.0 * h),
                KernelKind::MullerViscosity => muller2003::viscosity_df(D, r, 2.0 * h),
            }
    }

    /// The Laplacian `∇²W = W'' + (D-1) W'/r` at `r > 0` (closed form).
    #[inline]
    pub fn laplacian(&self, r: f64) -> f64 {
        let h = self.smoothing_length;
        if r >= 2.0 * h {
            return 0.0;
        }
        let d = D as f64;
        self.sigma
            * match self.kind {
                KernelKind::CubicSpline => {
                    let q = r / h;
                    (cubic_spline::d2f(q) + (d - 1.0) * cubic_spline::df(q) / q) / (h * h)
                }
                KernelKind::WendlandC2 => {
                    let q = r / h;
                    (wendland_c2::d2f(D, q) + (d - 1.0) * wendland_c2::df(D, q) / q) / (h * h)
                }
                KernelKind::MullerPoly6 => muller2003::poly6_lap(D, r, 2.0 * h),
                KernelKind::MullerSpiky => muller2003::spiky_lap(D, r, 2.0 * h),
                KernelKind::MullerViscosity => muller2003::viscosity_lap(D, r, 2.0 * h),
            }
    }

    /// `∇_i W(x_i - x_j)` given `r_ij = x_i - x_j` and its length `r`. Zero at `r = 0`.
    #[inline]
    pub fn gradient(&self, r_ij: &SVector<f64, D>, r: f64) -> SVector<f64, D> {
        if r <= 0.0 {
            return SVector::zeros();
        }
        r_ij * Self::gradient_factor(r, self.dw_dr(r))
    }

    /// `W'(r)/r` from the derivative `dw = W'(r)`: the gradient is `r_ij` times it
    /// ([`Kernel::gradient`]; a batch of pairs takes it alone). 0 at `r = 0`.
    #[inline]
    pub fn gradient_factor(r: f64, dw: f64) -> f64 {
        if r <= 0.0 { 0.0 } else { dw / r }
    }
}
