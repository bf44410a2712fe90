//! The results table (`results.csv`): columns, rows, repair of a killed run,
//! feasibility, the Pareto front and its plot. Tables are streamed, never
//! held: memory is bounded by the objective values of the front (and one
//! chunk of candidates), not by the number of rows.

use super::spec::{Constraint, Sense, SweepSpec};
use crate::error::{Context, Result};
use crate::{bail_input, input_err};
use crate::{output, pareto, plot};
use csv::ByteRecord;
use std::fs::File;
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// `design_id`, one column per axis (dotted path), every output, `status`;
/// names and units by the sweep's unit system ([`SweepSpec::with_units`]).
pub fn columns(spec: &SweepSpec) -> Vec<String> {
    let mut c = vec!["design_id".to_string()];
    c.extend(spec.axes.iter().map(|a| a.column(spec.units).name));
    c.extend(
        super::run::output_names(spec.obstacle.is_some())
            .iter()
            .map(|n| crate::units::output(n, spec.units).name),
    );
    c.push("status".into());
    c
}

/// A value of results column `k` (after `design_id`) as written.
fn field(spec: &SweepSpec, k: usize, si: f64) -> String {
    let f = spec.unit_si.get(k).copied().unwrap_or(1.0);
    crate::units::shortest(if f == 1.0 { si } else { si / f })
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
    let n_axes = spec.axes.len();
    f.extend(
        spec.axes
            .iter()
            .zip(values)
            .enumerate()
            .map(|(k, (a, v))| match (a.kind, v) {
                // a switch (`model.kinematics`, `model.contact`) as written
                (crate::tire::KeyKind::Text, toml::Value::String(t)) => t.clone(),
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
            f.push(e.replace('\n', " "));
        }
    }
    csv_line(f)
}

/// A set of design ids in `0..len`, one bit each: 10^7 designs take 1.2 MB.
pub struct IdSet {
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

/// The index of column `name`.
pub fn col(columns: &[String], name: &str) -> Result<usize> {
    columns.iter().position(|c| c == name).with_context(|| {
        format!(
            "{name:?} is not a column; columns are: {}",
            columns.join(", ")
        )
    })
}

/// A field as a number; empty or unreadable fields are NaN.
fn number(field: &[u8]) -> f64 {
    std::str::from_utf8(field)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(f64::NAN)
}

/// A field as a design id.
fn id_of(field: &[u8]) -> Option<usize> {
    std::str::from_utf8(field).ok()?.parse().ok()
}

/// The next record of `rd` into `rec` and its byte offset; None at the end.
fn next_record(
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
pub fn repair_and_ids(path: &Path, columns: &[String], total: usize) -> Result<IdSet> {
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
pub fn done_ids(path: &Path, columns: &[String], total: usize) -> Result<IdSet> {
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

/// Rows kept for the grey cloud of pareto.svg: every feasible design up to
/// `2 * CLOUD`, beyond that an even thinning (every 2^k-th) plus the four
/// extreme designs, so that the axes still span every feasible design.
const CLOUD: usize = 10_000;

/// Candidates for the front gathered before they are filtered: the front of
/// a union is the front of the parts' fronts, so the table is filtered one
/// chunk at a time and only the front so far is carried over.
const CHUNK: usize = 1 << 20;

/// A row on the Pareto front: where to copy it from, and its objectives.
#[derive(Clone, Debug)]
pub struct FrontRow {
    pub id: usize,
    /// Index of the file among those scanned, and the byte offset of the row.
    pub source: usize,
    pub offset: u64,
    /// The objective values as written (not negated).
    pub values: Vec<f64>,
    /// `front_rank`: 1 for the design nearest the ideal point ([`rank`]).
    pub rank: usize,
}

/// Distinct failure reasons kept apart; the rest are counted together, so
/// that a table of many different errors cannot grow the tally.
const MAX_REASONS: usize = 100;

/// The reason under which a failed design is counted: its error text with
/// every number replaced by `#` (`"no root after 50 iterations at h=0.0254
/// m"` -> `"no root after # iterations at h=# m"`), so that designs failing
/// the same way at different values count together.
pub fn reason(status: &str) -> String {
    let b = status.as_bytes();
    let mut out = String::with_capacity(status.len());
    let mut i = 0;
    let digit = |j: usize| b.get(j).is_some_and(u8::is_ascii_digit);
    while i < b.len() {
        let c = b[i];
        // a signed number: the sign only where it cannot be a hyphen in a word
        let signed = (c == b'-' || c == b'+')
            && (digit(i + 1) || (b.get(i + 1) == Some(&b'.') && digit(i + 2)))
            && (i == 0 || !b[i - 1].is_ascii_alphanumeric());
        let starts = c.is_ascii_digit() || (c == b'.' && digit(i + 1) && (i == 0 || !digit(i - 1)));
        if !(signed || starts) {
            // copy one character (UTF-8 aware)
            let ch = status[i..].chars().next().expect("in bounds");
            out.push(ch);
            i += ch.len_utf8();
            continue;
        }
        let mut j = i + usize::from(signed);
        while digit(j) {
            j += 1;
        }
        if b.get(j) == Some(&b'.') && digit(j + 1) {
            j += 1;
            while digit(j) {
                j += 1;
            }
        }
        if matches!(b.get(j), Some(b'e' | b'E')) {
            let k = j + 1 + usize::from(matches!(b.get(j + 1), Some(b'+' | b'-')));
            if digit(k) {
                j = k;
                while digit(j) {
                    j += 1;
                }
            }
        }
        out.push('#');
        i = j;
    }
    out
}

/// Failed designs of one reason.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Failure {
    pub reason: String,
    pub count: usize,
    /// The smallest design id that failed so (`design DIR --id` shows it).
    pub first_design_id: usize,
}

/// The best feasible design in one objective.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Best {
    pub objective: String,
    pub design_id: usize,
    pub value: f64,
}

/// What a table says beyond its front: why designs failed, what each
/// constraint removed, the best design per objective.
#[derive(Clone, Debug, Default)]
pub struct Findings {
    /// Most frequent first (then by reason).
    pub failures: Vec<Failure>,
    /// Each constraint and the ok designs outside it (a design outside two
    /// counts for both).
    pub constraint_removed: Vec<(String, usize)>,
    /// Ok designs outside any constraint.
    pub constraint_removed_any: usize,
    pub best: Vec<Best>,
}

impl Findings {
    /// The lines printed at the end of `sweep`, `merge` and `pareto`.
    pub fn lines(&self) -> Vec<String> {
        let mut v = vec![];
        if !self.failures.is_empty() {
            let n: usize = self.failures.iter().map(|f| f.count).sum();
            v.push(format!("failed: {n} designs, by reason (numbers as #):"));
            for f in &self.failures {
                v.push(format!(
                    "  {:>7}  {} (first: design {})",
                    f.count, f.reason, f.first_design_id
                ));
            }
        }
        if !self.constraint_removed.is_empty() {
            let each: Vec<String> = self
                .constraint_removed
                .iter()
                .map(|(n, c)| format!("{n} {c}"))
                .collect();
            v.push(format!(
                "removed by constraints: {} designs (by each: {})",
                self.constraint_removed_any,
                each.join(", ")
            ));
        }
        for b in &self.best {
            v.push(format!(
                "best {}: {} (design {})",
                b.objective, b.value, b.design_id
            ));
        }
        v
    }
}

/// Failed designs by [`reason`], at most [`MAX_REASONS`] of them apart.
#[derive(Default)]
struct Reasons {
    /// reason -> (count, first design id)
    groups: std::collections::HashMap<String, (usize, usize)>,
    other: (usize, usize),
}

impl Reasons {
    fn add(&mut self, status: &[u8], id: usize) {
        let r = reason(&String::from_utf8_lossy(status));
        let full = self.groups.len() >= MAX_REASONS;
        let slot = match self.groups.get_mut(&r) {
            Some(g) => g,
            None if full => &mut self.other,
            None => self.groups.entry(r).or_insert((0, usize::MAX)),
        };
        slot.0 += 1;
        slot.1 = slot.1.min(id);
    }

    fn finish(self) -> Vec<Failure> {
        let mut v: Vec<Failure> = self
            .groups
            .into_iter()
            .map(|(reason, (count, first))| Failure {
                reason,
                count,
                first_design_id: first,
            })
            .collect();
        v.sort_by(|a, b| b.count.cmp(&a.count).then_with(|| a.reason.cmp(&b.reason)));
        if self.other.0 > 0 {
            v.push(Failure {
                reason: format!("(other reasons: more than {MAX_REASONS} distinct ones)"),
                count: self.other.0,
                first_design_id: self.other.1,
            });
        }
        v
    }
}

/// Rank the front by distance to the ideal point: each objective is
/// normalised to [0, 1] over the front (0 at its best value there, 1 at its
/// worst; an objective constant over the front is 0), the ideal point is 0 in
/// every objective, and `front_rank` 1 is the design nearest it (Euclidean
/// distance). Equal distances share a rank (1, 2, 2, 4), so identical
/// designs get the same one.
pub fn rank(front: &mut [FrontRow], senses: &[Sense]) {
    let d = senses.len();
    let minimised = |r: &FrontRow, k: usize| match senses[k] {
        Sense::Min => r.values[k],
        Sense::Max => -r.values[k],
    };
    let mut lo = vec![f64::INFINITY; d];
    let mut hi = vec![f64::NEG_INFINITY; d];
    for r in front.iter() {
        for k in 0..d {
            lo[k] = lo[k].min(minimised(r, k));
            hi[k] = hi[k].max(minimised(r, k));
        }
    }
    let dist: Vec<f64> = front
        .iter()
        .map(|r| {
            (0..d)
                .map(|k| {
                    let span = hi[k] - lo[k];
                    if span > 0.0 {
                        ((minimised(r, k) - lo[k]) / span).powi(2)
                    } else {
                        0.0
                    }
                })
                .sum::<f64>()
                .sqrt()
        })
        .collect();
    let mut order: Vec<usize> = (0..front.len()).collect();
    order.sort_by(|&a, &b| dist[a].total_cmp(&dist[b]));
    for (pos, &i) in order.iter().enumerate() {
        front[i].rank = if pos > 0 && dist[order[pos - 1]] == dist[i] {
            front[order[pos - 1]].rank
        } else {
            pos + 1
        };
    }
}

/// What one pass over a results table gathers: counts, the front, a cloud.
pub struct Tally {
    id: usize,
    status: usize,
    objectives: Vec<(usize, Sense)>,
    objective_names: Vec<String>,
    constraint_names: Vec<String>,
    constraints: Vec<(usize, Option<f64>, Option<f64>)>,
    /// Ok designs outside each constraint.
    removed: Vec<usize>,
    reasons: Reasons,
    pub ok: usize,
    pub failed: usize,
    pub feasible: usize,
    /// Feasible rows with an objective that is not a number.
    pub not_a_number: usize,
    // candidates: objectives minimised, row after row
    values: Vec<f64>,
    rows: Vec<(usize, usize, u64)>,
    chunk: usize,
    limit: usize,
    /// Feasible designs and infeasible ones (ok, outside a constraint).
    cloud: Cloud,
    infeasible: Cloud,
    scratch: Vec<f64>,
}

/// An evenly thinned sample of the points of a plot, with its extremes.
#[derive(Default)]
struct Cloud {
    points: Vec<(f64, f64, f64)>,
    stride: usize,
    seen: usize,
    extremes: [Option<(f64, f64, f64)>; 4],
}

impl Cloud {
    fn see(&mut self, p: (f64, f64, f64)) {
        for (k, e) in self.extremes.iter_mut().enumerate() {
            let replace = match e {
                None => true,
                Some(q) => match k {
                    0 => p.0 < q.0,
                    1 => p.0 > q.0,
                    2 => p.1 < q.1,
                    _ => p.1 > q.1,
                },
            };
            if replace {
                *e = Some(p);
            }
        }
        if self.seen.is_multiple_of(self.stride.max(1)) {
            self.points.push(p);
            if self.points.len() == 2 * CLOUD {
                // keep every other one: those at multiples of the doubled stride
                let mut k = 0;
                self.points.retain(|_| {
                    k += 1;
                    k % 2 == 1
                });
                self.stride = 2 * self.stride.max(1);
            }
        }
        self.seen += 1;
    }

    fn finish(self) -> Vec<(f64, f64, f64)> {
        let mut v = self.points;
        if self.stride > 1 {
            // thinned: keep the extremes so the axes still span every point
            v.extend(self.extremes.iter().flatten());
        }
        v
    }
}

/// What a results table looks like on its plot: the front rows, a thinned
/// cloud of the feasible designs and one of the infeasible ones.
pub struct Picture {
    pub front: Vec<FrontRow>,
    pub findings: Findings,
    pub feasible: Vec<(f64, f64, f64)>,
    pub infeasible: Vec<(f64, f64, f64)>,
    pub failed: usize,
}

impl Tally {
    pub fn new(
        columns: &[String],
        objectives: &[(String, Sense)],
        constraints: &[Constraint],
    ) -> Result<Tally> {
        let kept: Vec<(&Constraint, usize)> = constraints
            .iter()
            .filter_map(|c| col(columns, &c.name).ok().map(|i| (c, i)))
            .collect();
        Ok(Tally {
            id: col(columns, "design_id")?,
            status: col(columns, "status")?,
            objectives: objectives
                .iter()
                .map(|(n, s)| col(columns, n).map(|c| (c, *s)))
                .collect::<Result<_>>()?,
            objective_names: objectives.iter().map(|o| o.0.clone()).collect(),
            constraint_names: kept.iter().map(|(c, _)| c.name.clone()).collect(),
            constraints: kept.iter().map(|&(c, i)| (i, c.min, c.max)).collect(),
            removed: vec![0; kept.len()],
            reasons: Reasons::default(),
            ok: 0,
            failed: 0,
            feasible: 0,
            not_a_number: 0,
            values: vec![],
            rows: vec![],
            chunk: CHUNK,
            limit: CHUNK,
            cloud: Cloud::default(),
            infeasible: Cloud::default(),
            scratch: vec![],
        })
    }

    /// Count one row (at byte `offset` of file number `source`).
    pub fn add(&mut self, rec: &ByteRecord, source: usize, offset: u64) {
        if &rec[self.status] != b"ok" {
            self.failed += 1;
            let id = id_of(&rec[self.id]).unwrap_or(usize::MAX);
            self.reasons.add(&rec[self.status], id);
            return;
        }
        self.ok += 1;
        // every constraint is tested: one outside two counts for both
        let mut inside = true;
        for (k, &(c, min, max)) in self.constraints.iter().enumerate() {
            let v = number(&rec[c]);
            if !(min.is_none_or(|m| v >= m) && max.is_none_or(|m| v <= m)) {
                self.removed[k] += 1;
                inside = false;
            }
        }
        if inside {
            self.feasible += 1;
        }
        if self.objectives.is_empty() {
            return;
        }
        self.scratch.clear();
        self.scratch
            .extend(self.objectives.iter().map(|&(c, _)| number(&rec[c])));
        if self.objectives.len() >= 2 && self.scratch[0].is_finite() && self.scratch[1].is_finite()
        {
            let p = (
                self.scratch[0],
                self.scratch[1],
                self.scratch.get(2).copied().unwrap_or(0.0),
            );
            if inside {
                self.cloud.see(p);
            } else {
                self.infeasible.see(p);
            }
        }
        if !inside {
            return;
        }
        if self.scratch.iter().any(|v| !v.is_finite()) {
            self.not_a_number += 1;
            return;
        }
        let id = id_of(&rec[self.id]).unwrap_or(usize::MAX);
        for (&(_, s), &v) in self.objectives.iter().zip(&self.scratch) {
            self.values.push(match s {
                Sense::Min => v,
                Sense::Max => -v,
            });
        }
        self.rows.push((id, source, offset));
        if self.rows.len() >= self.limit {
            self.reduce();
            self.limit = self.chunk.max(2 * self.rows.len());
        }
    }

    /// Drop the candidates dominated by others.
    fn reduce(&mut self) {
        let d = self.objectives.len();
        if d == 0 {
            return;
        }
        let keep = pareto::front_flat(&self.values, d);
        for (to, &from) in keep.iter().enumerate() {
            self.rows[to] = self.rows[from];
            self.values.copy_within(from * d..(from + 1) * d, to * d);
        }
        self.rows.truncate(keep.len());
        self.values.truncate(keep.len() * d);
    }

    /// The front by design id (then by position), and the clouds for the plot.
    pub fn finish(mut self) -> Picture {
        self.reduce();
        let d = self.objectives.len();
        let mut front: Vec<FrontRow> = self
            .rows
            .iter()
            .enumerate()
            .map(|(i, &(id, source, offset))| FrontRow {
                id,
                source,
                offset,
                values: self.objectives[..]
                    .iter()
                    .zip(&self.values[i * d..(i + 1) * d])
                    .map(|(&(_, s), &v)| if s == Sense::Max { -v } else { v })
                    .collect(),
                rank: 0,
            })
            .collect();
        front.sort_by_key(|r| (r.id, r.source, r.offset));
        let senses: Vec<Sense> = self.objectives.iter().map(|o| o.1).collect();
        rank(&mut front, &senses);
        // the best value of an objective over the candidates is on the
        // (weak) front; ties go to the smallest id
        let best = senses
            .iter()
            .enumerate()
            .filter_map(|(k, &s)| {
                let better = |a: f64, b: f64| if s == Sense::Min { a < b } else { a > b };
                let r = front
                    .iter()
                    .fold(None, |acc: Option<&FrontRow>, r| match acc {
                        Some(b) if !better(r.values[k], b.values[k]) => Some(b),
                        _ => Some(r),
                    })?;
                Some(Best {
                    objective: self.objective_names[k].clone(),
                    design_id: r.id,
                    value: r.values[k],
                })
            })
            .collect();
        let findings = Findings {
            failures: std::mem::take(&mut self.reasons).finish(),
            constraint_removed: self
                .constraint_names
                .iter()
                .cloned()
                .zip(self.removed.iter().copied())
                .collect(),
            constraint_removed_any: self.ok - self.feasible,
            best,
        };
        Picture {
            front,
            findings,
            feasible: self.cloud.finish(),
            infeasible: self.infeasible.finish(),
            failed: self.failed,
        }
    }
}

/// One pass over a results table: its columns and the tally of its rows.
pub fn scan(
    path: &Path,
    objectives: &[(String, Sense)],
    constraints: &[Constraint],
) -> Result<(Vec<String>, Tally)> {
    let mut rd = reader(path)?;
    let columns = header(&mut rd, path)?;
    let mut t = Tally::new(&columns, objectives, constraints)?;
    let mut rec = ByteRecord::new();
    while let Some(offset) = next_record(&mut rd, &mut rec, path)? {
        t.add(&rec, 0, offset);
    }
    Ok((columns, t))
}

/// The column pareto.csv adds to the results table's ([`rank`]).
pub const FRONT_RANK: &str = "front_rank";

/// Write the header and the given rows (read back from `sources` at their
/// offsets) to `out`, each with its `front_rank` last.
pub fn copy_rows(
    sources: &[PathBuf],
    columns: &[String],
    rows: &[FrontRow],
    out: impl Write,
) -> Result<()> {
    let mut readers = sources
        .iter()
        .map(|p| -> Result<_> {
            let f = File::open(p).with_context(|| format!("cannot read {}", p.display()))?;
            Ok(csv::ReaderBuilder::new().has_headers(false).from_reader(f))
        })
        .collect::<Result<Vec<_>>>()?;
    let mut w = csv::Writer::from_writer(out);
    // a table that has the column already (a pareto.csv) gets it rewritten
    let had = columns.iter().position(|c| c == FRONT_RANK);
    if had.is_some() {
        w.write_record(columns)?;
    } else {
        w.write_record(columns.iter().map(String::as_str).chain([FRONT_RANK]))?;
    }
    let mut rec = ByteRecord::new();
    let mut ranked = ByteRecord::new();
    for r in rows {
        let rd = &mut readers[r.source];
        let mut pos = csv::Position::new();
        pos.set_byte(r.offset);
        rd.seek(pos)?;
        if !rd.read_byte_record(&mut rec)? {
            bail_input!("{}: changed while it was read", sources[r.source].display());
        }
        let rank = r.rank.to_string();
        ranked.clear();
        for (i, f) in rec.iter().enumerate() {
            ranked.push_field(if Some(i) == had { rank.as_bytes() } else { f });
        }
        if had.is_none() {
            ranked.push_field(rank.as_bytes());
        }
        w.write_byte_record(&ranked)?;
    }
    w.flush()?;
    Ok(())
}

/// Write the rows to `path` as it is (for a staged [`output::Outputs`] file).
pub fn write_rows_to(
    path: &Path,
    sources: &[PathBuf],
    columns: &[String],
    rows: &[FrontRow],
) -> Result<()> {
    let f = File::create(path).with_context(|| format!("cannot write {}", path.display()))?;
    copy_rows(
        sources,
        columns,
        rows,
        std::io::BufWriter::with_capacity(1 << 16, f),
    )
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

/// pareto.svg (or `pareto --plot`): the first two objectives on the axes,
/// infeasible designs grey, dominated feasible ones light, the front on top
/// coloured by the third objective (with its colour bar) or red; with three
/// objectives the three pairwise views below. The format follows the
/// extension of `path`. Past 20,000 designs of a kind the clouds are evenly
/// thinned (their extremes kept), the front never.
pub fn plot_front(
    files: &mut output::Outputs,
    path: &Path,
    pic: &Picture,
    objectives: &[(String, Sense)],
) -> Result<()> {
    let format = plot::Format::of("--plot", path)?;
    let d = objectives.len().min(3);
    // angles drawn in degrees, as labelled
    let f: Vec<f64> = objectives[..d]
        .iter()
        .map(|o| plot::drawn_factor(&o.0))
        .collect();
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
    let mut notes = vec![];
    if pic.failed > 0 {
        notes.push(format!("{} failed (not drawn)", pic.failed));
    }
    let s = plot::Scatter {
        title,
        labels: objectives
            .iter()
            .take(3)
            .map(|o| plot::label(&o.0))
            .collect(),
        points,
        colour: (d >= 3).then_some(2),
        notes,
        pairs: d >= 3,
    };
    files.write::<crate::error::Error>(path, |tmp| plot::scatter(tmp, format, &s))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    /// The front by the definition, over the whole table in memory: ok rows
    /// inside the constraints with finite objectives, each against all.
    fn brute(rows: &[Vec<String>], obj: &[(usize, Sense)], cons: &[(usize, f64)]) -> Vec<usize> {
        let v = |r: &Vec<String>, c: usize| r[c].parse::<f64>().unwrap_or(f64::NAN);
        let pts: Vec<(usize, Vec<f64>)> = rows
            .iter()
            .filter(|r| r.last().unwrap() == "ok")
            .filter(|r| cons.iter().all(|&(c, min)| v(r, c) >= min))
            .map(|r| {
                let p: Vec<f64> = obj
                    .iter()
                    .map(|&(c, s)| if s == Sense::Max { -v(r, c) } else { v(r, c) })
                    .collect();
                (r[0].parse().unwrap(), p)
            })
            .filter(|(_, p)| p.iter().all(|x| x.is_finite()))
            .collect();
        let mut ids: Vec<usize> = pts
            .iter()
            .filter(|(_, p)| {
                !pts.iter().any(|(_, q)| {
                    q.iter().zip(p).all(|(a, b)| a <= b) && q.iter().zip(p).any(|(a, b)| a < b)
                })
            })
            .map(|(i, _)| *i)
            .collect();
        ids.sort_unstable();
        ids
    }

    #[test]
    fn streamed_front_matches_brute_force_with_ties_nan_and_infeasible_rows() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("results.csv");
        for d in 1..=4 {
            for trial in 0..12 {
                let n = 20 + trial * 37;
                // column 1..=4: objectives; 5: the constrained value
                let mut rows: Vec<Vec<String>> = (0..n)
                    .map(|id| {
                        let mut r = vec![id.to_string()];
                        for _ in 0..5 {
                            let x = rng.random_range(0..6) as f64;
                            r.push(match rng.random_range(0..40) {
                                0 => "nan".into(),
                                1 => String::new(),
                                _ => format!("{x}"),
                            });
                        }
                        let failed = rng.random_range(0..10) == 0;
                        r.push(
                            if failed {
                                "contact: failed, \"quoted\""
                            } else {
                                "ok"
                            }
                            .into(),
                        );
                        r
                    })
                    .collect();
                // exact duplicates of earlier rows (under other ids), ids shuffled
                for k in 0..n / 5 {
                    let mut r = rows[k * 3 % n].clone();
                    r[0] = (n + k).to_string();
                    rows.push(r);
                }
                rows.reverse();
                let mut w = csv::Writer::from_path(&path).unwrap();
                w.write_record(["design_id", "a", "b", "c", "e", "g", "status"])
                    .unwrap();
                for r in &rows {
                    w.write_record(r).unwrap();
                }
                w.flush().unwrap();
                let names = ["a", "b", "c", "e"];
                let senses = [Sense::Min, Sense::Max, Sense::Min, Sense::Max];
                let objectives: Vec<(String, Sense)> =
                    (0..d).map(|k| (names[k].to_string(), senses[k])).collect();
                let constraints = [Constraint {
                    name: "g".into(),
                    min: Some(1.0),
                    max: None,
                }];
                let obj: Vec<(usize, Sense)> = (0..d).map(|k| (k + 1, senses[k])).collect();
                let want = brute(&rows, &obj, &[(5, 1.0)]);
                // whole-table and small chunks (the front carried over many times)
                for chunk in [CHUNK, 7] {
                    let mut rd = reader(&path).unwrap();
                    let columns = header(&mut rd, &path).unwrap();
                    let mut t = Tally::new(&columns, &objectives, &constraints).unwrap();
                    t.chunk = chunk;
                    t.limit = chunk;
                    let mut rec = ByteRecord::new();
                    while let Some(o) = next_record(&mut rd, &mut rec, &path).unwrap() {
                        t.add(&rec, 0, o);
                    }
                    let front = t.finish().front;
                    let got: Vec<usize> = front.iter().map(|r| r.id).collect();
                    assert_eq!(got, want, "d {d} trial {trial} chunk {chunk}");
                    // the copied rows are those rows, by id, as written
                    let mut out = vec![];
                    copy_rows(std::slice::from_ref(&path), &columns, &front, &mut out).unwrap();
                    let mut expect = csv::Writer::from_writer(vec![]);
                    expect
                        .write_record(columns.iter().map(String::as_str).chain([FRONT_RANK]))
                        .unwrap();
                    for (id, f) in want.iter().zip(&front) {
                        let mut r = rows
                            .iter()
                            .find(|r| r[0] == id.to_string())
                            .unwrap()
                            .clone();
                        r.push(f.rank.to_string());
                        expect.write_record(&r).unwrap();
                    }
                    assert_eq!(out, expect.into_inner().unwrap());
                }
            }
        }
    }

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

    fn row(id: usize, values: &[f64]) -> FrontRow {
        FrontRow {
            id,
            source: 0,
            offset: 0,
            values: values.to_vec(),
            rank: 0,
        }
    }

    #[test]
    fn the_front_is_ranked_by_normalised_distance_to_the_ideal_point() {
        // min a over [0, 10], max b over [0, 100]: normalised (a/10, 1 - b/100)
        // distances: 0 -> (0, 1) 1; 1 -> (0.2, 0.4) 0.447; 2 -> (0.5, 0.1)
        // 0.510; 3 -> (1, 0) 1; 4 -> (0.3, 0.3) 0.424; 5 = 1 (a tie)
        let pts = [
            [0.0, 0.0],
            [2.0, 60.0],
            [5.0, 90.0],
            [10.0, 100.0],
            [3.0, 70.0],
            [2.0, 60.0],
        ];
        let mut front: Vec<FrontRow> = pts.iter().enumerate().map(|(i, p)| row(i, p)).collect();
        rank(&mut front, &[Sense::Min, Sense::Max]);
        let ranks: Vec<usize> = front.iter().map(|r| r.rank).collect();
        assert_eq!(ranks, [5, 2, 4, 5, 1, 2]);
        // scale does not matter: b in other units, the same ranks
        for r in &mut front {
            r.values[1] *= 1e-6;
        }
        rank(&mut front, &[Sense::Min, Sense::Max]);
        assert_eq!(front.iter().map(|r| r.rank).collect::<Vec<_>>(), ranks);
        // three objectives, one constant over the front: it adds nothing
        let mut front: Vec<FrontRow> = [[1.0, 4.0, 7.0], [2.0, 2.0, 7.0], [4.0, 1.0, 7.0]]
            .iter()
            .enumerate()
            .map(|(i, p)| row(i, p))
            .collect();
        // (0, 1), (1/3, 1/3), (1, 0)
        rank(&mut front, &[Sense::Min, Sense::Min, Sense::Max]);
        assert_eq!(front.iter().map(|r| r.rank).collect::<Vec<_>>(), [2, 1, 2]);
        // one design: rank 1
        let mut one = vec![row(7, &[3.0])];
        rank(&mut one, &[Sense::Min]);
        assert_eq!(one[0].rank, 1);
    }

    #[test]
    fn failure_reasons_strip_numbers_but_not_words() {
        assert_eq!(
            reason("contact: no root after 50 iterations at h=0.0254 m (-1.5e-3 N)"),
            "contact: no root after # iterations at h=# m (# N)"
        );
        assert_eq!(
            reason("plies.count: must be an even number >= 2, got 3"),
            "plies.count: must be an even number >= #, got #"
        );
        // hyphens in words and the 3 of "A3" : a number only where it stands alone
        assert_eq!(
            reason("non-finite value in A-3 at .5"),
            "non-finite value in A-# at #"
        );
        assert_eq!(reason("θ = 1.0e+2 °"), "θ = # °");
    }

    #[test]
    fn the_tally_counts_reasons_constraints_and_best_designs() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("results.csv");
        std::fs::write(
            &path,
            "design_id,a,b,g,h,status\n\
             0,1,5,1,1,ok\n\
             1,2,6,0,1,ok\n\
             2,3,9,0,0,ok\n\
             3,,,,,no root after 50 iterations\n\
             4,4,8,1,0,ok\n\
             5,,,,,no root after 12 iterations\n\
             6,,,,,bad ply at 3 deg\n\
             7,5,9,1,1,ok\n\
             8,0.5,1,1,1,ok\n",
        )
        .unwrap();
        let cons = [
            Constraint {
                name: "g".into(),
                min: Some(0.5),
                max: None,
            },
            Constraint {
                name: "h".into(),
                min: None,
                max: Some(0.5),
            },
        ];
        // h <= 0.5 and g >= 0.5: only design 4 is inside both
        let (_, t) = scan(
            &path,
            &[("a".into(), Sense::Min), ("b".into(), Sense::Max)],
            &cons[..1],
        )
        .unwrap();
        let pic = t.finish();
        let f = &pic.findings;
        assert_eq!(
            f.failures,
            [
                Failure {
                    reason: "no root after # iterations".into(),
                    count: 2,
                    first_design_id: 3
                },
                Failure {
                    reason: "bad ply at # deg".into(),
                    count: 1,
                    first_design_id: 6
                }
            ]
        );
        assert_eq!(f.constraint_removed, [("g".to_string(), 2)]);
        assert_eq!(f.constraint_removed_any, 2);
        // feasible: 0 (1, 5), 4 (4, 8), 7 (5, 9), 8 (0.5, 1); front: 8, 0, 4, 7
        assert_eq!(
            pic.front.iter().map(|r| r.id).collect::<Vec<_>>(),
            [0, 4, 7, 8]
        );
        assert_eq!(
            f.best,
            [
                Best {
                    objective: "a".into(),
                    design_id: 8,
                    value: 0.5
                },
                Best {
                    objective: "b".into(),
                    design_id: 7,
                    value: 9.0
                }
            ]
        );
        let (_, t) = scan(&path, &[("a".into(), Sense::Min)], &cons).unwrap();
        let pic = t.finish();
        assert_eq!(
            pic.findings.constraint_removed,
            [("g".to_string(), 2), ("h".to_string(), 4)]
        );
        // 1 and 2 outside g; 0, 1, 7, 8 outside h: 5 designs outside any
        assert_eq!(pic.findings.constraint_removed_any, 5);
        assert_eq!(pic.front.iter().map(|r| r.id).collect::<Vec<_>>(), [4]);
    }
}
