//! SVG pictures with plotters: the footprint pressure map and the midlines at
//! theta = 0 (seed Figs. 8-11), and x-y curves.

use crate::error::{Error, Result};
use crate::loading::LoadReport;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::path::Path;

fn err<E: std::fmt::Display>(e: E) -> Error {
    Error::Plot(e.to_string())
}

type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// An x-y chart on `area` with a caption (none if empty), ranges and
/// labelled axes, its mesh drawn.
fn xy_chart<'a, 'b>(
    area: &'a DrawingArea<SVGBackend<'b>, Shift>,
    caption: &str,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    x_desc: &str,
    y_desc: &str,
) -> Result<Chart<'a, 'b>> {
    let mut b = ChartBuilder::on(area);
    if !caption.is_empty() {
        b.caption(caption, ("sans-serif", 16));
    }
    let mut chart = b
        .margin(10)
        .x_label_area_size(38)
        .y_label_area_size(65)
        .build_cartesian_2d(x, y)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .draw()
        .map_err(err)?;
    Ok(chart)
}

/// Footprint pressure map (left) and undeformed/deformed midlines (right).
pub fn load_plot(r: &LoadReport, path: &Path) -> Result<()> {
    let root = SVGBackend::new(path, (1100, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let (left, right) = root.split_horizontally(600);
    let in_ = 0.0254;
    let cells = &r.footprint;
    let p_max = cells
        .iter()
        .map(|c| c.pressure_Pa)
        .fold(0.0, f64::max)
        .max(1.0);
    let xr = cells.iter().map(|c| c.x_m.abs()).fold(0.0, f64::max) / in_ * 1.1 + 0.1;
    let yr = cells.iter().map(|c| c.y_m.abs()).fold(0.0, f64::max) / in_ * 1.2 + 0.1;
    let caption = format!(
        "{}: footprint, {:.0} lbf at {:.2} in (max {:.1} psi)",
        r.tire,
        r.figures.load_N / 4.448_221_615_260_5,
        r.figures.deflection_m / in_,
        p_max / 6894.757
    );
    let mut chart = xy_chart(
        &left,
        &caption,
        -xr..xr,
        -yr..yr,
        "along the road (in)",
        "across (in)",
    )?;
    // cell half-sizes from the grid spacing of the data
    // x = rho_t sin(theta) differs slightly from s-station to s-station:
    // take the cell length from the theta spacing at the tread radius
    let theta_max = cells.iter().map(|c| c.theta_rad.abs()).fold(0.0, f64::max);
    let radius = xr / 1.1 / theta_max.sin().max(1e-9);
    let dx = half_spacing(cells.iter().map(|c| c.theta_rad)) * radius;
    let dy = mean_half_spacing(cells.iter().map(|c| c.y_m / in_));
    chart
        .draw_series(cells.iter().filter(|c| c.pressure_Pa > 0.0).map(|c| {
            let (x, y) = (c.x_m / in_, c.y_m / in_);
            let colour = ViridisRGB::get_color(c.pressure_Pa / p_max);
            Rectangle::new([(x - dx, y - dy), (x + dx, y + dy)], colour.filled())
        }))
        .map_err(err)?;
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
    let mut chart = xy_chart(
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
    root.present().map_err(err)?;
    Ok(())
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

/// The series legend, on a translucent white box.
fn draw_legend<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>) -> Result<()> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(err)
}

/// The x and y ranges of some points, widened by 5 % (a unit square when
/// there are none).
fn padded_bounds(pts: impl Iterator<Item = (f64, f64)>) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (x, y) in pts.filter(|p| p.0.is_finite() && p.1.is_finite()) {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    if !x0.is_finite() {
        return ((0.0, 1.0), (0.0, 1.0));
    }
    let pad = |a: f64, b: f64| {
        let d = (b - a).abs().max(1e-12 * a.abs().max(1.0)) * 0.05;
        (a - d, b + d)
    };
    (pad(x0, x1), pad(y0, y1))
}

/// One or more x-y curves with axis labels.
pub fn curves(
    path: &Path,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    series: &[(&str, Vec<(f64, f64)>)],
) -> Result<()> {
    let root = SVGBackend::new(path, (800, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let ((x0, x1), (y0, y1)) = padded_bounds(series.iter().flat_map(|s| s.1.iter().copied()));
    let mut chart = xy_chart(&root, title, x0..x1, y0..y1, x_desc, y_desc)?;
    for (i, (name, pts)) in series.iter().enumerate() {
        let colour = Palette99::pick(i).to_rgba();
        chart
            .draw_series(LineSeries::new(pts.iter().cloned(), colour.stroke_width(2)))
            .map_err(err)?
            .label(*name)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour));
    }
    if series.len() > 1 {
        draw_legend(&mut chart)?;
    }
    root.present().map_err(err)?;
    Ok(())
}

/// Scatter of the feasible designs (grey) and the Pareto front (coloured by
/// the third objective when there is one).
pub fn scatter_front(
    path: &Path,
    x_desc: &str,
    y_desc: &str,
    colour_desc: Option<&str>,
    feasible: &[(f64, f64, f64)],
    front: &[(f64, f64, f64)],
) -> Result<()> {
    let root = SVGBackend::new(path, (800, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let ((x0, x1), (y0, y1)) = padded_bounds(feasible.iter().chain(front).map(|p| (p.0, p.1)));
    let title = match colour_desc {
        Some(c) => format!("Pareto front (colour: {c})"),
        None => "Pareto front".to_string(),
    };
    let mut chart = xy_chart(&root, &title, x0..x1, y0..y1, x_desc, y_desc)?;
    chart
        .draw_series(
            feasible
                .iter()
                .map(|p| Circle::new((p.0, p.1), 3, RGBColor(180, 180, 180).filled())),
        )
        .map_err(err)?
        .label("feasible designs")
        .legend(|(x, y)| Circle::new((x + 10, y), 3, RGBColor(180, 180, 180).filled()));
    let (z0, z1) = front
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.2), b.max(p.2))
        });
    chart
        .draw_series(front.iter().map(|p| {
            let t = if z1 > z0 { (p.2 - z0) / (z1 - z0) } else { 0.5 };
            let colour = if colour_desc.is_some() {
                ViridisRGB::get_color(t)
            } else {
                RED
            };
            Circle::new((p.0, p.1), 5, colour.filled())
        }))
        .map_err(err)?
        .label("Pareto front")
        .legend(|(x, y)| Circle::new((x + 10, y), 5, RED.filled()));
    draw_legend(&mut chart)?;
    root.present().map_err(err)?;
    Ok(())
}

/// The seed's Fig. 17 quantities against time: obstacle height under the
/// axle, vertical axle displacement, horizontal force.
pub fn history(
    path: &Path,
    r: &crate::obstacle::ObstacleReport,
    run: &crate::obstacle::Run,
) -> Result<()> {
    let root = SVGBackend::new(path, (900, 760)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let (title, body) = root.split_vertically(30);
    title
        .draw(&Text::new(
            format!(
                "{} over {} at {:.1} ft/s, {:.0} lbf, {} segments",
                r.tire,
                r.obstacle,
                r.speed_m_per_s / 0.3048,
                r.static_load_N / 4.448_221_615_260_5,
                r.segments
            ),
            (20, 8),
            ("sans-serif", 16),
        ))
        .map_err(err)?;
    let panels = body.split_evenly((3, 1));
    let h = &run.history;
    let t: Vec<f64> = h.iter().map(|s| s.t).collect();
    let series: [(&str, Vec<f64>); 3] = [
        (
            "obstacle height under the axle (in)",
            h.iter().map(|s| s.ground / 0.0254).collect(),
        ),
        (
            "vertical axle displacement z (in)",
            h.iter().map(|s| s.z / 0.0254).collect(),
        ),
        (
            "horizontal force on the axle fx (lbf)",
            h.iter().map(|s| s.fx / 4.448_221_615_260_5).collect(),
        ),
    ];
    let t1 = t.last().copied().unwrap_or(1.0).max(1e-6);
    for (area, (name, v)) in panels.iter().zip(series.iter()) {
        let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let pad = ((hi - lo).abs() * 0.08).max(1e-3);
        let mut chart = xy_chart(area, "", 0.0..t1, (lo - pad)..(hi + pad), "time (s)", name)?;
        chart
            .draw_series(LineSeries::new(
                t.iter().cloned().zip(v.iter().cloned()),
                BLUE.stroke_width(2),
            ))
            .map_err(err)?;
    }
    root.present().map_err(err)?;
    Ok(())
}
