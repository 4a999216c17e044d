//! Saturation and dew point against accurate references, and the Fig. 4 experiment (onset of
//! condensation on a cooling window against the air's humidity).
//! Raw results: `reports/phase/saturation.csv`, `reports/phase/onset_vs_rh.csv`.

use serde::Serialize;

use dewsph::backend::Backend;
use dewsph::backend::cpu::CpuBackend;
use dewsph::particles::Kind;
use dewsph::physics::phase::*;
use dewsph::pipeline::Simulation;
use dewsph::run::cpu_config;
use dewsph::scene::Scene;

use crate::report::write_rows;

#[derive(Serialize)]
struct SaturationRow {
    temperature_c: f64,
    reference_pa: f64,
    /// `wagner_pruss` (T ≥ 0.01 °C) or `murphy_koop` (supercooled water below).
    reference: &'static str,
    magnus_pa: f64,
    clausius_clapeyron_pa: f64,
    magnus_rel_error: f64,
    clausius_clapeyron_rel_error: f64,
    /// Dew points at 50 % RH: from the reference curve, Magnus (Eq. 8–9), Clausius–Clapeyron.
    dew_point_reference_c: f64,
    dew_point_magnus_c: f64,
    dew_point_clausius_clapeyron_c: f64,
    dew_point_magnus_error_k: f64,
    dew_point_clausius_clapeyron_error_k: f64,
}

fn saturation_table() -> Vec<SaturationRow> {
    (-40..=50)
        .map(|t| {
            let t = t as f64;
            let reference = saturation_pressure_reference(t);
            let (m, cc) = (
                saturation_pressure_magnus(t),
                saturation_pressure_clausius_clapeyron(t),
            );
            let e = 0.5 * reference;
            let dp_ref = invert_saturation(saturation_pressure_reference, e);
            let dp_m = dew_point_magnus(t, 50.0).unwrap();
            let dp_cc = invert_saturation(saturation_pressure_clausius_clapeyron, 0.5 * cc);
            SaturationRow {
                temperature_c: t,
                reference_pa: reference,
                reference: if t + KELVIN >= TRIPLE_POINT_K {
                    "wagner_pruss"
                } else {
                    "murphy_koop"
                },
                magnus_pa: m,
                clausius_clapeyron_pa: cc,
                magnus_rel_error: (m - reference) / reference,
                clausius_clapeyron_rel_error: (cc - reference) / reference,
                dew_point_reference_c: dp_ref,
                dew_point_magnus_c: dp_m,
                dew_point_clausius_clapeyron_c: dp_cc,
                dew_point_magnus_error_k: dp_m - dp_ref,
                dew_point_clausius_clapeyron_error_k: dp_cc - dp_ref,
            }
        })
        .collect()
}

#[test]
fn saturation_pressure_and_dew_point_against_the_reference() {
    let rows = saturation_table();
    let worst =
        |f: &dyn Fn(&SaturationRow) -> f64| rows.iter().map(f).fold(0.0f64, |a, x| a.max(x.abs()));
    let (wm, wcc) = (
        worst(&|r| r.magnus_rel_error),
        worst(&|r| r.clausius_clapeyron_rel_error),
    );
    let (dm, dcc) = (
        worst(&|r| r.dew_point_magnus_error_k),
        worst(&|r| r.dew_point_clausius_clapeyron_error_k),
    );
    eprintln!(
        "over -40..50 °C: Magnus within {:.3} %, Clausius–Clapeyron within {:.3} %; dew point at 50 % RH: Magnus within {dm:.3} K, C–C within {dcc:.3} K",
        100.0 * wm,
        100.0 * wcc
    );
    // Stated accuracies (measured: see reports/README.md).
    assert!(wm < 0.005, "Magnus off by {wm}");
    assert!(wcc < 0.01, "Clausius–Clapeyron off by {wcc}");
    assert!(dm < 0.1 && dcc < 0.1, "dew points off by {dm} / {dcc} K");
    write_rows("phase", "saturation.csv", &rows);
}

fn window(rh: f64, condense: bool) -> Scene {
    let mut text = window_scene(rh);
    if !condense {
        text = text.replace(
            "diffusivity_m2_per_s = 5.0e-4",
            "diffusivity_m2_per_s = 5.0e-4\ncondensation = false",
        );
    }
    Scene::from_str(&text, "window scene").unwrap_or_else(|e| panic!("{e}"))
}

/// The scene of `tests/phase.rs`: air at `rh` % and 25 °C against a 1.2 cm glass pane at 25 °C whose
/// outer side is held at -5 °C.
fn window_scene(rh: f64) -> String {
    include_str!("../scenes/window.toml").replace(
        "relative_humidity_percent = 70.0",
        &format!("relative_humidity_percent = {rh}"),
    )
}

#[derive(Serialize)]
struct OnsetRow {
    rh_percent: f64,
    dew_point_c: f64,
    onset_time_s: f64,
    predicted_onset_time_s: f64,
    onset_error_s: f64,
    time_step_s: f64,
    condensed_mass_kg: f64,
    condensed_at_s: f64,
}

/// Indices of the glass particles that touch air (the surface); the scene is static.
fn surface(sim: &mut Simulation<2, CpuBackend<2>>) -> Vec<usize> {
    let nbrs = sim.backend.neighbor_list().clone();
    let p = sim.backend.particles();
    (0..p.len())
        .filter(|&i| {
            p.kind[i] == Kind::Solid && nbrs.of(i).iter().any(|&j| p.kind[j as usize] == Kind::Air)
        })
        .collect()
}

#[test]
fn fig4_condensation_starts_earlier_and_yields_more_water_as_humidity_rises() {
    crate::report::in_pool(fig4);
}

fn fig4() {
    // Past the latest onset (RH 40 %, about 115 s).
    let t_end = 160.0;
    let mut rows = Vec::new();
    for rh in [40.0, 55.0, 70.0, 85.0] {
        let dp = dew_point_magnus(25.0, rh).unwrap();
        // Prediction from the temperature field alone: a run without condensation, and the first
        // time the glass surface falls below the initial air's Magnus dew point.
        let sc = window(rh, false);
        let mut dry = Simulation::new(&sc, CpuBackend::new(cpu_config::<2>(&sc), sc.build::<2>()));
        let mut predicted = f64::NAN;
        let mut dt = 0.0;
        let glass = surface(&mut dry);
        while dry.time_s < t_end {
            let info = dry.advance().unwrap();
            dt = info.dt_s;
            let t = &dry.backend.particles().temperature;
            if glass.iter().map(|&i| t[i]).fold(f64::INFINITY, f64::min) < dp {
                predicted = dry.time_s;
                break;
            }
        }
        let sc = window(rh, true);
        let mut wet = Simulation::new(&sc, CpuBackend::new(cpu_config::<2>(&sc), sc.build::<2>()));
        let mut onset = f64::NAN;
        while wet.time_s < t_end {
            wet.advance().unwrap();
            if onset.is_nan() && !wet.backend.drops().is_empty() {
                onset = wet.time_s;
            }
        }
        let mass: f64 = wet.backend.drops().iter().map(|d| d.mass).sum();
        eprintln!(
            "Fig. 4: RH {rh} % (dew point {dp:.2} °C): onset {onset:.2} s, predicted {predicted:.2} s, {mass:.3e} kg condensed by {t_end} s"
        );
        rows.push(OnsetRow {
            rh_percent: rh,
            dew_point_c: dp,
            onset_time_s: onset,
            predicted_onset_time_s: predicted,
            onset_error_s: onset - predicted,
            time_step_s: dt,
            condensed_mass_kg: mass,
            condensed_at_s: t_end,
        });
    }
    for w in rows.windows(2) {
        assert!(
            w[1].onset_time_s < w[0].onset_time_s,
            "onset must come earlier at higher RH: {} % at {} s, {} % at {} s",
            w[0].rh_percent,
            w[0].onset_time_s,
            w[1].rh_percent,
            w[1].onset_time_s
        );
        assert!(
            w[1].condensed_mass_kg > w[0].condensed_mass_kg,
            "more water must condense at higher RH"
        );
    }
    for r in &rows {
        // Tolerance: 2 % of the predicted time plus two steps. Before any condensation the vapour is
        // uniform and the dew point depends on moisture alone (isobaric cooling), so the run should
        // start condensing in the step the surface crosses the Magnus dew point of the initial air.
        let tol = 0.02 * r.predicted_onset_time_s + 2.0 * r.time_step_s;
        assert!(
            r.onset_error_s.abs() <= tol,
            "RH {} %: onset {} s against predicted {} s (tolerance {tol} s)",
            r.rh_percent,
            r.onset_time_s,
            r.predicted_onset_time_s
        );
    }
    write_rows("phase", "onset_vs_rh.csv", &rows);
}
