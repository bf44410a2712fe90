//! `tiresweep refine DIR`: the designs of a finished linear sweep's Pareto
//! front, and those within a margin of it, solved again in the nonlinear
//! mode (docs/model.md, nonlinear mode), and the front re-ranked.
//!
//! Which designs: the linear sweep's feasible designs (status ok, every
//! constraint met, finite objectives) span each objective's range; a design
//! is a candidate when no front design beats it by more than `margin` of
//! that range in every objective (epsilon-non-dominance: the front itself
//! and the designs just behind it), and its constraints hold to within
//! `margin` of each bound's magnitude (a load floor that the nonlinear mode
//! may cross). The nonlinear mode moves loads by 20-35 %, but a whole front
//! moves together: what changes is the order near the front, which is what
//! the margin covers.
//!
//! Resumable and shardable like a sweep: rows go to `DIR/refine/results.csv`
//! (`DIR/refine/shard-I-of-N/results.csv` with `--shard`), appended per
//! batch; a later run skips the candidates found in any of those files, so
//! `refine DIR` after the shards have run gathers them (and solves what is
//! missing) and writes `DIR/pareto-nonlinear.csv` and
//! `DIR/pareto-nonlinear.svg`.

use super::evaluate::Cache;
use super::folder::{
    Shard, legacy_tire_hash, shard_dir, stored_tire_hash, tire_hash, tire_hash_matches,
};
use super::outputs;
use super::space::Space;
use super::spec::{Constraint, Sense, SweepSpec};
use super::stages::{Pipeline, SolvedBatch};
use super::table;
use super::tally;
use super::tally::FrontRow;
use crate::backend::assembly::Assembler;
use crate::model::error::{Context, Result};
use crate::{bail_input, report::output, report::plot, study::pareto};
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Default margin: 5 % of each objective's range over the feasible designs.
pub(crate) const DEFAULT_MARGIN: f64 = 0.05;

/// The folder of a refinement's rows and summary, inside the sweep's.
pub(crate) const REFINE_DIR: &str = "refine";
const SETTINGS: &str = "refine.toml";

pub struct RefineOptions {
    pub dir: PathBuf,
    pub margin: f64,
    pub threads: Option<usize>,
    pub shard: Shard,
    pub force: bool,
    pub progress: bool,
    pub assembler: Box<dyn Assembler>,
}

/// `DIR/refine/summary.json` (also returned to the command).
#[derive(Serialize, Debug)]
pub struct RefineSummary {
    pub margin: f64,
    pub kinematics: &'static str,
    pub linear_front: usize,
    pub candidates: usize,
    pub candidates_in_shard: usize,
    pub candidates_done: usize,
    pub evaluated_this_run: usize,
    pub seconds: f64,
    pub designs_per_second: f64,
    /// Filled once every candidate has its nonlinear row.
    pub nonlinear_ok: usize,
    pub nonlinear_failed: usize,
    pub nonlinear_infeasible: usize,
    pub nonlinear_front: usize,
    /// Designs on both fronts, and on the nonlinear front only.
    pub kept_on_front: usize,
    pub new_on_front: usize,
    pub front_rank_1_design_id: Option<usize>,
    pub complete: bool,
}

/// One candidate: its linear objective values and linear front rank.
struct Candidate {
    id: usize,
    linear: Vec<f64>,
    linear_rank: Option<usize>,
}

/// Objectives as minimised values (the ones to maximise negated).
fn minimised(values: &[f64], senses: &[Sense]) -> Vec<f64> {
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
fn meets(c: &Constraint, v: f64, margin: f64) -> bool {
    c.min.is_none_or(|lo| v >= lo - margin * lo.abs())
        && c.max.is_none_or(|hi| v <= hi + margin * hi.abs())
}

/// The candidates of a linear results table (see the module notes), in id
/// order. Holds the objective values of the feasible designs.
fn candidates(path: &Path, spec: &SweepSpec, margin: f64) -> Result<Vec<Candidate>> {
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
        if !cons.iter().all(|&(i, c)| meets(c, num(i), margin)) {
            continue;
        }
        let feasible = cons.iter().all(|&(i, c)| meets(c, num(i), 0.0));
        let n = rec
            .get(id)
            .and_then(|v| v.parse().ok())
            .with_context(|| format!("{}: a row without a design_id", path.display()))?;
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
    Ok(out)
}

/// The sweep of `dir` with the nonlinear kinematics.
fn nonlinear_spec(dir: &Path) -> Result<(SweepSpec, SweepSpec)> {
    let spec = super::spec::load_spec(&dir.join("sweep.toml"))
        .with_context(|| format!("{}: not a sweep output directory", dir.display()))?
        .with_units(super::folder::stored_units(dir)?);
    if stored_tire_hash(dir).is_none_or(|h| !tire_hash_matches(&spec, &h)) {
        bail_input!(
            "{}: the tire {:?} is not the one this sweep ran with (tire hash): refine would mix two tires; restore the tire file",
            dir.display(),
            spec.tire_name
        );
    }
    // a sweep writes summary.json last: without it the front may change
    if !dir.join("summary.json").is_file() {
        bail_input!(
            "{}: no summary.json, the sweep has not finished: resume it (sweep --resume) or merge its shards first",
            dir.display()
        );
    }
    if spec.axes.iter().any(|a| a.path == "model.kinematics") {
        bail_input!(
            "{}: the sweep varies model.kinematics already: its results.csv holds both modes",
            dir.display()
        );
    }
    if spec
        .base
        .get("model")
        .and_then(|m| m.get("kinematics"))
        .and_then(|k| k.as_str())
        == Some("nonlinear")
    {
        bail_input!(
            "{}: the sweep is nonlinear already: nothing to refine",
            dir.display()
        );
    }
    let mut nl = spec.clone();
    crate::model::values::set_path(
        &mut nl.base,
        "model.kinematics",
        toml::Value::String("nonlinear".into()),
    );
    Ok((spec, nl))
}

/// Every refine results file under `root`: the unsharded one, then the shards'.
fn result_files(root: &Path) -> Vec<PathBuf> {
    let mut v = vec![root.join("results.csv")];
    if let Ok(entries) = std::fs::read_dir(root) {
        let mut shards: Vec<PathBuf> = entries
            .flatten()
            .map(|e| e.path())
            .filter(|p| {
                p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with("shard-"))
            })
            .map(|p| p.join("results.csv"))
            .collect();
        shards.sort();
        v.extend(shards);
    }
    v.retain(|p| p.is_file());
    v
}

/// The rows (fields) of the refine files, by design id; a partial last line
/// of a killed run is not a row.
fn gathered(files: &[PathBuf], columns: &[String]) -> Result<BTreeMap<usize, Vec<String>>> {
    let id = outputs::col(columns, "design_id")?;
    let mut rows = BTreeMap::new();
    for f in files {
        let text =
            std::fs::read_to_string(f).with_context(|| format!("cannot read {}", f.display()))?;
        let complete = text.rfind('\n').map_or("", |e| &text[..=e]);
        let mut rd = csv::Reader::from_reader(complete.as_bytes());
        let head: Vec<String> = rd.headers()?.iter().map(String::from).collect();
        if head != columns {
            bail_input!(
                "{}: its columns differ from this sweep's; refine with --force",
                f.display()
            );
        }
        for rec in rd.records() {
            let rec = rec.with_context(|| format!("cannot read {}", f.display()))?;
            if let Some(n) = rec.get(id).and_then(|v| v.parse::<usize>().ok()) {
                rows.insert(n, rec.iter().map(String::from).collect());
            }
        }
    }
    Ok(rows)
}

/// Refine the sweep in `opts.dir` (see the module notes).
pub fn refine(opts: &RefineOptions) -> Result<RefineSummary> {
    let start = Instant::now();
    let dir = &opts.dir;
    let (spec, nl) = nonlinear_spec(dir)?;
    let cands = candidates(&dir.join("results.csv"), &spec, opts.margin)?;
    let root = dir.join(REFINE_DIR);
    let settings = format!(
        "margin = {}\ntire_hash = \"{}\"\ncandidates = {}\n",
        opts.margin,
        tire_hash(&spec),
        cands.len()
    );
    let settings_path = root.join(SETTINGS);
    if root.exists() && !opts.force {
        let old = std::fs::read_to_string(&settings_path).unwrap_or_default();
        // a refinement started by an earlier version holds the legacy hash
        let legacy = settings.replace(&tire_hash(&spec), &legacy_tire_hash(&spec));
        if old != settings && old != legacy {
            let what = if old.lines().next() == settings.lines().next() {
                "the sweep's results changed since; pass --force"
            } else {
                "pass the same --margin, or --force"
            };
            bail_input!(
                "{} was started with other settings ({}): {what} to start the refinement again",
                root.display(),
                settings_changes(&old, &settings),
            );
        }
    }
    if opts.force && root.exists() {
        std::fs::remove_dir_all(&root)
            .with_context(|| format!("--force: cannot remove {}", root.display()))?;
        for f in ["pareto-nonlinear.csv", "pareto-nonlinear.svg"] {
            let _ = std::fs::remove_file(dir.join(f));
        }
    }
    let out = shard_dir(&root, opts.shard);
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    output::write_atomic(&settings_path, &settings)?;
    let columns = table::columns(&nl);
    let own = out.join("results.csv");
    if own.is_file() {
        // cut a partial last line of a killed run before appending
        table::repair_and_ids(&own, &columns, nl.total())?;
    }
    let done = gathered(&result_files(&root), &columns)?;
    let todo: Vec<usize> = cands
        .iter()
        .map(|c| c.id)
        .filter(|&id| opts.shard.contains(id) && !done.contains_key(&id))
        .collect();
    let in_shard = cands.iter().filter(|c| opts.shard.contains(c.id)).count();
    let mut file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&own)
        .with_context(|| format!("cannot open {}", own.display()))?;
    if file.metadata()?.len() == 0 {
        writeln!(file, "{}", table::header_line(&columns))?;
    }
    let (threads, pool) = super::run::pool(opts.threads)?;
    let bar = super::run::progress_bar(opts.progress, todo.len());
    let tick = || bar.inc(1);
    let space = Space::new(&nl);
    let cache = Cache::default();
    let asm = opts.assembler.as_ref();
    let pipeline = Pipeline {
        spec: &nl,
        space: &space,
        cache: &cache,
        assembler: asm,
        pool: &pool,
        tick: &tick,
        overlap: Pipeline::overlap_for(asm),
    };
    // a nonlinear design takes about as long as a batch of linear ones
    let batch = threads.max(1) * 2;
    let mut kept = in_shard - todo.len();
    pipeline.run(todo.chunks(batch), |solved: SolvedBatch| {
        for r in pipeline.rows(&solved, columns.len()) {
            writeln!(file, "{r}")?;
        }
        file.flush()?;
        kept += solved.len();
        if crate::model::error::stop_requested() && kept < in_shard {
            bar.finish_and_clear();
            return Err(crate::model::error::Error::Interrupted(format!(
                "{kept} of the {in_shard} candidates are re-solved in {}; run the same command to finish",
                root.display()
            )));
        }
        Ok(())
    })?;
    bar.finish_and_clear();
    drop(file);
    let seconds = start.elapsed().as_secs_f64();
    let rows = gathered(&result_files(&root), &columns)?;
    let mut s = RefineSummary {
        margin: opts.margin,
        kinematics: "nonlinear",
        linear_front: cands.iter().filter(|c| c.linear_rank.is_some()).count(),
        candidates: cands.len(),
        candidates_in_shard: in_shard,
        candidates_done: cands.iter().filter(|c| rows.contains_key(&c.id)).count(),
        evaluated_this_run: todo.len(),
        seconds,
        designs_per_second: todo.len() as f64 / seconds.max(1e-9),
        nonlinear_ok: 0,
        nonlinear_failed: 0,
        nonlinear_infeasible: 0,
        nonlinear_front: 0,
        kept_on_front: 0,
        new_on_front: 0,
        front_rank_1_design_id: None,
        complete: false,
    };
    if s.candidates_done == s.candidates {
        s.complete = true;
        write_front(dir, &nl, &columns, &cands, &rows, &mut s)?;
    }
    output::write_atomic(
        &root.join("summary.json"),
        serde_json::to_string_pretty(&s)? + "\n",
    )?;
    Ok(s)
}

/// `pareto-nonlinear.csv` and `.svg` from the candidates' rows of both modes.
fn write_front(
    dir: &Path,
    nl: &SweepSpec,
    columns: &[String],
    cands: &[Candidate],
    rows: &BTreeMap<usize, Vec<String>>,
    s: &mut RefineSummary,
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
        let moves: Vec<plot::Move> = (0..cands.len())
            .filter(|&i| state[i].1 == "ok")
            .map(|i| plot::Move {
                from: (cands[i].linear[0], cands[i].linear[1]),
                to: (state[i].0[0], state[i].0[1]),
                front: rank.contains_key(&i),
            })
            .collect();
        let labels = [plot::label(&objectives[0].0), plot::label(&objectives[1].0)];
        let title = format!(
            "{}: {} designs re-solved nonlinear, {} on the nonlinear front ({} of them on the linear one)",
            nl.tire_name, s.candidates, s.nonlinear_front, s.kept_on_front
        );
        files.write::<crate::model::error::Error>(&dir.join("pareto-nonlinear.svg"), |tmp| {
            plot::moves(tmp, plot::ImageFormat::Svg, &title, &labels, &moves)
        })?;
    }
    files.commit()?;
    Ok(())
}

/// What differs between two refine settings texts (`key = value` lines):
/// `margin 0.05 -> 0.1, candidates 32 -> 9`.
fn settings_changes(old: &str, new: &str) -> String {
    let pairs = |t: &str| -> Vec<(String, String)> {
        t.lines()
            .filter_map(|l| l.split_once(" = "))
            .map(|(k, v)| (k.trim().to_string(), v.trim().trim_matches('"').to_string()))
            .collect()
    };
    let (old, new) = (pairs(old), pairs(new));
    let changes: Vec<String> = new
        .iter()
        .filter_map(|(k, v)| {
            let was = old
                .iter()
                .find(|(ko, _)| ko == k)
                .map_or("none", |(_, vo)| vo);
            (was != v).then(|| format!("{k} {was} -> {v}"))
        })
        .collect();
    if changes.is_empty() {
        "none".into()
    } else {
        changes.join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_refusal_names_the_settings_that_differ() {
        let old = "margin = 0.05\ntire_hash = \"ab\"\ncandidates = 32\n";
        let new = "margin = 0.05\ntire_hash = \"ab\"\ncandidates = 9\n";
        assert_eq!(settings_changes(old, new), "candidates 32 -> 9");
        let new = "margin = 0.1\ntire_hash = \"cd\"\ncandidates = 32\n";
        assert_eq!(
            settings_changes(old, new),
            "margin 0.05 -> 0.1, tire_hash ab -> cd"
        );
        assert_eq!(settings_changes("", new).split(", ").count(), 3);
    }
}
