//! What every GPU comparison shares: the contexts, the clouds, the configuration and particles
//! the back ends take, the tolerance check and its agreement rows, and where they are written.

use std::sync::{Arc, Mutex};

use dewsph::backend::Backend;
use dewsph::backend::cpu::CpuConfig;
use dewsph::backend::gpu::{GpuBackend, GpuContext, Precision};
use dewsph::domain::Domain;
use dewsph::kernel::{Kernel, KernelKind};
use dewsph::neighbor::{NeighborList, UniformGrid};
use dewsph::particles::{Kind, Particles, Vector};
use dewsph::physics::Neighborhood;
use dewsph::physics::convection::ConvectionModel;
use dewsph::physics::fluid::{self, MomentumParams, TaitEos};
use dewsph::physics::heat::HeatScheme;
use dewsph::rng::SplitMix;
use serde::Serialize;

pub static GPU: Mutex<()> = Mutex::new(());

pub fn required() -> bool {
    std::env::var("DEWSPH_REQUIRE_GPU").is_ok_and(|v| v == "1")
}

pub fn context() -> Option<Arc<GpuContext>> {
    match GpuContext::new() {
        Ok(c) => Some(Arc::new(c)),
        Err(e) if required() => panic!("DEWSPH_REQUIRE_GPU=1 but {e}"),
        Err(e) => {
            eprintln!("GPU test SKIPPED: {e}");
            None
        }
    }
}

/// The f32 context and, where the adapter offers `SHADER_F64`, the f64 one (required under
/// `DEWSPH_REQUIRE_GPU=1`: lavapipe offers it, and the f64 rows are the tight ones).
pub fn contexts() -> Vec<Arc<GpuContext>> {
    let Some(f32_ctx) = context() else {
        return Vec::new();
    };
    let mut out = vec![f32_ctx];
    match GpuContext::with_precision(Precision::F64) {
        Ok(c) => out.push(Arc::new(c)),
        Err(e) if required() => panic!("DEWSPH_REQUIRE_GPU=1 but no f64 adapter: {e}"),
        Err(e) => eprintln!("f64 GPU comparison SKIPPED: {e}"),
    }
    out
}

pub struct Cloud {
    pub pos: Vec<Vector<3>>,
    pub kind: Vec<Kind>,
    pub mass: Vec<f64>,
    pub density: Vec<f64>,
    pub temperature: Vec<f64>,
    pub heat_capacity: Vec<f64>,
    pub conductivity: Vec<f64>,
    pub domain: Domain<3>,
    pub kernel: Kernel<3>,
    pub nbrs: NeighborList,
    pub name: &'static str,
}

/// A jittered lattice of air (8 cm cube, 4 mm spacing) over a 3-layer solid floor at 5 °C.
pub fn lattice_with_wall() -> Cloud {
    let dx = 0.004;
    let mut rng = SplitMix(11);
    let (mut pos, mut kind, mut mass, mut density, mut temperature, mut cp, mut k) =
        (vec![], vec![], vec![], vec![], vec![], vec![], vec![]);
    for iz in 0..23 {
        for iy in 0..20 {
            for ix in 0..20 {
                let solid = iz < 3;
                let mut x = Vector::<3>::new(
                    (ix as f64 + 0.5) * dx,
                    (iy as f64 + 0.5) * dx,
                    (iz as f64 - 2.5) * dx,
                );
                if !solid {
                    for d in 0..3 {
                        x[d] += 0.2 * dx * rng.symmetric();
                    }
                }
                pos.push(x);
                kind.push(if solid { Kind::Solid } else { Kind::Air });
                let rho = if solid { 2500.0 } else { 1.2 };
                mass.push(rho * dx * dx * dx);
                density.push(rho);
                temperature.push(if solid {
                    5.0
                } else {
                    25.0 + 3.0 * (x[0] * 40.0).sin()
                });
                cp.push(if solid { 840.0 } else { 1005.0 });
                k.push(if solid { 1.0 } else { 2.62 });
            }
        }
    }
    let domain = Domain::new(
        Vector::<3>::new(0.0, 0.0, -0.012),
        Vector::<3>::new(0.08, 0.08, 0.08),
        [true, true, false],
    );
    finish(
        pos,
        kind,
        mass,
        density,
        temperature,
        cp,
        k,
        domain,
        1.3 * dx,
        "lattice_with_wall",
    )
}

/// Uniformly random air in a periodic 5 cm box.
pub fn random_cloud() -> Cloud {
    let mut rng = SplitMix(3);
    let n = 6000;
    let l = 0.05;
    let pos: Vec<Vector<3>> = (0..n)
        .map(|_| Vector::<3>::new(rng.uniform() * l, rng.uniform() * l, rng.uniform() * l))
        .collect();
    let dx = l / (n as f64).cbrt();
    let temperature = pos
        .iter()
        .map(|x| 20.0 + 10.0 * (x[1] * 100.0).cos())
        .collect();
    let domain = Domain::periodic(Vector::<3>::zeros(), Vector::<3>::repeat(l));
    finish(
        pos,
        vec![Kind::Air; n],
        vec![1.2 * dx * dx * dx; n],
        vec![1.2; n],
        temperature,
        vec![1005.0; n],
        vec![0.0262; n],
        domain,
        1.2 * dx,
        "random_cloud",
    )
}

#[allow(clippy::too_many_arguments)]
pub fn finish(
    pos: Vec<Vector<3>>,
    kind: Vec<Kind>,
    mass: Vec<f64>,
    density: Vec<f64>,
    temperature: Vec<f64>,
    heat_capacity: Vec<f64>,
    conductivity: Vec<f64>,
    domain: Domain<3>,
    h: f64,
    name: &'static str,
) -> Cloud {
    let kernel = Kernel::<3>::new(KernelKind::CubicSpline, h);
    let mut grid = UniformGrid::new(domain, kernel.support_radius());
    grid.bin(&pos);
    let nbrs = grid.neighbors(&pos);
    let mut c = Cloud {
        pos,
        kind,
        mass,
        density,
        temperature,
        heat_capacity,
        conductivity,
        domain,
        kernel,
        nbrs,
        name,
    };
    // Realistic densities: one CPU density pass first.
    let velocity = vec![Vector::<3>::zeros(); c.pos.len()];
    c.density = cpu_flow(&c, &velocity).1;
    c
}

/// The CPU's flow state of a cloud moving at `velocity`: the walls' state, the summation density
/// and the equation of state's pressure (the reference the device's density pass is held to).
pub fn cpu_flow(c: &Cloud, velocity: &[Vector<3>]) -> (fluid::WallState<3>, Vec<f64>, Vec<f64>) {
    let cfg = config(c);
    let mut wall = fluid::WallState::default();
    fluid::wall_state(
        &nb(c),
        &c.kind,
        &(0..c.pos.len() as u32).collect::<Vec<_>>(),
        &cfg.face_planes,
        &cfg.wall_deficit,
        &c.mass,
        &c.temperature,
        velocity,
        &cfg.momentum,
        &cfg.eos,
        &mut wall,
    );
    let mut density = c.density.clone();
    fluid::summation_density(
        &nb(c),
        &c.kind,
        &c.mass,
        &wall.rest_density,
        cfg.momentum.lattice_volume,
        &c.density,
        &mut density,
    );
    let mut pressure = vec![0.0; c.pos.len()];
    fluid::equation_of_state(
        &c.kind,
        &density,
        &c.temperature,
        &cfg.eos,
        &cfg.momentum,
        &mut pressure,
    );
    (wall, density, pressure)
}

#[derive(Serialize)]
pub struct Agreement {
    pub pass: String,
    pub precision: String,
    pub case: String,
    pub particles: usize,
    pub max_abs_error: f64,
    pub max_error_over_tolerance: f64,
    pub median_error_over_tolerance: f64,
    pub adapter: String,
}

/// An agreement row from `(|error|, error / tolerance)` per particle.
pub fn row(
    pass: &str,
    precision: Precision,
    case: &str,
    mut errors: Vec<(f64, f64)>,
    adapter: &str,
) -> Agreement {
    errors.sort_by(|a, b| a.1.total_cmp(&b.1));
    Agreement {
        pass: pass.into(),
        precision: format!("{precision:?}").to_lowercase(),
        case: case.into(),
        particles: errors.len(),
        max_abs_error: errors.iter().map(|e| e.0).fold(0.0, f64::max),
        max_error_over_tolerance: errors.last().map_or(0.0, |e| e.1),
        median_error_over_tolerance: errors.get(errors.len() / 2).map_or(0.0, |e| e.1),
        adapter: adapter.into(),
    }
}

/// Checks `gpu` against `cpu` with bounds `b` for the context's precision; returns the agreement row.
pub fn compare(
    pass: &str,
    c: &Cloud,
    cpu: &[f64],
    gpu: &[f64],
    bound: &[f64],
    ctx: &GpuContext,
) -> Agreement {
    let u = ctx.precision.unit_roundoff();
    let adapter = ctx.adapter_name.as_str();
    let l_over_h =
        (0..3).map(|k| c.domain.extent()[k]).fold(0.0, f64::max) / c.kernel.smoothing_length();
    let mut ratios = Vec::with_capacity(cpu.len());
    let mut max_abs: f64 = 0.0;
    for i in 0..cpu.len() {
        let n_i = c.nbrs.of(i).len() as f64;
        let tol = 8.0 * u * (n_i + 4.0 * l_over_h) * bound[i] + 1e-30;
        let err = (gpu[i] - cpu[i]).abs();
        max_abs = max_abs.max(err);
        assert!(
            err <= tol,
            "{pass} {}: particle {i}: GPU {} vs CPU {} (error {err:e} above tolerance {tol:e})",
            c.name,
            gpu[i],
            cpu[i]
        );
        ratios.push(err / tol);
    }
    ratios.sort_by(f64::total_cmp);
    Agreement {
        pass: pass.into(),
        precision: format!("{:?}", ctx.precision).to_lowercase(),
        case: c.name.into(),
        particles: cpu.len(),
        max_abs_error: max_abs,
        max_error_over_tolerance: *ratios.last().unwrap(),
        median_error_over_tolerance: ratios[ratios.len() / 2],
        adapter: adapter.into(),
    }
}

pub fn nb(c: &Cloud) -> Neighborhood<'_, 3> {
    Neighborhood {
        position: &c.pos,
        neighbors: &c.nbrs,
        kernel: &c.kernel,
        domain: &c.domain,
    }
}

/// Eq. 1–2 constants of the per-pass comparisons.
pub const CONVECTION: ConvectionModel = ConvectionModel {
    rest_density: 1.2,
    density_coefficient: 0.005,
    buoyancy_coefficient: 5.0,
    max_temperature: 100.0,
};
pub const EOS: TaitEos = TaitEos {
    sound_speed: 2.0,
    exponent: 7.0,
    clamp_negative: true,
    background: 0.5,
};

/// The back ends' configuration for a cloud: flow at c = 2 m/s, γ = 7, ν = 1e-4 m²/s, α = 0.1,
/// gravity, [`CONVECTION`]; Eq. 10 heat; nothing held fixed, no ambient, no humidity.
pub fn config(c: &Cloud) -> CpuConfig<3> {
    CpuConfig {
        domain: c.domain,
        kernel: c.kernel,
        eos: EOS,
        incompressible: None,
        momentum: MomentumParams {
            gravity: Vector::<3>::new(0.0, 0.0, -9.81),
            up: Vector::<3>::new(0.0, 0.0, 1.0),
            viscosity: 1e-4,
            artificial_viscosity: 0.1,
            sound_speed: EOS.sound_speed,
            smoothing_length: c.kernel.smoothing_length(),
            convection: CONVECTION,
            body_force: dewsph::physics::fluid::BodyForce::FullGravity,
            // The lattice volume only scales the walls' fluid mass; both back ends read the same.
            lattice_volume: (c.kernel.smoothing_length() / 1.3).powi(3),
            no_slip: true,
        },
        heat: HeatScheme::Eq10,
        moving: true,
        shifting: 0.0,
        fixed_temperature: vec![false; c.pos.len()],
        faces: dewsph::particles::PerSolid::default(),
        // Solids below z = 0 (the floors) have their face there (the cloud's ids are its indices).
        face_planes: dewsph::particles::PerSolid::new(
            0,
            (0..c.pos.len())
                .map(|i| {
                    (c.kind[i] == Kind::Solid && c.pos[i][2] < 0.0).then_some(
                        dewsph::physics::heat::face::FacePlane {
                            axis: 2,
                            coordinate: 0.0,
                            outward: 1.0,
                        },
                    )
                })
                .collect(),
        ),
        // Whatever the cloud's solids lack of a lattice's kernel sum: both back ends read it.
        wall_deficit: fluid::wall_deficit(
            &nb(c),
            &c.kind,
            &(0..c.pos.len() as u32).collect::<Vec<_>>(),
            (c.kernel.smoothing_length() / 1.3).powi(3),
        ),
        ambient: None,
        humidity: None,
        diffusion_substeps: 1,
        condensation: false,
        diffusion_limited: false,
        fuse_transport: true,
        keep_coefficients: true,
        fuse_forces: false,
    }
}

/// The cloud as particles, ids in index order.
pub fn particles(c: &Cloud) -> Particles<3> {
    let mut p = Particles::default();
    for i in 0..c.pos.len() {
        p.push(
            c.kind[i],
            c.pos[i],
            Vector::zeros(),
            c.mass[i],
            c.density[i],
            c.temperature[i],
            0.0,
            c.heat_capacity[i],
            c.conductivity[i],
        );
    }
    p
}

/// The GPU back end on `ctx` holding `p`, its own neighbour search done: ready for one pass.
pub fn on_device(ctx: &Arc<GpuContext>, cfg: CpuConfig<3>, p: Particles<3>) -> GpuBackend<3> {
    let mut gpu = GpuBackend::with_context(ctx.clone(), cfg, p).unwrap();
    gpu.neighbors(false);
    gpu
}

/// The harness of the per-pass comparisons: `check` compares one pass on one cloud in one
/// precision and returns its agreement rows; every row is printed (`unit` is the pass's) and all
/// are written to `file`.
pub fn each_pass(
    clouds: &[fn() -> Cloud],
    unit: &str,
    file: &str,
    mut check: impl FnMut(&Arc<GpuContext>, &Cloud) -> Vec<Agreement>,
) {
    let _one_at_a_time = GPU.lock().unwrap_or_else(|p| p.into_inner());
    let mut rows = Vec::new();
    for ctx in contexts() {
        for make in clouds {
            rows.extend(check(&ctx, &make()));
        }
    }
    for r in &rows {
        eprintln!(
            "{} {} {}: max error {:.3e} {unit}, {:.3} of the tolerance (median {:.3})",
            r.pass,
            r.precision,
            r.case,
            r.max_abs_error,
            r.max_error_over_tolerance,
            r.median_error_over_tolerance
        );
    }
    write(&rows, file);
}

/// Writes the agreement rows under `target/` (never the source tree) and holds the committed
/// `reports/gpu/<file>` to them where it was measured on the same adapter (`DEWSPH_REFRESH_REPORTS=1`
/// replaces it: `.ci/refresh-reports`). On another adapter the rounding differs, so the committed
/// rows only document the adapter they name.
pub fn write<R: Serialize>(rows: &[R], file: &str) {
    if rows.is_empty() {
        return;
    }
    let fresh = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("reports/gpu")
        .join(file);
    let bytes =
        dewsph::report::committed::write_fresh(rows, &fresh).unwrap_or_else(|e| panic!("{e}"));
    let committed = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("reports/gpu")
        .join(file);
    let adapters = |bytes: &[u8]| -> Vec<String> {
        let mut r = csv::Reader::from_reader(bytes);
        let Some(c) = r.headers().unwrap().iter().position(|h| h == "adapter") else {
            return Vec::new();
        };
        r.records().map(|rec| rec.unwrap()[c].to_string()).collect()
    };
    let old = std::fs::read(&committed).unwrap_or_default();
    if !dewsph::report::committed::refreshing()
        && adapters(&old).first() != adapters(&bytes).first()
    {
        eprintln!(
            "{}: measured on another adapter; not compared",
            committed.display()
        );
        return;
    }
    if let Err(e) = dewsph::report::committed::check_or_refresh(&committed, &bytes) {
        panic!("{e}");
    }
}

pub const BOTH: [fn() -> Cloud; 2] = [lattice_with_wall, random_cloud];

/// A periodic box only 2.2 supports wide (two cells per axis, where the steps -1 and +1 reach the
/// same cell), with a few particles pushed outside on the one open axis (clamped into the border
/// cells).
pub fn two_cell_box() -> Cloud {
    let mut rng = SplitMix(17);
    let h = 0.004;
    let l = 2.2 * 2.0 * h;
    let n = 400;
    let mut pos: Vec<Vector<3>> = (0..n)
        .map(|_| Vector::<3>::new(rng.uniform() * l, rng.uniform() * l, rng.uniform() * l))
        .collect();
    for x in pos.iter_mut().take(5) {
        x[2] = -0.3 * h;
    }
    let domain = Domain::new(
        Vector::<3>::zeros(),
        Vector::<3>::repeat(l),
        [true, true, false],
    );
    let dx = l / (n as f64).cbrt();
    finish(
        pos,
        vec![Kind::Air; n],
        vec![1.2 * dx * dx * dx; n],
        vec![1.2; n],
        vec![20.0; n],
        vec![1005.0; n],
        vec![0.0262; n],
        domain,
        h,
        "two_cell_box",
    )
}

#[derive(Serialize)]
pub struct NeighborAgreement {
    pub precision: String,
    pub case: String,
    pub particles: usize,
    pub cpu_pairs: usize,
    pub gpu_pairs: usize,
    /// Particles binned in a different cell: only where a coordinate lies on a cell face to within
    /// the precision's rounding.
    pub cells_differing_on_faces: usize,
    /// Pairs in one list only: only where `|r - 2h|` is within the rounding of `r`.
    pub pairs_differing_at_support: usize,
    /// Particles whose list is not in the CPU's order (expected only where the sets differ, or on a
    /// periodic axis of two cells, whose one cell the CPU visits as two images).
    pub lists_in_other_order: usize,
    pub adapter: String,
}

/// `(Σ m c T, Σ_air m c T)`, J: the thermal energy of every particle and of the air alone.
pub fn thermal<const D: usize>(p: &Particles<D>) -> (f64, f64) {
    let (mut all, mut air) = (0.0, 0.0);
    for i in 0..p.len() {
        let e = p.mass[i] * p.heat_capacity[i] * p.temperature[i];
        all += e;
        if p.kind[i] == Kind::Air {
            air += e;
        }
    }
    (all, air)
}

/// The heat a run exchanged, on the device against the CPU, for everything and for the air alone
/// (`E - E₀` from the same start `e0`: the total is dominated by the walls' stored heat, which
/// would hide a device that conducted nothing). The bounds, relative to the CPU's exchange: f64
/// `1e-9` both; f32 `1 %` for the air and `f32_total` for everything (what the rounding of slow
/// heat flow into massive walls loses, stated by each caller). Returns the two relative errors.
pub fn exchange_agrees(
    label: &str,
    precision: Precision,
    e0: (f64, f64),
    cpu: (f64, f64),
    gpu: (f64, f64),
    f32_total: f64,
) -> (f64, f64) {
    let (dc, dg) = ((cpu.0 - e0.0, cpu.1 - e0.1), (gpu.0 - e0.0, gpu.1 - e0.1));
    let rel = |c: f64, g: f64| (g - c).abs() / c.abs().max(1e-300);
    let (total, air) = (rel(dc.0, dg.0), rel(dc.1, dg.1));
    eprintln!(
        "{label} {precision:?}: heat exchanged {:.4e} J (CPU {:.4e}), air {:.4e} J (CPU {:.4e}): relative errors {total:.2e}, air {air:.2e}",
        dg.0, dc.0, dg.1, dc.1
    );
    let (bound_total, bound_air) = match precision {
        Precision::F64 => (1e-9, 1e-9),
        Precision::F32 => (f32_total, 1e-2),
    };
    assert!(
        total <= bound_total && air <= bound_air,
        "{label} {precision:?}: exchanged heat off by {total:e} (bound {bound_total:e}), air by {air:e} (bound {bound_air:e})"
    );
    (total, air)
}
