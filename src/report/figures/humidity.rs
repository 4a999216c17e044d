//! The humidity forms: convergence and the maximum principle.

use std::path::{Path, PathBuf};

use super::{CONVERGENCE, convergence, out, select};
use crate::report::plot::{Axes, Series, lines};
use crate::report::table::Columns;
use crate::report::{ReportError, Table};

pub fn humidity(reports: &Path, written: &mut Vec<PathBuf>) -> Result<(), ReportError> {
    let dir = reports.join("humidity");
    if let Some(t) = Table::read(
        &dir.join("convergence.csv"),
        Columns {
            numbers: &["n", "error_l2", "overshoot"],
            ..CONVERGENCE
        },
    )? {
        convergence(&t, &dir, "humidity", written)?;
        // Undershoot/overshoot of every form (maximum principle), worst over the resolutions.
        let mut series = Vec::new();
        for scheme in t.distinct("scheme") {
            let cases = t.distinct("case");
            let pts: Vec<(f64, f64)> = t
                .distinct("layout")
                .iter()
                .map(|layout| {
                    let jitter = if layout == "regular" {
                        0.0
                    } else {
                        layout
                            .trim_start_matches("jitter")
                            .parse()
                            .unwrap_or(f64::NAN)
                    };
                    let worst = select(&t, &[("scheme", &scheme), ("layout", layout)])
                        .iter()
                        .filter(|r| cases.contains(&t.get(r, "case").to_string()))
                        .map(|r| t.num(r, "overshoot"))
                        .map(|o| if o.is_finite() { o } else { 1.0 })
                        .fold(1e-17f64, f64::max);
                    (jitter, worst)
                })
                .collect();
            series.push(Series {
                name: scheme,
                points: pts,
                markers_only: false,
            });
        }
        let path = out(&dir, "maximum_principle.png", written);
        lines(
            &path,
            &Axes {
                title: "humidity: worst excursion beyond the initial range (1e-17 = none; 1 = blew up)",
                x_label: "jitter amplitude [Δx]",
                y_label: "overshoot / range",
                log_x: false,
                log_y: true,
            },
            &series,
            &[],
        )?;
    }
    Ok(())
}
