//! Running a sweep: batched evaluation in stages ([`super::stages`]: rayon
//! over designs, faer sequential inside each, the assembly by the chosen
//! backend), rows appended and flushed per batch, resume, shards, and the
//! final Pareto table, plot and summary.

use super::evaluate::Cache;
use super::folder::{self, Shard};
use super::front;
use super::reasons;
use super::space::Space;
use super::spec::{Sense, SweepSpec};
use super::stages::{Pipeline, StageTimes};
use super::table;
use super::tally::{self, Tally};
use crate::backend::Kind;
use crate::backend::assembly::{Assembler, stage};
use crate::model::error::{Context, Result};
use crate::model::tire::Tire;
use crate::report::output;
use crate::{bail_input, input_err};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How to run.
pub struct RunOptions {
    pub out: PathBuf,
    pub threads: Option<usize>,
    pub shard: Shard,
    pub resume: bool,
    /// Replace the results in `out` (of this or another sweep).
    pub force: bool,
    /// Show progress on standard error ([`Progress`]: a bar on a terminal,
    /// a line every 10 s elsewhere).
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
    /// Batches with a backend call that failed (an assembly, redone on the
    /// CPU; a factoring, whose designs were then factored on the CPU), or
    /// with a design whose device factors were unusable.
    pub batches_retried_on_cpu: usize,
    /// Why, for the first few of them.
    pub retry_reasons: Vec<String>,
    /// The stages that ran on the device (`assemble`, `factor`); none on the
    /// CPU backend.
    pub device_stages: Vec<&'static str>,
    /// Designs whose device work was redone on the CPU (their batch's call
    /// failed); each counts once.
    pub designs_finished_on_cpu: usize,
    /// Wall seconds per stage, summed over batches: `host` the time the
    /// stage took as the host saw it (a device stage's includes the
    /// transfers and the wait); `device` from the adapter's timestamps,
    /// null where they were not measured.
    pub stage_seconds: serde_json::Map<String, serde_json::Value>,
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
    /// Failed designs grouped by [`reasons::reason`] (the error text with its
    /// numbers as `#`), most frequent first.
    pub failures: Vec<reasons::Failure>,
    /// Each constraint: the ok designs outside it.
    pub constraint_removed: serde_json::Map<String, serde_json::Value>,
    /// Ok designs outside any constraint.
    pub constraint_removed_any: usize,
    /// Each objective: the best feasible design (`design_id`, `value`).
    pub best: serde_json::Map<String, serde_json::Value>,
    /// The design of `front_rank` 1 (the smallest id among ties).
    pub front_rank_1_design_id: Option<usize>,
    /// The front's hypervolume as `hypervolume_reference` says (null
    /// without objectives, or for a front too large to compute it exactly).
    pub hypervolume: Option<f64>,
    pub hypervolume_reference: &'static str,
    /// The deepest non-domination level of levels.csv (null when not
    /// written: no objectives, no feasible design, or too many designs).
    pub nondomination_levels: Option<usize>,
    /// The same, for printing.
    #[serde(skip)]
    pub findings: reasons::Findings,
    /// The unit system of results.csv and pareto.csv (`si` or `us`).
    pub units: &'static str,
}

/// Every feasible design's non-domination level (docs/model.md §14.1).
pub(crate) const LEVELS_FILE: &str = "levels.csv";

/// summary.json's `hypervolume_reference` (docs/model.md §14.1).
const HV_REFERENCE_TEXT: &str = "each objective minimised and scaled to [0, 1] over the front (0 at its best value there, 1 at its worst), the reference point 1.1 in every objective";

/// Reasons kept in summary.json (the count covers every retried batch).
const MAX_RETRY_REASONS: usize = 10;

/// Designs per batch: 32 per thread for the CPU backend, at least 1024 for a
/// device (its fixed cost per call is amortised over the batch).
pub fn batch_size(kind: Kind, threads: usize) -> usize {
    if kind == Kind::Cpu {
        32 * threads
    } else {
        (32 * threads).max(1024)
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

/// How often progress is logged where standard error is not a terminal,
/// in seconds; `TIRESWEEP_PROGRESS_SECONDS` sets another interval.
const LOG_EVERY: f64 = 10.0;

/// Progress of `len` designs on standard error: a bar on a terminal;
/// elsewhere (a log file, CI, a pipe) a line every [`LOG_EVERY`], so that a
/// long nonlinear sweep or refine is never silent. Nothing unless `show`.
pub(crate) struct Progress {
    bar: ProgressBar,
    log: Option<std::sync::Mutex<Log>>,
}

struct Log {
    start: Instant,
    last: Instant,
    every: std::time::Duration,
    done: u64,
    len: u64,
}

impl Progress {
    pub fn new(show: bool, len: usize) -> Progress {
        use std::io::IsTerminal;
        let terminal = show && std::io::stderr().is_terminal();
        let bar = if terminal {
            let b = ProgressBar::with_draw_target(Some(len as u64), ProgressDrawTarget::stderr());
            b.set_style(
                ProgressStyle::with_template("{bar:40} {pos}/{len} designs  {per_sec}  eta {eta}")
                    .expect("template"),
            );
            b
        } else {
            ProgressBar::hidden()
        };
        let now = Instant::now();
        let log = (show && !terminal).then(|| {
            let every = std::env::var("TIRESWEEP_PROGRESS_SECONDS")
                .ok()
                .and_then(|v| v.parse::<f64>().ok())
                .filter(|v| v.is_finite() && *v >= 0.0)
                .unwrap_or(LOG_EVERY);
            std::sync::Mutex::new(Log {
                start: now,
                last: now,
                every: std::time::Duration::from_secs_f64(every),
                done: 0,
                len: len as u64,
            })
        });
        Progress { bar, log }
    }

    /// One design done.
    pub fn inc(&self) {
        self.bar.inc(1);
        let Some(log) = &self.log else { return };
        let mut l = log.lock().unwrap_or_else(|e| e.into_inner());
        l.done += 1;
        if l.last.elapsed() >= l.every && l.done < l.len {
            l.last = Instant::now();
            let rate = l.done as f64 / l.start.elapsed().as_secs_f64();
            crate::note!(
                "progress: {} of {} designs ({:.0} %), {rate:.1} designs/s, about {:.0} s left",
                l.done,
                l.len,
                100.0 * l.done as f64 / l.len as f64,
                (l.len - l.done) as f64 / rate
            );
        }
    }

    /// `n` more designs to do.
    pub fn inc_length(&self, n: u64) {
        self.bar.inc_length(n);
        if let Some(log) = &self.log {
            log.lock().unwrap_or_else(|e| e.into_inner()).len += n;
        }
    }

    pub fn finish(&self) {
        self.bar.finish();
    }
}

/// `--resume` continues only the same sweep (file, design list, tire and
/// units) in `dir`.
fn check_resume(spec: &SweepSpec, dir: &Path, spec_copy: &Path, hash: &str) -> Result<()> {
    let old = std::fs::read_to_string(spec_copy).unwrap_or_default();
    if old != spec.text || !folder::same_list(spec, dir) {
        bail_input!(
            "--resume: {} holds a different sweep file or design list (or none); resume with those or choose another --out",
            spec_copy.display()
        );
    }
    match folder::stored_tire_hash(dir) {
        Some(h) if folder::tire_hash_matches(spec, &h) => {}
        Some(h) => bail_input!(
            "--resume: the tire {:?} differs from the one {} was started with (tire hash {hash}, was {h}): one results table would mix two tires; restore the tire file or choose another --out",
            spec.tire_name,
            dir.display()
        ),
        None => bail_input!(
            "--resume: {} has no {}, so its tire cannot be checked; choose another --out",
            dir.display(),
            folder::TIRE_HASH_FILE
        ),
    }
    folder::check_units(dir, folder::stored_units(dir)?, spec.units, "resume it")?;
    Ok(())
}

/// Run (or resume) a sweep. Everything is checked before a file is
/// touched: a refused run leaves the output directory as it was.
pub fn run(spec: &SweepSpec, opts: &RunOptions) -> Result<Summary> {
    let start = Instant::now();
    let dir = folder::shard_dir(&opts.out, opts.shard);
    let results_path = dir.join("results.csv");
    let spec_copy = dir.join("sweep.toml");
    let columns = table::columns(spec);
    let hash = folder::tire_hash(spec);
    // a results table with rows is replaced only with --force; a header
    // alone holds nothing
    let rows = folder::has_rows(&results_path);
    let resuming = opts.resume && rows;
    if rows && !opts.resume && !opts.force {
        return Err(folder::held(spec, opts.shard, &dir).refusal());
    }
    if !rows && !opts.force {
        folder::refuse_foreign(spec, &dir, &columns)?;
    }
    if resuming {
        check_resume(spec, &dir, &spec_copy, &hash)?;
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
        for f in folder::REPLACED_BY_FORCE {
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
        for f in folder::FOLDERS_REPLACED_BY_FORCE {
            let path = dir.join(f);
            if path.is_dir() {
                std::fs::remove_dir_all(&path)
                    .map_err(|e| input_err!("--force: cannot remove {}: {e}", path.display()))?;
            }
        }
    }
    output::write_atomic(&spec_copy, &spec.text)?;
    if let Some(list) = &spec.list_text {
        output::write_atomic(&dir.join(super::list::LIST_FILE), list)?;
    }
    if let Some(tire) = &spec.tire_text {
        output::write_atomic(&dir.join(folder::TIRE_FILE), tire)?;
    }
    output::write_atomic(&dir.join(folder::TIRE_HASH_FILE), format!("{hash}\n"))?;
    output::write_atomic(
        &dir.join(folder::UNITS_FILE),
        format!("{}\n", spec.units.name()),
    )?;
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
    let bar = Progress::new(opts.progress, todo.len());
    // batches of 32 designs per thread on the CPU (enough to keep the cores
    // busy), larger for a device; rows written in id order after each batch;
    // a kill loses at most the batches in flight (two when overlapped)
    let asm = opts.assembler.as_ref();
    let batch = opts
        .batch_size
        .unwrap_or_else(|| batch_size(asm.kind(), threads))
        .max(1);
    let tick = || bar.inc();
    let pipeline = Pipeline::new(spec, &space, &cache, asm, &pool, &tick);
    let mut retry_reasons = vec![];
    let mut retried = 0;
    let (mut on_cpu, mut factored, mut times) = (0, 0, StageTimes::default());
    let (mut cells, mut contacts) = (0, 0);
    let mut kept = in_shard - todo.len();
    pipeline.run(todo.chunks(batch), |solved| {
        for r in pipeline.rows(&solved, columns.len()) {
            writeln!(file, "{r}")?;
        }
        file.flush()?;
        kept += solved.len();
        on_cpu += solved.finished_on_cpu();
        factored += solved.factored_on_device;
        cells += solved.cells_on_device;
        contacts += solved.contact_on_device;
        times += solved.times;
        if !solved.retries.is_empty() {
            retried += 1;
            retry_reasons.extend(solved.retries);
            retry_reasons.truncate(MAX_RETRY_REASONS);
        }
        // a stop asked for as the last batch ends has nothing left to stop
        if crate::model::error::stop_requested() && kept < in_shard {
            bar.finish();
            return Err(crate::model::error::Error::Interrupted(format!(
                "{kept} of the {in_shard} designs are in {}; run the same command with --resume to finish",
                results_path.display()
            )));
        }
        Ok(())
    })?;
    bar.finish();
    drop(file);
    let (_, tally) = tally::scan(
        &results_path,
        &spec.table_objectives(),
        &spec.table_constraints(),
    )?;
    let elapsed = start.elapsed().as_secs_f64();
    let ran = |st: &str| match st {
        stage::FACTOR => factored > 0,
        stage::COMPLIANCE => cells > 0,
        stage::CONTACT => contacts > 0,
        _ => true,
    };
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
            backend: asm.kind().name(),
            adapter: asm.device(),
            batches_retried_on_cpu: retried,
            retry_reasons,
            // the factor and compliance stages ran only if some design was
            // factored (its cells formed) there
            device_stages: asm
                .device_stages()
                .iter()
                .copied()
                .filter(|&st| ran(st))
                .collect(),
            designs_finished_on_cpu: on_cpu,
            // a stage that did not run on the device has no device time
            stage_seconds: stage_seconds(
                &times,
                &asm.device_seconds()
                    .into_iter()
                    .filter(|d| ran(d.0))
                    .collect::<Vec<_>>(),
            ),
            batch_size: batch,
            ..Summary::of(spec, &spec_copy, counts)
        },
    )
}

/// summary.json's `stage_seconds`: each stage's host seconds, and the
/// device seconds of the device stages where the adapter measures them
/// (null otherwise).
fn stage_seconds(
    t: &StageTimes,
    device: &[(&'static str, f64)],
) -> serde_json::Map<String, serde_json::Value> {
    [
        ("prepare", t.prepare),
        ("assemble", t.assemble),
        ("inflate", t.inflate),
        (stage::FACTOR, t.factor),
        // recorded into the factor stage's submission: its host work is there
        (stage::COMPLIANCE, 0.0),
        (stage::CONTACT, 0.0),
        ("solve", t.solve),
    ]
    .into_iter()
    .map(|(name, host)| {
        let on_device = device.iter().find(|d| d.0 == name).map(|d| d.1);
        let v = serde_json::json!({ "host": host, "device": on_device });
        (name.to_string(), v)
    })
    .collect()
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
            device_stages: vec![],
            designs_finished_on_cpu: 0,
            stage_seconds: serde_json::Map::new(),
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
            tire_hash: folder::tire_hash(spec),
            failures: vec![],
            constraint_removed: serde_json::Map::new(),
            constraint_removed_any: 0,
            best: serde_json::Map::new(),
            front_rank_1_design_id: None,
            hypervolume: None,
            hypervolume_reference: HV_REFERENCE_TEXT,
            nondomination_levels: None,
            findings: reasons::Findings::default(),
            units: spec.units.name(),
        }
    }
}

impl Summary {
    /// The table's findings and the front's best-ranked design.
    pub(crate) fn set_findings(&mut self, f: &reasons::Findings, front: &[tally::FrontRow]) {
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
        self.hypervolume = f.hypervolume;
        self.findings = f.clone();
    }
}

pub(crate) fn sense_name(s: Sense) -> &'static str {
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
        tally::write_rows_to(tmp, sources, columns, front)
    })?;
    if spec.objectives.len() >= 2 {
        let objectives = spec.table_objectives();
        front::plot_front(&mut files, &dir.join("pareto.svg"), &pic, &objectives)?;
    }
    if let Some(levels) = &pic.levels {
        let mut text = String::from("design_id,nondomination_level\n");
        for (id, l) in levels {
            text.push_str(&format!("{id},{l}\n"));
        }
        files.bytes(&dir.join(LEVELS_FILE), text)?;
    }
    let mut s = summary([ok, failed, feasible, nan, front.len()]);
    s.set_findings(&pic.findings, front);
    s.nondomination_levels = pic
        .levels
        .as_ref()
        .and_then(|l| l.iter().map(|x| x.1).max());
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
    use crate::study::sweep::evaluate::DesignError;
    use crate::study::sweep::stages::caught;

    #[test]
    fn a_panic_in_one_design_becomes_its_status() {
        let r = caught(|| {
            let v: Vec<usize> = vec![];
            Ok(vec![v[3] as f64])
        });
        let e = r.unwrap_err();
        assert!(
            matches!(&e, DesignError::Panicked { stage: None, message }
                if message.starts_with("index out of bounds")),
            "{e:?}"
        );
        assert!(
            e.to_string()
                .starts_with("internal error (panic) in this design: index out of bounds"),
            "{e}"
        );
        assert_eq!(caught(|| Ok(vec![1.5])), Ok(vec![1.5]));
        assert_eq!(
            caught::<Vec<f64>>(|| Err("bad".into())),
            Err(DesignError::Failed("bad".to_string()))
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
