//! The results table (`results.csv`): columns, rows, repair of a killed run,
//! feasibility, the Pareto front and its plot.

use super::spec::{Constraint, Sense, SweepSpec};
use crate::error::{Context, Result};
use crate::{bail_input, input_err};
use crate::{output, pareto, plot};
use std::collections::HashSet;
use std::io::{Read, Seek};
use std::path::Path;

/// `design_id`, one column per axis (dotted path, SI), every output, `status`.
pub fn columns(spec: &SweepSpec) -> Vec<String> {
    let mut c = vec!["design_id".to_string()];
    c.extend(spec.axes.iter().map(|a| a.path.clone()));
    c.extend(super::run::output_names(spec.obstacle.is_some()));
    c.push("status".into());
    c
}

/// One CSV record as a line (quoting by the csv crate), without newline.
fn csv_line<I: IntoIterator<Item = String>>(fields: I) -> String {
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(vec![]);
    w.write_record(fields.into_iter().collect::<Vec<_>>())
        .expect("in-memory write");
    let mut s = String::from_utf8(w.into_inner().expect("in-memory")).expect("utf-8 fields");
    s.pop();
    s
}

pub fn header_line(columns: &[String]) -> String {
    csv_line(columns.iter().cloned())
}

/// The row of one design: outputs empty and the error as status if it failed.
pub fn row_line(
    spec: &SweepSpec,
    id: usize,
    values: &[toml::Value],
    result: &std::result::Result<Vec<f64>, String>,
    ncols: usize,
) -> String {
    let mut f = vec![id.to_string()];
    f.extend(
        spec.axes
            .iter()
            .zip(values)
            .map(|(a, v)| format!("{}", a.si_value(v))),
    );
    let n_out = ncols - 2 - spec.axes.len();
    match result {
        Ok(out) => {
            f.extend(out.iter().map(|v| format!("{v}")));
            f.push("ok".into());
        }
        Err(e) => {
            f.extend(std::iter::repeat_n(String::new(), n_out));
            f.push(e.replace('\n', " "));
        }
    }
    csv_line(f)
}

/// Check the header, then cut a partial last line left by a killed run, and
/// return the ids already done. A foreign file is refused before anything in
/// it is changed.
pub fn repair_and_ids(path: &Path, columns: &[String]) -> Result<HashSet<usize>> {
    let mut file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .open(path)
        .with_context(|| format!("cannot open {}", path.display()))?;
    let mut bytes = vec![];
    file.read_to_end(&mut bytes)?;
    let keep = if bytes.last().is_none_or(|&b| b == b'\n') {
        bytes.len()
    } else {
        bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1)
    };
    let differ = || {
        input_err!(
            "{}: its columns differ from this sweep's; resume with the sweep that made it",
            path.display()
        )
    };
    let r = if keep == 0 {
        // at most a partial header: it must be the start of ours
        if !header_line(columns).as_bytes().starts_with(&bytes) {
            return Err(differ());
        }
        None
    } else {
        let r = Results::parse(&bytes[..keep], path)?;
        if r.columns != columns {
            return Err(differ());
        }
        Some(r)
    };
    if keep < bytes.len() {
        file.set_len(keep as u64)?;
        file.rewind()?;
        crate::note!(
            "{}: removed a partial last line left by an interrupted run",
            path.display()
        );
    }
    match r {
        Some(r) => Ok(r.ids()?.into_iter().collect()),
        None => Ok(HashSet::new()),
    }
}

/// A results table in memory.
pub struct Results {
    pub columns: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl Results {
    pub fn read(path: &Path) -> Result<Results> {
        let bytes =
            std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
        Self::parse(&bytes, path)
    }

    fn parse(bytes: &[u8], path: &Path) -> Result<Results> {
        let mut rd = csv::ReaderBuilder::new().from_reader(bytes);
        let columns: Vec<String> = rd
            .headers()
            .with_context(|| format!("{}: no header", path.display()))?
            .iter()
            .map(String::from)
            .collect();
        let mut rows = vec![];
        for (i, rec) in rd.records().enumerate() {
            let rec = rec.with_context(|| format!("{}: row {}", path.display(), i + 2))?;
            rows.push(rec.iter().map(String::from).collect());
        }
        if !columns.iter().any(|c| c == "design_id") || !columns.iter().any(|c| c == "status") {
            bail_input!(
                "{}: not a results table (needs design_id and status columns)",
                path.display()
            );
        }
        Ok(Results { columns, rows })
    }

    pub fn col(&self, name: &str) -> Result<usize> {
        self.columns
            .iter()
            .position(|c| c == name)
            .with_context(|| {
                format!(
                    "{name:?} is not a column; columns are: {}",
                    self.columns.join(", ")
                )
            })
    }

    pub fn ids(&self) -> Result<Vec<usize>> {
        let c = self.col("design_id")?;
        self.rows
            .iter()
            .map(|r| {
                r[c].parse()
                    .with_context(|| format!("bad design_id {:?}", r[c]))
            })
            .collect()
    }

    fn ok(&self, r: usize) -> bool {
        self.col("status").is_ok_and(|c| self.rows[r][c] == "ok")
    }

    pub fn ok_count(&self) -> usize {
        (0..self.rows.len()).filter(|&r| self.ok(r)).count()
    }

    pub fn failed_count(&self) -> usize {
        self.rows.len() - self.ok_count()
    }

    fn value(&self, r: usize, c: usize) -> f64 {
        self.rows[r][c].parse().unwrap_or(f64::NAN)
    }

    /// Rows that are ok and inside every constraint window.
    pub fn feasible(&self, constraints: &[Constraint]) -> Vec<usize> {
        let cols: Vec<(usize, &Constraint)> = constraints
            .iter()
            .filter_map(|c| self.col(&c.name).ok().map(|i| (i, c)))
            .collect();
        (0..self.rows.len())
            .filter(|&r| self.ok(r))
            .filter(|&r| {
                cols.iter().all(|(i, c)| {
                    let v = self.value(r, *i);
                    c.min.is_none_or(|m| v >= m) && c.max.is_none_or(|m| v <= m)
                })
            })
            .collect()
    }

    /// The non-dominated rows among `rows`, by design id.
    pub fn front(&self, rows: &[usize], objectives: &[(String, Sense)]) -> Result<Vec<usize>> {
        if objectives.is_empty() {
            return Ok(vec![]);
        }
        let cols = objectives
            .iter()
            .map(|(n, s)| self.col(n).map(|c| (c, *s)))
            .collect::<Result<Vec<_>>>()?;
        let usable: Vec<usize> = rows
            .iter()
            .copied()
            .filter(|&r| cols.iter().all(|(c, _)| self.value(r, *c).is_finite()))
            .collect();
        let pts: Vec<Vec<f64>> = usable
            .iter()
            .map(|&r| {
                cols.iter()
                    .map(|(c, s)| match s {
                        Sense::Min => self.value(r, *c),
                        Sense::Max => -self.value(r, *c),
                    })
                    .collect()
            })
            .collect();
        let mut front: Vec<usize> = pareto::front(&pts).into_iter().map(|i| usable[i]).collect();
        let id = self.col("design_id")?;
        front.sort_by_key(|&r| self.rows[r][id].parse::<usize>().unwrap_or(usize::MAX));
        Ok(front)
    }

    /// How many of `rows` have an objective that is not a number (left
    /// out of the front).
    pub fn not_a_number(&self, rows: &[usize], objectives: &[(String, Sense)]) -> Result<usize> {
        let cols = objectives
            .iter()
            .map(|(n, _)| self.col(n))
            .collect::<Result<Vec<_>>>()?;
        Ok(rows
            .iter()
            .filter(|&&r| cols.iter().any(|&c| !self.value(r, c).is_finite()))
            .count())
    }

    /// Write the header and the given rows, atomically.
    pub fn write_rows(&self, path: &Path, rows: &[usize]) -> Result<()> {
        output::atomically::<crate::error::Error>(path, |tmp| self.write_rows_to(tmp, rows))
    }

    /// Write the header and the given rows to `path` as it is (for a
    /// staged [`output::Outputs`] file).
    pub fn write_rows_to(&self, path: &Path, rows: &[usize]) -> Result<()> {
        let mut w = csv::Writer::from_path(path)?;
        w.write_record(&self.columns)?;
        for &r in rows {
            w.write_record(&self.rows[r])?;
        }
        w.flush()?;
        Ok(())
    }

    /// Write to standard output.
    pub fn print_rows(&self, rows: &[usize]) -> Result<()> {
        let mut w = csv::Writer::from_writer(std::io::stdout().lock());
        w.write_record(&self.columns)?;
        for &r in rows {
            w.write_record(&self.rows[r])?;
        }
        w.flush()?;
        Ok(())
    }
}

/// pareto.svg (or `pareto --plot`): the first two objectives on the axes,
/// infeasible designs grey, dominated feasible ones light, the front on top
/// coloured by the third objective (with its colour bar) or red; with three
/// objectives the three pairwise views below. The format follows the
/// extension of `path`.
pub fn plot_front(
    files: &mut output::Outputs,
    path: &Path,
    r: &Results,
    feasible: &[usize],
    front: &[usize],
    objectives: &[(String, Sense)],
) -> Result<()> {
    let format = plot::Format::of("--plot", path)?;
    let c: Vec<usize> = objectives
        .iter()
        .take(3)
        .map(|o| r.col(&o.0))
        .collect::<Result<_>>()?;
    let feasible: HashSet<usize> = feasible.iter().copied().collect();
    let front: HashSet<usize> = front.iter().copied().collect();
    let points = (0..r.rows.len())
        .filter(|&i| r.ok(i))
        .map(|i| {
            let mark = if front.contains(&i) {
                plot::Mark::Front
            } else if feasible.contains(&i) {
                plot::Mark::Dominated
            } else {
                plot::Mark::Infeasible
            };
            (c.iter().map(|&k| r.value(i, k)).collect::<Vec<f64>>(), mark)
        })
        .filter(|p| p.0[0].is_finite() && p.0[1].is_finite())
        .collect();
    let sense = |o: &(String, Sense)| match o.1 {
        Sense::Min => format!("min {}", plot::label(&o.0)),
        Sense::Max => format!("max {}", plot::label(&o.0)),
    };
    let title = format!(
        "Pareto front: {}",
        objectives.iter().map(sense).collect::<Vec<_>>().join(", ")
    );
    let mut notes = vec![];
    if r.failed_count() > 0 {
        notes.push(format!("{} failed (not drawn)", r.failed_count()));
    }
    let s = plot::Scatter {
        title,
        labels: objectives
            .iter()
            .take(3)
            .map(|o| plot::label(&o.0))
            .collect(),
        points,
        colour: (c.len() >= 3).then_some(2),
        notes,
        pairs: c.len() >= 3,
    };
    files.write::<crate::error::Error>(path, |tmp| plot::scatter(tmp, format, &s))
}
