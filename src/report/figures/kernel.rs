//! Kernel moments and interpolation: error against resolution per kernel and dimension.

use std::path::{Path, PathBuf};

use super::{out, select};
use crate::report::plot::{Axes, Series, lines};
use crate::report::table::Columns;
use crate::report::{ReportError, Table};

pub fn kernel(reports: &Path, written: &mut Vec<PathBuf>) -> Result<(), ReportError> {
    let dir = reports.join("kernel");
    if let Some(t) = Table::read(
        &dir.join("convergence.csv"),
        Columns {
            text: &["case", "scheme", "dim"],
            numbers: &["n", "error_l2"],
        },
    )? {
        // One figure per case and dimension would be many; draw per case with series per kernel×dim.
        for case in t.distinct("case") {
            let mut series = Vec::new();
            for scheme in t.distinct("scheme") {
                for dim in ["1", "2", "3"] {
                    let rows = select(&t, &[("case", &case), ("scheme", &scheme), ("dim", dim)]);
                    if !rows.is_empty() {
                        series.push(Series {
                            name: format!("{scheme}, {dim}D"),
                            points: rows
                                .iter()
                                .map(|r| (t.num(r, "n"), t.num(r, "error_l2")))
                                .collect(),
                            markers_only: false,
                        });
                    }
                }
            }
            let path = out(&dir, &format!("convergence_{case}.png"), written);
            let x = if case.contains("moment") {
                "particles per unit length n (h fixed: h/Δx grows)"
            } else {
                "particles per unit length n (h/Δx = 1.3)"
            };
            lines(
                &path,
                &Axes {
                    title: &format!("kernel: {case}"),
                    x_label: x,
                    y_label: "error",
                    log_x: true,
                    log_y: true,
                },
                &series,
                &[2.0, 4.0],
            )?;
        }
    }
    Ok(())
}
