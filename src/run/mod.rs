//! Running a scene end to end: build the particles, step the pipeline, write frames and diagnostics.
//! The CLI's `run` is a thin wrapper over [`run_scene`]; tests call it directly.

mod writer;

pub use writer::OUTPUTS;
use writer::Writer;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crate::backend::Backend;
use crate::backend::cpu::{CpuBackend, CpuConfig};
use crate::checkpoint::{self, Checkpoint, DropState};
use crate::io::diagnostics::Row;
use crate::io::run_record::{LimitRecord, PassRecord, RunRecord, now_unix_s};
use crate::kernel::Kernel;
use crate::particles::{Kind, Particles, Vector};
use crate::physics::fluid::{self, MomentumParams, TaitEos};
use crate::physics::heat::HeatScheme;
use crate::physics::phase::KELVIN;
use crate::pipeline::timestep::DtLimit;
use crate::pipeline::{Pass, PassStats, RunError, Simulation};
use crate::scene::{NegativePressure, Scene, WallCondition};

/// Which back end runs the particle passes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BackendChoice {
    /// The f64 reference.
    #[default]
    Cpu,
    /// The particles on the GPU for the whole run (feature `gpu`).
    Gpu,
}

/// How to run a scene.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Where frames, diagnostics and the condensation log go.
    pub out_dir: PathBuf,
    /// Overrides the scene's `time.steps`.
    pub steps: Option<usize>,
    /// CPU reference or GPU.
    pub backend: BackendChoice,
    /// With the GPU back end: f64 shaders instead of f32 (needs the adapter's `SHADER_F64`).
    pub gpu_f64: bool,
    /// Clear another run's outputs from `out_dir` instead of refusing it.
    pub force: bool,
    /// Write a checkpoint (`checkpoint.cbor`) at every output step that is a multiple of this.
    pub checkpoint_every: Option<u64>,
}

/// What a finished run reports.
#[derive(Clone, Debug)]
pub struct Summary {
    /// Steps taken.
    pub steps: u64,
    /// Simulated time reached, s.
    pub simulated_s: f64,
    /// Wall-clock time of the run.
    pub wall: Duration,
    /// Particles simulated.
    pub particles: usize,
    /// Frames written.
    pub frames: usize,
    /// Calls and wall time per pass.
    pub passes: Vec<(Pass, PassStats)>,
    /// How many steps each time-step limit bound.
    pub limits: Vec<(DtLimit, u64)>,
    /// The implicit pressure solves of the run (all zero without one).
    pub solves: crate::pipeline::SolveTotals,
    /// A flow scene's largest density variation of one air particle over the steps this call
    /// ran (a resumed run's from its resume), the step whose check found it, and the scene's
    /// threshold (`fluid.max_density_variation`).
    pub density_variation: Option<DensityVariation>,
}

/// The largest density variation a run's compressibility checks found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DensityVariation {
    /// `|ρ/ρ_rest − 1|` of the worst air particle (compression only where the scene clamps
    /// negative pressure), a fraction.
    pub largest: f64,
    /// The step whose check found it (as the guard's messages number steps; its density pass's
    /// densities, of the positions it started from).
    pub step: u64,
    /// The first step checked: 1, or the first after a resume.
    pub first_step: u64,
    /// The last step checked.
    pub last_step: u64,
    /// `fluid.max_density_variation`.
    pub limit: f64,
}

/// The CPU configuration a scene asks for.
pub fn cpu_config<const D: usize>(scene: &Scene) -> CpuConfig<D> {
    let up = {
        let mut u = Vector::<D>::zeros();
        u[D - 1] = 1.0;
        u
    };
    let (gravity, viscosity, artificial_viscosity, eos) = match &scene.fluid {
        Some(f) => (
            Vector::<D>::from_column_slice(&f.gravity),
            f.kinematic_viscosity,
            f.artificial_viscosity,
            TaitEos {
                sound_speed: f.sound_speed,
                exponent: f.tait_exponent,
                clamp_negative: f.negative_pressure == NegativePressure::Clamp,
                background: f.background_pressure,
            },
        ),
        None => (
            Vector::zeros(),
            0.0,
            0.0,
            TaitEos {
                sound_speed: 1.0,
                exponent: 7.0,
                clamp_negative: false,
                background: 0.0,
            },
        ),
    };
    // "Up" for Eq. 2 is against gravity, or the last axis without gravity.
    let up = if gravity.norm() > 0.0 {
        -gravity / gravity.norm()
    } else {
        up
    };
    let mut fixed = scene.fixed_temperature_mask();
    if scene.heat.is_none() {
        fixed.iter_mut().for_each(|f| *f = true);
    }
    let face_planes = scene.face_planes();
    let domain = scene.domain::<D>();
    let kernel = Kernel::new(scene.kernel, scene.smoothing_length);
    CpuConfig {
        // A closed box only: the compensation counts every lattice site missing at the start as
        // wall, so beside a free surface it would count the empty space above it too.
        wall_deficit: if scene
            .fluid
            .as_ref()
            .is_some_and(|f| f.negative_pressure == NegativePressure::Allow)
        {
            initial_wall_deficit(scene, &domain, &kernel)
        } else {
            Vec::new()
        },
        domain,
        kernel,
        eos,
        incompressible: scene.fluid.as_ref().and_then(|f| {
            (f.pressure_solver == crate::scene::PressureSolverKind::Iisph).then_some(
                crate::physics::iisph::IisphParams {
                    tolerance: f.density_tolerance,
                    max_iterations: f.max_pressure_iterations,
                    courant: crate::pipeline::timestep::CFL,
                    free_level: scene.solid_blocks.is_empty(),
                    correction: f.density_correction,
                    correction_flow_steps: f.density_correction_flow_steps,
                    prediction: f.density_prediction,
                    max_particle_error: f.max_particle_density_error,
                },
            )
        }),
        momentum: MomentumParams {
            gravity,
            up,
            viscosity,
            artificial_viscosity,
            sound_speed: eos.sound_speed,
            smoothing_length: scene.smoothing_length,
            convection: scene.convection,
            body_force: scene.body_force(),
            lattice_volume: scene.lattice_volume(),
            no_slip: scene
                .fluid
                .as_ref()
                .is_none_or(|f| f.walls == WallCondition::NoSlip),
        },
        heat: scene.heat.unwrap_or(HeatScheme::ClearyMonaghan),
        moving: scene.fluid.is_some(),
        shifting: scene.fluid.as_ref().map_or(0.0, |f| f.particle_shifting),
        fixed_temperature: fixed,
        faces: scene.face_conditions(&face_planes),
        face_planes,
        ambient: scene.ambient_layer::<D>(),
        humidity: scene.humidity.as_ref().map(|h| (h.scheme, h.diffusivity)),
        diffusion_substeps: scene.max_diffusion_substeps,
        condensation: scene.humidity.as_ref().is_some_and(|h| h.condensation),
        diffusion_limited: scene.humidity.as_ref().is_some_and(|h| {
            h.condensation_rate == crate::scene::CondensationRate::DiffusionLimited
        }),
        fuse_transport: true,
        keep_coefficients: true,
        fuse_forces: {
            let step = crate::pipeline::Plan::for_scene(scene).step;
            step.contains(&crate::pipeline::Pass::Forces)
                && step.contains(&crate::pipeline::Pass::Heat)
                && scene.ambient.is_none()
        },
    }
}

/// [`fluid::wall_deficit`] of the scene's initial lattice (the same whether a run starts or
/// resumes: it is rebuilt from the scene, not read from the particles' current positions).
fn initial_wall_deficit<const D: usize>(
    scene: &Scene,
    domain: &crate::domain::Domain<D>,
    kernel: &Kernel<D>,
) -> Vec<f64> {
    let p = scene.build::<D>();
    let nbrs = crate::neighbor::UniformGrid::list(*domain, kernel.support_radius(), &p.position);
    let nb = crate::physics::Neighborhood {
        position: &p.position,
        neighbors: &nbrs,
        kernel,
        domain,
    };
    fluid::wall_deficit(&nb, &p.kind, &p.id, scene.lattice_volume())
}

/// The diagnostics row of the current state of a simulation. With a surface, `drops` counts the
/// surface's drops and `film`, `drop`, `residual`, `runoff`, `off_map` and
/// `other_solids_mass_kg` say where its water is; without one, `drops` counts the contact-point drops and `drop_mass_kg` holds it all.
/// Either way the five add up to `liquid_mass_kg`.
pub fn diagnostics<const D: usize, B: Backend<D>>(
    sim: &mut Simulation<D, B>,
    step: u64,
    time_s: f64,
    dt_s: f64,
    limit: &str,
) -> Row {
    let b = &mut sim.backend;
    let liquid = b.drops().iter().fold(0.0, |s, d| s + d.mass);
    let mut drops = b.drops().len();
    let latent = b.latent_heat_released_j();
    // NaN where the back end does not keep the boundary heat (the GPU's).
    let books = b.heat_books();
    let (thermostat, ambient, ambient_vapour) = books.map_or((f64::NAN, f64::NAN, f64::NAN), |h| {
        (h.thermostat_j, h.ambient_j, h.ambient_vapour_kg)
    });
    // Without a surface all the liquid is in the contact-point drops.
    let (mut film, mut drop_mass, mut residual, mut running) = (0.0, liquid, 0.0, 0);
    let (mut runoff, mut off_map, mut other) = (0.0, 0.0, 0.0);
    if let Some(s) = sim.surface.as_ref() {
        other = sim
            .backend
            .drops()
            .iter()
            .filter(|d| !sim.on_surface_solid(d.on_solid))
            .map(|d| d.mass)
            .sum();
        let a = s.accounting();
        (film, drop_mass, residual) = (a.film, a.drops, a.residuals);
        (runoff, off_map) = (a.ran_off, a.missed);
        drops = s.drops.iter().filter(|d| !d.residual).count();
        running = s
            .drops
            .iter()
            .filter(|d| d.vel_u != 0.0 || d.vel_v != 0.0)
            .count();
    }
    Row {
        liquid_mass_kg: liquid,
        drops,
        running_drops: running,
        latent_heat_released_j: latent,
        film_mass_kg: film,
        drop_mass_kg: drop_mass,
        residual_mass_kg: residual,
        runoff_mass_kg: runoff,
        off_map_mass_kg: off_map,
        other_solids_mass_kg: other,
        thermostat_heat_j: thermostat,
        ambient_heat_j: ambient,
        ambient_vapour_kg: ambient_vapour,
        ..diagnostics_row(sim.backend.particles(), step, time_s, dt_s, limit)
    }
}

/// The diagnostics row of a particle state (no liquid).
pub fn diagnostics_row<const D: usize>(
    p: &Particles<D>,
    step: u64,
    time_s: f64,
    dt_s: f64,
    limit: &str,
) -> Row {
    let (mut mass, mut ke, mut thermal, mut vapour) = (0.0, 0.0, 0.0, 0.0);
    let (mut tmin, mut tmax) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..p.len() {
        mass += p.mass[i];
        thermal += p.mass[i] * p.heat_capacity[i] * (p.temperature[i] + KELVIN);
        tmin = tmin.min(p.temperature[i]);
        tmax = tmax.max(p.temperature[i]);
        if p.kind[i] == Kind::Air {
            ke += 0.5 * p.mass[i] * p.velocity[i].norm_squared();
            vapour += p.vapour[i];
        }
    }
    Row {
        step,
        time_s,
        dt_s,
        dt_limit: limit.to_string(),
        particles: p.len(),
        total_mass_kg: mass,
        kinetic_energy_j: ke,
        thermal_energy_j: thermal,
        vapour_mass_kg: vapour,
        liquid_mass_kg: 0.0,
        latent_heat_released_j: 0.0,
        drops: 0,
        running_drops: 0,
        film_mass_kg: 0.0,
        drop_mass_kg: 0.0,
        residual_mass_kg: 0.0,
        runoff_mass_kg: 0.0,
        off_map_mass_kg: 0.0,
        other_solids_mass_kg: 0.0,
        thermostat_heat_j: 0.0,
        ambient_heat_j: 0.0,
        ambient_vapour_kg: 0.0,
        min_temperature_c: tmin,
        max_temperature_c: tmax,
    }
}

pub(crate) fn io_err(path: &Path, e: impl std::fmt::Display) -> RunError {
    RunError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Runs `scene` on the CPU back end in the current rayon pool; `progress(step, total)` is called
/// after every step.
pub fn run_scene(
    scene: &Scene,
    opts: &RunOptions,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<Summary, RunError> {
    match scene.dimension {
        1 => run_dim::<1>(scene, opts, progress),
        2 => run_dim::<2>(scene, opts, progress),
        _ => run_dim::<3>(scene, opts, progress),
    }
}

fn run_dim<const D: usize>(
    scene: &Scene,
    opts: &RunOptions,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<Summary, RunError> {
    run_particles::<D>(scene, scene.build::<D>(), opts, progress)
}

/// Runs `scene` from a given initial state instead of the one the scene builds (for states made
/// programmatically: perturbed lattices, restarts). `particles` must be of the scene's dimension.
pub fn run_particles<const D: usize>(
    scene: &Scene,
    particles: Particles<D>,
    opts: &RunOptions,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<Summary, RunError> {
    run_from::<D>(scene, particles, None, opts, progress)
}

/// Continues the run whose checkpoint is in `opts.out_dir` up to `opts.steps` (counted from the
/// start of the run). `scene`, where given, must be the checkpoint's (same text).
pub fn resume(
    scene: Option<&Scene>,
    opts: &RunOptions,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<Summary, RunError> {
    let path = opts.out_dir.join(checkpoint::FILE);
    let refuse = |message: String| RunError::Io {
        path: path.display().to_string(),
        message,
    };
    let c = Checkpoint::read(&path).map_err(|m| RunError::Backend { message: m })?;
    let stored = Scene::from_str(&c.scene_text, &c.scene_file)
        .map_err(|e| refuse(format!("its scene no longer validates: {e}")))?;
    if let Some(s) = scene
        && s.hash_hex() != c.scene_hash
    {
        return Err(refuse(format!(
            "a checkpoint of scene `{}` (hash {}), not of scene `{}` (hash {}): resume it without a scene, or start a new run",
            c.scene_file,
            c.scene_hash,
            s.name,
            s.hash_hex()
        )));
    }
    match stored.dimension {
        1 => resume_dim::<1>(&stored, &c, opts, progress),
        2 => resume_dim::<2>(&stored, &c, opts, progress),
        _ => resume_dim::<3>(&stored, &c, opts, progress),
    }
}

fn resume_dim<const D: usize>(
    scene: &Scene,
    c: &Checkpoint,
    opts: &RunOptions,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<Summary, RunError> {
    let particles = c
        .particles
        .particles::<D>()
        .map_err(|m| RunError::Backend {
            message: format!("checkpoint: {m}"),
        })?;
    run_from::<D>(scene, particles, Some(c), opts, progress)
}

fn run_from<const D: usize>(
    scene: &Scene,
    particles: Particles<D>,
    resume: Option<&Checkpoint>,
    opts: &RunOptions,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<Summary, RunError> {
    if let Some(caution) = scene.implicit_walls_caution() {
        log::warn!("{caution}");
    }
    match opts.backend {
        BackendChoice::Cpu => {
            let b = CpuBackend::new(cpu_config::<D>(scene), particles);
            run_with(scene, b, resume, opts, progress)
        }
        #[cfg(feature = "gpu")]
        BackendChoice::Gpu => {
            use crate::backend::gpu::{GpuBackend, Precision};
            let precision = if opts.gpu_f64 { Precision::F64 } else { Precision::F32 };
            let b = GpuBackend::with_precision(cpu_config::<D>(scene), particles, precision)
                .map_err(|e| RunError::Backend { message: e.to_string() })?;
            run_with(scene, b, resume, opts, progress)
        }
        #[cfg(not(feature = "gpu"))]
        BackendChoice::Gpu => Err(RunError::Backend {
            message: "this build has no GPU back end (built without the `gpu` feature); use --backend cpu".into(),
        }),
    }
}

fn run_with<const D: usize, B: Backend<D>>(
    scene: &Scene,
    mut backend: B,
    resume: Option<&Checkpoint>,
    opts: &RunOptions,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<Summary, RunError> {
    let start = Instant::now();
    let steps = opts.steps.unwrap_or(scene.steps) as u64;
    let (mut sim, mut writer) = match resume {
        None => (
            Simulation::new(scene, backend),
            Writer::new(
                &opts.out_dir,
                opts.force,
                scene.output.clone(),
                scene.render,
            )?,
        ),
        Some(c) => {
            backend.restore_books(
                c.drops.iter().map(DropState::drop).collect(),
                c.latent_heat_j,
                crate::backend::HeatBooks {
                    thermostat_j: c.thermostat_heat_j,
                    ambient_j: c.ambient_heat_j,
                    ambient_vapour_kg: c.ambient_vapour_kg,
                },
            );
            let sim = Simulation::resume(
                scene,
                backend,
                c.step,
                c.time_s,
                &c.limit_counts,
                c.surface.clone(),
            )
            .map_err(|m| RunError::Backend {
                message: format!("checkpoint: {m}"),
            })?;
            (
                sim,
                Writer::resume(&opts.out_dir, c, scene.output.clone(), scene.render)?,
            )
        }
    };
    let mut record = RunRecord {
        dewsph_version: env!("CARGO_PKG_VERSION").to_string(),
        scene: scene.name.clone(),
        scene_hash: scene.hash_hex(),
        threads: rayon::current_num_threads(),
        backend: sim.backend.name().to_string(),
        precision: if opts.backend == BackendChoice::Gpu && !opts.gpu_f64 {
            "f32".into()
        } else {
            "f64".into()
        },
        steps,
        start_unix_s: now_unix_s(),
        end_unix_s: None,
        steps_taken: 0,
        simulated_s: 0.0,
        passes: Vec::new(),
        limits: Vec::new(),
    };
    writer.record(&record)?;
    log::info!(
        "scene `{}` (hash {}) on {} threads, {} back end, {}",
        record.scene,
        record.scene_hash,
        record.threads,
        record.backend,
        record.precision
    );
    if resume.is_none() {
        let first = diagnostics(&mut sim, 0, 0.0, 0.0, "none");
        writer.output(&mut sim, first)?;
    }
    while sim.step < steps {
        let info = sim.advance()?;
        progress(info.step, steps);
        if info.step % scene.output_every as u64 == 0 || info.step == steps {
            let row = diagnostics(
                &mut sim,
                info.step,
                info.time_s,
                info.dt_s,
                info.limit.name(),
            );
            writer.output(&mut sim, row)?;
            if opts.checkpoint_every.is_some_and(|n| info.step % n == 0) {
                writer.checkpoint(scene, &mut sim)?;
            }
        }
    }
    record.end_unix_s = Some(now_unix_s());
    record.steps_taken = sim.step;
    record.simulated_s = sim.time_s;
    record.passes = sim
        .stats()
        .into_iter()
        .map(|(p, s)| PassRecord {
            pass: p.name().to_string(),
            calls: s.calls,
            wall_s: s.wall.as_secs_f64(),
        })
        .collect();
    record.limits = sim
        .limit_counts()
        .into_iter()
        .map(|(l, n)| LimitRecord {
            limit: l.name().to_string(),
            steps: n,
        })
        .collect();
    writer.record(&record)?;
    Ok(Summary {
        steps: sim.step,
        simulated_s: sim.time_s,
        wall: start.elapsed(),
        particles: sim.backend.particles().len(),
        frames: writer.frames.len(),
        passes: sim.stats(),
        limits: sim.limit_counts(),
        solves: sim.pressure_solves(),
        density_variation: sim.guard().and_then(|g| {
            g.largest_density_variation()
                .map(|(largest, step)| DensityVariation {
                    largest,
                    step,
                    first_step: g.first_step().unwrap_or(step),
                    last_step: sim.step,
                    limit: g.max_density_variation(),
                })
        }),
    })
}
