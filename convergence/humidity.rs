//! Humidity suite: the forms of Eq. 12 (kernel Laplacian of the cubic spline, Wendland C2 and
//! Müller's viscosity kernel) and the first-derivative (Brookshaw) form, applied to a specific
//! humidity field, against analytic Fick solutions (Gaussian, erf step, sine modes) in 1D, 2D and 3D
//! on regular and jittered lattices, at three or more resolutions each.
//!
//! Asserted: the vapour mass `Σ m q` is conserved to round-off by every form in every run; the forms
//! with non-negative weights (Brookshaw, Müller viscosity) keep the maximum principle (so never drive
//! RH below zero) and never blow up; the Brookshaw form is second order against `α_eff` on regular
//! lattices for smooth data; the cubic spline form of Eq. 12 is detected as failing on ±0.25Δx jitter.
//! The printed forms' undershoot and overshoot are recorded (`overshoot` column).
//! Raw results: `reports/humidity/convergence.csv`.

use dewsph::kernel::KernelKind;
use dewsph::physics::humidity::HumidityScheme;
use dewsph::verify::diffusion::Operator;

use crate::heat::{erf_step, gaussian, resolutions, sine};
use crate::report::{full, write};
use crate::sweep::{Scheme, sweep};

fn schemes() -> Vec<Scheme> {
    vec![
        Scheme {
            op: Operator::Vapour(HumidityScheme::Eq12(KernelKind::CubicSpline)),
            name: "eq12_cubic",
            non_negative: false,
            second_order: false,
            fails_on_disorder: true,
        },
        Scheme {
            op: Operator::Vapour(HumidityScheme::Eq12(KernelKind::WendlandC2)),
            name: "eq12_wendland_c2",
            non_negative: false,
            second_order: false,
            fails_on_disorder: false,
        },
        Scheme {
            op: Operator::Vapour(HumidityScheme::Eq12(KernelKind::MullerViscosity)),
            name: "eq12_muller_viscosity",
            non_negative: true,
            second_order: false,
            fails_on_disorder: false,
        },
        Scheme {
            op: Operator::Vapour(HumidityScheme::Brookshaw),
            name: "brookshaw",
            non_negative: true,
            second_order: true,
            fails_on_disorder: false,
        },
    ]
}

#[test]
fn humidity_forms_against_fick_solutions() {
    crate::report::in_pool(body);
}

fn body() {
    let s = schemes();
    let mut rows = Vec::new();
    sweep(
        "humidity",
        &s,
        &sine::<1>(),
        resolutions(1, "sine"),
        &mut rows,
    );
    sweep(
        "humidity",
        &s,
        &sine::<2>(),
        resolutions(2, "sine"),
        &mut rows,
    );
    sweep(
        "humidity",
        &s,
        &sine::<3>(),
        resolutions(3, "sine"),
        &mut rows,
    );
    sweep(
        "humidity",
        &s,
        &gaussian::<1>(),
        resolutions(1, "gaussian"),
        &mut rows,
    );
    sweep(
        "humidity",
        &s,
        &gaussian::<2>(),
        resolutions(2, "gaussian"),
        &mut rows,
    );
    sweep(
        "humidity",
        &s,
        &gaussian::<3>(),
        resolutions(3, "gaussian"),
        &mut rows,
    );
    sweep(
        "humidity",
        &s,
        &erf_step::<1>(),
        resolutions(1, "erf_step"),
        &mut rows,
    );
    sweep(
        "humidity",
        &s,
        &erf_step::<2>(),
        resolutions(2, "sine"),
        &mut rows,
    );
    sweep(
        "humidity",
        &s,
        &erf_step::<3>(),
        resolutions(3, "sine"),
        &mut rows,
    );
    write(
        "humidity",
        if full() {
            "convergence_full.csv"
        } else {
            "convergence.csv"
        },
        &rows,
    );
}
