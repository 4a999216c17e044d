//! The particles a validated scene builds: lattices of air and solid blocks, the Eq. 11 layer,
//! the fixed-temperature mask.

use crate::domain::Domain;
use crate::particles::{Kind, Particles, Vector};
use crate::physics::heat::ambient::{AmbientLayer, AmbientModel};

use super::*;

impl Scene {
    /// Lattice points `min + (k + ½) Δx` inside a box, per axis.
    fn lattice_axis(&self, lo: f64, hi: f64) -> usize {
        (((hi - lo) / self.spacing) + 1e-9).floor().max(0.0) as usize
    }

    fn block_count(&self, min: &[f64], max: &[f64]) -> usize {
        (0..self.dimension)
            .map(|k| self.lattice_axis(min[k], max[k]))
            .product()
    }

    /// Whether an air lattice point is simulated: inside the high region when Eq. 11 splits the scene.
    fn simulated(&self, x: &[f64]) -> bool {
        self.ambient.as_ref().is_none_or(|a| {
            (0..self.dimension).all(|k| x[k] >= a.high_min[k] && x[k] <= a.high_max[k])
        })
    }

    /// Air lattice points of a block, each as a coordinate list.
    fn block_points(&self, min: &[f64], max: &[f64]) -> Vec<Vec<f64>> {
        let n: Vec<usize> = (0..self.dimension)
            .map(|k| self.lattice_axis(min[k], max[k]))
            .collect();
        let total: usize = n.iter().product();
        (0..total)
            .map(|lin| {
                let mut rest = lin;
                (0..self.dimension)
                    .map(|k| {
                        let idx = rest % n[k];
                        rest /= n[k];
                        min[k] + (idx as f64 + 0.5) * self.spacing
                    })
                    .collect()
            })
            .collect()
    }

    /// (air, solid) particle counts the scene builds.
    pub fn particle_counts(&self) -> (usize, usize) {
        let air = self
            .air_blocks
            .iter()
            .map(|b| {
                if self.ambient.is_some() {
                    self.block_points(&b.min, &b.max)
                        .iter()
                        .filter(|x| self.simulated(x))
                        .count()
                } else {
                    self.block_count(&b.min, &b.max)
                }
            })
            .sum();
        let solid = self
            .solid_blocks
            .iter()
            .map(|b| self.block_count(&b.min, &b.max))
            .sum();
        (air, solid)
    }

    /// Whether any air holds vapour (else humidity transport and condensation have nothing to do).
    pub fn has_vapour(&self) -> bool {
        self.air_blocks
            .iter()
            .any(|b| b.relative_humidity_percent > 0.0)
    }

    /// Whether any two particles start at different temperatures (else conduction has nothing to do).
    pub fn has_temperature_differences(&self) -> bool {
        let mut temps = self
            .air_blocks
            .iter()
            .map(|b| b.temperature_c)
            .chain(self.solid_blocks.iter().map(|b| b.temperature_c));
        let first = temps.next().unwrap_or(0.0);
        let ambient_differs = self
            .ambient
            .as_ref()
            .is_some_and(|a| a.model.amplitude > 0.0 || a.model.temperature != first);
        ambient_differs || temps.any(|t| t != first)
    }

    /// The simulation box of the scene, its periodic axes included.
    ///
    /// # Panics
    /// If `D` is not the scene's dimension.
    pub fn domain<const D: usize>(&self) -> Domain<D> {
        assert_eq!(D, self.dimension, "scene dimension");
        let mut periodic = [false; D];
        periodic.copy_from_slice(&self.periodic);
        Domain::new(
            Vector::<D>::from_column_slice(&self.domain_min),
            Vector::<D>::from_column_slice(&self.domain_max),
            periodic,
        )
    }

    /// The initial particles: air blocks then solid blocks, each on a lattice of spacing `Δx`.
    /// Air mass is `ρ0(T) Δx^D` (Eq. 1 at the block temperature), so air starts at its rest density.
    /// Solid mass is `ρ_solid Δx^D`: a wall particle stands for its lattice volume `Δx^D`.
    pub fn build<const D: usize>(&self) -> Particles<D> {
        assert_eq!(D, self.dimension, "scene dimension");
        let vol = self.spacing.powi(D as i32);
        let mut p = Particles::<D>::default();
        for b in &self.air_blocks {
            let rho = self.convection.rest_density_at(b.temperature_c);
            let v = Vector::<D>::from_column_slice(&b.velocity);
            // Vapour from RH at the block temperature, as a specific humidity of the particle's mass.
            let vapour = crate::physics::phase::specific_humidity(
                b.temperature_c,
                b.relative_humidity_percent,
            ) * rho
                * vol;
            for x in self
                .block_points(&b.min, &b.max)
                .iter()
                .filter(|x| self.simulated(x))
            {
                let x = Vector::<D>::from_column_slice(x);
                p.push(
                    Kind::Air,
                    x,
                    v,
                    rho * vol,
                    rho,
                    b.temperature_c,
                    b.relative_humidity_percent,
                    self.air_heat_capacity,
                    self.air_conductivity,
                );
                *p.vapour.last_mut().unwrap() = vapour;
            }
        }
        for b in &self.solid_blocks {
            for x in self.block_points(&b.min, &b.max) {
                let x = Vector::<D>::from_column_slice(&x);
                p.push(
                    Kind::Solid,
                    x,
                    Vector::zeros(),
                    b.density * vol,
                    b.density,
                    b.temperature_c,
                    0.0,
                    b.heat_capacity,
                    b.conductivity,
                );
            }
        }
        p
    }

    /// Eq. 11's ideal low-region lattice: the air lattice points outside the high region within one
    /// support `2h` of it (`None` without an `[ambient]` table).
    pub fn ambient_layer<const D: usize>(&self) -> Option<(AmbientModel, AmbientLayer<D>)> {
        let a = self.ambient.as_ref()?;
        let s = 2.0 * self.smoothing_length;
        let near = |x: &[f64]| {
            (0..self.dimension).all(|k| x[k] > a.high_min[k] - s && x[k] < a.high_max[k] + s)
        };
        let points: Vec<Vector<D>> = self
            .air_blocks
            .iter()
            .flat_map(|b| self.block_points(&b.min, &b.max))
            .filter(|x| !self.simulated(x) && near(x))
            .map(|x| Vector::<D>::from_column_slice(&x))
            .collect();
        let layer = AmbientLayer::new(
            Vector::<D>::from_column_slice(&a.high_min),
            Vector::<D>::from_column_slice(&a.high_max),
            points,
            self.spacing.powi(D as i32),
            s,
        );
        Some((a.model, layer))
    }

    /// Whether solid particle block `k` holds its temperature fixed; indexed by particle.
    pub fn fixed_temperature_mask(&self) -> Vec<bool> {
        let (air, _) = self.particle_counts();
        let mut mask = vec![false; air];
        for b in &self.solid_blocks {
            mask.extend(std::iter::repeat_n(
                b.fixed_temperature,
                self.block_count(&b.min, &b.max),
            ));
        }
        mask
    }
}
