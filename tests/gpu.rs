//! The wgpu back end against the CPU reference, pass by pass, on identical inputs (a jittered 3D
//! lattice of air with a solid wall, and a random periodic cloud), within the tolerance stated in
//! `backend::gpu`: `|g - c| ≤ 8 u (n_i + 4 L/h) B_i`, `u` the unit roundoff.
//!
//! Every pass runs through the one GPU back end, `GpuBackend`, built on a chosen state and stepped
//! one pass at a time; its read-backs give the pass's output. Without any adapter these tests say
//! that they were skipped and why; with `DEWSPH_REQUIRE_GPU=1` (set by `.ci/run`, which installs
//! Mesa's lavapipe) a missing adapter, or a missing f64 one, fails them. They run one at a time (a
//! lock), as GPU tests should. Raw results: `target/reports/gpu/agreement_*.csv`, gathered by
//! `dewsph report` into `reports/gpu/agreement.csv`.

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
use dewsph::physics::heat::{self, HeatScheme, ThermalFields, pair_coefficient};
use dewsph::rng::SplitMix;
use serde::Serialize;

static GPU: Mutex<()> = Mutex::new(());

fn required() -> bool {
    std::env::var("DEWSPH_REQUIRE_GPU").is_ok_and(|v| v == "1")
}

fn context() -> Option<Arc<GpuContext>> {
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
fn contexts() -> Vec<Arc<GpuContext>> {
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

struct Cloud {
    pos: Vec<Vector<3>>,
    kind: Vec<Kind>,
    mass: Vec<f64>,
    density: Vec<f64>,
    temperature: Vec<f64>,
    heat_capacity: Vec<f64>,
    conductivity: Vec<f64>,
    domain: Domain<3>,
    kernel: Kernel<3>,
    nbrs: NeighborList,
    name: &'static str,
}

/// A jittered lattice of air (8 cm cube, 4 mm spacing) over a 3-layer solid floor at 5 °C.
fn lattice_with_wall() -> Cloud {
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
fn random_cloud() -> Cloud {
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
fn finish(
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
    let mut out = c.density.clone();
    fluid::summation_density(&nb(&c), &c.kind, &c.mass, 1.2, &c.density, &mut out);
    c.density = out;
    c
}

#[derive(Serialize)]
struct Agreement {
    pass: String,
    precision: String,
    case: String,
    particles: usize,
    max_abs_error: f64,
    max_error_over_tolerance: f64,
    median_error_over_tolerance: f64,
    adapter: String,
}

/// An agreement row from `(|error|, error / tolerance)` per particle.
fn row(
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
fn compare(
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

fn nb(c: &Cloud) -> Neighborhood<'_, 3> {
    Neighborhood {
        position: &c.pos,
        neighbors: &c.nbrs,
        kernel: &c.kernel,
        domain: &c.domain,
    }
}

/// Eq. 1–2 constants of the per-pass comparisons.
const CONVECTION: ConvectionModel = ConvectionModel {
    rest_density: 1.2,
    density_coefficient: 0.005,
    buoyancy_coefficient: 5.0,
    max_temperature: 100.0,
};
const EOS: TaitEos = TaitEos {
    sound_speed: 2.0,
    exponent: 7.0,
};

/// The back ends' configuration for a cloud: flow at c = 2 m/s, γ = 7, ν = 1e-4 m²/s, α = 0.1,
/// gravity, [`CONVECTION`]; Eq. 10 heat; nothing held fixed, no ambient, no humidity.
fn config(c: &Cloud) -> CpuConfig<3> {
    CpuConfig {
        domain: c.domain,
        kernel: c.kernel.clone(),
        eos: EOS,
        momentum: MomentumParams {
            gravity: Vector::<3>::new(0.0, 0.0, -9.81),
            up: Vector::<3>::new(0.0, 0.0, 1.0),
            viscosity: 1e-4,
            artificial_viscosity: 0.1,
            sound_speed: EOS.sound_speed,
            smoothing_length: c.kernel.smoothing_length(),
            convection: CONVECTION,
        },
        heat: HeatScheme::Eq10,
        moving: true,
        fixed_temperature: vec![false; c.pos.len()],
        ambient: None,
        humidity: None,
        condensation: false,
    }
}

/// The cloud as particles, ids in index order.
fn particles(c: &Cloud) -> Particles<3> {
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
fn on_device(ctx: &Arc<GpuContext>, cfg: CpuConfig<3>, p: Particles<3>) -> GpuBackend<3> {
    let mut gpu = GpuBackend::with_context(ctx.clone(), cfg, p).unwrap();
    gpu.neighbors(false);
    gpu
}

/// The harness of the per-pass comparisons: `check` compares one pass on one cloud in one
/// precision and returns its agreement rows; every row is printed (`unit` is the pass's) and all
/// are written to `file`.
fn each_pass(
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

/// Where the agreement rows go: under `target/`, never the source tree (`dewsph report --refresh`
/// copies them into `reports/gpu/`).
fn report_dir() -> std::path::PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("reports/gpu");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write<R: Serialize>(rows: &[R], file: &str) {
    if rows.is_empty() {
        return;
    }
    let mut w = csv::Writer::from_path(report_dir().join(file)).unwrap();
    for r in rows {
        w.serialize(r).unwrap();
    }
}

const BOTH: [fn() -> Cloud; 2] = [lattice_with_wall, random_cloud];

/// The tolerance has teeth: a GPU density computed with a smoothing length 0.1 % off lies outside it.
#[test]
fn a_slightly_wrong_gpu_pass_falls_outside_the_tolerance() {
    let _one_at_a_time = GPU.lock().unwrap_or_else(|p| p.into_inner());
    let Some(ctx) = context() else { return };
    let c = random_cloud();
    let mut cpu = c.density.clone();
    fluid::summation_density(&nb(&c), &c.kind, &c.mass, 1.2, &c.density, &mut cpu);
    let mut cfg = config(&c);
    cfg.kernel = Kernel::<3>::new(KernelKind::CubicSpline, c.kernel.smoothing_length() * 1.001);
    let mut gpu = on_device(&ctx, cfg, particles(&c));
    gpu.density();
    let gpu = gpu.particles().density.clone();
    let u = ctx.precision.unit_roundoff();
    let l_over_h = 0.05 / c.kernel.smoothing_length();
    let worst = (0..cpu.len())
        .map(|i| {
            (gpu[i] - cpu[i]).abs()
                / (8.0 * u * (c.nbrs.of(i).len() as f64 + 4.0 * l_over_h) * cpu[i])
        })
        .fold(0.0, f64::max);
    eprintln!("0.1 % wrong h: worst error {worst:.1} times the tolerance");
    assert!(
        worst > 1.0,
        "a 0.1 % error in h went unnoticed ({worst} of the tolerance)"
    );
}

/// A periodic box only 2.2 supports wide (two cells per axis, where the steps -1 and +1 reach the
/// same cell), with a few particles pushed outside on the one open axis (clamped into the border
/// cells).
fn two_cell_box() -> Cloud {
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
struct NeighborAgreement {
    precision: String,
    case: String,
    particles: usize,
    cpu_pairs: usize,
    gpu_pairs: usize,
    /// Particles binned in a different cell: only where a coordinate lies on a cell face to within
    /// the precision's rounding.
    cells_differing_on_faces: usize,
    /// Pairs in one list only: only where `|r - 2h|` is within the rounding of `r`.
    pairs_differing_at_support: usize,
    /// Particles whose list is not in the CPU's order (expected only where the sets differ, or on a
    /// periodic axis of two cells, whose one cell the CPU visits as two images).
    lists_in_other_order: usize,
    adapter: String,
}

/// The device's neighbour search against the CPU grid: the same cells, each cell's run in
/// particle order (a stable sort), and the same neighbour sets, except where rounding decides: a
/// coordinate on a cell face, or a pair at the support's edge, within `64 u` of it.
#[test]
fn neighbors_should_match_reference() {
    let _one_at_a_time = GPU.lock().unwrap_or_else(|p| p.into_inner());
    let mut rows = Vec::new();
    for ctx in contexts() {
        let u = ctx.precision.unit_roundoff();
        for c in [lattice_with_wall(), random_cloud(), two_cell_box()] {
            let mut grid = UniformGrid::new(c.domain, c.kernel.support_radius());
            grid.bin(&c.pos);
            let device = on_device(&ctx, config(&c), particles(&c));
            let (sorted, cell_start) = device.cell_order();
            assert_eq!(sorted.len(), c.pos.len());
            // Every cell's run is in particle order, and holds the particles the CPU puts there.
            let (cells, width) = (grid.cells(), grid.cell_width());
            let mut on_faces = 0;
            for cell in 0..cell_start.len() - 1 {
                let run = &sorted[cell_start[cell] as usize..cell_start[cell + 1] as usize];
                assert!(
                    run.windows(2).all(|w| w[0] < w[1]),
                    "{}: cell {cell} not in particle order",
                    c.name
                );
                for &i in run {
                    let x = c.pos[i as usize];
                    let mut cpu_cell = 0;
                    let mut near_face = false;
                    for k in (0..3).rev() {
                        let t = (x[k] - c.domain.min[k]) / width[k];
                        near_face |= (t - t.round()).abs() < 64.0 * u * (1.0 + t.abs());
                        let n = cells[k] as f64;
                        let ck = if c.domain.periodic[k] {
                            t.floor().rem_euclid(n).min(n - 1.0)
                        } else {
                            t.floor().clamp(0.0, n - 1.0)
                        };
                        cpu_cell = cpu_cell * cells[k] + ck as usize;
                    }
                    if cpu_cell != cell {
                        assert!(
                            near_face,
                            "{}: particle {i} in cell {cell}, the CPU's is {cpu_cell}",
                            c.name
                        );
                        on_faces += 1;
                    }
                }
            }
            let gpu = device.neighbor_list();
            let s = c.kernel.support_radius();
            let (mut at_support, mut other_order) = (0, 0);
            for i in 0..c.pos.len() {
                let (a, b) = (c.nbrs.of(i), gpu.of(i));
                if a != b {
                    other_order += 1;
                }
                let (mut a, mut b) = (a.to_vec(), b.to_vec());
                a.sort_unstable();
                b.sort_unstable();
                for j in a
                    .iter()
                    .filter(|j| b.binary_search(j).is_err())
                    .chain(b.iter().filter(|j| a.binary_search(j).is_err()))
                {
                    let mut d = c.pos[i] - c.pos[*j as usize];
                    for k in 0..3 {
                        if c.domain.periodic[k] {
                            let l = c.domain.extent()[k];
                            d[k] -= l * (d[k] / l).round();
                        }
                    }
                    let r = d.norm();
                    assert!(
                        (r - s).abs() < 64.0 * u * (s + c.domain.extent().max()),
                        "{}: pair ({i}, {j}) at r = {r} (support {s}) listed by one back end only",
                        c.name
                    );
                    at_support += 1;
                }
            }
            if ctx.precision == Precision::F64 && c.name != "two_cell_box" {
                assert_eq!(
                    other_order, 0,
                    "{}: f64 lists must be in the CPU's order",
                    c.name
                );
            }
            rows.push(NeighborAgreement {
                precision: format!("{:?}", ctx.precision).to_lowercase(),
                case: c.name.into(),
                particles: c.pos.len(),
                cpu_pairs: c.nbrs.pairs(),
                gpu_pairs: gpu.pairs(),
                cells_differing_on_faces: on_faces,
                pairs_differing_at_support: at_support,
                lists_in_other_order: other_order,
                adapter: ctx.adapter_name.clone(),
            });
        }
    }
    for r in &rows {
        eprintln!(
            "neighbours {} {}: {} pairs (CPU {}), {} on faces, {} at the support, {} lists in another order",
            r.precision,
            r.case,
            r.gpu_pairs,
            r.cpu_pairs,
            r.cells_differing_on_faces,
            r.pairs_differing_at_support,
            r.lists_in_other_order
        );
    }
    write(&rows, "agreement_neighbors.csv");
}

#[test]
fn density_should_match_reference() {
    each_pass(&BOTH, "kg/m³", "agreement_density.csv", |ctx, c| {
        let mut cpu = c.density.clone();
        fluid::summation_density(&nb(c), &c.kind, &c.mass, 1.2, &c.density, &mut cpu);
        let mut gpu = on_device(ctx, config(c), particles(c));
        gpu.density();
        let gpu = gpu.particles().density.clone();
        // All density terms are positive: the sum of their magnitudes is the density itself.
        vec![compare("density", c, &cpu, &gpu, &cpu, ctx)]
    });
}

#[test]
fn forces_should_match_reference() {
    use dewsph::physics::brookshaw::pair_weight;
    each_pass(&BOTH, "m/s²", "agreement_forces.csv", |ctx, c| {
        let n = c.pos.len();
        let mut rng = SplitMix(21);
        let velocity: Vec<Vector<3>> = (0..n)
            .map(|i| {
                if c.kind[i] == Kind::Air {
                    Vector::<3>::new(rng.symmetric(), rng.symmetric(), rng.symmetric()) * 0.2
                } else {
                    Vector::zeros()
                }
            })
            .collect();
        let mut pressure = vec![0.0; n];
        fluid::equation_of_state(
            &c.kind,
            &c.density,
            &c.temperature,
            &EOS,
            &CONVECTION,
            &mut pressure,
        );
        let cfg = config(c);
        let mut cpu = vec![Vector::<3>::zeros(); n];
        fluid::momentum(
            &nb(c),
            &c.kind,
            &c.mass,
            &c.density,
            &pressure,
            &velocity,
            &c.temperature,
            &cfg.momentum,
            &mut cpu,
        );
        // Σ of the magnitudes of every term of a_i.
        let h = c.kernel.smoothing_length();
        let eta2 = 0.01 * h * h;
        let av = 0.1 * 2.0 * h;
        let bound: Vec<f64> = (0..n)
            .map(|i| {
                if c.kind[i] != Kind::Air {
                    return 0.0;
                }
                let pi = pressure[i] / (c.density[i] * c.density[i]);
                let mut b = 9.81 + 5.0 / (100.0 - c.temperature[i]);
                nb(c).for_each(i, |j, rij, r| {
                    let g = c.kernel.gradient(&rij, r).norm();
                    if c.kind[j] == Kind::Air {
                        let pj = pressure[j] / (c.density[j] * c.density[j]);
                        b += c.mass[j] * (pi + pj) * g;
                        let coef = c.mass[j] * 1e-4 * (c.density[i] + c.density[j])
                            / (c.density[i] * c.density[j]);
                        b += (coef * pair_weight(&c.kernel, r)).abs()
                            * (velocity[i].norm() + velocity[j].norm());
                        let vr = (velocity[i] - velocity[j]).dot(&rij).abs();
                        b += c.mass[j] * av * vr
                            / (0.5 * (c.density[i] + c.density[j]) * (r * r + eta2))
                            * g;
                    } else {
                        b += 2.0 * 1.2 * c.mass[j] / c.density[j] * pi * g;
                    }
                });
                b
            })
            .collect();
        let mut p = particles(c);
        p.velocity = velocity;
        p.pressure = pressure;
        let mut gpu = on_device(ctx, cfg, p);
        gpu.forces();
        let gpu = gpu.accelerations();
        (0..3)
            .map(|k| {
                let cpu_k: Vec<f64> = cpu.iter().map(|a| a[k]).collect();
                let gpu_k: Vec<f64> = gpu.iter().map(|a| a[k]).collect();
                let pass = format!("forces_{}", ["x", "y", "z"][k]);
                compare(&pass, c, &cpu_k, &gpu_k, &bound, ctx)
            })
            .collect()
    });
}

#[test]
fn humidity_should_match_reference() {
    use dewsph::physics::humidity::{self, HumidityScheme};
    each_pass(&BOTH, "kg/s", "agreement_humidity.csv", |ctx, c| {
        let n = c.pos.len();
        let vapour: Vec<f64> = (0..n)
            .map(|i| {
                if c.kind[i] == Kind::Air {
                    c.mass[i] * (0.01 + 0.004 * (c.pos[i][0] * 90.0).sin())
                } else {
                    0.0
                }
            })
            .collect();
        let d = 2.5e-3;
        let mut rows = Vec::new();
        for scheme in [
            HumidityScheme::Brookshaw,
            HumidityScheme::Eq12(KernelKind::CubicSpline),
        ] {
            let mut cpu = vec![0.0; n];
            humidity::vapour_rate(
                scheme,
                &nb(c),
                &c.kind,
                &c.mass,
                &c.density,
                &vapour,
                d,
                &mut cpu,
            );
            let lap = humidity::laplacian_kernel(scheme, &c.kernel);
            let bound: Vec<f64> = (0..n)
                .map(|i| {
                    let mut b = 0.0;
                    if c.kind[i] == Kind::Air {
                        nb(c).for_each(i, |j, _, r| {
                            if c.kind[j] == Kind::Air {
                                let coef = humidity::pair_coefficient(
                                    scheme,
                                    &c.kernel,
                                    &lap,
                                    d,
                                    c.mass[j] / c.density[j],
                                    r,
                                ) * 2.0
                                    * c.density[j]
                                    / (c.density[i] + c.density[j]);
                                b += c.mass[i]
                                    * coef.abs()
                                    * (vapour[i] / c.mass[i] + vapour[j] / c.mass[j]);
                            }
                        });
                    }
                    b
                })
                .collect();
            let mut cfg = config(c);
            cfg.humidity = Some((scheme, d));
            let mut p = particles(c);
            p.vapour = vapour.clone();
            let mut gpu = on_device(ctx, cfg, p);
            gpu.humidity();
            let gpu = gpu.vapour_rates();
            let pass = format!("humidity_{}", scheme.name());
            rows.push(compare(&pass, c, &cpu, &gpu, &bound, ctx));
        }
        rows
    });
}

/// The bound of a heat pass's error: `Σ_j |c_ij| (|T_i| + |T_j|)`.
fn heat_bound(c: &Cloud, scheme: HeatScheme, fields: &ThermalFields) -> Vec<f64> {
    (0..c.pos.len())
        .map(|i| {
            let mut b = 0.0;
            nb(c).for_each(i, |j, _, r| {
                b += pair_coefficient(scheme, &nb(c), fields, i, j, r).abs()
                    * (c.temperature[i].abs() + c.temperature[j].abs());
            });
            b
        })
        .collect()
}

fn thermal_fields(c: &Cloud) -> ThermalFields<'_> {
    ThermalFields {
        kind: &c.kind,
        mass: &c.mass,
        density: &c.density,
        heat_capacity: &c.heat_capacity,
        conductivity: &c.conductivity,
        temperature: &c.temperature,
    }
}

#[test]
fn heat_should_match_reference() {
    each_pass(&BOTH, "K/s", "agreement_heat.csv", |ctx, c| {
        let fields = thermal_fields(c);
        [HeatScheme::Eq10, HeatScheme::ClearyMonaghan]
            .into_iter()
            .map(|scheme| {
                let mut cpu = vec![0.0; c.pos.len()];
                heat::conduction_rate(scheme, &nb(c), &fields, |_| true, None, &mut cpu);
                let bound = heat_bound(c, scheme, &fields);
                let mut cfg = config(c);
                cfg.heat = scheme;
                let mut gpu = on_device(ctx, cfg, particles(c));
                gpu.heat(0.0);
                let gpu = gpu.heat_rates();
                compare(
                    &format!("heat_{}", scheme.name()),
                    c,
                    &cpu,
                    &gpu,
                    &bound,
                    ctx,
                )
            })
            .collect()
    });
}

/// Eq. 11 on the device: the lattice over its wall, simulated only below z = 5 cm, with the ideal
/// lattice above standing in for the rest at a time-varying `T_env`; the ambient term is added to
/// the heat pass's output and compared like it, its terms `c̄ g (|T_env| + |T_i|)` in the bound.
#[test]
fn ambient_should_match_reference() {
    use dewsph::physics::heat::ambient::{AmbientLayer, AmbientModel, AmbientTerm};
    each_pass(
        &[lattice_with_wall],
        "K/s",
        "agreement_ambient.csv",
        |ctx, c| {
            let dx = 0.004;
            let (lo, hi) = (
                Vector::<3>::new(0.0, 0.0, -0.012),
                Vector::<3>::new(0.08, 0.08, 0.05),
            );
            let s = c.kernel.support_radius();
            let mut points = Vec::new();
            for iz in 0..4 {
                for iy in 0..20 {
                    for ix in 0..20 {
                        let z = 0.05 + (iz as f64 + 0.5) * dx;
                        if z < 0.05 + s {
                            points.push(Vector::<3>::new(
                                (ix as f64 + 0.5) * dx,
                                (iy as f64 + 0.5) * dx,
                                z,
                            ));
                        }
                    }
                }
            }
            let layer = AmbientLayer::new(lo, hi, points, dx * dx * dx, s);
            let model = AmbientModel {
                temperature: 30.0,
                amplitude: 2.0,
                period_s: 10.0,
                conductivity: 0.0262,
            };
            let time_s = 1.3;
            let fields = thermal_fields(c);
            let scheme = HeatScheme::ClearyMonaghan;
            let term = AmbientTerm {
                model: &model,
                layer: &layer,
                time_s,
            };
            let mut cpu = vec![0.0; c.pos.len()];
            heat::conduction_rate(scheme, &nb(c), &fields, |_| true, Some(&term), &mut cpu);
            let t_env = model.temperature_at(time_s);
            let mut bound = heat_bound(c, scheme, &fields);
            let mut coupled = 0;
            for i in 0..c.pos.len() {
                if c.kind[i] == Kind::Air {
                    let g = layer.coupling(&c.pos[i], &c.kernel);
                    if g > 0.0 {
                        coupled += 1;
                        bound[i] += model.conductivity / (c.density[i] * c.heat_capacity[i])
                            * g
                            * (t_env.abs() + c.temperature[i].abs());
                    }
                }
            }
            assert!(coupled > 800, "only {coupled} particles feel the ambient");
            let mut cfg = config(c);
            cfg.heat = scheme;
            cfg.ambient = Some((model, layer.clone()));
            let mut gpu = on_device(ctx, cfg, particles(c));
            gpu.heat(time_s);
            let gpu = gpu.heat_rates();
            // The ambient matters here: without it the rates differ far beyond the tolerance.
            let mut plain = vec![0.0; c.pos.len()];
            heat::conduction_rate(scheme, &nb(c), &fields, |_| true, None, &mut plain);
            let moved = (0..cpu.len())
                .filter(|&i| (cpu[i] - plain[i]).abs() > 1e3 * (gpu[i] - cpu[i]).abs().max(1e-30))
                .count();
            assert!(
                moved > 800,
                "the ambient term must dominate the GPU error where it acts ({moved})"
            );
            vec![compare("heat_ambient_eq11", c, &cpu, &gpu, &bound, ctx)]
        },
    );
}

/// `steps` steps of `sc` on the device; fails if the particle state was copied up or down in
/// between. Returns the run and the traffic of those steps.
fn run_on_device(
    sc: &dewsph::scene::Scene,
    precision: Precision,
    steps: usize,
) -> (
    dewsph::pipeline::Simulation<3, dewsph::backend::gpu::GpuBackend<3>>,
    dewsph::backend::gpu::Transfers,
) {
    use dewsph::backend::gpu::Transfers;
    let backend =
        GpuBackend::with_precision(dewsph::run::cpu_config::<3>(sc), sc.build::<3>(), precision)
            .unwrap();
    let mut gpu = dewsph::pipeline::Simulation::new(sc, backend);
    let start = gpu.backend.transfers();
    for _ in 0..steps {
        gpu.advance().unwrap();
    }
    let end = gpu.backend.transfers();
    assert_eq!(
        (end.downloads, end.uploads),
        (start.downloads, start.uploads),
        "{precision:?}: the state must stay on the device ({start:?} then {end:?})"
    );
    let during = Transfers {
        downloads: 0,
        uploads: 0,
        small_reads: end.small_reads - start.small_reads,
    };
    (gpu, during)
}

/// Multi-step runs are chaotic in detail, so the GPU back end is compared with the CPU on invariants
/// after 60 steps of the default scene (flow, heat, humidity, condensation on the mirror, the
/// surface): total mass to 1e-12, thermal energy, vapour + liquid, the condensed mass and its latent
/// heat to 1e-6 (f32) or 1e-12 (f64), kinetic energy to 1e-3 (f32) or 1e-12 (f64), and the air's
/// centre of mass to 1e-6 of the domain. The state stays on the device throughout: nothing is
/// copied up after the start or down before the output, condensation included (only its events
/// come back).
#[test]
fn a_scene_on_the_gpu_back_end_keeps_the_cpu_invariants() {
    use dewsph::backend::cpu::CpuBackend;
    use dewsph::pipeline::Simulation;
    use dewsph::run::{cpu_config, diagnostics};
    let _one_at_a_time = GPU.lock().unwrap_or_else(|p| p.into_inner());
    let precisions: Vec<Precision> = contexts().iter().map(|c| c.precision).collect();
    let sc = dewsph::scene::Scene::default_scene();
    let mut cpu = Simulation::new(&sc, CpuBackend::new(cpu_config::<3>(&sc), sc.build::<3>()));
    for _ in 0..60 {
        cpu.advance().unwrap();
    }
    let ta = cpu.time_s;
    let a = diagnostics(&mut cpu, 60, ta, 0.0, "");
    assert!(
        a.liquid_mass_kg > 0.0,
        "the default scene must condense within 60 steps"
    );
    let com = |p: &dewsph::particles::Particles<3>| {
        let (mut c, mut m) = (Vector::<3>::zeros(), 0.0);
        for i in 0..p.len() {
            if p.kind[i] == Kind::Air {
                c += p.position[i] * p.mass[i];
                m += p.mass[i];
            }
        }
        c / m
    };
    let com_cpu = com(cpu.backend.particles());
    for precision in precisions {
        let (mut gpu, during) = run_on_device(&sc, precision, 60);
        let tb = gpu.time_s;
        let b = diagnostics(&mut gpu, 60, tb, 0.0, "");
        let rel = |x: f64, y: f64| (x - y).abs() / x.abs().max(1e-300);
        let (th, vl, liq, lat, ke) = (
            rel(a.thermal_energy_j, b.thermal_energy_j),
            rel(
                a.vapour_mass_kg + a.liquid_mass_kg,
                b.vapour_mass_kg + b.liquid_mass_kg,
            ),
            rel(a.liquid_mass_kg, b.liquid_mass_kg),
            rel(a.latent_heat_released_j, b.latent_heat_released_j),
            rel(a.kinetic_energy_j, b.kinetic_energy_j),
        );
        eprintln!(
            "{precision:?}, 60 steps: thermal {th:.2e}, vapour+liquid {vl:.2e}, condensed {liq:.2e}, latent {lat:.2e}, kinetic {ke:.2e} relative differences; {during:?}"
        );
        let (tol, ke_tol) = match precision {
            Precision::F32 => (1e-6, 1e-3),
            Precision::F64 => (1e-12, 1e-12),
        };
        // Masses never change; the sums differ in the last bits only because the CPU reorders
        // its particles by cell every few steps and the device keeps them in place.
        assert!(rel(a.total_mass_kg, b.total_mass_kg) < 1e-12);
        assert!(
            th < tol && vl < tol,
            "{precision:?}: thermal {th:e}, vapour+liquid {vl:e}"
        );
        assert!(
            liq < tol && lat < tol,
            "{precision:?}: condensed {liq:e}, latent {lat:e}"
        );
        assert!(ke < ke_tol, "{precision:?}: kinetic {ke:e}");
        let shift = (com_cpu - com(gpu.backend.particles())).norm();
        assert!(
            shift < 1e-6 * 0.12,
            "centre of mass moved apart by {shift} m"
        );
    }
}

/// The default scene without humidity and surface: flow and heat only, so no pass needs the host.
fn flow_and_heat_scene() -> dewsph::scene::Scene {
    let text = include_str!("../scenes/mirror.toml");
    let text = &text[..text.find("# The mirror's face").unwrap()];
    let text = text
        .replace(
            "[humidity]\nscheme = \"brookshaw\"\ndiffusivity_m2_per_s = 2.5e-3\n",
            "",
        )
        .replace("steps = 400", "steps = 40");
    dewsph::scene::Scene::from_str(&text, "flow_and_heat").unwrap()
}

/// A run stays on the device: over 40 steps of flow and heat nothing is copied back but the
/// limiter's maxima, the health flag and the list's length (three small reads a step), nothing is
/// copied up after the start, and the invariants agree with the CPU reference (tighter in f64).
#[test]
fn a_run_stays_on_the_device_between_outputs() {
    use dewsph::backend::cpu::CpuBackend;
    use dewsph::backend::gpu::Transfers;
    use dewsph::pipeline::Simulation;
    use dewsph::run::{cpu_config, diagnostics};
    let _one_at_a_time = GPU.lock().unwrap_or_else(|p| p.into_inner());
    let precisions: Vec<Precision> = contexts().iter().map(|c| c.precision).collect();
    let sc = flow_and_heat_scene();
    assert!(
        !dewsph::pipeline::Plan::for_scene(&sc)
            .step
            .contains(&dewsph::pipeline::Pass::Phase)
    );
    let mut cpu = Simulation::new(&sc, CpuBackend::new(cpu_config::<3>(&sc), sc.build::<3>()));
    for _ in 0..40 {
        cpu.advance().unwrap();
    }
    let t = cpu.time_s;
    let a = diagnostics(&mut cpu, 40, t, 0.0, "");
    for precision in precisions {
        let (mut gpu, during) = run_on_device(&sc, precision, 40);
        assert!(during.small_reads <= 3 * 40, "{precision:?}: {during:?}");
        let t = gpu.time_s;
        let b = diagnostics(&mut gpu, 40, t, 0.0, "");
        let after: Transfers = gpu.backend.transfers();
        assert_eq!(
            after.downloads,
            during.downloads + 1,
            "output copies the state back once"
        );
        let rel = |x: f64, y: f64| (x - y).abs() / x.abs().max(1e-300);
        let (th, ke) = (
            rel(a.thermal_energy_j, b.thermal_energy_j),
            rel(a.kinetic_energy_j, b.kinetic_energy_j),
        );
        eprintln!(
            "resident {precision:?}, 40 steps: thermal {th:.2e}, kinetic {ke:.2e} relative differences, {during:?}"
        );
        let (th_tol, ke_tol) = match precision {
            Precision::F32 => (1e-6, 1e-3),
            Precision::F64 => (1e-12, 1e-12),
        };
        assert!(
            th < th_tol && ke < ke_tol,
            "{precision:?}: thermal {th:e}, kinetic {ke:e}"
        );
    }
}

/// A state that goes non-finite on the device stops the run at once, naming the step, the particle
/// and the quantity, as on the CPU (the device flags it; the host names it).
#[test]
fn a_non_finite_state_on_the_device_stops_the_run() {
    use dewsph::pipeline::{RunError, Simulation};
    use dewsph::run::cpu_config;
    let _one_at_a_time = GPU.lock().unwrap_or_else(|p| p.into_inner());
    if context().is_none() {
        return;
    }
    let sc = flow_and_heat_scene();
    let mut p = sc.build::<3>();
    let victim = p.kind.iter().position(|&k| k == Kind::Air).unwrap();
    p.velocity[victim][2] = f64::INFINITY;
    let id = p.id[victim];
    let mut gpu = Simulation::new(&sc, GpuBackend::new(cpu_config::<3>(&sc), p).unwrap());
    match gpu.advance() {
        Err(RunError::NonFinite {
            step,
            particle,
            quantity,
            ..
        }) => {
            assert_eq!(step, 1);
            assert!(
                ["velocity", "position", "density", "pressure", "temperature"].contains(&quantity)
            );
            eprintln!(
                "stopped at step {step}: particle {particle} (injected into {id}), {quantity}"
            );
        }
        other => panic!("expected a non-finite stop, got {other:?}"),
    }
}

/// A 2D scene with an Eq. 11 ambient (flow, heat, a conducting wall) runs on the device. In f64 the
/// heat it exchanges agrees with the CPU's to 1e-10. In f32 the thermal energy agrees to the
/// rounding of the total, `4 u Σ m c T`, but not the exchange itself: a step raises a wall
/// particle's temperature (5 °C, whose last place in f32 is 4.8e-7 K) by about 1.2e-6 K, and
/// round-to-nearest of a near-constant increment is biased, so about a fifth of the heat entering
/// the wall is lost in 30 steps (measured, printed, and the reason `--precision f64` exists).
#[test]
fn an_ambient_scene_on_the_device_keeps_the_cpu_thermal_energy() {
    use dewsph::backend::cpu::CpuBackend;
    use dewsph::pipeline::Simulation;
    use dewsph::run::{cpu_config, diagnostics};
    let _one_at_a_time = GPU.lock().unwrap_or_else(|p| p.into_inner());
    let precisions: Vec<Precision> = contexts().iter().map(|c| c.precision).collect();
    let text = include_str!("scenes/bad/ambient_negative_conductivity.toml").replace(
        "conductivity_w_per_m_k = -1.0",
        "conductivity_w_per_m_k = 0.0262",
    );
    let sc = dewsph::scene::Scene::from_str(&text, "ambient_2d").unwrap();
    assert!(sc.ambient.is_some());
    let mut cpu = Simulation::new(&sc, CpuBackend::new(cpu_config::<2>(&sc), sc.build::<2>()));
    let e0 = diagnostics(&mut cpu, 0, 0.0, 0.0, "").thermal_energy_j;
    for _ in 0..30 {
        cpu.advance().unwrap();
    }
    let t = cpu.time_s;
    let a = diagnostics(&mut cpu, 30, t, 0.0, "");
    let exchanged = (a.thermal_energy_j - e0).abs();
    assert!(
        exchanged > 1e-2,
        "the ambient and the wall must exchange heat ({exchanged} J)"
    );
    for precision in precisions {
        let b =
            GpuBackend::with_precision(cpu_config::<2>(&sc), sc.build::<2>(), precision).unwrap();
        let mut gpu = Simulation::new(&sc, b);
        for _ in 0..30 {
            gpu.advance().unwrap();
        }
        let t = gpu.time_s;
        let b = diagnostics(&mut gpu, 30, t, 0.0, "");
        let diff = (a.thermal_energy_j - b.thermal_energy_j).abs();
        eprintln!(
            "ambient 2D {precision:?}: thermal energy differs by {diff:.3e} J: {:.2e} of the total, {:.2e} of the {exchanged:.3e} J exchanged",
            diff / a.thermal_energy_j,
            diff / exchanged
        );
        match precision {
            Precision::F64 => assert!(diff < 1e-10 * exchanged, "{diff:e} J"),
            Precision::F32 => assert!(
                diff < 4.0 * precision.unit_roundoff() * a.thermal_energy_j,
                "{diff:e} J"
            ),
        }
    }
}

/// The default scene after `steps` CPU steps: air moving and cooling at the mirror, vapour near
/// saturation there. The state the step passes below start from.
fn scene_state(steps: usize) -> (dewsph::scene::Scene, dewsph::particles::Particles<3>) {
    use dewsph::backend::cpu::CpuBackend;
    use dewsph::pipeline::Simulation;
    use dewsph::run::cpu_config;
    let sc = dewsph::scene::Scene::default_scene();
    let mut cpu = Simulation::new(&sc, CpuBackend::new(cpu_config::<3>(&sc), sc.build::<3>()));
    for _ in 0..steps {
        cpu.advance().unwrap();
    }
    let p = cpu.backend.particles().clone();
    (sc, p)
}

/// Density and the equation of state (Tait, Eq. 1 rest density) through the back ends on one
/// state, each with its own neighbour search. Density within `8 u (n_i + 4 L/h) ρ_i`; the pressure
/// within what that error and the rounding of `T` (through Eq. 1) make of Tait's law:
/// `γ (p + B) (δρ/ρ + 2 u) + 8 u (p + B)`, `B = ρ0(T) c²/γ`.
#[test]
fn eos_should_match_reference() {
    use dewsph::backend::cpu::CpuBackend;
    use dewsph::run::cpu_config;
    let _one_at_a_time = GPU.lock().unwrap_or_else(|p| p.into_inner());
    let precisions: Vec<Precision> = contexts().iter().map(|c| c.precision).collect();
    if precisions.is_empty() {
        return;
    }
    let (sc, p) = scene_state(30);
    let cfg = cpu_config::<3>(&sc);
    let mut cpu = CpuBackend::new(cfg.clone(), p.clone());
    cpu.neighbors(false);
    cpu.density();
    let n_i: Vec<f64> = (0..p.len())
        .map(|i| cpu.neighbor_list().of(i).len() as f64)
        .collect();
    let a = cpu.particles().clone();
    let l_over_h = 0.12 / cfg.kernel.smoothing_length();
    let gamma = cfg.eos.exponent;
    let mut rows = Vec::new();
    for precision in precisions {
        let u = precision.unit_roundoff();
        let mut gpu = GpuBackend::with_precision(cfg.clone(), p.clone(), precision).unwrap();
        gpu.neighbors(false);
        gpu.density();
        let b = gpu.particles().clone();
        let (mut worst_rho, mut worst_p) = (0.0f64, 0.0f64);
        let (mut e_rho, mut e_p) = (Vec::new(), Vec::new());
        for i in 0..p.len() {
            let tol_rho = 8.0 * u * (n_i[i] + 4.0 * l_over_h) * a.density[i];
            let d_rho = (a.density[i] - b.density[i]).abs();
            assert!(
                d_rho <= tol_rho,
                "{precision:?} particle {i}: density {} vs {}",
                b.density[i],
                a.density[i]
            );
            worst_rho = worst_rho.max(d_rho / tol_rho);
            e_rho.push((d_rho, d_rho / tol_rho));
            if a.kind[i] == Kind::Air {
                let rho0 = cfg.momentum.convection.rest_density_at(a.temperature[i]);
                let big_b = rho0 * cfg.eos.sound_speed.powi(2) / gamma;
                let scale = a.pressure[i] + big_b;
                let tol = gamma * scale * (tol_rho / a.density[i] + 2.0 * u) + 8.0 * u * scale;
                let d_p = (a.pressure[i] - b.pressure[i]).abs();
                assert!(
                    d_p <= tol,
                    "{precision:?} particle {i}: pressure {} vs {} (tolerance {tol:e})",
                    b.pressure[i],
                    a.pressure[i]
                );
                worst_p = worst_p.max(d_p / tol);
                e_p.push((d_p, d_p / tol));
            }
        }
        eprintln!(
            "eos {precision:?}: density at most {worst_rho:.3}, pressure at most {worst_p:.3} of the tolerance"
        );
        let adapter = gpu.adapter().to_string();
        rows.push(row(
            "density_device_search",
            precision,
            "default_scene",
            e_rho,
            &adapter,
        ));
        rows.push(row(
            "eos_pressure",
            precision,
            "default_scene",
            e_p,
            &adapter,
        ));
    }
    write(&rows, "agreement_eos.csv");
}

/// The integration alone: from the device's own state and rates (copied back), the CPU's formula
/// — symplectic Euler for moving air, wrapped on the periodic axis; forward Euler for `T` — must give
/// what the device computed, to the rounding of one update: `4 u (|x| + |v dt|)` for positions,
/// `4 u (|v| + |a dt|)` for velocities, `4 u (|T| + |Ṫ dt|)` for temperatures.
#[test]
fn integration_should_match_reference() {
    use dewsph::run::cpu_config;
    let _one_at_a_time = GPU.lock().unwrap_or_else(|p| p.into_inner());
    let precisions: Vec<Precision> = contexts().iter().map(|c| c.precision).collect();
    let (sc, p) = scene_state(30);
    let cfg = cpu_config::<3>(&sc);
    let mut rows = Vec::new();
    for precision in precisions {
        let u = precision.unit_roundoff();
        let mut gpu = GpuBackend::with_precision(cfg.clone(), p.clone(), precision).unwrap();
        gpu.neighbors(false);
        gpu.density();
        gpu.forces();
        gpu.heat(0.0);
        let before = gpu.particles().clone();
        let (acc, rate) = (gpu.accelerations(), gpu.heat_rates());
        let dt = 2e-3;
        gpu.integrate(dt);
        let after = gpu.particles().clone();
        let (mut moved, mut worst) = (0, 0.0f64);
        let (mut e_x, mut e_v, mut e_t) = (Vec::new(), Vec::new(), Vec::new());
        for i in 0..p.len() {
            let (mut x, mut v) = (before.position[i], before.velocity[i]);
            if before.kind[i] == Kind::Air {
                for k in 0..3 {
                    v[k] += acc[i][k] * dt;
                }
                x += v * dt;
                cfg.domain.wrap(&mut x);
                moved += 1;
            }
            for k in 0..3 {
                let lx = cfg.domain.extent()[k];
                let mut dx = (after.position[i][k] - x[k]).abs();
                if cfg.domain.periodic[k] {
                    dx = dx.min((dx - lx).abs());
                }
                let tol_x = 4.0 * u * (lx + (v[k] * dt).abs());
                let tol_v =
                    4.0 * u * (before.velocity[i][k].abs() + (acc[i][k] * dt).abs()) + 1e-300;
                assert!(
                    dx <= tol_x,
                    "{precision:?} particle {i}: x[{k}] {} vs {}",
                    after.position[i][k],
                    x[k]
                );
                assert!(
                    (after.velocity[i][k] - v[k]).abs() <= tol_v,
                    "{precision:?} particle {i}: v[{k}] {} vs {}",
                    after.velocity[i][k],
                    v[k]
                );
                worst = worst.max(dx / tol_x);
                let dv = (after.velocity[i][k] - v[k]).abs();
                e_x.push((dx, dx / tol_x));
                e_v.push((dv, dv / tol_v));
            }
            let t = before.temperature[i] + rate[i] * dt;
            let tol_t = 4.0 * u * (before.temperature[i].abs() + (rate[i] * dt).abs());
            let dt_err = (after.temperature[i] - t).abs();
            e_t.push((dt_err, dt_err / tol_t));
            assert!(
                (after.temperature[i] - t).abs() <= tol_t,
                "{precision:?} particle {i}: T {} vs {t}",
                after.temperature[i]
            );
        }
        let adapter = gpu.adapter().to_string();
        rows.push(row(
            "integration_position",
            precision,
            "default_scene",
            e_x,
            &adapter,
        ));
        rows.push(row(
            "integration_velocity",
            precision,
            "default_scene",
            e_v,
            &adapter,
        ));
        rows.push(row(
            "integration_temperature",
            precision,
            "default_scene",
            e_t,
            &adapter,
        ));
        assert!(moved > 500);
        eprintln!(
            "integration {precision:?}: {moved} air particles, positions at most {worst:.3} of the tolerance"
        );
    }
    write(&rows, "agreement_integration.csv");
}

/// Condensation alone, from one state (made 10 % more humid) through both back ends: the same air
/// particles condense on the same solids (or on one equally cold), each mass within the rounding
/// of `m_v - m q_s(T_s)`
/// (`16 u (m_v + m q_s (1 + 0.1 |T_s|))`, the last term from `T_s` through Magnus), except where
/// that excess itself is within its rounding of zero.
#[test]
fn phase_should_match_reference() {
    use dewsph::backend::cpu::CpuBackend;
    use dewsph::physics::phase::saturation_specific_humidity;
    use dewsph::run::cpu_config;
    let _one_at_a_time = GPU.lock().unwrap_or_else(|p| p.into_inner());
    let precisions: Vec<Precision> = contexts().iter().map(|c| c.precision).collect();
    let (sc, mut p) = scene_state(30);
    // The run's own phase passes left the air by the mirror at saturation: 10 % more vapour
    // everywhere makes it condense again.
    for i in 0..p.len() {
        if p.kind[i] == Kind::Air {
            p.vapour[i] *= 1.1;
        }
    }
    let cfg = cpu_config::<3>(&sc);
    let mut cpu = CpuBackend::new(cfg.clone(), p.clone());
    cpu.neighbors(false);
    cpu.phase(1.0);
    let want = cpu.drain_events();
    assert!(
        want.len() > 10,
        "the state must condense ({} events)",
        want.len()
    );
    let mut rows = Vec::new();
    let id_index: std::collections::HashMap<u32, usize> =
        p.id.iter().enumerate().map(|(i, &id)| (id, i)).collect();
    for precision in precisions {
        let u = precision.unit_roundoff();
        let mut gpu = GpuBackend::with_precision(cfg.clone(), p.clone(), precision).unwrap();
        gpu.neighbors(false);
        gpu.phase(1.0);
        let got = gpu.drain_events();
        let tol = |air: u32, solid: u32| {
            let (i, s) = (id_index[&air], id_index[&solid]);
            let qs = saturation_specific_humidity(p.temperature[s]);
            16.0 * u * (p.vapour[i] + p.mass[i] * qs * (1.0 + 0.1 * p.temperature[s].abs()))
        };
        let by_air: std::collections::HashMap<u32, (u32, f64)> =
            got.iter().map(|e| (e.air, (e.solid, e.mass))).collect();
        let (mut matched, mut worst) = (0, 0.0f64);
        let mut errors = Vec::new();
        for e in &want {
            match by_air.get(&e.air) {
                Some(&(solid, mass)) => {
                    // Among solids equally cold (the mirror is held at 5 °C) the first in list
                    // order takes it, and the lists' orders differ on this scene's periodic axis
                    // of two cells (the CPU visits its one cell as two images).
                    let t_of = |id: u32| p.temperature[id_index[&id]];
                    assert!(
                        solid == e.solid || t_of(solid) == t_of(e.solid),
                        "{precision:?}: air {} condensed on solid {solid} at {} °C, the CPU's {} is at {} °C",
                        e.air,
                        t_of(solid),
                        e.solid,
                        t_of(e.solid)
                    );
                    let t = tol(e.air, e.solid);
                    assert!(
                        (mass - e.mass).abs() <= t,
                        "{precision:?}: air {}: {mass} vs {} kg",
                        e.air,
                        e.mass
                    );
                    worst = worst.max((mass - e.mass).abs() / t);
                    errors.push(((mass - e.mass).abs(), (mass - e.mass).abs() / t));
                    matched += 1;
                }
                None => assert!(
                    e.mass <= tol(e.air, e.solid),
                    "{precision:?}: air {} did not condense {} kg",
                    e.air,
                    e.mass
                ),
            }
        }
        for e in &got {
            if !want.iter().any(|w| w.air == e.air) {
                assert!(
                    e.mass <= tol(e.air, e.solid),
                    "{precision:?}: air {} condensed {} kg on the GPU only",
                    e.air,
                    e.mass
                );
            }
        }
        eprintln!(
            "phase {precision:?}: {matched} of {} events matched, masses at most {worst:.3} of the tolerance",
            want.len()
        );
        rows.push(row(
            "phase_condensed_mass",
            precision,
            "default_scene_humid",
            errors,
            gpu.adapter(),
        ));
    }
    write(&rows, "agreement_phase.csv");
}
