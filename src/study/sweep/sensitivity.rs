//! `tiresweep sensitivity DIR` (README "Sensitivity (Sobol indices)"): Sobol indices of the
//! outputs of a Saltelli sweep, per output and axis, with bootstrap
//! intervals ([`crate::study::sobol`]), as CSV and a bar chart.

use super::spec::{Method, SweepSpec};
use super::table::Results;
use crate::model::error::{Context, Result};
use crate::report::plot;
use crate::study::sobol::{self, Indices, Row};
use crate::{bail_input, input_err};
use serde::Serialize;
use std::path::Path;

/// Confidence of the bootstrap intervals.
pub(crate) const CONFIDENCE: f64 = 0.95;

/// One line of sensitivity.csv.
#[derive(Clone, Debug, Serialize)]
#[allow(non_snake_case)]
pub struct IndexRow {
    pub output: String,
    pub axis: String,
    pub S1: f64,
    pub S1_low: f64,
    pub S1_high: f64,
    pub ST: f64,
    pub ST_low: f64,
    pub ST_high: f64,
    /// Base rows used.
    pub rows: usize,
    /// SALib's `S1_conf` and `ST_conf`: 1.96 bootstrap standard deviations.
    pub S1_conf: f64,
    pub ST_conf: f64,
}

/// The indices of a sweep's outputs.
pub struct Study {
    pub axes: Vec<String>,
    /// (output, indices), in column order.
    pub outputs: Vec<(String, Indices)>,
    /// Outputs that do not vary over the usable rows (no indices).
    pub constant: Vec<String>,
    /// Base rows in the sweep, and those with a failed or missing design
    /// (dropped for every output).
    pub base_rows: usize,
    pub failed_rows: usize,
}

impl Study {
    /// Read DIR/sweep.toml and DIR/results.csv; `names` picks outputs
    /// (empty: every output of the sweep).
    pub fn read(dir: &Path, names: &[String], resamples: usize) -> Result<Study> {
        let spec = super::spec::load_folder_spec(dir)
            .with_context(|| format!("{}: not a sweep output directory", dir.display()))?
            .with_units(super::folder::stored_units(dir)?);
        let results = Results::read(&dir.join("results.csv"))?;
        Self::of(&spec, &results, names, resamples)
    }

    pub fn of(
        spec: &SweepSpec,
        results: &Results,
        names: &[String],
        resamples: usize,
    ) -> Result<Study> {
        if spec.method != Method::Saltelli {
            bail_input!(
                "sensitivity: the sweep was sampled with method = \"{}\"; Sobol indices need [sampling] method = \"saltelli\"",
                spec.method.name()
            );
        }
        // by the table's names; an SI name also picks its `us` column
        let si = spec.output_names();
        let all: Vec<String> = si
            .iter()
            .map(|n| crate::report::columns::output(n, spec.units).name)
            .collect();
        let outputs: Vec<String> = if names.is_empty() {
            all
        } else {
            names
                .iter()
                .map(|n| match si.iter().position(|s| s == n) {
                    Some(i) => Ok(all[i].clone()),
                    None if all.contains(n) => Ok(n.clone()),
                    None => Err(input_err!(
                        "--output: {n:?} is not an output; outputs are: {}",
                        all.join(", ")
                    )),
                })
                .collect::<Result<_>>()?
        };
        let d = spec.axes.len();
        let base_rows = spec.samples;
        let ids = results.ids()?;
        let status = results.col("status")?;
        // row index of each design id (ok designs only)
        let mut at = vec![None; spec.total()];
        for (r, &id) in ids.iter().enumerate() {
            if id < at.len() && results.rows[r][status] == "ok" {
                at[id] = Some(r);
            }
        }
        let complete = |j: usize| (0..d + 2).all(|k| at[j * (d + 2) + k].is_some());
        let failed_rows = (0..base_rows).filter(|&j| !complete(j)).count();
        let mut study = Study {
            axes: spec
                .axes
                .iter()
                .map(|a| a.column(spec.units).name)
                .collect(),
            outputs: vec![],
            constant: vec![],
            base_rows,
            failed_rows,
        };
        for name in outputs {
            let c = results.col(&name)?;
            let value = |id: usize| -> f64 {
                at[id]
                    .and_then(|r| results.rows[r][c].parse().ok())
                    .unwrap_or(f64::NAN)
            };
            let rows: Vec<Row> = (0..base_rows)
                .map(|j| {
                    let b = j * (d + 2);
                    Row {
                        a: value(b),
                        b: value(b + 1),
                        ab: (0..d).map(|i| value(b + 2 + i)).collect(),
                    }
                })
                .collect();
            // centred on the mean of A and B (as SALib does): the indices
            // are unchanged in expectation, but the first-order estimator's
            // variance grows with the square of the mean (an output of 1e4
            // that varies by 30 % would need thousands of rows)
            let finite: Vec<f64> = rows
                .iter()
                .flat_map(|r| [r.a, r.b])
                .filter(|v| v.is_finite())
                .collect();
            let mean = finite.iter().sum::<f64>() / finite.len().max(1) as f64;
            let rows: Vec<Row> = rows
                .into_iter()
                .map(|r| Row {
                    a: r.a - mean,
                    b: r.b - mean,
                    ab: r.ab.iter().map(|v| v - mean).collect(),
                })
                .collect();
            match sobol::indices(&rows, d, resamples, CONFIDENCE) {
                Some(ix) => study.outputs.push((name, ix)),
                None => study.constant.push(name),
            }
        }
        Ok(study)
    }

    pub fn rows(&self) -> Vec<IndexRow> {
        let mut out = vec![];
        for (name, ix) in &self.outputs {
            for (i, axis) in self.axes.iter().enumerate() {
                let (f, t) = (ix.first[i], ix.total[i]);
                out.push(IndexRow {
                    output: name.clone(),
                    axis: axis.clone(),
                    S1: f.value,
                    S1_low: f.low,
                    S1_high: f.high,
                    ST: t.value,
                    ST_low: t.low,
                    ST_high: t.high,
                    rows: ix.rows,
                    S1_conf: f.conf,
                    ST_conf: t.conf,
                });
            }
        }
        out
    }

    /// The picture: a cell per output and axis with S1 and ST and their
    /// intervals ([`plot::indices`]).
    pub fn plot(&self, path: &Path) -> Result<()> {
        let interval = |e: &sobol::Estimate| plot::Interval {
            value: e.value,
            low: e.low,
            high: e.high,
        };
        let rows = self.outputs.first().map_or(0, |o| o.1.rows);
        let mut notes = vec![format!(
            "{rows} of {} base rows used; intervals: {:.0} % bootstrap",
            self.base_rows,
            100.0 * CONFIDENCE
        )];
        if !self.constant.is_empty() {
            notes.push(format!(
                "constant over the rows (no indices): {}",
                self.constant.join(", ")
            ));
        }
        let t = plot::IndexTable {
            title: format!("Sobol indices of {} outputs", self.outputs.len()),
            axes: self.axes.iter().map(|a| plot::label(a)).collect(),
            outputs: self
                .outputs
                .iter()
                .map(|(name, ix)| {
                    let cells = ix
                        .first
                        .iter()
                        .zip(&ix.total)
                        .map(|(f, t)| [interval(f), interval(t)])
                        .collect();
                    (plot::label(name), cells)
                })
                .collect(),
            notes,
        };
        plot::indices(path, &t)
    }
}

/// Write `csv` and its plot beside it (the same name, `.svg`), both or
/// neither (`tiresweep sensitivity`: DIR/sensitivity.csv and .svg).
pub fn write(csv: &Path, study: &Study) -> Result<()> {
    if study.outputs.is_empty() {
        return Err(input_err!(
            "sensitivity: no output varies over the {} usable base rows of {}",
            study.base_rows - study.failed_rows,
            study.base_rows
        ));
    }
    let mut files = crate::report::output::Outputs::new();
    files.csv(csv, &study.rows())?;
    files.write(&csv.with_extension("svg"), |tmp| study.plot(tmp))?;
    files.commit()
}
