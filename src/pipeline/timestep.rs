//! The adaptive time step: the minimum of every active limit, and which one bound it.
//!
//! Flow limits after Monaghan 1992 and Morris et al. 1997 (`docs/numerics.md`, "Time step limits"), with `h` the smoothing
//! length: CFL `0.25 h/(c + |v|max)`, force `0.25 √(h/|a|max)`, viscous `0.125 h²/ν`. The conduction
//! limit is `CONDUCTION_SAFETY / S` with `S` the Gershgorin bound of the heat operator on the current
//! particles (see [`crate::physics::heat`]): forward Euler is stable for `dt ≤ 1/S`. The vapour
//! diffusion limit is the same bound for the humidity operator (exact for the non-negative weights of
//! the Brookshaw form and Müller's viscosity kernel; for `∇²W` forms with negative weights no step is
//! guaranteed stable, which the humidity suite measures).
//!
//! A scene may split each step's conduction and vapour diffusion into sub-steps
//! (`time.max_diffusion_substeps = K`): their two limits are then `K` times longer, and a step of
//! `dt` is taken as [`diffusion_substeps`]`(dt)` forward-Euler sub-steps of the temperatures and
//! the vapour, each within the explicit limit, with the rates found again between them on the
//! step's positions, before the particles move by `dt`. Where the diffusion is what bounds the
//! step (the diffusivities a graphics scene takes are those of a far stiffer medium than air, and
//! under the implicit pressure solve nothing else binds as soon), the flow's step is then bound
//! by the flow, and each extra sub-step costs the transport's rates alone (a sweep of the pair
//! coefficients the first kept, [`crate::physics::transport::KeptCoefficients`]), not a
//! pressure solve. The particles stand still over a step's sub-steps: a first-order splitting of the
//! transport from the motion, the order forward Euler has anyway (`docs/numerics.md`).

use std::fmt;

use crate::backend::Rates;

/// Courant number of the CFL limit.
pub const CFL: f64 = 0.25;
/// Factor of the force limit.
pub const FORCE: f64 = 0.25;
/// Factor of the viscous limit.
pub const VISCOUS: f64 = 0.125;
/// Fraction of the Gershgorin conduction bound `1/S` taken (margin for round-off and for the
/// operator changing within a step as particles move).
pub const CONDUCTION_SAFETY: f64 = 0.9;

/// Which limit chose a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum DtLimit {
    /// The scene's `time.max_time_step_s`.
    MaxStep,
    /// CFL: `CFL · h/(c + |v|max)`.
    Cfl,
    /// Force: `FORCE · √(h/|a|max)`.
    Force,
    /// Viscous diffusion: `VISCOUS · h²/ν`.
    Viscous,
    /// Conduction: `CONDUCTION_SAFETY / S`, `S` the heat operator's Gershgorin bound.
    Conduction,
    /// Vapour diffusion (the humidity operator's Gershgorin bound).
    Diffusion,
}

impl DtLimit {
    /// Every limit, in tie-breaking order (and the index order of step counts).
    pub const ALL: [DtLimit; 6] = [
        DtLimit::MaxStep,
        DtLimit::Cfl,
        DtLimit::Force,
        DtLimit::Viscous,
        DtLimit::Conduction,
        DtLimit::Diffusion,
    ];

    /// Name in summaries and reports.
    pub fn name(self) -> &'static str {
        match self {
            DtLimit::MaxStep => "max_step",
            DtLimit::Cfl => "cfl",
            DtLimit::Force => "force",
            DtLimit::Viscous => "viscous",
            DtLimit::Conduction => "conduction",
            DtLimit::Diffusion => "diffusion",
        }
    }
}

impl fmt::Display for DtLimit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The constants of the flow limits; `None` switches a limit off.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Smoothing length `h`, m.
    pub smoothing_length: f64,
    /// Largest step the scene allows, s (always active).
    pub max_step: f64,
    /// Speed of sound (flow scenes only).
    pub sound_speed: Option<f64>,
    /// Kinematic viscosity (flow scenes with ν > 0).
    pub viscosity: Option<f64>,
    /// Whether the conduction limit applies (heat pass present).
    pub conduction: bool,
    /// Whether the vapour-diffusion limit applies (humidity pass present).
    pub diffusion: bool,
    /// The most sub-steps a step's diffusion may take (`time.max_diffusion_substeps`; 1: none).
    pub diffusion_substeps: usize,
}

/// Every active limit, in the order of [`DtLimit::ALL`].
pub fn candidates(l: &Limits, r: &Rates) -> Vec<(DtLimit, f64)> {
    let h = l.smoothing_length;
    let mut out = vec![(DtLimit::MaxStep, l.max_step)];
    if let Some(c) = l.sound_speed {
        out.push((DtLimit::Cfl, CFL * h / (c + r.max_speed)));
        if r.max_acceleration > 0.0 {
            out.push((DtLimit::Force, FORCE * (h / r.max_acceleration).sqrt()));
        }
    }
    if let Some(nu) = l.viscosity.filter(|&nu| nu > 0.0) {
        out.push((DtLimit::Viscous, VISCOUS * h * h / nu));
    }
    // `K` sub-steps each within the explicit limit (for K = 1, `0.9 · 1` is 0.9: the same bits).
    let k = l.diffusion_substeps as f64;
    if l.conduction && r.conduction_stiffness > 0.0 {
        out.push((
            DtLimit::Conduction,
            CONDUCTION_SAFETY * k / r.conduction_stiffness,
        ));
    }
    if l.diffusion && r.diffusion_stiffness > 0.0 {
        out.push((
            DtLimit::Diffusion,
            CONDUCTION_SAFETY * k / r.diffusion_stiffness,
        ));
    }
    out
}

/// How many sub-steps a step of `dt` splits the conduction and vapour diffusion into: the fewest
/// that keep each within both explicit limits, `⌈dt S / CONDUCTION_SAFETY⌉` for the stiffer
/// operator's bound `S`, at least 1 and at most `l.diffusion_substeps` (a `dt` [`choose`] gave is
/// within that many: the clamp only takes up the last bit of rounding). 1 where the scene does not
/// sub-step.
pub fn diffusion_substeps(l: &Limits, r: &Rates, dt: f64) -> usize {
    if l.diffusion_substeps <= 1 {
        return 1;
    }
    let mut stiffness = 0.0f64;
    if l.conduction {
        stiffness = stiffness.max(r.conduction_stiffness);
    }
    if l.diffusion {
        stiffness = stiffness.max(r.diffusion_stiffness);
    }
    let n = (dt * stiffness / CONDUCTION_SAFETY).ceil();
    // `ceil` of a non-negative finite number; a NaN falls to 1 (the state check names it).
    if n >= 1.0 {
        (n as usize).min(l.diffusion_substeps)
    } else {
        1
    }
}

/// The step the flow and its diffusion allow: the smallest of the limits but the scene's
/// `max_time_step_s` (infinite where none binds). Under the implicit solver the particle shift is
/// set per this step ([`crate::physics::iisph::step_fraction`]), and so is a correction per flow
/// step ([`crate::physics::iisph::correction_share`]).
pub fn flow_step(l: &Limits, r: &Rates) -> f64 {
    candidates(l, r)
        .into_iter()
        .filter(|&(k, _)| k != DtLimit::MaxStep)
        .fold(f64::INFINITY, |m, (_, dt)| m.min(dt))
}

/// The step and the limit that bound it (the first of equal minima in [`DtLimit::ALL`] order).
pub fn choose(l: &Limits, r: &Rates) -> (f64, DtLimit) {
    candidates(l, r)
        .into_iter()
        .fold((f64::INFINITY, DtLimit::MaxStep), |best, (k, dt)| {
            if dt < best.0 { (dt, k) } else { best }
        })
}
