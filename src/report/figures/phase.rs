//! Saturation pressure and dew point against the references, and the Fig. 4 onset against RH.

use std::path::{Path, PathBuf};

use super::out;
use crate::report::plot::{Axes, Series, lines};
use crate::report::table::Columns;
use crate::report::{ReportError, Table};

pub fn phase(reports: &Path, written: &mut Vec<PathBuf>) -> Result<(), ReportError> {
    let dir = reports.join("phase");
    if let Some(t) = Table::read(
        &dir.join("saturation.csv"),
        Columns {
            text: &[],
            numbers: &[
                "temperature_c",
                "magnus_rel_error",
                "clausius_clapeyron_rel_error",
                "dew_point_magnus_error_k",
                "dew_point_clausius_clapeyron_error_k",
            ],
        },
    )? {
        let col = |c: &str| {
            t.rows
                .iter()
                .map(|r| {
                    (
                        t.num(r, "temperature_c"),
                        100.0 * t.num(r, c).abs().max(1e-9),
                    )
                })
                .collect::<Vec<_>>()
        };
        let series = vec![
            Series {
                name: "Magnus (Eq. 8–9)".into(),
                points: col("magnus_rel_error"),
                markers_only: false,
            },
            Series {
                name: "Clausius–Clapeyron (Eq. 7, L_v(T))".into(),
                points: col("clausius_clapeyron_rel_error"),
                markers_only: false,
            },
        ];
        let path = out(&dir, "saturation_pressure_error.png", written);
        lines(
            &path,
            &Axes {
                title: "saturation pressure vs IAPWS-95 (T ≥ 0.01 °C) / Murphy–Koop (below)",
                x_label: "temperature [°C]",
                y_label: "|relative error| [%]",
                log_x: false,
                log_y: true,
            },
            &series,
            &[],
        )?;
        let col = |c: &str| {
            t.rows
                .iter()
                .map(|r| (t.num(r, "temperature_c"), t.num(r, c)))
                .collect::<Vec<_>>()
        };
        let series = vec![
            Series {
                name: "Magnus".into(),
                points: col("dew_point_magnus_error_k"),
                markers_only: false,
            },
            Series {
                name: "Clausius–Clapeyron".into(),
                points: col("dew_point_clausius_clapeyron_error_k"),
                markers_only: false,
            },
        ];
        let path = out(&dir, "dew_point_error.png", written);
        lines(
            &path,
            &Axes {
                title: "dew point at 50 % RH against the reference curve",
                x_label: "air temperature [°C]",
                y_label: "dew point error [K]",
                log_x: false,
                log_y: false,
            },
            &series,
            &[],
        )?;
    }
    if let Some(t) = Table::read(
        &dir.join("onset_vs_rh.csv"),
        Columns {
            text: &[],
            numbers: &[
                "rh_percent",
                "onset_time_s",
                "predicted_onset_time_s",
                "predicted_neighbour_onset_time_s",
                "condensed_mass_kg",
            ],
        },
    )? {
        let col = |c: &str| {
            t.rows
                .iter()
                .map(|r| (t.num(r, "rh_percent"), t.num(r, c)))
                .collect::<Vec<_>>()
        };
        let series = vec![
            Series {
                name: "onset in the run".into(),
                points: col("onset_time_s"),
                markers_only: false,
            },
            Series {
                name: "exact conduction: the glass face reaches the dew point".into(),
                points: col("predicted_onset_time_s"),
                markers_only: true,
            },
            Series {
                name: "exact conduction: the coldest glass neighbour's depth does".into(),
                points: col("predicted_neighbour_onset_time_s"),
                markers_only: true,
            },
        ];
        let path = out(&dir, "onset_vs_rh.png", written);
        lines(
            &path,
            &Axes {
                title: "Fig. 4: onset of condensation on a cooling window",
                x_label: "relative humidity [%]",
                y_label: "onset time [s]",
                log_x: false,
                log_y: false,
            },
            &series,
            &[],
        )?;
        let mass = vec![Series {
            name: "condensed by the end of the run".into(),
            points: col("condensed_mass_kg"),
            markers_only: false,
        }];
        let path = out(&dir, "condensed_mass_vs_rh.png", written);
        lines(
            &path,
            &Axes {
                title: "Fig. 4: water condensed against humidity",
                x_label: "relative humidity [%]",
                y_label: "condensed mass [kg per 4 cm of window]",
                log_x: false,
                log_y: false,
            },
            &mass,
            &[],
        )?;
    }
    Ok(())
}
