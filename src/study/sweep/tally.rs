//! The tally of a results table in one streamed pass: the Pareto front
//! (filtered a chunk at a time), its ranking, the clouds of feasible and
//! infeasible designs for the plot, and the copy of the front's rows.
//! Memory is bounded by the front and one chunk, not by the table.

use super::outputs::col;
use super::reasons::{Best, Findings, Reasons};
use super::spec::{Constraint, Sense};
use super::table::{header, id_of, next_record, number, reader};
use crate::bail_input;
use crate::model::error::{Context, Result};
use crate::study::{indicators, pareto};
use csv::ByteRecord;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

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
    /// `crowding_distance` on the front ([`indicators::crowding_distance`]).
    pub crowding: f64,
}

/// Rank the front by distance to the ideal point: each objective is
/// normalised to [0, 1] over the front (0 at its best value there, 1 at its
/// worst; an objective constant over the front is 0), the ideal point is 0 in
/// every objective, and `front_rank` 1 is the design nearest it (Euclidean
/// distance). Equal distances share a rank (1, 2, 2, 4), so identical
/// designs get the same one.
pub fn rank(front: &mut [FrontRow], senses: &[Sense]) {
    let dist: Vec<f64> = indicators::normalised(&minimised(front, senses))
        .iter()
        .map(|x| x.iter().map(|v| v * v).sum::<f64>().sqrt())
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

/// The objective values of the front, each minimised (a `max` one negated).
fn minimised(front: &[FrontRow], senses: &[Sense]) -> Vec<Vec<f64>> {
    front
        .iter()
        .map(|r| {
            r.values
                .iter()
                .zip(senses)
                .map(|(&v, s)| if *s == Sense::Max { -v } else { v })
                .collect()
        })
        .collect()
}

/// Each front design's crowding distance, and the front's hypervolume in
/// the objectives normalised over it, reference [`indicators::HV_REFERENCE`]
/// in each (None when too costly to compute exactly).
pub(crate) fn crowd(front: &mut [FrontRow], senses: &[Sense]) -> Option<f64> {
    let m = minimised(front, senses);
    for (r, c) in front.iter_mut().zip(indicators::crowding_distance(&m)) {
        r.crowding = c;
    }
    let x = indicators::normalised(&m);
    indicators::hypervolume(&x, &vec![indicators::HV_REFERENCE; senses.len()])
}

/// Feasible designs whose non-domination levels are computed at most (their
/// ids and objectives are held: 32 bytes and more a design).
const LEVELS_ROWS: usize = 2_000_000;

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
    /// Every feasible design's id and minimised objectives, for the levels
    /// (None past [`LEVELS_ROWS`]).
    all: Option<(Vec<usize>, Vec<f64>)>,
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
    /// (design id, non-domination level) of every feasible design, by id;
    /// None past [`LEVELS_ROWS`] designs or without objectives.
    pub levels: Option<Vec<(usize, usize)>>,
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
            all: Some((vec![], vec![])),
        })
    }

    /// Count one row (at byte `offset` of file number `source`): None for a
    /// failed design, else whether it meets every constraint.
    pub fn add(&mut self, rec: &ByteRecord, source: usize, offset: u64) -> Option<bool> {
        if &rec[self.status] != b"ok" {
            self.failed += 1;
            let id = id_of(&rec[self.id]).unwrap_or(usize::MAX);
            self.reasons.add(&rec[self.status], id);
            return None;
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
            return Some(inside);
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
            return Some(false);
        }
        if self.scratch.iter().any(|v| !v.is_finite()) {
            self.not_a_number += 1;
            return Some(true);
        }
        let id = id_of(&rec[self.id]).unwrap_or(usize::MAX);
        for (&(_, s), &v) in self.objectives.iter().zip(&self.scratch) {
            self.values.push(match s {
                Sense::Min => v,
                Sense::Max => -v,
            });
        }
        if let Some(all) = &mut self.all {
            if all.0.len() < LEVELS_ROWS {
                all.0.push(id);
                let d = self.objectives.len();
                all.1
                    .extend_from_slice(&self.values[self.values.len() - d..]);
            } else {
                self.all = None;
            }
        }
        self.rows.push((id, source, offset));
        if self.rows.len() >= self.limit {
            self.reduce();
            self.limit = self.chunk.max(2 * self.rows.len());
        }
        Some(true)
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
                crowding: 0.0,
            })
            .collect();
        front.sort_by_key(|r| (r.id, r.source, r.offset));
        let senses: Vec<Sense> = self.objectives.iter().map(|o| o.1).collect();
        rank(&mut front, &senses);
        let hypervolume = if senses.is_empty() {
            None
        } else {
            crowd(&mut front, &senses)
        };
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
            hypervolume,
        };
        let d = self.objectives.len();
        let levels = self.all.take().filter(|_| d > 0).and_then(|(ids, v)| {
            let l = pareto::levels(&v, d)?;
            let mut by_id: Vec<(usize, usize)> = ids.into_iter().zip(l).collect();
            by_id.sort_unstable();
            Some(by_id)
        });
        Picture {
            front,
            levels,
            findings,
            feasible: self.cloud.finish(),
            infeasible: self.infeasible.finish(),
            failed: self.failed,
        }
    }
}

/// One pass over a results table: its columns and the tally of its rows.
pub(crate) fn scan(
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

/// The columns pareto.csv adds to the results table's ([`rank`], [`crowd`]).
pub(crate) const FRONT_RANK: &str = "front_rank";
pub(crate) const CROWDING: &str = "crowding_distance";

/// Read the given rows back from `sources` at their offsets, each with
/// `each(row, record)`, in the order given.
pub(crate) fn rows_at(
    sources: &[PathBuf],
    rows: &[FrontRow],
    mut each: impl FnMut(&FrontRow, &ByteRecord) -> Result<()>,
) -> Result<()> {
    let mut readers = sources
        .iter()
        .map(|p| -> Result<_> {
            let f = File::open(p).with_context(|| format!("cannot read {}", p.display()))?;
            Ok(csv::ReaderBuilder::new().has_headers(false).from_reader(f))
        })
        .collect::<Result<Vec<_>>>()?;
    let mut rec = ByteRecord::new();
    for r in rows {
        let rd = &mut readers[r.source];
        let mut pos = csv::Position::new();
        pos.set_byte(r.offset);
        rd.seek(pos)?;
        if !rd.read_byte_record(&mut rec)? {
            bail_input!("{}: changed while it was read", sources[r.source].display());
        }
        each(r, &rec)?;
    }
    Ok(())
}

/// Write the header and the given rows (read back from `sources` at their
/// offsets) to `out`, each with its `front_rank` and `crowding_distance`
/// last (a table that has them already, a pareto.csv, gets them anew).
pub(crate) fn copy_rows(
    sources: &[PathBuf],
    columns: &[String],
    rows: &[FrontRow],
    out: impl Write,
) -> Result<()> {
    let mut w = csv::Writer::from_writer(out);
    let kept: Vec<usize> = (0..columns.len())
        .filter(|&i| columns[i] != FRONT_RANK && columns[i] != CROWDING)
        .collect();
    w.write_record(
        kept.iter()
            .map(|&i| columns[i].as_str())
            .chain([FRONT_RANK, CROWDING]),
    )?;
    let mut ranked = ByteRecord::new();
    rows_at(sources, rows, |r, rec| {
        ranked.clear();
        for &i in &kept {
            ranked.push_field(&rec[i]);
        }
        ranked.push_field(r.rank.to_string().as_bytes());
        ranked.push_field(crate::report::columns::shortest(r.crowding).as_bytes());
        Ok(w.write_byte_record(&ranked)?)
    })?;
    w.flush()?;
    Ok(())
}

/// Write the rows to `path` as it is (for a staged [`output::Outputs`] file).
pub(crate) fn write_rows_to(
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::sweep::reasons::Failure;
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
                        .write_record(
                            columns
                                .iter()
                                .map(String::as_str)
                                .chain([FRONT_RANK, CROWDING]),
                        )
                        .unwrap();
                    for (id, f) in want.iter().zip(&front) {
                        let mut r = rows
                            .iter()
                            .find(|r| r[0] == id.to_string())
                            .unwrap()
                            .clone();
                        r.push(f.rank.to_string());
                        r.push(crate::report::columns::shortest(f.crowding));
                        expect.write_record(&r).unwrap();
                    }
                    assert_eq!(out, expect.into_inner().unwrap());
                }
            }
        }
    }

    fn row(id: usize, values: &[f64]) -> FrontRow {
        FrontRow {
            id,
            source: 0,
            offset: 0,
            values: values.to_vec(),
            rank: 0,
            crowding: 0.0,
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
