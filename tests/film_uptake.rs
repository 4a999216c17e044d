//! `surface.film_uptake = "nearest_drop"` (the breath-figure limit) against a brute-force oracle,
//! the same for any number of threads, and coalescence on a level pane at the centre of mass.

use dewsph::rng::SplitMix;
use dewsph::surface::drops::{SurfaceDrop, radius};
use dewsph::surface::{FilmUptake, SurfaceSim};

mod common;
use common::surface::{drop_at, level_plane as level, params};

/// A level pane under the nearest-drop rule with `n` drops that do not touch, of radii from
/// 30 µm to 3 mm (so the search must look past near small drops to far large ones), and a film in
/// every cell, all seeded.
fn scene(n: usize, seed: u64) -> SurfaceSim {
    let mut p = params(level(), seed);
    p.film_uptake = FilmUptake::NearestDrop;
    p.resolution = (96, 80);
    let mut sim = SurfaceSim::new(p);
    let mut rng = SplitMix(seed);
    while sim.drops.len() < n {
        let r = 3e-5 * 100f64.powf(rng.uniform());
        let (u, v) = (0.05 * rng.uniform(), 0.05 * rng.uniform());
        // A gap of a tenth of a millimetre, so growth in the step merges none.
        if sim.drops.iter().all(|d| {
            let rd = radius(d.mass, 1.0);
            ((d.u - u).powi(2) + (d.v - v).powi(2)).sqrt() > r + rd + 1e-4
        }) {
            let mass = 1000.0 * 2.0 / 3.0 * std::f64::consts::PI * r.powi(3);
            let id = sim.drops.len() as u32;
            sim.drops.push(SurfaceDrop {
                id,
                ..drop_at(u, v, mass)
            });
        }
    }
    // Below the clustering threshold everywhere.
    for (c, f) in sim.map.film.iter_mut().enumerate() {
        *f = 1e-12 * (1.0 + (c % 7) as f64);
    }
    sim
}

#[test]
fn each_cells_film_goes_to_the_drop_whose_rim_is_nearest() {
    for seed in [1, 2, 3] {
        let mut sim = scene(60, seed);
        let (du, dv, nu) = (sim.map.du, sim.map.dv, sim.map.nu);
        // The oracle: every drop's rim measured from every cell's centre, in cell order.
        let mut expected: Vec<f64> = sim.drops.iter().map(|d| d.mass).collect();
        let mut gained = vec![0.0; expected.len()];
        for (c, &f) in sim.map.film.iter().enumerate() {
            let (u, v) = (((c % nu) as f64 + 0.5) * du, ((c / nu) as f64 + 0.5) * dv);
            let rim = |d: &SurfaceDrop| {
                ((d.u - u).powi(2) + (d.v - v).powi(2)).sqrt() - radius(d.mass, 1.0)
            };
            let best = (0..sim.drops.len())
                .min_by(|&a, &b| rim(&sim.drops[a]).total_cmp(&rim(&sim.drops[b])))
                .unwrap();
            gained[best] += f;
        }
        for (m, g) in expected.iter_mut().zip(gained) {
            *m += g;
        }
        sim.step(1e-3);
        assert_eq!(
            sim.drops.len(),
            expected.len(),
            "seed {seed}: no drop merged"
        );
        for (d, m) in sim.drops.iter().zip(&expected) {
            assert!(
                (d.mass - m).abs() <= 1e-14 * m,
                "seed {seed}, drop {}: {} kg, the oracle {m} kg",
                d.id,
                d.mass
            );
        }
        let a = sim.accounting();
        assert_eq!(a.film, 0.0, "all film taken up");
    }
}

#[test]
fn nearest_drop_uptake_is_the_same_for_any_number_of_threads() {
    let run = |threads: usize| {
        common::with_threads(threads, || {
            let mut sim = scene(200, 7);
            let mut rng = SplitMix(11);
            let mut merges = 0;
            for _ in 0..20 {
                for _ in 0..500 {
                    sim.deposit(0.05 * rng.uniform(), 0.05 * rng.uniform(), 2e-8);
                }
                sim.step(1e-2);
                merges += sim.counters.merges;
            }
            (sim.state(), merges)
        })
    };
    let one = run(1);
    // The events are heavy enough that film also clusters into new drops, and drops merge.
    assert!(
        one.1 > 0 && one.0.drops.len() > 200,
        "no merge or no new drop"
    );
    assert_eq!(one, run(2));
    assert_eq!(one, run(3));
}

#[test]
fn on_a_level_pane_coalescing_drops_meet_at_their_centre_of_mass() {
    let mut p = params(level(), 3);
    p.resistance_pressure = 1e9;
    let mut sim = SurfaceSim::new(p);
    let (m1, m2) = (2e-6, 3e-6);
    sim.drops.push(drop_at(0.020, 0.025, m1));
    sim.drops.push(SurfaceDrop {
        id: 1,
        ..drop_at(0.0215, 0.0262, m2)
    });
    sim.step(0.01);
    assert_eq!(sim.drops.len(), 1);
    let d = &sim.drops[0];
    assert!((d.mass - (m1 + m2)).abs() < 1e-20);
    let (u, v) = (
        (m1 * 0.020 + m2 * 0.0215) / (m1 + m2),
        (m1 * 0.025 + m2 * 0.0262) / (m1 + m2),
    );
    assert!(
        (d.u - u).abs() < 1e-15 && (d.v - v).abs() < 1e-15,
        "({}, {}) against ({u}, {v})",
        d.u,
        d.v
    );
}

#[test]
fn the_scene_key_selects_the_rule_and_the_footprint_rule_is_the_default() {
    use dewsph::scene::{DEFAULT_SCENE, Scene};
    let uptake = |text: &str| {
        Scene::from_str(text, "test")
            .unwrap_or_else(|e| panic!("{e}"))
            .surface
            .expect("a surface")
            .film_uptake
    };
    assert_eq!(uptake(DEFAULT_SCENE), FilmUptake::Footprint);
    let text = DEFAULT_SCENE.replacen(
        "[surface]\n",
        "[surface]\nfilm_uptake = \"nearest_drop\"\n",
        1,
    );
    assert_ne!(text, DEFAULT_SCENE);
    assert_eq!(uptake(&text), FilmUptake::NearestDrop);
}
