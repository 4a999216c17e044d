//! The figures: which CSV, which columns, which series.

use std::path::{Path, PathBuf};

use super::plot::{Axes, Series, lines};
use super::table::Columns;
use super::{ReportError, Table};

fn out(dir: &Path, name: &str, written: &mut Vec<PathBuf>) -> PathBuf {
    let p = dir.join(name);
    written.push(p.clone());
    p
}

/// Rows of `t` matching every `(column, value)`.
fn select<'a>(t: &'a Table, filter: &[(&str, &str)]) -> Vec<&'a Vec<String>> {
    t.rows
        .iter()
        .filter(|r| filter.iter().all(|(c, v)| t.get(r, c) == *v))
        .collect()
}

/// The columns [`convergence`] reads.
const CONVERGENCE: Columns = Columns {
    text: &["case", "scheme", "layout", "outcome"],
    numbers: &["n", "error_l2"],
};

/// Convergence plots: error against particles per unit length, a series per scheme and layout.
fn convergence(
    t: &Table,
    dir: &Path,
    prefix: &str,
    written: &mut Vec<PathBuf>,
) -> Result<(), ReportError> {
    for case in t.distinct("case") {
        let mut series = Vec::new();
        for scheme in t.distinct("scheme") {
            for layout in t.distinct("layout") {
                let rows = select(
                    t,
                    &[("case", &case), ("scheme", &scheme), ("layout", &layout)],
                );
                if rows.is_empty() {
                    continue;
                }
                let outcome = t.get(rows[0], "outcome");
                let label = if outcome.is_empty() {
                    format!("{scheme}, {layout}")
                } else {
                    format!("{scheme}, {layout} ({outcome})")
                };
                series.push(Series {
                    name: label,
                    points: rows
                        .iter()
                        .map(|r| (t.num(r, "n"), t.num(r, "error_l2")))
                        .collect(),
                    markers_only: false,
                });
            }
        }
        let title = format!("{prefix}: {case}");
        let path = out(dir, &format!("convergence_{case}.png"), written);
        lines(
            &path,
            &Axes {
                title: &title,
                x_label: "particles per unit length n",
                y_label: "L2 error (relative)",
                log_x: true,
                log_y: true,
            },
            &series,
            &[1.0, 2.0],
        )?;
    }
    Ok(())
}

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

pub fn heat(reports: &Path, written: &mut Vec<PathBuf>) -> Result<(), ReportError> {
    let dir = reports.join("heat");
    if let Some(t) = Table::read(&dir.join("convergence.csv"), CONVERGENCE)? {
        convergence(&t, &dir, "heat", written)?;
    }
    if let Some(t) = Table::read(
        &dir.join("work_precision.csv"),
        Columns {
            text: &["case", "config", "scheme", "h_over_dx"],
            numbers: &["wall_s", "error_l2"],
        },
    )? {
        // Each line is one method refined in space (n grows along it).
        for case in t.distinct("case") {
            let line = |filter: &[(&str, &str)], name: String| {
                let mut f = vec![("case", case.as_str())];
                f.extend_from_slice(filter);
                let rows = select(&t, &f);
                Series {
                    name,
                    points: rows
                        .iter()
                        .map(|r| (t.num(r, "wall_s").max(1e-6), t.num(r, "error_l2")))
                        .collect(),
                    markers_only: false,
                }
            };
            let by_config: Vec<Series> = t
                .distinct("config")
                .iter()
                .map(|c| {
                    let scheme = t
                        .rows
                        .iter()
                        .find(|r| t.get(r, "config") == c)
                        .map(|r| t.get(r, "scheme").to_string())
                        .unwrap_or_default();
                    line(
                        &[("config", c), ("h_over_dx", "1.3")],
                        if c.starts_with(&scheme) {
                            c.clone()
                        } else {
                            format!("{scheme} {c}")
                        },
                    )
                })
                .filter(|s| !s.points.is_empty())
                .collect();
            let path = out(
                &dir,
                &format!("work_precision_{case}_integrators.png"),
                written,
            );
            lines(
                &path,
                &Axes {
                    title: &format!(
                        "heat work–precision, {case}, h/Δx = 1.3 (each line refines n)"
                    ),
                    x_label: "wall time [s]",
                    y_label: "L2 error (relative)",
                    log_x: true,
                    log_y: true,
                },
                &by_config,
                &[],
            )?;
            let by_ratio: Vec<Series> = t
                .distinct("h_over_dx")
                .iter()
                .map(|hd| {
                    line(
                        &[("config", "explicit 0.9/S"), ("h_over_dx", hd)],
                        format!("explicit 0.9/S, h/Δx = {hd}"),
                    )
                })
                .filter(|s| !s.points.is_empty())
                .collect();
            let path = out(
                &dir,
                &format!("work_precision_{case}_h_over_dx.png"),
                written,
            );
            lines(
                &path,
                &Axes {
                    title: &format!(
                        "heat work–precision, {case}: smoothing length (each line refines n)"
                    ),
                    x_label: "wall time [s]",
                    y_label: "L2 error (relative)",
                    log_x: true,
                    log_y: true,
                },
                &by_ratio,
                &[],
            )?;
        }
    }
    if let Some(t) = Table::read(
        &dir.join("substitution.csv"),
        Columns {
            text: &[],
            numbers: &[
                "t_over_tau",
                "max_error_c",
                "rms_error_c",
                "particles_full",
                "particles_substituted",
                "wall_full_s",
                "wall_substituted_s",
            ],
        },
    )? {
        let rows = &t.rows;
        let speedup: Vec<f64> = rows
            .iter()
            .map(|r| t.num(r, "wall_full_s") / t.num(r, "wall_substituted_s"))
            .collect();
        let last = rows
            .last()
            .map(|r| {
                (
                    t.num(r, "particles_full"),
                    t.num(r, "particles_substituted"),
                )
            })
            .unwrap_or((0.0, 0.0));
        let title = format!(
            "Eq. 11 substitution vs full domain ({} vs {} particles, {:.2}x faster)",
            last.0,
            last.1,
            speedup.last().copied().unwrap_or(f64::NAN)
        );
        let series = vec![
            Series {
                name: "max error [°C]".into(),
                points: rows
                    .iter()
                    .map(|r| (t.num(r, "t_over_tau"), t.num(r, "max_error_c")))
                    .collect(),
                markers_only: false,
            },
            Series {
                name: "rms error [°C]".into(),
                points: rows
                    .iter()
                    .map(|r| (t.num(r, "t_over_tau"), t.num(r, "rms_error_c")))
                    .collect(),
                markers_only: false,
            },
        ];
        let path = out(&dir, "substitution.png", written);
        lines(
            &path,
            &Axes {
                title: &title,
                x_label: "t / τ   (τ = L²/α of the high region)",
                y_label: "temperature error in the high region [°C]",
                log_x: true,
                log_y: true,
            },
            &series,
            &[],
        )?;
    }
    if let Some(t) = Table::read(
        &dir.join("substitution_robin.csv"),
        Columns {
            text: &["conductivity_ratio"],
            numbers: &["n", "error_vs_robin", "error_vs_dirichlet"],
        },
    )? {
        let mut series = Vec::new();
        for ratio in t.distinct("conductivity_ratio") {
            let rows = select(&t, &[("conductivity_ratio", &ratio)]);
            series.push(Series {
                name: format!("k̄/k = {ratio}: vs Robin(H implied)"),
                points: rows
                    .iter()
                    .map(|r| (t.num(r, "n"), t.num(r, "error_vs_robin")))
                    .collect(),
                markers_only: false,
            });
            series.push(Series {
                name: format!("k̄/k = {ratio}: vs Dirichlet"),
                points: rows
                    .iter()
                    .map(|r| (t.num(r, "n"), t.num(r, "error_vs_dirichlet")))
                    .collect(),
                markers_only: true,
            });
        }
        let path = out(&dir, "substitution_robin.png", written);
        lines(
            &path,
            &Axes {
                title: "Eq. 11 half-space: against Robin and Dirichlet solutions",
                x_label: "particles per unit length n",
                y_label: "rms error",
                log_x: true,
                log_y: true,
            },
            &series,
            &[1.0],
        )?;
    }
    if let Some(t) = Table::read(
        &dir.join("stability.csv"),
        Columns {
            text: &["scheme", "dim", "layout"],
            numbers: &["c_stability"],
        },
    )? {
        let mut series = Vec::new();
        for scheme in t.distinct("scheme") {
            for dim in ["1", "2", "3"] {
                let rows = select(&t, &[("scheme", &scheme), ("dim", dim)]);
                let jitter = |l: &str| {
                    if l == "regular" {
                        0.0
                    } else {
                        l.trim_start_matches("jitter").parse().unwrap_or(f64::NAN)
                    }
                };
                series.push(Series {
                    name: format!("{scheme}, {dim}D: C = (2/λ) α/h²"),
                    points: rows
                        .iter()
                        .map(|r| (jitter(t.get(r, "layout")), t.num(r, "c_stability")))
                        .collect(),
                    markers_only: false,
                });
            }
        }
        let path = out(&dir, "stability.png", written);
        lines(
            &path,
            &Axes {
                title: "largest stable forward-Euler step, dt = C h²/α (h = smoothing length)",
                x_label: "jitter amplitude [Δx]",
                y_label: "C",
                log_x: false,
                log_y: false,
            },
            &series,
            &[],
        )?;
    }
    Ok(())
}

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
                name: "predicted: glass surface reaches the dew point".into(),
                points: col("predicted_onset_time_s"),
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
