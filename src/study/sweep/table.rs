//! The results table (`results.csv`): its columns and rows, reading it, and
//! the repair of a killed run's last line. Tables are streamed, never held
//! (except [`Results`], for small ones); the front is [`super::tally`]'s.

use super::evaluate::Outcome;
use super::outputs::col;
use super::spec::SweepSpec;
use crate::model::error::{Context, Result};
use crate::{bail_input, input_err};
use csv::ByteRecord;
use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

/// `design_id`, one column per axis (dotted path), every output, `status`;
/// names and units by the sweep's unit system ([`SweepSpec::with_units`]).
pub fn columns(spec: &SweepSpec) -> Vec<String> {
    let mut c = vec!["design_id".to_string()];
    c.extend(spec.axes.iter().map(|a| a.column(spec.units).name));
    c.extend(
        spec.output_names()
            .iter()
            .map(|n| crate::report::columns::output(n, spec.units).name),
    );
    c.push("status".into());
    c
}

/// A value of results column `k` (after `design_id`) as written; NaN (a
/// figure the design does not have) is an empty cell, as a failed row's.
fn field(spec: &SweepSpec, k: usize, si: f64) -> String {
    if si.is_nan() {
        return String::new();
    }
    let f = spec.unit_si.get(k).copied().unwrap_or(1.0);
    crate::report::columns::shortest(if f == 1.0 { si } else { si / f })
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
pub(crate) fn row_line(
    spec: &SweepSpec,
    id: usize,
    values: &[toml::Value],
    result: &Outcome<Vec<f64>>,
    ncols: usize,
) -> String {
    let mut f = vec![id.to_string()];
    let n_axes = spec.axes.len();
    f.extend(
        spec.axes
            .iter()
            .zip(values)
            .enumerate()
            .map(|(k, (a, v))| match (a.kind, v) {
                // a switch (`model.kinematics`, `model.contact`) as written
                (crate::model::tire::KeyKind::Text, toml::Value::String(t)) => t.clone(),
                _ => field(spec, k, a.si_value(v)),
            }),
    );
    let n_out = ncols - 2 - n_axes;
    match result {
        Ok(out) => {
            f.extend(
                out.iter()
                    .enumerate()
                    .map(|(k, &v)| field(spec, n_axes + k, v)),
            );
            f.push("ok".into());
        }
        Err(e) => {
            f.extend(std::iter::repeat_n(String::new(), n_out));
            f.push(e.to_string().replace('\n', " "));
        }
    }
    csv_line(f)
}

/// A set of design ids in `0..len`, one bit each: 10^7 designs take 1.2 MB.
pub(crate) struct IdSet {
    bits: Vec<u64>,
    len: usize,
    count: usize,
}

impl IdSet {
    pub fn new(len: usize) -> IdSet {
        IdSet {
            bits: vec![0; len.div_ceil(64)],
            len,
            count: 0,
        }
    }

    /// Add `id` (`< len`); false if it was there already.
    pub fn insert(&mut self, id: usize) -> bool {
        assert!(id < self.len, "id {id} outside 0..{}", self.len);
        let (w, b) = (id / 64, 1u64 << (id % 64));
        let new = self.bits[w] & b == 0;
        self.bits[w] |= b;
        self.count += usize::from(new);
        new
    }

    pub fn contains(&self, id: usize) -> bool {
        id < self.len && self.bits[id / 64] & (1u64 << (id % 64)) != 0
    }

    /// How many ids are in the set.
    pub fn count(&self) -> usize {
        self.count
    }

    /// The ids of `0..len` not in the set, increasing.
    pub fn missing(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.len).filter(|&i| !self.contains(i))
    }
}

/// A CSV reader with a large buffer (results tables run to gigabytes).
pub fn reader(path: &Path) -> Result<csv::Reader<File>> {
    if path.is_dir() {
        crate::bail_input!(
            "{} is a folder, not a results table (give its results.csv)",
            path.display()
        );
    }
    let f = File::open(path).with_context(|| format!("cannot read {}", path.display()))?;
    Ok(csv::ReaderBuilder::new()
        .buffer_capacity(1 << 20)
        .from_reader(f))
}

/// The column names of a table's header.
fn column_names<R: std::io::Read>(rd: &mut csv::Reader<R>, path: &Path) -> Result<Vec<String>> {
    Ok(rd
        .headers()
        .with_context(|| format!("{}: no header", path.display()))?
        .iter()
        .map(String::from)
        .collect())
}

/// The header of a results table, which must have `design_id` and `status`.
pub fn header(rd: &mut csv::Reader<File>, path: &Path) -> Result<Vec<String>> {
    let columns = column_names(rd, path)?;
    if !columns.iter().any(|c| c == "design_id") || !columns.iter().any(|c| c == "status") {
        bail_input!(
            "{}: not a results table (needs design_id and status columns)",
            path.display()
        );
    }
    Ok(columns)
}

/// A field as a number; empty or unreadable fields are NaN.
pub(crate) fn number(field: &[u8]) -> f64 {
    std::str::from_utf8(field)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(f64::NAN)
}

/// A field as a design id.
pub(crate) fn id_of(field: &[u8]) -> Option<usize> {
    std::str::from_utf8(field).ok()?.parse().ok()
}

/// The next record of `rd` into `rec` and its byte offset; None at the end.
pub(crate) fn next_record(
    rd: &mut csv::Reader<impl Read>,
    rec: &mut ByteRecord,
    path: &Path,
) -> Result<Option<u64>> {
    let more = rd.read_byte_record(rec).with_context(|| {
        format!(
            "{}: row {}",
            path.display(),
            rd.position().line().saturating_add(1)
        )
    })?;
    Ok(more.then(|| rec.position().map_or(0, |p| p.byte())))
}

/// Check the header, then cut a partial last line left by a killed run, and
/// return the ids already done (of the sweep's `total`). A foreign file is
/// refused before anything in it is changed.
pub(crate) fn repair_and_ids(path: &Path, columns: &[String], total: usize) -> Result<IdSet> {
    let mut file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .open(path)
        .with_context(|| format!("cannot open {}", path.display()))?;
    let len = file.metadata()?.len();
    let keep = complete_lines(&mut file, len)?;
    let differ = || {
        input_err!(
            "{}: its columns differ from this sweep's; resume with the sweep that made it",
            path.display()
        )
    };
    let mut done = IdSet::new(total);
    if keep == 0 {
        // at most a partial header: it must be the start of ours
        let header = header_line(columns);
        if len > header.len() as u64 {
            return Err(differ());
        }
        let mut bytes = vec![];
        file.rewind()?;
        file.read_to_end(&mut bytes)?;
        if !header.as_bytes().starts_with(&bytes) {
            return Err(differ());
        }
    } else {
        file.rewind()?;
        let mut rd = csv::ReaderBuilder::new()
            .buffer_capacity(1 << 20)
            .from_reader((&file).take(keep));
        if column_names(&mut rd, path)? != columns {
            return Err(differ());
        }
        let id = col(columns, "design_id")?;
        let mut rec = ByteRecord::new();
        while next_record(&mut rd, &mut rec, path)?.is_some() {
            let n = id_of(&rec[id]).filter(|&n| n < total).with_context(|| {
                format!(
                    "{}: row {}: design_id {:?} is not one of this sweep's {total} designs",
                    path.display(),
                    rec.position().map_or(0, |p| p.line()),
                    String::from_utf8_lossy(&rec[id])
                )
            })?;
            done.insert(n);
        }
    }
    if keep < len {
        file.set_len(keep)?;
        crate::note!(
            "{}: removed a partial last line left by an interrupted run",
            path.display()
        );
    }
    Ok(done)
}

/// The ids in a results table that has `columns`, read only (no repair): a
/// partial last line left by a kill is not counted, an unreadable row ends
/// the table; another header or an id outside the sweep's `total` is an
/// error.
pub(crate) fn done_ids(path: &Path, columns: &[String], total: usize) -> Result<IdSet> {
    let mut file = File::open(path).with_context(|| format!("cannot read {}", path.display()))?;
    let len = file.metadata()?.len();
    let keep = complete_lines(&mut file, len)?;
    file.rewind()?;
    let mut rd = csv::ReaderBuilder::new()
        .buffer_capacity(1 << 20)
        .from_reader(file.take(keep));
    if column_names(&mut rd, path)? != columns {
        bail_input!("{}: its columns differ from this sweep's", path.display());
    }
    let id = col(columns, "design_id")?;
    let mut done = IdSet::new(total);
    let mut rec = ByteRecord::new();
    while let Ok(Some(_)) = next_record(&mut rd, &mut rec, path) {
        match id_of(&rec[id]) {
            Some(n) if n < total => {
                done.insert(n);
            }
            _ => bail_input!("{}: a design_id outside this sweep", path.display()),
        }
    }
    Ok(done)
}

/// The length of `file` up to its last newline (all of it if it ends in
/// one), reading backwards from the end only as far as that newline.
fn complete_lines(file: &mut File, len: u64) -> Result<u64> {
    let mut end = len;
    let mut block = vec![0u8; 1 << 16];
    while end > 0 {
        let start = end.saturating_sub(block.len() as u64);
        let b = &mut block[..(end - start) as usize];
        file.seek(SeekFrom::Start(start))?;
        file.read_exact(b)?;
        if end == len && b.last() == Some(&b'\n') {
            return Ok(len);
        }
        if let Some(i) = b.iter().rposition(|&c| c == b'\n') {
            return Ok(start + i as u64 + 1);
        }
        end = start;
    }
    Ok(0)
}

/// A results table in memory, for small tables only (one design's row,
/// a sensitivity study, tests); sweeps, `merge` and `pareto` stream.
pub struct Results {
    pub columns: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl Results {
    pub fn read(path: &Path) -> Result<Results> {
        let mut rd = reader(path)?;
        let columns = header(&mut rd, path)?;
        let mut rows = vec![];
        for (i, rec) in rd.records().enumerate() {
            let rec = rec.with_context(|| format!("{}: row {}", path.display(), i + 2))?;
            rows.push(rec.iter().map(String::from).collect());
        }
        Ok(Results { columns, rows })
    }

    pub fn col(&self, name: &str) -> Result<usize> {
        col(&self.columns, name)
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
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn id_set_counts_each_id_once() {
        let mut s = IdSet::new(130);
        assert!(s.insert(0) && s.insert(64) && s.insert(129));
        assert!(!s.insert(64));
        assert_eq!(s.count(), 3);
        assert!(s.contains(129) && !s.contains(128) && !s.contains(130));
        assert_eq!(s.missing().take(3).collect::<Vec<_>>(), [1, 2, 3]);
        assert_eq!(s.missing().count(), 127);
    }
}
