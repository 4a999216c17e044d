//! The run's health: the error that stops a run, and the state check that names the step, the
//! particle and the quantity. It sits below both the pipeline and the back ends (each device back
//! end answers the check its own way), so neither imports the other for it.

use std::fmt;

use crate::particles::Particles;
use crate::physics::convection::{ConvectionModel, Singularity};

/// A run that cannot go on.
#[derive(Clone, Debug, PartialEq)]
pub enum RunError {
    /// A quantity became NaN or infinite.
    NonFinite {
        /// Step at which the check failed.
        step: u64,
        /// Id of the particle (stable across reorders).
        particle: u32,
        /// Which quantity went bad (`position`, `velocity`, `density`, `pressure`, `temperature`).
        quantity: &'static str,
        /// The offending value (NaN or ±∞).
        value: f64,
    },
    /// A temperature reached a singularity of Eq. 1 or Eq. 2.
    Singular {
        /// Step at which the check failed.
        step: u64,
        /// Id of the particle (stable across reorders).
        particle: u32,
        /// The particle's temperature, °C.
        temperature_c: f64,
        /// The singular temperature it reached, °C: `-1/σ_ρ` for Eq. 1, `T_max` for Eq. 2.
        limit_c: f64,
        /// Which equation is singular there (`Eq. 1` or `Eq. 2`).
        equation: &'static str,
    },
    /// The weakly compressible flow left its range: a Mach number or a density variation past the
    /// scene's threshold.
    Compressibility {
        /// Step at which the check failed.
        step: u64,
        /// Id of the worst particle (stable across reorders).
        particle: u32,
        /// Which quantity passed its threshold.
        quantity: &'static str,
        /// Its value at that particle.
        value: f64,
        /// The threshold.
        limit: f64,
        /// The scene key that sets the threshold.
        key: &'static str,
        /// Whether the pressure is the implicit solve's (`fluid.pressure_solver = "iisph"`), which
        /// the sound speed does not bound, so the remedy the message names differs.
        implicit: bool,
        /// Whether the implicit solve's density correction is spread over the flow's steps
        /// (`fluid.density_correction = "per_flow_step"`): its spread is then the first remedy,
        /// and the step's cap no longer sets how fast the error is taken away.
        spread: bool,
    },
    /// An output file could not be written.
    Io {
        /// The file that could not be written.
        path: String,
        /// The underlying I/O error, as text.
        message: String,
    },
    /// The chosen back end cannot run this scene (no adapter, an unsupported feature).
    Backend {
        /// What the back end could not do, ready to print.
        message: String,
    },
}

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunError::NonFinite {
                step,
                particle,
                quantity,
                value,
            } => {
                write!(
                    f,
                    "step {step}: particle {particle}: {quantity} became {value}; the run stopped (frames written so far are intact)"
                )
            }
            RunError::Singular {
                step,
                particle,
                temperature_c,
                limit_c,
                equation,
            } => write!(
                f,
                "step {step}: particle {particle}: temperature {temperature_c} °C reached the singularity of {equation} at {limit_c} °C; the run stopped"
            ),
            RunError::Compressibility {
                step,
                particle,
                quantity,
                value,
                limit,
                key,
                implicit,
                spread,
            } => {
                let (what, remedy) = if *implicit && *spread {
                    (
                        "the implicit solve no longer holds the air near its rest density",
                        "lower fluid.density_correction_flow_steps or fluid.density_tolerance, or raise fluid.max_pressure_iterations",
                    )
                } else if *implicit {
                    (
                        "the implicit solve no longer holds the air near its rest density",
                        "lower fluid.density_tolerance or time.max_time_step_s, or raise fluid.max_pressure_iterations",
                    )
                } else {
                    (
                        "the weakly compressible flow is no longer near-incompressible",
                        "raise fluid.sound_speed_m_per_s",
                    )
                };
                write!(
                    f,
                    "step {step}: particle {particle}: {quantity} = {value:.4} passed {limit} ({key}); {what}, so the run stopped (frames written so far are intact; {remedy}, or set fluid.on_compressibility_violation = \"warn\")"
                )
            }
            RunError::Io { path, message } => write!(f, "{path}: cannot write: {message}"),
            RunError::Backend { message } => f.write_str(message),
        }
    }
}

impl std::error::Error for RunError {}

/// Stops a run on the first non-finite quantity or singular temperature, naming the particle by id.
pub fn check_state<const D: usize>(
    p: &Particles<D>,
    conv: &ConvectionModel,
    step: u64,
) -> Result<(), RunError> {
    for i in 0..p.len() {
        let id = p.id[i];
        let bad = |quantity: &'static str, value: f64| RunError::NonFinite {
            step,
            particle: id,
            quantity,
            value,
        };
        for k in 0..D {
            if !p.position[i][k].is_finite() {
                return Err(bad("position", p.position[i][k]));
            }
            if !p.velocity[i][k].is_finite() {
                return Err(bad("velocity", p.velocity[i][k]));
            }
        }
        for (q, v) in [
            ("density", p.density[i]),
            ("pressure", p.pressure[i]),
            ("temperature", p.temperature[i]),
        ] {
            if !v.is_finite() {
                return Err(bad(q, v));
            }
        }
        if let Err(s) = conv.check(p.temperature[i]) {
            let (limit_c, equation) = match s {
                Singularity::RestDensity { limit } => (limit, "Eq. 1"),
                Singularity::Buoyancy { limit } => (limit, "Eq. 2"),
            };
            return Err(RunError::Singular {
                step,
                particle: id,
                temperature_c: p.temperature[i],
                limit_c,
                equation,
            });
        }
    }
    Ok(())
}
