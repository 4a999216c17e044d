//! How drops move: the affinity baseline of Chen, Chen & Wong 2013 against Eq. 13 (Fig. 5), and a
//! drop on a sphere through the pole of its chart.

use dewsph::surface::drops::SurfaceDrop;
use dewsph::surface::geometry::Surface;
use dewsph::surface::{MotionModel, SurfaceParams, SurfaceSim};
use nalgebra::Vector3;

mod common;
use common::surface::{params, tilted_plane};

/// The Chen, Chen & Wong 2013 baseline: a drop heavier than its static mass moves one cell per step
/// towards the wettest of the three cells below it; a lighter one stays.
#[test]
fn the_affinity_baseline_moves_heavy_drops_one_cell_a_step_towards_water() {
    let mut p = params(tilted_plane(0.0), 9);
    p.motion = MotionModel::Affinity { static_mass: 1e-6 };
    p.residual_fraction = 0.0;
    let mut sim = SurfaceSim::new(p.clone());
    let dv = sim.map.dv;
    sim.drops.push(SurfaceDrop {
        id: 0,
        u: 0.0251,
        v: 0.04,
        vel_u: 0.0,
        vel_v: 0.0,
        mass: 2e-6,
        residual: false,
        since_residual_s: 0.0,
    });
    sim.drops.push(SurfaceDrop {
        id: 1,
        u: 0.0101,
        v: 0.04,
        vel_u: 0.0,
        vel_v: 0.0,
        mass: 5e-7,
        residual: false,
        since_residual_s: 0.0,
    });
    sim.step(0.01);
    let heavy = sim.drops.iter().find(|d| d.id == 0).unwrap();
    assert!(
        (0.04 - heavy.v - dv).abs() < 1e-12
            || (0.04 - heavy.v - dv * std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12,
        "moved {} (cell {dv})",
        0.04 - heavy.v
    );
    let light = sim.drops.iter().find(|d| d.id == 1).unwrap();
    assert_eq!((light.u, light.v), (0.0101, 0.04));
    // Water below-left attracts it there.
    let mut sim = SurfaceSim::new(p);
    let (iu, iv) = sim
        .map
        .cell_of(0.0251 - 0.7 * sim.map.du, 0.04 - 0.7 * dv)
        .unwrap();
    let c = sim.map.index(iu, iv);
    sim.map.height[c] = 1e-3;
    sim.drops.push(SurfaceDrop {
        id: 0,
        u: 0.0251,
        v: 0.04,
        vel_u: 0.0,
        vel_v: 0.0,
        mass: 2e-6,
        residual: false,
        since_residual_s: 0.0,
    });
    sim.step(0.01);
    assert!(
        sim.drops[0].u < 0.0251,
        "the drop must step towards the water (u {})",
        sim.drops[0].u
    );
}

fn sphere_params() -> SurfaceParams {
    let mut p = params(
        Surface::Sphere {
            center: Vector3::zeros(),
            radius: 0.05,
        },
        4,
    );
    p.resolution = (128, 64);
    p.mu_range = (0.0, 0.0);
    p.residual_fraction = 0.0;
    p
}

/// On a frictionless sphere a drop released at θ = 60° swings down through the south pole, where
/// the `(u, v)` chart is singular, and up the other side: it must stay on the map (no run-off), come
/// out at the opposite longitude, and keep `|v|²/2 + g z` (a drop constrained to the sphere; Euler's
/// error in it is first order in `dt`).
#[test]
fn a_drop_on_a_sphere_swings_through_the_pole_keeping_its_energy() {
    let p = sphere_params();
    let surface = p.surface;
    let mut sim = SurfaceSim::new(p);
    let r = 0.05;
    let (u0, v0) = (0.3 * r, r * std::f64::consts::FRAC_PI_3);
    sim.drops.push(SurfaceDrop {
        id: 0,
        u: u0,
        v: v0,
        vel_u: 0.0,
        vel_v: 0.0,
        mass: 1e-7,
        residual: false,
        since_residual_s: 0.0,
    });
    let energy = |d: &SurfaceDrop| {
        0.5 * (d.vel_u * d.vel_u + d.vel_v * d.vel_v) + 9.81 * surface.point(d.u, d.v).z
    };
    let e0 = energy(&sim.drops[0]);
    let (mut min_v, mut crossed, mut max_dev) = (f64::INFINITY, false, 0.0f64);
    for _ in 0..6000 {
        sim.step(5e-5);
        assert_eq!(sim.drops.len(), 1, "the drop must stay on the sphere");
        let d = &sim.drops[0];
        min_v = min_v.min(d.v);
        max_dev = max_dev.max((energy(d) - e0).abs());
        // Past the pole the longitude has turned by π.
        let dphi = ((d.u - u0) / r).rem_euclid(std::f64::consts::TAU);
        if d.v > 0.3 * v0 && min_v < 0.05 * v0 && (dphi - std::f64::consts::PI).abs() < 1e-6 {
            crossed = true;
        }
    }
    assert!(
        min_v < 0.05 * v0,
        "the drop must reach the pole (least v {min_v})"
    );
    assert!(
        crossed,
        "the drop must come out on the far side of the pole"
    );
    // Drop of height r (1 - cos 60°) = 2.5 cm: g Δz = 0.245 J/kg.
    assert!(
        max_dev < 0.01 * 9.81 * 0.5 * r,
        "energy drift {max_dev} J/kg"
    );
    assert_eq!(sim.accounting().run_off, 0.0);
}

/// At a pole a drop covers the whole ring of cells around it, and a drop resting exactly at the
/// bottom pole feels no tangential gravity and stays.
#[test]
fn a_drop_at_the_pole_covers_the_ring_and_rests() {
    let mut p = sphere_params();
    p.mu_range = (1.0, 1.0);
    let mut sim = SurfaceSim::new(p);
    let mut cells = Vec::new();
    // A drop of radius 1.2 cells at the south pole reaches the first row in every column.
    sim.map.disc(0.0, 0.0, 1.2 * sim.map.dv, &mut cells);
    let ring: std::collections::BTreeSet<usize> = cells
        .iter()
        .filter(|&&(c, _)| c < sim.map.nu)
        .map(|&(c, _)| c)
        .collect();
    assert_eq!(ring.len(), sim.map.nu);
    sim.drops.push(SurfaceDrop {
        id: 0,
        u: 0.0,
        v: 0.0,
        vel_u: 0.0,
        vel_v: 0.0,
        mass: 1e-5,
        residual: false,
        since_residual_s: 0.0,
    });
    for _ in 0..10 {
        sim.step(0.01);
    }
    assert_eq!((sim.drops[0].u, sim.drops[0].v), (0.0, 0.0));
    let a = sim.accounting();
    assert!((a.drops - 1e-5).abs() < 1e-18 && a.run_off == 0.0);
}

/// Fig. 5's comparison, measured: on the same condensation the affinity rule's paths wriggle and
/// never stop, every heavy drop at one cell a step, while Eq. 13 gives straight paths, stop-and-go
/// and speeds that grow with mass. Both keep every kilogram.
#[test]
fn fig5_the_affinity_rule_wriggles_and_eq13_stops_and_goes() {
    let runs = dewsph::surface::fig5::compare(800, 0.01);
    let (cohesive, resist) = (&runs[0].0, &runs[1].0);
    assert_eq!((cohesive.model, resist.model), ("cohesive", "resistance"));
    assert!(
        cohesive.drops_that_ran > 100 && resist.drops_that_ran > 100,
        "{cohesive:?} {resist:?}"
    );
    assert!(
        cohesive.wriggle > 0.1,
        "cohesive wriggle {}",
        cohesive.wriggle
    );
    assert!(
        resist.wriggle < 0.01 * cohesive.wriggle,
        "resistance wriggle {}",
        resist.wriggle
    );
    assert!(
        resist.restarts > 10 * cohesive.restarts.max(1),
        "{} vs {}",
        resist.restarts,
        cohesive.restarts
    );
    assert!(
        resist.speed_spread > 10.0 * cohesive.speed_spread,
        "{} vs {}",
        resist.speed_spread,
        cohesive.speed_spread
    );
    for (_, sim) in &runs {
        let a = sim.accounting();
        let held = a.film + a.drops + a.residuals + a.run_off;
        assert!((held - a.deposited).abs() < 1e-12 * a.deposited);
    }
}
