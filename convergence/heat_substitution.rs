//! Eq. 11, the ambient substitution, through scenes and the pipeline:
//! (b) a 1D half-space against the Robin solution with the transfer coefficient the substitution
//!     implies, `h_c = k̄ Σ_i g_i Δx`, and against the Dirichlet solution. `g_i ∝ 1/h²` over a layer
//!     `2h` thick, so `H = h_c/k ∝ k̄/(k h)`: the Biot number of the coupled layer, `Bi = 2hH`, does
//!     not change under refinement. With `k̄ = k` (a frozen ambient) the run converges to the
//!     Dirichlet solution; with `k̄ < k` it stays within a few per cent of the Robin solution of its
//!     own `H` without converging to it (the coupling is spread over a layer of fixed Bi);
//! (c) a 2D scene run full-domain against the same scene with its far part substituted: the
//!     temperature error in the high region over time, the particle counts and the wall times.
//! ((a), one particle relaxing against its virtual partner, is in `tests/heat.rs`.)
//! Raw results: `reports/heat/substitution.csv`, `reports/heat/substitution_robin.csv`.

use std::collections::BTreeMap;
use std::time::Instant;

use serde::Serialize;

use dewsph::backend::Backend;
use dewsph::backend::cpu::CpuBackend;
use dewsph::particles::Kind;
use dewsph::pipeline::Simulation;
use dewsph::run::cpu_config;
use dewsph::scene::Scene;
use dewsph::verify::analytic;

use crate::report::{observed_orders, write_rows};

fn scene(text: &str) -> Scene {
    Scene::from_str(text, "substitution scene").unwrap_or_else(|e| panic!("{e}"))
}

fn simulation<const D: usize>(sc: &Scene) -> Simulation<D, CpuBackend<D>> {
    Simulation::new(sc, CpuBackend::new(cpu_config::<D>(sc), sc.build::<D>()))
}

#[derive(Serialize)]
struct RobinRow {
    n: usize,
    conductivity_ratio: f64,
    /// `H = h_c / k` implied by the substitution, 1/m.
    big_h_per_m: f64,
    /// `2hH`.
    biot_layer: f64,
    t_s: f64,
    error_vs_robin: f64,
    error_vs_dirichlet: f64,
    observed_order: Option<f64>,
}

fn half_space(n: usize, ratio: f64) -> RobinRow {
    let dx = 1.0 / n as f64;
    let text = format!(
        r#"
version = 1
dimension = 1
[domain]
min_m = [-0.5]
max_m = [0.5]
[particles]
spacing_m = {dx}
smoothing_length_m = {h}
[time]
steps = 1
output_every_steps = 1
max_time_step_s = 1.0
[air]
density_kg_per_m3 = 1.0
thermal_conductivity_w_per_m_k = 1.0
heat_capacity_j_per_kg_k = 1.0
[heat]
scheme = "cleary_monaghan"
[ambient]
temperature_c = 0.0
conductivity_w_per_m_k = {ratio}
high_region_min_m = [0.0]
high_region_max_m = [0.5]
[[air_block]]
min_m = [-0.5]
max_m = [0.5]
temperature_c = 1.0
relative_humidity_percent = 0.0
"#,
        h = 1.3 * dx
    );
    let sc = scene(&text);
    let (_, layer) = sc.ambient_layer::<1>().unwrap();
    let mut sim = simulation::<1>(&sc);
    let kernel = dewsph::kernel::Kernel::<1>::new(sc.kernel, sc.smoothing_length);
    let p0 = sim.backend.particles().clone();
    let h_c: f64 = p0
        .position
        .iter()
        .map(|x| ratio * layer.coupling(x, &kernel) * dx)
        .sum();
    let big_h = h_c / 1.0;
    let t_end = (0.1f64 / 2.0).powi(2);
    while sim.time_s < t_end {
        sim.advance().unwrap();
    }
    let t = sim.time_s;
    let p = sim.backend.particles();
    let (mut e_r, mut e_d, mut count) = (0.0, 0.0, 0usize);
    for i in 0..p.len() {
        let x = p.position[i][0];
        if x < 0.3 {
            e_r += (p.temperature[i] - analytic::robin(1.0, 0.0, big_h, 1.0, t, x)).powi(2);
            e_d += (p.temperature[i] - analytic::fixed_surface(0.0, 1.0, 1.0, t, x)).powi(2);
            count += 1;
        }
    }
    RobinRow {
        n,
        conductivity_ratio: ratio,
        big_h_per_m: big_h,
        biot_layer: 2.0 * sc.smoothing_length * big_h,
        t_s: t,
        error_vs_robin: (e_r / count as f64).sqrt(),
        error_vs_dirichlet: (e_d / count as f64).sqrt(),
        observed_order: None,
    }
}

#[derive(Serialize)]
struct SubstitutionRow {
    case: String,
    t_s: f64,
    /// `t / τ` with `τ = L²/α`, `L` the width of the high region.
    t_over_tau: f64,
    particles_full: usize,
    particles_substituted: usize,
    wall_full_s: f64,
    wall_substituted_s: f64,
    max_error_c: f64,
    rms_error_c: f64,
    /// The insulated control: the high region alone, with no ambient partner across its edge.
    max_error_control_c: f64,
}

/// The insulated control: the high region of [`mirror_scene`] alone, its far edge left without
/// neighbours (no Eq. 11 partner), which Cleary–Monaghan treats as insulating.
fn control_scene() -> String {
    mirror_scene(false).replace("max_m = [0.3, 0.1]", "max_m = [0.1, 0.1]")
}

fn mirror_scene(substituted: bool) -> String {
    let ambient = if substituted {
        "[ambient]\ntemperature_c = 25.0\nconductivity_w_per_m_k = 2.62\nhigh_region_min_m = [0.0, 0.0]\nhigh_region_max_m = [0.1, 0.1]\n"
    } else {
        ""
    };
    format!(
        r#"
version = 1
dimension = 2
[domain]
min_m = [0.0, 0.0]
max_m = [0.3, 0.1]
periodic = [false, true]
[particles]
spacing_m = 0.005
smoothing_length_m = 0.0065
[time]
steps = 1
output_every_steps = 1
# Below both runs' conduction limits (about 4e-3 s full, 3e-3 s substituted), so both take the
# same steps and are compared at the same times.
max_time_step_s = 0.002
[air]
density_kg_per_m3 = 1.2
thermal_conductivity_w_per_m_k = 2.62
heat_capacity_j_per_kg_k = 1005.0
[heat]
scheme = "cleary_monaghan"
{ambient}
[[air_block]]
min_m = [0.0, 0.0]
max_m = [0.3, 0.1]
temperature_c = 25.0
relative_humidity_percent = 70.0
[[solid_block]]
name = "mirror"
min_m = [-0.02, 0.0]
max_m = [0.0, 0.1]
temperature_c = 5.0
density_kg_per_m3 = 2500.0
thermal_conductivity_w_per_m_k = 1.0
heat_capacity_j_per_kg_k = 840.0
fixed_temperature = true
"#
    )
}

/// Temperatures of air particles by their (fixed) lattice position.
/// Keyed in a `BTreeMap`, so that sums over it run in one order and the error columns are the same
/// bits on every run.
fn by_position(sim: &mut Simulation<2, CpuBackend<2>>) -> BTreeMap<(i64, i64), f64> {
    let p = sim.backend.particles();
    (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Air)
        .map(|i| {
            (
                (
                    (p.position[i][0] * 1e6).round() as i64,
                    (p.position[i][1] * 1e6).round() as i64,
                ),
                p.temperature[i],
            )
        })
        .collect()
}

fn full_against_substituted(rows: &mut Vec<SubstitutionRow>) {
    let (full_sc, sub_sc) = (scene(&mirror_scene(false)), scene(&mirror_scene(true)));
    let alpha = 2.62 / (1.2 * 1005.0);
    let tau = 0.1f64 * 0.1 / alpha;
    let (mut full, mut sub) = (simulation::<2>(&full_sc), simulation::<2>(&sub_sc));
    let mut control = simulation::<2>(&scene(&control_scene()));
    let (n_full, n_sub) = (
        full.backend.particles().len(),
        sub.backend.particles().len(),
    );
    let (mut wall_full, mut wall_sub) = (0.0, 0.0);
    for frac in [0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0] {
        let t = frac * tau;
        let start = Instant::now();
        while full.time_s < t {
            assert_eq!(
                full.advance().unwrap().limit,
                dewsph::pipeline::timestep::DtLimit::MaxStep
            );
        }
        wall_full += start.elapsed().as_secs_f64();
        let start = Instant::now();
        while sub.time_s < t {
            assert_eq!(
                sub.advance().unwrap().limit,
                dewsph::pipeline::timestep::DtLimit::MaxStep
            );
        }
        wall_sub += start.elapsed().as_secs_f64();
        // Both take the same conduction-limited steps (same lattice spacing), so they sit at the
        // same times; compare particle by particle over the high region.
        assert!(
            (full.time_s - sub.time_s).abs() < 1e-9 * t.max(1.0),
            "full {} vs substituted {}",
            full.time_s,
            sub.time_s
        );
        while control.time_s < t {
            control.advance().unwrap();
        }
        let (tf, ts) = (by_position(&mut full), by_position(&mut sub));
        let tc = by_position(&mut control);
        assert_eq!(
            tc.len(),
            ts.len(),
            "the control holds the high region's particles"
        );
        let max_control = tc
            .iter()
            .map(|(key, t)| (t - tf[key]).abs())
            .fold(0.0f64, f64::max);
        let (mut max, mut sq) = (0.0f64, 0.0);
        for (key, t_sub) in &ts {
            let e = t_sub - tf[key];
            max = max.max(e.abs());
            sq += e * e;
        }
        let rms = (sq / ts.len() as f64).sqrt();
        eprintln!(
            "substitution t/τ = {frac}: max error {max:.3e} °C (insulated control {max_control:.3e} °C), rms {rms:.3e} °C; particles {n_full} full / {n_sub} substituted; wall {wall_full:.3} s / {wall_sub:.3} s"
        );
        rows.push(SubstitutionRow {
            case: "mirror_2d_static".into(),
            t_s: full.time_s,
            t_over_tau: frac,
            particles_full: n_full,
            particles_substituted: n_sub,
            wall_full_s: wall_full,
            wall_substituted_s: wall_sub,
            max_error_c: max,
            rms_error_c: rms,
            max_error_control_c: max_control,
        });
    }
    // While the cold front is well inside the high region, the substitution is exact to round-off:
    // the frozen ambient is what the full domain still holds.
    assert!(
        rows[0].max_error_c < 1e-9,
        "early error {}",
        rows[0].max_error_c
    );
    // The insulated control (no ambient partner at all) is also exact that early: the early check
    // alone would pass for any coupling. Where the control has drifted from the reference (by more
    // than 1e-8 °C) and the front is still inside the region (t/τ ≤ 0.05), the substitution must
    // be at least 1.6 times closer (measured: 3.0 at t/τ = 0.02, 1.9 at 0.05). Beyond, in this
    // static case, it is no better than insulation (the far air is not held at T_env here, so
    // Eq. 11's hypothesis does not hold; measured 1.3, 1.1, 1.05 and 0.93 times closer).
    for r in rows
        .iter()
        .filter(|r| r.max_error_control_c > 1e-8 && r.t_over_tau <= 0.05)
    {
        assert!(
            r.max_error_c * 1.6 <= r.max_error_control_c,
            "t/τ = {}: substituted {} °C is not much closer than the insulated control {} °C",
            r.t_over_tau,
            r.max_error_c,
            r.max_error_control_c
        );
    }
    assert!(
        rows.iter()
            .filter(|r| r.max_error_control_c > 1e-8 && r.t_over_tau <= 0.05)
            .count()
            >= 2
    );
    // Once the front reaches the region's edge it fails: the frozen ambient feeds heat the real far
    // air no longer has.
    assert!(
        rows.last().unwrap().max_error_c > 0.1,
        "late error {}",
        rows.last().unwrap().max_error_c
    );
}

#[test]
fn ambient_substitution_matches_robin_and_full_domain_runs_until_the_front_arrives() {
    crate::report::in_pool(
        ambient_substitution_matches_robin_and_full_domain_runs_until_the_front_arrives_body,
    );
}

fn ambient_substitution_matches_robin_and_full_domain_runs_until_the_front_arrives_body() {
    let mut robin = Vec::new();
    for ratio in [1.0, 0.1] {
        let mut seq: Vec<RobinRow> = [100usize, 200, 400]
            .iter()
            .map(|&n| half_space(n, ratio))
            .collect();
        let n: Vec<usize> = seq.iter().map(|r| r.n).collect();
        let e: Vec<f64> = seq
            .iter()
            .map(|r| {
                if ratio == 1.0 {
                    r.error_vs_dirichlet
                } else {
                    r.error_vs_robin
                }
            })
            .collect();
        for (k, p) in observed_orders(&n, &e).into_iter().enumerate() {
            seq[k + 1].observed_order = Some(p);
        }
        for r in &seq {
            eprintln!(
                "substitution Robin k̄/k = {ratio}: n = {}, H = {:.1} 1/m, Bi = {:.3}, error vs Robin {:.3e}, vs Dirichlet {:.3e}",
                r.n, r.big_h_per_m, r.biot_layer, r.error_vs_robin, r.error_vs_dirichlet
            );
        }
        if ratio == 1.0 {
            assert!(
                e.windows(2).all(|w| w[1] < 0.6 * w[0]),
                "frozen ambient does not converge to Dirichlet: {e:?}"
            );
            assert!(*e.last().unwrap() < 2e-3, "error against Dirichlet {e:?}");
        } else {
            assert!(
                e.iter().all(|&x| x < 0.05),
                "error against Robin of the implied H above 5 %: {e:?}"
            );
        }
        robin.extend(seq);
    }
    write_rows("heat", "substitution_robin.csv", &robin);
    let mut rows = Vec::new();
    full_against_substituted(&mut rows);
    write_rows("heat", "substitution.csv", &rows);
}
