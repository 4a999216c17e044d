//! Saturation and dew point (Eq. 7–9) against independent references, and the exact vapour/liquid
//! bookkeeping of condensation over whole runs.

mod common;

use common::{scene, simulation};
use dewsph::backend::Backend;
use dewsph::physics::phase::*;
use proptest::prelude::*;

#[test]
fn reference_saturation_line_matches_iapws_table_values() {
    // IAPWS-95 saturation pressures (Wagner & Pruß 2002, Table 13.1): 300 K → 3.536 81 kPa,
    // 373.124 K (normal boiling point) → 101.325 kPa; the triple point 611.657 Pa.
    let cases = [
        (300.0 - KELVIN, 3536.81),
        (373.124 - KELVIN, 101_325.0),
        (TRIPLE_POINT_K - KELVIN, 611.657),
    ];
    for (t, p) in cases {
        let got = saturation_pressure_wagner_pruss(t);
        // The auxiliary equation reproduces the full IAPWS-95 saturation line to a few 1e-5.
        assert!(
            (got - p).abs() / p < 5e-5,
            "Wagner–Pruß at {t} °C: {got} Pa, table {p} Pa"
        );
    }
    // Murphy & Koop 2005 agree with IAPWS within 0.05 % above the triple point (their claim).
    for t in [0.01, 10.0, 20.0, 30.0, 50.0] {
        let (mk, wp) = (
            saturation_pressure_murphy_koop(t),
            saturation_pressure_wagner_pruss(t),
        );
        assert!(
            (mk - wp).abs() / wp < 5e-4,
            "Murphy–Koop {mk} vs Wagner–Pruß {wp} at {t} °C"
        );
    }
}

/// Eq. 7 integrated numerically (RK4 in T, 2000 steps from the triple point) against the closed
/// form used by the code.
#[test]
fn clausius_clapeyron_closed_form_matches_numerical_integration() {
    let rhs = |tk: f64, p: f64| latent_heat(tk - KELVIN) * p / (R_VAPOUR * tk * tk);
    for t_end in [-40.0, -10.0, 20.0, 50.0] {
        let (t0, t1) = (TRIPLE_POINT_K, t_end + KELVIN);
        let n = 2000;
        let h = (t1 - t0) / n as f64;
        let (mut tk, mut p) = (t0, TRIPLE_POINT_PA);
        for _ in 0..n {
            let k1 = rhs(tk, p);
            let k2 = rhs(tk + h / 2.0, p + h / 2.0 * k1);
            let k3 = rhs(tk + h / 2.0, p + h / 2.0 * k2);
            let k4 = rhs(tk + h, p + h * k3);
            p += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            tk += h;
        }
        let closed = saturation_pressure_clausius_clapeyron(t_end);
        assert!(
            (closed - p).abs() / p < 1e-10,
            "at {t_end} °C: closed {closed}, RK4 {p}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 500, failure_persistence: Some(Box::new(proptest::test_runner::FileFailurePersistence::WithSource("regressions"))), ..ProptestConfig::default() })]

    /// Eq. 8–9 both ways: T, RH → T_dp → RH returns RH; the dew point never exceeds T, equals it at
    /// 100 %, and rises with RH.
    #[test]
    fn magnus_dew_point_round_trips(t in -40.0f64..50.0, rh in 1.0f64..100.0) {
        let dp = dew_point_magnus(t, rh).unwrap();
        prop_assert!(dp <= t + 1e-9);
        let back = relative_humidity_magnus(t, dp).unwrap();
        prop_assert!((back - rh).abs() < 1e-9 * rh, "{rh} -> {dp} -> {back}");
        prop_assert!(dew_point_magnus(t, (rh + 1.0).min(100.0)).unwrap() >= dp);
        // The vapour form gives the same dew point.
        let via_vapour = dew_point_of(specific_humidity(t, rh));
        prop_assert!((via_vapour - dp).abs() < 1e-9, "{via_vapour} vs {dp}");
    }
}

#[test]
fn dew_point_rejects_impossible_humidity_and_temperature() {
    assert_eq!(dew_point_magnus(20.0, 0.0), Err(PhaseError::Humidity(0.0)));
    assert_eq!(
        dew_point_magnus(20.0, 100.5),
        Err(PhaseError::Humidity(100.5))
    );
    assert!(matches!(
        dew_point_magnus(-300.0, 50.0),
        Err(PhaseError::Temperature(_))
    ));
    assert!(matches!(
        dew_point_magnus(f64::NAN, 50.0),
        Err(PhaseError::Temperature(_))
    ));
    assert!((dew_point_magnus(25.0, 100.0).unwrap() - 25.0).abs() < 1e-12);
}

/// A 2D box of humid air against a conducting window cooled from outside: over 3000 steps vapour +
/// liquid stays at its initial value to round-off while vapour condenses, diffuses and the latent
/// heat warms the glass.
#[test]
fn vapour_plus_liquid_is_conserved_over_a_whole_run() {
    let sc = scene(&window_scene(85.0, "brookshaw"));
    let mut sim = simulation::<2>(&sc, sc.build::<2>());
    let total = |b: &mut dewsph::backend::cpu::CpuBackend<2>| {
        let v: f64 = b.particles().vapour.iter().sum();
        let l: f64 = b.drops().iter().map(|d| d.mass).sum();
        (v, l)
    };
    let (v0, l0) = total(&mut sim.backend);
    for _ in 0..3000 {
        sim.advance().unwrap();
    }
    let (v1, l1) = total(&mut sim.backend);
    let drift = ((v1 + l1) - (v0 + l0)).abs() / (v0 + l0);
    eprintln!(
        "vapour {v0:e} -> {v1:e}, liquid {l0:e} -> {l1:e}, relative drift of the sum {drift:e}"
    );
    assert!(
        l1 > 0.05 * (v0 + l0),
        "the test must condense a real fraction of the vapour ({l1} of {})",
        v0 + l0
    );
    assert!(drift < 1e-13, "vapour + liquid drifted by {drift}");
    assert!(sim.backend.latent_heat_released_j() > 0.0);
}

/// The Fig. 4 window scene (`scenes/window.toml`) at `rh` % with the given humidity scheme.
pub fn window_scene(rh: f64, scheme: &str) -> String {
    include_str!("../scenes/window.toml")
        .replace(
            "relative_humidity_percent = 70.0",
            &format!("relative_humidity_percent = {rh}"),
        )
        .replace("scheme = \"brookshaw\"", &format!("scheme = \"{scheme}\""))
}
