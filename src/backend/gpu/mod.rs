//! The wgpu back end (feature `gpu`): particle passes as WGSL compute shaders, each `.wgsl` beside
//! this file, checked against the CPU reference (`tests/gpu/`).
//!
//! One back end, [`GpuBackend`] (`backend.rs`), keeps the particle state on the device for the whole
//! run: the neighbour search (`grid.rs`), density and the equation of state, forces (pressure,
//! viscosity, walls, gravity, Eq. 2), heat (Eq. 10, Cleary–Monaghan) with the Eq. 11 ambient
//! (`ambient.rs`), humidity (Brookshaw, Eq. 12 with the cubic spline), the integration and
//! condensation (`phase.wgsl`). Its per-pass methods are the [`crate::backend::Backend`] trait's, and
//! its read-backs (neighbour list, accelerations, heat and vapour rates) let a test run one pass on a
//! chosen state and compare it with the CPU. `context.rs` opens the device and compiles the shaders.
//!
//! Precision: f32 by default, f64 where the adapter offers `SHADER_F64` ([`Precision`]; the shaders
//! are written in an alias `real`). Positions are stored relative to the domain's minimum corner so
//! that f32 keeps its digits. Agreement with the f64 reference is checked per particle against
//! `|g - c| ≤ k · u · (n_i + 4 L/h) · B_i`, with `u` the unit roundoff, `n_i` the particle's neighbour
//! count, `L/h` the largest domain extent over the smoothing length (position rounding of `u L` moves
//! `q` by `u L/h`), `k = 8`, and `B_i` the sum of the absolute values of the terms (computed by the
//! CPU): for density `B_i = ρ_i` (all terms are positive), for heat `B_i = Σ_j |c_ij| (|T_i| + |T_j|)`,
//! which also covers the rounding of the temperatures themselves, for forces the sum of the
//! magnitudes of every pair term and body force (per component the error is bounded by the vector's).

mod ambient;
mod backend;
mod context;
mod grid;
mod readback;
mod state;
mod supported;

use ambient::DeviceLayer;
pub use backend::GpuBackend;
pub use context::GpuContext;
use grid::GridShape;

use crate::domain::Domain;
use crate::kernel::Kernel;
use crate::particles::Vector;
use crate::physics::brookshaw::ETA2_OVER_H2;

pub(super) const COMMON: &str = include_str!("common.wgsl");
pub(super) const DENSITY: &str = concat!(include_str!("flow.wgsl"), include_str!("density.wgsl"));
pub(super) const HEAT: &str = include_str!("heat.wgsl");
pub(super) const FORCES: &str = concat!(include_str!("flow.wgsl"), include_str!("forces.wgsl"));
pub(super) const HUMIDITY: &str = include_str!("humidity.wgsl");
pub(super) const GRID: &str = include_str!("grid.wgsl");
pub(super) const RESIDENT: &str = include_str!("resident.wgsl");
pub(super) const AMBIENT: &str = include_str!("ambient.wgsl");
pub(super) const PHASE: &str = include_str!("phase.wgsl");

/// Why the GPU back end cannot run.
#[derive(Debug, Clone, PartialEq)]
pub enum GpuError {
    /// No Vulkan adapter (install a driver, or Mesa's lavapipe, or use `--backend cpu`).
    NoAdapter(String),
    /// The device could not be opened.
    Device(String),
    /// A shader failed to compile (reported at start-up).
    Shader {
        /// Which shader, by file name (e.g. `density.wgsl`).
        name: &'static str,
        /// The compiler's diagnostic.
        message: String,
    },
    /// A buffer would exceed the adapter's limit.
    Limit {
        /// Name of the adapter limit exceeded (e.g. `max_storage_buffer_binding_size`).
        limit: &'static str,
        /// Size the buffer would need, bytes.
        bytes: u64,
        /// The adapter's limit, bytes.
        max: u64,
        /// Number of particles the buffer was sized for.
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
    /// Single-precision shaders, the default.
    F32,
    /// Double-precision shaders (needs the adapter's `SHADER_F64`).
    F64,
}

impl Precision {
    pub(super) fn bytes(self) -> usize {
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
    pub(super) fn pack(self, values: impl IntoIterator<Item = f64>) -> Vec<u8> {
        let mut out = Vec::new();
        for v in values {
            match self {
                Precision::F32 => out.extend_from_slice(&(v as f32).to_le_bytes()),
                Precision::F64 => out.extend_from_slice(&v.to_le_bytes()),
            }
        }
        out
    }

    pub(super) fn unpack(self, bytes: &[u8]) -> Vec<f64> {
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
pub(super) struct Params {
    pub(super) n: u32,
    pub(super) scheme: u32,
    pub(super) h: f64,
    pub(super) sigma: f64,
    pub(super) extent: [f64; 4],
    pub(super) periodic: [u32; 4],
    pub(super) rest_density: f64,
    pub(super) eta2: f64,
}

impl Params {
    pub(super) fn new<const D: usize>(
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

    pub(super) fn bytes(&self, p: Precision) -> Vec<u8> {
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

/// The flow uniforms of `flow.wgsl`: two `vec4<real>`, nine `real` and a `vec4<u32>`.
pub(super) fn flow_bytes<const D: usize>(
    p: Precision,
    m: &crate::physics::fluid::MomentumParams<D>,
    eos: &crate::physics::fluid::TaitEos,
) -> Vec<u8> {
    use crate::physics::fluid::BodyForce;
    let reference = match m.body_force {
        BodyForce::FullGravity => 0.0,
        BodyForce::Boussinesq { reference_density } => reference_density,
    };
    let reals = [
        m.viscosity,
        m.artificial_viscosity * m.sound_speed * m.smoothing_length,
        m.convection.buoyancy_coefficient,
        m.convection.max_temperature,
        eos.sound_speed * eos.sound_speed / eos.exponent,
        m.convection.density_coefficient,
        reference,
        m.lattice_volume,
        eos.background,
    ];
    let mut b = p.pack(vec4(&m.gravity).into_iter().chain(vec4(&m.up)).chain(reals));
    // `vec4<u32>` aligns to 16 bytes.
    b.resize(b.len().div_ceil(16) * 16, 0);
    for v in [
        eos.exponent as u32,
        eos.clamp_negative as u32,
        m.no_slip as u32,
        0,
    ] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    // The struct's size is a multiple of its alignment, that of a `vec4<real>`.
    let align = 4 * p.bytes();
    b.resize(b.len().div_ceil(align) * align, 0);
    b
}

/// A vector padded to the four components of a `vec4<real>`.
pub(super) fn vec4<const D: usize>(x: &Vector<D>) -> [f64; 4] {
    let mut v = [0.0; 4];
    for k in 0..D {
        v[k] = x[k];
    }
    v
}

/// Host–device traffic, counted so that tests can hold the back end to "read back only for output".
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Transfers {
    /// Whole-state copies to the host (output, and the phase pass).
    pub downloads: usize,
    /// Whole-state copies to the device (start, and after the phase pass).
    pub uploads: usize,
    /// Reads of a few numbers (the limiter's maxima, the health flag, the list's length, the
    /// condensation events).
    pub small_reads: usize,
}
