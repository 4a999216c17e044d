//! The implicit solver's tests' set-up (`tests/iisph.rs`): a jittered block of air on walls,
//! its summation density, and its solver fields.

use dewsph::domain::Domain;
use dewsph::kernel::{Kernel, KernelKind};
use dewsph::neighbor::UniformGrid;
use dewsph::particles::{Kind, Vector};
use dewsph::physics::Neighborhood;
use dewsph::physics::fluid::summation_density;
use dewsph::physics::iisph::IisphFields;
use dewsph::rng::SplitMix;

pub const DX: f64 = 0.01;
pub const RHO: f64 = 1.2;

/// A jittered 12 × 12 block of air (±10 % of a spacing) on three lattice layers of wall, periodic
/// along x, with random velocities of up to `speed`.
pub struct Block {
    pub position: Vec<Vector<2>>,
    pub kind: Vec<Kind>,
    pub velocity: Vec<Vector<2>>,
    pub domain: Domain<2>,
    pub kernel: Kernel<2>,
    pub volume: f64,
}

pub fn block(seed: u64, speed: f64) -> Block {
    block_of(12, seed, speed)
}

/// [`block`] of `n × n` air particles.
pub fn block_of(n: usize, seed: u64, speed: f64) -> Block {
    let kernel = Kernel::<2>::new(KernelKind::CubicSpline, 1.3 * DX);
    let mut rng = SplitMix(seed);
    let (mut position, mut kind, mut velocity) = (Vec::new(), Vec::new(), Vec::new());
    for j in 0..n + 3 {
        for i in 0..n {
            let air = j >= 3;
            let jitter = if air { 0.2 * DX } else { 0.0 };
            position.push(Vector::<2>::new(
                (i as f64 + 0.5) * DX + jitter * rng.symmetric(),
                (j as f64 - 2.5) * DX + jitter * rng.symmetric(),
            ));
            kind.push(if air { Kind::Air } else { Kind::Solid });
            velocity.push(if air {
                Vector::<2>::new(speed * rng.symmetric(), speed * rng.symmetric())
            } else {
                Vector::zeros()
            });
        }
    }
    Block {
        position,
        kind,
        velocity,
        domain: Domain::new(
            Vector::<2>::new(0.0, -3.0 * DX),
            Vector::<2>::new(n as f64 * DX, 1.0),
            [true, false],
        ),
        volume: kernel.lattice_volume(DX),
        kernel,
    }
}

/// A jittered `n × n` box of air (±10 % of a spacing), periodic along both axes: no walls, so
/// the solve on it is the projected one. Velocities of up to `speed`, drawn after the positions.
pub fn periodic_box(n: usize, seed: u64, speed: f64) -> Block {
    let kernel = Kernel::<2>::new(KernelKind::CubicSpline, 1.3 * DX);
    let mut rng = SplitMix(seed);
    let mut position = Vec::new();
    for j in 0..n {
        for i in 0..n {
            position.push(Vector::<2>::new(
                (i as f64 + 0.5 + 0.2 * rng.symmetric()) * DX,
                (j as f64 + 0.5 + 0.2 * rng.symmetric()) * DX,
            ));
        }
    }
    let count = position.len();
    let velocity = (0..count)
        .map(|_| {
            if speed > 0.0 {
                Vector::<2>::new(speed * rng.symmetric(), speed * rng.symmetric())
            } else {
                Vector::zeros()
            }
        })
        .collect();
    let side = n as f64 * DX;
    Block {
        kind: vec![Kind::Air; count],
        velocity,
        domain: Domain::new(
            Vector::<2>::zeros(),
            Vector::<2>::new(side, side),
            [true, true],
        ),
        volume: kernel.lattice_volume(DX),
        kernel,
        position,
    }
}

impl Block {
    /// A random `y` in [−1, 1) on each air particle, 0 on the solids (as the solve gives them),
    /// drawn from `rng` in particle order.
    pub fn random_on_air(&self, rng: &mut SplitMix) -> Vec<f64> {
        self.kind
            .iter()
            .map(|k| {
                if *k == Kind::Air {
                    rng.symmetric()
                } else {
                    0.0
                }
            })
            .collect()
    }

    /// The summation density at positions `x` (walls at `ρ V`, as the density pass counts them).
    pub fn density(&self, x: &[Vector<2>]) -> Vec<f64> {
        let list = UniformGrid::list(self.domain, self.kernel.support_radius(), x);
        let nb = Neighborhood {
            position: x,
            neighbors: &list,
            kernel: &self.kernel,
            domain: &self.domain,
        };
        let n = x.len();
        let mut out = vec![0.0; n];
        summation_density(
            &nb,
            &self.kind,
            &vec![RHO * self.volume; n],
            &vec![RHO; n],
            self.volume,
            &vec![RHO; n],
            &mut out,
        );
        out
    }

    /// Positions moved by `t v` (air only).
    pub fn moved(&self, v: &[Vector<2>], t: f64) -> Vec<Vector<2>> {
        (0..self.position.len())
            .map(|i| {
                if self.kind[i] == Kind::Air {
                    self.position[i] + v[i] * t
                } else {
                    self.position[i]
                }
            })
            .collect()
    }
}

/// Runs `f` with the block's neighbourhood and its solver fields (density from the summation, the
/// given rest densities, no non-pressure acceleration).
pub fn with_fields<R>(
    b: &Block,
    rest: &[f64],
    f: impl FnOnce(&Neighborhood<2>, &IisphFields<2>) -> R,
) -> R {
    let n = b.position.len();
    let list = UniformGrid::list(b.domain, b.kernel.support_radius(), &b.position);
    let nb = Neighborhood {
        position: &b.position,
        neighbors: &list,
        kernel: &b.kernel,
        domain: &b.domain,
    };
    let density = b.density(&b.position);
    let (mass, wall_rest) = (vec![RHO * b.volume; n], vec![RHO; n]);
    let acceleration = vec![Vector::zeros(); n];
    let fields = IisphFields {
        kind: &b.kind,
        mass: &mass,
        density: &density,
        velocity: &b.velocity,
        acceleration: &acceleration,
        wall_rest: &wall_rest,
        rest,
        lattice_volume: b.volume,
    };
    f(&nb, &fields)
}
