//! The GPU back end against the CPU: every pass's agreement rows in one table, and the f32 ones drawn.

use std::path::{Path, PathBuf};

use super::out;
use crate::report::plot::{Axes, Series, lines};
use crate::report::table::Columns;
use crate::report::{ReportError, Table};

pub fn gpu(reports: &Path, written: &mut Vec<PathBuf>) -> Result<(), ReportError> {
    let dir = reports.join("gpu");
    let mut series = Vec::new();
    // Every pass's rows in one table (`agreement.csv`), and the f32 ones drawn.
    let mut all: Option<Table> = None;
    for file in [
        "agreement_density.csv",
        "agreement_forces.csv",
        "agreement_heat.csv",
        "agreement_humidity.csv",
        "agreement_ambient.csv",
        "agreement_eos.csv",
        "agreement_integration.csv",
        "agreement_phase.csv",
    ] {
        if let Some(t) = Table::read(
            &dir.join(file),
            Columns {
                text: &["precision", "pass", "case", "particles"],
                numbers: &["median_error_over_tolerance", "max_error_over_tolerance"],
            },
        )? {
            match &mut all {
                None => all = Some(t.clone()),
                Some(a) if a.headers == t.headers => a.rows.extend(t.rows.iter().cloned()),
                Some(_) => {
                    return Err(ReportError(format!(
                        "{}: columns differ from the other agreement files",
                        dir.join(file).display()
                    )));
                }
            }
            for r in t.rows.iter().filter(|r| t.get(r, "precision") == "f32") {
                let name = format!(
                    "{} on {} ({} particles)",
                    t.get(r, "pass"),
                    t.get(r, "case"),
                    t.get(r, "particles")
                );
                let pts = vec![
                    (1.0, t.num(r, "median_error_over_tolerance").max(1e-6)),
                    (2.0, t.num(r, "max_error_over_tolerance").max(1e-6)),
                ];
                series.push(Series {
                    name,
                    points: pts,
                    markers_only: false,
                });
            }
        }
    }
    if let Some(a) = &all {
        let path = out(&dir, "agreement.csv", written);
        a.write(&path)?;
    }
    if !series.is_empty() {
        let path = out(&dir, "agreement.png", written);
        lines(
            &path,
            &Axes {
                title: "GPU (f32) against the CPU reference, every pass: error / tolerance",
                x_label: "1 = median particle, 2 = worst particle",
                y_label: "error / the pass's stated tolerance",
                log_x: false,
                log_y: true,
            },
            &series,
            &[],
        )?;
    }
    Ok(())
}
