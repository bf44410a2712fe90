//! `pareto-nonlinear.csv` and `.svg`: the candidates' rows of both modes and
//! the front of the nonlinear ones.

use super::candidates::{Candidate, meets, minimised};
use crate::model::error::Result;
use crate::report::{output, plot};
use crate::study::pareto;
use crate::study::sweep::outputs;
use crate::study::sweep::spec::{Constraint, Sense, SweepSpec};
use crate::study::sweep::tally::{self, FrontRow};
use std::collections::BTreeMap;
use std::path::Path;

/// `pareto-nonlinear.csv` and `.svg` from the candidates' rows of both modes.
/// What the nonlinear rows of the candidates say (filled once every
/// candidate has its row; part of `refine/summary.json`).
#[derive(Default, Debug, serde::Serialize)]
pub struct FrontCounts {
    pub nonlinear_ok: usize,
    pub nonlinear_failed: usize,
    pub nonlinear_infeasible: usize,
    pub nonlinear_front: usize,
    /// Designs on both fronts, and on the nonlinear front only.
    pub kept_on_front: usize,
    pub new_on_front: usize,
    pub front_rank_1_design_id: Option<usize>,
}

pub(super) fn write_front(
    dir: &Path,
    nl: &SweepSpec,
    columns: &[String],
    cands: &[Candidate],
    rows: &BTreeMap<usize, Vec<String>>,
    s: &mut FrontCounts,
) -> Result<()> {
    let status = outputs::col(columns, "status")?;
    let (objectives, constraints) = (nl.table_objectives(), nl.table_constraints());
    let obj: Vec<usize> = objectives
        .iter()
        .map(|(n, _)| outputs::col(columns, n))
        .collect::<Result<_>>()?;
    let cons: Vec<(usize, &Constraint)> = constraints
        .iter()
        .map(|c| Ok((outputs::col(columns, &c.name)?, c)))
        .collect::<Result<_>>()?;
    let senses: Vec<Sense> = objectives.iter().map(|o| o.1).collect();
    // the nonlinear values and status of each candidate
    let mut state: Vec<(Vec<f64>, String)> = vec![];
    for c in cands {
        let r = &rows[&c.id];
        let num = |i: usize| r[i].parse::<f64>().unwrap_or(f64::NAN);
        let values: Vec<f64> = obj.iter().map(|&i| num(i)).collect();
        let st = if r[status] != "ok" {
            s.nonlinear_failed += 1;
            r[status].clone()
        } else if let Some((_, c)) = cons.iter().find(|&&(i, c)| !meets(c, num(i), 0.0)) {
            s.nonlinear_ok += 1;
            s.nonlinear_infeasible += 1;
            format!("infeasible: {}", c.name)
        } else if values.iter().any(|v| !v.is_finite()) {
            s.nonlinear_ok += 1;
            "objective not a number".into()
        } else {
            s.nonlinear_ok += 1;
            "ok".into()
        };
        state.push((values, st));
    }
    let feasible: Vec<usize> = (0..cands.len()).filter(|&i| state[i].1 == "ok").collect();
    let flat: Vec<f64> = feasible
        .iter()
        .flat_map(|&i| minimised(&state[i].0, &senses))
        .collect();
    let front: Vec<usize> = if senses.is_empty() {
        feasible.clone()
    } else {
        pareto::front_flat(&flat, senses.len())
            .into_iter()
            .map(|k| feasible[k])
            .collect()
    };
    let mut ranked: Vec<FrontRow> = front
        .iter()
        .map(|&i| FrontRow {
            id: i,
            source: 0,
            offset: 0,
            values: state[i].0.clone(),
            rank: 0,
            crowding: 0.0,
        })
        .collect();
    tally::rank(&mut ranked, &senses);
    let rank: BTreeMap<usize, usize> = ranked.iter().map(|r| (r.id, r.rank)).collect();
    s.nonlinear_front = front.len();
    s.kept_on_front = front
        .iter()
        .filter(|&&i| cands[i].linear_rank.is_some())
        .count();
    s.new_on_front = front.len() - s.kept_on_front;
    s.front_rank_1_design_id = ranked.iter().find(|r| r.rank == 1).map(|r| cands[r.id].id);
    // the re-ranked front first, then the other candidates by id
    let mut order: Vec<usize> = (0..cands.len()).collect();
    order.sort_by_key(|i| (rank.get(i).copied().unwrap_or(usize::MAX), cands[*i].id));
    let mut head = vec!["design_id".to_string()];
    // the axis columns as results.csv names them (with their unit in us)
    head.extend(columns[1..=nl.axes.len()].iter().cloned());
    for (n, _) in &objectives {
        head.push(format!("{n}_linear"));
        head.push(format!("{n}_nonlinear"));
    }
    head.extend(["front_rank_linear", "front_rank", "status"].map(String::from));
    let mut files = output::Outputs::new();
    files.write::<crate::model::error::Error>(&dir.join("pareto-nonlinear.csv"), |tmp| {
        let mut w = csv::Writer::from_path(tmp)?;
        w.write_record(&head)?;
        for &i in &order {
            let c = &cands[i];
            let r = &rows[&c.id];
            let mut f = vec![c.id.to_string()];
            f.extend((0..nl.axes.len()).map(|a| r[1 + a].clone()));
            for (k, v) in state[i].0.iter().enumerate() {
                f.push(format!("{}", c.linear[k]));
                f.push(if v.is_finite() {
                    format!("{v}")
                } else {
                    String::new()
                });
            }
            f.push(c.linear_rank.map(|r| r.to_string()).unwrap_or_default());
            f.push(rank.get(&i).map(|r| r.to_string()).unwrap_or_default());
            f.push(state[i].1.clone());
            w.write_record(&f)?;
        }
        w.flush()?;
        Ok(())
    })?;
    if senses.len() >= 2 {
        // solved designs, feasible or not (a failed solve has no values)
        let moves: Vec<plot::Move> = (0..cands.len())
            .filter(|&i| state[i].0[..2].iter().all(|v| v.is_finite()))
            .map(|i| plot::Move {
                from: (cands[i].linear[0], cands[i].linear[1]),
                to: (state[i].0[0], state[i].0[1]),
                front: rank.contains_key(&i),
                infeasible: state[i].1.starts_with("infeasible"),
            })
            .collect();
        let labels = [plot::label(&objectives[0].0), plot::label(&objectives[1].0)];
        let title = format!(
            "{}: {} designs re-solved nonlinear, {} on the nonlinear front ({} of them on the linear one)",
            nl.tire_name,
            cands.len(),
            s.nonlinear_front,
            s.kept_on_front
        );
        files.write::<crate::model::error::Error>(&dir.join("pareto-nonlinear.svg"), |tmp| {
            plot::moves(tmp, plot::ImageFormat::Svg, &title, &labels, &moves)
        })?;
    }
    files.commit()?;
    Ok(())
}
