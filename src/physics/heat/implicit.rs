//! Implicit conduction: the θ-method `(I - θ dt A) T⁺ = (I + (1-θ) dt A) T` with faer's sparse LU,
//! θ = 1 backward Euler (first order, L-stable), θ = ½ Crank–Nicolson (second order, A-stable).
//! For stiff conduction, where the explicit limit `dt ≤ 1/S` would force tiny steps. The operator is
//! factorised once per (`A`, `dt`), so static particles pay the factorisation once.

use faer::Mat;
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::Lu;
use faer::sparse::{SparseColMat, Triplet};

use super::matrix::apply;

/// Which θ.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Theta {
    /// θ = 1: first order, L-stable (damps the stiffest modes).
    BackwardEuler,
    /// θ = ½: second order, A-stable (stiff modes oscillate but do not grow).
    CrankNicolson,
}

impl Theta {
    /// The θ of the scheme.
    pub fn value(self) -> f64 {
        match self {
            Theta::BackwardEuler => 1.0,
            Theta::CrankNicolson => 0.5,
        }
    }

    /// Name in the reports' columns.
    pub fn name(self) -> &'static str {
        match self {
            Theta::BackwardEuler => "backward_euler",
            Theta::CrankNicolson => "crank_nicolson",
        }
    }
}

/// A factorised θ-step for a fixed operator and time step.
pub struct ThetaStepper {
    a: SparseColMat<usize, f64>,
    lu: Lu<usize, f64>,
    dt: f64,
    theta: f64,
}

impl ThetaStepper {
    /// Factorises `I - θ dt A`.
    pub fn new(a: SparseColMat<usize, f64>, dt: f64, theta: Theta) -> Self {
        let theta = theta.value();
        let n = a.nrows();
        let mut t = Vec::with_capacity(a.compute_nnz() + n);
        let (cp, ri, v) = (a.col_ptr(), a.row_idx(), a.val());
        for col in 0..n {
            for k in cp[col]..cp[col + 1] {
                t.push(Triplet::new(ri[k], col, -theta * dt * v[k]));
            }
            t.push(Triplet::new(col, col, 1.0));
        }
        let m = SparseColMat::try_new_from_triplets(n, n, &t).expect("in range");
        let lu = m
            .sp_lu()
            .expect("I - θ dt A is non-singular for a diffusive A");
        ThetaStepper { a, lu, dt, theta }
    }

    /// The time step the operator was factorised for, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Advances `t` by one step.
    pub fn step(&self, t: &mut [f64]) {
        let at = apply(&self.a, t);
        let mut rhs = Mat::<f64>::from_fn(t.len(), 1, |i, _| {
            t[i] + (1.0 - self.theta) * self.dt * at[i]
        });
        self.lu.solve_in_place(rhs.as_mut());
        for (i, v) in t.iter_mut().enumerate() {
            *v = rhs[(i, 0)];
        }
    }
}
