//! Running a scene end to end: build the particles, step the pipeline, write frames and diagnostics.
//! The CLI's `run` is a thin wrapper over [`run_scene`]; tests call it directly.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crate::backend::Backend;
use crate::backend::cpu::{CpuBackend, CpuConfig};
use crate::checkpoint::{self, Checkpoint, DropState, ParticleState};
use crate::io::run_record::{LimitRecord, PassRecord, RunRecord, now_unix_s};
use crate::io::{self, diagnostics::Row, vtk};
use crate::kernel::Kernel;
use crate::particles::{Kind, Particles, Vector};
use crate::physics::fluid::{MomentumParams, TaitEos};
use crate::physics::heat::HeatScheme;
use crate::physics::phase::KELVIN;
use crate::pipeline::timestep::DtLimit;
use crate::pipeline::{Pass, PassStats, RunError, Simulation};
use crate::scene::Scene;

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
            },
        ),
        None => (
            Vector::zeros(),
            0.0,
            0.0,
            TaitEos {
                sound_speed: 1.0,
                exponent: 7.0,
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
    CpuConfig {
        domain: scene.domain::<D>(),
        kernel: Kernel::new(scene.kernel, scene.smoothing_length),
        eos,
        momentum: MomentumParams {
            gravity,
            up,
            viscosity,
            artificial_viscosity,
            sound_speed: eos.sound_speed,
            smoothing_length: scene.smoothing_length,
            convection: scene.convection,
        },
        heat: scene.heat.unwrap_or(HeatScheme::ClearyMonaghan),
        moving: scene.fluid.is_some(),
        fixed_temperature: fixed,
        ambient: scene.ambient_layer::<D>(),
        humidity: scene.humidity.as_ref().map(|h| (h.scheme, h.diffusivity)),
        condensation: scene.humidity.as_ref().is_some_and(|h| h.condensation),
    }
}

/// The diagnostics row of the current state of a simulation. With a surface, `drops` counts the
/// surface's drops and `film`, `drop`, `residual`, `runoff` and `off_map_mass_kg` say where its
/// water is; without one, `drops` counts the contact-point drops and `drop_mass_kg` holds it all.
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
    // Without a surface all the liquid is in the contact-point drops.
    let (mut film, mut drop_mass, mut residual, mut running) = (0.0, liquid, 0.0, 0);
    let (mut runoff, mut off_map) = (0.0, 0.0);
    if let Some(s) = sim.surface.as_ref() {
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
        min_temperature_c: tmin,
        max_temperature_c: tmax,
    }
}

fn io_err(path: &Path, e: impl std::fmt::Display) -> RunError {
    RunError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// What a run writes into its output folder; a folder that holds any of them holds another run's
/// outputs.
pub const OUTPUTS: [&str; 6] = [
    "frames",
    "heightmap",
    "frames.pvd",
    "diagnostics.csv",
    "condensation.csv",
    "run.json",
];

/// Writes frames, the collection and the diagnostics as a run goes.
struct Writer {
    out: PathBuf,
    frames: Vec<(f64, String)>,
    diagnostics: io::diagnostics::Appender,
    /// Created at the first condensation event.
    condensation: Option<io::diagnostics::Appender>,
}

impl Writer {
    /// Prepares `out`: refuses a folder that holds another run's outputs unless `force`, which
    /// removes them first (only those: other files in the folder are left alone).
    fn new(out: &Path, force: bool) -> Result<Self, RunError> {
        let present: Vec<&str> = OUTPUTS
            .iter()
            .copied()
            .filter(|f| out.join(f).exists())
            .collect();
        if !present.is_empty() {
            if !force {
                return Err(RunError::Io {
                    path: out.display().to_string(),
                    message: format!(
                        "holds another run's outputs ({}); choose another --out, or add --force to clear them",
                        present.join(", ")
                    ),
                });
            }
            for f in present {
                let p = out.join(f);
                let removed = if p.is_dir() {
                    std::fs::remove_dir_all(&p)
                } else {
                    std::fs::remove_file(&p)
                };
                removed.map_err(|e| io_err(&p, e))?;
            }
        }
        let frames = out.join("frames");
        std::fs::create_dir_all(&frames).map_err(|e| io_err(&frames, e))?;
        let csv = out.join("diagnostics.csv");
        Ok(Writer {
            out: out.to_path_buf(),
            frames: Vec::new(),
            diagnostics: io::diagnostics::Appender::create(&csv).map_err(|e| io_err(&csv, e))?,
            condensation: None,
        })
    }

    /// Continues writing into `out` from `checkpoint`: the rows and frames `out` holds past the
    /// checkpoint's step are discarded first, so that what follows joins on exactly.
    fn resume(out: &Path, checkpoint: &Checkpoint) -> Result<Self, RunError> {
        let keep_rows = |path: &Path, keep: &dyn Fn(&str) -> bool| -> Result<(), RunError> {
            let text = std::fs::read_to_string(path).map_err(|e| io_err(path, e))?;
            let mut kept = String::new();
            for (k, line) in text.lines().enumerate() {
                if k == 0 || keep(line.split(',').next().unwrap_or("")) {
                    kept.push_str(line);
                    kept.push('\n');
                }
            }
            io::write_atomic(path, kept.as_bytes()).map_err(|e| io_err(path, e))
        };
        let (step, time_s) = (checkpoint.step, checkpoint.time_s);
        let csv = out.join("diagnostics.csv");
        keep_rows(&csv, &|first| first.parse::<u64>().is_ok_and(|s| s <= step))?;
        let events = out.join("condensation.csv");
        let condensation = if events.exists() {
            keep_rows(&events, &|first| {
                first.parse::<f64>().is_ok_and(|t| t <= time_s)
            })?;
            Some(io::diagnostics::Appender::append_to(&events).map_err(|e| io_err(&events, e))?)
        } else {
            None
        };
        for dir in ["frames", "heightmap"] {
            let dir = out.join(dir);
            let Ok(entries) = std::fs::read_dir(&dir) else {
                continue;
            };
            for e in entries {
                let path = e.map_err(|e| io_err(&dir, e))?.path();
                let number = path
                    .file_stem()
                    .and_then(|n| n.to_str())
                    .and_then(|n| n.parse::<u64>().ok());
                if number.is_some_and(|n| n > step) {
                    std::fs::remove_file(&path).map_err(|e| io_err(&path, e))?;
                }
            }
        }
        Ok(Writer {
            out: out.to_path_buf(),
            frames: checkpoint.frames.clone(),
            diagnostics: io::diagnostics::Appender::append_to(&csv).map_err(|e| io_err(&csv, e))?,
            condensation,
        })
    }

    fn output<const D: usize, B: Backend<D>>(
        &mut self,
        sim: &mut Simulation<D, B>,
        row: Row,
    ) -> Result<(), RunError> {
        let name = format!("{:05}.vtu", row.step);
        let path = self.out.join("frames").join(&name);
        let drops = sim.backend.drops().to_vec();
        let text = vtk::frame(sim.backend.particles(), &drops, row.time_s);
        io::write_atomic(&path, text.as_bytes()).map_err(|e| io_err(&path, e))?;
        if let Some(surface) = sim.surface.as_ref() {
            let png = self.out.join("frames").join(format!("{:05}.png", row.step));
            crate::surface::render::write_frame(surface, &png).map_err(|e| io_err(&png, e))?;
            let hdir = self.out.join("heightmap");
            std::fs::create_dir_all(&hdir).map_err(|e| io_err(&hdir, e))?;
            let hpng = hdir.join(format!("{:05}.png", row.step));
            crate::surface::render::write_height(surface, &hpng).map_err(|e| io_err(&hpng, e))?;
        }
        let new_events: Vec<io::diagnostics::EventRow> = sim
            .take_events()
            .iter()
            .map(|e| {
                let mut x = [0.0; 3];
                for k in 0..D.min(3) {
                    x[k] = e.position[k];
                }
                io::diagnostics::EventRow {
                    time_s: e.time_s,
                    x_m: x[0],
                    y_m: x[1],
                    z_m: x[2],
                    mass_kg: e.mass,
                    air_id: e.air,
                    solid_id: e.solid,
                }
            })
            .collect();
        if !new_events.is_empty() {
            let csv = self.out.join("condensation.csv");
            if self.condensation.is_none() {
                self.condensation =
                    Some(io::diagnostics::Appender::create(&csv).map_err(|e| io_err(&csv, e))?);
            }
            let appender = self.condensation.as_mut().expect("created above");
            appender.append(&new_events).map_err(|e| io_err(&csv, e))?;
        }
        self.frames.push((row.time_s, format!("frames/{name}")));
        let pvd = self.out.join("frames.pvd");
        io::write_atomic(&pvd, vtk::collection(&self.frames).as_bytes())
            .map_err(|e| io_err(&pvd, e))?;
        let csv = self.out.join("diagnostics.csv");
        self.diagnostics.append(&[row]).map_err(|e| io_err(&csv, e))
    }

    fn checkpoint<const D: usize, B: Backend<D>>(
        &self,
        scene: &Scene,
        sim: &mut Simulation<D, B>,
    ) -> Result<(), RunError> {
        let c = Checkpoint {
            format: checkpoint::FORMAT,
            dewsph_version: env!("CARGO_PKG_VERSION").to_string(),
            scene_text: scene.source.clone(),
            scene_hash: scene.hash_hex(),
            scene_file: scene.name.clone(),
            step: sim.step,
            time_s: sim.time_s,
            limit_counts: sim.limit_counts().into_iter().map(|(_, n)| n).collect(),
            drops: sim.backend.drops().iter().map(DropState::of).collect(),
            latent_heat_j: sim.backend.latent_heat_released_j(),
            surface: sim.surface.as_ref().map(|s| s.state()),
            frames: self.frames.clone(),
            particles: ParticleState::of(sim.backend.particles()),
        };
        let path = self.out.join(checkpoint::FILE);
        c.write(&path).map_err(|e| io_err(&path, e))
    }

    fn record(&self, record: &RunRecord) -> Result<(), RunError> {
        let path = self.out.join("run.json");
        io::write_atomic(&path, record.to_json().as_bytes()).map_err(|e| io_err(&path, e))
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
            Writer::new(&opts.out_dir, opts.force)?,
        ),
        Some(c) => {
            backend.restore_books(
                c.drops.iter().map(DropState::drop).collect(),
                c.latent_heat_j,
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
            (sim, Writer::resume(&opts.out_dir, c)?)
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
    })
}
