//! pareto.svg: the front of a results table over the clouds of the other
//! designs, drawn from a [`Picture`] of the tally.

use super::spec::Sense;
use super::tally::Picture;
use crate::model::error::Result;
use crate::report::{output, plot};
use std::path::Path;

/// pareto.svg (or `pareto --plot`): the first two objectives on the axes,
/// infeasible designs grey, dominated feasible ones light, the front on top
/// coloured by the third objective (with its colour bar) or red; with three
/// objectives the three pairwise views below. The format follows the
/// extension of `path`. Past 20,000 designs of a kind the clouds are evenly
/// thinned (their extremes kept), the front never.
pub(crate) fn plot_front(
    files: &mut output::Outputs,
    path: &Path,
    pic: &Picture,
    objectives: &[(String, Sense)],
) -> Result<()> {
    let format = plot::ImageFormat::of("--plot", path)?;
    let d = objectives.len().min(3);
    // angles in degrees, pressures with a prefix, as labelled
    let all = || pic.infeasible.iter().chain(&pic.feasible);
    let (f, labels): (Vec<f64>, Vec<String>) = objectives[..d]
        .iter()
        .enumerate()
        .map(|(k, o)| {
            let front = pic.front.iter().map(move |r| r.values[k]);
            let cloud = all().map(move |p| [p.0, p.1, p.2][k]);
            plot::drawn(&o.0, front.chain(cloud))
        })
        .unzip();
    let coords = |p: &(f64, f64, f64)| {
        [p.0, p.1, p.2][..d]
            .iter()
            .zip(&f)
            .map(|(v, f)| v * f)
            .collect::<Vec<f64>>()
    };
    let on_front: std::collections::HashSet<[u64; 2]> = pic
        .front
        .iter()
        .map(|r| [r.values[0].to_bits(), r.values[1].to_bits()])
        .collect();
    let mut points: Vec<(Vec<f64>, plot::Mark)> = pic
        .infeasible
        .iter()
        .map(|p| (coords(p), plot::Mark::Infeasible))
        .collect();
    points.extend(
        pic.feasible
            .iter()
            .filter(|p| !on_front.contains(&[p.0.to_bits(), p.1.to_bits()]))
            .map(|p| (coords(p), plot::Mark::Dominated)),
    );
    points.extend(pic.front.iter().map(|r| {
        (
            coords(&(
                r.values[0],
                r.values[1],
                r.values.get(2).copied().unwrap_or(0.0),
            )),
            plot::Mark::Front,
        )
    }));
    let sense = |o: &(String, Sense)| match o.1 {
        Sense::Min => format!("min {}", plot::label(&o.0)),
        Sense::Max => format!("max {}", plot::label(&o.0)),
    };
    let title = format!(
        "Pareto front: {}",
        objectives.iter().map(sense).collect::<Vec<_>>().join(", ")
    );
    let first = points.len();
    let highlight = pic
        .front
        .iter()
        .position(|r| r.rank == 1)
        .map(|k| (first - pic.front.len() + k, pic.front[k].id))
        .map(|(k, id)| (k, format!("front_rank 1: design {id}")));
    let mut notes = vec![];
    if pic.failed > 0 {
        notes.push(format!("{} failed (not drawn)", pic.failed));
    }
    let s = plot::Scatter {
        title,
        labels,
        points,
        colour: (d >= 3).then_some(2),
        notes,
        pairs: d >= 3,
        highlight,
    };
    files.write::<crate::model::error::Error>(path, |tmp| plot::scatter(tmp, format, &s))
}
