//! The heat operator as a sparse matrix: `dT/dt = A T`, with `A_ij = c_ij` and
//! `A_ii = -Σ_j c_ij` for the active particles (fixed-temperature particles are rows of zeros and
//! enter the active rows through `c_ij`, so they stay in `T`).
//!
//! Used to compute the operator's spectrum (faer's dense eigenvalue solvers on moderate sizes),
//! which tells where forward Euler stops being stable (`dt < 2/λ` for real negative eigenvalues),
//! and by the implicit integrators.

use faer::sparse::{SparseColMat, Triplet};

use super::{HeatScheme, RowConstants, ThermalFields};
use crate::physics::Neighborhood;

/// Assembles `A` (n × n, CSC, f64).
pub fn assemble<const D: usize>(
    scheme: HeatScheme,
    nb: &Neighborhood<D>,
    fields: &ThermalFields,
    active: impl Fn(usize) -> bool,
) -> SparseColMat<usize, f64> {
    let n = nb.position.len();
    let mut t = Vec::with_capacity(nb.neighbors.pairs() + n);
    for i in 0..n {
        if !active(i) {
            continue;
        }
        let mut diag = 0.0;
        let own = RowConstants::of(fields, i);
        nb.for_each(i, |j, _, r| {
            let c = own.pair(scheme, nb, fields, j, r);
            if c != 0.0 {
                t.push(Triplet::new(i, j, c));
                diag -= c;
            }
        });
        t.push(Triplet::new(i, i, diag));
    }
    SparseColMat::try_new_from_triplets(n, n, &t).expect("triplets are in range")
}

/// The spectrum of `A` summarised for stability.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spectrum {
    /// `max |λ|`, 1/s.
    pub radius: f64,
    /// `max Re λ`, 1/s: positive means some mode grows whatever the time step.
    pub max_real: f64,
    /// `max |Im λ| / radius`: 0 for a symmetric operator.
    pub max_imag_ratio: f64,
}

/// Eigenvalues of `A` by faer's dense non-symmetric solver (O(n³): meant for n up to a few
/// thousand).
pub fn spectrum(a: &SparseColMat<usize, f64>) -> Spectrum {
    let dense = a.to_dense();
    let ev = dense.eigenvalues().expect("eigenvalue iteration converges");
    let radius = ev
        .iter()
        .map(|z| (z.re * z.re + z.im * z.im).sqrt())
        .fold(0.0, f64::max);
    let max_real = ev.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    let max_imag = ev.iter().map(|z| z.im.abs()).fold(0.0, f64::max);
    Spectrum {
        radius,
        max_real,
        max_imag_ratio: if radius > 0.0 { max_imag / radius } else { 0.0 },
    }
}

/// `y = A x`.
pub fn apply(a: &SparseColMat<usize, f64>, x: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; a.nrows()];
    let (cp, ri, v) = (a.col_ptr(), a.row_idx(), a.val());
    for col in 0..a.ncols() {
        for k in cp[col]..cp[col + 1] {
            y[ri[k]] += v[k] * x[col];
        }
    }
    y
}
