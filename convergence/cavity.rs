//! Validation of the coupled flow: the differentially heated square cavity against de Vahl Davis
//! (1983) (`dewsph::verify::cavity`, `docs/validation.md`). Raw results:
//! `reports/validation/cavity.csv`, one row per Rayleigh number and resolution.
//!
//! CI runs the coarsest case (Ra = 10³, 20 particles across), asserts `Nu` and both velocity maxima
//! against the benchmark within tolerances set from the measured convergence, and holds the
//! committed table's row for that case to what it computed. The full table (Ra = 10³–10⁵ at three
//! resolutions, an hour on two cores) is computed and checked by `.ci/check-full-sweep` and
//! refreshed by `.ci/check-full-sweep --refresh`.

use serde::Serialize;
use std::path::Path;

use dewsph::verify::cavity::{self, reference};

use crate::report::{full, in_pool};

#[derive(Serialize, Clone)]
struct CavityRow {
    ra: f64,
    /// Particles across the cavity.
    resolution: usize,
    particles: usize,
    steps: u64,
    /// Simulated time over the diffusion time `L²/α`.
    t_end_over_tau: f64,
    nu_avg: f64,
    nu_avg_reference: f64,
    nu_avg_error: f64,
    /// The cold wall's `Nu` (equal at steady state) and the drift of `Nu` over the averaging window.
    nu_cold: f64,
    nu_drift: f64,
    u_max: f64,
    u_max_reference: f64,
    u_max_error: f64,
    u_max_y: f64,
    u_max_y_reference: f64,
    v_max: f64,
    v_max_reference: f64,
    v_max_error: f64,
    v_max_x: f64,
    v_max_x_reference: f64,
    /// Observed order of the `Nu` error against the next coarser resolution (empty for the first).
    nu_observed_order: Option<f64>,
    wall_s: f64,
}

/// The simulated time per Rayleigh number, in diffusion times: long enough that `Nu` drifts by
/// less than 0.2 % over the averaging window (the `nu_drift` column).
fn t_end_over_tau(ra: f64) -> f64 {
    if ra < 5e3 {
        0.5
    } else if ra < 5e4 {
        0.4
    } else {
        0.25
    }
}

#[derive(Serialize)]
struct FieldRow {
    ra: f64,
    resolution: usize,
    x: f64,
    y: f64,
    theta: f64,
    u: f64,
    v: f64,
}

/// Grid of the field figures (cells across).
const FIELD_GRID: usize = 40;

fn row(ra: f64, n: usize, fields: &mut Vec<FieldRow>) -> CavityRow {
    let t = t_end_over_tau(ra);
    let start = std::time::Instant::now();
    let (m, grid) = in_pool(|| cavity::run_with_fields(ra, n, t, FIELD_GRID))
        .unwrap_or_else(|e| panic!("cavity Ra {ra} n {n}: {e}"));
    fields.extend(grid.into_iter().map(|f| FieldRow {
        ra,
        resolution: n,
        x: f.x,
        y: f.y,
        theta: f.theta,
        u: f.u,
        v: f.v,
    }));
    let wall_s = start.elapsed().as_secs_f64();
    let r = reference(ra).expect("a benchmark row");
    let rel = |x: f64, y: f64| (x - y) / y;
    eprintln!(
        "cavity Ra {ra:e} n {n}: Nu {:.4} (ref {}), u_max {:.3} at {:.3} (ref {} at {}), v_max {:.3} at {:.3} (ref {} at {}), Nu cold {:.4}, drift {:.2e}, {} steps, {wall_s:.0} s",
        m.nu_avg,
        r.nu_avg,
        m.u_max,
        m.u_max_y,
        r.u_max,
        r.u_max_y,
        m.v_max,
        m.v_max_x,
        r.v_max,
        r.v_max_x,
        m.nu_cold,
        m.nu_drift,
        m.steps
    );
    CavityRow {
        ra,
        resolution: n,
        particles: m.particles,
        steps: m.steps,
        t_end_over_tau: t,
        nu_avg: m.nu_avg,
        nu_avg_reference: r.nu_avg,
        nu_avg_error: rel(m.nu_avg, r.nu_avg),
        nu_cold: m.nu_cold,
        nu_drift: m.nu_drift,
        u_max: m.u_max,
        u_max_reference: r.u_max,
        u_max_error: rel(m.u_max, r.u_max),
        u_max_y: m.u_max_y,
        u_max_y_reference: r.u_max_y,
        v_max: m.v_max,
        v_max_reference: r.v_max,
        v_max_error: rel(m.v_max, r.v_max),
        v_max_x: m.v_max_x,
        v_max_x_reference: r.v_max_x,
        nu_observed_order: None,
        wall_s,
    }
}

fn with_orders(mut rows: Vec<CavityRow>) -> Vec<CavityRow> {
    for k in 1..rows.len() {
        let (a, b) = (&rows[k - 1], &rows[k]);
        if a.ra == b.ra && a.nu_avg_error != 0.0 && b.nu_avg_error != 0.0 {
            let p = (a.nu_avg_error.abs() / b.nu_avg_error.abs()).ln()
                / (b.resolution as f64 / a.resolution as f64).ln();
            rows[k].nu_observed_order = Some(p);
        }
    }
    rows
}

/// The resolutions of the full table.
const FULL: [(f64, [usize; 3]); 3] = [
    (1e3, [20, 40, 80]),
    (1e4, [20, 40, 60]),
    (1e5, [30, 40, 60]),
];

fn committed() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("reports/validation/cavity.csv")
}

/// The CI case, Ra = 10³ at 20 particles across. Tolerances from the measured convergence (the
/// full table's rows at 20 and 40 across): at 20 across `Nu` is +1.9 % off, `u_max` −2.9 % and
/// `v_max` −7.7 %, and the `Nu` and `v_max` errors shrink at 40 (−0.3 %, +0.03 %); the bounds are
/// 3 %, 4.5 % and 10 %. Pure conduction (`Nu = 1`) is 11 % off, so `Nu` alone has teeth, and the
/// maxima, proportional to `Ra` here, catch a buoyancy several per cent off.
#[test]
fn the_coarse_cavity_matches_de_vahl_davis() {
    let mut ci_fields = Vec::new();
    let r = row(1e3, 20, &mut ci_fields);
    let fresh = dewsph::report::committed::write_fresh(
        std::slice::from_ref(&r),
        &Path::new(env!("CARGO_TARGET_TMPDIR")).join("reports/validation/cavity_ci.csv"),
    )
    .unwrap();
    // The full table first, so that a refresh records it even where the CI case's bounds fail.
    if full() {
        let mut fields = Vec::new();
        let mut rows = Vec::new();
        for (ra, ns) in FULL {
            for (k, &n) in ns.iter().enumerate() {
                // The fields of the finest resolution only.
                let mut f = Vec::new();
                rows.push(row(ra, n, &mut f));
                if k + 1 == ns.len() {
                    fields.extend(f);
                }
            }
        }
        crate::report::write_full("validation", "cavity.csv", &with_orders(rows));
        crate::report::write_full("validation", "cavity_fields.csv", &fields);
    }
    assert!(
        r.nu_avg_error.abs() < 0.03,
        "Nu {} ({:+.3})",
        r.nu_avg,
        r.nu_avg_error
    );
    assert!(
        r.u_max_error.abs() < 0.045,
        "u_max {} ({:+.3})",
        r.u_max,
        r.u_max_error
    );
    assert!(
        r.v_max_error.abs() < 0.10,
        "v_max {} ({:+.3})",
        r.v_max,
        r.v_max_error
    );
    // The heat balance at steady state: what the hot wall gives the cold one takes (measured 0.6 %).
    assert!(
        (r.nu_cold - r.nu_avg).abs() < 0.015 * r.nu_avg,
        "hot {} cold {}",
        r.nu_avg,
        r.nu_cold
    );
    if full() {
        return;
    }
    held_to_committed_row(&fresh, &committed());
}

/// The coarse cavity (Ra = 1e3, 20 particles across) under the implicit incompressible solver:
/// `fluid.pressure_solver = "iisph"` at the tolerance 1e-3.
fn implicit_cavity(max_step_s: Option<f64>) -> dewsph::scene::Scene {
    implicit_cavity_with(max_step_s, "")
}

/// The `[fluid]` lines of the density error corrected per flow step, spread over `k` of them.
fn per_flow_steps(k: f64) -> String {
    format!("density_correction = \"per_flow_step\"\ndensity_correction_flow_steps = {k:?}\n")
}

/// [`implicit_cavity`] with more `[fluid]` lines.
fn implicit_cavity_with(max_step_s: Option<f64>, lines: &str) -> dewsph::scene::Scene {
    let mut text = cavity::scene_text(1e3, 20).replace(
        "body_force = \"boussinesq\"",
        &format!("body_force = \"boussinesq\"\npressure_solver = \"iisph\"\n{lines}"),
    );
    if let Some(dt) = max_step_s {
        text = text.replace("max_time_step_s = 1.0", &format!("max_time_step_s = {dt}"));
    }
    dewsph::scene::Scene::from_str(&text, "cavity").unwrap()
}

/// The coarse cavity under the implicit solver against de Vahl Davis 1983 and the weakly
/// compressible run of the same scene, and against itself at a step cut to 0.01 s (a 7.7th of
/// the viscous limit that bounds it), with the density error corrected per step and per flow step
/// (`fluid.density_correction`). Measured: `Nu` 1.089 (−2.6 %, the WCSPH run +1.9 %) in 673
/// steps against WCSPH's 8748; at the cut step `Nu` 1.081, `u_max` −8.6 % and `v_max` −4.3 % from
/// the uncut run, and per flow step `Nu` 1.091 (+0.2 %), `u_max` −7.9 % and `v_max` −1.4 %.
/// Spread over three flow steps (`density_correction_flow_steps = 3`): uncut `Nu` 1.097 (−1.9 %
/// from de Vahl Davis), its walls' balance 0.1 %; cut `Nu` 1.098 (+0.8 % from the uncut run per
/// step), `u_max` −4.1 % and `v_max` +0.5 %.
/// Asserted: `Nu` within the WCSPH case's 3 % and the hot and cold walls' balance within its
/// 1.5 %, in a tenth of the steps the weakly compressible CFL limit alone would take; each cut run
/// within 1.5 % in `Nu` and 12 % in each velocity maximum of the uncut one (a tolerance held per
/// step instead of per CFL time of the flow gave −2.7 % and −25 %, `physics::iisph::step_tolerance`;
/// the particle shift unscaled by the step, `Nu` +3.1 %), and the one per flow step within 1.5 % in
/// its walls' balance; spread over three flow steps, the uncut run held as the uncut one and the
/// cut run as the cut ones. Not asserted: the velocity maxima against de Vahl Davis,
/// 17 % and 18 % low (`u_max` 3.05 against 3.649, `v_max` 3.05 against 3.697; WCSPH −2.9 % and
/// −7.7 %), a shortfall that moves with the particle shift's strength (`docs/flow.md`).
#[test]
fn the_coarse_cavity_under_the_implicit_solver_matches_de_vahl_davis_in_nu() {
    let ra = 1e3;
    let scene = implicit_cavity(None);
    let run = |scene: &dewsph::scene::Scene| {
        in_pool(|| cavity::run_scene(scene, ra, t_end_over_tau(ra), 0))
            .unwrap_or_else(|e| panic!("cavity under IISPH: {e}"))
            .0
    };
    let m = run(&scene);
    let r = reference(ra).unwrap();
    let err = (m.nu_avg - r.nu_avg) / r.nu_avg;
    assert!(err.abs() < 0.03, "Nu {} ({err:+.3})", m.nu_avg);
    assert!(
        (m.nu_cold - m.nu_avg).abs() < 0.015 * m.nu_avg,
        "hot {} cold {}",
        m.nu_avg,
        m.nu_cold
    );
    // The weakly compressible run's CFL limit alone, 0.25 h/c, would take this many steps.
    let f = scene.fluid.as_ref().unwrap();
    let t_end = t_end_over_tau(ra) * cavity::SIDE_M.powi(2) / cavity::diffusivities(ra).0;
    let acoustic = t_end / (0.25 * scene.smoothing_length / f.sound_speed);
    assert!(
        (m.steps as f64) * 10.0 < acoustic,
        "{} steps against {acoustic:.0}",
        m.steps
    );
    // The same flow at a step cut below the one its physics allows.
    let cut = run(&implicit_cavity(Some(0.01)));
    assert!(
        cut.steps > 7 * m.steps,
        "{} steps against {}",
        cut.steps,
        m.steps
    );
    let rel = |a: f64, b: f64| (a - b).abs() / b;
    // A run at the cut step against the uncut one: `Nu` within 1.5 %, each velocity maximum
    // within 12 %.
    let held_to_uncut = |cut: &cavity::Measured, how: &str| {
        assert!(
            rel(cut.nu_avg, m.nu_avg) < 0.015,
            "Nu {} at the cut step{how}, {} uncut",
            cut.nu_avg,
            m.nu_avg
        );
        for (name, a, b) in [("u_max", cut.u_max, m.u_max), ("v_max", cut.v_max, m.v_max)] {
            assert!(
                rel(a, b) < 0.12,
                "{name} {a} at the cut step{how}, {b} uncut"
            );
        }
    };
    held_to_uncut(&cut, "");
    // The cut step again, with the density error corrected per flow step.
    let spread = run(&implicit_cavity_with(Some(0.01), &per_flow_steps(1.0)));
    held_to_uncut(&spread, " per flow step");
    assert!(
        (spread.nu_cold - spread.nu_avg).abs() < 0.015 * spread.nu_avg,
        "hot {} cold {} at the cut step per flow step",
        spread.nu_avg,
        spread.nu_cold
    );
    // Spread over three flow steps, so that it acts at the flow's own step too: against de Vahl
    // Davis as the uncut run, and cut against the uncut run as the others.
    let three = run(&implicit_cavity_with(None, &per_flow_steps(3.0)));
    let three_err = (three.nu_avg - r.nu_avg) / r.nu_avg;
    assert!(
        three_err.abs() < 0.03 && (three.nu_cold - three.nu_avg).abs() < 0.015 * three.nu_avg,
        "Nu {} (cold {}) over three flow steps ({three_err:+.3})",
        three.nu_avg,
        three.nu_cold
    );
    let three_cut = run(&implicit_cavity_with(Some(0.01), &per_flow_steps(3.0)));
    held_to_uncut(&three_cut, " over three flow steps");
}

/// The kinetic energy of the air, J per metre of depth.
fn kinetic_energy<B: dewsph::backend::Backend<2>>(
    sim: &mut dewsph::pipeline::Simulation<2, B>,
) -> f64 {
    let p = sim.backend.particles();
    (0..p.len())
        .filter(|&i| p.kind[i] == dewsph::particles::Kind::Air)
        .map(|i| 0.5 * p.mass[i] * p.velocity[i].norm_squared())
        .sum()
}

/// The first 2.7 s of the coarse cavity (its flow starting from rest) under the implicit solver
/// at a 3 ms step, 26 times below the viscous limit, against the weakly compressible run of the
/// same scene: the kinetic energies agree within a factor 2, with the density error corrected per
/// step and per flow step (measured: 0.999 and 0.994 of the weakly compressible run's). With the
/// particle shift applied whole at each of the short steps instead
/// of scaled by the step over the flow's (`physics::iisph::step_fraction`), the solver undoes each
/// shift's density change within the next step and the energy was 5.3 times the weakly
/// compressible run's; with the tolerance held per step as well, 1400 times. The bound is chosen:
/// the two schemes start the same buoyant flow, and the faults are far outside it.
#[test]
fn the_implicit_cavity_at_a_short_step_starts_with_the_weakly_compressible_energy() {
    use dewsph::backend::cpu::CpuBackend;
    use dewsph::pipeline::Simulation;
    use dewsph::run::cpu_config;
    let t_end = 2.7;
    let energy = |scene: &dewsph::scene::Scene| {
        in_pool(|| {
            let mut sim = Simulation::new(
                scene,
                CpuBackend::new(cpu_config::<2>(scene), scene.build::<2>()),
            );
            while sim.time_s < t_end {
                sim.advance().unwrap_or_else(|e| panic!("{e}"));
            }
            kinetic_energy(&mut sim)
        })
    };
    let implicit = energy(&implicit_cavity(Some(0.003)));
    let spread = energy(&implicit_cavity_with(Some(0.003), &per_flow_steps(1.0)));
    let weak =
        energy(&dewsph::scene::Scene::from_str(&cavity::scene_text(1e3, 20), "cavity").unwrap());
    for (name, e) in [("per step", implicit), ("per flow step", spread)] {
        let ratio = e / weak;
        assert!(
            weak > 0.0 && (0.5..2.0).contains(&ratio),
            "implicit, corrected {name}, {e:.3e} J/m, weakly compressible {weak:.3e} J/m"
        );
    }
}

/// The committed table's row for the same `(ra, resolution)` as the one fresh row, to a relative
/// 1e-9 in every column but the wall-clock ones.
fn held_to_committed_row(fresh: &[u8], committed: &Path) {
    let mut f = csv::Reader::from_reader(fresh);
    let header = f.headers().unwrap().clone();
    let new = f.records().next().unwrap().unwrap();
    let mut c = csv::Reader::from_path(committed).unwrap_or_else(|e| {
        panic!(
            "{}: {e}; refresh with .ci/check-full-sweep --refresh",
            committed.display()
        )
    });
    assert_eq!(
        c.headers().unwrap(),
        &header,
        "{}: columns differ",
        committed.display()
    );
    let key = |r: &csv::StringRecord| (r[0].to_string(), r[1].to_string());
    let old = c
        .records()
        .map(|r| r.unwrap())
        .find(|r| key(r) == key(&new))
        .unwrap_or_else(|| {
            panic!(
                "{}: no row for Ra {} n {}",
                committed.display(),
                &new[0],
                &new[1]
            )
        });
    for (k, name) in header.iter().enumerate() {
        if dewsph::report::committed::skipped(name) || name == "nu_observed_order" {
            continue;
        }
        let (a, b) = (&old[k], &new[k]);
        let same = match (a.parse::<f64>(), b.parse::<f64>()) {
            (Ok(x), Ok(y)) => (x - y).abs() <= 1e-9 * x.abs().max(y.abs()),
            _ => a == b,
        };
        assert!(
            same,
            "{}: stale row Ra {} n {}: column `{name}`: committed `{a}`, now `{b}`; refresh with .ci/check-full-sweep --refresh",
            committed.display(),
            &new[0],
            &new[1]
        );
    }
}
