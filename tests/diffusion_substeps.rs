//! A step's conduction and vapour diffusion in sub-steps (`time.max_diffusion_substeps`,
//! [`dewsph::pipeline::timestep::diffusion_substeps`]): the limits it stretches and the count it
//! takes; a still bar in sub-steps against the same bar in steps of the sub-step; and a flowing
//! box under the implicit solver whose step the sub-steps free from the diffusion: the books
//! close, the bits do not depend on the thread count, and the splitting converges at first order.

mod common;

use common::{scene, simulation, with_threads};
use dewsph::backend::{Backend, Rates};
use dewsph::pipeline::timestep::{self, DtLimit, Limits};
use dewsph::pipeline::{Pass, Simulation};

/// With `K` sub-steps the conduction and diffusion limits are `K` times `0.9/S`, and a step of
/// `dt` takes `⌈dt S_max/0.9⌉` of them (the stiffer of the two operators that run), at most `K`.
#[test]
fn the_diffusion_limits_stretch_by_the_substeps_and_a_step_takes_the_fewest_that_fit() {
    let limits = Limits {
        smoothing_length: 0.01,
        max_step: 1.0,
        sound_speed: None,
        viscosity: Some(1e-4),
        conduction: true,
        diffusion: true,
        diffusion_substeps: 4,
    };
    // Viscous 0.125·1e-4/1e-4 = 0.125 s; conduction 4·0.9/100 = 0.036 s; diffusion 4·0.9/50.
    let rates = Rates {
        max_speed: 0.0,
        max_acceleration: 0.0,
        conduction_stiffness: 100.0,
        diffusion_stiffness: 50.0,
    };
    let (dt, limit) = timestep::choose(&limits, &rates);
    assert_eq!(limit, DtLimit::Conduction);
    approx::assert_relative_eq!(dt, 0.036, max_relative = 1e-15);
    assert_eq!(timestep::diffusion_substeps(&limits, &rates, dt), 4);
    // 0.02·100/0.9 = 2.2: three sub-steps; 0.009·100/0.9 = 1: one.
    assert_eq!(timestep::diffusion_substeps(&limits, &rates, 0.02), 3);
    assert_eq!(timestep::diffusion_substeps(&limits, &rates, 0.009), 1);
    // The stiffer operator sets the count: 0.02·300/0.9 = 6.7, at most 4.
    let wet = Rates {
        diffusion_stiffness: 300.0,
        ..rates
    };
    assert_eq!(timestep::choose(&limits, &wet).1, DtLimit::Diffusion);
    assert_eq!(timestep::diffusion_substeps(&limits, &wet, 0.005), 2);
    assert_eq!(timestep::diffusion_substeps(&limits, &wet, 0.02), 4);
    // An operator that does not run sets nothing.
    let dry = Limits {
        diffusion: false,
        ..limits
    };
    assert_eq!(timestep::diffusion_substeps(&dry, &wet, 0.02), 3);
    approx::assert_relative_eq!(
        timestep::flow_step(&limits, &rates),
        0.036,
        max_relative = 1e-15
    );
    // Without sub-steps: the explicit limits, one sub-step whatever the step.
    let single = Limits {
        diffusion_substeps: 1,
        ..limits
    };
    approx::assert_relative_eq!(
        timestep::choose(&single, &rates).0,
        0.009,
        max_relative = 1e-15
    );
    assert_eq!(timestep::diffusion_substeps(&single, &rates, 1.0), 1);
}

/// A 1D bar of still, humid air between a hot and a cool fixed-temperature solid, conduction and
/// Brookshaw vapour diffusion from two humidities, its step bound by the vapour's diffusion; with
/// `ambient`, only its first 0.12 m simulated (Eq. 11), beside an ambient whose temperature
/// swings by 10 K with a period of eight steps of one sub-step.
fn still_bar(substeps: usize, ambient: bool) -> String {
    let ambient = if ambient {
        "[ambient]\ntemperature_c = 30.0\namplitude_c = 10.0\nperiod_s = 2.0\n\
         conductivity_w_per_m_k = 0.0262\nhigh_region_min_m = [0.0]\nhigh_region_max_m = [0.12]\n"
    } else {
        ""
    };
    format!(
        r#"
version = 1
dimension = 1
[domain]
min_m = [0.0]
max_m = [0.2]
[particles]
spacing_m = 0.01
smoothing_length_m = 0.013
[time]
steps = 10
output_every_steps = 10
max_time_step_s = 100.0
max_diffusion_substeps = {substeps}
[air]
density_kg_per_m3 = 1.2
thermal_conductivity_w_per_m_k = 0.0262
heat_capacity_j_per_kg_k = 1005.0
[heat]
scheme = "cleary_monaghan"
[humidity]
scheme = "brookshaw"
diffusivity_m2_per_s = 1.0e-4
{ambient}
[[air_block]]
min_m = [0.0]
max_m = [0.1]
temperature_c = 20.0
relative_humidity_percent = 80.0
[[air_block]]
min_m = [0.1]
max_m = [0.2]
temperature_c = 20.0
relative_humidity_percent = 30.0
[[solid_block]]
min_m = [-0.03]
max_m = [0.0]
temperature_c = 60.0
density_kg_per_m3 = 2500.0
thermal_conductivity_w_per_m_k = 1.0
heat_capacity_j_per_kg_k = 840.0
fixed_temperature = true
[[solid_block]]
min_m = [0.2]
max_m = [0.23]
temperature_c = 18.0
density_kg_per_m3 = 2500.0
thermal_conductivity_w_per_m_k = 1.0
heat_capacity_j_per_kg_k = 840.0
fixed_temperature = true
"#
    )
}

fn calls<const D: usize, B: Backend<D>>(sim: &Simulation<D, B>, pass: Pass) -> u64 {
    sim.stats()
        .iter()
        .find(|(p, _)| *p == pass)
        .unwrap()
        .1
        .calls
}

/// Nothing moves, so `N` steps of four sub-steps are `4N` steps of one sub-step but for the
/// rounding of the time summed step by step (`(4 · 0.9/S)/4` is `0.9/S` exactly) and the phase
/// pass, which here only reads: the same time, temperatures, vapour and boundary heat to round-off,
/// and the same number of heat and humidity passes, with and without a swinging ambient, and
/// with the thermostats held at their faces. The rates found again at each sub-step, the
/// sub-step's length and time, and the books' share of it are what this holds.
#[test]
fn a_still_bar_in_substeps_is_the_bar_in_steps_of_the_substep() {
    check_still_bar(false, false);
    check_still_bar(true, false);
    check_still_bar(false, true);
}

/// [`a_still_bar_in_substeps_is_the_bar_in_steps_of_the_substep`] for the bar beside its ambient
/// or not, its thermostats held at their faces or at their particles.
fn check_still_bar(ambient: bool, faces: bool) {
    let text = |substeps: usize| {
        let text = still_bar(substeps, ambient);
        if faces {
            let held = text.replace(
                "fixed_temperature = true\n",
                "fixed_temperature = true\nheld_at = \"face\"\n",
            );
            assert_eq!(held.matches("held_at").count(), 2);
            held
        } else {
            text
        }
    };
    let run = |substeps: usize, steps: usize| {
        let sc = scene(&text(substeps));
        let mut sim = simulation::<1>(&sc, sc.build::<1>());
        for _ in 0..steps {
            let info = sim.advance().unwrap();
            assert_eq!(info.limit, DtLimit::Diffusion, "{info:?}");
        }
        let books = sim.backend.heat_books().unwrap();
        let heat = calls(&sim, Pass::Heat);
        let humidity = calls(&sim, Pass::Humidity);
        let p = sim.backend.particles().clone();
        (
            sim.time_s,
            p,
            (books.thermostat_j, books.ambient_j),
            heat,
            humidity,
        )
    };
    let (t1, one, q1, heat1, hum1) = run(1, 400);
    let (t4, four, q4, heat4, hum4) = run(4, 100);
    approx::assert_relative_eq!(t4, t1, max_relative = 1e-12);
    assert_eq!((heat4, hum4), (heat1, hum1));
    assert_eq!((heat1, hum1), (400, 400));
    // The bar moved far from its start: the comparison is not of two unchanged states.
    let swing = (0..one.len())
        .map(|i| (one.temperature[i] - 20.0).abs())
        .fold(0.0, f64::max);
    assert!(swing > 5.0, "largest change {swing} K");
    for i in 0..one.len() {
        assert!(
            (one.temperature[i] - four.temperature[i]).abs() <= 1e-9,
            "particle {i}: {} against {} °C",
            one.temperature[i],
            four.temperature[i]
        );
        assert!(
            (one.vapour[i] - four.vapour[i]).abs() <= 1e-9 * one.vapour[i].abs(),
            "particle {i}: {} against {} kg of vapour",
            one.vapour[i],
            four.vapour[i]
        );
    }
    assert!(q1.0 != 0.0 && (q1.1 != 0.0) == ambient, "{q1:?}");
    approx::assert_relative_eq!(q4.0, q1.0, max_relative = 1e-9);
    approx::assert_relative_eq!(q4.1, q1.1, max_relative = 1e-9);
}

/// The implicit solver's heated box (the `iisph_*` bad fixtures' base, made valid) with its air
/// a hundred times as conductive, so that the conduction bounds its step, the cap at 40 ms.
fn conductive_box(substeps: usize) -> String {
    std::fs::read_to_string("tests/scenes/bad/iisph_tolerance_out_of_range.toml")
        .unwrap()
        .replace("density_tolerance = 0.2\n", "")
        .replace("max_time_step_s = 0.005", "max_time_step_s = 0.04")
        .replace(
            "output_every_steps = 10\n",
            &format!("output_every_steps = 10\nmax_diffusion_substeps = {substeps}\n"),
        )
        .replace(
            "thermal_conductivity_w_per_m_k = 0.026\n",
            "thermal_conductivity_w_per_m_k = 2.6\n",
        )
}

fn thermal<const D: usize>(p: &dewsph::particles::Particles<D>) -> f64 {
    (0..p.len())
        .map(|i| p.mass[i] * p.heat_capacity[i] * p.temperature[i])
        .sum()
}

/// The box over `substeps_total` diffusion sub-steps taken at most `substeps` a step: its
/// particles, the heat the thermostats took, the steps, the sub-steps (the heat pass's calls),
/// the steps the conduction bound, and the time and the temperatures by particle id after
/// every step.
#[allow(clippy::type_complexity)]
fn box_run(
    substeps: usize,
    substeps_total: u64,
) -> (
    dewsph::particles::Particles<2>,
    f64,
    u64,
    u64,
    u64,
    Vec<(f64, Vec<f64>)>,
) {
    let sc = scene(&conductive_box(substeps));
    let mut sim = simulation::<2>(&sc, sc.build::<2>());
    let mut bound = 0;
    let mut history = Vec::new();
    while calls(&sim, Pass::Heat) < substeps_total {
        let info = sim.advance().unwrap();
        bound += u64::from(info.limit == DtLimit::Conduction);
        let p = sim.backend.particles();
        let mut t = vec![0.0; p.len()];
        for i in 0..p.len() {
            t[p.id[i] as usize] = p.temperature[i];
        }
        history.push((sim.time_s, t));
    }
    let books = sim.backend.heat_books().unwrap();
    let heat = calls(&sim, Pass::Heat);
    (
        sim.backend.particles().clone(),
        books.thermostat_j,
        sim.step,
        heat,
        bound,
        history,
    )
}

/// Sub-stepped, the box takes a step several times the conduction's explicit limit, the
/// thermal energy's books close as they do without sub-steps (the change of `Σ m c T` is the
/// heat the thermostats gave, to 1e-9 of it plus the sums' round-off), and the particles are
/// the same bits with 1 and 2 threads.
#[test]
fn a_flowing_box_in_substeps_keeps_its_books_and_its_bits() {
    let sc = scene(&conductive_box(8));
    let e0 = thermal(&sc.build::<2>());
    let (one, q, steps, heat, bound, _) = with_threads(1, || box_run(8, 104));
    let (two, ..) = with_threads(2, || box_run(8, 104));
    assert!(one == two, "1 and 2 threads differ");
    assert!(bound > 0, "the conduction never bound the step");
    assert!(
        heat >= 3 * steps,
        "{heat} heat passes in {steps} steps: the sub-steps did not stretch the step"
    );
    let change = thermal(&one) - e0;
    let roundoff = 4.0 * (one.len() as f64).sqrt() * f64::EPSILON * e0.abs();
    let residual = change + q;
    assert!(
        residual.abs() <= 1e-9 * q.abs() + roundoff,
        "Δ thermal {change} J against {} J given by the thermostats (round-off {roundoff:.2e})",
        -q
    );
}

/// The splitting's error: the box after 104 diffusion sub-steps (about 0.39 s) taken at most 2,
/// 4 and 8 a step (each step bound by the conduction, so 2, 4 and 8 of them), against the run
/// without sub-steps read between its steps at the same time, in the temperatures of every
/// particle (matched by id). The particles stand still over a step's sub-steps: an error of
/// order `p ≥ 1` in the step `K h` (`h` the sub-step), so the difference from the run at `K = 1`
/// is `C h^p (K^p − 1)`, which grows by `2^p + 1 ≥ 3` from 2 to 4 sub-steps and by
/// `(8^p − 1)/(4^p − 1) ≥ 7/3` from 4 to 8. Measured in the root-mean-square difference:
/// 5.4e-5, 2.5e-4 and 1.1e-3 K (ratios 4.6 and 4.4, an observed order of about 1.8), against the
/// 20 K across the box.
#[test]
fn the_splitting_of_the_diffusion_from_the_motion_converges_at_first_order_or_better() {
    // The run without sub-steps a little longer than the others, read between its steps.
    let (.., history) = box_run(1, 112);
    let reference_at = |t: f64| {
        let k = history
            .partition_point(|(s, _)| *s < t)
            .clamp(1, history.len() - 1);
        let ((t0, a), (t1, b)) = (&history[k - 1], &history[k]);
        let w = (t - t0) / (t1 - t0);
        a.iter()
            .zip(b)
            .map(|(a, b)| a + w * (b - a))
            .collect::<Vec<f64>>()
    };
    let errors: Vec<f64> = [2, 4, 8]
        .iter()
        .map(|&k| {
            let (_, _, steps, heat, bound, history) = box_run(k, 104);
            assert_eq!((heat, bound), (104, steps), "every step {k} sub-steps");
            let (t, temperatures) = history.last().unwrap();
            let r = reference_at(*t);
            let squares: f64 = temperatures
                .iter()
                .zip(&r)
                .map(|(a, b)| (a - b).powi(2))
                .sum();
            (squares / r.len() as f64).sqrt()
        })
        .collect();
    eprintln!("root-mean-square temperature differences at 2, 4, 8 sub-steps: {errors:?} K");
    let (low, high) = (errors[1] / errors[0], errors[2] / errors[1]);
    assert!(
        low >= 3.0 && high >= 7.0 / 3.0,
        "errors {errors:?} K: ratios {low} and {high}, an order below 1"
    );
    assert!(errors[2] <= 2e-3, "errors {errors:?} K");
}

/// The default scene (the mirror: flow, conduction, vapour, condensation onto the cold glass)
/// under the implicit solver, its cap lifted so that the vapour's diffusion binds, in up to four
/// sub-steps a step.
fn implicit_mirror() -> String {
    let text = dewsph::scene::DEFAULT_SCENE
        .replace(
            "body_force = \"boussinesq\"",
            "body_force = \"boussinesq\"\npressure_solver = \"iisph\"",
        )
        .replace(
            "max_time_step_s = 0.005\n",
            "max_time_step_s = 0.05\nmax_diffusion_substeps = 4\n",
        );
    assert!(text.contains("max_diffusion_substeps") && text.contains("iisph"));
    text
}

/// The sub-steps after a step's first sum the pair coefficients its walk kept
/// ([`dewsph::physics::transport::KeptCoefficients`]) instead of walking the pairs again: the
/// same bits as walking them, in the still bar beside its swinging ambient (conduction and vapour
/// in one walk), the bar with its thermostats held at their faces (the exchange temperatures
/// found again each sub-step) and beside an ambient that exchanges vapour (the vapour walked by
/// its own pass, the conduction kept), the flowing box (conduction alone, thermostat rows that
/// do not conduct) and that box with particle shifting, and the implicit mirror (vapour,
/// condensation, solids in the vapour's rows), and the sub-steps did take place.
#[test]
fn the_kept_coefficients_give_the_bits_of_walking_the_pairs_again() {
    fn run<const D: usize>(text: &str, steps: usize, keep: bool) -> (Vec<u8>, u64, u64) {
        let sc = scene(text);
        let mut cfg = dewsph::run::cpu_config::<D>(&sc);
        cfg.keep_coefficients = keep;
        let backend = dewsph::backend::cpu::CpuBackend::new(cfg, sc.build::<D>());
        let mut sim = Simulation::new(&sc, backend);
        for _ in 0..steps {
            sim.advance().unwrap();
        }
        let books = sim.backend.heat_books().unwrap();
        let latent = sim.backend.latent_heat_released_j();
        let p = sim.backend.particles();
        let mut bits = Vec::new();
        for i in 0..p.len() {
            for x in [
                p.temperature[i],
                p.vapour[i],
                p.velocity[i][0],
                p.position[i][D - 1],
            ] {
                bits.extend_from_slice(&x.to_le_bytes());
            }
        }
        for x in [books.thermostat_j, books.ambient_j, latent] {
            bits.extend_from_slice(&x.to_le_bytes());
        }
        (bits, calls(&sim, Pass::Heat), sim.step)
    }
    let held_at_faces = still_bar(4, false).replace(
        "fixed_temperature = true\n",
        "fixed_temperature = true\nheld_at = \"face\"\n",
    );
    let humid_ambient = still_bar(4, true).replace(
        "conductivity_w_per_m_k = 0.0262\nhigh_region_min_m",
        "conductivity_w_per_m_k = 0.0262\nrelative_humidity_percent = 70.0\nhigh_region_min_m",
    );
    let shifted = conductive_box(8).replace("[fluid]\n", "[fluid]\nparticle_shifting = 0.1\n");
    let cases: [(&str, usize, String, usize); 6] = [
        ("the still bar", 1, still_bar(4, true), 30),
        ("the still bar held at its faces", 1, held_at_faces, 30),
        ("the still bar beside a humid ambient", 1, humid_ambient, 30),
        ("the flowing box", 2, conductive_box(8), 13),
        ("the flowing box shifted", 2, shifted, 13),
        ("the implicit mirror", 3, implicit_mirror(), 12),
    ];
    for (name, dimension, text, steps) in cases {
        let applied = match name {
            "the still bar held at its faces" => text.matches("held_at = \"face\"").count() == 2,
            "the still bar beside a humid ambient" => {
                text.contains("relative_humidity_percent = 70.0\nhigh_region_min_m")
            }
            "the flowing box shifted" => text.contains("particle_shifting = 0.1"),
            _ => true,
        };
        assert!(applied, "{name}: the substitution did not apply");
        let (walked, kept) = match dimension {
            1 => (run::<1>(&text, steps, false), run::<1>(&text, steps, true)),
            2 => (run::<2>(&text, steps, false), run::<2>(&text, steps, true)),
            _ => (run::<3>(&text, steps, false), run::<3>(&text, steps, true)),
        };
        assert!(
            walked.0 == kept.0,
            "{name}: the kept coefficients changed the bits"
        );
        assert!(
            kept.1 >= 2 * kept.2,
            "{name}: {} heat passes in {} steps",
            kept.1,
            kept.2
        );
    }
}
