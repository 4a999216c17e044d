//! Stability of the heat operators from their spectra (`docs/numerics.md`, "Time step limits"): each operator assembled as a
//! sparse matrix (faer), its eigenvalues computed (faer's dense solver), and forward Euler checked to
//! stay bounded just below `dt = 2/λ` and to blow up just above it. Also the robustness cases of the
//! heat issue: coincident particles, strong disorder, and a density jump. Raw results:
//! `reports/heat/stability.csv`, `reports/heat/robustness.csv`.

use serde::Serialize;

use dewsph::domain::Domain;
use dewsph::kernel::{Kernel, KernelKind};
use dewsph::neighbor::brute_force;
use dewsph::particles::{Kind, Vector};
use dewsph::physics::Neighborhood;
use dewsph::physics::heat::{HeatScheme, ThermalFields, matrix, pair_coefficient};
use dewsph::pipeline::timestep::CONDUCTION_SAFETY;
use dewsph::verify::analytic::{self, Material};
use dewsph::verify::diffusion::{DiffusionProblem, Layout, Site, SplitMix, Status};

use crate::report::write_rows;

#[derive(Serialize)]
struct StabilityRow {
    dim: usize,
    layout: String,
    scheme: String,
    n: usize,
    h_over_dx: f64,
    spectral_radius_per_s: f64,
    max_real_per_s: f64,
    max_imag_over_radius: f64,
    gershgorin_per_s: f64,
    /// `2/λ`: the largest stable forward-Euler step.
    dt_euler_max_s: f64,
    /// The pipeline's conduction limit, `CONDUCTION_SAFETY / S`.
    dt_limiter_s: f64,
    /// `dt_limiter / dt_euler_max` (≤ 1 is safe).
    limiter_fraction: f64,
    /// `C` in `dt_max = C h²/α` for this code's `h` (smoothing length).
    c_stability: f64,
    /// Forward Euler at 0.98·2/λ: growth of ‖T‖₂ over the test (≤ 1 means bounded).
    growth_below: f64,
    /// Forward Euler at 1.02·2/λ.
    growth_above: f64,
}

fn site(t: f64) -> Site {
    Site {
        kind: Kind::Air,
        density: 1.0,
        heat_capacity: 1.0,
        conductivity: 1.0,
        temperature: t,
        fixed: false,
    }
}

/// ‖T(N)‖₂ / ‖T(0)‖₂ after `steps` forward-Euler steps of `dT/dt = A T`.
fn euler_growth(
    a: &faer::sparse::SparseColMat<usize, f64>,
    t0: &[f64],
    dt: f64,
    steps: usize,
) -> f64 {
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let mut t = t0.to_vec();
    for _ in 0..steps {
        let at = matrix::apply(a, &t);
        for (x, d) in t.iter_mut().zip(&at) {
            *x += dt * d;
        }
    }
    norm(&t) / norm(t0)
}

fn stability<const D: usize>(n: usize, rows: &mut Vec<StabilityRow>) {
    for layout in [Layout::Regular, Layout::Jitter(0.1), Layout::Jitter(0.25)] {
        let dx = 1.0 / n as f64;
        let p = DiffusionProblem::<D>::lattice(
            Vector::zeros(),
            Vector::repeat(1.0),
            [true; D],
            dx,
            layout,
            77,
            KernelKind::CubicSpline,
            1.3,
            |_| Some(site(0.0)),
        );
        let mut rng = SplitMix(5);
        let t0: Vec<f64> = (0..p.particles.len()).map(|_| rng.symmetric()).collect();
        for scheme in HeatScheme::ALL {
            let a = p.matrix(scheme);
            let spec = matrix::spectrum(&a);
            let (_, s) = p.rate(scheme);
            let dt_max = 2.0 / spec.radius;
            let unstable_anyway = spec.max_real > 1e-9 * spec.radius;
            let steps = 800;
            let below = euler_growth(&a, &t0, 0.98 * dt_max, steps);
            let above = euler_growth(&a, &t0, 1.02 * dt_max, steps);
            let h = 1.3 * dx;
            let row = StabilityRow {
                dim: D,
                layout: layout.name(),
                scheme: scheme.name().into(),
                n,
                h_over_dx: 1.3,
                spectral_radius_per_s: spec.radius,
                max_real_per_s: spec.max_real,
                max_imag_over_radius: spec.max_imag_ratio,
                gershgorin_per_s: s,
                dt_euler_max_s: dt_max,
                dt_limiter_s: CONDUCTION_SAFETY / s,
                limiter_fraction: CONDUCTION_SAFETY / s / dt_max,
                c_stability: dt_max / (h * h),
                growth_below: below,
                growth_above: above,
            };
            eprintln!(
                "stability {D}D {:>10} {:>15}: λ = {:.4e}, max Re λ = {:.2e}, S = {:.4e}, 2/λ = {:.3e} (C = {:.3}), limiter uses {:.2} of it; growth below {below:.3e}, above {above:.3e}",
                row.layout,
                row.scheme,
                spec.radius,
                spec.max_real,
                s,
                dt_max,
                row.c_stability,
                row.limiter_fraction
            );
            // Gershgorin: λ ≤ 2S, so the limiter's 0.9/S is always below 2/λ.
            assert!(
                spec.radius <= 2.0 * s * (1.0 + 1e-12),
                "{D}D {scheme:?}: λ above the Gershgorin bound"
            );
            assert!(row.limiter_fraction < 1.0);
            if !unstable_anyway {
                assert!(
                    below <= 1.0 + 1e-9,
                    "{D}D {} {scheme:?}: forward Euler grew ({below}) just below 2/λ",
                    layout.name()
                );
                assert!(
                    above > 10.0,
                    "{D}D {} {scheme:?}: forward Euler did not blow up ({above}) just above 2/λ",
                    layout.name()
                );
            }
            if matches!(scheme, HeatScheme::Eq10 | HeatScheme::ClearyMonaghan) {
                assert!(
                    !unstable_anyway,
                    "{D}D {} {scheme:?}: a first-derivative operator has a growing mode (max Re λ = {})",
                    layout.name(),
                    spec.max_real
                );
            }
            rows.push(row);
        }
    }
}

#[derive(Serialize)]
struct RobustnessRow {
    case: String,
    scheme: String,
    kernel: String,
    dim: usize,
    /// The measured quantity (see `case`).
    value: f64,
    finite: bool,
    note: String,
}

/// Two particles at distance `d`: the pair coefficient `c_ij` (1/s for unit properties).
fn coincident(rows: &mut Vec<RobustnessRow>) {
    for kind in [
        KernelKind::CubicSpline,
        KernelKind::WendlandC2,
        KernelKind::MullerSpiky,
    ] {
        let h = 1.0;
        let k = Kernel::<2>::new(kind, h);
        for (label, d) in [
            ("distance_0", 0.0),
            ("distance_1e-12h", 1e-12 * h),
            ("distance_0.5h", 0.5 * h),
        ] {
            let pos = vec![Vector::<2>::zeros(), Vector::<2>::new(d, 0.0)];
            let dom = Domain::open(Vector::<2>::repeat(-5.0), Vector::<2>::repeat(5.0));
            let nbrs = brute_force(&pos, &dom, k.support_radius());
            let nb = Neighborhood {
                position: &pos,
                neighbors: &nbrs,
                kernel: &k,
                domain: &dom,
            };
            let f = ThermalFields {
                kind: &[Kind::Air; 2],
                mass: &[1.0; 2],
                density: &[1.0; 2],
                heat_capacity: &[1.0; 2],
                conductivity: &[1.0; 2],
                temperature: &[1.0, 0.0],
            };
            for scheme in HeatScheme::ALL {
                let c = pair_coefficient(scheme, &nb, &f, 0, 1, d);
                let note = match (scheme, c.is_finite()) {
                    (_, false) => "non-finite".to_string(),
                    (HeatScheme::SecondOrder, true) if c < 0.0 => {
                        "finite, anti-diffusive (negative weight)".into()
                    }
                    (_, true) => "finite".into(),
                };
                rows.push(RobustnessRow {
                    case: format!("coincident_{label}"),
                    scheme: scheme.name().into(),
                    kernel: kind.name().into(),
                    dim: 2,
                    value: c,
                    finite: c.is_finite(),
                    note,
                });
                if matches!(scheme, HeatScheme::Eq10 | HeatScheme::ClearyMonaghan) {
                    assert!(
                        c.is_finite() && c >= 0.0,
                        "{scheme:?} {kind:?} at {label}: c = {c}"
                    );
                }
            }
        }
    }
}

/// Strong disorder: particles uniformly random in a periodic 2D box (no lattice at all), a sine mode.
fn disordered(rows: &mut Vec<RobustnessRow>) {
    let case = crate::heat::sine::<2>();
    for scheme in HeatScheme::ALL {
        let mut p =
            crate::heat::problem(&case, Layout::Jitter(0.5), 32, 1.3, KernelKind::CubicSpline);
        let (lo, hi) = p.temperature_range();
        let out = p.run_explicit(scheme, 0.5, case.t_end);
        let blew = matches!(out.status, Status::BlewUp { .. });
        let (l2, _) = if blew {
            (f64::INFINITY, 0.0)
        } else {
            p.errors(|x| (case.exact)(x, case.t_end), |_| true, 1.0)
        };
        let (tlo, thi) = p.temperature_range();
        let overshoot = ((lo - tlo).max(thi - hi)).max(0.0) / (hi - lo);
        let note = if blew {
            format!("blew up at step {}", out.steps)
        } else if overshoot > 1e-9 {
            format!("maximum principle violated by {overshoot:.2e} of the range")
        } else {
            "bounded, maximum principle kept".into()
        };
        eprintln!(
            "robustness disorder ±0.5Δx {:>15}: error {l2:.3e}; {note}",
            scheme.name()
        );
        if matches!(scheme, HeatScheme::Eq10 | HeatScheme::ClearyMonaghan) {
            assert!(
                !blew && overshoot <= 1e-9,
                "{scheme:?} on strong disorder: {note}"
            );
        }
        rows.push(RobustnessRow {
            case: "disorder_0.5dx_sine_2d_error_l2".into(),
            scheme: scheme.name().into(),
            kernel: "cubic_spline".into(),
            dim: 2,
            value: l2,
            finite: !blew,
            note,
        });
    }
}

/// A density jump of 10 at x = 0 (same diffusivity on both sides, so k jumps too): error against
/// the two-material solution and the drift of Σ m c T.
fn density_jump(rows: &mut Vec<RobustnessRow>) {
    let left = Material {
        conductivity: 1.0,
        density: 1.0,
        heat_capacity: 1.0,
        initial: 1.0,
    };
    let right = Material {
        conductivity: 10.0,
        density: 10.0,
        heat_capacity: 1.0,
        initial: 0.0,
    };
    let t_end = (0.08f64 / 2.0).powi(2);
    for scheme in HeatScheme::ALL {
        let mut p = DiffusionProblem::<1>::lattice(
            Vector::<1>::new(-0.5),
            Vector::<1>::new(0.5),
            [false],
            1.0 / 400.0,
            Layout::Regular,
            1,
            KernelKind::CubicSpline,
            1.3,
            |x| {
                let m = if x[0] < 0.0 { left } else { right };
                Some(Site {
                    kind: Kind::Air,
                    density: m.density,
                    heat_capacity: m.heat_capacity,
                    conductivity: m.conductivity,
                    temperature: m.initial,
                    fixed: false,
                })
            },
        );
        let e0 = p.thermal_energy();
        let out = p.run_explicit(scheme, 0.5, t_end);
        let blew = matches!(out.status, Status::BlewUp { .. });
        let (l2, _) = if blew {
            (f64::INFINITY, 0.0)
        } else {
            p.errors(
                |x| analytic::two_materials(&left, &right, t_end, x[0]),
                |x| x[0].abs() < 0.3,
                1.0,
            )
        };
        let drift = (p.thermal_energy() - e0) / e0;
        eprintln!(
            "robustness density jump ×10 {:>15}: error {l2:.3e}, energy drift {drift:.3e}",
            scheme.name()
        );
        if scheme == HeatScheme::ClearyMonaghan {
            assert!(
                drift.abs() < 1e-12 && l2 < 0.01,
                "Cleary–Monaghan at a density jump: error {l2}, drift {drift}"
            );
        }
        rows.push(RobustnessRow {
            case: "density_jump_x10_error_l2".into(),
            scheme: scheme.name().into(),
            kernel: "cubic_spline".into(),
            dim: 1,
            value: l2,
            finite: !blew,
            note: format!("energy drift {drift:.3e}"),
        });
        rows.push(RobustnessRow {
            case: "density_jump_x10_energy_drift".into(),
            scheme: scheme.name().into(),
            kernel: "cubic_spline".into(),
            dim: 1,
            value: drift,
            finite: drift.is_finite(),
            note: String::new(),
        });
    }
}

#[test]
fn spectra_bound_the_explicit_step_and_robustness_cases_are_recorded() {
    crate::report::in_pool(spectra_bound_the_explicit_step_and_robustness_cases_are_recorded_body);
}

fn spectra_bound_the_explicit_step_and_robustness_cases_are_recorded_body() {
    let mut rows = Vec::new();
    stability::<1>(64, &mut rows);
    stability::<2>(16, &mut rows);
    stability::<3>(8, &mut rows);
    write_rows("heat", "stability.csv", &rows);
    let mut robust = Vec::new();
    coincident(&mut robust);
    disordered(&mut robust);
    density_jump(&mut robust);
    write_rows("heat", "robustness.csv", &robust);
}
