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
//! Then rounds (`candidates`): the shifts measured on the candidates bring in
//! every other design they could carry onto the nonlinear front or across a
//! constraint, until none joins; `summary.json` says under which assumption
//! the refined front is the full nonlinear sweep's front.
//!
//! Resumable and shardable like a sweep: rows go to `DIR/refine/results.csv`
//! (`DIR/refine/shard-I-of-N/results.csv` with `--shard`), appended per
//! batch; a later run skips the candidates found in any of those files, so
//! `refine DIR` after the shards have run gathers them (and solves what is
//! missing) and writes `DIR/pareto-nonlinear.csv` and
//! `DIR/pareto-nonlinear.svg`.

mod candidates;
mod front;

pub use front::FrontCounts;

use super::evaluate::Cache;
use super::folder::{
    Shard, legacy_tire_hash, shard_dir, stored_tire_hash, tire_hash, tire_hash_matches,
};
use super::outputs;
use super::space::Space;
use super::spec::SweepSpec;
use super::stages::{Pipeline, SolvedBatch};
use super::table;
use crate::backend::assembly::Assembler;
use crate::model::error::{Context, Result};
use crate::{bail_input, report::output};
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
    #[serde(flatten)]
    pub front: FrontCounts,
    pub complete: bool,
    /// Rounds of candidates (1: the margin's alone), and the designs the
    /// later rounds added.
    pub rounds: usize,
    pub added_by_shifts: usize,
    /// Per objective and constrained column: the envelope [low, high] of
    /// nonlinear / linear over the refined designs, widened as the rounds
    /// used it (null where none was measured).
    pub shift_envelope: serde_json::Map<String, serde_json::Value>,
    /// When the refined front equals a full nonlinear sweep's.
    pub guarantee: String,
}

/// The sweep of `dir` with the nonlinear kinematics.
fn nonlinear_spec(dir: &Path) -> Result<(SweepSpec, SweepSpec)> {
    let spec = super::spec::load_folder_spec(dir)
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
    let (mut cands, linear) = candidates::candidates(&dir.join("results.csv"), &spec, opts.margin)?;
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
    let mut rows = gathered(&result_files(&root), &columns)?;
    let todo: Vec<usize> = cands
        .iter()
        .map(|c| c.id)
        .filter(|&id| opts.shard.contains(id) && !rows.contains_key(&id))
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
    let bar = super::run::Progress::new(opts.progress, todo.len());
    let tick = || bar.inc();
    let space = Space::new(&nl);
    let cache = Cache::default();
    let asm = opts.assembler.as_ref();
    let pipeline = Pipeline::new(&nl, &space, &cache, asm, &pool, &tick);
    // a nonlinear design takes about as long as a batch of linear ones
    let batch = threads.max(1) * 2;
    let mut solve = |ids: &[usize]| -> Result<()> {
        let mut kept = 0;
        pipeline.run(ids.chunks(batch), |solved: SolvedBatch| {
            for r in pipeline.rows(&solved, columns.len()) {
                writeln!(file, "{r}")?;
            }
            file.flush()?;
            kept += solved.len();
            if crate::model::error::stop_requested() && kept < ids.len() {
                bar.finish();
                return Err(crate::model::error::Error::Interrupted(format!(
                    "{} of the {in_shard} candidates are re-solved in {}; run the same command to finish",
                    in_shard - todo.len() + kept,
                    root.display()
                )));
            }
            Ok(())
        })
    };
    solve(&todo)?;
    rows = gathered(&result_files(&root), &columns)?;
    // the later rounds, once every candidate of the first has its row
    let later = if cands.iter().all(|c| rows.contains_key(&c.id)) {
        let files = || gathered(&result_files(&root), &columns);
        let grow = |n: u64| bar.inc_length(n);
        later_rounds(
            &linear, &mut cands, &mut rows, &columns, &nl, &files, &grow, &mut solve,
        )?
    } else {
        Rounds::default()
    };
    let evaluated = todo.len() + later.evaluated;
    bar.finish();
    drop(file);
    let seconds = start.elapsed().as_secs_f64();
    let mut s = RefineSummary {
        margin: opts.margin,
        kinematics: "nonlinear",
        linear_front: cands.iter().filter(|c| c.linear_rank.is_some()).count(),
        candidates: cands.len(),
        candidates_in_shard: in_shard,
        candidates_done: cands.iter().filter(|c| rows.contains_key(&c.id)).count(),
        evaluated_this_run: evaluated,
        seconds,
        designs_per_second: evaluated as f64 / seconds.max(1e-9),
        front: FrontCounts::default(),
        complete: false,
        rounds: later.rounds,
        added_by_shifts: later.added,
        shift_envelope: Default::default(),
        guarantee: "none yet: the refinement has not finished".into(),
    };
    finish(&mut s, &later, dir, &nl, &columns, &cands, &rows)?;
    output::write_atomic(
        &root.join("summary.json"),
        serde_json::to_string_pretty(&s)? + "\n",
    )?;
    Ok(s)
}

/// The summary's envelope and guarantee, and, once every candidate has its
/// row, the nonlinear front (pareto-nonlinear.csv, .svg) and its counts.
fn finish(
    s: &mut RefineSummary,
    later: &Rounds,
    dir: &Path,
    nl: &SweepSpec,
    columns: &[String],
    cands: &[candidates::Candidate],
    rows: &BTreeMap<usize, Vec<String>>,
) -> Result<()> {
    if let Some(sh) = &later.shifts {
        s.shift_envelope = sh
            .columns
            .iter()
            .zip(&sh.envelope)
            .map(|(n, e)| (n.clone(), serde_json::json!(e)))
            .collect();
        s.guarantee = guarantee(sh, cands.len());
    }
    if s.candidates_done == s.candidates {
        s.complete = true;
        front::write_front(dir, nl, columns, cands, rows, &mut s.front)?;
    }
    Ok(())
}

/// What the later rounds did.
struct Rounds {
    /// Rounds in all (1: the margin's candidates alone).
    rounds: usize,
    added: usize,
    evaluated: usize,
    /// The envelope the last round used (None: the rounds did not run).
    shifts: Option<candidates::Shifts>,
}

impl Default for Rounds {
    fn default() -> Self {
        Rounds {
            rounds: 1,
            added: 0,
            evaluated: 0,
            shifts: None,
        }
    }
}

/// Grow `cands` round after round (`candidates::next_round`), solving each
/// round's designs with `solve` and reading the rows back with `read`, until
/// none joins.
#[allow(clippy::too_many_arguments)]
fn later_rounds(
    linear: &[candidates::Linear],
    cands: &mut Vec<candidates::Candidate>,
    rows: &mut BTreeMap<usize, Vec<String>>,
    columns: &[String],
    nl: &SweepSpec,
    read: &dyn Fn() -> Result<BTreeMap<usize, Vec<String>>>,
    grow: &dyn Fn(u64),
    solve: &mut dyn FnMut(&[usize]) -> Result<()>,
) -> Result<Rounds> {
    let mut r = Rounds::default();
    loop {
        let (more, shifts) = candidates::next_round(linear, cands, rows, columns, nl)?;
        r.shifts = Some(shifts);
        if more.is_empty() {
            return Ok(r);
        }
        let ids: Vec<usize> = more
            .iter()
            .map(|c| c.id)
            .filter(|id| !rows.contains_key(id))
            .collect();
        grow(ids.len() as u64);
        solve(&ids)?;
        r.evaluated += ids.len();
        r.rounds += 1;
        r.added += more.len();
        cands.extend(more);
        cands.sort_by_key(|c| c.id);
        *rows = read()?;
    }
}

/// What the rounds guarantee, in words (`summary.json` `guarantee`).
fn guarantee(sh: &candidates::Shifts, refined: usize) -> String {
    if sh.envelope.iter().any(Option::is_none) {
        return format!(
            "none: no refined design measured the shift of {}; run the sweep with model.kinematics = \"nonlinear\" for the true front",
            sh.columns
                .iter()
                .zip(&sh.envelope)
                .filter(|(_, e)| e.is_none())
                .map(|(n, _)| n.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    format!(
        "the front of a full nonlinear sweep, for every design whose nonlinear / linear ratio of each objective and constrained column lies within shift_envelope (the ratios of the {refined} refined designs, widened by {} of their spread on each side); a design that shifts beyond it may be missed: run the sweep with model.kinematics = \"nonlinear\" to be sure",
        candidates::WIDEN
    )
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
