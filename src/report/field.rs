//! A 2D field figure: a scalar on a regular grid as colour bands (each band's edge an isoline) with
//! the velocity as arrows, for the cavity's isotherms and flow.

use std::path::Path;

use plotters::prelude::*;

use super::ReportError;

/// A regular grid of cell-centred values on the unit square.
pub struct Field<'a> {
    /// Cells per side.
    pub cells: usize,
    /// The scalar in `[0, 1]`, row by row from the bottom.
    pub scalar: &'a [f64],
    /// The velocity at the same points.
    pub velocity: &'a [(f64, f64)],
}

/// Draws `field` into a PNG at `path`: `bands` colour bands of the scalar (blue at 0, red at 1) and
/// an arrow at every other point, scaled so that the fastest is 1.8 cells long.
pub fn draw(path: &Path, title: &str, field: &Field, bands: usize) -> Result<(), ReportError> {
    let err = |e: String| ReportError(format!("{}: {e}", path.display()));
    let root = BitMapBackend::new(path, (760, 800)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(54)
        .build_cartesian_2d(0.0..1.0f64, 0.0..1.0f64)
        .map_err(|e| err(e.to_string()))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(6)
        .y_labels(6)
        .x_desc("x / L")
        .y_desc("y / L")
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .draw()
        .map_err(|e| err(e.to_string()))?;
    let n = field.cells;
    let d = 1.0 / n as f64;
    let colour = |s: f64| {
        let band = ((s.clamp(0.0, 1.0) * bands as f64).floor() as usize).min(bands - 1);
        let t = (band as f64 + 0.5) / bands as f64;
        RGBColor(
            (40.0 + 215.0 * t) as u8,
            (60.0 + 120.0 * (1.0 - (2.0 * t - 1.0).abs())) as u8,
            (255.0 - 215.0 * t) as u8,
        )
    };
    chart
        .draw_series((0..n * n).map(|k| {
            let (ix, iy) = (k % n, k / n);
            let (x, y) = (ix as f64 * d, iy as f64 * d);
            Rectangle::new([(x, y), (x + d, y + d)], colour(field.scalar[k]).filled())
        }))
        .map_err(|e| err(e.to_string()))?;
    let vmax = field
        .velocity
        .iter()
        .map(|(u, v)| (u * u + v * v).sqrt())
        .fold(0.0, f64::max)
        .max(1e-300);
    let scale = 1.8 * d / vmax;
    for k in (0..n * n).filter(|k| (k % n).is_multiple_of(2) && (k / n).is_multiple_of(2)) {
        let (x, y) = (((k % n) as f64 + 0.5) * d, ((k / n) as f64 + 0.5) * d);
        let (u, v) = field.velocity[k];
        let (tx, ty) = (x + u * scale, y + v * scale);
        let (hx, hy) = (0.3 * (x - tx), 0.3 * (y - ty));
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![
                    (x, y),
                    (tx, ty),
                    (tx + hx - 0.5 * hy, ty + hy + 0.5 * hx),
                    (tx, ty),
                    (tx + hx + 0.5 * hy, ty + hy - 0.5 * hx),
                ],
                BLACK.stroke_width(1),
            )))
            .map_err(|e| err(e.to_string()))?;
    }
    root.present().map_err(|e| err(e.to_string()))?;
    Ok(())
}
