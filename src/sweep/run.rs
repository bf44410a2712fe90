//! Running a sweep: batched evaluation in stages ([`super::stages`]: rayon
//! over designs, faer sequential inside each, the assembly by the chosen
//! backend), rows appended and flushed per batch, resume, shards, and the
//! final Pareto table, plot and summary.

use super::space::Space;
use super::spec::{LoadCase, Sense, SweepSpec};
use super::stages::Pipeline;
use super::table::{self, Tally};
use crate::assembly::Assembler;
use crate::basis::BasisTables;
use crate::design::Design;
use crate::error::{Context, Result};
use crate::geometry::Midline;
use crate::loading::LoadFigures;
use crate::output;
use crate::tire::Tire;
use crate::units::System;
use crate::{bail_input, input_err};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::Serialize;
use std::collections::HashMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// Names of the per-design outputs, in column order.
pub fn output_names(with_obstacle: bool) -> Vec<String> {
    let mut names = keys(&LoadFigures::default());
    names.extend(keys(&crate::inflation::InflationFigures::default()));
    if with_obstacle {
        names.extend(crate::obstacle::SWEEP_OUTPUTS.iter().map(|s| s.to_string()));
    }
    names
}

fn keys<T: Serialize>(t: &T) -> Vec<String> {
    match serde_json::to_value(t).expect("plain struct") {
        serde_json::Value::Object(m) => m.keys().cloned().collect(),
        _ => unreachable!("figures serialize to objects"),
    }
}

fn values<T: Serialize>(t: &T) -> Vec<f64> {
    match serde_json::to_value(t).expect("plain struct") {
        serde_json::Value::Object(m) => {
            m.values().map(|v| v.as_f64().unwrap_or(f64::NAN)).collect()
        }
        _ => unreachable!("figures serialize to objects"),
    }
}

/// One slice of the design ids: `id % count == index`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// `I/N` as given to --shard.
    pub fn parse(s: &str) -> Result<Shard> {
        let (i, n) = s
            .split_once('/')
            .with_context(|| format!("--shard: expected I/N (e.g. 0/4), got {s:?}"))?;
        let (index, count): (usize, usize) = (
            i.trim()
                .parse()
                .with_context(|| format!("--shard: bad index in {s:?}"))?,
            n.trim()
                .parse()
                .with_context(|| format!("--shard: bad count in {s:?}"))?,
        );
        if count == 0 || index >= count {
            bail_input!("--shard: need 0 <= I < N, got {s:?}");
        }
        // N is a shard count: the same range as --shard-count
        crate::limits::check("--shard-count", "--shard N", count as f64, n.trim())
            .map_err(|e| input_err!("{e}"))?;
        Ok(Shard { index, count })
    }

    /// The shard from the batch system: Slurm job arrays
    /// (`SLURM_ARRAY_TASK_ID`, `SLURM_ARRAY_TASK_COUNT`, `SLURM_ARRAY_TASK_MIN`)
    /// or Kubernetes Indexed Jobs (`JOB_COMPLETION_INDEX` with `shard_count`).
    pub fn from_env(
        env: &dyn Fn(&str) -> Option<String>,
        shard_count: Option<usize>,
    ) -> Result<Shard> {
        let num = |k: &str| -> Result<Option<usize>> {
            env(k)
                .map(|v| {
                    v.trim()
                        .parse()
                        .with_context(|| format!("{k}={v:?} is not a number"))
                })
                .transpose()
        };
        if let Some(id) = num("SLURM_ARRAY_TASK_ID")? {
            let count = num("SLURM_ARRAY_TASK_COUNT")?
                .context("SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not")?;
            let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let index = id
                .checked_sub(min)
                .context("SLURM_ARRAY_TASK_ID is below SLURM_ARRAY_TASK_MIN")?;
            return Shard::parse(&format!("{index}/{count}"));
        }
        if let Some(index) = num("JOB_COMPLETION_INDEX")? {
            let count = shard_count.context(
                "JOB_COMPLETION_INDEX is set: give --shard-count (the Job's completions)",
            )?;
            return Shard::parse(&format!("{index}/{count}"));
        }
        if let Some(n) = shard_count {
            bail_input!(
                "--shard-count {n} needs JOB_COMPLETION_INDEX (a Kubernetes Indexed Job) or --shard"
            );
        }
        Ok(Shard::ALL)
    }

    pub fn contains(&self, id: usize) -> bool {
        id % self.count == self.index
    }
}

/// How to run.
pub struct RunOptions {
    pub out: PathBuf,
    pub threads: Option<usize>,
    pub shard: Shard,
    pub resume: bool,
    /// Replace the results in `out` (of this or another sweep).
    pub force: bool,
    /// Show a progress bar (only drawn on a terminal).
    pub progress: bool,
    /// The assembly backend ([`super::stages::assembler_for`]).
    pub assembler: Box<dyn Assembler>,
    /// Designs per batch (default [`batch_size`]).
    pub batch_size: Option<usize>,
}

/// `summary.json`.
#[derive(Serialize)]
pub struct Summary {
    pub sweep: String,
    pub tire: String,
    pub designs_total: usize,
    pub shard: String,
    pub designs_in_shard: usize,
    pub designs_evaluated_this_run: usize,
    pub designs_resumed: usize,
    pub designs_ok: usize,
    pub designs_failed: usize,
    pub designs_feasible: usize,
    /// Feasible designs left out of the front: an objective is not a number.
    pub designs_objective_not_a_number: usize,
    pub pareto_designs: usize,
    pub seconds: f64,
    pub designs_per_second: f64,
    /// The assembly backend used (`cpu` or `gpu`).
    pub backend: &'static str,
    /// The device it ran on (the GPU adapter's name, or `cpu`).
    pub adapter: String,
    /// Batches whose assembly failed on the backend and was redone on the CPU.
    pub batches_retried_on_cpu: usize,
    /// Why, for the first few of them.
    pub retry_reasons: Vec<String>,
    /// Designs per batch.
    pub batch_size: usize,
    pub threads: usize,
    pub meridional_terms: usize,
    pub harmonics: usize,
    pub quadrature_points: usize,
    pub tread_cells: [usize; 2],
    /// `[model] kinematics` of the base tire, or `"by axis"` when the sweep
    /// varies it (then results.csv has its column).
    pub kinematics: &'static str,
    pub objectives: Vec<String>,
    /// [`tire_hash`] of the tire the rows were computed with.
    pub tire_hash: String,
    /// Failed designs grouped by [`table::reason`] (the error text with its
    /// numbers as `#`), most frequent first.
    pub failures: Vec<table::Failure>,
    /// Each constraint: the ok designs outside it.
    pub constraint_removed: serde_json::Map<String, serde_json::Value>,
    /// Ok designs outside any constraint.
    pub constraint_removed_any: usize,
    /// Each objective: the best feasible design (`design_id`, `value`).
    pub best: serde_json::Map<String, serde_json::Value>,
    /// The design of `front_rank` 1 (the smallest id among ties).
    pub front_rank_1_design_id: Option<usize>,
    /// The same, for printing.
    #[serde(skip)]
    pub findings: table::Findings,
    /// The unit system of results.csv and pareto.csv (`si` or `us`).
    pub units: &'static str,
}

/// Evaluate one design from tire table to outputs, all its stages in one go
/// (the per-design reference of the staged batch path, [`super::stages`]).
pub fn evaluate(
    spec: &SweepSpec,
    tire: toml::Table,
    cache: &Cache,
) -> std::result::Result<Vec<f64>, String> {
    let t = Tire::from_table(tire).map_err(|e| e.to_string())?;
    let b = cache.basis(t.model.meridional_terms, t.model.quadrature_points);
    let d = Design::with_midline(&t, &b, cache.midline(&t)?).map_err(|e| e.to_string())?;
    let s = crate::nonlinear::ShellModel::new(&d, &b).map_err(|e| e.to_string())?;
    design_outputs(spec, &t, &s)
}

/// A loaded design's output values: the sweep's load case, the report and
/// the obstacle traversal.
pub fn design_outputs(
    spec: &SweepSpec,
    t: &Tire,
    s: &crate::nonlinear::ShellModel,
) -> std::result::Result<Vec<f64>, String> {
    let r = match spec.load {
        LoadCase::Deflection(h) => s.figures_at_deflection(h),
        LoadCase::Load(f) => s.figures_at_load(f),
    }
    .map_err(|e| e.to_string())?;
    let mut out = values(&r.figures);
    out.extend(values(&r.inflation));
    if let Some(ob) = &spec.obstacle {
        let traversal =
            crate::obstacle::sweep_outputs(ob, t, s).map_err(|e| format!("obstacle: {e:#}"))?;
        out.extend(traversal);
    }
    Ok(out)
}

/// At most this many midlines are cached (a grid over profiles and crown
/// angles rarely has more distinct ones).
const MIDLINES_KEPT: usize = 1024;

/// What designs of a sweep share: basis tables for each (N, Q), and the
/// midline for each profile and cord path (a netting shape is shot for once).
#[derive(Default)]
pub struct Cache {
    tables: Mutex<HashMap<(usize, usize), Arc<BasisTables>>>,
    midlines: Mutex<HashMap<String, Midline>>,
}

impl Cache {
    pub fn basis(&self, n: usize, q: usize) -> Arc<BasisTables> {
        let mut m = self.tables.lock().unwrap_or_else(|e| e.into_inner());
        m.entry((n, q))
            .or_insert_with(|| Arc::new(BasisTables::new(n, q)))
            .clone()
    }

    pub fn midline(&self, t: &Tire) -> std::result::Result<Midline, String> {
        let key = crate::design::midline_key(t);
        if let Some(m) = self
            .midlines
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .get(&key)
        {
            return Ok(m.clone());
        }
        let m = Midline::of_tire(t).map_err(|e| e.to_string())?;
        let mut map = self.midlines.lock().unwrap_or_else(|e| e.into_inner());
        // a continuous crown-angle axis gives every design its own midline:
        // bounded, so that a long sweep's memory stays flat
        if map.len() >= MIDLINES_KEPT {
            map.clear();
        }
        map.insert(key, m.clone());
        Ok(m)
    }
}

/// Reasons kept in summary.json (the count covers every retried batch).
const MAX_RETRY_REASONS: usize = 10;

/// Designs per batch: 32 per thread for the CPU backend, at least 1024 for a
/// device (its fixed cost per call is amortised over the batch).
pub fn batch_size(asm: &dyn Assembler, threads: usize) -> usize {
    if asm.backend() == "cpu" {
        32 * threads
    } else {
        (32 * threads).max(1024)
    }
}

/// The output directory of a shard: `DIR/shard-I-of-N` when sharded.
pub fn shard_dir(out: &Path, shard: Shard) -> PathBuf {
    if shard.count > 1 {
        out.join(format!("shard-{}-of-{}", shard.index, shard.count))
    } else {
        out.to_path_buf()
    }
}

/// The file in an output directory that holds [`tire_hash`] of the tire
/// its rows were computed with.
pub const TIRE_HASH_FILE: &str = "tire.hash";

/// A stable hash (FNV-1a, 64 bits, hex) of the resolved tire: every value
/// after units and defaults, as the validated `Tire` prints them. An edit of
/// the tire file a sweep names changes it even when the sweep file does not.
pub fn tire_hash(spec: &SweepSpec) -> String {
    let t = Tire::from_table(spec.base.clone()).expect("validated with the sweep");
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in format!("{t:?}").bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The tire hash stored in an output directory, if any.
pub fn stored_tire_hash(dir: &Path) -> Option<String> {
    std::fs::read_to_string(dir.join(TIRE_HASH_FILE))
        .ok()
        .map(|s| s.trim().to_string())
}

/// The file in an output directory that names the unit system of its
/// tables (`si` or `us`), fixed when the sweep starts.
pub const UNITS_FILE: &str = "units";

/// The unit system of an output directory's tables: its [`UNITS_FILE`], or
/// `si` for a directory without one (written before `--units` existed).
pub fn stored_units(dir: &Path) -> Result<System> {
    match std::fs::read_to_string(dir.join(UNITS_FILE)) {
        Err(_) => Ok(System::Si),
        Ok(t) => System::parse(&t).ok_or_else(|| {
            crate::input_err!(
                "{}: expected si or us, found {:?}",
                dir.join(UNITS_FILE).display(),
                t.trim()
            )
        }),
    }
}

/// Refuse to add tables in `want` units to a directory that holds `held`.
pub fn check_units(dir: &Path, held: System, want: System, what: &str) -> Result<()> {
    if held != want {
        bail_input!(
            "--units: {} holds a sweep in {} units (its columns are named for them), not {}: {what} with --units {}",
            dir.display(),
            held.name(),
            want.name(),
            held.name()
        );
    }
    Ok(())
}

/// Does `path` hold at least one row beyond the header? (Reads the header
/// and the start of the next line only: results tables get large.)
fn has_rows(path: &Path) -> bool {
    use std::io::{BufRead, Read};
    let Ok(f) = std::fs::File::open(path) else {
        return false;
    };
    let mut r = std::io::BufReader::new(f);
    let mut header = vec![];
    if r.read_until(b'\n', &mut header).is_err() || header.last() != Some(&b'\n') {
        return false;
    }
    let mut next = vec![];
    r.take(4096).read_to_end(&mut next).is_ok() && next.iter().any(|c| !c.is_ascii_whitespace())
}

/// The files of an output directory that `--force` removes before the new
/// run writes its rows (results.csv itself is started afresh).
const REPLACED_BY_FORCE: &[&str] = &[
    "pareto.csv",
    "pareto.svg",
    "pareto.png",
    "summary.json",
    "sensitivity.csv",
    "sensitivity.svg",
];

/// What an output directory whose results.csv has rows holds, as far as a
/// new run into it is concerned (read only).
pub enum Held {
    /// This sweep (the same sweep file and tire): `done` of the shard's
    /// `in_shard` designs, and whether its summary was written.
    Same {
        dir: PathBuf,
        done: usize,
        in_shard: usize,
        summary: bool,
    },
    /// Another sweep, or a table that cannot be checked: why.
    Other { results: PathBuf, why: String },
}

/// What `dir` holds for a run of `spec` (shard `shard`).
pub fn held(spec: &SweepSpec, shard: Shard, dir: &Path) -> Held {
    let results = dir.join("results.csv");
    let other = |why: &str| Held::Other {
        results: results.clone(),
        why: why.to_string(),
    };
    match std::fs::read_to_string(dir.join("sweep.toml")) {
        Ok(t) if t == spec.text => {}
        Ok(_) => return other("was made by a different sweep file (its sweep.toml differs)"),
        Err(_) => return other("has no sweep.toml beside it"),
    }
    match stored_tire_hash(dir) {
        Some(h) if h == tire_hash(spec) => {}
        Some(_) => return other("was computed with another tire (its tire.hash differs)"),
        None => return other("has no tire.hash beside it, so its tire cannot be checked"),
    }
    let total = spec.total();
    let Ok(ids) = table::done_ids(&results, &table::columns(spec), total) else {
        return other("has other columns than this sweep's, or a design_id outside it");
    };
    let in_shard = (0..total).filter(|&id| shard.contains(id)).count();
    let done = (0..total)
        .filter(|&id| shard.contains(id) && ids.contains(id))
        .count();
    Held::Same {
        dir: dir.to_path_buf(),
        done,
        in_shard,
        summary: dir.join("summary.json").is_file(),
    }
}

impl Held {
    /// Every design of this sweep is there and its summary written: the
    /// message that says so (a re-run has nothing to do).
    pub fn nothing_to_do(&self) -> Option<String> {
        match self {
            Held::Same {
                dir,
                done,
                in_shard,
                summary: true,
            } if done == in_shard => Some(format!(
                "nothing to do: {done} designs already in {}; use --resume to recompute its front and summary, or --force to start again",
                dir.display()
            )),
            _ => None,
        }
    }

    /// The error for a run without --resume or --force.
    pub fn refusal(&self) -> crate::error::Error {
        if let Some(m) = self.nothing_to_do() {
            return input_err!("{m}");
        }
        match self {
            Held::Same {
                dir,
                done,
                in_shard,
                ..
            } if done == in_shard => input_err!(
                "{} holds all {done} designs of this sweep but no summary.json (the run stopped before its front was written): pass --resume to write pareto.csv and summary.json, or --force to start again",
                dir.display()
            ),
            Held::Same {
                dir,
                done,
                in_shard,
                ..
            } => input_err!(
                "{} holds {done} of the {in_shard} designs of this sweep: pass --resume to finish it, or --force to start again",
                dir.display()
            ),
            Held::Other { results, why } => input_err!(
                "{} exists and {why}: choose another --out, or pass --force to replace its results",
                results.display()
            ),
        }
    }
}

/// The worker pool of `--threads` (all cores when not given), and its size.
pub fn pool(threads: Option<usize>) -> Result<(usize, rayon::ThreadPool)> {
    let threads = threads.unwrap_or_else(rayon::current_num_threads).max(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    Ok((threads, pool))
}

/// The progress bar of `len` designs on standard error (hidden unless `show`).
pub fn progress_bar(show: bool, len: usize) -> ProgressBar {
    if !show {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::with_draw_target(Some(len as u64), ProgressDrawTarget::stderr());
    b.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} designs  {per_sec}  eta {eta}")
            .expect("template"),
    );
    b
}

/// Run (or resume) a sweep. Everything is checked before a file is
/// touched: a refused run leaves the output directory as it was.
pub fn run(spec: &SweepSpec, opts: &RunOptions) -> Result<Summary> {
    let start = Instant::now();
    let dir = shard_dir(&opts.out, opts.shard);
    let results_path = dir.join("results.csv");
    let spec_copy = dir.join("sweep.toml");
    let columns = table::columns(spec);
    let hash = tire_hash(spec);
    // a results table with rows is replaced only with --force; a header
    // alone holds nothing
    let rows = has_rows(&results_path);
    let resuming = opts.resume && rows;
    if rows && !opts.resume && !opts.force {
        return Err(held(spec, opts.shard, &dir).refusal());
    }
    if resuming {
        let old = std::fs::read_to_string(&spec_copy).unwrap_or_default();
        if old != spec.text {
            bail_input!(
                "--resume: {} holds a different sweep file (or none); resume with that file or choose another --out",
                spec_copy.display()
            );
        }
        match stored_tire_hash(&dir) {
            Some(h) if h == hash => {}
            Some(h) => bail_input!(
                "--resume: the tire {:?} differs from the one {} was started with (tire hash {hash}, was {h}): one results table would mix two tires; restore the tire file or choose another --out",
                spec.tire_name,
                dir.display()
            ),
            None => bail_input!(
                "--resume: {} has no {TIRE_HASH_FILE}, so its tire cannot be checked; choose another --out",
                dir.display()
            ),
        }
        check_units(&dir, stored_units(&dir)?, spec.units, "resume it")?;
    }
    let (threads, pool) = pool(opts.threads)?;
    let mut files = output::Outputs::new();
    files.create_dir(&dir)?;
    let total = spec.total();
    let done = if resuming {
        table::repair_and_ids(&results_path, &columns, total)?
    } else {
        table::IdSet::new(total)
    };
    let todo: Vec<usize> = (0..total)
        .filter(|&id| opts.shard.contains(id) && !done.contains(id))
        .collect();
    let in_shard = (0..total).filter(|&id| opts.shard.contains(id)).count();
    let space = Space::new(spec);
    let cache = Cache::default();
    // from here on the directory describes this sweep: with --force the old
    // front, summary and sensitivity study go now, with the old rows, so
    // that no file describes the replaced sweep beside the new rows
    if opts.force {
        for f in REPLACED_BY_FORCE {
            match std::fs::remove_file(dir.join(f)) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    return Err(input_err!(
                        "--force: cannot remove {}: {e}",
                        dir.join(f).display()
                    ));
                }
                _ => {}
            }
        }
    }
    output::write_atomic(&spec_copy, &spec.text)?;
    output::write_atomic(&dir.join(TIRE_HASH_FILE), format!("{hash}\n"))?;
    output::write_atomic(&dir.join(UNITS_FILE), format!("{}\n", spec.units.name()))?;
    let mut file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .truncate(false)
        .open(&results_path)
        .with_context(|| format!("cannot open {}", results_path.display()))?;
    if !resuming {
        file.set_len(0)?;
        writeln!(file, "{}", table::header_line(&columns))?;
    }
    let bar = progress_bar(opts.progress, todo.len());
    // batches of 32 designs per thread on the CPU (enough to keep the cores
    // busy), larger for a device; rows written in id order after each batch;
    // a kill loses at most the batches in flight (two when overlapped)
    let asm = opts.assembler.as_ref();
    let batch = opts
        .batch_size
        .unwrap_or_else(|| batch_size(asm, threads))
        .max(1);
    let tick = || bar.inc(1);
    let pipeline = Pipeline {
        spec,
        space: &space,
        cache: &cache,
        assembler: asm,
        pool: &pool,
        tick: &tick,
        overlap: Pipeline::overlap_for(asm),
    };
    let mut retry_reasons = vec![];
    let mut retried = 0;
    pipeline.run(todo.chunks(batch), |solved| {
        for r in pipeline.rows(&solved, columns.len()) {
            writeln!(file, "{r}")?;
        }
        file.flush()?;
        if !solved.retries.is_empty() {
            retried += 1;
            retry_reasons.extend(solved.retries);
            retry_reasons.truncate(MAX_RETRY_REASONS);
        }
        Ok(())
    })?;
    bar.finish_and_clear();
    drop(file);
    let (_, tally) = table::scan(
        &results_path,
        &spec.table_objectives(),
        &spec.table_constraints(),
    )?;
    let elapsed = start.elapsed().as_secs_f64();
    finish(
        spec,
        &dir,
        &[results_path],
        &columns,
        tally,
        files,
        |counts| Summary {
            shard: format!("{}/{}", opts.shard.index, opts.shard.count),
            designs_in_shard: in_shard,
            designs_evaluated_this_run: todo.len(),
            designs_resumed: done.count(),
            seconds: elapsed,
            designs_per_second: todo.len() as f64 / elapsed.max(1e-9),
            threads,
            backend: asm.backend(),
            adapter: asm.device(),
            batches_retried_on_cpu: retried,
            retry_reasons,
            batch_size: batch,
            ..Summary::of(spec, &spec_copy, counts)
        },
    )
}

impl Summary {
    /// The summary of a results table; the run-specific fields are set by
    /// the caller.
    pub fn of(spec: &SweepSpec, sweep_file: &Path, counts: [usize; 5]) -> Summary {
        let [ok, failed, feasible, nan, front] = counts;
        let tire = Tire::from_table(spec.base.clone()).expect("validated with the sweep");
        let total = spec.total();
        Summary {
            sweep: sweep_file.display().to_string(),
            tire: spec.tire_name.clone(),
            designs_total: total,
            shard: "0/1".into(),
            designs_in_shard: total,
            designs_evaluated_this_run: 0,
            designs_resumed: 0,
            designs_ok: ok,
            designs_failed: failed,
            designs_feasible: feasible,
            designs_objective_not_a_number: nan,
            pareto_designs: front,
            seconds: 0.0,
            designs_per_second: 0.0,
            backend: "cpu",
            adapter: "cpu".into(),
            batches_retried_on_cpu: 0,
            retry_reasons: vec![],
            batch_size: 0,
            threads: 0,
            meridional_terms: tire.model.meridional_terms,
            harmonics: tire.model.harmonics,
            quadrature_points: tire.model.quadrature_points,
            tread_cells: [tire.model.tread_cells_s, tire.model.tread_cells_theta],
            kinematics: if spec.axes.iter().any(|a| a.path == "model.kinematics") {
                "by axis"
            } else {
                tire.model.kinematics.name()
            },
            objectives: spec
                .table_objectives()
                .iter()
                .map(|o| format!("{}={}", o.0, sense_name(o.1)))
                .collect(),
            tire_hash: tire_hash(spec),
            failures: vec![],
            constraint_removed: serde_json::Map::new(),
            constraint_removed_any: 0,
            best: serde_json::Map::new(),
            front_rank_1_design_id: None,
            findings: table::Findings::default(),
            units: spec.units.name(),
        }
    }
}

impl Summary {
    /// The table's findings and the front's best-ranked design.
    pub fn set_findings(&mut self, f: &table::Findings, front: &[table::FrontRow]) {
        use serde_json::{Value, json};
        self.failures = f.failures.clone();
        self.constraint_removed = f
            .constraint_removed
            .iter()
            .map(|(n, c)| (n.clone(), Value::from(*c)))
            .collect();
        self.constraint_removed_any = f.constraint_removed_any;
        self.best = f
            .best
            .iter()
            .map(|b| {
                (
                    b.objective.clone(),
                    json!({"design_id": b.design_id, "value": b.value}),
                )
            })
            .collect();
        // the front is in id order: the first of rank 1 has the smallest id
        self.front_rank_1_design_id = front.iter().find(|r| r.rank == 1).map(|r| r.id);
        self.findings = f.clone();
    }
}

pub fn sense_name(s: Sense) -> &'static str {
    match s {
        Sense::Min => "min",
        Sense::Max => "max",
    }
}

/// Write pareto.csv, pareto.svg and summary.json from the tally of a
/// complete results table (its rows read back from `sources`), with the files
/// already staged in `files`, and commit them all.
pub fn finish(
    spec: &SweepSpec,
    dir: &Path,
    sources: &[PathBuf],
    columns: &[String],
    tally: Tally,
    mut files: output::Outputs,
    summary: impl FnOnce([usize; 5]) -> Summary,
) -> Result<Summary> {
    let (ok, failed, feasible, nan) = (tally.ok, tally.failed, tally.feasible, tally.not_a_number);
    if nan > 0 {
        crate::note!(
            "{}: {nan} of {feasible} feasible designs left out of the Pareto front: an objective is not a number",
            dir.display(),
        );
    }
    let pic = tally.finish();
    let front = &pic.front;
    files.write(&dir.join("pareto.csv"), |tmp| {
        table::write_rows_to(tmp, sources, columns, front)
    })?;
    if spec.objectives.len() >= 2 {
        let objectives = spec.table_objectives();
        table::plot_front(&mut files, &dir.join("pareto.svg"), &pic, &objectives)?;
    }
    let mut s = summary([ok, failed, feasible, nan, front.len()]);
    s.set_findings(&pic.findings, front);
    files.bytes(
        &dir.join("summary.json"),
        serde_json::to_string_pretty(&s)? + "\n",
    )?;
    files.commit()?;
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::stages::caught;

    #[test]
    fn the_midline_cache_stays_bounded_and_still_hits() {
        let cache = Cache::default();
        let mut t = Tire::load("cooper-8.00-14").unwrap();
        let base = t.plies.crown_angle;
        // a continuous crown-angle axis: a new midline for every design
        for i in 0..MIDLINES_KEPT + 10 {
            t.plies.crown_angle = base + 1e-6 * i as f64;
            cache.midline(&t).unwrap();
        }
        let len = || cache.midlines.lock().unwrap().len();
        assert_eq!(len(), 10);
        // the same angle again is served from the cache
        cache.midline(&t).unwrap();
        assert_eq!(len(), 10);
    }

    #[test]
    fn a_panic_in_one_design_becomes_its_status() {
        let r = caught(|| {
            let v: Vec<usize> = vec![];
            Ok(vec![v[3] as f64])
        });
        let e = r.unwrap_err();
        assert!(
            e.starts_with("internal error (panic) in this design: index out of bounds"),
            "{e}"
        );
        assert_eq!(caught(|| Ok(vec![1.5])), Ok(vec![1.5]));
        assert_eq!(
            caught::<Vec<f64>>(|| Err("bad".into())),
            Err("bad".to_string())
        );
    }

    #[test]
    fn a_shard_count_beyond_its_range_is_named() {
        assert_eq!(Shard::parse("3/8").unwrap(), Shard { index: 3, count: 8 });
        let e = Shard::parse("0/2000000").unwrap_err().to_string();
        assert_eq!(
            e,
            "--shard N: 2000000 is outside the plausible range [1, 1000000]"
        );
    }
}
