//! An output folder's state: the shard it holds, the tire and units its rows
//! were computed with, and what a new run into it would find there.

use super::spec::SweepSpec;
use super::table;
use crate::model::error::{Context, Result};
use crate::model::tire::Tire;
use crate::report::columns::System;
use crate::{bail_input, input_err};
use std::path::{Path, PathBuf};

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
        crate::model::limits::check("--shard-count", "--shard N", count as f64, n.trim())
            .map_err(|e| input_err!("{e}"))?;
        Ok(Shard { index, count })
    }

    /// The shard from the batch system: Slurm job arrays
    /// (`SLURM_ARRAY_TASK_ID`, `SLURM_ARRAY_TASK_COUNT`, `SLURM_ARRAY_TASK_MIN`)
    /// or Kubernetes Indexed Jobs (`JOB_COMPLETION_INDEX` with `shard_count`).
    pub(crate) fn from_env(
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

/// The output directory of a shard: `DIR/shard-I-of-N` when sharded.
pub fn shard_dir(out: &Path, shard: Shard) -> PathBuf {
    if shard.count > 1 {
        out.join(format!("shard-{}-of-{}", shard.index, shard.count))
    } else {
        out.to_path_buf()
    }
}

/// Does `dir` hold the list study's file of `spec` (always, for a sweep
/// without one)?
pub(crate) fn same_list(spec: &SweepSpec, dir: &Path) -> bool {
    spec.list_text.as_ref().is_none_or(|t| {
        std::fs::read_to_string(dir.join(super::list::LIST_FILE)).is_ok_and(|c| c == *t)
    })
}

/// The file in an output directory that holds [`tire_hash`] of the tire
/// its rows were computed with.
pub const TIRE_HASH_FILE: &str = "tire.hash";

pub use super::spec::TIRE_FILE;

/// The hash of the sweep's resolved tire ([`Tire::hash`]). An edit of the
/// tire file a sweep names changes it even when the sweep file does not.
pub fn tire_hash(spec: &SweepSpec) -> String {
    base_tire(spec).hash()
}

/// Does a folder's stored tire hash `stored` name this sweep's tire: the
/// current hash, or the one earlier versions wrote ([`Tire::legacy_hash`]).
pub(crate) fn tire_hash_matches(spec: &SweepSpec, stored: &str) -> bool {
    let t = base_tire(spec);
    stored == t.hash() || stored == t.legacy_hash()
}

/// The hash earlier versions wrote for this sweep's tire.
pub(crate) fn legacy_tire_hash(spec: &SweepSpec) -> String {
    base_tire(spec).legacy_hash()
}

fn base_tire(spec: &SweepSpec) -> Tire {
    Tire::from_table(spec.base.clone()).expect("validated with the sweep")
}

/// The tire hash stored in an output directory, if any.
pub(crate) fn stored_tire_hash(dir: &Path) -> Option<String> {
    std::fs::read_to_string(dir.join(TIRE_HASH_FILE))
        .ok()
        .map(|s| s.trim().to_string())
}

/// The file in an output directory that names the unit system of its
/// tables (`si` or `us`), fixed when the sweep starts.
pub(crate) const UNITS_FILE: &str = "units";

/// The unit system of an output directory's tables: its [`UNITS_FILE`], or
/// `si` for a directory without one (written before `--units` existed).
pub(crate) fn stored_units(dir: &Path) -> Result<System> {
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
pub(crate) fn check_units(dir: &Path, held: System, want: System, what: &str) -> Result<()> {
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
pub(crate) fn has_rows(path: &Path) -> bool {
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

/// A folder without rows may still hold files a new run would replace:
/// a `results.csv` that is not this sweep's (text, another table's header)
/// or another sweep's `sweep.toml`. Refused without `--force`.
pub fn refuse_foreign(spec: &SweepSpec, dir: &Path, columns: &[String]) -> Result<()> {
    let results = dir.join("results.csv");
    // its start only (a file without rows can still be large, or not text)
    let mut start = vec![];
    if let Ok(f) = std::fs::File::open(&results) {
        use std::io::Read;
        let _ = f.take(64 << 10).read_to_end(&mut start);
    }
    let text = String::from_utf8_lossy(&start);
    let first = text.lines().next().unwrap_or("");
    if !text.trim().is_empty() && first != table::header_line(columns).trim_end() {
        bail_input!(
            "{} exists and is not this sweep's results table (its first line is {:?}): choose another --out, or pass --force to replace it",
            results.display(),
            first.chars().take(60).collect::<String>()
        );
    }
    let copy = dir.join("sweep.toml");
    if let Ok(old) = std::fs::read_to_string(&copy)
        && (old != spec.text || !same_list(spec, dir))
    {
        bail_input!(
            "{} holds another sweep file (and no results yet): choose another --out, or pass --force to replace it",
            copy.display()
        );
    }
    Ok(())
}

/// The files of an output directory that `--force` removes before the new
/// run writes its rows (results.csv itself is started afresh): everything
/// derived from the old rows, the refinement included.
pub const REPLACED_BY_FORCE: &[&str] = &[
    "pareto.csv",
    "pareto.svg",
    "pareto.png",
    "summary.json",
    "sensitivity.csv",
    "sensitivity.svg",
    "pareto-nonlinear.csv",
    "pareto-nonlinear.svg",
    "report.html",
    "levels.csv",
    // the old sweep's copies: the new one writes its own, if it has them
    TIRE_FILE,
    super::list::LIST_FILE,
];

/// The folders of an output directory that `--force` removes with them
/// (`refine`'s work on the old front).
pub const FOLDERS_REPLACED_BY_FORCE: &[&str] = &["refine"];

/// What an output directory whose results.csv has rows holds, as far as a
/// new run into it is concerned (read only).
pub(crate) enum Held {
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
pub(crate) fn held(spec: &SweepSpec, shard: Shard, dir: &Path) -> Held {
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
    if !same_list(spec, dir) {
        return other("was made with another design list (its list.csv differs)");
    }
    match stored_tire_hash(dir) {
        Some(h) if tire_hash_matches(spec, &h) => {}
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
    pub(crate) fn nothing_to_do(&self) -> Option<String> {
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
    pub(crate) fn refusal(&self) -> crate::model::error::Error {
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
