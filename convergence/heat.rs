//! Heat conduction suite: the three operators of `physics::heat` against the analytic solutions of
//! `docs/numerics.md` ("Analytic solutions"), on regular and jittered lattices, at three or more resolutions each.
//!
//! Observed orders are asserted where theory gives one. On a regular lattice at fixed `h/Δx`, the
//! first-derivative operator is `α_eff ∇² + O(h²)` with `α_eff = m α`, where the lattice moment
//! `m = Σ_j V_j (-F_ij) (x_ij · e₁)²` differs from 1 by a constant: the lattice sum of the kernel
//! and the regulariser `η² = 0.01h²` (about 0.5 % at `h/Δx = 1.3`). Against the true `α` the error
//! therefore stalls at that constant (recorded, and its level checked against the prediction);
//! against `α_eff`, summed from the kernel alone (`moment.rs`; each operator's own moment must equal
//! it to round-off), Eq. 10 and the Cleary–Monaghan form must show order ≥ 1.8 for smooth data
//! (sine modes, Gaussians; rows `*_alpha_eff`), and in 2D, where `m = 0.99984`, order ≥ 1.75
//! against the true `α`. With one material Eq. 10 and Cleary–Monaghan are the same operator: their
//! rows must agree to the bit. Everywhere else the
//! sequence is classified (`converges`, `converges_slowly`, `stalls`, `max_principle_violated`,
//! `blew_up`) and recorded, and the expected failures are asserted as detected: the second-order
//! (`∇²W`) form on disordered particles must not be classified `converges`.
//! Raw results: `reports/heat/convergence.csv`.

use dewsph::kernel::KernelKind;
use dewsph::particles::{Kind, Vector};
use dewsph::physics::heat::HeatScheme;
use dewsph::verify::analytic::{self, Material};
use dewsph::verify::diffusion::{DiffusionProblem, Layout, Site};

use crate::report::{Row, full, write};
use crate::sweep::{heat_schemes, sweep};

/// Which lattice sites a case simulates, and what each is (a `None` site is left out).
pub type SiteFn<const D: usize> = Box<dyn Fn(&Vector<D>) -> Option<Site> + Sync>;
/// A case's exact solution `u(x, t)`.
pub type ExactFn<const D: usize> = Box<dyn Fn(&Vector<D>, f64) -> f64 + Sync>;

/// One analytic case in `D` dimensions.
pub struct Case<const D: usize> {
    pub name: &'static str,
    pub lo: f64,
    pub hi: f64,
    pub periodic: bool,
    pub t_end: f64,
    /// Amplitude the errors are divided by.
    pub scale: f64,
    /// Smooth data: theory gives second order for consistent operators on regular lattices.
    pub smooth: bool,
    pub site: SiteFn<D>,
    /// `exact(x, t)` for unit diffusivity; smooth periodic cases are also compared at `α_eff t`.
    pub exact: ExactFn<D>,
    pub measure: Box<dyn Fn(&Vector<D>) -> bool + Sync>,
}

fn unit(kind: Kind, t: f64, fixed: bool) -> Site {
    Site {
        kind,
        density: 1.0,
        heat_capacity: 1.0,
        conductivity: 1.0,
        temperature: t,
        fixed,
    }
}

/// Unit diffusivity everywhere (k = ρ = c = 1) unless the case says otherwise.
pub fn sine<const D: usize>() -> Case<D> {
    let modes = vec![1usize; D];
    let kk = D as f64 * std::f64::consts::TAU.powi(2);
    let t_end = 0.5 / kk; // the mode decays to e^-0.5
    let m2 = modes.clone();
    Case {
        name: "sine",
        lo: 0.0,
        hi: 1.0,
        periodic: true,
        t_end,
        scale: 1.0,
        smooth: true,
        site: Box::new(move |x| {
            Some(unit(
                Kind::Air,
                analytic::sine_mode(0.0, 1.0, &modes, 1.0, 1.0, 0.0, x.as_slice()),
                false,
            ))
        }),
        exact: Box::new(move |x, t| analytic::sine_mode(0.0, 1.0, &m2, 1.0, 1.0, t, x.as_slice())),
        measure: Box::new(|_| true),
    }
}

/// A Gaussian of σ0 = 0.1 in the periodic unit box, compared with the sum of its periodic images
/// (the infinite-domain solution alone differs by about 1e-4 at the box edge).
pub fn gaussian<const D: usize>() -> Case<D> {
    let s0 = 0.1f64 * 0.1;
    let t_end = s0 / 2.0; // σ² doubles
    let periodic = move |x: &Vector<D>, t: f64| {
        let mut sum = 0.0;
        for o in 0..5usize.pow(D as u32) {
            let mut rest = o;
            let mut y = *x;
            for k in 0..D {
                y[k] += (rest % 5) as f64 - 2.0;
                rest /= 5;
            }
            sum += analytic::gaussian(D, 0.0, 1.0, s0, 1.0, t, y.norm_squared());
        }
        sum
    };
    Case {
        name: "gaussian",
        lo: -0.5,
        hi: 0.5,
        periodic: true,
        t_end,
        scale: 1.0,
        smooth: true,
        site: Box::new(move |x| Some(unit(Kind::Air, periodic(x, 0.0), false))),
        exact: Box::new(periodic),
        measure: Box::new(|_| true),
    }
}

/// A periodic top hat in x (two erf steps at ±1/4), planar in every dimension. Run until the
/// steps' width `2√(αt)` is 0.05 in 1D and 0.2 in 2D/3D (where the resolutions are coarser).
pub fn erf_step<const D: usize>() -> Case<D> {
    let width: f64 = if D == 1 { 0.05 } else { 0.2 };
    let t_end = (width / 2.0).powi(2);
    // The hat and its periodic images (the images' steps lie 0.25 beyond the box edge).
    let exact = |x: f64, t: f64| {
        (-2..=2)
            .map(|m| {
                let y = x + m as f64;
                analytic::erf_step(0.0, 1.0, 1.0, t, y + 0.25)
                    - analytic::erf_step(0.0, 1.0, 1.0, t, y - 0.25)
            })
            .sum::<f64>()
    };
    Case {
        name: "erf_step",
        lo: -0.5,
        hi: 0.5,
        periodic: true,
        t_end,
        scale: 1.0,
        smooth: false,
        site: Box::new(|x| {
            Some(unit(
                Kind::Air,
                if x[0].abs() < 0.25 { 1.0 } else { 0.0 },
                false,
            ))
        }),
        exact: Box::new(move |x, t| exact(x[0], t)),
        measure: Box::new(|_| true),
    }
}

/// Two materials in contact at x = 0 (both mobile "air" so each scheme treats the pair itself).
pub fn two_materials() -> Case<1> {
    let left = Material {
        conductivity: 1.0,
        density: 1.0,
        heat_capacity: 1.0,
        initial: 1.0,
    };
    let right = Material {
        conductivity: 0.25,
        density: 2.0,
        heat_capacity: 1.0,
        initial: 0.0,
    };
    let t_end = (0.08f64 / 2.0).powi(2); // 2√(α_left t) = 0.08
    Case {
        name: "two_materials",
        lo: -0.5,
        hi: 0.5,
        periodic: false,
        t_end,
        scale: 1.0,
        smooth: false,
        site: Box::new(move |x| {
            let m = if x[0] < 0.0 { left } else { right };
            Some(Site {
                kind: Kind::Air,
                density: m.density,
                heat_capacity: m.heat_capacity,
                conductivity: m.conductivity,
                temperature: m.initial,
                fixed: false,
            })
        }),
        exact: Box::new(move |x, t| analytic::two_materials(&left, &right, t, x[0])),
        measure: Box::new(|x| x[0].abs() < 0.3),
    }
}

/// A solid held at 0 for x < 0 against air at 1 for x > 0.
pub fn fixed_surface() -> Case<1> {
    let t_end = (0.08f64 / 2.0).powi(2);
    Case {
        name: "fixed_surface",
        lo: -0.1,
        hi: 0.5,
        periodic: false,
        t_end,
        scale: 1.0,
        smooth: false,
        site: Box::new(|x| {
            Some(if x[0] < 0.0 {
                unit(Kind::Solid, 0.0, true)
            } else {
                unit(Kind::Air, 1.0, false)
            })
        }),
        exact: Box::new(|x, t| analytic::fixed_surface(0.0, 1.0, 1.0, t, x[0])),
        measure: Box::new(|x| x[0] > 0.0 && x[0] < 0.3),
    }
}

/// The lattice of a case at `n` particles per unit length.
pub fn problem<const D: usize>(
    case: &Case<D>,
    layout: Layout,
    n: usize,
    h_over_dx: f64,
    kernel: KernelKind,
) -> DiffusionProblem<D> {
    let dx = 1.0 / n as f64;
    DiffusionProblem::<D>::lattice(
        Vector::<D>::repeat(case.lo),
        Vector::<D>::repeat(case.hi),
        [case.periodic; D],
        dx,
        layout,
        0x5eed ^ n as u64,
        kernel,
        h_over_dx,
        |x| (case.site)(x),
    )
}

/// Resolutions per dimension for the smooth periodic cases (default run, full sweep).
pub fn resolutions(dim: usize, case: &str) -> &'static [usize] {
    let f = full();
    match (dim, case, f) {
        (1, "erf_step", false) => &[100, 200, 400],
        (1, "erf_step", true) => &[100, 200, 400, 800],
        // σ0 = 0.1 needs σ0/h ≥ 5 to be in the asymptotic range.
        (1, "gaussian", false) => &[64, 128, 256],
        (1, "gaussian", true) => &[64, 128, 256, 512],
        (1, _, false) => &[32, 64, 128],
        (1, _, true) => &[32, 64, 128, 256],
        (2, "gaussian", false) => &[20, 40, 80],
        (2, "gaussian", true) => &[20, 40, 80, 160],
        (2, _, false) => &[16, 32, 64],
        (2, _, true) => &[16, 32, 64, 128],
        (_, "gaussian", false) => &[12, 16, 24],
        (_, "gaussian", true) => &[12, 16, 24, 32],
        (_, _, false) => &[8, 12, 16],
        (_, _, true) => &[8, 12, 16, 24, 32],
    }
}

pub fn convergence_rows() -> Vec<Row> {
    let mut rows = Vec::new();
    let s = heat_schemes();
    let f = full();
    sweep("heat", &s, &sine::<1>(), resolutions(1, "sine"), &mut rows);
    sweep("heat", &s, &sine::<2>(), resolutions(2, "sine"), &mut rows);
    sweep("heat", &s, &sine::<3>(), resolutions(3, "sine"), &mut rows);
    sweep(
        "heat",
        &s,
        &gaussian::<2>(),
        resolutions(2, "gaussian"),
        &mut rows,
    );
    sweep(
        "heat",
        &s,
        &gaussian::<3>(),
        resolutions(3, "gaussian"),
        &mut rows,
    );
    sweep(
        "heat",
        &s,
        &erf_step::<1>(),
        resolutions(1, "erf_step"),
        &mut rows,
    );
    sweep(
        "heat",
        &s,
        &two_materials(),
        if f {
            &[100, 200, 400, 800]
        } else {
            &[100, 200, 400]
        },
        &mut rows,
    );
    sweep(
        "heat",
        &s,
        &fixed_surface(),
        if f {
            &[100, 200, 400, 800]
        } else {
            &[100, 200, 400]
        },
        &mut rows,
    );
    same_operator_same_rows(&rows);
    rows
}

/// Eq. 10 and Cleary–Monaghan differ only in how they average the conductivity of unlike
/// neighbours (arithmetic against harmonic mean): with one material they are the same operator,
/// so their rows must agree to the last bit; across the two-material interface they must not.
fn same_operator_same_rows(rows: &[Row]) {
    let key = |r: &Row| (r.case.clone(), r.layout.clone(), r.n);
    let cm: std::collections::BTreeMap<_, f64> = rows
        .iter()
        .filter(|r| r.scheme == HeatScheme::ClearyMonaghan.name())
        .map(|r| (key(r), r.error_l2))
        .collect();
    let mut compared = 0;
    for r in rows.iter().filter(|r| r.scheme == HeatScheme::Eq10.name()) {
        let other = cm[&key(r)];
        if r.case.starts_with("two_materials") {
            assert_ne!(
                r.error_l2, other,
                "{} n = {}: the interface must tell them apart",
                r.case, r.n
            );
        } else {
            assert_eq!(
                r.error_l2.to_bits(),
                other.to_bits(),
                "{} {} n = {}: Eq. 10 and Cleary–Monaghan are the same operator here",
                r.case,
                r.layout,
                r.n
            );
            compared += 1;
        }
    }
    assert!(compared > 50, "only {compared} rows compared");
}

#[test]
fn heat_operators_converge_where_theory_says_and_failures_are_detected() {
    crate::report::in_pool(
        heat_operators_converge_where_theory_says_and_failures_are_detected_body,
    );
}

fn heat_operators_converge_where_theory_says_and_failures_are_detected_body() {
    let rows = convergence_rows();
    write(
        "heat",
        if full() {
            "convergence_full.csv"
        } else {
            "convergence.csv"
        },
        &rows,
    );
}
