//! `merge`: shard output folders united into one results table, every
//! design id once, and the front computed anew.

use super::folder;
use super::outputs;
use super::run::{self, Summary};
use super::table;
use super::tally;
use crate::bail_input;
use crate::model::error::{Context, Result};
use std::path::{Path, PathBuf};

/// At most this many runs of increasing design id over all shards (each is
/// read by its own file handle while merging); a shard resumed k times holds
/// about k + 1.
const MAX_RUNS: usize = 512;

/// A stretch of a shard's rows in increasing design id.
struct Stretch {
    shard: usize,
    offset: u64,
    rows: usize,
}

/// Unite shard outputs: every design id exactly once (a bitmap over the
/// sweep's ids), rows streamed in id order into the merged table (a k-way
/// merge of the shards' runs), then the front anew. Memory does not grow
/// with the number of rows.
/// `units`: the unit system the shards must hold (None: whichever they
/// hold, the same in all).
pub fn merge(
    dirs: &[PathBuf],
    out: &Path,
    units: Option<crate::report::columns::System>,
) -> Result<Summary> {
    if dirs.is_empty() {
        bail_input!("merge: give the shard directories");
    }
    let text = std::fs::read_to_string(dirs[0].join("sweep.toml")).with_context(|| {
        format!(
            "{}: no sweep.toml (not a sweep output directory?)",
            dirs[0].display()
        )
    })?;
    let held = folder::stored_units(&dirs[0])?;
    if let Some(u) = units {
        folder::check_units(&dirs[0], held, u, "merge it")?;
    }
    let spec = super::spec::spec_from_text(&text, super::spec::SourcesAt::Copy(&dirs[0]))?
        .with_units(held);
    let hash = folder::tire_hash(&spec);
    let f = shard_figures(dirs, &text, held, &spec, &hash)?;
    let total = spec.total();
    let paths: Vec<PathBuf> = dirs.iter().map(|d| d.join("results.csv")).collect();
    let (columns, runs) = stretches(dirs, &paths, total, &f.shard_counts)?;
    let (seconds, threads, evaluated) = (f.seconds, f.threads, f.evaluated);
    if runs.len() > MAX_RUNS {
        bail_input!(
            "merge: the shards' rows fall into {} stretches of increasing design_id (at most {MAX_RUNS}): a shard was resumed too often; sort its results.csv by design_id first",
            runs.len()
        );
    }
    let mut files = crate::report::output::Outputs::new();
    files.create_dir(out)?;
    let merged = files.stage(&out.join("results.csv"))?;
    // the front's rows are copied from the shards, where the tally saw them
    let mut tally = tally::Tally::new(
        &columns,
        &spec.table_objectives(),
        &spec.table_constraints(),
    )?;
    write_merged(&paths, &runs, &columns, &merged, &mut tally)?;
    files.bytes(&out.join("sweep.toml"), &text)?;
    if let Some(list) = &spec.list_text {
        files.bytes(&out.join(super::list::LIST_FILE), list)?;
    }
    if let Some(tire) = &spec.tire_text {
        files.bytes(&out.join(folder::TIRE_FILE), tire)?;
    }
    files.bytes(&out.join(folder::TIRE_HASH_FILE), format!("{hash}\n"))?;
    files.bytes(&out.join(folder::UNITS_FILE), format!("{}\n", held.name()))?;
    // seconds: the shards' compute time added up (not the wall time of a
    // parallel job); threads: the largest shard's
    run::finish(&spec, out, &paths, &columns, tally, files, |counts| {
        Summary {
            shard: "merged".into(),
            designs_resumed: total,
            seconds,
            threads,
            designs_per_second: evaluated as f64 / seconds.max(1e-9),
            ..Summary::of(&spec, &out.join("sweep.toml"), counts)
        }
    })
}

/// What merge takes from the shards' own summaries.
#[derive(Default)]
struct ShardFigures {
    seconds: f64,
    threads: usize,
    evaluated: usize,
    /// Each shard's N, where its summary says it.
    shard_counts: Vec<Option<usize>>,
}

/// Every shard holds this sweep (sweep file, units, tire) and finished (its
/// summary.json): their figures.
fn shard_figures(
    dirs: &[PathBuf],
    text: &str,
    held: crate::report::columns::System,
    spec: &super::spec::SweepSpec,
    hash: &str,
) -> Result<ShardFigures> {
    let mut f = ShardFigures::default();
    for d in dirs {
        let t = std::fs::read_to_string(d.join("sweep.toml"))
            .with_context(|| format!("{}: no sweep.toml", d.display()))?;
        if t != text || !folder::same_list(spec, d) {
            bail_input!(
                "{} was made by a different sweep file (or design list) than {}",
                d.display(),
                dirs[0].display()
            );
        }
        let u = folder::stored_units(d)?;
        if u != held {
            bail_input!(
                "merge: {} holds a sweep in {} units, {} in {}: merge shards of one unit system",
                d.display(),
                u.name(),
                dirs[0].display(),
                held.name()
            );
        }
        match folder::stored_tire_hash(d) {
            Some(h) if folder::tire_hash_matches(spec, &h) => {}
            Some(h) => bail_input!(
                "merge: {} was computed with another tire than {:?} is now (tire hash {h}, now {hash}): the table would mix two tires",
                d.display(),
                spec.tire_name
            ),
            None => bail_input!(
                "merge: {} has no {}, so its tire cannot be checked",
                d.display(),
                folder::TIRE_HASH_FILE
            ),
        }
        // the shards' own figures (a shard without a summary did not finish)
        let sj = std::fs::read_to_string(d.join("summary.json")).with_context(|| {
            format!(
                "merge: {}: no summary.json (did the shard finish?)",
                d.display()
            )
        })?;
        let v: serde_json::Value = serde_json::from_str(&sj)
            .with_context(|| format!("merge: {}/summary.json", d.display()))?;
        f.seconds += v["seconds"].as_f64().unwrap_or(0.0);
        f.threads = f.threads.max(v["threads"].as_u64().unwrap_or(0) as usize);
        f.evaluated += v["designs_evaluated_this_run"].as_u64().unwrap_or(0) as usize;
        f.shard_counts.push(
            v["shard"]
                .as_str()
                .and_then(|s| folder::Shard::parse(s).ok())
                .map(|s| s.count),
        );
    }
    Ok(f)
}

/// One pass over the shards' rows: every design id exactly once, and where
/// each shard's rows stop increasing (the stretches the merge reads).
fn stretches(
    dirs: &[PathBuf],
    paths: &[PathBuf],
    total: usize,
    shard_counts: &[Option<usize>],
) -> Result<(Vec<String>, Vec<Stretch>)> {
    let mut seen = table::IdSet::new(total);
    let mut columns: Option<Vec<String>> = None;
    let mut runs: Vec<Stretch> = vec![];
    let mut rec = csv::ByteRecord::new();
    for (k, path) in paths.iter().enumerate() {
        let mut rd = table::reader(path)?;
        let c = table::header(&mut rd, path)?;
        let id_col = outputs::col(&c, "design_id")?;
        match &columns {
            None => columns = Some(c),
            Some(first) if *first != c => {
                bail_input!(
                    "{}: columns differ from {}",
                    dirs[k].display(),
                    dirs[0].display()
                )
            }
            Some(_) => {}
        }
        let mut last = None;
        while rd
            .read_byte_record(&mut rec)
            .with_context(|| format!("{}: row {}", path.display(), rd.position().line() + 1))?
        {
            let line = rec.position().map_or(0, |p| p.line());
            let id = id_in(&rec[id_col], total, path, line)?;
            if !seen.insert(id) {
                let first = paths[..=k]
                    .iter()
                    .position(|p| holds(p, id_col, id).unwrap_or(false))
                    .unwrap_or(k);
                bail_input!(
                    "merge: design_id {id} appears more than once: in {} and in {}",
                    dirs[first].display(),
                    dirs[k].display()
                );
            }
            if last.is_none_or(|l| id < l) {
                runs.push(Stretch {
                    shard: k,
                    offset: rec.position().map_or(0, |p| p.byte()),
                    rows: 0,
                });
            }
            runs.last_mut().expect("a run").rows += 1;
            last = Some(id);
        }
    }
    if seen.count() < total {
        let missing = total - seen.count();
        let first: Vec<usize> = seen.missing().take(10).collect();
        // the shard a missing id belongs to, when every shard has the same N
        let owner = match shard_counts.first() {
            Some(Some(n)) if shard_counts.iter().all(|c| c == &Some(*n)) && *n > 1 => {
                let mut s: Vec<usize> = first.iter().map(|id| id % n).collect();
                s.dedup();
                s.sort_unstable();
                s.dedup();
                let list: Vec<String> = s.iter().map(|i| format!("{i}/{n}")).collect();
                format!(" (shard {})", list.join(", "))
            }
            _ => String::new(),
        };
        bail_input!(
            "merge: {missing} of {total} designs are missing (first: {first:?}){owner}; run the missing shards (with --resume to finish one)",
        );
    }
    Ok((columns.expect("at least one directory"), runs))
}

/// The design id of a row, which must be one of the sweep's.
fn id_in(field: &[u8], total: usize, path: &Path, line: u64) -> Result<usize> {
    let text = String::from_utf8_lossy(field);
    match text.parse::<usize>() {
        Ok(id) if id < total => Ok(id),
        Ok(id) => bail_input!(
            "merge: design_id {id} is outside the sweep's {total} designs ({}, row {})",
            path.display(),
            line
        ),
        Err(_) => bail_input!(
            "merge: {}: row {}: bad design_id {text:?}",
            path.display(),
            line
        ),
    }
}

/// Does the table at `path` hold design `id`? (For naming a duplicate's
/// first shard.)
fn holds(path: &Path, id_col: usize, id: usize) -> Result<bool> {
    let mut rd = table::reader(path)?;
    let mut rec = csv::ByteRecord::new();
    let want = id.to_string();
    while rd.read_byte_record(&mut rec)? {
        if &rec[id_col] == want.as_bytes() {
            return Ok(true);
        }
    }
    Ok(false)
}

/// Stream the runs, smallest design id first, into `out`, tallying each row.
fn write_merged(
    paths: &[PathBuf],
    runs: &[Stretch],
    columns: &[String],
    out: &Path,
    tally: &mut tally::Tally,
) -> Result<()> {
    use std::cmp::Reverse;
    let id_col = outputs::col(columns, "design_id")?;
    let mut readers = vec![];
    let mut heads = vec![];
    let mut left = vec![];
    let mut heap = std::collections::BinaryHeap::new();
    for (k, r) in runs.iter().enumerate() {
        let mut f = std::fs::File::open(&paths[r.shard])
            .with_context(|| format!("cannot read {}", paths[r.shard].display()))?;
        std::io::Seek::seek(&mut f, std::io::SeekFrom::Start(r.offset))?;
        let mut rd = csv::ReaderBuilder::new()
            .has_headers(false)
            .buffer_capacity(1 << 16)
            .from_reader(f);
        let mut rec = csv::ByteRecord::new();
        rd.read_byte_record(&mut rec)?;
        heap.push(Reverse((id_of(&rec, id_col), k)));
        readers.push(rd);
        heads.push(rec);
        left.push(r.rows - 1);
    }
    let f =
        std::fs::File::create(out).with_context(|| format!("cannot write {}", out.display()))?;
    let mut w = csv::WriterBuilder::new()
        .buffer_capacity(1 << 16)
        .from_writer(f);
    w.write_record(columns)?;
    while let Some(Reverse((_, k))) = heap.pop() {
        let start = runs[k].offset + heads[k].position().map_or(0, |p| p.byte());
        tally.add(&heads[k], runs[k].shard, start);
        w.write_byte_record(&heads[k])?;
        if left[k] > 0 {
            left[k] -= 1;
            readers[k].read_byte_record(&mut heads[k])?;
            heap.push(Reverse((id_of(&heads[k], id_col), k)));
        }
    }
    w.flush()?;
    Ok(())
}

fn id_of(rec: &csv::ByteRecord, col: usize) -> usize {
    std::str::from_utf8(&rec[col])
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(usize::MAX)
}
