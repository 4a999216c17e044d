//! The divisions the pair sums take out of their loops against dividing pair by pair, bit for bit:
//! a conduction row's own constants (`physics::heat::RowConstants`: `ρ_i c_i`, `α_i` and the harmonic mean
//! with an equal conductivity, found once per row) and the fused walk's neighbour terms
//! (`physics::transport`: `V_j = m_j/ρ_j`, `q_j = m_v,j/m_j` and `p_j/ρ_j²`, found once per
//! particle). The references below are the pair-by-pair expressions written out here, in the
//! order the passes evaluated them before; any difference would move every committed result.
//!
//! The particles: a jittered periodic 3D lattice whose lower layers are a solid (another density,
//! heat capacity and conductivity, a few solid particles not conducting at all), air of scattered
//! densities, temperatures, velocities and vapour, and a few air particles of another
//! conductivity, so that a row meets equal and unequal conductivities, two that vanish, air–air and
//! air–solid pairs, approaching and receding pairs.

use dewsph::domain::Domain;
use dewsph::kernel::{Kernel, KernelKind};
use dewsph::neighbor::{NeighborList, UniformGrid};
use dewsph::particles::{Kind, Vector};
use dewsph::physics::Neighborhood;
use dewsph::physics::brookshaw::pair_weight;
use dewsph::physics::convection::ConvectionModel;
use dewsph::physics::fluid::{BodyForce, MomentumParams, MomentumSum, WallState, momentum};
use dewsph::physics::heat::{HeatScheme, ThermalFields, conduction_rate};
use dewsph::physics::humidity::{HumidityScheme, VapourFields, laplacian_kernel, vapour_rate};
use dewsph::physics::transport::{conduction_and_vapour_rates, forces_and_transport_rates};
use dewsph::rng::SplitMix;

const N: usize = 9;
const DX: f64 = 0.01;
const H: f64 = 1.3 * DX;
const DIFFUSIVITY: f64 = 2.6e-5;

/// The particles' fields.
struct Case {
    position: Vec<Vector<3>>,
    domain: Domain<3>,
    list: NeighborList,
    kind: Vec<Kind>,
    mass: Vec<f64>,
    density: Vec<f64>,
    heat_capacity: Vec<f64>,
    conductivity: Vec<f64>,
    temperature: Vec<f64>,
    vapour: Vec<f64>,
    pressure: Vec<f64>,
    velocity: Vec<Vector<3>>,
    wall: WallState<3>,
}

fn case(kernel: &Kernel<3>) -> Case {
    let mut rng = SplitMix(20261224);
    let mut jitter = || (rng.uniform() - 0.5) * 0.3 * DX;
    let l = N as f64 * DX;
    let domain = Domain::periodic(Vector::zeros(), Vector::repeat(l));
    let mut position = Vec::new();
    for k in 0..N * N * N {
        let (x, y, z) = (k % N, (k / N) % N, k / (N * N));
        position.push(Vector::<3>::new(
            (x as f64 + 0.5) * DX + jitter(),
            (y as f64 + 0.5) * DX + jitter(),
            (z as f64 + 0.5) * DX + jitter(),
        ));
    }
    let n = position.len();
    let mut rng = SplitMix(7);
    let mut u = move || rng.uniform();
    let kind: Vec<Kind> = (0..n)
        .map(|k| {
            if k / (N * N) < 2 {
                Kind::Solid
            } else {
                Kind::Air
            }
        })
        .collect();
    let solid = |k: usize| kind[k] == Kind::Solid;
    let density: Vec<f64> = (0..n)
        .map(|k| {
            if solid(k) {
                2500.0
            } else {
                1.2 * (0.95 + 0.1 * u())
            }
        })
        .collect();
    let mass = (0..n)
        .map(|k| if solid(k) { 2500.0 } else { 1.2 } * DX * DX * DX)
        .collect::<Vec<_>>();
    let heat_capacity = (0..n)
        .map(|k| if solid(k) { 840.0 } else { 1005.0 })
        .collect();
    // Every seventh air particle conducts differently; every fifth solid not at all.
    let conductivity = (0..n)
        .map(|k| match (solid(k), k % 7) {
            (true, _) if k % 5 == 0 => 0.0,
            (true, _) => 1.05,
            (false, 0) => 0.031,
            (false, _) => 0.0262,
        })
        .collect();
    let temperature = (0..n).map(|_| 5.0 + 20.0 * u()).collect();
    let vapour: Vec<f64> = (0..n)
        .map(|k| if solid(k) { 0.0 } else { 1e-2 * u() * mass[k] })
        .collect();
    let pressure = (0..n)
        .map(|k| if solid(k) { 0.0 } else { 3.0 * u() })
        .collect();
    let velocity = (0..n)
        .map(|_| Vector::<3>::new(u() - 0.5, u() - 0.5, u() - 0.5) * 0.1)
        .collect();
    let wall = WallState {
        rest_density: (0..n).map(|_| 1.2 * (0.97 + 0.06 * u())).collect(),
        density: (0..n).map(|_| 1.2 * (0.95 + 0.1 * u())).collect(),
        pressure: (0..n).map(|_| 2.0 * u()).collect(),
        velocity: (0..n)
            .map(|_| Vector::<3>::new(u() - 0.5, u() - 0.5, u() - 0.5) * 0.05)
            .collect(),
    };
    let mut grid = UniformGrid::new(domain, kernel.support_radius());
    grid.bin(&position);
    let list = grid.neighbors(&position);
    Case {
        position,
        domain,
        list,
        kind,
        mass,
        density,
        heat_capacity,
        conductivity,
        temperature,
        vapour,
        pressure,
        velocity,
        wall,
    }
}

impl Case {
    fn neighborhood<'a>(&'a self, kernel: &'a Kernel<3>) -> Neighborhood<'a, 3> {
        Neighborhood {
            position: &self.position,
            neighbors: &self.list,
            kernel,
            domain: &self.domain,
        }
    }

    fn thermal(&self) -> ThermalFields<'_> {
        ThermalFields {
            kind: &self.kind,
            mass: &self.mass,
            density: &self.density,
            heat_capacity: &self.heat_capacity,
            conductivity: &self.conductivity,
            temperature: &self.temperature,
        }
    }

    fn vapour_fields<'a>(
        &'a self,
        scheme: HumidityScheme,
        lap: &'a Kernel<3>,
    ) -> VapourFields<'a, 3> {
        VapourFields {
            scheme,
            laplacian: lap,
            diffusivity: DIFFUSIVITY,
            kind: &self.kind,
            mass: &self.mass,
            density: &self.density,
            vapour: &self.vapour,
        }
    }

    /// The conduction rate and row bound of `i`, pair by pair.
    fn conduction(&self, scheme: HeatScheme, nb: &Neighborhood<3>, i: usize) -> (f64, f64) {
        let (rho, k, c, t) = (
            &self.density,
            &self.conductivity,
            &self.heat_capacity,
            &self.temperature,
        );
        let (mut sum, mut row) = (0.0, 0.0);
        nb.for_each(i, |j, _, r| {
            let w = pair_weight(nb.kernel, r);
            let v_j = self.mass[j] / rho[j];
            let air_pair = self.kind[i] == Kind::Air && self.kind[j] == Kind::Air;
            let alpha_i = k[i] / (rho[i] * c[i]);
            let coefficient = match if air_pair {
                scheme
            } else {
                HeatScheme::ClearyMonaghan
            } {
                HeatScheme::Eq10 => -alpha_i * v_j * 4.0 * rho[i] / (rho[i] + rho[j]) * w,
                HeatScheme::ClearyMonaghan => {
                    let k_mean = if k[i] + k[j] > 0.0 {
                        4.0 * k[i] * k[j] / (k[i] + k[j])
                    } else {
                        0.0
                    };
                    -v_j * k_mean * w / (rho[i] * c[i])
                }
                HeatScheme::SecondOrder if r > 0.0 => alpha_i * v_j * nb.kernel.laplacian(r),
                HeatScheme::SecondOrder => 0.0,
            };
            sum += coefficient * (t[j] - t[i]);
            row += coefficient.abs();
        });
        (sum, row)
    }

    /// The vapour mass rate and row bound of air particle `i` under `scheme`, pair by pair.
    fn vapour(&self, scheme: HumidityScheme, nb: &Neighborhood<3>, i: usize) -> (f64, f64) {
        let (rho, m, mv) = (&self.density, &self.mass, &self.vapour);
        let (mut sum, mut row) = (0.0, 0.0);
        nb.for_each(i, |j, _, r| {
            if self.kind[j] != Kind::Air {
                return;
            }
            let rho_bar = 2.0 * rho[i] * rho[j] / (rho[i] + rho[j]);
            let v_j = m[j] / rho[j];
            let weight = match scheme {
                HumidityScheme::Brookshaw => -2.0 * DIFFUSIVITY * v_j * pair_weight(nb.kernel, r),
                HumidityScheme::Eq12(kind) if r > 0.0 => {
                    DIFFUSIVITY * v_j * Kernel::<3>::new(kind, H).laplacian(r)
                }
                HumidityScheme::Eq12(_) => 0.0,
            };
            let c = weight * rho_bar / rho[i];
            sum += m[i] * c * (mv[j] / m[j] - mv[i] / m[i]);
            row += c.abs();
        });
        (sum, row)
    }

    /// The acceleration of air particle `i`, pair by pair: the pressure, viscous and artificial
    /// viscosity terms in that order, then the body force (`pressure: false` leaves the pressure
    /// out).
    fn acceleration(
        &self,
        nb: &Neighborhood<3>,
        p: &MomentumParams<3>,
        pressure: bool,
        i: usize,
    ) -> Vector<3> {
        let (rho, pr, v) = (&self.density, &self.pressure, &self.velocity);
        let pi = pr[i] / (rho[i] * rho[i]);
        let av = p.artificial_viscosity * p.sound_speed * H;
        let mut acc = Vector::<3>::zeros();
        nb.for_each(i, |j, r_ij, r| {
            let grad = nb.kernel.gradient(&r_ij, r);
            let air = self.kind[j] == Kind::Air;
            let (m_j, rho_j, p_j, v_j) = if air {
                (self.mass[j], rho[j], pr[j], v[j])
            } else {
                (
                    self.wall.rest_density[j] * p.lattice_volume,
                    self.wall.density[j],
                    self.wall.pressure[j],
                    self.wall.velocity[j],
                )
            };
            if pressure {
                acc -= grad * (m_j * (pi + p_j / (rho_j * rho_j)));
            }
            let v_ij = v[i] - v_j;
            let coef = m_j * p.viscosity * (rho[i] + rho_j) / (rho[i] * rho_j);
            acc += v_ij * (coef * pair_weight(nb.kernel, r));
            let vr = v_ij.dot(&r_ij);
            if av > 0.0 && air && vr < 0.0 {
                let pi_ij = -av * vr / (0.5 * (rho[i] + rho_j) * (r * r + 0.01 * H * H));
                acc -= grad * (m_j * pi_ij);
            }
        });
        acc + p.body_acceleration(self.temperature[i])
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn conduction_rows_are_the_pair_by_pair_expressions_bit_for_bit() {
    let kernel = Kernel::<3>::new(KernelKind::CubicSpline, H);
    let c = case(&kernel);
    let nb = c.neighborhood(&kernel);
    let n = c.position.len();
    for scheme in HeatScheme::ALL {
        let mut rate = vec![0.0; n];
        let bound = conduction_rate(scheme, &nb, &c.thermal(), |_| true, None, &mut rate);
        let reference: Vec<(f64, f64)> = (0..n).map(|i| c.conduction(scheme, &nb, i)).collect();
        let expected: Vec<f64> = reference.iter().map(|r| r.0).collect();
        assert_eq!(bits(&rate), bits(&expected), "{scheme:?}: the rates");
        let max_row = reference.iter().map(|r| r.1).fold(0.0, f64::max);
        assert_eq!(bound.to_bits(), max_row.to_bits(), "{scheme:?}: the bound");
        assert!(rate.iter().any(|&r| r != 0.0));
    }
}

#[test]
fn the_fused_walk_is_the_pair_by_pair_expressions_bit_for_bit() {
    let kernel = Kernel::<3>::new(KernelKind::CubicSpline, H);
    let c = case(&kernel);
    let nb = c.neighborhood(&kernel);
    let n = c.position.len();
    let air = |i: usize| c.kind[i] == Kind::Air;
    let vapour_reference = |scheme: HumidityScheme| -> Vec<f64> {
        (0..n)
            .map(|i| {
                if air(i) {
                    c.vapour(scheme, &nb, i).0
                } else {
                    0.0
                }
            })
            .collect()
    };
    // Without the flow: every heat operator beside each vapour operator, and the vapour pass
    // alone.
    for vapour_scheme in [
        HumidityScheme::Brookshaw,
        HumidityScheme::Eq12(KernelKind::WendlandC2),
    ] {
        let lap = laplacian_kernel(vapour_scheme, &kernel);
        let vapour = c.vapour_fields(vapour_scheme, &lap);
        let reference_vapour = vapour_reference(vapour_scheme);
        for scheme in HeatScheme::ALL {
            let reference_heat: Vec<f64> = (0..n).map(|i| c.conduction(scheme, &nb, i).0).collect();
            let (mut heat, mut vap) = (vec![0.0; n], vec![0.0; n]);
            conduction_and_vapour_rates(
                scheme,
                &nb,
                &c.thermal(),
                |_| true,
                None,
                &vapour,
                &mut heat,
                &mut vap,
            );
            let what = format!("{scheme:?} beside {vapour_scheme:?}");
            assert_eq!(bits(&heat), bits(&reference_heat), "{what}: the conduction");
            assert_eq!(bits(&vap), bits(&reference_vapour), "{what}: the vapour");
        }
        let mut apart = vec![0.0; n];
        vapour_rate(
            vapour_scheme,
            &nb,
            &c.kind,
            &c.mass,
            &c.density,
            &c.vapour,
            DIFFUSIVITY,
            &[],
            &mut apart,
        );
        assert_eq!(
            bits(&apart),
            bits(&reference_vapour),
            "{vapour_scheme:?} alone"
        );
        assert!(apart.iter().any(|&q| q != 0.0));
    }

    // With the flow: the accelerations against the pair-by-pair sums, with and without the
    // pressure terms and the artificial viscosity, and against the momentum pass alone; the
    // conduction and the vapour beside them.
    let scheme = HeatScheme::ClearyMonaghan;
    let reference_heat: Vec<f64> = (0..n).map(|i| c.conduction(scheme, &nb, i).0).collect();
    let lap = laplacian_kernel(HumidityScheme::Brookshaw, &kernel);
    let vapour = c.vapour_fields(HumidityScheme::Brookshaw, &lap);
    let reference_vapour = vapour_reference(HumidityScheme::Brookshaw);
    let flow = (
        &c.kind[..],
        &c.mass[..],
        &c.density[..],
        &c.velocity[..],
        &c.temperature[..],
    );
    for (pressure, artificial) in [(true, 0.0), (true, 0.1), (false, 0.1)] {
        let params = MomentumParams {
            gravity: Vector::<3>::new(0.0, 0.0, -9.81),
            up: Vector::<3>::new(0.0, 0.0, 1.0),
            viscosity: 1.5e-5,
            artificial_viscosity: artificial,
            sound_speed: 10.0,
            smoothing_length: H,
            convection: ConvectionModel {
                rest_density: 1.2,
                density_coefficient: 0.0,
                buoyancy_coefficient: 0.0,
                max_temperature: 100.0,
            },
            body_force: BodyForce::FullGravity,
            lattice_volume: DX * DX * DX,
            no_slip: true,
        };
        let p = pressure.then_some(&c.pressure[..]);
        let sum = MomentumSum::new(flow, p, &c.wall, &params);
        let mut acc = vec![Vector::<3>::zeros(); n];
        let (mut heat, mut vap) = (vec![0.0; n], vec![0.0; n]);
        forces_and_transport_rates(
            scheme,
            &nb,
            &c.thermal(),
            |_| true,
            None,
            Some(&vapour),
            &sum,
            &mut acc,
            &mut heat,
            &mut vap,
        );
        let what = format!("pressure {pressure}, artificial viscosity {artificial}");
        assert_eq!(bits(&heat), bits(&reference_heat), "{what}: the conduction");
        assert_eq!(bits(&vap), bits(&reference_vapour), "{what}: the vapour");
        for i in 0..n {
            let expected = if air(i) {
                c.acceleration(&nb, &params, pressure, i)
            } else {
                Vector::zeros()
            };
            assert_eq!(
                acc[i].map(f64::to_bits),
                expected.map(f64::to_bits),
                "{what}: particle {i}'s acceleration"
            );
        }
        let mut alone = vec![Vector::<3>::zeros(); n];
        let (kind, mass, density, velocity, temperature) = flow;
        momentum(
            &nb,
            kind,
            mass,
            density,
            p,
            velocity,
            temperature,
            &c.wall,
            &params,
            &mut alone,
        );
        assert!(acc == alone, "{what}: the momentum pass alone");
    }
}
