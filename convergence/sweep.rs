//! Running a case: one operator on one lattice layout at a sequence of resolutions, with the
//! observed orders, the classification and the assertions theory gives (second order against the
//! kernel's lattice moment, the maximum principle of non-negative weights, failures detected).

use dewsph::kernel::KernelKind;
use dewsph::physics::heat::HeatScheme;
use dewsph::verify::diffusion::{DiffusionProblem, Layout, Operator, Status};

use crate::heat::{Case, problem};
use crate::report::{Row, classify, with_orders};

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
                    // Against the true α too: in 2D the kernel's moment is m = 0.99984. Its stall is
                    // the gap between the errors against α and against α_eff; while the
                    // discretisation error (against α_eff) is at least three times that gap at the
                    // finer resolution, the order against the true α must be ≥ 1.75 (measured: 2.03
                    // and 1.81 on the sine mode to n = 64, where the ratio is 4.6). Finer, in the
                    // full sweep, the stall takes over (order 1.38 at n = 128, ratio 1.1): recorded,
                    // not asserted.
                    for (k, p) in orders.iter().enumerate() {
                        let (e_true, e_eff) = (seq[k + 1].error_l2, eff_rows[k + 1].error_l2);
                        if e_eff >= 3.0 * (e_true - e_eff).abs() {
                            assert!(
                                *p >= 1.75,
                                "{} {} regular: order {p:.2} < 1.75 against the true α ({orders:?})",
                                seq[0].case,
                                scheme.name
                            );
                        }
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
