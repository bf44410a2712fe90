//! `tiresweep plot`.

use crate::report::{output, plot};
use anyhow::Result;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    results: PathBuf,
    /// Column on the x axis.
    #[arg(long)]
    x: String,
    /// Column on the y axis.
    #[arg(long)]
    y: String,
    /// Column that colours the points (with a colour bar).
    #[arg(long)]
    color: Option<String>,
    /// Mark the non-dominated set of (x, y): the senses of x and y,
    /// "min,max" (x minimised, y maximised).
    #[arg(long, value_name = "XSENSE,YSENSE")]
    front: Option<String>,
    /// The picture (.svg or .png).
    #[arg(long)]
    out: PathBuf,
}

pub fn run(a: Args) -> Result<()> {
    let Args {
        results,
        x,
        y,
        color,
        front,
        out,
    } = a;
    scatter_plot(&results, &x, &y, color.as_deref(), front.as_deref(), &out)?;
    Ok(())
}

/// `tiresweep plot`: columns read from the file (streaming), the front of
/// (x, y) by [`crate::study::pareto::front`], the picture staged.
fn scatter_plot(
    results: &std::path::Path,
    x: &str,
    y: &str,
    color: Option<&str>,
    front: Option<&str>,
    out: &std::path::Path,
) -> Result<()> {
    let format = plot::ImageFormat::of("--out", out)?;
    let senses = front
        .map(|f| {
            let bad = || {
                anyhow::anyhow!(
                    "--front: expected the senses of x and y, min or max each (\"min,max\"), got {f:?}"
                )
            };
            let (a, b) = f.split_once(',').ok_or_else(bad)?;
            let sense = |s: &str| match s.trim() {
                "min" => Ok(1.0),
                "max" => Ok(-1.0),
                _ => Err(bad()),
            };
            Ok::<_, anyhow::Error>([sense(a)?, sense(b)?])
        })
        .transpose()?;
    let mut wanted = vec![("--x", x), ("--y", y)];
    if let Some(c) = color {
        wanted.push(("--color", c));
    }
    let mut files = output::Outputs::new();
    files.stage(out)?;
    let mut cols = plot::read_columns(results, &wanted)?;
    // angles in degrees, pressures with a prefix, as labelled
    let (factors, labels): (Vec<f64>, Vec<String>) = wanted
        .iter()
        .enumerate()
        .map(|(k, w)| plot::drawn(w.1, cols.rows.iter().map(|r| r[k])))
        .unzip();
    for r in &mut cols.rows {
        for (v, f) in r.iter_mut().zip(&factors) {
            *v *= f;
        }
    }
    let usable: Vec<&Vec<f64>> = cols
        .rows
        .iter()
        .filter(|r| r[0].is_finite() && r[1].is_finite())
        .collect();
    let on_front: Vec<bool> = match senses {
        Some(s) => {
            let pts: Vec<Vec<f64>> = usable
                .iter()
                .map(|r| vec![s[0] * r[0], s[1] * r[1]])
                .collect();
            let mut keep = vec![false; usable.len()];
            for i in crate::study::pareto::front(&pts) {
                keep[i] = true;
            }
            keep
        }
        None => vec![false; usable.len()],
    };
    let points = usable
        .iter()
        .zip(&on_front)
        .map(|(r, &f)| {
            let mark = match (senses.is_some(), f) {
                (true, true) => plot::Mark::Front,
                (true, false) => plot::Mark::Dominated,
                _ => plot::Mark::Plain,
            };
            ((*r).clone(), mark)
        })
        .collect::<Vec<_>>();
    let mut notes = vec![];
    if cols.not_ok > 0 {
        notes.push(format!("{} failed rows (not drawn)", cols.not_ok));
    }
    let empty = cols.rows.len() - usable.len();
    if empty > 0 {
        notes.push(format!("{empty} rows without x or y"));
    }
    let title = match front {
        Some(f) => format!("{} against {} (front: {f})", plot::label(y), plot::label(x)),
        None => format!("{} against {}", plot::label(y), plot::label(x)),
    };
    let s = plot::Scatter {
        title,
        labels,
        points,
        colour: color.map(|_| 2),
        notes,
        pairs: false,
        highlight: None,
    };
    files.write::<crate::model::error::Error>(out, |tmp| plot::scatter(tmp, format, &s))?;
    files.commit()?;
    if senses.is_some() {
        crate::note!(
            "{} of {} points on the front of ({x}, {y})",
            on_front.iter().filter(|&&f| f).count(),
            on_front.len()
        );
    }
    Ok(())
}
