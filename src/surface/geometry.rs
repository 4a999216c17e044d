//! The three surfaces of the paper's Fig. 6 — a tilted plane, a cylinder and a sphere — each with a
//! `(u, v)` parameterisation by arc length (metres), its local tangent frame `(t_u, t_v, n)` and the
//! component of gravity along it.

use nalgebra::Vector3;
use serde::Deserialize;

/// A surface in 3D.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Surface {
    /// A rectangle `origin + u t_u + v t_v`, `u ∈ [0, width]`, `v ∈ [0, height]`; `t_u`, `t_v`
    /// orthonormal, normal `t_u × t_v`.
    Plane {
        /// The point at `(u, v) = (0, 0)`, m.
        origin: Vector3<f64>,
        /// Unit tangent along `u`.
        t_u: Vector3<f64>,
        /// Unit tangent along `v`, orthogonal to `t_u`.
        t_v: Vector3<f64>,
        /// Extent along `u`, m.
        width: f64,
        /// Extent along `v`, m.
        height: f64,
    },
    /// The lateral surface of a cylinder along the unit `axis` through `base`; `u = R φ` around it
    /// (φ from the unit `reference` direction, perpendicular to the axis), `v` along the axis.
    Cylinder {
        /// A point on the axis, where `v = 0`, m.
        base: Vector3<f64>,
        /// Unit direction of the axis, along which `v` grows.
        axis: Vector3<f64>,
        /// Unit direction, perpendicular to the axis, where `φ = 0`.
        reference: Vector3<f64>,
        /// Radius `R`, m.
        radius: f64,
        /// Length along the axis, m.
        length: f64,
    },
    /// A sphere; `u = R φ` (longitude about `ẑ`), `v = R θ` (θ from the south pole), so the map is
    /// `2πR × πR`. The height map measures great circles on it, and drops move on the sphere itself ([`Surface::advance`]), so they cross the poles, where the
    /// `(u, v)` chart is singular, without noticing it.
    Sphere {
        /// The centre, m.
        center: Vector3<f64>,
        /// Radius `R`, m.
        radius: f64,
    },
}

/// A surface as written in a scene's `[surface]` table.
#[derive(Deserialize, Debug, Clone, PartialEq)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum SurfaceFile {
    /// A rectangle `origin_m + u u_axis + v v_axis`.
    Plane {
        /// The corner at `(u, v) = (0, 0)`, m.
        origin_m: [f64; 3],
        /// Direction of `u` (normalised on validation).
        u_axis: [f64; 3],
        /// Direction of `v`; its part along `u_axis` is removed on validation.
        v_axis: [f64; 3],
        /// Extent along `u`, m.
        width_m: f64,
        /// Extent along `v`, m.
        height_m: f64,
    },
    /// The lateral surface of a cylinder.
    Cylinder {
        /// A point on the axis, where `v = 0`, m.
        base_m: [f64; 3],
        /// Direction of the axis (normalised on validation).
        axis: [f64; 3],
        /// Direction where `φ = 0`; its part along the axis is removed on validation.
        reference: [f64; 3],
        /// Radius, m.
        radius_m: f64,
        /// Length along the axis, m.
        length_m: f64,
    },
    /// A sphere, `u` its longitude and `v` its polar angle from the south pole, as arc lengths.
    Sphere {
        /// The centre, m.
        center_m: [f64; 3],
        /// Radius, m.
        radius_m: f64,
    },
}

impl Surface {
    /// Map size `(u_len, v_len)`, metres.
    pub fn extent(&self) -> (f64, f64) {
        use std::f64::consts::{PI, TAU};
        match *self {
            Surface::Plane { width, height, .. } => (width, height),
            Surface::Cylinder { radius, length, .. } => (TAU * radius, length),
            Surface::Sphere { radius, .. } => (TAU * radius, PI * radius),
        }
    }

    /// Whether `u` wraps around (cylinder and sphere).
    pub fn periodic_u(&self) -> bool {
        !matches!(self, Surface::Plane { .. })
    }

    /// The point at `(u, v)`.
    pub fn point(&self, u: f64, v: f64) -> Vector3<f64> {
        match *self {
            Surface::Plane {
                origin, t_u, t_v, ..
            } => origin + t_u * u + t_v * v,
            Surface::Cylinder {
                base,
                axis,
                reference,
                radius,
                ..
            } => {
                let phi = u / radius;
                let side = axis.cross(&reference);
                base + axis * v + (reference * phi.cos() + side * phi.sin()) * radius
            }
            Surface::Sphere { center, radius } => {
                let (phi, theta) = (u / radius, v / radius);
                center
                    + Vector3::new(
                        theta.sin() * phi.cos(),
                        theta.sin() * phi.sin(),
                        -theta.cos(),
                    ) * radius
            }
        }
    }

    /// Unit tangents along `u` and `v` and the outward unit normal at `(u, v)`.
    pub fn frame(&self, u: f64, v: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        match *self {
            Surface::Plane { t_u, t_v, .. } => (t_u, t_v, t_u.cross(&t_v)),
            Surface::Cylinder {
                axis,
                reference,
                radius,
                ..
            } => {
                let phi = u / radius;
                let side = axis.cross(&reference);
                let n = reference * phi.cos() + side * phi.sin();
                let tu = -reference * phi.sin() + side * phi.cos();
                (tu, axis, n)
            }
            Surface::Sphere { radius, .. } => {
                let (phi, theta) = (u / radius, v / radius);
                let n = Vector3::new(
                    theta.sin() * phi.cos(),
                    theta.sin() * phi.sin(),
                    -theta.cos(),
                );
                let tu = Vector3::new(-phi.sin(), phi.cos(), 0.0);
                let tv = Vector3::new(
                    theta.cos() * phi.cos(),
                    theta.cos() * phi.sin(),
                    theta.sin(),
                );
                (tu, tv, n)
            }
        }
    }

    /// Moves a point at `(u, v)` with velocity `(vel_u, vel_v)` (m/s along `t_u`, `t_v`) for `dt`
    /// seconds; returns the new `(u, v, vel_u, vel_v)`. On the plane and the cylinder `(u, v)` are
    /// arc lengths of a flat chart, so the step is a straight line in it (the caller wraps `u`).
    /// On the sphere the step is taken in the tangent plane in 3D and projected back, and the
    /// velocity is carried to the new tangent plane keeping its speed, so a drop passes over a pole
    /// (where `φ` jumps by π and the frame turns) like anywhere else.
    pub fn advance(&self, u: f64, v: f64, vel_u: f64, vel_v: f64, dt: f64) -> (f64, f64, f64, f64) {
        match *self {
            Surface::Sphere { .. } => {
                let (tu, tv, _) = self.frame(u, v);
                let w = tu * vel_u + tv * vel_v;
                let speed = w.norm();
                let (u1, v1) = self.project(&(self.point(u, v) + w * dt));
                let (tu1, tv1, n1) = self.frame(u1, v1);
                let mut w1 = w - n1 * w.dot(&n1);
                let s1 = w1.norm();
                if s1 > 0.0 {
                    w1 *= speed / s1;
                }
                (u1, v1, w1.dot(&tu1), w1.dot(&tv1))
            }
            _ => (u + vel_u * dt, v + vel_v * dt, vel_u, vel_v),
        }
    }

    /// Gravity's components along `(t_u, t_v)` at `(u, v)`, m/s² (its normal part presses the drop
    /// on the surface and is not a driving force).
    pub fn tangential_gravity(&self, u: f64, v: f64, g: &Vector3<f64>) -> (f64, f64) {
        let (tu, tv, _) = self.frame(u, v);
        (g.dot(&tu), g.dot(&tv))
    }

    /// The `(u, v)` of the surface point nearest `x` (for condensation events).
    pub fn project(&self, x: &Vector3<f64>) -> (f64, f64) {
        match *self {
            Surface::Plane {
                origin, t_u, t_v, ..
            } => {
                let d = x - origin;
                (d.dot(&t_u), d.dot(&t_v))
            }
            Surface::Cylinder {
                base,
                axis,
                reference,
                radius,
                ..
            } => {
                let d = x - base;
                let side = axis.cross(&reference);
                let phi = d
                    .dot(&side)
                    .atan2(d.dot(&reference))
                    .rem_euclid(std::f64::consts::TAU);
                (radius * phi, d.dot(&axis))
            }
            Surface::Sphere { center, radius } => {
                let d = (x - center).normalize();
                let phi = d.y.atan2(d.x).rem_euclid(std::f64::consts::TAU);
                let theta = (-d.z).clamp(-1.0, 1.0).acos();
                (radius * phi, radius * theta)
            }
        }
    }
}
