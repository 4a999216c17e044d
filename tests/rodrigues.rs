//! Eq. 14 against nalgebra's `Rotation3`, including angles near 0 and π and axes from nearly
//! parallel vectors.

use dewsph::surface::rodrigues::{axis_angle_between, rotate, rotate_from_to};
use nalgebra::{Rotation3, Unit, Vector3};
use proptest::prelude::*;

fn unit(x: f64, y: f64, z: f64) -> Option<Vector3<f64>> {
    let v = Vector3::new(x, y, z);
    (v.norm() > 1e-3).then(|| v.normalize())
}

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 2000,
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::WithSource("regressions"),
        )),
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn rotation_matches_nalgebra(ax in -1.0f64..1.0, ay in -1.0f64..1.0, az in -1.0f64..1.0,
                                 vx in -10.0f64..10.0, vy in -10.0f64..10.0, vz in -10.0f64..10.0,
                                 theta in prop_oneof![-std::f64::consts::PI..std::f64::consts::PI, -1e-9f64..1e-9, (std::f64::consts::PI - 1e-9)..std::f64::consts::PI]) {
        let Some(k) = unit(ax, ay, az) else { return Ok(()) };
        let v = Vector3::new(vx, vy, vz);
        let ours = rotate(&v, &k, theta);
        let reference = Rotation3::from_axis_angle(&Unit::new_normalize(k), theta) * v;
        prop_assert!((ours - reference).norm() <= 1e-13 * (1.0 + v.norm()), "{ours} vs {reference}");
    }

    #[test]
    fn rotation_between_vectors_takes_a_to_b(ax in -1.0f64..1.0, ay in -1.0f64..1.0, az in -1.0f64..1.0,
                                             bx in -1.0f64..1.0, by in -1.0f64..1.0, bz in -1.0f64..1.0,
                                             eps in prop_oneof![Just(0.0), 1e-15f64..1e-6], flip in any::<bool>()) {
        let Some(a) = unit(ax, ay, az) else { return Ok(()) };
        let Some(b0) = unit(bx, by, bz) else { return Ok(()) };
        // Nearly parallel (or antiparallel) pairs: b = ±a + eps·b0.
        let b = if eps > 0.0 || flip { ((if flip { -a } else { a }) + b0 * eps).normalize() } else { b0 };
        let moved = rotate_from_to(&a, &a, &b);
        prop_assert!((moved - b).norm() < 1e-12, "a = {a}, b = {b}: rotated a = {moved}");
        let (k, theta) = axis_angle_between(&a, &b);
        prop_assert!((k.norm() - 1.0).abs() < 1e-12 && (0.0..=std::f64::consts::PI + 1e-15).contains(&theta));
        // nalgebra's rotation_between agrees away from the ends. Near θ = 0 its angle comes from
        // acos(a·b), which loses about √ε ≈ 1e-8 (ours, from atan2, does not: `moved == b` above
        // checks it), and at θ = π it is undefined.
        if let Some(r) = Rotation3::rotation_between(&a, &b)
            && theta > 1e-4 && theta < std::f64::consts::PI - 1e-4 {
                let w = Vector3::new(0.3, -0.7, 0.2);
                prop_assert!((r * w - rotate(&w, &k, theta)).norm() < 1e-9, "disagree with nalgebra for a = {a}, b = {b}");
            }
    }
}

#[test]
fn exactly_antiparallel_vectors_rotate_by_pi() {
    for a in [
        Vector3::x(),
        Vector3::y(),
        Vector3::z(),
        Vector3::new(1.0, 2.0, -3.0).normalize(),
    ] {
        let (k, theta) = axis_angle_between(&a, &(-a));
        assert!((theta - std::f64::consts::PI).abs() < 1e-15);
        assert!(k.dot(&a).abs() < 1e-15, "axis must be perpendicular to a");
        // Vectors compare through approx (nalgebra implements its traits).
        approx::assert_abs_diff_eq!(rotate(&a, &k, theta), -a, epsilon = 1e-15);
    }
}
