//! From the file as written to a validated [`Scene`]: every value range-checked, cross-key
//! constraints (support against periodic extent, blocks inside the domain); the `[surface]` table is
//! `surface_table.rs`'s.

use crate::kernel::KernelKind;
use crate::physics::convection::ConvectionModel;
use crate::physics::heat::ambient::AmbientModel;
use crate::physics::humidity::HumidityScheme;

use super::check::Checker;
use super::limits::*;
use super::schema::*;
use super::*;

impl Scene {
    pub(super) fn validate(raw: File, file: &str) -> Result<Scene, SceneError> {
        let c = Checker { file };
        if raw.version != 1 {
            return Err(c.invalid("version", raw.version, "1 (the only scene format so far)"));
        }
        let dim = c.count("dimension", raw.dimension, 1, 3)?;
        let (domain_min, domain_max) =
            c.boxed("domain", &raw.domain.min_m, &raw.domain.max_m, dim)?;
        let periodic = match &raw.domain.periodic {
            Some(p) if p.len() != dim => {
                return Err(c.invalid(
                    "domain.periodic",
                    format!("{p:?}"),
                    format!("a list of {dim} booleans"),
                ));
            }
            Some(p) => p.clone(),
            None => vec![false; dim],
        };
        let spacing = c.positive("particles.spacing_m", raw.particles.spacing_m)?;
        let smoothing_length = c.positive(
            "particles.smoothing_length_m",
            raw.particles.smoothing_length_m,
        )?;
        let ratio = smoothing_length / spacing;
        if !(0.5..=4.0).contains(&ratio) {
            return Err(c.invalid(
                "particles.smoothing_length_m",
                smoothing_length,
                format!(
                    "between 0.5 and 4 times particles.spacing_m = {spacing} (ratio {ratio:.3})"
                ),
            ));
        }
        for k in 0..dim {
            let l = domain_max[k] - domain_min[k];
            if periodic[k] && l < 4.0 * smoothing_length {
                return Err(c.invalid(
                    "domain.max_m",
                    format!("{domain_max:?}"),
                    format!(
                        "periodic axis {k} at least twice the support 2h = {} long (it is {l})",
                        2.0 * smoothing_length
                    ),
                ));
            }
        }
        let steps = c.count("time.steps", raw.time.steps, 1, 1_000_000_000)?;
        let output_every = c.count(
            "time.output_every_steps",
            raw.time.output_every_steps,
            1,
            1_000_000_000,
        )?;
        let max_time_step = c.positive("time.max_time_step_s", raw.time.max_time_step_s)?;
        let reorder_every = c.count(
            "time.reorder_every_steps",
            raw.time.reorder_every_steps.unwrap_or(25),
            0,
            1_000_000_000,
        )?;
        let max_diffusion_substeps = c.count(
            "time.max_diffusion_substeps",
            raw.time.max_diffusion_substeps.unwrap_or(1),
            1,
            1000,
        )?;
        let air_density = c.positive("air.density_kg_per_m3", raw.air.density_kg_per_m3)?;
        let air_conductivity = c.positive(
            "air.thermal_conductivity_w_per_m_k",
            raw.air.thermal_conductivity_w_per_m_k,
        )?;
        let air_heat_capacity = c.positive(
            "air.heat_capacity_j_per_kg_k",
            raw.air.heat_capacity_j_per_kg_k,
        )?;
        let fluid = match &raw.fluid {
            None => None,
            Some(f) => Some(Scene::validate_fluid(&c, f, dim)?),
        };
        let convection = match &raw.convection {
            None => ConvectionModel {
                rest_density: air_density,
                density_coefficient: 0.0,
                buoyancy_coefficient: 0.0,
                max_temperature: f64::INFINITY,
            },
            Some(cv) => {
                if fluid.is_none() {
                    return Err(c.invalid(
                        "convection",
                        "a [convection] table",
                        "only together with a [fluid] table (convection moves particles)",
                    ));
                }
                ConvectionModel {
                    rest_density: air_density,
                    density_coefficient: c.range(
                        "convection.density_coefficient_per_c",
                        cv.density_coefficient_per_c,
                        0.0,
                        false,
                        0.1,
                        false,
                    )?,
                    buoyancy_coefficient: c.range(
                        "convection.buoyancy_coefficient_m_c_per_s2",
                        cv.buoyancy_coefficient_m_c_per_s2,
                        -1e4,
                        false,
                        1e4,
                        false,
                    )?,
                    max_temperature: c.range(
                        "convection.max_temperature_c",
                        cv.max_temperature_c,
                        ABSOLUTE_ZERO_C,
                        true,
                        1e4,
                        false,
                    )?,
                }
            }
        };
        let heat = raw.heat.as_ref().map(|h| h.scheme);
        let ambient = match &raw.ambient {
            None => None,
            Some(a) => {
                if heat.is_none() {
                    return Err(c.invalid(
                        "ambient",
                        "an [ambient] table",
                        "only together with a [heat] table (Eq. 11 is a heat term)",
                    ));
                }
                let (high_min, high_max) = c.boxed(
                    "ambient.high_region",
                    &a.high_region_min_m,
                    &a.high_region_max_m,
                    dim,
                )?;
                // Inside the domain: a face outside it would reflect particles that wrap across
                // a periodic seam by a whole period.
                let tol = 1e-9 * spacing;
                if (0..dim)
                    .any(|k| high_min[k] < domain_min[k] - tol || high_max[k] > domain_max[k] + tol)
                {
                    return Err(c.invalid(
                        "ambient.high_region_min_m/max_m",
                        format!("{high_min:?}..{high_max:?}"),
                        format!("inside the domain {domain_min:?}..{domain_max:?}"),
                    ));
                }
                let amplitude = c.range(
                    "ambient.amplitude_c",
                    a.amplitude_c.unwrap_or(0.0),
                    0.0,
                    false,
                    50.0,
                    false,
                )?;
                let temperature =
                    c.temperature("ambient.temperature_c", a.temperature_c, &convection)?;
                c.temperature("ambient.temperature_c", temperature - amplitude, &convection)
                    .and_then(|_| c.temperature("ambient.temperature_c", temperature + amplitude, &convection))
                    .map_err(|_| c.invalid("ambient.amplitude_c", amplitude, format!("an amplitude that keeps ambient.temperature_c = {temperature} ± amplitude inside the valid temperature range")))?;
                Some(Ambient {
                    model: AmbientModel {
                        temperature,
                        amplitude,
                        period_s: c.positive("ambient.period_s", a.period_s.unwrap_or(1.0))?,
                        conductivity: c.range(
                            "ambient.conductivity_w_per_m_k",
                            a.conductivity_w_per_m_k,
                            0.0,
                            true,
                            1e4,
                            false,
                        )?,
                        // Set below, once the [humidity] table is read.
                        specific_humidity: None,
                    },
                    high_min,
                    high_max,
                })
            }
        };
        let humidity = match &raw.humidity {
            None => None,
            Some(h) => Some(Humidity {
                scheme: HumidityScheme::from_name(&h.scheme).ok_or_else(|| {
                    c.invalid("humidity.scheme", format!("\"{}\"", h.scheme), "one of \"brookshaw\", \"eq12_cubic\", \"eq12_wendland_c2\", \"eq12_muller_viscosity\", \"eq12_muller_poly6\", \"eq12_muller_spiky\"")
                })?,
                diffusivity: c.range("humidity.diffusivity_m2_per_s", h.diffusivity_m2_per_s, 0.0, false, 1e3, false)?,
                condensation: h.condensation.unwrap_or(true),
                condensation_rate: h.condensation_rate.unwrap_or(super::CondensationRate::Excess),
            }),
        };
        // The face rate is taken once a step, after the sub-steps, over the whole step, while
        // its bound is the vapour's, which the sub-steps stretch: refused rather than run past
        // the uptake's explicit limit.
        if max_diffusion_substeps > 1
            && humidity.as_ref().is_some_and(|h| {
                h.condensation && h.condensation_rate == CondensationRate::DiffusionLimited
            })
        {
            return Err(c.invalid(
                "time.max_diffusion_substeps",
                max_diffusion_substeps,
                "1 with humidity.condensation_rate = \"diffusion_limited\" (its uptake is not sub-stepped)",
            ));
        }
        if let Some(f) = fluid.as_ref().filter(|f| {
            f.density_correction != crate::physics::iisph::DensityCorrection::PerFlowStep
                && f.density_correction_flow_steps != 1.0
        }) {
            return Err(c.invalid(
                "fluid.density_correction_flow_steps",
                f.density_correction_flow_steps,
                "1 or none unless fluid.pressure_solver = \"iisph\" and fluid.density_correction = \"per_flow_step\" (only that correction is spread over the flow's steps)",
            ));
        }
        if let Some(f) = fluid
            .as_ref()
            .filter(|f| f.pressure_solver == super::PressureSolverKind::Iisph)
        {
            // The implicit solve's equation is symmetric only with equal air masses, which the
            // Boussinesq form gives (one rest density); conjugate gradients cannot clamp.
            if f.body_force != super::BodyForceKind::Boussinesq {
                return Err(c.invalid(
                    "fluid.pressure_solver",
                    "\"iisph\" under full gravity",
                    "\"iisph\" only with fluid.body_force = \"boussinesq\" (its pressure equation is symmetric only with equal air masses)",
                ));
            }
            if f.negative_pressure == super::NegativePressure::Clamp {
                return Err(c.invalid(
                    "fluid.negative_pressure",
                    "\"clamp\" with fluid.pressure_solver = \"iisph\"",
                    "\"allow\" (the implicit solve is for air filling its box; it has no free surface)",
                ));
            }
        }
        if fluid.as_ref().is_some_and(|f| {
            f.pressure_solver == super::PressureSolverKind::Wcsph
                && f.density_correction != crate::physics::iisph::DensityCorrection::PerStep
        }) {
            // Only the implicit solve holds the density to a target; a weakly compressible run
            // would ignore the key, and its user would believe it took effect.
            return Err(c.invalid(
                "fluid.density_correction",
                "\"per_flow_step\" with fluid.pressure_solver = \"wcsph\"",
                "\"per_step\" or none unless fluid.pressure_solver = \"iisph\" (only the implicit solve corrects the density error)",
            ));
        }
        if let Some(f) = fluid
            .as_ref()
            .filter(|f| f.pressure_solver == super::PressureSolverKind::Wcsph)
        {
            // The same for the implicit solve's own keys.
            if f.density_prediction != crate::physics::iisph::DensityPrediction::Linear {
                return Err(c.invalid(
                    "fluid.density_prediction",
                    "\"at_moved_positions\" with fluid.pressure_solver = \"wcsph\"",
                    "\"linear\" or none unless fluid.pressure_solver = \"iisph\" (only the implicit solve predicts the density)",
                ));
            }
            if let Some(l) = f.max_particle_density_error {
                return Err(c.invalid(
                    "fluid.max_particle_density_error",
                    l,
                    "none unless fluid.pressure_solver = \"iisph\" (only the implicit solve stops at a density error)",
                ));
            }
        }
        if let (Some(_), Some(f)) = (&ambient, &fluid) {
            // The layer is air at rest at one density and pressure; under full gravity the air
            // beside it is stratified, and the layer would push it out.
            if f.body_force != super::BodyForceKind::Boussinesq {
                return Err(c.invalid(
                    "ambient",
                    "an [ambient] table with [fluid] under full gravity",
                    "only with fluid.body_force = \"boussinesq\" (the ambient's air is unstratified, at one density and pressure)",
                ));
            }
            if f.particle_shifting > 0.0 {
                return Err(c.invalid(
                    "fluid.particle_shifting",
                    f.particle_shifting,
                    "0 with an [ambient] table (shifting would push the air at the open faces outward)",
                ));
            }
            // The layer's pressure part is the weakly compressible pair force at the layer's
            // equation-of-state pressure; the implicit solve has no layer term.
            if f.pressure_solver == super::PressureSolverKind::Iisph {
                return Err(c.invalid(
                    "fluid.pressure_solver",
                    "\"iisph\"",
                    "\"wcsph\" with an [ambient] table (the substitution's pressure part is weakly compressible)",
                ));
            }
        }
        let mut ambient = ambient;
        if let (Some(a), Some(rh)) = (
            ambient.as_mut(),
            raw.ambient
                .as_ref()
                .and_then(|a| a.relative_humidity_percent),
        ) {
            match &humidity {
                Some(h) if h.scheme == HumidityScheme::Brookshaw => {}
                _ => {
                    return Err(c.invalid(
                        "ambient.relative_humidity_percent",
                        rh,
                        "only with a [humidity] table whose scheme is \"brookshaw\" (the ambient's vapour exchange has Brookshaw's form)",
                    ));
                }
            }
            let rh = c.range(
                "ambient.relative_humidity_percent",
                rh,
                0.0,
                false,
                100.0,
                false,
            )?;
            a.model.specific_humidity = Some(crate::physics::phase::specific_humidity(
                a.model.temperature,
                rh,
            ));
        }
        let surface = match &raw.surface {
            None => None,
            Some(sf) => Some(Scene::validate_surface(&c, sf, dim, fluid.as_ref())?),
        };
        if raw.air_block.is_empty() {
            return Err(c.invalid("air_block", "none", "at least one [[air_block]]"));
        }
        let mut air_blocks = Vec::new();
        for (n, b) in raw.air_block.iter().enumerate() {
            let p = format!("air_block[{n}]");
            let (min, max) = c.boxed(&p, &b.min_m, &b.max_m, dim)?;
            for k in 0..dim {
                if min[k] < domain_min[k] || max[k] > domain_max[k] {
                    return Err(c.invalid(
                        &format!("{p}.min_m/max_m"),
                        format!("{min:?}..{max:?}"),
                        format!("inside the domain {domain_min:?}..{domain_max:?}"),
                    ));
                }
            }
            let temperature_c =
                c.temperature(&format!("{p}.temperature_c"), b.temperature_c, &convection)?;
            // Policy: RH = 0 means dry air and is allowed only without a [humidity] table (whose
            // dew point needs ln(RH/100)); supersaturated air (> 100 %) is rejected.
            let rh_open = raw.humidity.is_some();
            let relative_humidity_percent = c.range(
                &format!("{p}.relative_humidity_percent"),
                b.relative_humidity_percent,
                0.0,
                rh_open,
                100.0,
                false,
            )?;
            let velocity = match &b.velocity_m_per_s {
                Some(v) => {
                    let v = c.vector(&format!("{p}.velocity_m_per_s"), v, dim)?;
                    let speed = v.iter().map(|x| x * x).sum::<f64>().sqrt();
                    if speed > MAX_SPEED_M_PER_S {
                        return Err(c.invalid(
                            &format!("{p}.velocity_m_per_s"),
                            format!("{v:?}"),
                            format!("speeds up to {MAX_SPEED_M_PER_S} m/s"),
                        ));
                    }
                    v
                }
                None => vec![0.0; dim],
            };
            air_blocks.push(AirBlock {
                min,
                max,
                temperature_c,
                relative_humidity_percent,
                velocity,
            });
        }
        let mut solid_blocks = Vec::new();
        for (n, b) in raw.solid_block.iter().enumerate() {
            let p = format!("solid_block[{n}]");
            let (shape, min, max) =
                super::solid_shape::solid_shape(&c, &p, b, dim, &air_blocks, spacing)?;
            if shape.is_curved() {
                // The face conditions and the face-rate condensation need a face plane.
                if b.held_at == Some(HeldAt::Face) || b.thermal == Some(SolidThermal::Insulating) {
                    return Err(c.invalid(
                        &format!("{p}.held_at/thermal"),
                        "a face condition",
                        "a curved solid held at its particles and conducting (face conditions need a box's plane face)",
                    ));
                }
                if raw.humidity.as_ref().and_then(|h| h.condensation_rate)
                    == Some(CondensationRate::DiffusionLimited)
                {
                    return Err(c.invalid(
                        "humidity.condensation_rate",
                        "\"diffusion_limited\"",
                        format!("\"excess\" with a curved solid ({p}): the face rate needs a box's plane face"),
                    ));
                }
            }
            solid_blocks.push(SolidBlock {
                name: b.name.clone().unwrap_or_else(|| format!("solid{n}")),
                shape,
                min,
                max,
                temperature_c: c.temperature(
                    &format!("{p}.temperature_c"),
                    b.temperature_c,
                    &convection,
                )?,
                density: c.positive(&format!("{p}.density_kg_per_m3"), b.density_kg_per_m3)?,
                conductivity: c.range(
                    &format!("{p}.thermal_conductivity_w_per_m_k"),
                    b.thermal_conductivity_w_per_m_k,
                    0.0,
                    true,
                    1e4,
                    false,
                )?,
                heat_capacity: c.positive(
                    &format!("{p}.heat_capacity_j_per_kg_k"),
                    b.heat_capacity_j_per_kg_k,
                )?,
                fixed_temperature: b.fixed_temperature.unwrap_or(false),
                held_at: match (b.held_at, b.fixed_temperature.unwrap_or(false)) {
                    (Some(HeldAt::Face), false) => {
                        return Err(c.invalid(
                            &format!("{p}.held_at"),
                            "\"face\"",
                            "\"face\" only with fixed_temperature = true",
                        ));
                    }
                    (h, _) => h.unwrap_or(HeldAt::Particles),
                },
                thermal: match (b.thermal, b.fixed_temperature.unwrap_or(false)) {
                    (Some(SolidThermal::Insulating), true) => {
                        return Err(c.invalid(
                            &format!("{p}.thermal"),
                            "\"insulating\"",
                            "\"insulating\" only without fixed_temperature (an insulating solid holds no temperature)",
                        ));
                    }
                    (t, _) => t.unwrap_or(SolidThermal::Conducting),
                },
            });
        }
        let mut scene = Scene {
            name: raw.name.clone().unwrap_or_else(|| "unnamed".to_string()),
            dimension: dim,
            kernel: raw.kernel.unwrap_or(KernelKind::CubicSpline),
            domain_min,
            domain_max,
            periodic,
            spacing,
            smoothing_length,
            steps,
            output_every,
            max_time_step,
            reorder_every,
            max_diffusion_substeps,
            air_density,
            air_conductivity,
            air_heat_capacity,
            fluid,
            convection,
            heat,
            ambient,
            humidity,
            surface,
            surface_block: None,
            air_blocks,
            solid_blocks,
            source_hash: 0,
            source: String::new(),
            output: Self::validate_output(&c, raw.output.as_ref())?,
            render: {
                let d = crate::surface::render::RenderParams::default();
                let r = raw.render.as_ref();
                let int = |key: &str, v: Option<i64>, default: usize, lo: i64, hi: i64| match v {
                    None => Ok(default),
                    Some(x) if (lo..=hi).contains(&x) => Ok(x as usize),
                    Some(x) => Err(c.invalid(key, x, format!("[{lo}, {hi}]"))),
                };
                crate::surface::render::RenderParams {
                    long_side_px: int(
                        "render.long_side_px",
                        r.and_then(|r| r.long_side_px),
                        d.long_side_px,
                        16,
                        8192,
                    )?,
                    supersampling: int(
                        "render.supersampling",
                        r.and_then(|r| r.supersampling),
                        d.supersampling,
                        1,
                        8,
                    )?,
                }
            },
        };
        if !scene.kernel.finite_at_origin(dim) {
            return Err(c.invalid(
                "kernel",
                scene.kernel.name(),
                "a kernel finite at r = 0 (the viscosity kernel serves Laplacians only)",
            ));
        }
        let counts = scene.particle_counts();
        let total = counts.0 + counts.1;
        if counts.0 == 0 {
            return Err(c.invalid(
                "air_block",
                "blocks that hold no particle at particles.spacing_m",
                "blocks at least one spacing wide",
            ));
        }
        if let Some((n, _)) = scene
            .solid_blocks
            .iter()
            .enumerate()
            .find(|(_, b)| b.shape.is_curved() && scene.solid_points(b).is_empty())
        {
            return Err(c.invalid(
                &format!("solid_block[{n}].radius_m"),
                "a solid that covers no air lattice point",
                "a radius that covers at least one lattice point at particles.spacing_m",
            ));
        }
        if total > MAX_PARTICLES {
            return Err(c.invalid("particles.spacing_m", spacing, format!("a spacing that builds at most {MAX_PARTICLES} particles (this one builds {total})")));
        }
        scene.finish_flow(&c)?;
        if let Some(sf) = &raw.surface {
            scene.surface_block = scene.resolve_surface_block(&c, sf.solid_block.as_deref())?;
        }
        Ok(scene)
    }

    fn validate_output(
        c: &Checker,
        o: Option<&OutputFile>,
    ) -> Result<crate::io::vtk::FrameFormat, SceneError> {
        let mut f = crate::io::vtk::FrameFormat::default();
        let Some(o) = o else {
            return Ok(f);
        };
        f.encoding = o.format.unwrap_or(f.encoding);
        f.real = o.precision.unwrap_or(f.real);
        if let Some(fields) = &o.fields {
            let names: Vec<&str> = fields.iter().map(|x| x.name()).collect();
            if let Some(k) = (1..fields.len()).find(|&k| fields[..k].contains(&fields[k])) {
                return Err(c.invalid(
                    "output.fields",
                    format!("{names:?}"),
                    format!("each field once (`{}` is repeated)", names[k]),
                ));
            }
            f.fields = fields.clone();
        }
        Ok(f)
    }
}
