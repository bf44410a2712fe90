//! Scatter plots of results columns: one view, or the pairwise views of
//! three objectives, with the front marked and a colour bar.

use super::draw::*;
use crate::model::error::Result;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// What a scatter mark stands for (drawn in this order, the front on top).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Mark {
    /// Evaluated, outside a constraint: grey.
    Infeasible,
    /// Feasible but dominated: light blue.
    Dominated,
    /// A point of a plot without a front: one colour, or the colour column.
    Plain,
    /// Non-dominated: the colour column's colour, or red.
    Front,
}

pub const GREY: RGBColor = RGBColor(160, 160, 160);
pub const LIGHT: RGBColor = RGBColor(166, 206, 227);
pub const PLAIN: RGBColor = RGBColor(31, 119, 180);
pub const FRONT: RGBColor = RGBColor(215, 48, 39);

impl Mark {
    pub(super) fn radius(self) -> i32 {
        match self {
            Mark::Infeasible | Mark::Dominated => 3,
            Mark::Plain => 4,
            Mark::Front => 5,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Mark::Infeasible => "infeasible",
            Mark::Dominated => "dominated",
            Mark::Plain => "designs",
            Mark::Front => "Pareto front",
        }
    }

    /// The colour column applies to the front (or to every point of a plot
    /// without a front).
    fn coloured(self) -> bool {
        matches!(self, Mark::Plain | Mark::Front)
    }

    pub(super) fn fixed_colour(self) -> RGBColor {
        match self {
            Mark::Infeasible => GREY,
            Mark::Dominated => LIGHT,
            Mark::Plain => PLAIN,
            Mark::Front => FRONT,
        }
    }
}

/// A scatter plot: each point's values (one per column in `labels`), its
/// mark; `colour`: index of the column that colours the front (or every
/// point when there is no front).
pub struct Scatter {
    pub title: String,
    pub labels: Vec<String>,
    pub points: Vec<(Vec<f64>, Mark)>,
    pub colour: Option<usize>,
    /// Lines under the legend (what was left out and why).
    pub notes: Vec<String>,
    /// Add the pairwise views of the first three columns below the main one.
    pub pairs: bool,
    /// A point to ring and name (the front's `front_rank` 1): its index in
    /// `points` and its legend text.
    pub highlight: Option<(usize, String)>,
}

impl Scatter {
    fn colour_scale(&self) -> Option<ColourScale> {
        let c = self.colour?;
        let values = self
            .points
            .iter()
            .filter(|p| p.1.coloured())
            .map(|p| p.0[c]);
        let whose = if self.points.iter().any(|p| p.1 == Mark::Front) {
            "the front"
        } else {
            "the points"
        };
        let values: Vec<f64> = values.collect();
        Some(ColourScale::of_values(
            self.labels[c].clone(),
            &values,
            vec![format!("range of {whose}")],
        ))
    }
}

/// Draw a scatter plot: the main view (first two columns), to its right the
/// legend (outside the plotting area) and the colour bar, below it the
/// pairwise views when asked.
pub fn scatter(path: &Path, format: ImageFormat, s: &Scatter) -> Result<()> {
    let pairs = s.pairs && s.labels.len() >= 3;
    let size = if pairs { (1100, 960) } else { (1100, 600) };
    render!(path, format, size, draw_scatter(s, pairs))
}

fn draw_scatter<DB: DrawingBackend>(root: &Area<DB>, s: &Scatter, pairs: bool) -> Result<()> {
    let (title, body) = root.split_vertically(34);
    title
        .draw(&Text::new(s.title.clone(), (16, 10), ("sans-serif", 17)))
        .map_err(err)?;
    let (top, bottom) = if pairs {
        body.split_vertically(566)
    } else {
        let h = body.dim_in_pixel().1;
        body.split_vertically(h)
    };
    let (main, side) = top.split_horizontally(820);
    let cs = s.colour_scale();
    scatter_panel(&main, s, 0, 1, cs.as_ref())?;
    // legend: one row per kind of mark drawn, the mark as in the plot
    let mut y = 16;
    let font = ("sans-serif", 13).into_font();
    let style = font
        .into_text_style(&side)
        .pos(Pos::new(HPos::Left, VPos::Center));
    let mut kinds: Vec<Mark> = s.points.iter().map(|p| p.1).collect();
    kinds.sort();
    kinds.dedup();
    for k in kinds {
        let n = s.points.iter().filter(|p| p.1 == k).count();
        let fill = match (&cs, k.coloured()) {
            (Some(c), true) => c.colour((c.lo + c.hi) / 2.0),
            _ => k.fixed_colour(),
        };
        draw_mark(&side, (20, y), k, fill)?;
        let text = if cs.is_some() && k.coloured() {
            format!("{} ({n}), colour:", k.name())
        } else {
            format!("{} ({n})", k.name())
        };
        side.draw(&Text::new(text, (32, y), style.clone()))
            .map_err(err)?;
        y += 20;
    }
    if let Some((_, text)) = &s.highlight {
        draw_highlight(&side, (20, y))?;
        side.draw(&Text::new(text.clone(), (36, y), style.clone()))
            .map_err(err)?;
        y += 20;
    }
    for line in &s.notes {
        side.draw(&Text::new(line.clone(), (12, y), style.clone()))
            .map_err(err)?;
        y += 18;
    }
    if let Some(c) = &cs {
        let (_, rest) = side.split_vertically(y + 4);
        colour_bar(&rest, c)?;
    }
    if pairs {
        // the views the main one (0 against 1) does not show
        let panels = bottom.split_evenly((1, 2));
        for (area, (i, j)) in panels.iter().zip([(0, 2), (1, 2)]) {
            scatter_panel(area, s, i, j, cs.as_ref())?;
        }
    }
    Ok(())
}

/// A filled circle, with a black ring when it is a front mark.
pub(super) fn draw_mark<DB: DrawingBackend>(
    area: &Area<DB>,
    at: (i32, i32),
    k: Mark,
    fill: RGBColor,
) -> Result<()> {
    area.draw(&Circle::new(at, k.radius(), fill.filled()))
        .map_err(err)?;
    if k == Mark::Front {
        area.draw(&Circle::new(at, k.radius(), BLACK.stroke_width(1)))
            .map_err(err)?;
    }
    Ok(())
}

/// The ring around a highlighted point.
fn draw_highlight<DB: DrawingBackend>(area: &Area<DB>, at: (i32, i32)) -> Result<()> {
    area.draw(&Circle::new(at, 9, BLACK.stroke_width(2)))
        .map_err(err)
}

/// Columns `i` (x) and `j` (y) of every point, by mark, the front on top,
/// the highlighted point ringed.
fn scatter_panel<DB: DrawingBackend>(
    area: &Area<DB>,
    s: &Scatter,
    i: usize,
    j: usize,
    cs: Option<&ColourScale>,
) -> Result<()> {
    let finite = |p: &&(Vec<f64>, Mark)| p.0[i].is_finite() && p.0[j].is_finite();
    let ((x0, x1), (y0, y1)) =
        padded_bounds(s.points.iter().filter(finite).map(|p| (p.0[i], p.0[j])));
    let mut chart = xy_chart(area, "", x0..x1, y0..y1, &s.labels[i], &s.labels[j])?;
    for k in [Mark::Infeasible, Mark::Dominated, Mark::Plain, Mark::Front] {
        let pts: Vec<&(Vec<f64>, Mark)> = s
            .points
            .iter()
            .filter(finite)
            .filter(|p| p.1 == k)
            .collect();
        chart
            .draw_series(pts.iter().map(|p| {
                let fill = match (cs, s.colour, k.coloured()) {
                    (Some(c), Some(ci), true) => c.colour(p.0[ci]),
                    _ => k.fixed_colour(),
                };
                Circle::new((p.0[i], p.0[j]), k.radius(), fill.filled())
            }))
            .map_err(err)?;
        if k == Mark::Front {
            chart
                .draw_series(
                    pts.iter()
                        .map(|p| Circle::new((p.0[i], p.0[j]), k.radius(), BLACK.stroke_width(1))),
                )
                .map_err(err)?;
        }
    }
    if let Some((k, _)) = &s.highlight {
        let p = &s.points[*k].0;
        if p[i].is_finite() && p[j].is_finite() {
            chart
                .draw_series(std::iter::once(Circle::new(
                    (p[i], p[j]),
                    9,
                    BLACK.stroke_width(2),
                )))
                .map_err(err)?;
        }
    }
    Ok(())
}
