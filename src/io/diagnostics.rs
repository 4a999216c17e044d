//! `diagnostics.csv`: one row per output step, the global quantities a user plots first.

use serde::Serialize;

/// One row of `diagnostics.csv`; the field names are the column headers, with units.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    pub step: u64,
    pub time_s: f64,
    pub dt_s: f64,
    pub dt_limit: String,
    pub particles: usize,
    pub total_mass_kg: f64,
    pub kinetic_energy_j: f64,
    pub thermal_energy_j: f64,
    pub vapour_mass_kg: f64,
    pub liquid_mass_kg: f64,
    /// Latent heat released by condensation so far, J.
    pub latent_heat_released_j: f64,
    /// Drops: on the surface when the scene has one (residuals not counted), else contact points.
    pub drops: usize,
    /// Surface drops moving this step (their weight beats the resistance of Eq. 13).
    pub running_drops: usize,
    /// Surface water: vapour film, running and static drops, residual drops, kg.
    pub film_mass_kg: f64,
    pub drop_mass_kg: f64,
    pub residual_mass_kg: f64,
    pub min_temperature_c: f64,
    pub max_temperature_c: f64,
}

/// One row of `condensation.csv`: a condensation event.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EventRow {
    pub time_s: f64,
    pub x_m: f64,
    pub y_m: f64,
    pub z_m: f64,
    pub mass_kg: f64,
    pub air_id: u32,
    pub solid_id: u32,
}

/// The CSV text of all rows so far (the file is rewritten atomically at each output).
pub fn to_csv<R: Serialize>(rows: &[R]) -> Result<Vec<u8>, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r)?;
    }
    w.into_inner().map_err(|e| e.into_error().into())
}
