//! Saturation and dew point against accurate references, and the Fig. 4 experiment (onset of
//! condensation on a cooling window against the air's humidity).
//! Raw results: `reports/phase/saturation.csv`, `reports/phase/onset_vs_rh.csv`.

use serde::Serialize;

use dewsph::backend::Backend;
use dewsph::backend::cpu::CpuBackend;
use dewsph::physics::phase::*;
use dewsph::pipeline::Simulation;
use dewsph::run::cpu_config;
use dewsph::scene::Scene;
use dewsph::verify::analytic::Material;
use dewsph::verify::composite_slab::CompositeSlab;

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

fn window(rh: f64) -> Scene {
    Scene::from_str(&window_scene(rh), "window scene").unwrap_or_else(|e| panic!("{e}"))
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
    /// When the glass face (x = 0) reaches the dew point, from the exact two-layer conduction
    /// solution (`verify::composite_slab`): independent of the code under test.
    predicted_onset_time_s: f64,
    /// The same at the depth of the coldest glass particle an air particle sees (the code condenses
    /// at that neighbour's temperature, so this is when it should start).
    predicted_neighbour_onset_time_s: f64,
    onset_error_s: f64,
    onset_error_vs_neighbour_s: f64,
    time_step_s: f64,
    condensed_mass_kg: f64,
    condensed_at_s: f64,
}

/// The exact 1D conduction solution of the window: 1.2 cm of glass (k 1, ρ 2500, c 840), cooled
/// from -5 °C at its outer face (the thermostat block's edge), against 6 cm of still air
/// (k 0.5, ρ 1.2, c 1005) insulated at its far end, all starting at 25 °C.
fn window_solution() -> CompositeSlab {
    let glass = Material {
        conductivity: 1.0,
        density: 2500.0,
        heat_capacity: 840.0,
        initial: 25.0,
    };
    let air = Material {
        conductivity: 0.5,
        density: 1.2,
        heat_capacity: 1005.0,
        initial: 25.0,
    };
    CompositeSlab::new(&glass, &air, 0.012, 0.06, 25.0, -5.0)
}

/// The series is right before it is used: at 0.5 s the glass within 2 mm of the cold face follows
/// the semi-infinite solution `T_cold + (T_init - T_cold) erf(d/(2√(α t)))` (the rest of the slab
/// is not yet reached), the face and the air are still at 25 °C, and after 3000 s (ten glass
/// diffusion times) everything is at -5 °C, all to 1e-3 K.
#[test]
fn the_window_conduction_series_matches_its_limits() {
    let w = window_solution();
    let alpha = 1.0 / (2500.0 * 840.0);
    for k in 0..=10 {
        let d = 2e-4 * k as f64;
        let want = dewsph::verify::analytic::fixed_surface(-5.0, 25.0, alpha, 0.5, d);
        let got = w.temperature(-0.012 + d, 0.5);
        assert!((got - want).abs() < 1e-3, "d = {d}: {got} against {want}");
    }
    for x in [-0.002, 0.0, 0.02, 0.06] {
        assert!((w.temperature(x, 0.5) - 25.0).abs() < 1e-3, "x = {x}");
        assert!((w.temperature(x, 3000.0) + 5.0).abs() < 1e-3, "x = {x}");
    }
}

#[test]
fn fig4_condensation_starts_earlier_and_yields_more_water_as_humidity_rises() {
    crate::report::in_pool(fig4);
}

fn fig4() {
    // Past the latest onset (RH 40 %, about 115 s).
    let t_end = 160.0;
    let solution = window_solution();
    let mut rows = Vec::new();
    for rh in [40.0, 55.0, 70.0, 85.0] {
        let dp = dew_point_magnus(25.0, rh).unwrap();
        // Prediction from the exact conduction solution: when the glass face, and when the
        // coldest glass particle an air particle reaches (depth (k + 1/2) Δx below the face, the
        // deepest within 2h of the first air particle at Δx/2), fall to the Magnus dew point of
        // the initial air (before condensation the vapour is uniform, so the dew point is too).
        let sc = window(rh);
        let (dx, h2) = (sc.spacing, 2.0 * sc.smoothing_length);
        let k = ((h2 / dx) - 1e-9).floor() - 1.0;
        let depth = (k + 0.5) * dx;
        let predicted = solution
            .crossing(0.0, dp, 0.0, t_end, 0.5)
            .unwrap_or(f64::NAN);
        let predicted_neighbour = solution
            .crossing(-depth, dp, 0.0, t_end, 0.5)
            .unwrap_or(f64::NAN);
        let mut dt = 0.0;
        let sc = window(rh);
        let mut wet = Simulation::new(&sc, CpuBackend::new(cpu_config::<2>(&sc), sc.build::<2>()));
        let mut onset = f64::NAN;
        while wet.time_s < t_end {
            dt = wet.advance().unwrap().dt_s;
            if onset.is_nan() && !wet.backend.drops().is_empty() {
                onset = wet.time_s;
            }
        }
        let mass: f64 = wet.backend.drops().iter().map(|d| d.mass).sum();
        eprintln!(
            "Fig. 4: RH {rh} % (dew point {dp:.2} °C): onset {onset:.2} s, predicted {predicted:.2} s at the face, {predicted_neighbour:.2} s at the coldest neighbour ({depth} m deep), {mass:.3e} kg condensed by {t_end} s"
        );
        rows.push(OnsetRow {
            rh_percent: rh,
            dew_point_c: dp,
            onset_time_s: onset,
            predicted_onset_time_s: predicted,
            predicted_neighbour_onset_time_s: predicted_neighbour,
            onset_error_s: onset - predicted,
            onset_error_vs_neighbour_s: onset - predicted_neighbour,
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
        // Against the exact conduction solution (independent of the code): the code condenses at
        // the temperature of the coldest glass particle an air particle sees, which lies between
        // the face and that particle's depth, so onset must fall between the two predictions,
        // give or take the conduction error of a pane only three particles thick (5 % of the face
        // prediction, one step). Measured: 40 % RH +2.8 % after the face prediction, 55–85 %
        // 13–45 % before it; the neighbour-depth prediction comes 40–66 % earlier still. Onset
        // therefore depends on h, which condensing at the face would remove.
        let (lo, hi) = (
            r.predicted_neighbour_onset_time_s,
            1.05 * r.predicted_onset_time_s + r.time_step_s,
        );
        assert!(
            r.onset_time_s >= lo && r.onset_time_s <= hi,
            "RH {} %: onset {} s outside [{lo}, {hi}] s (face {} s, neighbour depth {} s)",
            r.rh_percent,
            r.onset_time_s,
            r.predicted_onset_time_s,
            r.predicted_neighbour_onset_time_s
        );
    }
    write_rows("phase", "onset_vs_rh.csv", &rows);
}
