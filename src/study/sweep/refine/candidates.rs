//! Which designs `refine` re-solves. Round 1: the linear front and the
//! designs within the margin of it (module notes of `refine`). Later rounds:
//! from the candidates solved so far, the ratio nonlinear / linear of every
//! objective and constrained column, and its envelope over them (widened by
//! [`WIDEN`]); an unsolved design joins when, anywhere inside that envelope,
//! it could meet every constraint and escape domination by the nonlinear
//! front found so far. Rounds go on until none joins, so the refined front is
//! the nonlinear front of every design whose shifts lie inside the envelope
//! (docs/model.md §14.3).

use crate::model::error::{Context, Result};
use crate::study::pareto;
use crate::study::sweep::outputs;
use crate::study::sweep::spec::{Constraint, Sense, SweepSpec};
use crate::study::sweep::table;
use crate::study::sweep::tally::{self, FrontRow};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// One candidate: its linear objective values and linear front rank.
pub(super) struct Candidate {
    pub id: usize,
    pub linear: Vec<f64>,
    pub linear_rank: Option<usize>,
}

/// An ok design of the linear table with finite objectives: its objective
/// values and constrained columns, as written.
pub(super) struct Linear {
    id: usize,
    objectives: Vec<f64>,
    constrained: Vec<f64>,
}

/// Objectives as minimised values (the ones to maximise negated).
pub(super) fn minimised(values: &[f64], senses: &[Sense]) -> Vec<f64> {
    values
        .iter()
        .zip(senses)
        .map(|(v, s)| match s {
            Sense::Min => *v,
            Sense::Max => -v,
        })
        .collect()
}

/// Within `[min, max]` widened by `margin` of each bound's magnitude.
pub(super) fn meets(c: &Constraint, v: f64, margin: f64) -> bool {
    c.min.is_none_or(|lo| v >= lo - margin * lo.abs())
        && c.max.is_none_or(|hi| v <= hi + margin * hi.abs())
}

/// The first round's candidates of a linear results table (see the module
/// notes), in id order, and every ok design with finite objectives (for
/// the later rounds).
pub(super) fn candidates(
    path: &Path,
    spec: &SweepSpec,
    margin: f64,
) -> Result<(Vec<Candidate>, Vec<Linear>)> {
    let mut rd = table::reader(path)?;
    let columns = table::header(&mut rd, path)?;
    let id = outputs::col(&columns, "design_id")?;
    let status = outputs::col(&columns, "status")?;
    let (objectives, constraints) = (spec.table_objectives(), spec.table_constraints());
    let obj: Vec<usize> = objectives
        .iter()
        .map(|(n, _)| outputs::col(&columns, n))
        .collect::<Result<_>>()?;
    let senses: Vec<Sense> = objectives.iter().map(|o| o.1).collect();
    let cons: Vec<(usize, &Constraint)> = constraints
        .iter()
        .map(|c| Ok((outputs::col(&columns, &c.name)?, c)))
        .collect::<Result<_>>()?;
    // (id, raw values, strictly feasible) of the designs within the margin
    let mut near: Vec<(usize, Vec<f64>, bool)> = vec![];
    let mut all: Vec<Linear> = vec![];
    for rec in rd.records() {
        let rec = rec.with_context(|| format!("cannot read {}", path.display()))?;
        if rec.get(status) != Some("ok") {
            continue;
        }
        let num = |i: usize| {
            rec.get(i)
                .and_then(|v| v.parse::<f64>().ok())
                .unwrap_or(f64::NAN)
        };
        let values: Vec<f64> = obj.iter().map(|&i| num(i)).collect();
        if values.iter().any(|v| !v.is_finite()) {
            continue;
        }
        let n = rec
            .get(id)
            .and_then(|v| v.parse().ok())
            .with_context(|| format!("{}: a row without a design_id", path.display()))?;
        all.push(Linear {
            id: n,
            objectives: values.clone(),
            constrained: cons.iter().map(|&(i, _)| num(i)).collect(),
        });
        if !cons.iter().all(|&(i, c)| meets(c, num(i), margin)) {
            continue;
        }
        let feasible = cons.iter().all(|&(i, c)| meets(c, num(i), 0.0));
        near.push((n, values, feasible));
    }
    let d = senses.len();
    let feasible: Vec<usize> = (0..near.len()).filter(|&i| near[i].2).collect();
    let flat: Vec<f64> = feasible
        .iter()
        .flat_map(|&i| minimised(&near[i].1, &senses))
        .collect();
    let on_front: Vec<usize> = if d == 0 {
        feasible.clone()
    } else {
        pareto::front_flat(&flat, d)
            .into_iter()
            .map(|k| feasible[k])
            .collect()
    };
    let mut lo = vec![f64::INFINITY; d];
    let mut hi = vec![f64::NEG_INFINITY; d];
    for &i in &feasible {
        for (k, v) in minimised(&near[i].1, &senses).into_iter().enumerate() {
            lo[k] = lo[k].min(v);
            hi[k] = hi[k].max(v);
        }
    }
    let slack: Vec<f64> = (0..d).map(|k| margin * (hi[k] - lo[k]).max(0.0)).collect();
    let fronts: Vec<Vec<f64>> = on_front
        .iter()
        .map(|&i| minimised(&near[i].1, &senses))
        .collect();
    // ranks of the linear front, as pareto.csv has them
    let mut rows: Vec<FrontRow> = on_front
        .iter()
        .map(|&i| FrontRow {
            id: near[i].0,
            source: 0,
            offset: 0,
            values: near[i].1.clone(),
            rank: 0,
            crowding: 0.0,
        })
        .collect();
    tally::rank(&mut rows, &senses);
    let rank_of: BTreeMap<usize, usize> = rows.iter().map(|r| (r.id, r.rank)).collect();
    let mut out: Vec<Candidate> = near
        .into_iter()
        .filter(|(_, v, _)| {
            let m = minimised(v, &senses);
            // beaten by more than the slack in every objective: dropped
            !fronts
                .iter()
                .any(|p| (0..d).all(|k| p[k] + slack[k] < m[k]))
        })
        .map(|(id, linear, _)| Candidate {
            id,
            linear,
            linear_rank: rank_of.get(&id).copied(),
        })
        .collect();
    out.sort_by_key(|c| c.id);
    Ok((out, all))
}

/// How far beyond the measured envelope of shifts a later round looks, on
/// each side: a quarter of the envelope's width, and at least 1 % of the
/// ratio (a single measured shift still gets a band).
pub(crate) const WIDEN: f64 = 0.25;
const FLOOR: f64 = 0.01;

/// The envelope of nonlinear / linear over the solved candidates, widened,
/// per objective and then per constrained column (table names); None where
/// no candidate measured it.
pub(crate) struct Shifts {
    pub columns: Vec<String>,
    pub envelope: Vec<Option<[f64; 2]>>,
}

/// The next round: the designs outside `cands` that the shifts measured on
/// the solved candidates (`rows`, the nonlinear table's fields by id) could
/// bring onto the nonlinear front; none when a column has no measured shift.
pub(super) fn next_round(
    linear: &[Linear],
    cands: &[Candidate],
    rows: &BTreeMap<usize, Vec<String>>,
    columns: &[String],
    nl: &SweepSpec,
) -> Result<(Vec<Candidate>, Shifts)> {
    let status = outputs::col(columns, "status")?;
    let (objectives, constraints) = (nl.table_objectives(), nl.table_constraints());
    let senses: Vec<Sense> = objectives.iter().map(|o| o.1).collect();
    let mut cols: Vec<usize> = vec![];
    for n in objectives
        .iter()
        .map(|o| &o.0)
        .chain(constraints.iter().map(|c| &c.name))
    {
        cols.push(outputs::col(columns, n)?);
    }
    let d = objectives.len();
    let by_id: BTreeMap<usize, &Linear> = linear.iter().map(|l| (l.id, l)).collect();
    let lin_of = |l: &Linear, k: usize| {
        if k < d {
            l.objectives[k]
        } else {
            l.constrained[k - d]
        }
    };
    // the measured ratios, and the front of the feasible solved candidates
    let mut lo = vec![f64::INFINITY; cols.len()];
    let mut hi = vec![f64::NEG_INFINITY; cols.len()];
    let mut front_pts: Vec<f64> = vec![];
    for c in cands {
        let (Some(r), Some(l)) = (rows.get(&c.id), by_id.get(&c.id)) else {
            continue;
        };
        if r[status] != "ok" {
            continue;
        }
        let num = |i: usize| r[i].parse::<f64>().unwrap_or(f64::NAN);
        for (k, &i) in cols.iter().enumerate() {
            let (a, b) = (lin_of(l, k), num(i));
            if a.is_finite() && b.is_finite() && a != 0.0 {
                lo[k] = lo[k].min(b / a);
                hi[k] = hi[k].max(b / a);
            }
        }
        let feasible = constraints
            .iter()
            .zip(&cols[d..])
            .all(|(c, &i)| meets(c, num(i), 0.0));
        let values: Vec<f64> = cols[..d].iter().map(|&i| num(i)).collect();
        if feasible && values.iter().all(|v| v.is_finite()) {
            front_pts.extend(minimised(&values, &senses));
        }
    }
    let envelope: Vec<Option<[f64; 2]>> = lo
        .iter()
        .zip(&hi)
        .map(|(&a, &b)| {
            (a <= b).then(|| {
                let w = (WIDEN * (b - a)).max(FLOOR * a.abs().max(b.abs()));
                [a - w, b + w]
            })
        })
        .collect();
    let shifts = Shifts {
        columns: objectives
            .iter()
            .map(|o| o.0.clone())
            .chain(constraints.iter().map(|c| c.name.clone()))
            .collect(),
        envelope: envelope.clone(),
    };
    if envelope.iter().any(Option::is_none) {
        return Ok((vec![], shifts));
    }
    let env: Vec<[f64; 2]> = envelope.into_iter().flatten().collect();
    let front: Vec<Vec<f64>> = if d == 0 || front_pts.is_empty() {
        vec![]
    } else {
        pareto::front_flat(&front_pts, d)
            .into_iter()
            .map(|k| front_pts[k * d..(k + 1) * d].to_vec())
            .collect()
    };
    let taken: BTreeSet<usize> = cands.iter().map(|c| c.id).collect();
    // the nonlinear value of column k of a design lies in [low, high]
    let range = |l: &Linear, k: usize| {
        let v = lin_of(l, k);
        let (a, b) = (v * env[k][0], v * env[k][1]);
        (a.min(b), a.max(b))
    };
    let mut more = vec![];
    for l in linear.iter().filter(|l| !taken.contains(&l.id)) {
        let may_meet = constraints.iter().enumerate().all(|(j, c)| {
            let (a, b) = range(l, d + j);
            c.min.is_none_or(|m| b >= m) && c.max.is_none_or(|m| a <= m)
        });
        if !may_meet {
            continue;
        }
        // its best case in each objective, minimised
        let best: Vec<f64> = (0..d)
            .map(|k| {
                let (a, b) = range(l, k);
                match senses[k] {
                    Sense::Min => a,
                    Sense::Max => -b,
                }
            })
            .collect();
        let beaten = front.iter().any(|p| {
            p.iter().zip(&best).all(|(x, y)| x <= y) && p.iter().zip(&best).any(|(x, y)| x < y)
        });
        if !beaten {
            more.push(Candidate {
                id: l.id,
                linear: l.objectives.clone(),
                linear_rank: None,
            });
        }
    }
    Ok((more, shifts))
}
