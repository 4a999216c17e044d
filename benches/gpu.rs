//! GPU passes beside the CPU ones at 100k and 1M particles in 3D (about 32 neighbours each).
//!
//! `gpu_vs_cpu_3d`: single passes through `GpuInputs` (upload excluded, result read back).
//! `part_a_step`: the back ends themselves on a periodic box of air with heat — each pass of Part A
//! (neighbour search, density + EOS, forces, heat, integration) and the whole step, the device
//! synchronised after each; the state stays on the device, as in a run. On Mesa's lavapipe these
//! numbers only show that the path runs. Run with `cargo bench --bench gpu`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use dewsph::backend::gpu::{GpuContext, GpuInputs};
use dewsph::domain::Domain;
use dewsph::kernel::{Kernel, KernelKind};
use dewsph::neighbor::UniformGrid;
use dewsph::particles::{Kind, Vector};
use dewsph::physics::Neighborhood;
use dewsph::physics::fluid;
use dewsph::physics::heat::{self, HeatScheme, ThermalFields};
use dewsph::rng::SplitMix;

fn bench(c: &mut Criterion) {
    let ctx = match GpuContext::new() {
        Ok(ctx) => ctx,
        Err(e) => {
            eprintln!("GPU bench skipped: {e}");
            return;
        }
    };
    eprintln!("adapter: {}", ctx.adapter_name);
    let mut g = c.benchmark_group("gpu_vs_cpu_3d");
    g.sample_size(10);
    for n_side in [47usize, 100] {
        let dx = 0.01;
        let mut rng = SplitMix(7);
        let mut pos = Vec::with_capacity(n_side.pow(3));
        for k in 0..n_side {
            for j in 0..n_side {
                for i in 0..n_side {
                    pos.push(Vector::<3>::new(
                        (i as f64 + 0.5 + 0.1 * rng.symmetric()) * dx,
                        (j as f64 + 0.5 + 0.1 * rng.symmetric()) * dx,
                        (k as f64 + 0.5 + 0.1 * rng.symmetric()) * dx,
                    ));
                }
            }
        }
        let n = pos.len();
        let l = n_side as f64 * dx;
        let dom = Domain::periodic(Vector::zeros(), Vector::repeat(l));
        let kernel = Kernel::<3>::new(KernelKind::CubicSpline, 1.06 * dx);
        let mut grid = UniformGrid::new(dom, kernel.support_radius());
        grid.bin(&pos);
        let order = grid.cell_order();
        let pos: Vec<Vector<3>> = order.iter().map(|&i| pos[i]).collect();
        grid.bin(&pos);
        let nbrs = grid.neighbors(&pos);
        let nb = Neighborhood {
            position: &pos,
            neighbors: &nbrs,
            kernel: &kernel,
            domain: &dom,
        };
        let kind = vec![Kind::Air; n];
        let mass = vec![1.2e-6; n];
        let density = vec![1.2; n];
        let temperature: Vec<f64> = pos.iter().map(|x| 20.0 + x[0]).collect();
        let (cp, k) = (vec![1005.0; n], vec![0.0262; n]);
        let inputs = match GpuInputs::upload(
            &ctx, &dom, &kernel, &pos, &mass, &kind, &density, &nbrs, 1.2,
        ) {
            Ok(i) => i,
            Err(e) => {
                eprintln!("{n} particles: {e}");
                continue;
            }
        };
        let mut out = vec![0.0; n];
        g.bench_function(BenchmarkId::new("density_cpu", n), |b| {
            b.iter(|| fluid::summation_density(&nb, &kind, &mass, 1.2, &density, &mut out))
        });
        g.bench_function(BenchmarkId::new("density_gpu", n), |b| {
            b.iter(|| inputs.density(&ctx))
        });
        let fields = ThermalFields {
            kind: &kind,
            mass: &mass,
            density: &density,
            heat_capacity: &cp,
            conductivity: &k,
            temperature: &temperature,
        };
        g.bench_function(BenchmarkId::new("heat_cpu", n), |b| {
            b.iter(|| {
                heat::conduction_rate(
                    HeatScheme::ClearyMonaghan,
                    &nb,
                    &fields,
                    |_| true,
                    None,
                    &mut out,
                )
            })
        });
        let active = vec![true; n];
        g.bench_function(BenchmarkId::new("heat_gpu", n), |b| {
            b.iter(|| {
                inputs.heat(
                    &ctx,
                    HeatScheme::ClearyMonaghan,
                    &temperature,
                    &cp,
                    &k,
                    &active,
                    None,
                )
            })
        });
    }
    g.finish();
}

/// A periodic box of `side³` air particles at 1 cm, with heat (a temperature gradient).
fn box_scene(side: usize) -> dewsph::scene::Scene {
    let l = side as f64 * 0.01;
    let text = format!(
        r#"
version = 1
dimension = 3
[domain]
min_m = [0.0, 0.0, 0.0]
max_m = [{l}, {l}, {l}]
periodic = [true, true, true]
[particles]
spacing_m = 0.01
smoothing_length_m = 0.0106
[time]
steps = 1
output_every_steps = 1
max_time_step_s = 0.001
[air]
density_kg_per_m3 = 1.2
thermal_conductivity_w_per_m_k = 0.0262
heat_capacity_j_per_kg_k = 1005.0
[fluid]
sound_speed_m_per_s = 2.0
kinematic_viscosity_m2_per_s = 1.0e-4
gravity_m_per_s2 = [0.0, 0.0, -9.81]
[heat]
scheme = "cleary_monaghan"
[[air_block]]
min_m = [0.0, 0.0, 0.0]
max_m = [{l}, {l}, {l}]
temperature_c = 20.0
relative_humidity_percent = 50.0
"#
    );
    dewsph::scene::Scene::from_str(&text, "box").unwrap()
}

fn part_a(c: &mut Criterion) {
    use dewsph::backend::Backend;
    use dewsph::backend::cpu::CpuBackend;
    use dewsph::backend::gpu::GpuBackend;
    use dewsph::run::cpu_config;
    let mut g = c.benchmark_group("part_a_step");
    g.sample_size(10);
    for side in [47usize, 100] {
        let sc = box_scene(side);
        let n = side.pow(3);
        let mut gpu = match GpuBackend::new(cpu_config::<3>(&sc), sc.build::<3>()) {
            Ok(b) => b,
            Err(e) => {
                eprintln!("GPU bench skipped: {e}");
                return;
            }
        };
        let mut cpu = CpuBackend::new(cpu_config::<3>(&sc), sc.build::<3>());
        for b in [&mut gpu as &mut dyn Backend<3>, &mut cpu] {
            b.neighbors(true);
            b.density();
        }
        let dt = 1e-4;
        macro_rules! passes {
            ($b:expr, $name:literal, $sync:expr) => {{
                let b = $b;
                g.bench_function(BenchmarkId::new(concat!($name, "_search"), n), |t| {
                    t.iter(|| {
                        b.neighbors(false);
                        $sync(&*b)
                    })
                });
                g.bench_function(BenchmarkId::new(concat!($name, "_density"), n), |t| {
                    t.iter(|| {
                        b.density();
                        $sync(&*b)
                    })
                });
                g.bench_function(BenchmarkId::new(concat!($name, "_forces"), n), |t| {
                    t.iter(|| {
                        b.forces();
                        $sync(&*b)
                    })
                });
                g.bench_function(BenchmarkId::new(concat!($name, "_heat"), n), |t| {
                    t.iter(|| {
                        b.heat(0.0);
                        $sync(&*b)
                    })
                });
                g.bench_function(BenchmarkId::new(concat!($name, "_integrate"), n), |t| {
                    t.iter(|| {
                        b.integrate(dt);
                        $sync(&*b)
                    })
                });
                g.bench_function(BenchmarkId::new(concat!($name, "_step"), n), |t| {
                    t.iter(|| {
                        b.neighbors(false);
                        b.density();
                        b.forces();
                        b.heat(0.0);
                        let _ = b.rates();
                        b.integrate(dt);
                        $sync(&*b)
                    })
                });
            }};
        }
        passes!(&mut gpu, "gpu", |b: &GpuBackend<3>| b.synchronise());
        passes!(&mut cpu, "cpu", |_: &CpuBackend<3>| ());
    }
    g.finish();
}

criterion_group!(benches, bench, part_a);
criterion_main!(benches);
