//! The differentially heated square cavity (de Vahl Davis 1983), the standard validation of
//! buoyancy-driven flow: air (`Pr = 0.71`) in a 2D square of side `L`, the left wall held at
//! `T_h`, the right at `T_c`, top and bottom adiabatic, Boussinesq buoyancy. The benchmark's
//! values are in [`DE_VAHL_DAVIS`]; `docs/validation.md` cites them and states the method.
//!
//! Here the Boussinesq buoyancy comes from Eq. 1 with the ideal-gas coefficient
//! `σ_ρ = 1/273.15 /°C` (so `ρ0(T) = ρ0 · 273.15/(273.15 + T)`, `β = 1/(273.15 + T_ref)` K⁻¹) and
//! `ΔT = 2 K`, so `ε = β ΔT ≈ 0.7 %` and the buoyancy is linear in `T` to that order. Eq. 2 is off.
//! The walls are three layers of fixed particles: the vertical ones thermostats at `T_h` and `T_c`
//! held at their faces, the horizontal ones insulating mirrors (`physics::heat::face`), all with
//! the air's conductivity. The sound speed keeps the rule (`scene::FlowNumbers`).
//!
//! **Nusselt number.** The average Nusselt number on the hot wall is the heat the hot wall's
//! particles give the air, summed over their SPH pairs with the heat operator's own coefficients
//! (the exact discrete flux of the scheme, so the heat that leaves the hot wall is the heat the
//! air receives), over `k ΔT` per unit depth: `Nu = Q_h / (k ΔT)`. It is averaged over the last
//! tenth of the run, sampled every hundredth.
//!
//! **Velocity maxima.** `u` on the vertical mid-line `x = L/2` and `v` on the horizontal one are
//! Shepard interpolations of the air particles' velocities at 401 points along the line, averaged
//! over the same samples as `Nu`; the maxima are those of the mean profiles (the maximum of each
//! noisy sample, averaged, was biased up by 3–4 % at 80 across). Both in units of `α/L`.

use crate::backend::Backend;
use crate::backend::cpu::CpuBackend;
use crate::particles::{Kind, Vector};
use crate::physics::Neighborhood;
use crate::physics::heat::{self, ThermalFields};
use crate::pipeline::{RunError, Simulation};
use crate::run::cpu_config;
use crate::scene::Scene;

/// The Prandtl number of the benchmark (air).
pub const PRANDTL: f64 = 0.71;
/// Side of the cavity, m.
pub const SIDE_M: f64 = 1.0;
/// Temperature difference between the vertical walls, K.
pub const DELTA_T_K: f64 = 2.0;
/// Mean temperature (the Boussinesq reference), °C.
pub const T_REF_C: f64 = 20.0;
/// Gravity, m/s².
pub const GRAVITY: f64 = 9.81;
/// Air density at 0 °C, kg/m³, and heat capacity, J/(kg K) (they cancel from the benchmark's
/// numbers; they only set the units).
const RHO_0C: f64 = 1.2;
const CP: f64 = 1005.0;
/// The sound speed over the rule's minimum `10 √(g β ΔT L)`.
const SOUND_SPEED_MARGIN: f64 = 1.05;
/// The particle-shifting coefficient (`physics::shifting`).
pub const SHIFTING: f64 = 0.1;

/// One benchmark row: `Nu` on the hot wall, the largest `u` on the vertical mid-line at height `y`,
/// the largest `v` on the horizontal mid-line at `x` (velocities in units of `α/L`, positions of `L`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference {
    /// Rayleigh number.
    pub ra: f64,
    /// Average Nusselt number on the hot wall.
    pub nu_avg: f64,
    /// Largest horizontal velocity on `x = L/2`, in `α/L`.
    pub u_max: f64,
    /// Its height, in `L`.
    pub u_max_y: f64,
    /// Largest vertical velocity on `y = L/2`, in `α/L`.
    pub v_max: f64,
    /// Its distance from the hot wall, in `L`.
    pub v_max_x: f64,
}

/// de Vahl Davis (1983), Int. J. Numer. Methods Fluids 3, 249–264: the bench mark solutions (his
/// Table IV), `Ra = 10³ … 10⁶`.
pub const DE_VAHL_DAVIS: [Reference; 4] = [
    Reference {
        ra: 1e3,
        nu_avg: 1.118,
        u_max: 3.649,
        u_max_y: 0.813,
        v_max: 3.697,
        v_max_x: 0.178,
    },
    Reference {
        ra: 1e4,
        nu_avg: 2.243,
        u_max: 16.178,
        u_max_y: 0.823,
        v_max: 19.617,
        v_max_x: 0.119,
    },
    Reference {
        ra: 1e5,
        nu_avg: 4.519,
        u_max: 34.73,
        u_max_y: 0.855,
        v_max: 68.59,
        v_max_x: 0.066,
    },
    Reference {
        ra: 1e6,
        nu_avg: 8.800,
        u_max: 64.63,
        u_max_y: 0.850,
        v_max: 219.36,
        v_max_x: 0.0379,
    },
];

/// The benchmark row at `ra`.
pub fn reference(ra: f64) -> Option<Reference> {
    DE_VAHL_DAVIS
        .iter()
        .copied()
        .find(|r| (r.ra / ra - 1.0).abs() < 1e-9)
}

/// `β = 1/(273.15 + T_ref)`, K⁻¹ (Eq. 1 with `σ_ρ = 1/273.15`).
pub fn beta() -> f64 {
    1.0 / (273.15 + T_REF_C)
}

/// Thermal diffusivity `α` and viscosity `ν` that give `ra` at `Pr = 0.71`, m²/s.
pub fn diffusivities(ra: f64) -> (f64, f64) {
    let gbdt = GRAVITY * beta() * DELTA_T_K * SIDE_M.powi(3);
    let alpha = (gbdt / (ra * PRANDTL)).sqrt();
    (alpha, PRANDTL * alpha)
}

/// The cavity scene at `ra` with `n` particles across, run to `t_end_over_tau` diffusion times
/// `L²/α` (the steps follow from the time step; the scene's `steps` is only an upper bound).
pub fn scene_text(ra: f64, n: usize) -> String {
    let (alpha, nu) = diffusivities(ra);
    let dx = SIDE_M / n as f64;
    let h = 1.3 * dx;
    let rho_ref = RHO_0C * 273.15 / (273.15 + T_REF_C);
    let k = alpha * rho_ref * CP;
    let c = SOUND_SPEED_MARGIN * 10.0 * (GRAVITY * beta() * DELTA_T_K * SIDE_M).sqrt();
    let w = 3.0 * dx;
    let (th, tc) = (T_REF_C + 0.5 * DELTA_T_K, T_REF_C - 0.5 * DELTA_T_K);
    let l = SIDE_M;
    format!(
        r#"version = 1
name = "cavity_ra{ra:e}_n{n}"
dimension = 2
[domain]
min_m = [{lo}, {lo}]
max_m = [{hi}, {hi}]
[particles]
spacing_m = {dx}
smoothing_length_m = {h}
[time]
steps = 100000000
output_every_steps = 100000000
max_time_step_s = 1.0
[air]
density_kg_per_m3 = {RHO_0C}
thermal_conductivity_w_per_m_k = {k}
heat_capacity_j_per_kg_k = {CP}
[fluid]
sound_speed_m_per_s = {c}
kinematic_viscosity_m2_per_s = {nu}
gravity_m_per_s2 = [0.0, -{GRAVITY}]
body_force = "boussinesq"
reference_temperature_c = {T_REF_C}
particle_shifting = {SHIFTING}
[convection]
density_coefficient_per_c = {sigma}
buoyancy_coefficient_m_c_per_s2 = 0.0
max_temperature_c = 100.0
[heat]
scheme = "cleary_monaghan"
[[air_block]]
min_m = [0.0, 0.0]
max_m = [{l}, {l}]
temperature_c = {T_REF_C}
relative_humidity_percent = 0.0
[[solid_block]]
name = "hot"
min_m = [{lo}, {lo}]
max_m = [0.0, {hi}]
temperature_c = {th}
density_kg_per_m3 = {rho_ref}
thermal_conductivity_w_per_m_k = {k}
heat_capacity_j_per_kg_k = {CP}
fixed_temperature = true
held_at = "face"
[[solid_block]]
name = "cold"
min_m = [{l}, {lo}]
max_m = [{hi}, {hi}]
temperature_c = {tc}
density_kg_per_m3 = {rho_ref}
thermal_conductivity_w_per_m_k = {k}
heat_capacity_j_per_kg_k = {CP}
fixed_temperature = true
held_at = "face"
[[solid_block]]
name = "bottom"
min_m = [0.0, {lo}]
max_m = [{l}, 0.0]
temperature_c = {T_REF_C}
density_kg_per_m3 = {rho_ref}
thermal_conductivity_w_per_m_k = {k}
heat_capacity_j_per_kg_k = {CP}
thermal = "insulating"
[[solid_block]]
name = "top"
min_m = [0.0, {l}]
max_m = [{l}, {hi}]
temperature_c = {T_REF_C}
density_kg_per_m3 = {rho_ref}
thermal_conductivity_w_per_m_k = {k}
heat_capacity_j_per_kg_k = {CP}
thermal = "insulating"
"#,
        lo = -w,
        hi = l + w,
        sigma = 1.0 / 273.15,
    )
}

/// What one cavity run measured (velocities in `α/L`, positions in `L`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measured {
    /// Average Nusselt number on the hot wall.
    pub nu_avg: f64,
    /// The same on the cold wall (the heat balance: equal at steady state).
    pub nu_cold: f64,
    /// Largest `u` on the vertical mid-line, and its height.
    pub u_max: f64,
    /// Height of `u_max`.
    pub u_max_y: f64,
    /// Largest `v` on the horizontal mid-line.
    pub v_max: f64,
    /// Distance of `v_max` from the hot wall.
    pub v_max_x: f64,
    /// `Nu` over the first half of the averaging window minus over the second, a measure of how
    /// far from steady the run still was.
    pub nu_drift: f64,
    /// Steps taken.
    pub steps: u64,
    /// Particles (air and walls).
    pub particles: usize,
}

/// One point of the final state on a regular grid: `θ = (T − T_c)/ΔT` and the velocity in `α/L`,
/// Shepard interpolated from the air particles.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct FieldPoint {
    /// Position, in `L`.
    pub x: f64,
    /// Position, in `L`.
    pub y: f64,
    /// `(T − T_c)/ΔT`.
    pub theta: f64,
    /// Horizontal velocity, `α/L`.
    pub u: f64,
    /// Vertical velocity, `α/L`.
    pub v: f64,
}

/// Runs the cavity at `ra` with `n` particles across to `t_end_over_tau · L²/α` and measures it.
pub fn run(ra: f64, n: usize, t_end_over_tau: f64) -> Result<Measured, RunError> {
    run_with_fields(ra, n, t_end_over_tau, 0).map(|(m, _)| m)
}

/// As [`run`], with the final state on a `grid × grid` lattice of cell centres (none for 0).
pub fn run_with_fields(
    ra: f64,
    n: usize,
    t_end_over_tau: f64,
    grid: usize,
) -> Result<(Measured, Vec<FieldPoint>), RunError> {
    let scene = Scene::from_str(&scene_text(ra, n), "cavity").expect("the cavity scene is valid");
    run_scene(&scene, ra, t_end_over_tau, grid)
}

/// As [`run_with_fields`], for a cavity scene at `ra` given whole (the scene of [`scene_text`]
/// with another pressure solver, say).
pub fn run_scene(
    scene: &Scene,
    ra: f64,
    t_end_over_tau: f64,
    grid: usize,
) -> Result<(Measured, Vec<FieldPoint>), RunError> {
    let particles = scene.build::<2>();
    let mut sim = Simulation::new(scene, CpuBackend::new(cpu_config::<2>(scene), particles));
    let (alpha, _) = diffusivities(ra);
    let tau = SIDE_M * SIDE_M / alpha;
    let t_end = t_end_over_tau * tau;
    let window = 0.1 * t_end;
    let samples = 10;
    let mut next = t_end - window;
    let mut taken: Vec<[f64; 2]> = Vec::new();
    // The mid-line profiles, summed over the samples: their maxima are taken of the mean profile,
    // not averaged over each sample's maximum (which the particles' noise biases up).
    let (mut u_line, mut v_line) = (vec![0.0; LINE_POINTS], vec![0.0; LINE_POINTS]);
    while sim.time_s < t_end {
        sim.advance()?;
        if sim.time_s >= next {
            taken.push(wall_nusselt(&sim));
            let u = line_profile(&sim, 0, |s| Vector::<2>::new(0.5 * SIDE_M, s));
            let v = line_profile(&sim, 1, |s| Vector::<2>::new(s, 0.5 * SIDE_M));
            for k in 0..LINE_POINTS {
                u_line[k] += u[k];
                v_line[k] += v[k];
            }
            next += window / samples as f64;
        }
    }
    let mean = |k: usize, from: usize, to: usize| {
        taken[from..to].iter().map(|s| s[k]).sum::<f64>() / (to - from) as f64
    };
    let m = taken.len();
    let nu_avg = mean(0, 0, m);
    let fields = field_grid(&sim, alpha, grid);
    let scale = SIDE_M / alpha / m as f64;
    let (u_max, u_max_y) = profile_max(&u_line);
    let (v_max, v_max_x) = profile_max(&v_line);
    let measured = Measured {
        nu_avg,
        nu_cold: mean(1, 0, m),
        u_max: u_max * scale,
        u_max_y,
        v_max: v_max * scale,
        v_max_x,
        nu_drift: mean(0, m / 2, m) - mean(0, 0, m / 2),
        steps: sim.step,
        particles: sim.backend.particles().len(),
    };
    Ok((measured, fields))
}

/// The state on a `grid × grid` lattice of cell centres.
fn field_grid(sim: &Simulation<2, CpuBackend<2>>, alpha: f64, grid: usize) -> Vec<FieldPoint> {
    let p = &sim.backend.p;
    let kernel = &sim.backend.cfg.kernel;
    let support = kernel.support_radius();
    let t_c = T_REF_C - 0.5 * DELTA_T_K;
    let scale = SIDE_M / alpha;
    let mut out = Vec::with_capacity(grid * grid);
    for iy in 0..grid {
        for ix in 0..grid {
            let x = Vector::<2>::new(
                (ix as f64 + 0.5) / grid as f64 * SIDE_M,
                (iy as f64 + 0.5) / grid as f64 * SIDE_M,
            );
            let (mut w_sum, mut t, mut v) = (0.0, 0.0, Vector::<2>::zeros());
            for i in (0..p.len()).filter(|&i| p.kind[i] == Kind::Air) {
                let r = (p.position[i] - x).norm();
                if r < support {
                    let w = kernel.w(r) * p.mass[i] / p.density[i];
                    w_sum += w;
                    t += w * p.temperature[i];
                    v += p.velocity[i] * w;
                }
            }
            let (t, v) = if w_sum > 0.0 {
                (t / w_sum, v / w_sum)
            } else {
                (f64::NAN, Vector::zeros())
            };
            out.push(FieldPoint {
                x: x[0] / SIDE_M,
                y: x[1] / SIDE_M,
                theta: (t - t_c) / DELTA_T_K,
                u: v[0] * scale,
                v: v[1] * scale,
            });
        }
    }
    out
}

/// Points along each mid-line where the velocity is interpolated.
const LINE_POINTS: usize = 401;

/// The largest value of a profile over `s ∈ [0, L]` and its `s`, in `L`.
fn profile_max(line: &[f64]) -> (f64, f64) {
    let (k, v) = line
        .iter()
        .copied()
        .enumerate()
        .filter(|(_, v)| v.is_finite())
        .fold(
            (0, f64::NEG_INFINITY),
            |b, (k, v)| if v > b.1 { (k, v) } else { b },
        );
    (v, k as f64 / (LINE_POINTS - 1) as f64)
}

/// `[Nu_hot, Nu_cold]` of the current state.
fn wall_nusselt(sim: &Simulation<2, CpuBackend<2>>) -> [f64; 2] {
    let b = &sim.backend;
    let p = &b.p;
    let nb = Neighborhood {
        position: &p.position,
        neighbors: &b.nbrs,
        kernel: &b.cfg.kernel,
        domain: &b.cfg.domain,
    };
    // The temperatures the heat pass exchanges with: the walls' at their faces.
    let mut t = Vec::new();
    heat::face::face_temperatures(&nb, &p.kind, &p.id, &p.temperature, &b.cfg.faces, &mut t);
    let fields = ThermalFields {
        kind: &p.kind,
        mass: &p.mass,
        density: &p.density,
        heat_capacity: &p.heat_capacity,
        conductivity: &p.conductivity,
        temperature: &t,
    };
    let k_air = p.conductivity[p.kind.iter().position(|&k| k == Kind::Air).unwrap()];
    // The heat each wall particle gives the air, W per unit depth: -Σ_air m_j c_j c_ji (T_i − T_j).
    let wall_power = |hot: bool| {
        let mut q = 0.0;
        for j in 0..p.len() {
            // The hot wall lies at x < 0, the cold one at x > L (the insulating ones between).
            let x = p.position[j][0];
            let in_wall = if hot { x < 0.0 } else { x > SIDE_M };
            if p.kind[j] != Kind::Solid || !in_wall {
                continue;
            }
            let mut w = 0.0;
            let own = heat::RowConstants::of(&fields, j);
            nb.for_each(j, |i, _, r| {
                if p.kind[i] == Kind::Air {
                    let c = own.pair(b.cfg.heat, &nb, &fields, i, r);
                    w += c * (t[i] - t[j]);
                }
            });
            q -= p.mass[j] * p.heat_capacity[j] * w;
        }
        q
    };
    let nu_hot = wall_power(true) / (k_air * DELTA_T_K);
    let nu_cold = -wall_power(false) / (k_air * DELTA_T_K);
    [nu_hot, nu_cold]
}

/// The velocity component `axis` along a mid-line `s ↦ point(s)`, `s ∈ [0, L]`, Shepard
/// interpolated at `LINE_POINTS` points (NaN where no air is in reach).
fn line_profile(
    sim: &Simulation<2, CpuBackend<2>>,
    axis: usize,
    point: impl Fn(f64) -> Vector<2>,
) -> Vec<f64> {
    let b = &sim.backend;
    let p = &b.p;
    let kernel = &b.cfg.kernel;
    let support = kernel.support_radius();
    let air: Vec<usize> = (0..p.len()).filter(|&i| p.kind[i] == Kind::Air).collect();
    (0..LINE_POINTS)
        .map(|k| {
            let x = point(SIDE_M * k as f64 / (LINE_POINTS - 1) as f64);
            let (mut num, mut den) = (0.0, 0.0);
            for &i in &air {
                let r = (p.position[i] - x).norm();
                if r < support {
                    let w = kernel.w(r) * p.mass[i] / p.density[i];
                    num += w * p.velocity[i][axis];
                    den += w;
                }
            }
            if den > 0.0 { num / den } else { f64::NAN }
        })
        .collect()
}
