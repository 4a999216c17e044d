//! GPU passes beside the CPU ones at 100k and 1M particles in 3D (about 32 neighbours each). The GPU
//! timings include reading the result back (the device is synchronised), not the upload. On Mesa's
//! lavapipe they only show that the path runs. Run with `cargo bench --bench gpu`.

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
                )
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
