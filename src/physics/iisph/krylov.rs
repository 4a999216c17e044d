//! The conjugate gradients of a solve ([`super::solve_reusing`]): preconditioned by `K`'s
//! diagonal, projected onto `y` of zero mean where no wall holds the pressure's level, and, at
//! the moved positions, carrying `G(y)` and `K y` along with `y`. Every dot product is summed in
//! particle order, so the iterates are the same bits with any number of threads.

use super::operator::{PairGradients, apply};
use super::{IisphFields, SolveReport};
use crate::particles::Vector;

/// What the conjugate-gradient iterations of a solve read: the operator's pair gradients and
/// weights, the Jacobi preconditioner and the projection onto `y` of zero mean without walls.
pub(super) struct Krylov<'a, 'b, const D: usize, P: Fn(&mut [f64])> {
    pub(super) pairs: &'a PairGradients<'b, D>,
    pub(super) f: &'a IisphFields<'a, D>,
    pub(super) w: &'a [f64],
    pub(super) precondition: &'a [f64],
    pub(super) project: &'a P,
}

impl<const D: usize, P: Fn(&mut [f64])> Krylov<'_, '_, D, P> {
    /// Preconditioned conjugate gradients on `K y = b` from `y` and its residual `r = b − K y`,
    /// until `stop(r)` says converged or after `limit` iterations; returns the last report with
    /// the iterations taken. `g` and `ky` are scratch; `carried`, where given, holds `G(y)` and
    /// `K y` on entry and is kept so.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn iterate(
        &self,
        y: &mut [f64],
        r: &mut [f64],
        limit: usize,
        g: &mut [Vector<D>],
        ky: &mut [f64],
        mut carried: Option<&mut (Vec<Vector<D>>, Vec<f64>)>,
        stop: &impl Fn(&[f64]) -> SolveReport,
    ) -> SolveReport {
        let n = y.len();
        let mut report = stop(r);
        let mut z: Vec<f64> = (0..n).map(|i| r[i] * self.precondition[i]).collect();
        (self.project)(&mut z);
        let mut d = z.clone();
        let mut rz = dot(r, &z);
        while rz > 0.0 && !report.converged && report.iterations < limit {
            apply(self.pairs, self.f, self.w, &d, g, ky);
            let dkd = dot(&d, ky);
            if dkd <= 0.0 {
                break;
            }
            let alpha = rz / dkd;
            for i in 0..n {
                y[i] += alpha * d[i];
                r[i] -= alpha * ky[i];
            }
            if let Some((gy, kyy)) = carried.as_deref_mut() {
                for i in 0..n {
                    gy[i] += g[i] * alpha;
                    kyy[i] += alpha * ky[i];
                }
            }
            (self.project)(r);
            for i in 0..n {
                z[i] = r[i] * self.precondition[i];
            }
            (self.project)(&mut z);
            let rz_new = dot(r, &z);
            let beta = rz_new / rz;
            rz = rz_new;
            for i in 0..n {
                d[i] = z[i] + beta * d[i];
            }
            let iterations = report.iterations + 1;
            report = stop(r);
            report.iterations = iterations;
        }
        report
    }
}

/// `Σ a_i b_i` in particle order (the same bits with any thread count).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
