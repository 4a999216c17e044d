//! The pipeline: only the passes a scene needs run; the time step is the minimum of the active
//! limits and records which bound it; a non-finite state stops the run with the step, the particle
//! and the quantity, leaving readable files.

mod common;

use common::{scene, simulation};
use dewsph::backend::{Backend, Rates};
use dewsph::pipeline::timestep::{self, DtLimit, Limits};
use dewsph::pipeline::{Pass, Plan, RunError};
use dewsph::run::{RunOptions, run_particles};

/// A 1D bar of static air between two fixed-temperature solids: pure conduction.
fn diffusion_scene(heat: bool, hot_c: f64) -> String {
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
steps = 50
output_every_steps = 10
max_time_step_s = 100.0
[air]
density_kg_per_m3 = 1.2
thermal_conductivity_w_per_m_k = 0.0262
heat_capacity_j_per_kg_k = 1005.0
{}
[[air_block]]
min_m = [0.0]
max_m = [0.2]
temperature_c = 20.0
relative_humidity_percent = 50.0
[[solid_block]]
min_m = [-0.03]
max_m = [0.0]
temperature_c = {hot_c}
density_kg_per_m3 = 2500.0
thermal_conductivity_w_per_m_k = 1.0
heat_capacity_j_per_kg_k = 840.0
fixed_temperature = true
"#,
        if heat {
            "[heat]\nscheme = \"cleary_monaghan\""
        } else {
            ""
        }
    )
}

#[test]
fn a_pass_the_scene_does_not_need_never_runs() {
    // Pure diffusion: no force pass, neighbours and density once.
    let sc = scene(&diffusion_scene(true, 60.0));
    assert_eq!(Plan::for_scene(&sc).step, vec![Pass::Heat, Pass::Integrate]);
    let mut sim = simulation::<1>(&sc, sc.build::<1>());
    for _ in 0..20 {
        sim.advance().unwrap();
    }
    let calls = |sim: &dewsph::pipeline::Simulation<1, _>, p: Pass| {
        sim.stats().iter().find(|(q, _)| *q == p).unwrap().1.calls
    };
    assert_eq!(calls(&sim, Pass::Forces), 0);
    assert_eq!(calls(&sim, Pass::Neighbors), 1);
    assert_eq!(calls(&sim, Pass::Density), 1);
    assert_eq!(calls(&sim, Pass::Heat), 20);
    // The heat pass did work: the air next to the hot wall warmed.
    assert!(
        sim.backend
            .particles()
            .temperature
            .iter()
            .any(|&t| t > 20.5)
    );

    // One temperature everywhere: no heat pass even with a [heat] table.
    let uniform = scene(&diffusion_scene(true, 20.0));
    let mut sim = simulation::<1>(&uniform, uniform.build::<1>());
    sim.advance().unwrap();
    assert_eq!(calls(&sim, Pass::Heat), 0);

    // No [heat] table: no heat pass, temperatures never change.
    let cold = scene(&diffusion_scene(false, 60.0));
    let mut sim = simulation::<1>(&cold, cold.build::<1>());
    for _ in 0..5 {
        sim.advance().unwrap();
    }
    assert_eq!(calls(&sim, Pass::Heat), 0);
    assert!(
        sim.backend
            .particles()
            .temperature
            .iter()
            .all(|&t| t == 20.0 || t == 60.0)
    );
}

#[test]
fn flow_scene_runs_every_flow_pass_each_step() {
    let sc = dewsph::scene::Scene::default_scene();
    assert_eq!(
        Plan::for_scene(&sc).step,
        vec![
            Pass::Neighbors,
            Pass::Density,
            Pass::Forces,
            Pass::Heat,
            Pass::Humidity,
            Pass::Integrate,
            Pass::Phase,
            Pass::Surface
        ]
    );
}

#[test]
fn time_step_is_the_minimum_of_the_active_limits() {
    let limits = Limits {
        smoothing_length: 0.01,
        max_step: 1.0,
        sound_speed: Some(10.0),
        viscosity: Some(1e-3),
        conduction: true,
        diffusion: true,
        diffusion_substeps: 1,
    };
    // CFL 0.25·0.01/(10+0) = 2.5e-4, force 0.25·√(0.01/1) = 0.025, viscous 0.125·1e-4/1e-3 = 0.0125,
    // conduction 0.9/100 = 9e-3.
    let rates = Rates {
        max_speed: 0.0,
        max_acceleration: 1.0,
        conduction_stiffness: 100.0,
        diffusion_stiffness: 10.0,
    };
    let (dt, limit) = timestep::choose(&limits, &rates);
    assert_eq!(limit, DtLimit::Cfl);
    assert!((dt - 2.5e-4).abs() < 1e-18);
    let stiff = Rates {
        conduction_stiffness: 1e6,
        ..rates
    };
    let (dt, limit) = timestep::choose(&limits, &stiff);
    assert_eq!(limit, DtLimit::Conduction);
    approx::assert_relative_eq!(dt, 0.9e-6, max_relative = 1e-15);
    let wet = Rates {
        diffusion_stiffness: 2e6,
        ..rates
    };
    assert_eq!(timestep::choose(&limits, &wet).1, DtLimit::Diffusion);
    let fast = Rates {
        max_acceleration: 1e5,
        ..rates
    };
    assert_eq!(timestep::choose(&limits, &fast).1, DtLimit::Force);
    let no_flow = Limits {
        sound_speed: None,
        viscosity: None,
        conduction: false,
        diffusion: false,
        ..limits
    };
    assert_eq!(timestep::choose(&no_flow, &rates), (1.0, DtLimit::MaxStep));
}

#[test]
fn pure_diffusion_is_bound_by_the_conduction_limit_and_stays_bounded() {
    let sc = scene(&diffusion_scene(true, 60.0));
    let mut sim = simulation::<1>(&sc, sc.build::<1>());
    for _ in 0..2000 {
        let info = sim.advance().unwrap();
        assert_eq!(info.limit, DtLimit::Conduction);
    }
    // Maximum principle: every temperature stays within the initial range [20, 60].
    let t = &sim.backend.particles().temperature;
    assert!(
        t.iter().all(|&t| (20.0 - 1e-9..=60.0 + 1e-9).contains(&t)),
        "temperatures left [20, 60]: {t:?}"
    );
}

#[test]
fn a_non_finite_state_stops_the_run_and_leaves_readable_files() {
    let sc = scene(&diffusion_scene(true, 60.0));
    let mut p = sc.build::<1>();
    p.temperature[7] = f64::NAN;
    let tmp = tempfile::tempdir_in(env!("CARGO_TARGET_TMPDIR")).unwrap();
    let out = tmp.path().to_path_buf();
    let err = run_particles::<1>(
        &sc,
        p,
        &RunOptions {
            out_dir: out.clone(),
            steps: Some(10),
            ..Default::default()
        },
        &mut |_, _| {},
    )
    .unwrap_err();
    match &err {
        RunError::NonFinite {
            step,
            particle,
            quantity,
            ..
        } => {
            assert_eq!(*step, 1);
            assert_eq!(*quantity, "temperature");
            // Support 2h = 2.6 Δx: in one step the NaN reaches particles 5..=9 and no further.
            assert!(
                (5..=9).contains(particle),
                "NaN spreads only to neighbours of particle 7, got {particle}"
            );
        }
        other => panic!("expected a non-finite error, got {other}"),
    }
    let msg = err.to_string();
    assert!(
        msg.starts_with("step 1: particle ") && msg.contains("temperature became NaN"),
        "{msg}"
    );
    let frame =
        String::from_utf8_lossy(&std::fs::read(out.join("frames/00000.vtu")).unwrap()).into_owned();
    assert!(frame.trim_end().ends_with("</VTKFile>"));
    let mut rows = csv::Reader::from_path(out.join("diagnostics.csv")).unwrap();
    assert_eq!(rows.records().count(), 1);
    let leftovers: Vec<_> = std::fs::read_dir(out.join("frames"))
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|n| n.to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}

/// The default scene end to end: every kilogram of water that condensed is on the surface as film,
/// drops or residuals, or was counted as run-off; and vapour + liquid stays constant.
#[test]
fn the_default_scene_accounts_for_every_condensed_kilogram() {
    let sc = dewsph::scene::Scene::default_scene();
    let mut sim = simulation::<3>(&sc, sc.build::<3>());
    let total = |sim: &mut dewsph::pipeline::Simulation<3, dewsph::backend::cpu::CpuBackend<3>>| {
        let v: f64 = sim.backend.particles().vapour.iter().sum();
        let l: f64 = sim.backend.drops().iter().map(|d| d.mass).sum();
        (v, l)
    };
    let (v0, l0) = total(&mut sim);
    // The scene's promise: fog within 20 steps, and within its 800 steps drops that form and run.
    let (mut fog_at, mut most_running) = (None, 0);
    for step in 1..=800 {
        sim.advance().unwrap();
        let s = sim.surface.as_ref().unwrap();
        if fog_at.is_none() && s.accounting().film > 0.0 {
            fog_at = Some(step);
        }
        let running = s
            .drops
            .iter()
            .filter(|d| !d.residual && (d.vel_u != 0.0 || d.vel_v != 0.0))
            .count();
        most_running = most_running.max(running);
    }
    assert!(fog_at.is_some_and(|s| s <= 20), "fog from step {fog_at:?}");
    assert!(
        most_running >= 10,
        "at most {most_running} drops ran at once"
    );
    let (v1, l1) = total(&mut sim);
    assert!(((v1 + l1) - (v0 + l0)).abs() < 1e-13 * (v0 + l0));
    let a = sim.surface.as_ref().unwrap().accounting();
    assert!(
        a.deposited > 0.0 && a.film > 0.0,
        "the mirror must fog: {a:?}"
    );
    assert!(
        (a.deposited - l1).abs() < 1e-12 * l1,
        "surface received {} of {} condensed",
        a.deposited,
        l1
    );
    assert!(
        a.drops > 0.0 && a.residuals > 0.0,
        "drops must form and leave residuals: {a:?}"
    );
    let on_surface = a.film + a.drops + a.residuals + a.run_off;
    assert!(
        (on_surface - l1).abs() < 1e-12 * l1,
        "film + drops + residuals + run-off = {on_surface}, condensed {l1}"
    );
    last_frame_shows_fog_drops_and_trails(sim.surface.as_ref().unwrap(), &sc.render);
}

/// The default scene's last frame, as `frames/00800.png` draws it, is an image a person would
/// show: the film is fog, visibly lighter than the clear glass of the trails the running drops
/// leave, and at least ten drops are drawn at least 4 px across.
fn last_frame_shows_fog_drops_and_trails(
    s: &dewsph::surface::SurfaceSim,
    render: &dewsph::surface::render::RenderParams,
) {
    use dewsph::surface::height_map::NO_DROP;
    let (w, h) = render.size(s);
    assert!(w.max(h) >= 2048, "{w} x {h} px");
    let img = dewsph::surface::render::shade(s, render);
    let m = &s.map;
    let (ul, vl) = s.params.surface.extent();
    let (mut fog, mut clear) = (Vec::new(), Vec::new());
    for row in 0..h {
        let v = (h - 1 - row) as f64 / h as f64 * vl + 0.5 * vl / h as f64;
        for px in 0..w {
            let u = (px as f64 + 0.5) / w as f64 * ul;
            let (Some((iu, iv)), Some((iu1, iv1))) =
                (m.cell_of(u, v), m.cell_of(u + m.du, v + m.dv))
            else {
                continue;
            };
            // Pixels whose cell and neighbours are alike (no drop, same kind of film), so the
            // interpolation does not blend the classes.
            let cells = [
                m.index(iu, iv),
                m.index(iu1, iv),
                m.index(iu, iv1),
                m.index(iu1, iv1),
            ];
            if cells.iter().any(|&c| m.id[c] != NO_DROP) {
                continue;
            }
            let lum = img[row * w + px].iter().sum::<f64>() / 3.0;
            // Fog at least 15 % opaque as drawn (the film clusters at 0.6 µm, where it is 26 %);
            // clear glass under 2 %.
            let opacity = |c: usize| dewsph::surface::render::fog_opacity(m.film_height(c));
            if cells.iter().all(|&c| opacity(c) >= 0.15) {
                fog.push(lum);
            } else if cells.iter().all(|&c| opacity(c) < 0.02) {
                clear.push(lum);
            }
        }
    }
    let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
    assert!(
        fog.len() > 1000 && clear.len() > 100,
        "{} fogged and {} clear pixels",
        fog.len(),
        clear.len()
    );
    assert!(
        mean(&fog) > mean(&clear) + 0.05,
        "fog {} against clear glass {}",
        mean(&fog),
        mean(&clear)
    );
    // Drops are drawn at their own size (those smaller than a cell as exact caps): at the
    // scene's 2048 px on the long side (17 px/mm) many are at least 4 px across.
    let px_per_m = w as f64 / ul;
    let across_4px = s
        .drops
        .iter()
        .filter(|d| {
            2.0 * dewsph::surface::drops::radius(d.mass, s.params.hemispheres) * px_per_m >= 4.0
        })
        .count();
    assert!(
        across_4px >= 10,
        "{across_4px} of {} drops at least 4 px across",
        s.drops.len()
    );
}

/// Condensation on a solid other than the surface's own stays off its height map: the default
/// scene with its floor as cold as the mirror (5 °C) condenses on both; what lands on the floor is
/// kept as contact-point drops and reported as `other_solids_mass_kg`, the surface receives only
/// the mirror's, and the books close. Before, the floor's condensation was projected onto the
/// mirror's map.
#[test]
fn condensation_on_another_solid_stays_off_the_surface_and_is_counted() {
    let text = dewsph::scene::DEFAULT_SCENE.replacen(
        "name = \"floor\"\nmin_m = [0.0, 0.0, -0.03]\nmax_m = [0.15, 0.06, 0.0]\ntemperature_c = 25.0",
        "name = \"floor\"\nmin_m = [0.0, 0.0, -0.03]\nmax_m = [0.15, 0.06, 0.0]\ntemperature_c = 5.0",
        1,
    );
    assert_ne!(
        text,
        dewsph::scene::DEFAULT_SCENE,
        "the floor's block not found"
    );
    let sc = scene(&text);
    let mirror = sc.solid_blocks.iter().position(|b| b.name == "mirror");
    assert_eq!(sc.surface_block, mirror, "the surface's block, inferred");
    let mut sim = simulation::<3>(&sc, sc.build::<3>());
    let block_of = sc.solid_block_of();
    for _ in 0..60 {
        sim.advance().unwrap();
    }
    // The back end keeps every condensed kilogram at its contact point, by solid.
    let (mut on_mirror, mut elsewhere) = (0.0, 0.0);
    for d in sim.backend.drops() {
        if block_of[d.on_solid as usize] == mirror {
            on_mirror += d.mass;
        } else {
            elsewhere += d.mass;
        }
    }
    let row = dewsph::run::diagnostics(&mut sim, 60, 0.0, 0.0, "");
    let a = sim.surface.as_ref().unwrap().accounting();
    assert!(
        elsewhere > 0.0 && on_mirror > 0.0,
        "{elsewhere} {on_mirror}"
    );
    assert!(
        (a.deposited - on_mirror).abs() <= 1e-12 * on_mirror,
        "{a:?} vs {on_mirror}"
    );
    assert!((row.other_solids_mass_kg - elsewhere).abs() <= 1e-12 * elsewhere);
    assert!((row.liquid_held_kg() - row.liquid_mass_kg).abs() <= 1e-12 * row.liquid_mass_kg);
}

/// The thermal energy's books close on the CPU: over 60 steps of the default scene (Cleary–Monaghan
/// heat, a condensing mirror held at 5 °C) and 30 of a 2D flowing scene with an Eq. 11 ambient
/// (Cleary–Monaghan too), the change
/// of `Σ m c T` equals the latent heat released, less the heat the thermostats took, plus the heat
/// the ambient gave, to 1e-9 of the heat that crossed the boundaries plus the round-off of the
/// energy sums.
#[test]
fn the_thermal_energy_books_close_with_thermostats_latent_heat_and_the_ambient() {
    fn thermal<const D: usize>(p: &dewsph::particles::Particles<D>) -> f64 {
        (0..p.len())
            .map(|i| p.mass[i] * p.heat_capacity[i] * p.temperature[i])
            .sum()
    }
    fn check<const D: usize>(
        sc: &dewsph::scene::Scene,
        steps: usize,
        thermostat: bool,
        ambient: bool,
    ) {
        let mut sim = simulation::<D>(sc, sc.build::<D>());
        let e0 = thermal(&sc.build::<D>());
        for _ in 0..steps {
            sim.advance().unwrap();
        }
        let books = sim.backend.heat_books().unwrap();
        let latent = sim.backend.latent_heat_released_j();
        let change = thermal(sim.backend.particles()) - e0;
        let crossed = books.thermostat_j.abs() + books.ambient_j.abs() + latent;
        let residual = change - (latent - books.thermostat_j + books.ambient_j);
        eprintln!(
            "{}: Δ thermal {change:.6e} J, latent {latent:.3e}, thermostats {:.6e}, ambient {:.6e}: residual {residual:.2e} J",
            sc.name, books.thermostat_j, books.ambient_j
        );
        assert_eq!(
            (books.thermostat_j != 0.0, books.ambient_j != 0.0),
            (thermostat, ambient)
        );
        // Besides 1e-9 of the heat crossed, the round-off of the two sums `Σ m c T` of `N` terms
        // (T in °C): about `√N ε |E|` each, doubled for margin. In the small 2D scene (80
        // particles, `E` = 3.2e4 J against 0.02 J crossed) it dominates: the residual measured
        // 2.6e-11 J, 4 ε of `E`.
        let n = sim.backend.particles().len() as f64;
        let roundoff = 4.0 * n.sqrt() * f64::EPSILON * e0.abs();
        assert!(
            residual.abs() <= 1e-9 * crossed + roundoff,
            "{}: residual {residual} of {crossed} J (round-off {roundoff:.2e} J)",
            sc.name
        );
    }
    let sc = dewsph::scene::Scene::default_scene();
    check::<3>(&sc, 60, true, false);
    let text = include_str!("scenes/bad/ambient_negative_conductivity.toml")
        .replace(
            "conductivity_w_per_m_k = -1.0",
            "conductivity_w_per_m_k = 0.0262",
        )
        // Eq. 10 is not conservative once densities differ (its drift is measured in
        // tests/heat.rs); the books close for Cleary–Monaghan.
        .replace("scheme = \"eq10\"", "scheme = \"cleary_monaghan\"");
    let sc = dewsph::scene::Scene::from_str(&text, "ambient_2d").unwrap();
    check::<2>(&sc, 30, false, true);
}

/// The flow's step is the smallest limit but `max_step` (infinite where nothing else binds):
/// a 1 ms cap leaves it at the viscous 0.0125 s of the case above, and so on down the limits.
#[test]
fn the_flow_step_is_the_smallest_limit_but_the_cap() {
    let limits = Limits {
        smoothing_length: 0.01,
        max_step: 1e-3,
        sound_speed: None,
        viscosity: Some(1e-3),
        conduction: true,
        diffusion: true,
        diffusion_substeps: 1,
    };
    let rates = dewsph::backend::Rates {
        max_speed: 0.0,
        max_acceleration: 1.0,
        conduction_stiffness: 1.0,
        diffusion_stiffness: 0.0,
    };
    // Viscous 0.125·1e-4/1e-3 = 0.0125 s; conduction 0.9/1 = 0.9 s; the cap 1 ms does not count.
    approx::assert_relative_eq!(
        timestep::flow_step(&limits, &rates),
        0.0125,
        max_relative = 1e-15
    );
    assert_eq!(timestep::choose(&limits, &rates).1, DtLimit::MaxStep);
    let stiff = dewsph::backend::Rates {
        conduction_stiffness: 1e3,
        ..rates
    };
    approx::assert_relative_eq!(
        timestep::flow_step(&limits, &stiff),
        9e-4,
        max_relative = 1e-15
    );
    let none = Limits {
        viscosity: None,
        conduction: false,
        diffusion: false,
        ..limits
    };
    assert_eq!(timestep::flow_step(&none, &rates), f64::INFINITY);
}

/// The implicit solver's tolerance holds per CFL time of the flow, `t_c = C h/|v|max`: at
/// `h` = 1 cm, `|v|` = 0.1 m/s and `C` = 0.25, `t_c` = 25 ms, so a 25 ms step keeps the scene's
/// 1e-3, a 2.5 ms step gets 1e-4, a longer step no more than 1e-3, and a still flow the floor.
/// The shift's fraction is the step over the flow's, at most 1, and 0 where nothing bounds the
/// flow; the share of the density error a step corrects per flow step is that fraction, but 1
/// where nothing bounds the flow.
#[test]
fn the_implicit_tolerance_and_shift_scale_with_the_step() {
    use dewsph::physics::iisph::{
        DensityCorrection, DensityPrediction, IisphParams, TOLERANCE_FLOOR, correction_share,
        step_fraction, step_tolerance,
    };
    let p = IisphParams {
        tolerance: 1e-3,
        max_iterations: 100,
        courant: 0.25,
        free_level: false,
        correction: DensityCorrection::PerStep,
        correction_flow_steps: 1.0,
        prediction: DensityPrediction::Linear,
        max_particle_error: None,
    };
    let (h, v) = (0.01, 0.1);
    approx::assert_relative_eq!(step_tolerance(&p, 0.025, v, h), 1e-3, max_relative = 1e-12);
    approx::assert_relative_eq!(step_tolerance(&p, 0.0025, v, h), 1e-4, max_relative = 1e-12);
    approx::assert_relative_eq!(step_tolerance(&p, 0.1, v, h), 1e-3, max_relative = 1e-12);
    assert_eq!(step_tolerance(&p, 0.025, 0.0, h), TOLERANCE_FLOOR);
    approx::assert_relative_eq!(step_fraction(1e-3, 4e-3), 0.25, max_relative = 1e-15);
    assert_eq!(step_fraction(1e-2, 4e-3), 1.0);
    assert_eq!(step_fraction(1e-3, f64::INFINITY), 0.0);
    // The share of the density error a step corrects: all of it per step; per flow step the
    // step over `k` flow steps, at most 1, and all of it where nothing bounds the flow.
    let share = |correction, k, dt, flow| {
        let q = IisphParams {
            correction,
            correction_flow_steps: k,
            prediction: DensityPrediction::Linear,
            max_particle_error: None,
            ..p
        };
        correction_share(&q, dt, flow)
    };
    assert_eq!(share(DensityCorrection::PerStep, 3.0, 1e-3, 4e-3), 1.0);
    let per_flow = DensityCorrection::PerFlowStep;
    approx::assert_relative_eq!(share(per_flow, 1.0, 1e-3, 4e-3), 0.25, max_relative = 1e-15);
    approx::assert_relative_eq!(
        share(per_flow, 2.0, 1e-3, 4e-3),
        0.125,
        max_relative = 1e-15
    );
    assert_eq!(share(per_flow, 1.0, 1e-2, 4e-3), 1.0);
    approx::assert_relative_eq!(share(per_flow, 5.0, 1e-2, 4e-3), 0.5, max_relative = 1e-15);
    assert_eq!(share(per_flow, 3.0, 1e-3, f64::INFINITY), 1.0);
}
