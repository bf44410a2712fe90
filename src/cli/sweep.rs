//! `tiresweep sweep` and `tiresweep merge`.

use super::args::Workers;
use super::args::*;
use crate::report::columns::System;
use crate::study::sweep;
use crate::study::sweep::run::RunOptions;
use anyhow::Result;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The sweep file (TOML).
    file: PathBuf,
    /// Output directory (default: out/<sweep file name>).
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    workers: Workers,
    /// Skip the designs already in DIR/results.csv.
    #[arg(long)]
    resume: bool,
    /// Replace the results in DIR (of this or another sweep) with a new run.
    #[arg(long, conflicts_with = "resume")]
    force: bool,
    /// Units of the tables: si or us (default: si for a new sweep,
    /// the directory's own on --resume).
    #[arg(long, value_enum)]
    units: Option<System>,
    /// Do not write DIR/report.html at the end (`tiresweep report DIR`
    /// writes it later).
    #[arg(long)]
    no_report: bool,
}

pub fn run(a: Args) -> Result<()> {
    let Args {
        file,
        out,
        workers,
        resume,
        force,
        units,
        no_report,
    } = a;
    let (threads, shard) = workers.resolve()?;
    let out = out.unwrap_or_else(|| {
        PathBuf::from("out").join(file.file_stem().unwrap_or_else(|| "sweep".as_ref()))
    });
    // fixed when the sweep starts: a resumed (or re-run) one keeps its own
    let dir = sweep::folder::shard_dir(&out, shard);
    let units = match units {
        Some(u) => u,
        None if resume || dir.join("results.csv").is_file() => sweep::folder::stored_units(&dir)?,
        None => System::Si,
    };
    let spec = sweep::load_spec(&file)?.with_units(units);
    // the same sweep, complete: said, and nothing is touched
    if !resume && !force && dir.join("results.csv").is_file() {
        if let Some(m) = sweep::folder::held(&spec, shard, &dir).nothing_to_do() {
            crate::note!("{m}");
            return Ok(());
        }
    }
    let opts = RunOptions {
        out,
        threads,
        shard,
        resume,
        force,
        progress: true,
        assembler: workers.assembler()?,
        batch_size: None,
    };
    let s = sweep::run::run(&spec, &opts)?;
    crate::note!(
        "{} designs ({} this run, {} ok, {} failed) in {:.1} s, {:.0} designs/s on {} threads; {} on the Pareto front; in {}",
        s.designs_in_shard,
        s.designs_evaluated_this_run,
        s.designs_ok,
        s.designs_failed,
        s.seconds,
        s.designs_per_second,
        s.threads,
        s.pareto_designs,
        sweep::folder::shard_dir(&opts.out, shard).display()
    );
    print_findings(&s);
    let dir = sweep::folder::shard_dir(&opts.out, shard);
    // a shard's front is not the sweep's: merge writes the page
    if !no_report && shard.count == 1 && s.designs_ok > 0 {
        super::report::at_end(&dir);
    }
    fail_if_none_ok(&s, &dir)
}

#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// Shard output directories.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    #[arg(long)]
    out: PathBuf,
    /// The units the shards hold (si or us; default: theirs).
    #[arg(long, value_enum)]
    units: Option<System>,
    /// Do not write OUT/report.html.
    #[arg(long)]
    no_report: bool,
}

pub fn merge(a: MergeArgs) -> Result<()> {
    let MergeArgs {
        dirs,
        out,
        units,
        no_report,
    } = a;
    let s = sweep::merge(&dirs, &out, units)?;
    crate::note!(
        "merged {} designs ({} ok); {} on the Pareto front; in {}",
        s.designs_total,
        s.designs_ok,
        s.pareto_designs,
        out.display()
    );
    print_findings(&s);
    if !no_report && s.designs_ok > 0 {
        super::report::at_end(&out);
    }
    fail_if_none_ok(&s, &out)
}
