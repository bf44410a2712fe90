//! What the page shows, gathered from a finished sweep folder: the columns
//! with their units in both systems, every design's plotted values (the
//! front whole, the others sampled past [`SHOWN`]), the front's complete rows
//! and the summary. One streamed pass over results.csv, as `pareto` makes:
//! memory is bounded by the front and the sample, not by the table.

use super::data::{Column, Designs, Front, Page};
use crate::model::error::{Context, Result};
use crate::model::tire::KeyKind;
use crate::model::units::Dim;
use crate::report::columns::{self, System};
use crate::study::sweep::spec::{Sense, SweepSpec};
use crate::study::sweep::tally::{self, FrontRow, Tally};
use crate::study::sweep::{folder, spec, table};
use rand::{RngExt, SeedableRng};
use std::collections::HashMap;
use std::path::Path;

/// Designs off the front shown at most (drawn evenly at random, seeded, so
/// that a page is the same each time it is built); the front is always whole.
pub(crate) const SHOWN: usize = 20_000;

/// A sweep folder's spec, in the units its tables hold.
pub(crate) fn spec_of(dir: &Path) -> Result<SweepSpec> {
    Ok(spec::load_folder_spec(dir)
        .with_context(|| format!("{}: not a sweep output directory", dir.display()))?
        .with_units(folder::stored_units(dir)?))
}

/// The label and unit size of an SI output name in `sys` (angles in degrees).
fn output_label(si_name: &str, sys: System) -> (String, f64) {
    let sys = if si_name.ends_with("_rad") {
        System::Us
    } else {
        sys
    };
    let c = columns::output(si_name, sys);
    (c.name, c.unit_si)
}

/// An axis's label (`plies.crown_angle [deg]`) and unit size in `sys`.
fn axis_label(path: &str, kind: KeyKind, sys: System) -> (String, f64) {
    match kind {
        KeyKind::Quantity(d) if d != Dim::Dimensionless => {
            let unit = columns::shown_unit(d, sys);
            let f = d.units().iter().find(|u| u.0 == unit).map_or(1.0, |u| u.1);
            (format!("{path} [{unit}]"), f)
        }
        _ => (path.to_string(), 1.0),
    }
}

/// The page's columns, in results.csv order after `design_id` (status left
/// out), and the indices of those drawn for every design.
fn page_columns(spec: &SweepSpec) -> (Vec<Column>, Vec<usize>) {
    let mut cols: Vec<Column> = spec
        .axes
        .iter()
        .map(|a| Column {
            key: a.path.clone(),
            role: "axis",
            si: axis_label(&a.path, a.kind, System::Si),
            us: axis_label(&a.path, a.kind, System::Us),
            sense: None,
            window: None,
            categories: vec![],
        })
        .collect();
    for n in spec.output_names() {
        let sense = spec.objectives.iter().find(|o| o.0 == n).map(|o| o.1);
        let window = spec
            .constraints
            .iter()
            .find(|c| c.name == n)
            .map(|c| [c.min, c.max]);
        cols.push(Column {
            role: match (sense, window) {
                (Some(_), _) => "objective",
                (None, Some(_)) => "constraint",
                _ => "output",
            },
            si: output_label(&n, System::Si),
            us: output_label(&n, System::Us),
            sense: sense.map(|s| match s {
                Sense::Min => "min",
                Sense::Max => "max",
            }),
            window,
            categories: vec![],
            key: n,
        });
    }
    let plotted = (0..cols.len())
        .filter(|&i| cols[i].role != "output" || cols[i].window.is_some())
        .collect();
    (cols, plotted)
}

/// Reads the cells of one results row as SI numbers (categories by index).
struct Cells {
    /// Per page column: the size in SI of the table's unit, and whether the
    /// column holds categories.
    unit_si: Vec<f64>,
    categorical: Vec<bool>,
    categories: Vec<HashMap<Vec<u8>, usize>>,
}

impl Cells {
    fn new(spec: &SweepSpec, cols: &[Column]) -> Cells {
        let n = cols.len();
        let categorical: Vec<bool> = (0..n)
            .map(|i| {
                i < spec.axes.len() && matches!(spec.axes[i].kind, KeyKind::Text | KeyKind::Bool)
            })
            .collect();
        Cells {
            unit_si: (0..n)
                .map(|i| spec.unit_si.get(i).copied().unwrap_or(1.0))
                .collect(),
            categorical,
            categories: vec![HashMap::new(); n],
        }
    }

    /// Column `i`'s cell (results column `i + 1`) in SI; NaN when empty.
    fn value(&mut self, i: usize, cell: &[u8]) -> f64 {
        if self.categorical[i] {
            let next = self.categories[i].len();
            return *self.categories[i].entry(cell.to_vec()).or_insert(next) as f64;
        }
        table::number(cell) * self.unit_si[i]
    }

    /// The categories of each column, in index order.
    fn names(self) -> Vec<Vec<String>> {
        self.categories
            .into_iter()
            .map(|m| {
                let mut v: Vec<(usize, String)> = m
                    .into_iter()
                    .map(|(k, i)| (i, String::from_utf8_lossy(&k).into_owned()))
                    .collect();
                v.sort();
                v.into_iter().map(|(_, s)| s).collect()
            })
            .collect()
    }
}

/// Six significant digits: what a plot of every design needs.
fn drawn(v: f64) -> f64 {
    if v.is_finite() && v != 0.0 {
        format!("{v:.5e}").parse().unwrap_or(v)
    } else {
        v
    }
}

/// One design off the front kept for drawing.
struct Kept {
    id: usize,
    inside: bool,
    values: Vec<f64>,
}

/// Gather the page of the sweep in `dir` (without pictures and studies:
/// [`super::extras`] adds those).
pub(crate) fn gather(dir: &Path, spec: &SweepSpec, shown: usize) -> Result<(Page, Vec<FrontRow>)> {
    let summary_path = dir.join("summary.json");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary_path).with_context(|| {
            format!(
                "{}: no summary.json, not a finished sweep (run or --resume it first)",
                dir.display()
            )
        })?)
        .with_context(|| format!("{}", summary_path.display()))?;
    let (mut cols, plotted) = page_columns(spec);
    let path = dir.join("results.csv");
    let mut rd = table::reader(&path)?;
    let header = table::header(&mut rd, &path)?;
    let expected = table::columns(spec);
    if header != expected {
        crate::bail_input!(
            "{}: its columns are not those of {}/sweep.toml (a results table of another sweep or version)",
            path.display(),
            dir.display()
        );
    }
    let mut t = Tally::new(&header, &spec.table_objectives(), &spec.table_constraints())?;
    let mut cells = Cells::new(spec, &cols);
    // pass 1: the front (and each row's feasibility, in row order)
    let mut seen: Vec<Option<bool>> = vec![];
    let mut rec = csv::ByteRecord::new();
    while let Some(offset) = table::next_record(&mut rd, &mut rec, &path)? {
        seen.push(t.add(&rec, 0, offset));
    }
    let pic = t.finish();
    let on_front: std::collections::HashSet<usize> = pic.front.iter().map(|r| r.id).collect();
    // pass 2: a reservoir sample of the others, each kept with probability
    // shown / others (seeded: the same page each time)
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2026);
    let (mut kept, mut others): (Vec<Kept>, usize) = (vec![], 0);
    let mut rd = table::reader(&path)?;
    table::header(&mut rd, &path)?;
    let mut row = 0;
    while table::next_record(&mut rd, &mut rec, &path)?.is_some() {
        let inside = seen.get(row).copied().flatten();
        row += 1;
        let Some(inside) = inside else { continue };
        let id = table::id_of(&rec[0]).unwrap_or(usize::MAX);
        if on_front.contains(&id) {
            continue;
        }
        others += 1;
        let slot = if kept.len() < shown {
            Some(kept.len())
        } else {
            Some(rng.random_range(0..others)).filter(|&j| j < shown)
        };
        if let Some(j) = slot {
            let k = Kept {
                id,
                inside,
                values: plotted
                    .iter()
                    .map(|&c| drawn(cells.value(c, &rec[c + 1])))
                    .collect(),
            };
            if j == kept.len() {
                kept.push(k);
            } else {
                kept[j] = k;
            }
        }
    }
    let mut designs = Designs {
        values: vec![vec![]; plotted.len()],
        ..Designs::default()
    };
    let mut front = Front {
        values: vec![vec![]; cols.len()],
        ..Front::default()
    };
    tally::rows_at(std::slice::from_ref(&path), &pic.front, |r, rec| {
        front.rank.push(r.rank);
        for (i, v) in front.values.iter_mut().enumerate() {
            v.push(cells.value(i, &rec[i + 1]));
        }
        Ok(())
    })?;
    for (i, r) in pic.front.iter().enumerate() {
        designs.ids.push(r.id);
        designs.kind.push(0);
        for (j, &c) in plotted.iter().enumerate() {
            designs.values[j].push(front.values[c][i]);
        }
    }
    kept.sort_by_key(|k| k.id);
    for k in &kept {
        designs.ids.push(k.id);
        designs.kind.push(if k.inside { 1 } else { 2 });
        for (j, v) in k.values.iter().enumerate() {
            designs.values[j].push(*v);
        }
    }
    for (c, names) in cols.iter_mut().zip(cells.names()) {
        c.categories = names;
    }
    let page = Page {
        folder: dir.display().to_string(),
        sweep_file: spec.text.clone(),
        summary,
        units: spec.units.name(),
        columns: cols,
        plotted,
        others,
        others_shown: kept.len(),
        designs,
        front,
        pictures: Default::default(),
        pictures_note: String::new(),
        sensitivity: None,
        refine: None,
    };
    Ok((page, pic.front))
}
