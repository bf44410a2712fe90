//! The sensitivity picture: one row per output, one column per axis, each
//! cell the first-order and total Sobol indices with their intervals.
//!
//! A table of cells rather than a bar chart per output: a sweep has tens
//! of outputs (a bar panel each was a 1260 x 2860 px picture), and an
//! index outside [0, 1], which only estimator noise gives, has no bar to
//! draw: its cell says so and shows the interval instead.

use super::draw::*;
use super::scatter::{GREY, PLAIN};
use crate::model::error::Result;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// An estimate with its interval.
#[derive(Clone, Copy, Debug)]
pub struct Interval {
    pub value: f64,
    pub low: f64,
    pub high: f64,
}

impl Interval {
    /// Inside [0, 1], where a Sobol index lives; outside it is noise.
    fn plausible(&self) -> bool {
        (0.0..=1.0).contains(&self.value)
    }
}

/// The indices of every output: `outputs` holds, per output, its label and
/// per axis (S1, ST).
pub struct IndexTable {
    pub title: String,
    pub axes: Vec<String>,
    pub outputs: Vec<(String, Vec<[Interval; 2]>)>,
    /// Lines under the table (constant outputs left out, rows used).
    pub notes: Vec<String>,
}

const ROW_LABELS: u32 = 300;
const COLUMN: u32 = 190;
const HEAD: u32 = 74;
const ROW: u32 = 38;

/// Draw the table to an SVG file.
pub fn indices(path: &Path, t: &IndexTable) -> Result<()> {
    let w = ROW_LABELS + COLUMN * t.axes.len().max(1) as u32 + 20;
    let h = HEAD + ROW * t.outputs.len() as u32 + 20 + 16 * t.notes.len() as u32;
    render!(path, ImageFormat::Svg, (w, h), draw_indices(t))
}

/// An index as the cell prints it: "S1 0.42 [0.39, 0.45]", or, outside
/// [0, 1], "S1 noise [-2.1, 15]" with no value.
pub(crate) fn index_text(name: &str, e: &Interval) -> String {
    let v = |x: f64| format!("{x:.2}");
    if e.plausible() {
        format!("{name} {} [{}, {}]", v(e.value), v(e.low), v(e.high))
    } else {
        format!("{name} noise [{}, {}]", v(e.low), v(e.high))
    }
}

fn draw_indices<DB: DrawingBackend>(root: &Area<DB>, t: &IndexTable) -> Result<()> {
    let font = |size: u32| ("sans-serif", size).into_font();
    root.draw(&Text::new(t.title.clone(), (12, 10), font(16)))
        .map_err(err)?;
    root.draw(&Text::new(
        "shade: ST (total); grey: an index outside [0, 1], estimator noise, with its interval",
        (12, 32),
        font(12),
    ))
    .map_err(err)?;
    // axis names over their columns, in two lines when long
    let centred = |size: u32| {
        font(size)
            .into_text_style(root)
            .pos(Pos::new(HPos::Center, VPos::Center))
    };
    for (k, a) in t.axes.iter().enumerate() {
        let x = (ROW_LABELS + COLUMN * k as u32 + COLUMN / 2) as i32;
        for (i, line) in two_lines(a).iter().enumerate() {
            root.draw(&Text::new(
                line.clone(),
                (x, 52 + 14 * i as i32),
                centred(12),
            ))
            .map_err(err)?;
        }
    }
    let right = font(12)
        .into_text_style(root)
        .pos(Pos::new(HPos::Right, VPos::Center));
    let left = font(11)
        .into_text_style(root)
        .pos(Pos::new(HPos::Left, VPos::Center));
    for (r, (name, cells)) in t.outputs.iter().enumerate() {
        let y0 = (HEAD + ROW * r as u32) as i32;
        root.draw(&Text::new(
            name.clone(),
            (ROW_LABELS as i32 - 10, y0 + ROW as i32 / 2),
            right.clone(),
        ))
        .map_err(err)?;
        for (k, [s1, st]) in cells.iter().enumerate() {
            let x0 = (ROW_LABELS + COLUMN * k as u32) as i32;
            let fill = if st.plausible() {
                // white to blue by ST, light enough to read the text on
                let f = 0.75 * st.value;
                let mix = |c: u8| (255.0 - f * (255.0 - c as f64)).round() as u8;
                RGBColor(mix(PLAIN.0), mix(PLAIN.1), mix(PLAIN.2))
            } else {
                RGBColor(225, 225, 225)
            };
            let cell = [(x0, y0), (x0 + COLUMN as i32, y0 + ROW as i32)];
            root.draw(&Rectangle::new(cell, fill.filled()))
                .map_err(err)?;
            root.draw(&Rectangle::new(cell, GREY.stroke_width(1)))
                .map_err(err)?;
            for (i, (n, e)) in [("S1", s1), ("ST", st)].into_iter().enumerate() {
                let style = if e.plausible() {
                    left.clone()
                } else {
                    left.clone().color(&RGBColor(110, 110, 110))
                };
                root.draw(&Text::new(
                    index_text(n, e),
                    (x0 + 8, y0 + 11 + 16 * i as i32),
                    style,
                ))
                .map_err(err)?;
            }
        }
    }
    let y = (HEAD + ROW * t.outputs.len() as u32 + 14) as i32;
    for (i, line) in t.notes.iter().enumerate() {
        root.draw(&Text::new(line.clone(), (12, y + 16 * i as i32), font(12)))
            .map_err(err)?;
    }
    Ok(())
}

/// A label split at the space nearest its middle when it is too long for
/// one line of a column.
fn two_lines(s: &str) -> Vec<String> {
    if s.len() <= 26 {
        return vec![s.to_string()];
    }
    let mid = s.len() / 2;
    match s
        .match_indices(' ')
        .map(|(i, _)| i)
        .min_by_key(|i| i.abs_diff(mid))
    {
        Some(i) => vec![s[..i].to_string(), s[i + 1..].to_string()],
        None => vec![s.to_string()],
    }
}
