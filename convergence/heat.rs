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
use dewsph::verify::diffusion::{DiffusionProblem, Layout, Operator, Site, Status};

use crate::report::{Row, classify, full, with_orders, write};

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

/// Runs one case with forward Euler at half the Gershgorin limit; returns the row, whether it blew
/// up, and (regular periodic lattices) the row measured against `α_eff`.
pub fn run<const D: usize>(
    suite: &str,
    case: &Case<D>,
    scheme: &Scheme,
    layout: Layout,
    n: usize,
    h_over_dx: f64,
) -> (Row, bool, Option<(Row, f64)>) {
    let mut p = problem(case, layout, n, h_over_dx, KernelKind::CubicSpline);
    let moment = (layout == Layout::Regular && case.periodic).then(|| {
        // The moment comes from the kernel alone; the operator's own (applied to x₁²/2) must
        // equal it to round-off, so a constant factor in the operator cannot cancel out.
        let m = crate::moment::lattice::<D>(form_of(scheme.op), h_over_dx);
        let measured = lattice_moment(&p, scheme.op);
        assert!(
            (measured - m).abs() <= 1e-10 * m.abs(),
            "{} {} n = {n}: the operator's lattice moment {measured} differs from the kernel's {m}",
            case.name,
            scheme.name
        );
        m
    });
    let (lo, hi) = p.temperature_range();
    let mass0 = p.field_mass();
    let out = p.run_explicit(scheme.op, 0.5, case.t_end);
    let blew = matches!(out.status, Status::BlewUp { .. });
    let (l2, linf) = if blew {
        (f64::INFINITY, f64::INFINITY)
    } else {
        p.errors(
            |x| (case.exact)(x, case.t_end),
            |x| (case.measure)(x),
            case.scale,
        )
    };
    let (tlo, thi) = p.temperature_range();
    let overshoot = ((lo - tlo).max(thi - hi)).max(0.0) / (hi - lo);
    if !blew && matches!(scheme.op, Operator::Vapour(_)) {
        // Every humidity form conserves the vapour mass Σ m q to round-off, whatever the layout.
        let drift = (p.field_mass() - mass0).abs()
            / p.particles
                .mass
                .iter()
                .zip(&p.particles.temperature)
                .map(|(m, u)| m * u.abs())
                .sum::<f64>();
        assert!(
            drift < 1e-12,
            "{} {} {} n = {n}: vapour mass drifted by {drift}",
            case.name,
            scheme.name,
            layout.name()
        );
    }
    let row = Row {
        suite: suite.into(),
        case: format!("{}_{}d", case.name, D),
        scheme: scheme.name.into(),
        layout: layout.name(),
        dim: D,
        n,
        h_over_dx,
        dt_s: out.dt,
        t_end_s: case.t_end,
        error_l2: l2,
        error_linf: linf,
        observed_order: None,
        wall_s: out.wall_s,
        outcome: String::new(),
        overshoot: if blew { f64::INFINITY } else { overshoot },
    };
    let effective = moment.filter(|_| !blew).map(|m| {
        let (l2, linf) = p.errors(
            |x| (case.exact)(x, m * case.t_end),
            |x| (case.measure)(x),
            case.scale,
        );
        (
            Row {
                case: format!("{}_alpha_eff", row.case),
                error_l2: l2,
                error_linf: linf,
                ..row.clone()
            },
            m,
        )
    });
    (row, blew, effective)
}

/// The form of an operator's pair weight, for [`crate::moment`].
pub fn form_of(op: Operator) -> crate::moment::Form {
    use crate::moment::Form;
    use dewsph::physics::humidity::HumidityScheme;
    match op {
        Operator::Heat(HeatScheme::SecondOrder) => Form::KernelLaplacian(KernelKind::CubicSpline),
        Operator::Heat(_) | Operator::Vapour(HumidityScheme::Brookshaw) => Form::FirstDerivative,
        Operator::Vapour(HumidityScheme::Eq12(kind)) => Form::KernelLaplacian(kind),
    }
}

/// The lattice moment `m` at particle 0 (every particle of a regular periodic lattice sees the same
/// neighbourhood): the operator applied to `f = x₁²/2` about particle 0, so that the operator is
/// `m α ∇² + O(h²)`. For the first-derivative form `m = Σ_j V_j (-F_ij) x_ij,1²`.
pub fn lattice_moment<const D: usize>(p: &DiffusionProblem<D>, op: Operator) -> f64 {
    let mut q = DiffusionProblem {
        particles: p.particles.clone(),
        fixed: p.fixed.clone(),
        domain: p.domain,
        kernel: p.kernel,
        neighbors: p.neighbors.clone(),
        spacing: p.spacing,
    };
    let x0 = q.particles.position[0];
    for j in 0..q.particles.len() {
        let d = q.domain.displacement(&q.particles.position[j], &x0);
        q.particles.temperature[j] = 0.5 * d[0] * d[0];
    }
    let (rate, _) = q.rate(op);
    // Unit diffusivity in every case (k = ρ = c = 1, and the vapour operator's D = 1).
    rate[0]
}

/// An operator of a suite, with what theory says of it.
#[derive(Clone, Copy)]
pub struct Scheme {
    pub op: Operator,
    pub name: &'static str,
    /// Non-negative pair weights (first-derivative forms, Müller's viscosity kernel): must keep the
    /// maximum principle and never blow up.
    pub non_negative: bool,
    /// Consistent up to the lattice moment: second order against `α_eff` asserted for smooth data.
    pub second_order: bool,
    /// Expected to fail on ±0.25Δx jitter: asserted as detected (never classified `converges`).
    pub fails_on_disorder: bool,
}

pub fn heat_schemes() -> Vec<Scheme> {
    HeatScheme::ALL
        .iter()
        .map(|&h| {
            let fd = h != HeatScheme::SecondOrder;
            Scheme {
                op: Operator::Heat(h),
                name: h.name(),
                non_negative: fd,
                second_order: fd,
                fails_on_disorder: !fd,
            }
        })
        .collect()
}

const LAYOUTS: [Layout; 3] = [Layout::Regular, Layout::Jitter(0.1), Layout::Jitter(0.25)];

/// Runs a case for every scheme and layout over `ns`; asserts and classifies; appends rows.
pub fn sweep<const D: usize>(
    suite: &str,
    schemes: &[Scheme],
    case: &Case<D>,
    ns: &[usize],
    rows: &mut Vec<Row>,
) {
    for scheme in schemes {
        for layout in LAYOUTS {
            let mut seq = Vec::new();
            let mut eff = Vec::new();
            let mut blew = false;
            for &n in ns {
                let (row, b, e) = run(suite, case, scheme, layout, n, 1.3);
                blew |= b;
                seq.push(row);
                eff.extend(e);
            }
            let mut seq = with_orders(seq);
            let outcome = classify(&seq, blew);
            for r in seq.iter_mut() {
                r.outcome = outcome.into();
            }
            let orders: Vec<f64> = seq.iter().filter_map(|r| r.observed_order).collect();
            eprintln!(
                "{suite} {:>16} {:>22} {:>10}: errors {:?} orders {:?} -> {outcome}",
                seq[0].case,
                scheme.name,
                layout.name(),
                seq.iter()
                    .map(|r| format!("{:.2e}", r.error_l2))
                    .collect::<Vec<_>>(),
                orders
                    .iter()
                    .map(|p| (p * 100.0).round() / 100.0)
                    .collect::<Vec<_>>()
            );
            let consistent = scheme.second_order;
            if !eff.is_empty() {
                let moment = eff[0].1;
                let mut eff_rows = with_orders(eff.into_iter().map(|(r, _)| r).collect());
                let eff_orders: Vec<f64> =
                    eff_rows.iter().filter_map(|r| r.observed_order).collect();
                let eff_outcome = classify(&eff_rows, false);
                for r in eff_rows.iter_mut() {
                    r.outcome = eff_outcome.into();
                }
                eprintln!(
                    "{suite} {:>16} {:>22} {:>10}: lattice moment m = {moment:.6}; against α_eff: errors {:?} orders {:?}",
                    seq[0].case,
                    scheme.name,
                    layout.name(),
                    eff_rows
                        .iter()
                        .map(|r| format!("{:.2e}", r.error_l2))
                        .collect::<Vec<_>>(),
                    eff_orders
                        .iter()
                        .map(|p| (p * 100.0).round() / 100.0)
                        .collect::<Vec<_>>()
                );
                if consistent && case.smooth && D == 2 {
                    // Against the true α too: in 2D the kernel's moment is m = 0.99984, whose stall
                    // (|m - 1| α k² t e^{-α k² t}) lowers the last order from 2.01 to 1.81 on the sine
                    // mode; 1.75 leaves that and no more.
                    for p in &orders {
                        assert!(
                            *p >= 1.75,
                            "{} {} regular: order {p:.2} < 1.75 against the true α ({orders:?})",
                            seq[0].case,
                            scheme.name
                        );
                    }
                }
                if consistent && case.smooth {
                    for p in &eff_orders {
                        assert!(
                            *p >= 1.8,
                            "{} {} regular: order {p:.2} < 1.8 against α_eff ({eff_orders:?})",
                            seq[0].case,
                            scheme.name
                        );
                    }
                }
                let eff_last = eff_rows.last().unwrap().error_l2;
                if consistent
                    && case.name == "sine"
                    && eff_last < 0.1 * seq.last().unwrap().error_l2
                {
                    // Where the stall dominates, it is the moment's: |m - 1| α k² t e^{-α k² t} (to first
                    // order), times the mode's rms 2^{-D/2}.
                    let kk = D as f64 * std::f64::consts::TAU.powi(2);
                    let kt = kk * case.t_end;
                    let predicted =
                        (moment - 1.0).abs() * kt * (-kt).exp() / 2f64.powf(D as f64 / 2.0);
                    let last = seq.last().unwrap().error_l2;
                    assert!(
                        (last - predicted).abs() < 0.2 * predicted,
                        "{} {}: stall {last:e} against the predicted {predicted:e}",
                        seq[0].case,
                        scheme.name
                    );
                }
                rows.extend(eff_rows);
            }
            if scheme.non_negative {
                // Non-negative weights: never blow up, and keep the maximum principle.
                assert!(
                    !blew,
                    "{} {} {}: blew up",
                    seq[0].case,
                    scheme.name,
                    layout.name()
                );
                assert!(
                    seq.iter().all(|r| r.overshoot <= 1e-9),
                    "{} {} {}: maximum principle violated",
                    seq[0].case,
                    scheme.name,
                    layout.name()
                );
            }
            if scheme.fails_on_disorder && layout == Layout::Jitter(0.25) {
                assert_ne!(
                    outcome, "converges",
                    "{} {}: expected to fail on ±0.25Δx jitter, and did not",
                    seq[0].case, scheme.name
                );
            }
            rows.extend(seq);
        }
    }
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
