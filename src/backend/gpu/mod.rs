//! The wgpu back end (feature `gpu`): particle passes as WGSL compute shaders, each `.wgsl` beside
//! this file, checked against the CPU reference (`tests/gpu.rs`).
//!
//! The neighbour search (`grid.rs`), density, forces (pressure, viscosity, walls, gravity, Eq. 2),
//! heat (Eq. 10, Cleary–Monaghan), humidity (Brookshaw, Eq. 12 with the cubic spline), the equation
//! of state, the integration (`resident.rs`), the Eq. 11 ambient (`ambient.rs`) and condensation
//! (`phase.wgsl`) run on the device; [`GpuBackend`] keeps the state
//! there between steps. [`GpuInputs`] runs single passes on uploaded data, for the cross-backend
//! tests.
//!
//! Precision: f32 by default, f64 where the adapter offers `SHADER_F64` ([`Precision`]; the shaders
//! are written in an alias `real`). Positions are stored relative to the domain's minimum corner so
//! that f32 keeps its digits. Agreement with the f64 reference is checked per particle against
//! `|g - c| ≤ k · u · (n_i + 4 L/h) · B_i`, with `u = 2⁻²⁴`, `n_i` the particle's neighbour count,
//! `L/h` the largest domain extent over the smoothing length (position rounding of `u L` moves `q` by
//! `u L/h`), `k = 8`, and `B_i` the sum of the absolute values of the terms (computed by the CPU): for
//! density `B_i = ρ_i` (all terms are positive), for heat `B_i = Σ_j |c_ij| (|T_i| + |T_j|)`, which
//! also covers the rounding of the temperatures themselves, for forces the sum of the magnitudes of
//! every pair term and body force (per component the error is bounded by the vector's).

mod ambient;
mod grid;
mod resident;

pub use ambient::DeviceLayer;
pub use grid::{DeviceNeighbors, GridShape};
pub use resident::{GpuBackend, Transfers};

use std::borrow::Cow;

use wgpu::util::DeviceExt;

use crate::domain::Domain;
use crate::kernel::{Kernel, KernelKind};
use crate::neighbor::NeighborList;
use crate::particles::{Kind, Vector};
use crate::physics::brookshaw::ETA2_OVER_H2;
use crate::physics::heat::HeatScheme;

const COMMON: &str = include_str!("common.wgsl");
const DENSITY: &str = include_str!("density.wgsl");
const HEAT: &str = include_str!("heat.wgsl");
const FORCES: &str = include_str!("forces.wgsl");
const HUMIDITY: &str = include_str!("humidity.wgsl");
const GRID: &str = include_str!("grid.wgsl");
const RESIDENT: &str = include_str!("resident.wgsl");
const AMBIENT: &str = include_str!("ambient.wgsl");
const PHASE: &str = include_str!("phase.wgsl");

/// Why the GPU back end cannot run.
#[derive(Debug, Clone, PartialEq)]
pub enum GpuError {
    /// No Vulkan adapter (install a driver, or Mesa's lavapipe, or use `--backend cpu`).
    NoAdapter(String),
    /// The device could not be opened.
    Device(String),
    /// A shader failed to compile (reported at start-up).
    Shader { name: &'static str, message: String },
    /// A buffer would exceed the adapter's limit.
    Limit {
        limit: &'static str,
        bytes: u64,
        max: u64,
        particles: usize,
    },
    /// Something the GPU passes do not support yet.
    Unsupported(String),
}

impl std::fmt::Display for GpuError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GpuError::NoAdapter(m) => write!(
                f,
                "no GPU adapter found ({m}); install a Vulkan driver (or Mesa's lavapipe) or run with --backend cpu"
            ),
            GpuError::Device(m) => write!(f, "cannot open the GPU device: {m}"),
            GpuError::Shader { name, message } => {
                write!(f, "shader {name} failed to compile: {message}")
            }
            GpuError::Limit {
                limit,
                bytes,
                max,
                particles,
            } => write!(
                f,
                "{particles} particles need a {bytes}-byte buffer, above the adapter's {limit} of {max} bytes"
            ),
            GpuError::Unsupported(m) => write!(f, "not supported on the GPU yet: {m}"),
        }
    }
}

impl std::error::Error for GpuError {}

/// Floating-point precision of the shaders: f32 by default, f64 where the adapter offers
/// `SHADER_F64` (lavapipe does).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precision {
    F32,
    F64,
}

impl Precision {
    fn bytes(self) -> usize {
        match self {
            Precision::F32 => 4,
            Precision::F64 => 8,
        }
    }

    /// Unit roundoff `u`.
    pub fn unit_roundoff(self) -> f64 {
        match self {
            Precision::F32 => 2f64.powi(-24),
            Precision::F64 => 2f64.powi(-53),
        }
    }

    /// `values` as the shader's `real`, little-endian.
    fn pack(self, values: impl IntoIterator<Item = f64>) -> Vec<u8> {
        let mut out = Vec::new();
        for v in values {
            match self {
                Precision::F32 => out.extend_from_slice(&(v as f32).to_le_bytes()),
                Precision::F64 => out.extend_from_slice(&v.to_le_bytes()),
            }
        }
        out
    }

    fn unpack(self, bytes: &[u8]) -> Vec<f64> {
        match self {
            Precision::F32 => bytes
                .chunks_exact(4)
                .map(|b| f32::from_le_bytes(b.try_into().unwrap()) as f64)
                .collect(),
            Precision::F64 => bytes
                .chunks_exact(8)
                .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
                .collect(),
        }
    }
}

/// The uniform block of every shader (`Params` in `common.wgsl`), laid out by WGSL's rules for the
/// chosen `real`: `n, scheme: u32`, `h, sigma: real`, `extent: vec4<real>` (aligned to 16 or 32
/// bytes), `periodic: vec4<u32>`, `rest_density, eta2, _pad0, _pad1: real`, size rounded up to the
/// struct's alignment.
#[derive(Clone, Copy, Debug)]
struct Params {
    n: u32,
    scheme: u32,
    h: f64,
    sigma: f64,
    extent: [f64; 4],
    periodic: [u32; 4],
    rest_density: f64,
    eta2: f64,
}

impl Params {
    fn new<const D: usize>(
        domain: &Domain<D>,
        kernel: &Kernel<D>,
        n: usize,
        rest_density: f64,
    ) -> Params {
        let mut extent = [0.0f64; 4];
        let mut periodic = [0u32; 4];
        for k in 0..D {
            extent[k] = domain.max[k] - domain.min[k];
            periodic[k] = domain.periodic[k] as u32;
        }
        // The fourth slot carries the dimension (the ∇²W of the humidity pass needs it).
        periodic[3] = D as u32;
        let h = kernel.smoothing_length();
        Params {
            n: n as u32,
            scheme: 0,
            h,
            sigma: kernel.w(0.0),
            extent,
            periodic,
            rest_density,
            eta2: ETA2_OVER_H2 * h * h,
        }
    }

    fn bytes(&self, p: Precision) -> Vec<u8> {
        let r = p.bytes();
        let mut b = Vec::new();
        b.extend_from_slice(&self.n.to_le_bytes());
        b.extend_from_slice(&self.scheme.to_le_bytes());
        b.extend(p.pack([self.h, self.sigma]));
        let align = 4 * r; // vec4<real>
        b.resize(b.len().div_ceil(align) * align, 0);
        b.extend(p.pack(self.extent));
        for v in self.periodic {
            b.extend_from_slice(&v.to_le_bytes());
        }
        b.extend(p.pack([self.rest_density, self.eta2, 0.0, 0.0]));
        b.resize(b.len().div_ceil(align) * align, 0);
        b
    }
}

/// An opened device with the compiled pipelines.
pub struct GpuContext {
    device: wgpu::Device,
    queue: wgpu::Queue,
    /// The adapter, for reports ("llvmpipe (LLVM ...)" on lavapipe).
    pub adapter_name: String,
    density: wgpu::ComputePipeline,
    heat: wgpu::ComputePipeline,
    forces: wgpu::ComputePipeline,
    humidity: wgpu::ComputePipeline,
    grid: grid::GridPipelines,
    resident: resident::ResidentPipelines,
    ambient: wgpu::ComputePipeline,
    phase: resident::PhasePipelines,
    max_storage: u64,
    /// The precision the shaders were compiled for.
    pub precision: Precision,
}

/// The flow uniforms of `forces.wgsl`: two `vec4<real>` and four `real` (48 or 96 bytes).
fn flow_bytes<const D: usize>(
    p: Precision,
    m: &crate::physics::fluid::MomentumParams<D>,
) -> Vec<u8> {
    let rest = [
        m.viscosity,
        m.artificial_viscosity * m.sound_speed * m.smoothing_length,
        m.convection.buoyancy_coefficient,
        m.convection.max_temperature,
    ];
    p.pack(vec4(&m.gravity).into_iter().chain(vec4(&m.up)).chain(rest))
}

/// A vector padded to the four components of a `vec4<real>`.
fn vec4<const D: usize>(x: &Vector<D>) -> [f64; 4] {
    let mut v = [0.0; 4];
    for k in 0..D {
        v[k] = x[k];
    }
    v
}

impl GpuContext {
    /// Opens the first adapter and compiles every shader in f32; a shader error is reported here,
    /// at start-up, with the shader's name.
    pub fn new() -> Result<GpuContext, GpuError> {
        GpuContext::with_precision(Precision::F32)
    }

    /// As [`GpuContext::new`], in the given precision (f64 needs the adapter's `SHADER_F64`).
    pub fn with_precision(precision: Precision) -> Result<GpuContext, GpuError> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle());
        let adapter =
            pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions::default()))
                .map_err(|e| GpuError::NoAdapter(e.to_string()))?;
        let adapter_name = adapter.get_info().name;
        let features = if precision == Precision::F64 {
            if !adapter.features().contains(wgpu::Features::SHADER_F64) {
                return Err(GpuError::Unsupported(format!(
                    "f64 shaders on {adapter_name} (no SHADER_F64); use f32"
                )));
            }
            wgpu::Features::SHADER_F64
        } else {
            wgpu::Features::empty()
        };
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("dewsph"),
            required_features: features,
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| GpuError::Device(e.to_string()))?;
        let max_storage = device.limits().max_storage_buffer_binding_size as u64;
        let compile = |name: &'static str,
                       body: &str,
                       entries: &[&str]|
         -> Result<Vec<wgpu::ComputePipeline>, GpuError> {
            let guard = device.push_error_scope(wgpu::ErrorFilter::Validation);
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(name),
                source: wgpu::ShaderSource::Wgsl(Cow::Owned(format!(
                    "alias real = {};\n{COMMON}\n{body}",
                    if precision == Precision::F64 {
                        "f64"
                    } else {
                        "f32"
                    }
                ))),
            });
            let pipelines = entries
                .iter()
                .map(|&entry| {
                    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                        label: Some(name),
                        layout: None,
                        module: &module,
                        entry_point: Some(entry),
                        compilation_options: Default::default(),
                        cache: None,
                    })
                })
                .collect();
            match pollster::block_on(guard.pop()) {
                Some(e) => Err(GpuError::Shader {
                    name,
                    message: e.to_string(),
                }),
                None => Ok(pipelines),
            }
        };
        let main = |name, body| compile(name, body, &["main"]).map(|mut p| p.remove(0));
        let density = main("density.wgsl", DENSITY)?;
        let heat = main("heat.wgsl", HEAT)?;
        let forces = main("forces.wgsl", FORCES)?;
        let humidity = main("humidity.wgsl", HUMIDITY)?;
        let grid = grid::GridPipelines::from(compile(
            "grid.wgsl",
            GRID,
            &grid::GridPipelines::ENTRY_POINTS,
        )?);
        let ambient = main("ambient.wgsl", AMBIENT)?;
        let phase = resident::PhasePipelines::from(compile(
            "phase.wgsl",
            PHASE,
            &resident::PhasePipelines::ENTRY_POINTS,
        )?);
        let resident = resident::ResidentPipelines::from(compile(
            "resident.wgsl",
            RESIDENT,
            &resident::ResidentPipelines::ENTRY_POINTS,
        )?);
        Ok(GpuContext {
            device,
            queue,
            adapter_name,
            density,
            heat,
            forces,
            humidity,
            grid,
            resident,
            ambient,
            phase,
            max_storage,
            precision,
        })
    }

    pub(crate) fn check_size(&self, bytes: u64, particles: usize) -> Result<(), GpuError> {
        if bytes > self.max_storage {
            return Err(GpuError::Limit {
                limit: "max_storage_buffer_binding_size",
                bytes,
                max: self.max_storage,
                particles,
            });
        }
        Ok(())
    }

    fn storage<T: bytemuck::Pod>(&self, label: &str, data: &[T]) -> wgpu::Buffer {
        self.storage_bytes(label, bytemuck::cast_slice(data))
    }

    /// `values` as an array of the shader's `real`.
    fn reals(&self, label: &str, values: impl IntoIterator<Item = f64>) -> wgpu::Buffer {
        self.storage_bytes(label, &self.precision.pack(values))
    }

    fn storage_bytes(&self, label: &str, bytes: &[u8]) -> wgpu::Buffer {
        // Zero-length bindings are invalid: pad empty arrays with one element.
        let padded;
        let contents = if bytes.is_empty() {
            padded = vec![0u8; 16];
            &padded[..]
        } else {
            bytes
        };
        self.device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage: wgpu::BufferUsages::STORAGE
                    | wgpu::BufferUsages::COPY_SRC
                    | wgpu::BufferUsages::COPY_DST,
            })
    }

    fn uniform(&self, bytes: &[u8]) -> wgpu::Buffer {
        self.device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("uniform"),
                contents: bytes,
                usage: wgpu::BufferUsages::UNIFORM,
            })
    }

    /// Runs `pipeline` over `n` particles with `inputs` bound at 0.. (binding `out_binding` is the
    /// output, `width` reals per particle), and reads the output back as f64.
    fn run(
        &self,
        pipeline: &wgpu::ComputePipeline,
        params: &Params,
        inputs: &[(u32, &wgpu::Buffer)],
        out_binding: u32,
        n: usize,
    ) -> Vec<f64> {
        self.run_wide(pipeline, params, inputs, out_binding, n, 1)
    }

    /// Records one dispatch of `groups` workgroups of `pipeline` with `entries` bound.
    fn dispatch(
        &self,
        enc: &mut wgpu::CommandEncoder,
        pipeline: &wgpu::ComputePipeline,
        entries: &[(u32, &wgpu::Buffer)],
        groups: u32,
    ) {
        let entries: Vec<wgpu::BindGroupEntry> = entries
            .iter()
            .map(|(b, buf)| wgpu::BindGroupEntry {
                binding: *b,
                resource: buf.as_entire_binding(),
            })
            .collect();
        let bind = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &pipeline.get_bind_group_layout(0),
            entries: &entries,
        });
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: None,
            timestamp_writes: None,
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.dispatch_workgroups(groups, 1, 1);
    }

    /// Copies `count` bytes of `buffer` from `offset` back to the host (waits for the device).
    fn read_bytes(&self, buffer: &wgpu::Buffer, offset: u64, count: u64) -> Vec<u8> {
        let size = count.max(4).div_ceil(4) * 4;
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("staging"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc = self.device.create_command_encoder(&Default::default());
        enc.copy_buffer_to_buffer(buffer, offset, &staging, 0, size);
        self.queue.submit([enc.finish()]);
        staging.map_async(wgpu::MapMode::Read, .., |r| {
            r.expect("mapping the result buffer")
        });
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .expect("device poll");
        let bytes =
            staging.get_mapped_range(..).expect("the mapped result")[..count as usize].to_vec();
        staging.unmap();
        bytes
    }

    /// A CSR neighbour list of `n` particles on the device, copied back.
    fn read_list(&self, offsets: &wgpu::Buffer, nbr: &wgpu::Buffer, n: usize) -> NeighborList {
        let offsets: Vec<usize> = self
            .read_u32(offsets, 0, n + 1)
            .into_iter()
            .map(|o| o as usize)
            .collect();
        let pairs = offsets[n];
        NeighborList {
            indices: if pairs == 0 {
                Vec::new()
            } else {
                self.read_u32(nbr, 0, pairs)
            },
            offsets,
        }
    }

    /// The first `count` values of an array of the shaders' `real`, as f64.
    fn read_reals(&self, buffer: &wgpu::Buffer, count: usize) -> Vec<f64> {
        let bytes = self.read_bytes(buffer, 0, (count * self.precision.bytes()) as u64);
        self.precision.unpack(&bytes)
    }

    /// `count` u32 values of `buffer` from index `first`.
    fn read_u32(&self, buffer: &wgpu::Buffer, first: usize, count: usize) -> Vec<u32> {
        let bytes = self.read_bytes(buffer, 4 * first as u64, 4 * count as u64);
        bytemuck::pod_collect_to_vec(&bytes)
    }

    fn run_wide(
        &self,
        pipeline: &wgpu::ComputePipeline,
        params: &Params,
        inputs: &[(u32, &wgpu::Buffer)],
        out_binding: u32,
        n: usize,
        width: usize,
    ) -> Vec<f64> {
        let uniform = self.uniform(&params.bytes(self.precision));
        let out = self.reals("out", std::iter::repeat_n(0.0, n.max(1) * width));
        let mut entries = vec![(0, &uniform), (out_binding, &out)];
        entries.extend_from_slice(inputs);
        let mut enc = self.device.create_command_encoder(&Default::default());
        self.dispatch(&mut enc, pipeline, &entries, (n as u32).div_ceil(64).max(1));
        self.queue.submit([enc.finish()]);
        self.read_reals(&out, n * width)
    }
}

/// The particle data a GPU pass reads, converted once: f32, positions relative to the domain.
pub struct GpuInputs {
    n: usize,
    params: Params,
    pos: wgpu::Buffer,
    mass: wgpu::Buffer,
    kind: wgpu::Buffer,
    density: wgpu::Buffer,
    offsets: wgpu::Buffer,
    nbr: wgpu::Buffer,
    /// The sort behind the list, where the device built it.
    searched: Option<DeviceNeighbors>,
}

/// Where the neighbour list of an upload comes from.
enum ListSource<'a> {
    /// Built on the host (the CPU grid).
    Host(&'a NeighborList),
    /// Built on the device, over these cells.
    Device(&'a GridShape),
}

impl GpuInputs {
    /// Uploads positions (relative to `domain.min`), masses, kinds, densities and the CSR neighbour
    /// list. Cubic spline kernels only, so far.
    #[allow(clippy::too_many_arguments)]
    pub fn upload<const D: usize>(
        ctx: &GpuContext,
        domain: &Domain<D>,
        kernel: &Kernel<D>,
        position: &[Vector<D>],
        mass: &[f64],
        kind: &[Kind],
        density: &[f64],
        neighbors: &NeighborList,
        rest_density: f64,
    ) -> Result<GpuInputs, GpuError> {
        Self::upload_with(
            ctx,
            domain,
            kernel,
            position,
            mass,
            kind,
            density,
            ListSource::Host(neighbors),
            rest_density,
        )
    }

    /// As [`GpuInputs::upload`], with the neighbour list built on the device over `cells` (the
    /// CPU grid's, [`GridShape::of`]).
    #[allow(clippy::too_many_arguments)]
    pub fn upload_and_search<const D: usize>(
        ctx: &GpuContext,
        domain: &Domain<D>,
        kernel: &Kernel<D>,
        cells: &GridShape,
        position: &[Vector<D>],
        mass: &[f64],
        kind: &[Kind],
        density: &[f64],
        rest_density: f64,
    ) -> Result<GpuInputs, GpuError> {
        Self::upload_with(
            ctx,
            domain,
            kernel,
            position,
            mass,
            kind,
            density,
            ListSource::Device(cells),
            rest_density,
        )
    }

    #[allow(clippy::too_many_arguments)]
    fn upload_with<const D: usize>(
        ctx: &GpuContext,
        domain: &Domain<D>,
        kernel: &Kernel<D>,
        position: &[Vector<D>],
        mass: &[f64],
        kind: &[Kind],
        density: &[f64],
        list: ListSource,
        rest_density: f64,
    ) -> Result<GpuInputs, GpuError> {
        if kernel.kind() != KernelKind::CubicSpline {
            return Err(GpuError::Unsupported(format!(
                "kernel {}",
                kernel.kind().name()
            )));
        }
        let n = position.len();
        ctx.check_size((n * 4 * ctx.precision.bytes()) as u64, n)?;
        if let ListSource::Host(neighbors) = list {
            ctx.check_size((neighbors.indices.len() * 4) as u64, n)?;
        }
        let pos = position.iter().flat_map(|x| {
            let mut p = [0.0f64; 4];
            for k in 0..D {
                p[k] = x[k] - domain.min[k];
            }
            p
        });
        let params = Params::new(domain, kernel, n, rest_density);
        let kinds: Vec<u32> = kind.iter().map(|&k| k as u32).collect();
        let pos = ctx.reals("pos", pos);
        let (offsets, nbr, searched) = match list {
            ListSource::Host(neighbors) => {
                let offsets: Vec<u32> = neighbors.offsets.iter().map(|&o| o as u32).collect();
                (
                    ctx.storage("offsets", &offsets),
                    ctx.storage("nbr", &neighbors.indices),
                    None,
                )
            }
            ListSource::Device(cells) => {
                let found = ctx.search(&params, cells, &pos, n)?;
                (found.offsets.clone(), found.nbr.clone(), Some(found))
            }
        };
        Ok(GpuInputs {
            n,
            params,
            pos,
            mass: ctx.reals("mass", mass.iter().copied()),
            kind: ctx.storage("kind", &kinds),
            density: ctx.reals("density", density.iter().copied()),
            offsets,
            nbr,
            searched,
        })
    }

    /// The neighbour list on the device, copied back.
    pub fn neighbor_list(&self, ctx: &GpuContext) -> NeighborList {
        ctx.read_list(&self.offsets, &self.nbr, self.n)
    }

    /// Where the device built the list: the particles in cell order and each cell's start.
    pub fn cell_order(&self, ctx: &GpuContext) -> Option<(Vec<u32>, Vec<u32>)> {
        self.searched.as_ref().map(|s| {
            (
                ctx.read_u32(&s.sorted, 0, self.n),
                ctx.read_u32(&s.cell_start, 0, s.cells + 1),
            )
        })
    }

    /// The shared particle bindings 1–6 (`common.wgsl`) followed by a pass's own `extra` ones.
    fn bindings<'a>(&'a self, extra: &[(u32, &'a wgpu::Buffer)]) -> Vec<(u32, &'a wgpu::Buffer)> {
        let mut b = vec![
            (1, &self.pos),
            (2, &self.mass),
            (3, &self.kind),
            (4, &self.density),
            (5, &self.offsets),
            (6, &self.nbr),
        ];
        b.extend_from_slice(extra);
        b
    }

    /// Summation density (the twin of `physics::fluid::summation_density`).
    pub fn density(&self, ctx: &GpuContext) -> Vec<f64> {
        let inputs = self.bindings(&[]);
        ctx.run(&ctx.density, &self.params, &inputs, 7, self.n)
    }

    /// Accelerations (the twin of `physics::fluid::momentum`), 3D vectors per particle.
    #[allow(clippy::too_many_arguments)]
    pub fn forces<const D: usize>(
        &self,
        ctx: &GpuContext,
        velocity: &[Vector<D>],
        pressure: &[f64],
        temperature: &[f64],
        params: &crate::physics::fluid::MomentumParams<D>,
    ) -> Result<Vec<[f64; 3]>, GpuError> {
        if params.convection.rest_density != self.params.rest_density {
            return Err(GpuError::Unsupported(
                "a rest density different from the upload's".into(),
            ));
        }
        let vel_p = (0..self.n).flat_map(|i| {
            let mut v = [0.0f64; 4];
            for k in 0..D {
                v[k] = velocity[i][k];
            }
            v[3] = pressure[i];
            v
        });
        let flow = flow_bytes(ctx.precision, params);
        let vel_p = ctx.reals("vel_p", vel_p);
        let temps = ctx.reals("temperature", temperature.iter().copied());
        let flow = ctx.uniform(&flow);
        let inputs = self.bindings(&[(8, &vel_p), (9, &temps), (10, &flow)]);
        let out = ctx.run_wide(&ctx.forces, &self.params, &inputs, 7, self.n, 4);
        Ok(out.chunks_exact(4).map(|c| [c[0], c[1], c[2]]).collect())
    }

    /// Vapour mass rates `dm_v/dt` (the twin of `physics::humidity::vapour_rate`), for the Brookshaw
    /// form and Eq. 12 with the cubic spline.
    /// Returns the rates and the largest Gershgorin row sum.
    pub fn humidity(
        &self,
        ctx: &GpuContext,
        scheme: crate::physics::humidity::HumidityScheme,
        vapour: &[f64],
        mass: &[f64],
        diffusivity: f64,
    ) -> Result<(Vec<f64>, f64), GpuError> {
        use crate::physics::humidity::HumidityScheme;
        let code = match scheme {
            HumidityScheme::Brookshaw => 0,
            HumidityScheme::Eq12(KernelKind::CubicSpline) => 1,
            other => {
                return Err(GpuError::Unsupported(format!(
                    "humidity scheme {}",
                    other.name()
                )));
            }
        };
        let data = ctx.reals(
            "vapour",
            (0..self.n).flat_map(|i| [vapour[i] / mass[i], diffusivity, vapour[i], 0.0]),
        );
        let params = Params {
            scheme: code,
            ..self.params
        };
        let inputs = self.bindings(&[(8, &data)]);
        Ok(split_rate_row(ctx.run_wide(
            &ctx.humidity,
            &params,
            &inputs,
            7,
            self.n,
            2,
        )))
    }

    /// Conduction rates (the twin of `physics::heat::conduction_rate`), with the Eq. 11 ambient of
    /// `ambient` at `time_s` where given. Returns the rates and the largest Gershgorin row sum.
    #[allow(clippy::too_many_arguments)]
    pub fn heat(
        &self,
        ctx: &GpuContext,
        scheme: HeatScheme,
        temperature: &[f64],
        heat_capacity: &[f64],
        conductivity: &[f64],
        active: &[bool],
        ambient: Option<(&DeviceLayer, f64)>,
    ) -> Result<(Vec<f64>, f64), GpuError> {
        let code = match scheme {
            HeatScheme::Eq10 => 0,
            HeatScheme::ClearyMonaghan => 1,
            HeatScheme::SecondOrder => {
                return Err(GpuError::Unsupported("the second-order heat form".into()));
            }
        };
        let thermal = ctx.reals(
            "thermal",
            (0..self.n).flat_map(|i| {
                [
                    temperature[i],
                    heat_capacity[i],
                    conductivity[i],
                    if active[i] { 1.0 } else { 0.0 },
                ]
            }),
        );
        let params = ctx.uniform(
            &Params {
                scheme: code,
                ..self.params
            }
            .bytes(ctx.precision),
        );
        let rate = ctx.reals("rate", std::iter::repeat_n(0.0, 2 * self.n));
        let inputs = self.bindings(&[(0, &params), (7, &rate), (8, &thermal)]);
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        ctx.dispatch(
            &mut enc,
            &ctx.heat,
            &inputs,
            (self.n as u32).div_ceil(64).max(1),
        );
        if let Some((layer, time_s)) = ambient {
            layer.record(
                ctx,
                &mut enc,
                &params,
                [&self.pos, &self.kind, &self.density],
                &rate,
                &thermal,
                time_s,
                self.n,
            );
        }
        ctx.queue.submit([enc.finish()]);
        Ok(split_rate_row(ctx.read_reals(&rate, 2 * self.n)))
    }
}

/// `(rate, row)` pairs into the rates and the largest row sum.
fn split_rate_row(v: Vec<f64>) -> (Vec<f64>, f64) {
    let rates = v.chunks_exact(2).map(|c| c[0]).collect();
    let row = v.chunks_exact(2).map(|c| c[1]).fold(0.0, f64::max);
    (rates, row)
}
