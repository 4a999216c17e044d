//! The `[fluid]` table: its validation, the dimensionless numbers of a scene's flow, and the
//! sound-speed rule of weakly compressible SPH (`docs/numerics.md`, "Compressibility").
//!
//! The rule: a WCSPH fluid's density varies by about `(U/c)²`, so keeping that under 1 % takes
//! `c ≥ 10 max(U, √(g H))`, `U` the larger of the initial speeds and the buoyant speed
//! `√((g β ΔT + Δa₂) H)` (`Δa₂` the spread of Eq. 2's acceleration over the scene's temperatures),
//! and `√(g H)` the hydrostatic term, which the Boussinesq form removes.

use super::check::Checker;
use super::schema::FluidFile;
use super::*;

/// Largest Mach number a run accepts by default: the rule designs for `Ma ≤ 0.1` (density
/// variation ~1 %); at 0.3 compressibility changes the flow by ~`Ma²/2` ≈ 5 %, where weakly
/// compressible SPH stops being an approximation of incompressible flow.
pub const DEFAULT_MAX_MACH: f64 = 0.3;
/// Largest density variation `|ρ/ρ_rest − 1|` a run accepts by default: five times the rule's
/// design value, the same `Ma²/2` bound at `Ma ≈ 0.3`.
pub const DEFAULT_MAX_DENSITY_VARIATION: f64 = 0.05;
/// The factor of the sound-speed rule, `c ≥ RULE_FACTOR · U`.
pub const RULE_FACTOR: f64 = 10.0;
/// IISPH's default mean density error: 0.1 %, ten times below the sound-speed rule's design
/// variation.
pub const DEFAULT_DENSITY_TOLERANCE: f64 = 1e-3;
/// IISPH's default iteration limit.
pub const DEFAULT_MAX_PRESSURE_ITERATIONS: usize = 100;

/// A scene's flow in numbers: the scales the sound-speed rule uses and the dimensionless groups a
/// user compares with a real flow. Diffusivities are the scene's (effective) ones.
#[derive(Clone, Debug, PartialEq)]
pub struct FlowNumbers {
    /// `H`: the air's extent along gravity (the longest extent without gravity), m; also the
    /// length of `Ra`.
    pub height_m: f64,
    /// `ΔT`: the spread of every initial and held temperature (air, solids, ambient), K.
    pub delta_t_k: f64,
    /// `β = σ_ρ/(1 + σ_ρ T_ref)`, Eq. 1's expansion coefficient at the reference temperature, 1/K.
    pub beta_per_k: f64,
    /// `T_ref`, °C: the Boussinesq reference, or the mean initial air temperature.
    pub reference_temperature_c: f64,
    /// `√((g β ΔT + Δa₂) H)`, m/s.
    pub buoyant_speed: f64,
    /// The largest initial air speed, m/s.
    pub initial_speed: f64,
    /// `√(g H)` in the full-gravity form, 0 in the Boussinesq form, m/s.
    pub hydrostatic_speed: f64,
    /// `10 max(U, √(g H))`, m/s.
    pub required_sound_speed: f64,
    /// The scene's `c`, m/s.
    pub sound_speed: f64,
    /// `max(U, √(g H))² / c²`, the density variation to expect.
    pub expected_density_variation: f64,
    /// Thermal diffusivity of the air `α = k/(ρ0 c_p)`, m²/s.
    pub thermal_diffusivity: f64,
    /// Kinematic viscosity `ν`, m²/s.
    pub viscosity: f64,
    /// Vapour diffusivity `D`, m²/s (`None` without humidity).
    pub vapour_diffusivity: Option<f64>,
    /// `Ra = g β ΔT H³/(ν α)` (`None` without viscosity).
    pub rayleigh: Option<f64>,
    /// `Pr = ν/α`.
    pub prandtl: f64,
    /// `Le = α/D` (`None` without humidity).
    pub lewis: Option<f64>,
    /// The air's mass, kg (at rest density, without the hydrostatic compression).
    pub air_mass_kg: f64,
    /// `½ M g β ΔT H`, the kinetic energy buoyancy can supply to the air, J: the potential energy
    /// released if the whole air's density contrast `β ΔT` fell through `H`, halved.
    pub buoyancy_energy_j: f64,
}

impl FlowNumbers {
    /// Whether `c` keeps the rule.
    pub fn keeps_rule(&self) -> bool {
        self.sound_speed >= self.required_sound_speed * (1.0 - 1e-12)
    }
}

impl Scene {
    /// The `[fluid]` table, validated (the Boussinesq reference is filled in by [`Scene::finish_flow`]).
    pub(super) fn validate_fluid(
        c: &Checker,
        f: &FluidFile,
        dim: usize,
    ) -> Result<Fluid, SceneError> {
        let positive_fraction = |key: &str, v: Option<f64>, default: f64| {
            c.range(key, v.unwrap_or(default), 0.0, true, 1.0, false)
        };
        let waive = match &f.waive_sound_speed_rule {
            Some(r) if r.trim().is_empty() => {
                return Err(c.invalid(
                    "fluid.waive_sound_speed_rule",
                    "\"\"",
                    "the reason the scene may break the sound-speed rule, in words",
                ));
            }
            other => other.clone(),
        };
        Ok(Fluid {
            sound_speed: c.positive("fluid.sound_speed_m_per_s", f.sound_speed_m_per_s)?,
            tait_exponent: c.range(
                "fluid.tait_exponent",
                f.tait_exponent.unwrap_or(7.0),
                1.0,
                false,
                10.0,
                false,
            )?,
            kinematic_viscosity: c.range(
                "fluid.kinematic_viscosity_m2_per_s",
                f.kinematic_viscosity_m2_per_s,
                0.0,
                false,
                1e3,
                false,
            )?,
            artificial_viscosity: c.range(
                "fluid.artificial_viscosity",
                f.artificial_viscosity.unwrap_or(0.0),
                0.0,
                false,
                2.0,
                false,
            )?,
            gravity: c.vector("fluid.gravity_m_per_s2", &f.gravity_m_per_s2, dim)?,
            body_force: f.body_force.unwrap_or(BodyForceKind::FullGravity),
            reference_temperature_c: match f.reference_temperature_c {
                Some(t) => c.range(
                    "fluid.reference_temperature_c",
                    t,
                    ABSOLUTE_ZERO_C,
                    true,
                    MAX_SCENE_TEMPERATURE_C,
                    false,
                )?,
                None => f64::NAN,
            },
            negative_pressure: f.negative_pressure.unwrap_or(NegativePressure::Allow),
            background_pressure: c.range(
                "fluid.background_pressure_pa",
                f.background_pressure_pa.unwrap_or(0.0),
                0.0,
                false,
                1e7,
                false,
            )?,
            walls: f.walls.unwrap_or(WallCondition::NoSlip),
            max_mach_number: positive_fraction(
                "fluid.max_mach_number",
                f.max_mach_number,
                DEFAULT_MAX_MACH,
            )?,
            max_density_variation: positive_fraction(
                "fluid.max_density_variation",
                f.max_density_variation,
                DEFAULT_MAX_DENSITY_VARIATION,
            )?,
            on_compressibility_violation: f
                .on_compressibility_violation
                .unwrap_or(OnViolation::Stop),
            waive_sound_speed_rule: waive,
            particle_shifting: c.range(
                "fluid.particle_shifting",
                f.particle_shifting.unwrap_or(0.0),
                0.0,
                false,
                1.0,
                false,
            )?,
            pressure_solver: f.pressure_solver.unwrap_or(PressureSolverKind::Wcsph),
            density_tolerance: c.range(
                "fluid.density_tolerance",
                f.density_tolerance.unwrap_or(DEFAULT_DENSITY_TOLERANCE),
                0.0,
                true,
                0.05,
                false,
            )?,
            max_pressure_iterations: c.count(
                "fluid.max_pressure_iterations",
                f.max_pressure_iterations
                    .unwrap_or(DEFAULT_MAX_PRESSURE_ITERATIONS as i64),
                1,
                100_000,
            )?,
            density_correction: f.density_correction.unwrap_or_default(),
            density_correction_flow_steps: c.range(
                "fluid.density_correction_flow_steps",
                f.density_correction_flow_steps.unwrap_or(1.0),
                1.0,
                false,
                1000.0,
                false,
            )?,
            density_prediction: f.density_prediction.unwrap_or_default(),
            max_particle_density_error: f
                .max_particle_density_error
                .map(|l| {
                    c.range(
                        "fluid.max_particle_density_error",
                        l,
                        0.0,
                        true,
                        0.05,
                        false,
                    )
                })
                .transpose()?,
        })
    }

    /// Completes the flow of a validated scene: the default Boussinesq reference (the mean initial
    /// air temperature over the air particles), then the sound-speed rule, which refuses the scene
    /// unless it waives the rule with a reason.
    pub(super) fn finish_flow(&mut self, c: &Checker) -> Result<(), SceneError> {
        let Some(f) = self.fluid.as_ref() else {
            return Ok(());
        };
        if f.reference_temperature_c.is_nan() {
            let t = self.mean_air_temperature();
            self.fluid.as_mut().unwrap().reference_temperature_c = t;
        }

        let n = self.flow_numbers().expect("a fluid table");
        let f = self.fluid.as_ref().unwrap();
        // An incompressible solve holds the density itself: the rule sizes a weakly compressible c.
        let weakly_compressible = f.pressure_solver == PressureSolverKind::Wcsph;
        if weakly_compressible && !n.keeps_rule() && f.waive_sound_speed_rule.is_none() {
            let form = match f.body_force {
                BodyForceKind::FullGravity => format!(
                    "full gravity: √(g H) = {:.3} m/s with H = {:.4} m; the Boussinesq form \
                     (fluid.body_force = \"boussinesq\") removes this term",
                    n.hydrostatic_speed, n.height_m
                ),
                BodyForceKind::Boussinesq => "Boussinesq form".to_string(),
            };
            return Err(c.invalid(
                "fluid.sound_speed_m_per_s",
                f.sound_speed,
                format!(
                    "at least {:.3} m/s: weakly compressible air varies in density by (U/c)², \
                     and keeping that under 1 % takes c ≥ 10 max(U, √(g H)), here U = {:.3} m/s \
                     (the buoyant speed √((g β ΔT + Δa₂) H) with ΔT = {:.3} K, β = {:.5} /K, or the \
                     initial speed {:.3} m/s), {form}; expected density variation at this c: {:.2} %. \
                     A scene may break the rule only by saying why: \
                     fluid.waive_sound_speed_rule = \"<reason>\"",
                    n.required_sound_speed,
                    n.buoyant_speed.max(n.initial_speed),
                    n.delta_t_k,
                    n.beta_per_k,
                    n.initial_speed,
                    100.0 * n.expected_density_variation
                ),
            ));
        }
        Ok(())
    }

    /// The mean initial temperature over the air particles the scene builds, °C.
    fn mean_air_temperature(&self) -> f64 {
        let mut sum = 0.0;
        let mut count = 0usize;
        for b in &self.air_blocks {
            let n = self.air_count(b);
            sum += n as f64 * b.temperature_c;
            count += n;
        }
        if count == 0 { 0.0 } else { sum / count as f64 }
    }

    /// What a user of the implicit solver beside walls must know (`None` for other scenes): its
    /// walls' term is not consistent for a pressure level or slope, and the solve pays for that
    /// with a pressure alternating row by row, so a closed column at rest is not held
    /// (`docs/flow.md`, "A closed column at rest").
    pub fn implicit_walls_caution(&self) -> Option<String> {
        let f = self.fluid.as_ref()?;
        (f.pressure_solver == PressureSolverKind::Iisph && !self.solid_blocks.is_empty()).then(|| {
            "fluid.pressure_solver = \"iisph\" beside walls: the implicit solve does not hold a \
             closed column of air at rest (its pressure alternates row by row beside the walls, \
             docs/flow.md); in walled scenes its Nusselt numbers are validated, its velocities \
             are not"
                .to_string()
        })
    }

    /// The scene's flow numbers (`None` without a `[fluid]` table).
    pub fn flow_numbers(&self) -> Option<FlowNumbers> {
        let f = self.fluid.as_ref()?;
        let g_norm = f.gravity.iter().map(|x| x * x).sum::<f64>().sqrt();
        // H: the air's extent along gravity, or its longest extent without gravity.
        let extent = |axis: &dyn Fn(&[f64]) -> f64| {
            let lo = self
                .air_blocks
                .iter()
                .map(|b| axis(&b.min).min(axis(&b.max)))
                .fold(f64::INFINITY, f64::min);
            let hi = self
                .air_blocks
                .iter()
                .map(|b| axis(&b.min).max(axis(&b.max)))
                .fold(f64::NEG_INFINITY, f64::max);
            hi - lo
        };
        let height_m = if g_norm > 0.0 {
            // The corners' projections bound the blocks' extents along ĝ.
            let mut lo = f64::INFINITY;
            let mut hi = f64::NEG_INFINITY;
            for b in &self.air_blocks {
                for corner in 0..(1usize << self.dimension) {
                    let proj: f64 = (0..self.dimension)
                        .map(|k| {
                            let x = if corner >> k & 1 == 1 {
                                b.max[k]
                            } else {
                                b.min[k]
                            };
                            x * f.gravity[k] / g_norm
                        })
                        .sum();
                    lo = lo.min(proj);
                    hi = hi.max(proj);
                }
            }
            hi - lo
        } else {
            (0..self.dimension)
                .map(|k| extent(&|x: &[f64]| x[k]))
                .fold(0.0, f64::max)
        };
        let mut temps: Vec<f64> = self.air_blocks.iter().map(|b| b.temperature_c).collect();
        temps.extend(self.solid_blocks.iter().map(|b| b.temperature_c));
        if let Some(a) = &self.ambient {
            temps.extend([
                a.model.temperature - a.model.amplitude,
                a.model.temperature + a.model.amplitude,
            ]);
        }
        let t_lo = temps.iter().copied().fold(f64::INFINITY, f64::min);
        let t_hi = temps.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let delta_t_k = t_hi - t_lo;
        let t_ref = if f.reference_temperature_c.is_nan() {
            self.mean_air_temperature()
        } else {
            f.reference_temperature_c
        };
        let cv = &self.convection;
        let beta_per_k = cv.density_coefficient / (1.0 + cv.density_coefficient * t_ref);
        let eq2_spread = (cv.buoyancy_at(t_hi) - cv.buoyancy_at(t_lo)).abs();
        let buoyant_speed = ((g_norm * beta_per_k * delta_t_k + eq2_spread) * height_m).sqrt();
        let initial_speed = self
            .air_blocks
            .iter()
            .map(|b| b.velocity.iter().map(|x| x * x).sum::<f64>().sqrt())
            .fold(0.0, f64::max);
        let hydrostatic_speed = match f.body_force {
            BodyForceKind::FullGravity => (g_norm * height_m).sqrt(),
            BodyForceKind::Boussinesq => 0.0,
        };
        let scale = buoyant_speed.max(initial_speed).max(hydrostatic_speed);
        let alpha = self.air_conductivity / (cv.rest_density_at(t_ref) * self.air_heat_capacity);
        let nu = f.kinematic_viscosity;
        let d = self.humidity.as_ref().map(|h| h.diffusivity);
        let volume = self.lattice_volume();
        let air_mass_kg: f64 = self
            .air_blocks
            .iter()
            .map(|b| {
                let rest = match f.body_force {
                    BodyForceKind::FullGravity => cv.rest_density_at(b.temperature_c),
                    BodyForceKind::Boussinesq => cv.rest_density_at(t_ref),
                };
                self.air_count(b) as f64 * rest * volume
            })
            .sum();
        Some(FlowNumbers {
            height_m,
            delta_t_k,
            beta_per_k,
            reference_temperature_c: t_ref,
            buoyant_speed,
            initial_speed,
            hydrostatic_speed,
            required_sound_speed: RULE_FACTOR * scale,
            sound_speed: f.sound_speed,
            expected_density_variation: (scale / f.sound_speed).powi(2),
            thermal_diffusivity: alpha,
            viscosity: nu,
            vapour_diffusivity: d,
            rayleigh: (nu > 0.0)
                .then(|| g_norm * beta_per_k * delta_t_k * height_m.powi(3) / (nu * alpha)),
            prandtl: nu / alpha,
            lewis: d.map(|d| alpha / d),
            air_mass_kg,
            buoyancy_energy_j: 0.5 * air_mass_kg * g_norm * beta_per_k * delta_t_k * height_m,
        })
    }
}
