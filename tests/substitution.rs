//! The parts of the ambient substitution a flowing, humid scene adds (`physics::substitution`):
//! the layer's pressure against the air at the open face, and its vapour exchange, each against an
//! independent expectation. (The heat part and the density part are validated in the convergence
//! suite's room, `convergence/heat_substitution_room.rs`.)

mod common;

use common::scene;
use dewsph::backend::Backend;
use dewsph::backend::cpu::CpuBackend;
use dewsph::particles::Kind;
use dewsph::pipeline::Simulation;
use dewsph::run::cpu_config;
use dewsph::scene::Scene;

const MIRROR_AMBIENT: &str = include_str!("../scenes/mirror_ambient.toml");

/// The shipped substituted mirror with every temperature at 25 °C (the Boussinesq reference and
/// `T_env`: no body force on air at rest) and a background pressure of 0.83 Pa.
fn uniform_under_pressure() -> Scene {
    scene(
        &MIRROR_AMBIENT
            .replace("temperature_c = 5.0", "temperature_c = 25.0")
            .replace(
                "reference_temperature_c = 25.0",
                "reference_temperature_c = 25.0\nbackground_pressure_pa = 0.83",
            ),
    )
}

/// The largest pressure acceleration of an air particle within `2h` of the open face after one neighbour,
/// density and force pass, over the one-sided push `p_bg / (ρ Δx)`.
fn push_at_the_face(sc: &Scene, cfg: dewsph::backend::cpu::CpuConfig<3>) -> f64 {
    let f = sc.fluid.as_ref().unwrap();
    let scale = f.background_pressure / (sc.air_density * sc.spacing);
    let mut sim = Simulation::new(sc, CpuBackend::new(cfg, sc.build::<3>()));
    sim.backend.neighbors(false);
    sim.backend.density(0.0);
    sim.backend.forces();
    let face = sc.ambient.as_ref().unwrap().high_max[0];
    let p = sim.backend.particles().clone();
    let a = sim.backend.accelerations();
    let near: Vec<usize> = (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Air && face - p.position[i][0] < 2.0 * sc.smoothing_length)
        .collect();
    assert!(near.len() > 100, "{} particles at the face", near.len());
    // Eq. 2's uniform push on air at 25 °C is not the face's: taken off.
    let body = cpu_config::<3>(sc).momentum;
    near.iter()
        .map(|&i| (a[i] - body.body_acceleration(p.temperature[i])).norm())
        .fold(0.0, f64::max)
        / scale
}

/// Air at rest at the background pressure next to the open face: its real neighbours push it out
/// through the face (there are none beyond it), by about `p_bg / (ρ Δx)`; the layer's partners, at
/// the same pressure and (through the density part) the same density, push back exactly.
/// Measured: 1.0e-14 of the one-sided push with the layer's pressure, 1.69 without; bounds 1e-9
/// and 0.1.
#[test]
fn air_at_rest_at_an_open_face_under_a_background_pressure_feels_no_force() {
    let sc = uniform_under_pressure();
    let with = push_at_the_face(&sc, cpu_config::<3>(&sc));
    let without = push_at_the_face(&sc.clone(), {
        // The same particles without the layer: the open face is then a free surface.
        let mut cfg = cpu_config::<3>(&sc);
        cfg.ambient = None;
        cfg
    });
    eprintln!("push at the open face: {with:.2e} with the layer, {without:.2e} without");
    assert!(
        with < 1e-9,
        "air at rest at the open face pushed by {with:e}"
    );
    assert!(
        without > 0.1,
        "without the layer the push is only {without:e}"
    );
}

/// The vapour exchange is the heat term's twin: in a static humid scene whose air starts uniform
/// (so the air–air exchanges vanish), with the layer at `q_env` and `T_env`, the diffusivity equal
/// to the heat diffusivity and `k̄ = k`, every particle's `dq/dt / (q_env − q)` equals its
/// `dT/dt / (T_env − T)`. The heat term is validated against a full domain in the convergence
/// suite. Measured: equal to 6.7e-16 relative; bound 1e-12.
#[test]
fn the_ambient_vapour_exchange_is_the_heat_terms_twin() {
    let alpha = 2.62 / (1.2 * 1005.0);
    let text = format!(
        r#"
version = 1
dimension = 2
[domain]
min_m = [0.0, 0.0]
max_m = [0.2, 0.06]
periodic = [false, true]
[particles]
spacing_m = 0.005
smoothing_length_m = 0.0065
[time]
steps = 1
output_every_steps = 1
max_time_step_s = 0.001
[air]
density_kg_per_m3 = 1.2
thermal_conductivity_w_per_m_k = 2.62
heat_capacity_j_per_kg_k = 1005.0
[heat]
scheme = "cleary_monaghan"
[humidity]
scheme = "brookshaw"
diffusivity_m2_per_s = {alpha}
condensation = false
[ambient]
temperature_c = 25.0
conductivity_w_per_m_k = 2.62
relative_humidity_percent = 70.0
high_region_min_m = [0.0, 0.0]
high_region_max_m = [0.1, 0.06]
[[air_block]]
min_m = [0.0, 0.0]
max_m = [0.2, 0.06]
temperature_c = 15.0
relative_humidity_percent = 20.0
"#
    );
    let sc = scene(&text);
    let q_env = sc
        .ambient
        .as_ref()
        .unwrap()
        .model
        .specific_humidity
        .unwrap();
    let mut sim = Simulation::new(&sc, CpuBackend::new(cpu_config::<2>(&sc), sc.build::<2>()));
    sim.backend.neighbors(false);
    sim.backend.density(0.0);
    sim.backend.heat(0.0);
    sim.backend.humidity();
    let p = sim.backend.particles().clone();
    let (heat, vapour) = (sim.backend.heat_rates(), sim.backend.vapour_rates());
    let (mut coupled, mut worst) = (0, 0.0f64);
    for i in (0..p.len()).filter(|&i| p.kind[i] == Kind::Air) {
        let q = p.vapour[i] / p.mass[i];
        let per_t = heat[i] / (25.0 - p.temperature[i]);
        let per_q = vapour[i] / p.mass[i] / (q_env - q);
        assert!(
            (per_q - per_t).abs() <= 1e-12 * per_t.abs().max(1e-300),
            "particle {i}: dq/dt per unit difference {per_q:e}, dT/dt per unit difference {per_t:e}"
        );
        if per_t > 0.0 {
            coupled += 1;
            worst = worst.max((per_q / per_t - 1.0).abs());
        }
    }
    eprintln!("vapour exchange against the heat term: {worst:.1e} relative");
    // Two columns of twelve reach the layer (h = 1.3 Δx).
    assert!(
        coupled >= 24,
        "only {coupled} particles exchange with the ambient"
    );
}

/// An air particle beside the open face of the substituted mirror, with the layer points within
/// its support made into air particles at the layer's state: the brute-force "full domain" the
/// pressure and vapour parts must reproduce, through the air–air operators of
/// `physics::fluid::momentum` and `physics::humidity::vapour_rate`. The particle's density differs
/// from the layer's (1.25 against 1.2 kg/m³) and so do its pressure and humidity, so that neither
/// part can pass by the rest state alone.
struct Oracle {
    position: Vec<dewsph::particles::Vector<3>>,
    mass: Vec<f64>,
    density: Vec<f64>,
    kernel: dewsph::kernel::Kernel<3>,
    domain: dewsph::domain::Domain<3>,
    gradient: dewsph::particles::Vector<3>,
    coupling: f64,
    rest: f64,
}

impl Oracle {
    fn neighbors(&self) -> dewsph::neighbor::NeighborList {
        dewsph::neighbor::brute_force(&self.position, &self.domain, self.kernel.support_radius())
    }

    fn neighborhood<'a>(
        &'a self,
        nbrs: &'a dewsph::neighbor::NeighborList,
    ) -> dewsph::physics::Neighborhood<'a, 3> {
        dewsph::physics::Neighborhood {
            position: &self.position,
            neighbors: nbrs,
            kernel: &self.kernel,
            domain: &self.domain,
        }
    }
}

fn oracle() -> Oracle {
    use dewsph::particles::Vector;
    let sc = scene(MIRROR_AMBIENT);
    let cfg = cpu_config::<3>(&sc);
    let (_, layer) = cfg.ambient.clone().unwrap();
    let kernel = cfg.kernel;
    let rest = cfg.momentum.rest_density_at(25.0);
    // The particle half a spacing inside the face, mid-height, with the layer points it reaches.
    let x = Vector::<3>::new(0.055, 0.025, 0.065);
    let (points, volume) = layer.points();
    let near: Vec<Vector<3>> = points
        .iter()
        .copied()
        .filter(|y| (x - y).norm() < kernel.support_radius())
        .collect();
    assert!(near.len() > 20, "{} layer points in reach", near.len());
    let mut position = vec![x];
    position.extend(&near);
    let n = position.len();
    let mut mass = vec![1.25 * volume];
    mass.extend(std::iter::repeat_n(rest * volume, n - 1));
    let mut density = vec![1.25];
    density.extend(std::iter::repeat_n(rest, n - 1));
    Oracle {
        gradient: layer.gradient_sum(&x, &kernel),
        coupling: layer.coupling(&x, &kernel),
        position,
        mass,
        density,
        kernel,
        domain: dewsph::domain::Domain::open(
            Vector::<3>::new(-1.0, -1.0, -1.0),
            Vector::<3>::new(1.0, 1.0, 1.0),
        ),
        rest,
    }
}

/// The pressure part against the symmetric pressure force of air particles standing where the
/// layer's points are: equal to 1e-12 relative (measured 2e-17).
#[test]
fn the_layers_pressure_is_the_full_domains_pressure_force() {
    use dewsph::physics::fluid::{WallState, momentum};
    let o = oracle();
    let n = o.position.len();
    let nbrs = o.neighbors();
    let nb = o.neighborhood(&nbrs);
    let sc = scene(MIRROR_AMBIENT);
    let mut params = cpu_config::<3>(&sc).momentum;
    params.viscosity = 0.0;
    params.artificial_viscosity = 0.0;
    let (p_i, p_env) = (3.0, 0.5);
    let mut pressure = vec![p_i];
    pressure.extend(std::iter::repeat_n(p_env, n - 1));
    let mut acc = vec![dewsph::particles::Vector::<3>::zeros(); n];
    momentum(
        &nb,
        &vec![Kind::Air; n],
        &o.mass,
        &o.density,
        Some(&pressure),
        &vec![dewsph::particles::Vector::<3>::zeros(); n],
        &vec![25.0; n],
        &WallState::default(),
        &params,
        &mut acc,
    );
    let full = acc[0] - params.body_acceleration(25.0);
    let part = dewsph::physics::substitution::pressure_acceleration(
        &o.gradient,
        o.density[0],
        p_i,
        o.rest,
        p_env,
    );
    let rel = (full - part).norm() / full.norm();
    eprintln!(
        "layer pressure against the full domain's: {rel:.1e} relative ({:.3e} m/s²)",
        full.norm()
    );
    assert!(
        full.norm() > 1.0 && rel < 1e-12,
        "full {full:?}, layer {part:?}"
    );
}

/// The vapour part against Brookshaw's air–air exchange with air particles standing where the
/// layer's points are, at `q_env` and the layer's density: equal to 1e-12 relative (measured
/// 2.2e-16).
#[test]
fn the_layers_vapour_exchange_is_the_full_domains_diffusion() {
    use dewsph::physics::humidity::{HumidityScheme, vapour_rate};
    let o = oracle();
    let n = o.position.len();
    let nbrs = o.neighbors();
    let nb = o.neighborhood(&nbrs);
    let (q_i, q_env, d) = (0.004, 0.014, 2.5e-3);
    let mut vapour = vec![q_i * o.mass[0]];
    vapour.extend(o.mass[1..].iter().map(|m| q_env * m));
    let mut rate = vec![0.0; n];
    vapour_rate(
        HumidityScheme::Brookshaw,
        &nb,
        &vec![Kind::Air; n],
        &o.mass,
        &o.density,
        &vapour,
        d,
        &[],
        &mut rate,
    );
    let (part, _) = dewsph::physics::substitution::vapour_exchange(
        o.coupling,
        d,
        o.mass[0],
        o.density[0],
        q_i,
        o.rest,
        q_env,
    );
    let rel = (rate[0] - part).abs() / rate[0].abs();
    eprintln!("layer vapour exchange against the full domain's: {rel:.1e} relative");
    assert!(
        rate[0] > 0.0 && rel < 1e-12,
        "full {}, layer {part}",
        rate[0]
    );
}

/// A face of the high region opens only where low-region air lies beyond it: the shipped scene's
/// one face at x = 6 cm (the others lie on the domain's bounds or span its periodic axis), and none
/// when the air block ends at the region (nothing beyond to substitute: no silent lid).
#[test]
fn a_face_opens_only_onto_low_region_air() {
    let faces = |text: &str| {
        let (_, layer) = scene(text).ambient_layer::<3>().unwrap();
        layer.open_faces().to_vec()
    };
    let shipped = faces(MIRROR_AMBIENT);
    assert_eq!(shipped.len(), 1, "{shipped:?}");
    assert_eq!(
        (shipped[0].axis, shipped[0].coordinate, shipped[0].inward),
        (0, 0.06, -1.0)
    );
    let ended = MIRROR_AMBIENT.replacen(
        "max_m = [0.12, 0.06, 0.12]\ntemperature_c = 25.0",
        "max_m = [0.06, 0.06, 0.12]\ntemperature_c = 25.0",
        1,
    );
    assert_ne!(ended, MIRROR_AMBIENT);
    assert!(faces(&ended).is_empty(), "{:?}", faces(&ended));
}
