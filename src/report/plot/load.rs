//! The `load` plot: the footprint pressure map and the midlines at theta = 0.

use super::draw::*;
use crate::model::error::Result;
use crate::model::units::{self, Dim};
use crate::solvers::loading::{FootprintCell, LoadReport};
use plotters::prelude::*;
use std::path::Path;

/// Footprint pressure map with its colour bar (left) and undeformed /
/// deformed midlines (right).
pub fn load_plot(
    r: &LoadReport,
    scale: &PressureScale,
    path: &Path,
    format: ImageFormat,
) -> Result<()> {
    render!(path, format, (1200, 500), draw_load(r, scale))
}

fn draw_load<DB: DrawingBackend>(
    root: &Area<DB>,
    r: &LoadReport,
    scale: &PressureScale,
) -> Result<()> {
    let (left, right) = root.split_horizontally(700);
    let (map, bar) = left.split_horizontally(590);
    let in_ = 0.0254;
    let cells = &r.footprint;
    let p_max = cells.iter().map(|c| c.pressure_Pa).fold(0.0, f64::max);
    let cs = scale.scale(p_max.max(1.0));
    let unit = scale.fixed.map_or("psi", |f| f.2);
    let xr = cells.iter().map(|c| c.x_m.abs()).fold(0.0, f64::max) / in_ * 1.1 + 0.1;
    let yr = cells.iter().map(|c| c.y_m.abs()).fold(0.0, f64::max) / in_ * 1.2 + 0.1;
    let caption = format!(
        "{}: footprint, {:.0} lbf at {:.2} in (max {:.1} {unit})",
        r.tire,
        r.figures.load_N / 4.448_221_615_260_5,
        r.figures.deflection_m / in_,
        units::to_unit(p_max, Dim::Pressure, unit)
    );
    let mut chart = equal_chart(
        &map,
        &caption,
        -xr..xr,
        -yr..yr,
        "along the road (in)",
        "across (in)",
    )?;
    let (dx, dy) = cell_half_sizes_in(cells);
    chart
        .draw_series(cells.iter().filter(|c| c.pressure_Pa > 0.0).map(|c| {
            let (x, y) = (c.x_m / in_, c.y_m / in_);
            let colour = cs.colour(units::to_unit(c.pressure_Pa, Dim::Pressure, unit));
            Rectangle::new([(x - dx, y - dy), (x + dx, y + dy)], colour.filled())
        }))
        .map_err(err)?;
    colour_bar(&bar, &cs)?;
    let m = &r.midline;
    let rho = |v: &[f64]| v.iter().map(|x| x / in_).collect::<Vec<_>>();
    let (r0, r1) = (rho(&m.rho_m), rho(&m.rho_deformed_m));
    let (z0, z1) = (rho(&m.z_m), rho(&m.z_deformed_m));
    let lo = r0.iter().chain(&r1).cloned().fold(f64::INFINITY, f64::min) - 0.5;
    let hi = r0
        .iter()
        .chain(&r1)
        .cloned()
        .fold(f64::NEG_INFINITY, f64::max)
        + 0.5;
    let zw = z0.iter().chain(&z1).map(|z| z.abs()).fold(0.0, f64::max) + 0.5;
    let mut chart = equal_chart(
        &right,
        "midline at the patch centre",
        -zw..zw,
        lo..hi,
        "lateral z (in)",
        "radius rho (in)",
    )?;
    for (name, colour, z, r) in [
        ("undeformed", BLUE, &z0, &r0),
        ("inflated and loaded", RED, &z1, &r1),
    ] {
        chart
            .draw_series(LineSeries::new(
                z.iter().cloned().zip(r.iter().cloned()),
                colour,
            ))
            .map_err(err)?
            .label(name)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour));
    }
    draw_legend(&mut chart)?;
    Ok(())
}

/// The half-sizes of a footprint cell along and across the road, in inches,
/// from the grid spacing of the data: x = rho_t sin(theta) differs slightly
/// from s-station to s-station, so the cell length comes from the theta
/// spacing at the tread radius.
pub(crate) fn cell_half_sizes_in(cells: &[FootprintCell]) -> (f64, f64) {
    let in_ = 0.0254;
    let xr = cells.iter().map(|c| c.x_m.abs()).fold(0.0, f64::max) / in_ * 1.1 + 0.1;
    let theta_max = cells.iter().map(|c| c.theta_rad.abs()).fold(0.0, f64::max);
    let radius = xr / 1.1 / theta_max.sin().max(1e-9);
    let dx = half_spacing(cells.iter().map(|c| c.theta_rad)) * radius;
    let dy = mean_half_spacing(cells.iter().map(|c| c.y_m / in_));
    (dx, dy)
}

/// Half the mean spacing between distinct values (rows of unequal spacing
/// then neither gap nor overlap much).
fn mean_half_spacing(v: impl Iterator<Item = f64>) -> f64 {
    let mut xs: Vec<f64> = v.collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    match xs.len() {
        0 | 1 => 0.1,
        n => 0.5 * (xs[n - 1] - xs[0]) / (n - 1) as f64,
    }
}

/// Half the smallest positive spacing between distinct values.
fn half_spacing(v: impl Iterator<Item = f64>) -> f64 {
    let mut xs: Vec<f64> = v.collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    xs.windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::INFINITY, f64::min)
        .min(1.0)
        * 0.5
}
