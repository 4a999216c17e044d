//! The flow's energy: walls that do no work, air at rest that stays at rest, and a default scene
//! whose kinetic energy stays below what buoyancy can supply.
//!
//! Walls are fixed fluid particles with summation density, so the pressure forces are the
//! gradient of one energy `E = Σ m u(ρ)` over air and walls, with `u' = p/ρ²` (Tait:
//! `u(ρ) = B [(ρ^{γ-1} − ρ0^{γ-1}) / ((γ-1) ρ0^γ) + 1/ρ − 1/ρ0] + p_bg (1/ρ0 − 1/ρ)` with the
//! background pressure `p_bg`, while the walls' pressure is above their clamp at 0). Without viscosity, `KE + E` is then conserved up to the integrator's error, which
//! is what the first test measures; the mirrored-pressure walls used before gave no such energy and
//! pumped kinetic energy into air at rest.

mod common;

use common::{SplitMix, scene, simulation};
use dewsph::backend::Backend;
use dewsph::particles::{Kind, Vector};

/// A closed 2D box of air (16 × 16 particles, three layers of wall on every side), no gravity.
const BOX: &str = r#"
version = 1
dimension = 2
[domain]
min_m = [-0.03, -0.03]
max_m = [0.19, 0.19]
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
sound_speed_m_per_s = 10.0
kinematic_viscosity_m2_per_s = 0.0
gravity_m_per_s2 = [0.0, 0.0]
[[air_block]]
min_m = [0.0, 0.0]
max_m = [0.16, 0.16]
temperature_c = 0.0
relative_humidity_percent = 0.0
[[solid_block]]
min_m = [-0.03, -0.03]
max_m = [0.19, 0.0]
temperature_c = 0.0
density_kg_per_m3 = 2500.0
thermal_conductivity_w_per_m_k = 1.0
heat_capacity_j_per_kg_k = 840.0
[[solid_block]]
min_m = [-0.03, 0.16]
max_m = [0.19, 0.19]
temperature_c = 0.0
density_kg_per_m3 = 2500.0
thermal_conductivity_w_per_m_k = 1.0
heat_capacity_j_per_kg_k = 840.0
[[solid_block]]
min_m = [-0.03, 0.0]
max_m = [0.0, 0.16]
temperature_c = 0.0
density_kg_per_m3 = 2500.0
thermal_conductivity_w_per_m_k = 1.0
heat_capacity_j_per_kg_k = 840.0
[[solid_block]]
min_m = [0.16, 0.0]
max_m = [0.19, 0.16]
temperature_c = 0.0
density_kg_per_m3 = 2500.0
thermal_conductivity_w_per_m_k = 1.0
heat_capacity_j_per_kg_k = 840.0
"#;

/// Tait's internal energy per unit mass at `rho` against `rest`, with the background pressure
/// `p_bg`, written out here.
fn internal_energy(rho: f64, rest: f64, c: f64, gamma: f64, p_bg: f64) -> f64 {
    let b = rest * c * c / gamma;
    b * ((rho.powf(gamma - 1.0) - rest.powf(gamma - 1.0)) / ((gamma - 1.0) * rest.powf(gamma))
        + 1.0 / rho
        - 1.0 / rest)
        + p_bg * (1.0 / rest - 1.0 / rho)
}

/// Without viscosity the pressure forces conserve `KE + Σ m u(ρ)` (walls included). Air in the
/// closed box starts with random velocities of up to 2 % of `c` and runs 0.2 s (about 10 acoustic
/// crossings) at a fixed step, where symplectic Euler keeps the energy within `O(dt)` of its
/// start, without drift. So the largest departure must be small and halve with the step: measured
/// 1.7 % and 0.90 % of the initial kinetic energy at dt = 2e-4 s and 1e-4 s, an observed order of
/// 0.94; the bounds are 2.5 % at the coarser step and an order between 0.8 and 1.2. The
/// mirrored-pressure walls (`p_b = p_i`, no wall energy) fail it: they are not the gradient of any
/// energy, and the departure grows instead of converging.
#[test]
fn walls_and_air_conserve_kinetic_plus_internal_energy_without_viscosity() {
    let departure = |dt: f64, p_bg: f64| {
        let text = BOX
            .replace("max_time_step_s = 1.0", &format!("max_time_step_s = {dt}"))
            .replace(
                "gravity_m_per_s2 = [0.0, 0.0]",
                &format!("gravity_m_per_s2 = [0.0, 0.0]\nbackground_pressure_pa = {p_bg:?}"),
            );
        let sc = scene(&text);
        let mut p = sc.build::<2>();
        let mut rng = SplitMix(7);
        for i in 0..p.len() {
            if p.kind[i] == Kind::Air {
                p.velocity[i] = Vector::<2>::new(rng.symmetric(), rng.symmetric()) * 0.2;
            }
        }
        let mut sim = simulation::<2>(&sc, p);
        let (c, gamma, rest) = (10.0, 7.0, 1.2);
        assert_eq!(sc.fluid.as_ref().unwrap().background_pressure, p_bg);
        let v = sc.lattice_volume();
        let energy =
            |sim: &mut dewsph::pipeline::Simulation<2, dewsph::backend::cpu::CpuBackend<2>>| {
                let wall = sim.backend.wall_state().clone();
                let p = sim.backend.particles();
                let mut ke = 0.0;
                let mut internal = 0.0;
                for i in 0..p.len() {
                    if p.kind[i] == Kind::Air {
                        ke += 0.5 * p.mass[i] * p.velocity[i].norm_squared();
                        internal += p.mass[i] * internal_energy(p.density[i], rest, c, gamma, p_bg);
                    } else if wall.pressure[i] > 0.0 {
                        // Walls with air in reach, above their clamp (those without air are at
                        // a constant state).
                        let (rho_b, rest_b) = (wall.density[i], wall.rest_density[i]);
                        let m = rest_b * v;
                        internal += m * internal_energy(rho_b, rest_b, c, gamma, p_bg);
                    }
                }
                (ke, internal)
            };
        let (ke0, u0) = energy(&mut sim);
        let (mut worst, mut moved) = (0.0f64, 0.0f64);
        while sim.time_s < 0.2 - 1e-12 {
            let info = sim.advance().unwrap();
            assert_eq!(info.dt_s, dt, "the step must be the fixed one");
            let (ke, u) = energy(&mut sim);
            worst = worst.max((ke + u - ke0 - u0).abs());
            moved = moved.max((ke - ke0).abs());
        }
        // Not vacuous: kinetic and internal energy did exchange.
        assert!(moved > 0.1 * ke0, "KE hardly changed: {moved}");
        worst / ke0
    };
    // Without a background pressure (the default) and with 5.2 Pa, the tension of this air at a
    // 5 % density deficit, whose `p_bg (1/ρ0 − 1/ρ)` the energy must carry.
    for p_bg in [0.0, 5.2] {
        let (coarse, fine) = (departure(2e-4, p_bg), departure(1e-4, p_bg));
        let order = (coarse / fine).log2();
        eprintln!(
            "p_bg {p_bg} Pa: energy departure {coarse:.3e} and {fine:.3e} of KE0; observed order {order:.2}"
        );
        assert!(coarse < 0.025, "energy changed by {coarse} of KE0");
        assert!((0.8..1.2).contains(&order), "observed order {order}");
    }
}

/// The default scene with the mirror at the air's 25 °C: nothing drives a flow, so after the
/// start-up the air's speeds must decay, not grow. Measured: the largest kinetic energy over steps
/// 1–300 is 5.7e-10 J and over 301–600 3.5e-10 J; with the mirrored-pressure walls it grew by
/// orders of magnitude in a few hundred steps. Bounds: the second window's maximum below the
/// first's, and every value below 1e-9 J (an rms speed of 1.5 mm/s in the 0.9 g of air; the
/// convection of the real scene reaches 4e-6 J).
#[test]
fn air_at_rest_in_the_default_scene_stays_at_rest() {
    let text = dewsph::scene::DEFAULT_SCENE.replace("temperature_c = 5.0", "temperature_c = 25.0");
    let sc = scene(&text);
    assert!(!sc.has_temperature_differences());
    let mut sim = simulation::<3>(&sc, sc.build::<3>());
    let ke = |sim: &mut dewsph::pipeline::Simulation<3, dewsph::backend::cpu::CpuBackend<3>>| {
        let p = sim.backend.particles();
        (0..p.len())
            .filter(|&i| p.kind[i] == Kind::Air)
            .map(|i| 0.5 * p.mass[i] * p.velocity[i].norm_squared())
            .sum::<f64>()
    };
    let (mut first, mut second) = (0.0f64, 0.0f64);
    for step in 1..=600 {
        sim.advance().unwrap();
        let e = ke(&mut sim);
        if step <= 300 {
            first = first.max(e);
        } else {
            second = second.max(e);
        }
    }
    eprintln!("air at rest: max KE {first:.3e} J over steps 1-300, {second:.3e} J over 301-600");
    assert!(first < 1e-9 && second < 1e-9, "KE {first}, {second}");
    assert!(second < first, "KE grew: {first} -> {second}");
}

/// The default scene's flow is driven by the cold mirror: its kinetic energy must stay below what
/// buoyancy can supply, `½ M_air g β ΔT H` (M_air the air's mass, β at the Boussinesq reference, ΔT
/// the scene's 20 K, H = 12 cm), and stop growing once convection is established: the largest value
/// over steps 1500–2000 no more than 1.5 times that over 1000–1500 (measured: 1.25; the largest
/// value 3.7e-6 J against the bound's 4.8e-5 J). The long run
/// (10⁵ steps) is `.ci/soak`'s.
#[test]
fn the_default_scenes_kinetic_energy_stays_below_what_buoyancy_supplies() {
    let sc = dewsph::scene::Scene::default_scene();
    let n = sc.flow_numbers().unwrap();
    let mut sim = simulation::<3>(&sc, sc.build::<3>());
    let air_mass: f64 = {
        let p = sim.backend.particles();
        (0..p.len())
            .filter(|&i| p.kind[i] == Kind::Air)
            .map(|i| p.mass[i])
            .sum()
    };
    let bound = 0.5 * air_mass * 9.81 * n.beta_per_k * n.delta_t_k * n.height_m;
    let (mut early, mut late, mut worst) = (0.0f64, 0.0f64, 0.0f64);
    for step in 1..=2000 {
        sim.advance().unwrap();
        let p = sim.backend.particles();
        let e: f64 = (0..p.len())
            .filter(|&i| p.kind[i] == Kind::Air)
            .map(|i| 0.5 * p.mass[i] * p.velocity[i].norm_squared())
            .sum();
        worst = worst.max(e);
        if (1000..1500).contains(&step) {
            early = early.max(e);
        } else if step >= 1500 {
            late = late.max(e);
        }
    }
    eprintln!(
        "default scene: KE max {worst:.3e} J, buoyancy bound {bound:.3e} J; windows {early:.3e} -> {late:.3e}"
    );
    assert!(worst < bound, "KE {worst} above the buoyancy bound {bound}");
    assert!(
        early > 0.0 && late <= 1.5 * early,
        "KE still growing: {early} -> {late}"
    );
}

/// The compressibility guard: air started at up to 0.35 of the sound speed (the rule waived) stops
/// the run at step 1 naming the fastest particle and the Mach number (just past the 0.3 threshold,
/// so a threshold twice as lax would let it run); with `on_compressibility_violation =
/// "warn"` it runs on. Air started 10 % denser than its rest density stops it on the density
/// variation, naming the densest particle.
#[test]
fn the_guard_stops_a_run_past_its_mach_number_or_density_variation() {
    use dewsph::pipeline::RunError;
    let fast = BOX.replace(
        "gravity_m_per_s2 = [0.0, 0.0]",
        "gravity_m_per_s2 = [0.0, 0.0]\nwaive_sound_speed_rule = \"testing the guard\"",
    );
    let start = |text: &str, speed: f64, squeeze: f64| {
        let sc = scene(text);
        let mut p = sc.build::<2>();
        let mut rng = SplitMix(3);
        for i in 0..p.len() {
            if p.kind[i] == Kind::Air {
                p.velocity[i] = Vector::<2>::new(rng.symmetric(), rng.symmetric()) * speed;
                p.mass[i] *= squeeze;
            }
        }
        simulation::<2>(&sc, p)
    };
    let mut sim = start(&fast, 2.5, 1.0);
    let first = sim.advance();
    let message = first
        .as_ref()
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    match first {
        Err(RunError::Compressibility {
            step,
            particle,
            quantity,
            value,
            limit,
            key,
            implicit,
            spread,
        }) => {
            assert_eq!((step, key, limit), (1, "fluid.max_mach_number", 0.3));
            assert!(!implicit && !spread);
            assert!(
                message.contains("weakly compressible")
                    && message.contains("raise fluid.sound_speed_m_per_s"),
                "{message}"
            );
            assert!(quantity.starts_with("Mach number"), "{quantity}");
            let p = sim.backend.particles();
            let fastest = (0..p.len())
                .filter(|&i| p.kind[i] == Kind::Air)
                .max_by(|&a, &b| p.velocity[a].norm().total_cmp(&p.velocity[b].norm()))
                .unwrap();
            assert_eq!(particle, p.id[fastest]);
            assert!(
                (value - p.velocity[fastest].norm() / 10.0).abs() < 1e-12,
                "{value}"
            );
        }
        other => panic!("expected a Mach stop, got {other:?}"),
    }
    let warned = fast.replace(
        "waive_sound_speed_rule",
        "on_compressibility_violation = \"warn\"\nwaive_sound_speed_rule",
    );
    let mut sim = start(&warned, 2.5, 1.0);
    for _ in 0..5 {
        sim.advance().expect("a warning does not stop the run");
    }
    let mut sim = start(BOX, 0.0, 1.1);
    match sim.advance() {
        Err(RunError::Compressibility {
            step,
            quantity,
            key,
            value,
            ..
        }) => {
            assert_eq!((step, key), (1, "fluid.max_density_variation"));
            assert!(quantity.starts_with("density variation"), "{quantity}");
            assert!(value > 0.05 && value < 0.2, "{value}");
        }
        other => panic!("expected a density stop, got {other:?}"),
    }
}
