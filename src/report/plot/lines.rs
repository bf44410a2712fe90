//! Line plots: load-deflection curves, the moves of a refine, and model B's
//! traversal history.

use super::draw::*;
use super::scatter::draw_mark;
use super::scatter::*;
use crate::model::error::Result;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// One series of a line plot: a curve, or measured points as markers.
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    /// Markers (measured points) instead of a line.
    pub marks: bool,
    /// Its colour (series of one pressure share one).
    pub colour: usize,
}

/// One panel: axis labels and its series.
pub struct Panel {
    pub x_desc: String,
    pub y_desc: String,
    pub series: Vec<Series>,
}

/// One or more x-y curves (and measured points) with axis labels.
pub fn curves(
    path: &Path,
    format: ImageFormat,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    series: &[Series],
) -> Result<()> {
    render!(
        path,
        format,
        (800, 500),
        draw_curves(title, x_desc, y_desc, series)
    )
}

/// Panels of curves stacked under one title (`fit`: one per measured
/// quantity).
pub fn panels(path: &Path, format: ImageFormat, title: &str, panels: &[Panel]) -> Result<()> {
    let h = 40 + 380 * panels.len().max(1) as u32;
    render!(path, format, (800, h), draw_panels(title, panels))
}

fn draw_panels<DB: DrawingBackend>(root: &Area<DB>, title: &str, panels: &[Panel]) -> Result<()> {
    let (head, body) = root.split_vertically(40);
    head.draw(&Text::new(title.to_string(), (16, 12), ("sans-serif", 16)))
        .map_err(err)?;
    for (area, p) in body
        .split_evenly((panels.len().max(1), 1))
        .iter()
        .zip(panels)
    {
        draw_curves(area, "", &p.x_desc, &p.y_desc, &p.series)?;
    }
    Ok(())
}

fn draw_curves<DB: DrawingBackend>(
    root: &Area<DB>,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    series: &[Series],
) -> Result<()> {
    let ((x0, x1), (y0, y1)) = padded_bounds(series.iter().flat_map(|s| s.points.iter().copied()));
    let mut chart = xy_chart(root, title, x0..x1, y0..y1, x_desc, y_desc)?;
    for s in series {
        let colour = Palette99::pick(s.colour).to_rgba();
        let name = s.name.as_str();
        if s.marks {
            chart
                .draw_series(s.points.iter().map(|&p| {
                    EmptyElement::at(p)
                        + Circle::new((0, 0), 5, colour.filled())
                        + Circle::new((0, 0), 5, BLACK.stroke_width(1))
                }))
                .map_err(err)?
                .label(name)
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, colour.filled()));
        } else {
            chart
                .draw_series(LineSeries::new(
                    s.points.iter().cloned(),
                    colour.stroke_width(2),
                ))
                .map_err(err)?
                .label(name)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour));
        }
    }
    // a single curve too: its legend names its kinematics
    if !series.is_empty() {
        draw_legend(&mut chart)?;
    }
    Ok(())
}

/// A design that moved between two evaluations: from the linear mode's
/// objectives to the nonlinear mode's (`refine`).
pub struct Move {
    pub from: (f64, f64),
    pub to: (f64, f64),
    /// On the front of the second evaluation.
    pub front: bool,
    /// Outside a constraint in the second evaluation.
    pub infeasible: bool,
}

/// How far each design moved: a grey line from its first position (hollow
/// circle) to its second (filled: red with a ring on the new front, light
/// blue off it).
pub fn moves(
    path: &Path,
    format: ImageFormat,
    title: &str,
    labels: &[String; 2],
    m: &[Move],
) -> Result<()> {
    render!(path, format, (1100, 640), draw_moves(title, labels, m))
}

fn draw_moves<DB: DrawingBackend>(
    root: &Area<DB>,
    title: &str,
    labels: &[String; 2],
    m: &[Move],
) -> Result<()> {
    let (head, body) = root.split_vertically(34);
    head.draw(&Text::new(title.to_string(), (16, 10), ("sans-serif", 15)))
        .map_err(err)?;
    let (main, side) = body.split_horizontally(860);
    if m.is_empty() {
        // no axes to draw: say why instead of an empty 0-1 frame
        let style = ("sans-serif", 15)
            .into_font()
            .into_text_style(&main)
            .pos(Pos::new(HPos::Center, VPos::Center));
        let (w, h) = main.dim_in_pixel();
        main.draw(&Text::new(
            "no candidate has nonlinear objectives to draw: every solve failed (see the status \
             column of pareto-nonlinear.csv)",
            (w as i32 / 2 + 120, h as i32 / 2),
            style,
        ))
        .map_err(err)?;
        return Ok(());
    }
    let ((x0, x1), (y0, y1)) = padded_bounds(m.iter().flat_map(|v| [v.from, v.to]));
    let mut chart = xy_chart(&main, "", x0..x1, y0..y1, &labels[0], &labels[1])?;
    chart
        .draw_series(
            m.iter()
                .map(|v| PathElement::new(vec![v.from, v.to], GREY.stroke_width(1))),
        )
        .map_err(err)?;
    chart
        .draw_series(
            m.iter()
                .map(|v| Circle::new(v.from, 3, GREY.stroke_width(1))),
        )
        .map_err(err)?;
    let kind = |v: &Move| match (v.infeasible, v.front) {
        (true, _) => Mark::Infeasible,
        (false, true) => Mark::Front,
        (false, false) => Mark::Dominated,
    };
    for k in [Mark::Infeasible, Mark::Dominated, Mark::Front] {
        let front = k == Mark::Front;
        chart
            .draw_series(
                m.iter()
                    .filter(|v| kind(v) == k)
                    .map(|v| Circle::new(v.to, k.radius(), k.fixed_colour().filled())),
            )
            .map_err(err)?;
        if front {
            chart
                .draw_series(
                    m.iter()
                        .filter(|v| v.front)
                        .map(|v| Circle::new(v.to, k.radius(), BLACK.stroke_width(1))),
                )
                .map_err(err)?;
        }
    }
    let style = ("sans-serif", 13)
        .into_font()
        .into_text_style(&side)
        .pos(Pos::new(HPos::Left, VPos::Center));
    let count = |k: Mark| m.iter().filter(|v| kind(v) == k).count();
    let rows: [(Option<Mark>, String); 4] = [
        (None, format!("linear ({})", m.len())),
        (
            Some(Mark::Infeasible),
            format!("nonlinear, infeasible ({})", count(Mark::Infeasible)),
        ),
        (
            Some(Mark::Dominated),
            format!("nonlinear, dominated ({})", count(Mark::Dominated)),
        ),
        (
            Some(Mark::Front),
            format!("nonlinear front ({})", count(Mark::Front)),
        ),
    ];
    for (n, (k, text)) in rows.into_iter().enumerate() {
        let y = 16 + 20 * n as i32;
        match k {
            Some(k) => draw_mark(&side, (20, y), k, k.fixed_colour())?,
            None => side
                .draw(&Circle::new((20, y), 3, GREY.stroke_width(1)))
                .map_err(err)?,
        }
        side.draw(&Text::new(text, (32, y), style.clone()))
            .map_err(err)?;
    }
    Ok(())
}

/// The seed's Fig. 17 quantities against time: obstacle height under the
/// axle, vertical axle displacement, horizontal and vertical force.
pub fn history(
    path: &Path,
    format: ImageFormat,
    r: &crate::solvers::obstacle::ObstacleReport,
    run: &crate::solvers::obstacle::Run,
) -> Result<()> {
    render!(path, format, (900, 980), draw_history(r, run))
}

fn draw_history<DB: DrawingBackend>(
    root: &Area<DB>,
    r: &crate::solvers::obstacle::ObstacleReport,
    run: &crate::solvers::obstacle::Run,
) -> Result<()> {
    const LBF: f64 = 4.448_221_615_260_5;
    let (title, body) = root.split_vertically(30);
    title
        .draw(&Text::new(
            format!(
                "{} over {} at {:.1} ft/s, {:.0} lbf, {} segments",
                r.tire,
                r.obstacle,
                r.speed_m_per_s / 0.3048,
                r.static_load_N / LBF,
                r.segments
            ),
            (20, 8),
            ("sans-serif", 16),
        ))
        .map_err(err)?;
    let h = &run.history;
    let t: Vec<f64> = h.iter().map(|s| s.t).collect();
    let series: [(&str, Vec<f64>); 4] = [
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
            h.iter().map(|s| s.fx / LBF).collect(),
        ),
        (
            "vertical force on the axle fz (lbf)",
            h.iter().map(|s| s.fz / LBF).collect(),
        ),
    ];
    let panels = body.split_evenly((series.len(), 1));
    let t1 = t.last().copied().unwrap_or(1.0).max(1e-6);
    for (area, (name, v)) in panels.iter().zip(series.iter()) {
        let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let pad = ((hi - lo).abs() * 0.08).max(1e-3);
        let mut chart = xy_chart(area, "", 0.0..t1, (lo - pad)..(hi + pad), "time (s)", name)?;
        // a segment leaving contact is a jump: drawn thin, the pieces
        // between thick (a thick line's mitred corner at a jump spikes
        // far past the value, out of the frame)
        let jump = 0.05 * (hi - lo);
        let points: Vec<(f64, f64)> = t.iter().cloned().zip(v.iter().cloned()).collect();
        let mut start = 0;
        for i in 1..=points.len() {
            if i == points.len() || (points[i].1 - points[i - 1].1).abs() > jump {
                chart
                    .draw_series(LineSeries::new(
                        points[start..i].iter().copied(),
                        BLUE.stroke_width(2),
                    ))
                    .map_err(err)?;
                if i < points.len() {
                    chart
                        .draw_series(std::iter::once(PathElement::new(
                            vec![points[i - 1], points[i]],
                            BLUE.stroke_width(1),
                        )))
                        .map_err(err)?;
                }
                start = i;
            }
        }
    }
    Ok(())
}
