//! The CPU back end's force and heat passes: the momentum sum, the conduction (and the vapour
//! transport beside it, [`crate::physics::transport`]), the powers across the boundaries, and the
//! one walk of the pairs that computes all of them where a step runs the heat pass after the force
//! pass. The walk's heat and vapour rates wait apart until their passes take them, so a pass sees
//! what it would have computed itself (`tests/transport.rs`).

use rayon::prelude::*;

use super::CpuBackend;
use crate::backend::HeatBooks;
use crate::particles::Kind;
use crate::physics::fluid::{self, MomentumSum};
use crate::physics::heat::ambient::AmbientTerm;
use crate::physics::heat::{self, ThermalFields};
use crate::physics::humidity::{self, HumidityScheme, VapourFields};

impl<const D: usize> CpuBackend<D> {
    /// Forgets the rates a walk computed ahead of their passes: called by every pass that changes
    /// what they read (the neighbour and density passes, the integration, condensation).
    pub(super) fn stale(&mut self) {
        self.vapour_fresh = false;
        self.heat_fresh = false;
    }

    /// [`CpuBackend::stale`], and the kept pair coefficients forgotten too: called by every pass
    /// that changes what the coefficients read (positions, the neighbour list, densities,
    /// masses), not by a diffusion sub-step, which changes only temperatures and vapour.
    pub(super) fn moved(&mut self) {
        self.stale();
        self.kept.forget();
    }

    /// The force pass alone: the momentum sum, and the Eq. 11 layer's pressure part where the
    /// scene has an ambient.
    pub(super) fn momentum(&mut self) {
        let mut acc = std::mem::take(&mut self.acceleration);
        fluid::momentum(
            &self.neighborhood(),
            &self.p.kind,
            &self.p.mass,
            &self.p.density,
            self.explicit_pressure(),
            &self.p.velocity,
            &self.p.temperature,
            &self.wall,
            &self.cfg.momentum,
            &mut acc,
        );
        if self.cfg.ambient.is_some() && self.cfg.moving {
            let rest = self.layer_rest;
            crate::physics::substitution::add_pressure(
                &self.layer_sums.gradient,
                &self.p.kind,
                &self.p.density,
                &self.p.pressure,
                rest,
                self.cfg.eos.pressure(rest, rest),
                &mut acc,
            );
        }
        self.acceleration = acc;
    }

    /// The force pass and the heat pass's conduction (with the vapour where the heat pass would
    /// walk it too) in one walk; not with an ambient, whose terms need the heat pass's time.
    pub(super) fn forces_and_transport(&mut self) {
        debug_assert!(self.cfg.ambient.is_none());
        let n = self.p.len();
        let faces = self.exchange_temperatures();
        let mut acc = std::mem::take(&mut self.acceleration);
        let mut heat_rate = std::mem::take(&mut self.fused_heat.0);
        let mut vapour_rate = std::mem::take(&mut self.fused_vapour.0);
        heat_rate.resize(n, 0.0);
        let p = &self.p;
        let sum = MomentumSum::new(
            (&p.kind, &p.mass, &p.density, &p.velocity, &p.temperature),
            self.explicit_pressure(),
            &self.wall,
            &self.cfg.momentum,
        );
        let fused = self.fused_vapour_scheme();
        if fused.is_some() {
            vapour_rate.resize(n, 0.0);
        }
        let lap = fused.map(|(scheme, _)| humidity::laplacian_kernel(scheme, &self.cfg.kernel));
        let vapour = fused
            .zip(lap.as_ref())
            .map(|((scheme, diffusivity), lap)| self.vapour_fields(scheme, diffusivity, lap));
        let (fixed, id) = (&self.cfg.fixed_temperature, &p.id);
        let (conduction, diffusion) = crate::physics::transport::forces_and_transport_rates(
            self.cfg.heat,
            &self.neighborhood(),
            &self.thermal_fields(faces),
            |i| !fixed[id[i] as usize],
            None,
            vapour.as_ref(),
            &sum,
            &mut acc,
            &mut heat_rate,
            &mut vapour_rate,
        );
        self.acceleration = acc;
        self.fused_heat = (heat_rate, conduction);
        self.heat_fresh = true;
        self.fused_vapour = (vapour_rate, diffusion);
        self.vapour_fresh = fused.is_some();
    }

    /// The heat pass: the conduction rates (taken from the force pass's walk where it computed
    /// them for this state), then the powers across the boundaries.
    pub(super) fn heat_pass(&mut self, time_s: f64) {
        let faces = if std::mem::take(&mut self.heat_fresh) {
            std::mem::swap(&mut self.heat_rate, &mut self.fused_heat.0);
            self.rates.conduction_stiffness = self.fused_heat.1;
            self.cfg.faces.any()
        } else {
            self.conduction(time_s)
        };
        self.boundary_powers(time_s, faces);
    }

    /// The conduction rates of the current state, with the vapour rates in the same walk where
    /// [`CpuBackend::fused_vapour_scheme`] allows; returns whether the exchange used the
    /// face-held thermostats' temperatures.
    fn conduction(&mut self, time_s: f64) -> bool {
        let faces = self.exchange_temperatures();
        let mut kept = std::mem::take(&mut self.kept);
        let mut rate = std::mem::take(&mut self.heat_rate);
        let (mut vapour_rate, mut diffusion) = std::mem::take(&mut self.fused_vapour);
        let fields = self.thermal_fields(faces);
        let (fixed, id) = (&self.cfg.fixed_temperature, &self.p.id);
        let active = |i: usize| !fixed[id[i] as usize];
        let ambient = self.ambient_term(time_s);
        let nb = self.neighborhood();
        let fused = self.fused_vapour_scheme();
        let lap = fused.map(|(scheme, _)| humidity::laplacian_kernel(scheme, nb.kernel));
        let vapour = fused
            .zip(lap.as_ref())
            .map(|((scheme, diffusivity), lap)| self.vapour_fields(scheme, diffusivity, lap));
        if vapour.is_some() {
            vapour_rate.resize(self.p.len(), 0.0);
        }
        // Where the diffusion takes sub-steps, the pairs' coefficients are kept, and the
        // sub-steps after the first, on the same positions, sum them.
        let (stiffness, vapour_bound) =
            if self.cfg.keep_coefficients && self.cfg.diffusion_substeps > 1 {
                crate::physics::transport::conduction_and_vapour_rates_kept(
                    &mut kept,
                    self.cfg.heat,
                    &nb,
                    &fields,
                    active,
                    ambient.as_ref(),
                    vapour.as_ref(),
                    &mut rate,
                    &mut vapour_rate,
                )
            } else if let Some(vapour) = vapour.as_ref() {
                crate::physics::transport::conduction_and_vapour_rates(
                    self.cfg.heat,
                    &nb,
                    &fields,
                    active,
                    ambient.as_ref(),
                    vapour,
                    &mut rate,
                    &mut vapour_rate,
                )
            } else {
                let conduction = heat::conduction_rate(
                    self.cfg.heat,
                    &nb,
                    &fields,
                    active,
                    ambient.as_ref(),
                    &mut rate,
                );
                (conduction, diffusion)
            };
        if vapour.is_some() {
            diffusion = vapour_bound;
            self.vapour_fresh = true;
        }
        self.kept = kept;
        self.rates.conduction_stiffness = stiffness;
        self.heat_rate = rate;
        self.fused_vapour = (vapour_rate, diffusion);
        faces
    }

    /// The powers across the boundaries, serially in particle order (the same bits with any
    /// thread count): what each fixed particle would gain from its neighbours, and what the
    /// ambient gives the air it couples to. `faces`: whether the exchange temperatures are the
    /// face-held ones of the last [`CpuBackend::exchange_temperatures`].
    fn boundary_powers(&mut self, time_s: f64, faces: bool) {
        let fields = self.thermal_fields(faces);
        let (fixed, id) = (&self.cfg.fixed_temperature, &self.p.id);
        let nb = self.neighborhood();
        let scheme = self.cfg.heat;
        // Each fixed particle's power in parallel, then summed in particle order.
        let into_fixed: Vec<f64> = (0..self.p.len())
            .into_par_iter()
            .filter(|&j| fixed[id[j] as usize])
            .map(|j| {
                let mut w = 0.0;
                let own = heat::RowConstants::of(&fields, j);
                nb.for_each(j, |i, _, r| {
                    let c = own.pair(scheme, &nb, &fields, i, r);
                    w += c * (fields.temperature[i] - fields.temperature[j]);
                });
                fields.mass[j] * fields.heat_capacity[j] * w
            })
            .collect();
        let mut power = HeatBooks {
            thermostat_j: into_fixed.iter().sum(),
            ambient_j: 0.0,
            ambient_vapour_kg: 0.0,
        };
        if let Some(amb) = self.ambient_term(time_s) {
            let t_env = amb.model.temperature_at(time_s);
            for i in (0..self.p.len()).filter(|&i| self.p.kind[i] == Kind::Air) {
                let g = amb.coupling[i];
                if g > 0.0 && !fixed[id[i] as usize] {
                    power.ambient_j += self.p.mass[i] * amb.model.conductivity / self.p.density[i]
                        * g
                        * (t_env - self.p.temperature[i]);
                }
            }
        }
        self.boundary_power = power;
    }

    /// Thermostats held at their face exchange heat at the temperature extrapolated to it: those
    /// temperatures into `face_scratch`, where the scene has such faces (returns whether).
    fn exchange_temperatures(&mut self) -> bool {
        if !self.cfg.faces.any() {
            return false;
        }
        let mut exchanged = std::mem::take(&mut self.face_scratch);
        heat::face::face_temperatures(
            &self.neighborhood(),
            &self.p.kind,
            &self.p.id,
            &self.p.temperature,
            &self.cfg.faces,
            &mut exchanged,
        );
        self.face_scratch = exchanged;
        true
    }

    /// The fields the conduction reads, at the face-held exchange temperatures where `faces`.
    fn thermal_fields(&self, faces: bool) -> ThermalFields<'_> {
        ThermalFields {
            kind: &self.p.kind,
            mass: &self.p.mass,
            density: &self.p.density,
            heat_capacity: &self.p.heat_capacity,
            conductivity: &self.p.conductivity,
            temperature: if faces {
                &self.face_scratch
            } else {
                &self.p.temperature
            },
        }
    }

    /// The Eq. 11 ambient's conduction term at `time_s`, where the scene has an ambient.
    fn ambient_term(&self, time_s: f64) -> Option<AmbientTerm<'_>> {
        self.cfg.ambient.as_ref().map(|(model, _)| AmbientTerm {
            model,
            coupling: &self.layer_sums.coupling,
            time_s,
        })
    }

    /// The pressures the force pass's momentum sum reads: none under the implicit solver, which
    /// adds its pressure acceleration in its own pass.
    fn explicit_pressure(&self) -> Option<&[f64]> {
        self.cfg
            .incompressible
            .is_none()
            .then_some(&self.p.pressure[..])
    }

    /// The fields the vapour rows read, under `scheme` (whose Laplacian kernel is `laplacian`).
    fn vapour_fields<'a>(
        &'a self,
        scheme: HumidityScheme,
        diffusivity: f64,
        laplacian: &'a crate::kernel::Kernel<D>,
    ) -> VapourFields<'a, D> {
        VapourFields {
            scheme,
            laplacian,
            diffusivity,
            kind: &self.p.kind,
            mass: &self.p.mass,
            density: &self.p.density,
            vapour: &self.p.vapour,
        }
    }

    /// The vapour operator, where the conduction's walk computes the vapour rates too: a scene
    /// with humidity whose ambient (if any) exchanges no vapour (its exchange is the humidity
    /// pass's), unless [`super::CpuConfig::fuse_transport`] is off.
    fn fused_vapour_scheme(&self) -> Option<(HumidityScheme, f64)> {
        self.cfg.humidity.filter(|_| {
            self.cfg.fuse_transport
                && self
                    .cfg
                    .ambient
                    .as_ref()
                    .is_none_or(|a| a.0.specific_humidity.is_none())
        })
    }
}
