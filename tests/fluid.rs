//! The flow: a hydrostatic column at rest with `p = ρ g depth`, momentum conserved in a closed
//! periodic box, and convection from Eq. 1 and Eq. 2 (a warm blob rises, a cold one sinks).

mod common;

use common::{SplitMix, scene, simulation};
use dewsph::backend::Backend;
use dewsph::particles::{Kind, Vector};

/// A 2D water column 0.2 m wide and 0.4 m deep in a box of three layers of wall particles.
const COLUMN: &str = r#"
version = 1
dimension = 2
[domain]
min_m = [0.0, 0.0]
max_m = [0.2, 0.6]
[particles]
spacing_m = 0.01
smoothing_length_m = 0.013
[time]
steps = 1
output_every_steps = 1
max_time_step_s = 1.0
[air]
density_kg_per_m3 = 1000.0
thermal_conductivity_w_per_m_k = 0.6
heat_capacity_j_per_kg_k = 4180.0
[fluid]
sound_speed_m_per_s = 20.0
kinematic_viscosity_m2_per_s = 1.0e-6
artificial_viscosity = 0.5
gravity_m_per_s2 = [0.0, -9.81]
[[air_block]]
min_m = [0.0, 0.0]
max_m = [0.2, 0.4]
temperature_c = 20.0
relative_humidity_percent = 0.0
[[solid_block]]
min_m = [-0.03, -0.03]
max_m = [0.23, 0.0]
temperature_c = 20.0
density_kg_per_m3 = 1000.0
thermal_conductivity_w_per_m_k = 1.0
heat_capacity_j_per_kg_k = 1000.0
[[solid_block]]
min_m = [-0.03, 0.0]
max_m = [0.0, 0.6]
temperature_c = 20.0
density_kg_per_m3 = 1000.0
thermal_conductivity_w_per_m_k = 1.0
heat_capacity_j_per_kg_k = 1000.0
[[solid_block]]
min_m = [0.2, 0.0]
max_m = [0.23, 0.6]
temperature_c = 20.0
density_kg_per_m3 = 1000.0
thermal_conductivity_w_per_m_k = 1.0
heat_capacity_j_per_kg_k = 1000.0
"#;

/// Hydrostatic column: the particles start compressed to the hydrostatic density of the Tait EOS
/// (so the column starts near equilibrium), run for 1 s (12 acoustic periods `4H/c`), and then must
/// be at rest with the pressure profile `ρ0 g depth`.
///
/// Tolerance: the mean pressure of each 2 cm layer within 5 % of `ρ0 g H` below the top three layers
/// (summation density is deficient at the free surface); below them, the rms speed under 1.5 % and the
/// largest speed under 5 % of `√(gH)` (measured: 2.1 %, 0.9 % and 3.2 %; the speeds are acoustic noise).
#[test]
fn hydrostatic_column_stays_at_rest_with_rho_g_h_pressure() {
    let sc = scene(COLUMN);
    let (rho0, g, c, depth) = (1000.0, 9.81, 20.0, 0.4);
    let b = rho0 * c * c / 7.0;
    let mut p = sc.build::<2>();
    // Rows from the bottom: compress row spacing by the hydrostatic density ratio.
    let rows = 40;
    let mut y_of_row = vec![0.0; rows];
    let mut y = 0.0;
    for r in 0..rows {
        let depth_here = depth - (r as f64 + 0.5) * 0.01;
        let ratio = (1.0 + rho0 * g * depth_here / b).powf(1.0 / 7.0);
        let dy = 0.01 / ratio;
        y_of_row[r] = y + 0.5 * dy;
        y += dy;
    }
    for i in 0..p.len() {
        if p.kind[i] == Kind::Air {
            let r = (p.position[i][1] / 0.01).floor() as usize;
            p.position[i][1] = y_of_row[r];
        }
    }
    let top = y;
    let mut sim = simulation::<2>(&sc, p);
    // Settle for 1 s (12 acoustic periods 4H/c), then average each band's pressure over 0.5 s:
    // weakly compressible SPH keeps acoustic noise of about ±10 % of ρgH at c = 10 √(gH), and the
    // hydrostatic profile is the mean about which it oscillates.
    while sim.time_s < 1.0 {
        sim.advance().expect("hydrostatic run stays finite");
    }
    let band = 0.02;
    let bands = 18; // 0 .. 0.36 m: below the top three layers
    let (mut p_sum, mut y_sum, mut count) =
        (vec![0.0; bands], vec![0.0; bands], vec![0usize; bands]);
    let mut top_sum = 0.0;
    let mut samples = 0usize;
    while sim.time_s < 1.5 {
        sim.advance().expect("hydrostatic run stays finite");
        let parts = sim.backend.particles();
        let surface = (0..parts.len())
            .filter(|&i| parts.kind[i] == Kind::Air)
            .map(|i| parts.position[i][1])
            .fold(f64::MIN, f64::max);
        top_sum += surface + 0.5 * (top - y_of_row[rows - 1]);
        samples += 1;
        for i in 0..parts.len() {
            let b = (parts.position[i][1] / band).floor();
            if parts.kind[i] == Kind::Air && b >= 0.0 && (b as usize) < bands {
                p_sum[b as usize] += parts.pressure[i];
                y_sum[b as usize] += parts.position[i][1];
                count[b as usize] += 1;
            }
        }
    }
    let top = top_sum / samples as f64;
    let scale = rho0 * g * depth;
    let mut worst: f64 = 0.0;
    for b in 0..bands {
        let (mean_p, mean_y) = (p_sum[b] / count[b] as f64, y_sum[b] / count[b] as f64);
        let expected = rho0 * g * (top - mean_y);
        worst = worst.max((mean_p - expected).abs() / scale);
    }
    let parts = sim.backend.particles();
    let air: Vec<usize> = (0..parts.len())
        .filter(|&i| parts.kind[i] == Kind::Air)
        .collect();
    // Speeds below the top three layers (the free surface's particles jostle: its pressure is
    // clamped at zero, and it is not what this test is about).
    let interior: Vec<usize> = air
        .iter()
        .copied()
        .filter(|&i| parts.position[i][1] < top - 0.03)
        .collect();
    let vmax = interior
        .iter()
        .map(|&i| parts.velocity[i].norm())
        .fold(0.0, f64::max);
    let vrms = (interior
        .iter()
        .map(|&i| parts.velocity[i].norm_squared())
        .sum::<f64>()
        / interior.len() as f64)
        .sqrt();
    let fastest = air
        .iter()
        .copied()
        .max_by(|&a, &b| {
            parts.velocity[a]
                .norm()
                .total_cmp(&parts.velocity[b].norm())
        })
        .unwrap();
    let vref = (g * depth).sqrt();
    eprintln!(
        "hydrostatic: worst layer pressure error {worst:.4} of ρgH; below the surface max speed {:.4} and rms {:.4} of √(gH); fastest particle at {:?} with {:.4} m/s",
        vmax / vref,
        vrms / vref,
        parts.position[fastest],
        parts.velocity[fastest].norm()
    );
    assert!(
        worst < 0.05,
        "layer pressure differs from ρ g depth by {worst} of ρgH"
    );
    assert!(
        vrms < 0.015 * vref,
        "column not at rest: rms speed {vrms} m/s"
    );
    assert!(
        vmax < 0.05 * vref,
        "column not at rest: max speed {vmax} m/s below the surface"
    );
}

const PERIODIC_BOX: &str = r#"
version = 1
dimension = 2
[domain]
min_m = [0.0, 0.0]
max_m = [0.2, 0.2]
periodic = [true, true]
[particles]
spacing_m = 0.01
smoothing_length_m = 0.013
[time]
steps = 1
output_every_steps = 1
max_time_step_s = 1.0
[air]
density_kg_per_m3 = 1.2
thermal_conductivity_w_per_m_k = 0.0262
heat_capacity_j_per_kg_k = 1005.0
[fluid]
sound_speed_m_per_s = 5.0
kinematic_viscosity_m2_per_s = 1.0e-3
artificial_viscosity = 0.1
gravity_m_per_s2 = [0.0, 0.0]
[convection]
density_coefficient_per_c = 0.005
buoyancy_coefficient_m_c_per_s2 = 0.0
max_temperature_c = 100.0
[[air_block]]
min_m = [0.0, 0.0]
max_m = [0.2, 0.2]
temperature_c = 20.0
relative_humidity_percent = 50.0
"#;

/// With no walls, no gravity and no Eq. 2 force, every pair force is antisymmetric, so the total
/// momentum must stay at its initial value to round-off over 300 steps, with random velocities and
/// random temperatures (Eq. 1 gives each particle its own rest density).
#[test]
fn momentum_is_conserved_in_a_closed_periodic_box() {
    let sc = scene(PERIODIC_BOX);
    let mut p = sc.build::<2>();
    let mut rng = SplitMix(42);
    for i in 0..p.len() {
        p.velocity[i] = Vector::<2>::new(0.3 * rng.symmetric(), 0.3 * rng.symmetric());
        p.temperature[i] = 20.0 + 15.0 * rng.symmetric();
    }
    let momentum = |p: &dewsph::particles::Particles<2>| {
        (0..p.len()).fold((Vector::<2>::zeros(), 0.0), |(m, s), i| {
            (
                m + p.velocity[i] * p.mass[i],
                s + p.mass[i] * p.velocity[i].norm(),
            )
        })
    };
    let (m0, scale) = momentum(&p);
    let mut sim = simulation::<2>(&sc, p);
    for _ in 0..300 {
        sim.advance().unwrap();
    }
    let (m1, _) = momentum(sim.backend.particles());
    let drift = (m1 - m0).norm() / scale;
    eprintln!("momentum drift after 300 steps: {drift:e} of Σ m|v|");
    assert!(drift < 1e-12, "momentum drifted by {drift} of Σ m|v|");
    // The test is not vacuous: the flow changed.
    let ke_changed = sim
        .backend
        .particles()
        .velocity
        .iter()
        .zip(&momentum_probe(&sc))
        .any(|(a, b)| (a - b).norm() > 1e-3);
    assert!(ke_changed);
}

fn momentum_probe(sc: &dewsph::scene::Scene) -> Vec<Vector<2>> {
    let mut rng = SplitMix(42);
    (0..sc.build::<2>().len())
        .map(|_| {
            let v = Vector::<2>::new(0.3 * rng.symmetric(), 0.3 * rng.symmetric());
            rng.symmetric();
            v
        })
        .collect()
}

/// Convection: in a closed 2D box of air at 20 °C, a disc at 50 °C rises and a disc at -10 °C sinks
/// under Eq. 1 (through the EOS) and Eq. 2 (the buoyancy force). No heat pass, so each blob keeps
/// its temperature and can be followed.
#[test]
fn warm_blob_rises_and_cold_blob_sinks() {
    let text = format!(
        "{}\n[[solid_block]]\nmin_m = [-0.03, -0.03]\nmax_m = [0.33, 0.0]\ntemperature_c = 20.0\ndensity_kg_per_m3 = 1000.0\nthermal_conductivity_w_per_m_k = 1.0\nheat_capacity_j_per_kg_k = 1000.0\n[[solid_block]]\nmin_m = [-0.03, 0.3]\nmax_m = [0.33, 0.33]\ntemperature_c = 20.0\ndensity_kg_per_m3 = 1000.0\nthermal_conductivity_w_per_m_k = 1.0\nheat_capacity_j_per_kg_k = 1000.0\n",
        PERIODIC_BOX
            .replace("periodic = [true, true]", "periodic = [true, false]")
            .replace("max_m = [0.2, 0.2]", "max_m = [0.3, 0.3]")
            .replace(
                "gravity_m_per_s2 = [0.0, 0.0]",
                "gravity_m_per_s2 = [0.0, -9.81]"
            )
            .replace(
                "buoyancy_coefficient_m_c_per_s2 = 0.0",
                "buoyancy_coefficient_m_c_per_s2 = 20.0"
            )
    );
    let sc = scene(&text);
    let mut p = sc.build::<2>();
    let warm_c = Vector::<2>::new(0.08, 0.15);
    let cold_c = Vector::<2>::new(0.22, 0.15);
    let mut warm = Vec::new();
    let mut cold = Vec::new();
    for i in 0..p.len() {
        if p.kind[i] != Kind::Air {
            continue;
        }
        if (p.position[i] - warm_c).norm() < 0.04 {
            p.temperature[i] = 50.0;
            warm.push(p.id[i]);
        } else if (p.position[i] - cold_c).norm() < 0.04 {
            p.temperature[i] = -10.0;
            cold.push(p.id[i]);
        }
    }
    let mean_height = |p: &dewsph::particles::Particles<2>, ids: &[u32]| {
        let sel: Vec<usize> = (0..p.len()).filter(|&i| ids.contains(&p.id[i])).collect();
        sel.iter().map(|&i| p.position[i][1]).sum::<f64>() / sel.len() as f64
    };
    let mut sim = simulation::<2>(&sc, p);
    let (w0, c0) = (
        mean_height(sim.backend.particles(), &warm),
        mean_height(sim.backend.particles(), &cold),
    );
    while sim.time_s < 0.5 {
        sim.advance().unwrap();
    }
    let (w1, c1) = (
        mean_height(sim.backend.particles(), &warm),
        mean_height(sim.backend.particles(), &cold),
    );
    eprintln!("warm blob: {w0:.4} -> {w1:.4} m, cold blob: {c0:.4} -> {c1:.4} m");
    assert!(
        w1 > w0 + 0.01,
        "warm blob did not rise by 1 cm: {w0} -> {w1}"
    );
    assert!(
        c1 < c0 - 0.01,
        "cold blob did not sink by 1 cm: {c0} -> {c1}"
    );
}
